"""Tug geometry: the configuration matrix B(alpha) of eq. (6) and the attainable wrench set.

Column i of B: [cos a_i, sin a_i, l_xi sin a_i - l_yi cos a_i], contact point (l_xi, l_yi) in
body FRD (m), push angle a_i (rad) from body x towards body y. Thrusts 0 <= f_i <= f_max_i (N).
"""
from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from tugdp_core.maths import Mat, Vec


def configuration_matrix(contact_x: Vec, contact_y: Vec, alpha: Vec) -> Mat:
    """Eq. (6): B(alpha), 3 x n, tau = B(alpha) f. Column i is [cos a_i, sin a_i,
    l_xi sin a_i - l_yi cos a_i] for contact point (l_xi, l_yi) (m, body FRD) and push angle a_i (rad)."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.vstack([c, s, contact_x * s - contact_y * c])


@dataclass(frozen=True)
class TugConfig:
    """Fixed contact points and push angles of n pushing-only tugs."""

    contact_x: Vec  # l_x per tug, body FRD (m)
    contact_y: Vec  # l_y per tug, body FRD (m)
    push_angle: Vec  # alpha per tug (rad)
    f_max: Vec  # push limit per tug (N)

    def __post_init__(self) -> None:
        arrays = {}
        for name in ('contact_x', 'contact_y', 'push_angle', 'f_max'):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.ndim != 1:
                raise ValueError(f'tugs.{name}: expected a list, one value per tug, got shape {v.shape}')
            if not np.all(np.isfinite(v)):
                raise ValueError(f'tugs.{name}: values must be finite, got {v.tolist()}')
            arrays[name] = v
            object.__setattr__(self, name, v)
        sizes = {name: v.size for name, v in arrays.items()}
        if len(set(sizes.values())) != 1:
            raise ValueError(f'tugs: every list needs one entry per tug, got sizes {sizes}')
        if np.any(self.f_max <= 0.0):
            raise ValueError(f'tugs.f_max: every tug needs f_max > 0 N, got {self.f_max.tolist()}')
        for i in range(self.n):
            lx, ly, a = self.contact_x[i], self.contact_y[i], self.push_angle[i]
            # Inwards: a push with a component across the hull points towards the centreline
            # (from a side); one along the hull's axis (transom, stem) points towards the centre.
            across = abs(math.sin(a)) > 1e-9
            if ly != 0.0 and across:
                inward = np.array([0.0, -math.copysign(1.0, ly)])
                side = 'port (y < 0)' if ly < 0 else 'starboard (y > 0)'
            elif lx != 0.0:
                inward = np.array([-math.copysign(1.0, lx), 0.0])
                side = 'bow (x > 0)' if lx > 0 else 'stern (x < 0)'
            elif ly != 0.0:
                inward = np.array([0.0, -math.copysign(1.0, ly)])
                side = 'port (y < 0)' if ly < 0 else 'starboard (y > 0)'
            else:
                raise ValueError(f'tug {i + 1}: contact point (0, 0) is the centre of gravity, not the hull')
            if np.dot(inward, [math.cos(a), math.sin(a)]) <= 1e-9:
                raise ValueError(f'tug {i + 1}: push angle {math.degrees(a):.1f} deg at the {side} contact '
                                 f'({lx}, {ly}) m points out of the hull; a pushing tug must push inwards')
        B = self.B
        rank = np.linalg.matrix_rank(B)
        if rank < 3:
            raise ValueError(f'tugs: B(alpha) has rank {rank} < 3, the tugs cannot control surge, sway and yaw')
        if not positively_spans(B):
            raise ValueError('tugs: the columns of B(alpha) do not positively span R^3 (no f > 0 with B f = 0), '
                             'so some wrench direction cannot be produced by pushing only')

    @property
    def n(self) -> int:
        return int(self.f_max.size)

    @functools.cached_property
    def B(self) -> Mat:
        """Configuration matrix (3 x n), eq. (6): computed once (the plant and the allocator
        read it every step), read-only."""
        B = configuration_matrix(self.contact_x, self.contact_y, self.push_angle)
        B.flags.writeable = False
        return B


def positively_spans(B: Mat) -> bool:
    """True if some f > 0 (every entry) solves B f = 0, with rank B = 3.

    Found as the LP max t s.t. B f = 0, t <= f_i <= 1, by vertex enumeration (small n).
    """
    return bool(max_strict_null(B) > 1e-9) and np.linalg.matrix_rank(B) == B.shape[0]


def max_strict_null(B: Mat) -> float:
    """max min_i f_i over {B f = 0, 0 <= f <= 1}: > 0 iff a strictly positive null vector exists."""
    n = B.shape[1]
    # Null space basis; f = N z. Maximise min(f) by sampling vertices of the LP in (z, t).
    _, sv, vt = np.linalg.svd(B)
    null = vt[np.sum(sv > 1e-12):].T  # n x k
    k = null.shape[1]
    if k == 0:
        return 0.0
    # LP: max t, s.t. N z - t 1 >= 0, N z <= 1. Variables (z, t), dimension k + 1.
    G = np.vstack([np.hstack([-null, np.ones((n, 1))]), np.hstack([null, np.zeros((n, 1))])])
    h = np.concatenate([np.zeros(n), np.ones(n)])
    return _lp_max_by_vertices(np.concatenate([np.zeros(k), [1.0]]), G, h)[0]


def _lp_max_by_vertices(c: Vec, G: Mat, h: Vec) -> tuple[float, Vec]:
    """max c'x s.t. G x <= h by enumerating vertices (exact for the tiny LPs used here): every
    d rows of G taken as equalities (one batched solve), then, among the vertices a loose
    batched test keeps, the exact test and objective of each in itertools.combinations order,
    so the result is the first best vertex, to the last bit that of testing one at a time."""
    d = c.size
    idx = _combinations(G.shape[0], d)
    A = G[idx]  # (m, d, d)
    keep = np.abs(np.linalg.det(A)) >= 1e-12
    best, arg = -math.inf, np.zeros(d)
    if not keep.any():
        return best, arg
    x = np.linalg.solve(A[keep], h[idx[keep]][..., None])[..., 0]  # (m', d) vertices
    near = np.flatnonzero(np.all(x @ G.T <= h + 1e-6, axis=1))  # a superset of the feasible ones
    for j in near:
        xj: Vec = np.asarray(x[j], dtype=np.float64)
        if np.all(G @ xj <= h + 1e-9) and c @ xj > best:
            best, arg = float(c @ xj), xj
    return best, arg


@functools.lru_cache(maxsize=32)
def _combinations(m: int, d: int) -> np.ndarray:
    """Every d of range(m), in itertools.combinations order, as an (m choose d, d) index array."""
    return np.array(list(itertools.combinations(range(m), d)), dtype=np.intp).reshape(-1, d)


@dataclass(frozen=True)
class AttainableExtremes:
    """Largest pure wrench in each direction (the other two DOF exactly zero)."""

    positive: Vec  # [X_max (N), Y_max (N), N_max (N m)]
    negative: Vec  # [X_min, Y_min, N_min] (<= 0)

    def unreachable(self, tol: float = 1e-9) -> np.ndarray:
        """Directions +X, -X, +Y, -Y, +N, -N in which no pure wrench is attainable."""
        return np.array([v for j in range(3) for v in (self.positive[j] <= tol, self.negative[j] >= -tol)])


def attainable_extremes(tugs: TugConfig, available: Vec | None = None) -> AttainableExtremes:
    """For each DOF j and sign: max +-tau_j s.t. B f = tau_j e_j, 0 <= f <= f_max (an LP).

    `available` masks tugs out (their f_max -> 0)."""
    B, n = tugs.B, tugs.n
    upper = tugs.f_max if available is None else np.where(np.asarray(available, dtype=bool), tugs.f_max, 0.0)
    pos, neg = np.zeros(3), np.zeros(3)
    for j in range(3):
        others = [i for i in range(3) if i != j]
        # Variables f (n). Equalities B_others f = 0 as two inequalities each; box bounds.
        G = np.vstack([B[others], -B[others], np.eye(n), -np.eye(n)])
        h = np.concatenate([np.full(2 * len(others), 1e-12), upper, np.zeros(n)])
        pos[j] = _lp_max_by_vertices(B[j], G, h)[0]
        neg[j] = -_lp_max_by_vertices(-B[j], G, h)[0]
    return AttainableExtremes(positive=pos, negative=neg)


def max_along(tugs: TugConfig, c: Vec) -> float:
    """Largest U >= 0 with U c attainable: B f = U c for some 0 <= f <= f_max (an LP).

    Solved in the null-space form f = U g + N z, g = B^+ c, so the LP has 1 + (n - 3)
    variables and 2 n box rows; exact by vertex enumeration.
    """
    B = tugs.B
    g = np.linalg.pinv(B) @ np.asarray(c, dtype=float)
    _, sv, vt = np.linalg.svd(B)
    null = vt[np.sum(sv > 1e-12):].T
    A = np.hstack([g[:, None], null])  # f = A [U, z]
    G = np.vstack([A, -A, -np.eye(1, A.shape[1])])
    h = np.concatenate([tugs.f_max, np.zeros(tugs.n), [0.0]])
    return max(0.0, _lp_max_by_vertices(np.eye(1, A.shape[1])[0], G, h)[0])
