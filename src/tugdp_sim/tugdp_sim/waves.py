"""A sea the observers' wave model did not generate (beyond the paper): wave-induced motion as
a sum of seeded components of a JONSWAP spectrum.

The spectrum (DNV-RP-C205, 3.5.5): S(omega) = A_gamma 5/16 Hs^2 omega_p^4 omega^-5
exp(-5/4 (omega / omega_p)^-4) gamma^exp(-(omega - omega_p)^2 / (2 sigma^2 omega_p^2)), omega_p = 2 pi
/ Tp, sigma = 0.07 below the peak and 0.09 above, A_gamma = 1 - 0.287 ln(gamma) (m^2 s/rad).
Components per DOF: `n` bins of equal width over [0.4, 3] omega_p (below: no energy; above:
0.6 % of it at gamma = 3.3), in each a frequency drawn uniformly inside the bin (no common
period: the sum does not repeat), an amplitude sqrt(2 S(omega_j) d_omega) and a uniform phase.
Each DOF draws its own (a spread sea, not one long-crested wave). The motion is the
elevation times a flat RAO (the model's long-wave limit: a 2 m hull in waves of 50 m and more
moves with the water in surge and sway):

    eta_w,i(t) = rao_i sum_j a_ij cos(omega_ij t + phi_ij),  xi_1,i its integral (xi_1' = eta_w)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Vec
from tugdp_core.spec import Values

BAND = (0.4, 3.0)  # the components' range in multiples of the peak frequency


def jonswap(omega: np.ndarray, hs_m: float, tp_s: float, gamma: float) -> np.ndarray:
    """The JONSWAP spectral density at omega (rad/s), m^2 s/rad."""
    wp = 2.0 * math.pi / tp_s
    sigma = np.where(omega <= wp, 0.07, 0.09)
    peak = gamma ** np.exp(-((omega - wp) ** 2) / (2.0 * sigma ** 2 * wp ** 2))
    a_gamma = 1.0 - 0.287 * math.log(gamma)
    s: np.ndarray = a_gamma * 5.0 / 16.0 * hs_m ** 2 * wp ** 4 * omega ** -5.0 * np.exp(-1.25 * (omega / wp) ** -4.0) \
        * peak
    return s


@dataclass
class JonswapMotion:
    """The wave-induced motion of the three DOFs (m, m, rad; NED) and its integral, at any time."""

    hs_m: float
    tp_s: float
    gamma: float
    components: int
    rao: Vec  # (m/m, m/m, rad/m)
    rng: np.random.Generator
    omega: np.ndarray = field(init=False)  # (3, n) rad/s

    def __post_init__(self) -> None:
        for name in ('hs_m', 'tp_s', 'gamma'):
            x = float(getattr(self, name))
            if not (math.isfinite(x) and x > 0.0):
                raise ValueError(f'waves.{name}: must be finite and > 0, got {x}')
        if self.gamma < 1.0 or int(self.components) != self.components or self.components < 1:
            raise ValueError(f'waves.gamma >= 1 and waves.components >= 1 needed, got {self.gamma}, '
                             f'{self.components}')
        n = int(self.components)
        wp = 2.0 * math.pi / self.tp_s
        edges = np.linspace(BAND[0] * wp, BAND[1] * wp, n + 1)
        dw = edges[1] - edges[0]
        self.omega = edges[:-1] + dw * self.rng.uniform(size=(3, n))
        self.amplitude = np.asarray(self.rao, dtype=float)[:, None] * np.sqrt(
            2.0 * jonswap(self.omega, self.hs_m, self.tp_s, self.gamma) * dw)
        self.phase = self.rng.uniform(0.0, 2.0 * math.pi, size=(3, n))

    @property
    def peak_rad_s(self) -> float:
        return 2.0 * math.pi / self.tp_s

    def xi(self, t: float) -> Vec:
        """[xi_1 (3), eta_w (3)] at t (s): the plant's wave state in the layout of eq. (9)."""
        arg = self.omega * t + self.phase
        out = np.empty(6)
        out[0:3] = (self.amplitude / self.omega * np.sin(arg)).sum(axis=1)
        out[3:6] = (self.amplitude * np.cos(arg)).sum(axis=1)
        return out


def sea_peak_rad_s(v: Values) -> np.ndarray:
    """The sea's wave peak frequency per DOF (rad/s): waves.omega_0 of the second-order model,
    2 pi / waves.tp_s of a JONSWAP sea."""
    if str(v['waves.spectrum']) == 'jonswap':
        return np.full(3, 2.0 * math.pi / float(v['waves.tp_s']))
    return np.array(v['waves.omega_0'], dtype=float)
