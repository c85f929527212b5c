"""Constrained thrust allocation for pushing-only tugs, a QP solved by OSQP (warm-started).

    minimise   (B f - tau)' W (B f - tau) + eps f' f
    subject to 0 <= f_i <= f_max_i            (f_max_i = 0 for an unavailable tug)

tau: demanded wrench [X (N), Y (N), N (N m)] in body FRD. The result is clipped onto the
box (bounds hold exactly) and never contains NaN: if the demand is not finite or the solver
fails, the defined safe output is f = 0 (every tug stops pushing) with a status saying why.
No rclpy here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
from numpy.typing import NDArray
from scipy import sparse

from tugdp_allocation.tugs import Mat, TugConfig, Vec

STATUS_SOLVED = 0
STATUS_SOLVED_INACCURATE = 1
STATUS_FAILED_SAFE_OUTPUT = 2
STATUS_INVALID_INPUT_SAFE_OUTPUT = 3

SATURATION_TOL = 1e-9  # a thrust this close to a bound counts as saturated (N)


@dataclass(frozen=True)
class Allocation:
    f: Vec  # thrust per tug (N)
    tau_achieved: Vec  # B f, body FRD
    residual: Vec  # tau_demanded - B f
    saturated_low: NDArray[np.bool_]  # f_i at 0
    saturated_high: NDArray[np.bool_]  # f_i at its upper bound (an available tug at f_max)
    status: int
    status_text: str
    iterations: int


class Allocator:
    """One OSQP problem set up once; each call updates q and the upper bounds, warm-started."""

    def __init__(self, tugs: TugConfig, W: Vec | Mat = (1.0, 1.0, 1.0), eps: float = 1e-4,
                 tolerance: float = 1e-9, max_iter: int = 20000) -> None:
        W = np.asarray(W, dtype=float)
        W = np.diag(W) if W.ndim == 1 else W
        if W.shape != (3, 3) or not np.all(np.isfinite(W)) or np.min(np.linalg.eigvalsh(0.5 * (W + W.T))) <= 0:
            raise ValueError(f'allocation.W: must be a positive definite 3x3 weight (or 3 positive '
                             f'diagonal entries), got {W.tolist()}')
        if not (eps > 0.0 and np.isfinite(eps)):
            raise ValueError(f'allocation.eps: thrust penalty must be > 0, got {eps}')
        self.tugs = tugs
        self.B = tugs.B
        self.W = W
        self.eps = float(eps)
        n = tugs.n
        self._P = 2.0 * (self.B.T @ W @ self.B + self.eps * np.eye(n))
        self._solver = osqp.OSQP()
        self._solver.setup(P=sparse.csc_matrix(np.triu(self._P)), q=np.zeros(n),
                           A=sparse.csc_matrix(np.eye(n)), l=np.zeros(n), u=tugs.f_max.copy(),
                           eps_abs=tolerance, eps_rel=tolerance, max_iter=max_iter,
                           polishing=True, warm_starting=True, verbose=False)

    def cost(self, f: Vec, tau: Vec) -> float:
        """The QP objective at f (N^2 units, weighted)."""
        e = self.B @ f - tau
        return float(e @ self.W @ e + self.eps * f @ f)

    def allocate(self, tau: Vec, available: Vec | None = None) -> Allocation:
        """Thrusts for demand tau (body FRD); `available` masks tugs out (their f_max -> 0)."""
        n = self.tugs.n
        tau = np.asarray(tau, dtype=float)
        avail = np.ones(n, dtype=bool) if available is None else np.asarray(available, dtype=bool)
        if avail.shape != (n,):
            raise ValueError(f'allocation: available needs {n} flags, got shape {avail.shape}')
        upper = np.where(avail, self.tugs.f_max, 0.0)
        if tau.shape != (3,) or not np.all(np.isfinite(tau)):
            return self._result(np.zeros(n), np.nan_to_num(np.resize(tau, 3), nan=0.0, posinf=0.0, neginf=0.0),
                                upper, STATUS_INVALID_INPUT_SAFE_OUTPUT,
                                f'demand not a finite 3-vector: {np.asarray(tau).tolist()}', 0)
        q = np.ascontiguousarray(-2.0 * (self.B.T @ self.W @ tau))
        self._solver.update(q=q, u=np.ascontiguousarray(upper))
        res = self._solver.solve(raise_error=False)
        text = str(res.info.status)
        iters = int(res.info.iter)
        x = res.x
        ok = res.info.status_val in (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
        if not ok or x is None or not np.all(np.isfinite(x)):
            return self._result(np.zeros(n), tau, upper, STATUS_FAILED_SAFE_OUTPUT, text, iters)
        status = STATUS_SOLVED if res.info.status_val == osqp.SolverStatus.OSQP_SOLVED else STATUS_SOLVED_INACCURATE
        return self._result(np.clip(x, 0.0, upper), tau, upper, status, text, iters)

    def _result(self, f: Vec, tau: Vec, upper: Vec, status: int, text: str, iters: int) -> Allocation:
        achieved = self.B @ f
        return Allocation(f=f, tau_achieved=achieved, residual=tau - achieved,
                          saturated_low=f <= SATURATION_TOL,
                          saturated_high=(f >= upper - SATURATION_TOL) & (upper > 0.0),
                          status=status, status_text=text, iterations=iters)
