"""GNSS position and gyro-compass heading: y = eta + eta_w + white noise, at their own rates.

Rates are integer divisors of the control rate: a sensor samples at control step k when
k % divider == 0. Each sensor draws only when it samples, from its own seeded generator.
Entries without a fresh sample hold the most recent one (their valid flag is false).
Faults (beyond the paper): no GNSS fix at steps outage_k[0] <= k < outage_k[1], and each fix
is, with probability outlier_probability, moved outlier_size (m) in a random direction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Vec, ssa
from tugdp_core.values import Measurement

__all__ = ['Measurement', 'Sensors']


@dataclass
class Sensors:
    gnss_sigma: float  # GNSS position noise std per axis (m)
    gyro_sigma: float  # gyro heading noise std (rad)
    gnss_divider: int
    gyro_divider: int
    rng_gnss: np.random.Generator = field(default_factory=lambda: np.random.default_rng(2))
    rng_gyro: np.random.Generator = field(default_factory=lambda: np.random.default_rng(3))
    outage_k: tuple[int, int] = (0, 0)  # steps without GNSS: [first, end)
    outlier_probability: float = 0.0
    outlier_size: float = 0.0  # (m)
    rng_outlier: np.random.Generator = field(default_factory=lambda: np.random.default_rng(4))

    def __post_init__(self) -> None:
        for name in ('gnss_sigma', 'gyro_sigma'):
            v = getattr(self, name)
            if not (v >= 0.0 and math.isfinite(v)):
                raise ValueError(f'sensors.{name}: must be >= 0, got {v}')
        if not 0.0 <= self.outlier_probability <= 1.0:
            raise ValueError(f'faults.gnss_outlier_probability = {self.outlier_probability}: must be in [0, 1]')
        self._last = np.zeros(3)

    def sample(self, k: int, y_true: Vec) -> Measurement:
        """Measurement at control step k from the noise-free output y_true = eta + eta_w."""
        y = self._last.copy()
        pos = k % self.gnss_divider == 0 and not self.outage_k[0] <= k < self.outage_k[1]
        head = k % self.gyro_divider == 0
        if pos:
            y[0:2] = y_true[0:2] + self.gnss_sigma * self.rng_gnss.standard_normal(2)
            if self.outlier_probability > 0.0:  # draws only when outliers are on: other runs keep their noise
                u, angle = self.rng_outlier.random(), self.rng_outlier.uniform(0.0, 2.0 * math.pi)
                if u < self.outlier_probability:
                    y[0:2] += self.outlier_size * np.array([math.cos(angle), math.sin(angle)])
        if head:
            y[2] = ssa(y_true[2] + self.gyro_sigma * self.rng_gyro.standard_normal())
        self._last = y
        return Measurement(y=y.copy(), position_valid=pos, heading_valid=head)
