"""The smallest tug fleet that keeps capability after any single tug loss. Numpy only.

Tugs push on the hull outline, perpendicular to it and inwards: a tug's fendered bow pushes
along the hull's inward normal (a push at an angle slides along the hull). The outline is the
one the plots draw (tugdp_analysis.plot): the 2.05 m hull, 0.4 m beam (assumed, as the paper's
contact points), a transom stern and a bow tapering from the shoulders at 0.6 L/2 to the stem.

A fleet is **single-loss tolerant** when, after losing any one tug (f_max -> 0), the others
still hold a non-zero load from every direction of the capability plot (tugdp_core.capability,
5 deg steps, the scenario's load point). The measure is the worst single-loss capability:
min over lost tugs and directions of the capability LP's F_max (N); tolerant iff > 0.

Why fewer than six tugs cannot be tolerant (any geometry, not only this hull), with rank B = 3
(needed for heading control; TugConfig refuses less). The load wrenches of all directions span
a plane P (capability.load_directions is linear in (cos t, sin t)). If the cone of the tug
columns b_i contains P, then every c not normal to P has some b_i with c'b_i > 0 (Farkas: write
a p in P with c'p > 0 as sum l_i b_i, l >= 0). Tolerant: that still holds with any one tug lost,
so each such open half-space {c'x > 0} holds at least two columns. Rank 3 gives a column b_1
outside P and a column b_2 not parallel to it; c = b_1 x b_2 is not normal to P (else
P = span(b_1, b_2) would hold b_1). b_1, b_2 lie on c'x = 0, two columns lie in c'x > 0 and two
more in c'x < 0 (the half-space of -c): n >= 6. (The same count without the plane: vectors of R^3
that still positively span after any one is removed number at least d + 3 = 6.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core.capability import TOL, ZERO_N, load_directions, max_load
from tugdp_core.maths import Mat, Vec
from tugdp_core.scene import hull_outline as scene_hull_outline
from tugdp_core.tugs import configuration_matrix

LOWER_BOUND = 6  # no fleet of fewer tugs is single-loss tolerant (the module docstring's proof)


def hull_outline() -> Mat:
    """Vertices (x forward, y starboard; body FRD, m) of the hull outline, clockwise seen
    from above (stem, starboard shoulder, starboard transom corner, port corner, port shoulder)."""
    x, y = scene_hull_outline()  # closed: its last vertex repeats the first
    return np.column_stack([x[:-1], y[:-1]])


@dataclass(frozen=True)
class Candidates:
    """Contact points on the outline with their inward-normal push angles."""

    x: Vec  # contact x, body FRD (m)
    y: Vec  # contact y, body FRD (m)
    alpha: Vec  # push angle from x towards y (rad): the inward normal
    edge: tuple[str, ...]  # which edge each lies on

    @property
    def B(self) -> Mat:
        return configuration_matrix(self.x, self.y, self.alpha)


EDGE_NAMES = ('starboard bow', 'starboard side', 'transom', 'port side', 'port bow')


def candidates(spacing_m: float = 0.1) -> Candidates:
    """Contact points along every edge of the outline, spacing_m apart (m) and at least half
    of it from a vertex (the normal is undefined at a corner); push along the inward normal."""
    if not (spacing_m > 0.0 and math.isfinite(spacing_m)):
        raise ValueError(f'fleet search spacing: must be > 0 m, got {spacing_m}')
    v = hull_outline()
    xs, ys, alphas, edges = [], [], [], []
    for j, name in enumerate(EDGE_NAMES):
        p, q = v[j], v[(j + 1) % len(v)]
        d = q - p
        length = float(np.hypot(*d))
        count = max(1, math.floor(length / spacing_m + 1e-9))
        inward = np.array([-d[1], d[0]]) / length  # clockwise outline (x fwd, y stbd): left of travel
        for s in (np.arange(count) + 0.5) / count:
            x, y = p + s * d
            xs.append(float(x))
            ys.append(float(y))
            alphas.append(math.atan2(inward[1], inward[0]))
            edges.append(name)
    return Candidates(np.array(xs), np.array(ys), np.array(alphas), tuple(edges))


def edge_of(x: float, y: float, alpha: float, tol: float = 1e-6) -> str | None:
    """The outline edge that holds the contact point (x, y) (m, body FRD) strictly between its
    corners with alpha (rad) its inward normal, or None (off the outline, at a corner, or an
    oblique push)."""
    v = hull_outline()
    for j, name in enumerate(EDGE_NAMES):
        p, q = v[j], v[(j + 1) % len(v)]
        d = q - p
        length = float(np.hypot(*d))
        r = np.array([x, y]) - p
        s = float(np.dot(r, d)) / length ** 2
        off = abs(float(d[0] * r[1] - d[1] * r[0])) / length
        if off <= tol and tol < s * length < length - tol:
            inward = math.atan2(d[0], -d[1])
            return name if abs(math.remainder(alpha - inward, 2 * math.pi)) <= 1e-6 else None
    return None


def load_wrenches(load_point: Vec, step_deg: float = 5.0) -> Mat:
    """The capability plot's unit load wrenches (one row per direction 0, step, ... deg)."""
    theta = np.radians(np.arange(round(360.0 / step_deg)) * step_deg)
    return load_directions(theta, load_point)


def single_loss(B: Mat, f_max: Vec, w: Mat) -> Mat:
    """Capability (N) per lost tug (rows) and load direction (rows of w): the capability LP
    of tugdp_core.capability for every single loss at once.

    With tug i lost, the zonotope of the others has the facet normals c = +-b_j x b_k
    (j, k != i) and support h_i(c) = h(c) - u_i max(0, c'b_i); F = min over c with c'v > 0 of
    h_i(c) / (c'v), v = -w/|w| (capability.max_load). A loss that leaves rank < 3 is solved by
    capability.max_load itself (its facets then include the span's confining half-spaces)."""
    B = np.asarray(B, dtype=float)
    u = np.asarray(f_max, dtype=float)
    n = B.shape[1]
    w = np.atleast_2d(np.asarray(w, dtype=float))
    scale = np.linalg.norm(w, axis=1)
    v = -w / scale[:, None]
    j, k = np.triu_indices(n, 1)
    c = np.cross(B[:, j].T, B[:, k].T)
    norm = np.linalg.norm(c, axis=1)
    keep = norm > 1e-12
    c, j, k = c[keep] / norm[keep, None], j[keep], k[keep]
    c, j, k = np.vstack([c, -c]), np.concatenate([j, j]), np.concatenate([k, k])
    push = np.maximum(c @ B, 0.0) * u  # facets x tugs: u_i max(0, c'b_i)
    h = push.sum(axis=1)[None, :] - push.T  # loss x facets
    cv = c @ v.T  # facets x directions
    ratio = np.full((n, *cv.shape), math.inf)
    allowed = (cv > TOL)[None, :, :] & ((j[None, :] != np.arange(n)[:, None])
                                        & (k[None, :] != np.arange(n)[:, None]))[:, :, None]
    np.divide(np.broadcast_to(h[:, :, None], ratio.shape), np.broadcast_to(cv, ratio.shape), out=ratio,
              where=allowed)
    F = ratio.min(axis=1) / scale[None, :]
    out_of_plane = np.abs(c @ B)  # facets x tugs: |det(b_j, b_k, b_m)| / |b_j x b_k|
    for i in range(n):
        pairs = (j != i) & (k != i)
        others = np.arange(n) != i
        if not np.any(out_of_plane[np.ix_(pairs, others)] > 1e-9):  # rank < 3 without tug i
            upper = u.copy()
            upper[i] = 0.0
            F[i] = max_load(B, upper, w)[0]
    return np.asarray(np.where(F < ZERO_N, 0.0, F), dtype=np.float64)


def score(B: Mat, f_max: Vec, w: Mat) -> tuple[int, float, float]:
    """(loss-direction cases with capability > 0, worst single-loss capability (N), mean of
    the worst per direction (N)): the search's objective, compared in that order (the count
    and the mean guide it while the worst is 0)."""
    caps = single_loss(B, f_max, w)
    return int(np.count_nonzero(caps > 0.0)), float(caps.min()), float(caps.min(axis=0).mean())


@dataclass(frozen=True)
class Found:
    n: int  # tugs
    index: tuple[int, ...]  # candidate indices of the best fleet found
    covered: int  # its (lost tug, direction) cases with capability > 0
    cases: int  # all cases: n x directions
    worst_n: float  # worst single-loss capability (N); > 0 iff tolerant
    evaluations: int  # fleets whose capability the search computed


def search(n: int, cand: Candidates, f_max: float, w: Mat, starts: int = 40, seed: int = 0,
           max_sweeps: int = 30) -> Found:
    """The most tolerant n-tug fleet found on the candidates: from `starts` random fleets,
    move one tug at a time to the candidate that raises the score most (ties: the first),
    until no move helps. A heuristic: it proves that a tolerant fleet exists when it finds
    one; that none exists for n < 6 is the structural argument of the module docstring."""
    if n < 1 or n > cand.x.size or any(sum(e == name for e in cand.edge) < 1 for name in EDGE_NAMES):
        raise ValueError(f'fleet search: n = {n} tugs, needs 1 <= n <= {cand.x.size} candidates and one on '
                         'every edge')
    B_all = cand.B
    u = np.full(n, float(f_max))
    rng = np.random.default_rng(seed)
    best: tuple[tuple[int, float, float], tuple[int, ...]] = ((-1, 0.0, 0.0), ())
    evaluations = 0
    for _ in range(starts):
        idx: list[int] = []  # each tug on an edge drawn uniformly (so the short bow edges get their share)
        while len(idx) < n:
            on = np.flatnonzero(np.array(cand.edge) == EDGE_NAMES[int(rng.integers(len(EDGE_NAMES)))])
            i = int(rng.choice(on))
            if i not in idx:
                idx.append(i)
        cur = score(B_all[:, idx], u, w)
        evaluations += 1
        for _sweep in range(max_sweeps):
            improved = False
            for slot in range(n):
                for c in range(cand.x.size):
                    if c in idx:
                        continue
                    trial = idx.copy()
                    trial[slot] = c
                    s = score(B_all[:, trial], u, w)
                    evaluations += 1
                    if s > cur:
                        cur, idx, improved = s, trial, True
            if not improved:
                break
        if cur > best[0]:
            best = (cur, tuple(sorted(idx)))
    (covered, worst, _), index = best
    return Found(n=n, index=index, covered=covered, cases=n * w.shape[0], worst_n=worst, evaluations=evaluations)
