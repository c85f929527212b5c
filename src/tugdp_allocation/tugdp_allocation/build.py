"""The tug geometry and the allocator from scenario values (keys of tugdp_common.spec)."""
from __future__ import annotations

import numpy as np

from tugdp_allocation.allocator import Allocator
from tugdp_allocation.tugs import TugConfig, attainable_extremes
from tugdp_common.spec import Values

KEYS_TUGS = ('tugs.contact_x_m', 'tugs.contact_y_m', 'tugs.push_angle_deg', 'tugs.f_max_n')
KEYS = ('run.control_period_s',) + KEYS_TUGS + ('allocation.W', 'allocation.eps')


def tugs(v: Values) -> TugConfig:
    return TugConfig(contact_x=np.array(v['tugs.contact_x_m'], dtype=float),
                     contact_y=np.array(v['tugs.contact_y_m'], dtype=float),
                     push_angle=np.radians(np.array(v['tugs.push_angle_deg'], dtype=float)),
                     f_max=np.array(v['tugs.f_max_n'], dtype=float))


def allocator(v: Values) -> Allocator:
    return Allocator(tugs(v), W=np.array(v['allocation.W'], dtype=float), eps=float(v['allocation.eps']))


class Reach:
    """Directions (+X, -X, +Y, -Y, +N, -N) the available tugs cannot push in, cached per pattern."""

    def __init__(self, tugs: TugConfig) -> None:
        self.tugs = tugs
        self._cache: dict[bytes, np.ndarray] = {}  # keyed by the mask's bytes

    def __call__(self, available: np.ndarray) -> np.ndarray:
        mask = np.asarray(available, dtype=bool)
        key = mask.tobytes()
        if key not in self._cache:
            self._cache[key] = attainable_extremes(self.tugs, mask.copy()).unreachable()
        return self._cache[key]
