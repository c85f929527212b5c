"""Consequence analysis (DNV-ST-0111 / IMCA M140 style): can the tugs hold the present
environmental load intact, and after the loss of any one of them? Pure maths on
tugdp_core.capability, no rclpy.

Load: the observer's bias estimate b_hat (N, N, N m, world NED) is the environmental load; on
the ship it acts in body FRD as tau_env = R(psi_hat)^T b_hat (eq. 1's R^T b term).

Hold criterion (the one of tugdp_core.capability): the tugs hold tau_env when
B f = -tau_env for some 0 <= f <= u, u_i = f_max_i (0 for a tug that is lost). The largest
scale s of the load held, s = max{s : B f = -s tau_env, 0 <= f <= u}, is the distance from
the origin along -tau_env to the boundary of the zonotope {B f : 0 <= f <= u}, evaluated on
its facets exactly as capability.max_load does; the load is held iff s >= 1.

Margin of a case: s - 1 (the capability in the load's direction divided by the load's
magnitude, minus 1; +inf for a zero load). Cases: the fleet as tugs/status gives it at step k
("intact": a tug already lost stays lost), and that fleet minus each of its available tugs.

Level rule: ERROR if the intact case does not hold (margin < 0); else WARN if some single
loss does not hold (the WARN names every such tug); else OK. The reported margin is the
smallest over all cases (the worst single loss; the intact one if no tug is left to lose).

Cost: the facets and support values of every case are computed once per availability
pattern (and limits) and stacked; a load is then one 3 x M product and a grouped minimum.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core import build as core
from tugdp_core.capability import TOL, ZERO_N, facet_normals, support
from tugdp_core.maths import Mat, R, Vec
from tugdp_core.spec import Values
from tugdp_core.tugs import TugConfig
from tugdp_core.values import ConsequenceResult

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels


@dataclass(frozen=True)
class _Cases:
    normals: Mat  # M x 3, the facet normals of every case, case by case
    h: Vec  # M, their support values (N)
    starts: np.ndarray  # first row of each case (case 0: intact, then one per lost tug)
    lost: tuple[int, ...]  # tug index (0-based) lost in case j + 1


class Consequence:
    """The per-step check, cached per (availability, limits) pattern."""

    def __init__(self, tugs: TugConfig) -> None:
        self.tugs = tugs
        self.B = tugs.B
        self._cache: dict[bytes, _Cases] = {}

    def _cases(self, upper: Vec) -> _Cases:
        key = upper.tobytes()
        found = self._cache.get(key)
        if found is not None:
            return found
        uppers = [upper]
        lost = tuple(int(i) for i in np.flatnonzero(upper > 0.0))
        for i in lost:
            u = upper.copy()
            u[i] = 0.0
            uppers.append(u)
        normals, hs, starts, row = [], [], [], 0
        for u in uppers:
            used = u > 0.0
            c = facet_normals(self.B[:, used])
            normals.append(c)
            hs.append(support(self.B[:, used], u[used], c))
            starts.append(row)
            row += c.shape[0]
        cases = _Cases(np.vstack(normals), np.concatenate(hs), np.array(starts, dtype=np.intp), lost)
        self._cache[key] = cases
        return cases

    def scales(self, tau_env: Vec, upper: Vec) -> Vec:
        """s per case (intact, then each available tug lost, in tug order) for the load tau_env
        (body FRD) with the limits `upper` (N, 0 = lost)."""
        cases = self._cases(np.asarray(upper, dtype=float))
        scale = math.sqrt(float(tau_env @ tau_env))
        if scale == 0.0:
            return np.full(cases.starts.size, math.inf)
        cv = cases.normals @ (-tau_env / scale)
        ratio = np.full(cv.shape, math.inf)
        np.divide(cases.h, cv, out=ratio, where=cv > TOL)
        s = np.minimum.reduceat(ratio, cases.starts) / scale
        return np.asarray(np.where(s < ZERO_N, 0.0, s), dtype=np.float64)

    def check_body(self, tau_env: Vec, upper: Vec) -> ConsequenceResult:
        """The check of a load tau_env (N, N, N m), body FRD, with the limits `upper` (N)."""
        tau_env = np.asarray(tau_env, dtype=float)
        upper = np.asarray(upper, dtype=float)
        margins = self.scales(tau_env, upper) - 1.0
        loss = np.full(self.tugs.n, math.nan)
        loss[list(self._cases(upper).lost)] = margins[1:]
        intact = float(margins[0])
        level = ERROR if intact < 0.0 else WARN if np.any(margins[1:] < 0.0) else OK
        return ConsequenceResult(level=level, margin=float(margins.min()), intact_margin=intact, loss_margin=loss,
                      load=tau_env)

    def check(self, b_hat: Vec, psi_hat: float, available: np.ndarray, f_max: Vec) -> ConsequenceResult:
        """Step k's check: the bias estimate b_hat (N, N, N m, NED) at heading psi_hat (rad),
        with the tugs' availability and limits f_max (N) of tugs/status."""
        upper = np.where(np.asarray(available, dtype=bool), np.asarray(f_max, dtype=float), 0.0)
        return self.check_body(R(float(psi_hat)).T @ np.asarray(b_hat, dtype=float), upper)


def from_values(v: Values) -> Consequence:
    """The check from scenario values (keys of tugdp_core.spec)."""
    return Consequence(core.tugs(v))
