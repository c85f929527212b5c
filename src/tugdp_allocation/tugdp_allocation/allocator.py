"""Constrained thrust allocation for pushing-only tugs, a QP solved by OSQP (warm-started).

    minimise   (B f - tau)' W (B f - tau) + eps (f - p)' (f - p)
    subject to 0 <= f_i <= f_max_i            (f_max_i as tugs/status reports it: 0 for a lost tug)

tau: demanded wrench [X (N), Y (N), N (N m)] in body FRD; p: the preferred thrust of every tug
(N; beyond the paper, 0 in it): with p > 0 each tug keeps a light push, so the tugs stay in
contact and answer a change of demand by pushing less or more rather than leaving the hull.
The result is clipped onto the box (bounds hold exactly) and never contains NaN: if the demand
is not finite or the solver fails, the defined safe output is f = 0 (every tug stops pushing)
with a status saying why.

OSQP (its PyPI build) catches SIGINT while it solves (its own handler, from the start of
osqp_solve to its end) and the signal goes no further. Caught before the last ADMM iteration,
the solve stops with status OSQP_SIGINT; caught after it (in polishing, or storing the
solution) the solve ends normally and only OSQP's flag osqp_is_interrupted knows: about 1.5 %
of the SIGINTs sent to a process allocating in a loop were lost that way here, and a composed
run so signalled ran to its end. So that a Ctrl-C (or the launcher's SIGINT) is neither lost nor
turned into a step's zero-thrust output, the allocator reads that flag after every solve and
raises SIGINT again for the process's own handler; an interrupted solve is solved again.
"""
from __future__ import annotations

import ctypes
import enum
import signal
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import osqp
from numpy.typing import NDArray
from scipy import sparse

from tugdp_core.maths import Mat, Vec, all_finite
from tugdp_core.tugs import TugConfig


class Status(enum.IntEnum):
    """Solver outcome, the values of AllocationStatus.STATUS_* (tugdp_msgs: a test checks them)."""

    SOLVED = 0
    SOLVED_INACCURATE = 1
    FAILED_SAFE_OUTPUT = 2
    INVALID_INPUT_SAFE_OUTPUT = 3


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


def interrupt_flag(ext: object) -> Callable[[], int] | None:
    """OSQP's flag osqp_is_interrupted (non-zero once its handler caught SIGINT in the last
    solve; cleared when the next starts) in the compiled module behind `ext`, the solver
    object; None when that module does not export it (an osqp built without its SIGINT
    handler, which then catches nothing)."""
    path = None if ext is None else getattr(sys.modules.get(type(ext).__module__), '__file__', None)
    if path is None:
        return None
    try:
        fn = ctypes.CDLL(path).osqp_is_interrupted  # the module already loaded: its own static flag
    except (OSError, AttributeError):
        return None
    fn.argtypes = []
    fn.restype = ctypes.c_int
    return fn


class Allocator:
    """One OSQP problem set up once; each call updates q (and the upper bounds when the
    available tugs change), warm-started from the last solution.

    When the unconstrained optimum -P^-1 q lies strictly inside the box it is the answer, in
    closed form (OSQP is not called). Otherwise each call goes straight to OSQP's compiled
    solver object when this osqp has it (the pinned 1.x does): its Python wrapper's
    update()/solve() bookkeeping cost 40 us a call, three times the solve itself
    (docs/performance.md).
    """

    def __init__(self, tugs: TugConfig, W: Vec | Mat | tuple[float, float, float] = (1.0, 1.0, 1.0),
                 eps: float = 1e-4, preload: float = 0.0, tolerance: float = 1e-9, max_iter: int = 20000) -> None:
        W = np.asarray(W, dtype=float)
        W = np.diag(W) if W.ndim == 1 else W
        if W.shape != (3, 3) or not np.all(np.isfinite(W)) or np.min(np.linalg.eigvalsh(0.5 * (W + W.T))) <= 0:
            raise ValueError(f'allocation.W: must be a positive definite 3x3 weight (or 3 positive '
                             f'diagonal entries), got {W.tolist()}')
        if not (eps > 0.0 and np.isfinite(eps)):
            raise ValueError(f'allocation.eps: thrust penalty must be > 0, got {eps}')
        if not (preload >= 0.0 and np.isfinite(preload)) or np.any(preload > tugs.f_max):
            raise ValueError(f'allocation.preload_n: must be in [0, f_max] N, got {preload}')
        self.tugs = tugs
        self.B = tugs.B
        self.W = W
        self.eps = float(eps)
        n = tugs.n
        self._P = 2.0 * (self.B.T @ W @ self.B + self.eps * np.eye(n))
        self._P_inv = np.linalg.inv(self._P)  # the unconstrained optimum is -P^-1 q
        self._solver = osqp.OSQP()
        self._solver.setup(P=sparse.csc_matrix(np.triu(self._P)), q=np.zeros(n),
                           A=sparse.csc_matrix(np.eye(n)), l=np.zeros(n), u=tugs.f_max.copy(),
                           eps_abs=tolerance, eps_rel=tolerance, max_iter=max_iter,
                           polishing=True, warm_starting=True, verbose=False)
        self._q_of_tau = -2.0 * (self.B.T @ W)  # q = -2 B' W tau - 2 eps p
        self.preload = float(preload)
        self._q_preload = -2.0 * self.eps * np.full(n, self.preload)
        self._upper = tugs.f_max.copy()  # the upper bounds OSQP has now (N)
        ext = getattr(self._solver, '_solver', None)
        self._ext = ext if all(hasattr(ext, a) for a in ('update_data_vec', 'solve', 'info', 'solution')) else None
        self._interrupted = interrupt_flag(ext)

    def cost(self, f: Vec, tau: Vec) -> float:
        """The QP objective at f (N^2 units, weighted)."""
        e = self.B @ f - tau
        d = f - self.preload
        return float(e @ self.W @ e + self.eps * d @ d)

    def allocate(self, tau: Vec, f_max: Vec | None = None) -> Allocation:
        """Thrusts for demand tau (body FRD) within each tug's limit now, f_max (N; what
        tugs/status reports, 0 for a tug that does not push; default: the configured limits)."""
        n = self.tugs.n
        tau = np.asarray(tau, dtype=float)
        upper = self.tugs.f_max.copy() if f_max is None else np.asarray(f_max, dtype=float)
        if upper.shape != (n,) or not all_finite(upper) or np.any(upper < 0.0):
            raise ValueError(f'allocation: f_max needs {n} finite limits >= 0 N, got {upper.tolist()}')
        if tau.shape != (3,) or not all_finite(tau):
            return self._result(np.zeros(n), np.nan_to_num(np.resize(tau, 3), nan=0.0, posinf=0.0, neginf=0.0),
                                upper, Status.INVALID_INPUT_SAFE_OUTPUT,
                                f'demand not a finite 3-vector: {np.asarray(tau).tolist()}', 0)
        q = self._q_of_tau @ tau
        if self.preload:
            q = q + self._q_preload
        interior = -(self._P_inv @ q)
        if np.all(interior > 0.0) and np.all(interior < upper):  # no bound active: the optimum in closed form
            return self._result(interior, tau, upper, Status.SOLVED, 'solved (interior: no bound active)', 0)
        x, status_val, text, iters = self._solve(np.ascontiguousarray(q), upper)
        ok = status_val in (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
        if not ok or x is None or not all_finite(x):
            return self._result(np.zeros(n), tau, upper, Status.FAILED_SAFE_OUTPUT, text, iters)
        status = Status.SOLVED if status_val == osqp.SolverStatus.OSQP_SOLVED else Status.SOLVED_INACCURATE
        return self._result(np.clip(x, 0.0, upper), tau, upper, status, text, iters)

    def _solve(self, q: Vec, upper: Vec) -> tuple[Vec | None, int, str, int]:
        """(x, status value, status text, iterations) of the QP with this q and these bounds;
        a solve OSQP's SIGINT handler stopped passes the signal on and is solved again."""
        new_upper = not np.array_equal(upper, self._upper)
        if new_upper:
            self._upper = upper.copy()
        if self._ext is None:  # an osqp without the compiled object: its public API
            if new_upper:
                self._solver.update(q=q, u=np.ascontiguousarray(upper))
            else:
                self._solver.update(q=q)
        else:
            self._ext.update_data_vec(q=q, l=None, u=np.ascontiguousarray(upper) if new_upper else None)
        while True:
            out = self._solve_once()
            stopped = out[1] == osqp.SolverStatus.OSQP_SIGINT
            if stopped or (self._interrupted is not None and self._interrupted()):
                signal.raise_signal(signal.SIGINT)  # to the handler OSQP kept it from (a node's stop)
            if not stopped:
                return out

    def _solve_once(self) -> tuple[Vec | None, int, str, int]:
        if self._ext is None:
            res = self._solver.solve(raise_error=False)
            return res.x, res.info.status_val, str(res.info.status), int(res.info.iter)
        self._ext.solve()
        info = self._ext.info
        return self._ext.solution.x, info.status_val, str(info.status), int(info.iter)

    def _result(self, f: Vec, tau: Vec, upper: Vec, status: int, text: str, iters: int) -> Allocation:
        achieved = self.B @ f
        return Allocation(f=f, tau_achieved=achieved, residual=tau - achieved,
                          saturated_low=f <= SATURATION_TOL,
                          saturated_high=(f >= upper - SATURATION_TOL) & (upper > 0.0),
                          status=status, status_text=text, iterations=iters)
