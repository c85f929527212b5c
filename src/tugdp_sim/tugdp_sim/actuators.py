"""Tug dynamics (beyond the paper): each tug's delivered force f follows its command u through
a first-order lag with time constant T (s) and a rate limit r (N/s),

    f_dot = clip((u - f) / T, -r, r)        (T = 0: f_dot = clip(inf (u - f), -r, r))

with u held over a control period h. The response has a closed form: while the error
e = u - f is larger than r T the rate limit holds (e falls linearly at r), after that e
decays as e^(-t/T). `respond` gives f at the end of the period and its mean over the period
(the wrench the ship feels is B times the mean), exactly, per tug.
"""
from __future__ import annotations

import math

import numpy as np

from tugdp_core.maths import Vec
from tugdp_core.tugs import TugConfig


def respond_one(f: float, u: float, T: float, r: float, h: float) -> tuple[float, float]:
    """(f(h), mean of f over [0, h]) of one tug from f(0) = f, command u held (N, s, N/s)."""
    e0 = u - f
    if e0 == 0.0:
        return u, u
    a = abs(e0)
    s = math.copysign(1.0, e0)
    # rate-limited phase: |e| > r T, e falls at r until it reaches r T (or 0 without a lag)
    t1 = (a - r * T) / r if math.isfinite(r) and a > r * T else 0.0
    if t1 >= h:  # rate-limited all period
        e_h = e0 - s * r * h
        integral = e0 * h - s * r * h * h / 2.0
        return u - e_h, u - integral / h
    if t1 > 0.0:
        e1 = e0 - s * r * t1  # error when the lag takes over
        integral = e0 * t1 - s * r * t1 * t1 / 2.0
    else:  # within the lag's reach from the start (r T >= |e0|, or no rate limit)
        e1, integral = e0, 0.0
    tau = h - t1
    if T > 0.0:
        decay = math.exp(-tau / T)
        e_h = e1 * decay
        integral += e1 * T * (1.0 - decay)
    else:  # no lag: the command is reached when the rate limit lets go
        e_h = 0.0
    return u - e_h, u - integral / h


def respond(f: Vec, u: Vec, T: Vec, r: Vec, h: float) -> tuple[Vec, Vec]:
    """`respond_one` per tug: (f at the end of the period, mean f over it), both (N)."""
    out = [respond_one(float(fi), float(ui), float(Ti), float(ri), h) for fi, ui, Ti, ri in
           zip(f, u, T, r, strict=True)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def is_ideal(T: Vec, r: Vec) -> bool:
    """No lag and no rate limit: the delivered force is the command."""
    return bool(np.all(np.asarray(T) == 0.0) and np.all(np.isinf(r)))


class TugStatusModel:
    """The tugs as the plant knows them: which push at sim time t (all but the lost one during
    [t_lost, t_back), beyond the paper: tug loss), each one's limit now, and the force each
    delivers through its dynamics. What `tugs/status` says; the allocator takes each tug's
    limit from it (0 N = lost)."""

    def __init__(self, tugs: TugConfig, lost: int, t_lost: float, t_back: float, lag_s: Vec,
                 rate_limit_n_per_s: Vec) -> None:
        self.tugs = tugs
        self.n = tugs.n
        self.lost, self.t_lost, self.t_back = lost, t_lost, t_back  # tug 1..n (0: none), times (s)
        self.lag = np.asarray(lag_s, dtype=float)  # first-order lag T per tug (s)
        self.rate = np.asarray(rate_limit_n_per_s, dtype=float)  # rate limit r per tug (N/s)
        if self.lag.shape != (self.n,) or np.any(self.lag < 0.0) or not np.all(np.isfinite(self.lag)):
            raise ValueError(f'tugs.lag_s: {self.n} finite time constants >= 0 s needed, got {self.lag.tolist()}')
        if self.rate.shape != (self.n,) or np.any(self.rate <= 0.0) or np.any(np.isnan(self.rate)):
            raise ValueError(f'tugs.rate_limit_n_per_s: {self.n} limits > 0 N/s (inf: none) needed, '
                             f'got {self.rate.tolist()}')
        self.ideal = is_ideal(self.lag, self.rate)
        self.f = np.zeros(self.n)  # delivered force now (N)

    def available(self, t: float) -> np.ndarray:
        """Which tugs push at t (a fresh array)."""
        avail = np.ones(self.n, dtype=bool)
        if self.lost and self.t_lost <= t < self.t_back:
            avail[self.lost - 1] = False
        return avail

    def f_max(self, available: np.ndarray) -> np.ndarray:
        """Each tug's pushing limit now (N): its f_max, 0 for a tug that does not push."""
        return np.where(available, self.tugs.f_max, 0.0)

    def deliver(self, command: Vec, available: np.ndarray, h: float) -> Vec:
        """The mean force (N) each tug delivers over the next period h (s) with `command` held;
        a tug that does not push delivers nothing (its contact is lost: its force drops to 0)."""
        u: Vec = np.asarray(command, dtype=float) * available
        if self.ideal:
            self.f = u
            return u.copy()
        f0 = np.where(available, self.f, 0.0)
        self.f, mean = respond(f0, u, self.lag, self.rate, h)
        return mean
