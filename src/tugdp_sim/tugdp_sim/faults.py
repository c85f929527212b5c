"""The scenario's faults as functions of sim time t (s). No rclpy here."""
from __future__ import annotations

import numpy as np

from tugdp_common.spec import Values


class TugAvailability:
    """Which of the n tugs push at time t: all but the lost one during [tug_lost_s, tug_back_s).
    The scenario is read once; each call returns a fresh array."""

    def __init__(self, v: Values, n: int) -> None:
        self.n = n
        self.lost = int(v['faults.tug_lost'])
        self.t_lost, self.t_back = float(v['faults.tug_lost_s']), float(v['faults.tug_back_s'])

    def __call__(self, t: float) -> np.ndarray:
        avail = np.ones(self.n, dtype=bool)
        if self.lost and self.t_lost <= t < self.t_back:
            avail[self.lost - 1] = False
        return avail


def check(v: Values, n_tugs: int) -> None:
    """Cross-key checks of the faults; ValueError naming the key."""
    lost = int(v['faults.tug_lost'])
    if lost > n_tugs:
        raise ValueError(f'faults.tug_lost = {lost}: there are only {n_tugs} tugs (0 = none)')
    if lost and float(v['faults.tug_back_s']) < float(v['faults.tug_lost_s']):
        raise ValueError(f'faults.tug_back_s = {v["faults.tug_back_s"]} is before faults.tug_lost_s = '
                         f'{v["faults.tug_lost_s"]}')
    p = float(v['faults.gnss_outlier_probability'])
    if p > 1.0:
        raise ValueError(f'faults.gnss_outlier_probability = {p}: must be <= 1')
