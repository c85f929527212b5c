"""Independent computations the tests check the project against (not the project's code)."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog


def lp_capability(B: np.ndarray, upper: np.ndarray, w: np.ndarray) -> tuple[float, np.ndarray]:
    """The largest load along w the tugs hold, by HiGHS: max F s.t. B f + F w = 0,
    0 <= f <= upper, F >= 0. (F, f); F = inf when unbounded (only for w = 0)."""
    n = B.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = linprog(c, A_eq=np.hstack([B, w[:, None]]), b_eq=np.zeros(3),
                  bounds=[(0.0, u) for u in upper] + [(0.0, None)], method='highs')
    if res.status == 3:
        return math.inf, np.full(n, math.nan)
    assert res.status == 0, res.message
    return float(res.x[-1]), res.x[:n]
