"""The time-domain validation of the LP capability (capability_validation.json), a DNV-ST-0111
level 3 analogue: in-process closed-loop runs holding B against a constant load (a constant
bias in the plant), the largest load held found by bisection per direction of VALIDATE_DEG and
observer variant, and per lost tug at the middle of its arc.
"""
from __future__ import annotations

import math
import time
from multiprocessing import Pool
from typing import Any

import numpy as np

from tugdp_analysis.capability_lp import arcs
from tugdp_core import build as core_build
from tugdp_core import scenario
from tugdp_core.capability import load_directions
from tugdp_core.maths import R, ssa_array
from tugdp_sim import bundled

# Directions (deg, coming from): the axes, every 30 deg, and the four LP minima of the bundled
# tug set (45, 135, 225, 315 deg).
VALIDATE_DEG = (0, 30, 45, 60, 90, 120, 135, 150, 180, 210, 225, 240, 270, 300, 315, 330)
VALIDATION: dict[str, Any] = {
    'duration_s': 900.0,  # each run: the ship starts at rest at B with the load on from t = 0
    'settle_s': 600.0,  # the hold criterion is judged over [settle_s, duration_s]
    'hold_radius_m': 0.1,  # low-frequency position (eta) within this distance of B ...
    'hold_heading_deg': 1.0,  # ... and heading within this of psi_B (the LP holds the heading exactly)
    'bracket': (0.5, 1.1),  # bisection starts from [0.5, 1.1] x the LP value (widened if needed)
    'resolution': 0.01,  # bisection stops when the bracket is narrower than this x the LP value
}
OBSERVER_VARIANTS: dict[str, float | None] = {  # observer.T_s (s) per variant: None = the scenario's own
    'matched': math.inf,  # the observer's bias model matched to the constant load: a random walk
    'configured': None,
}


def hold_scenario(sc: scenario.Scenario, direction_deg: float, load_n: float, observer_T_s: float | None,
                  lost_tug: int = 0) -> scenario.Scenario:
    """The ship at rest at B from t = 0 against a constant load of load_n (N) coming from
    direction_deg relative to the bow: the plant's bias b = R(psi_B) tau_env (NED), constant;
    observer.T_s set to observer_T_s (s) unless None; tug `lost_tug` (1..n) lost throughout."""
    if not (load_n >= 0.0 and math.isfinite(load_n)):
        raise ValueError(f'capability: load must be a finite number >= 0 N, got {load_n}')
    w = load_directions(np.radians([direction_deg]), np.array(sc['capability.load_point_m'], dtype=float))[0]
    b0 = R(math.radians(sc['ship.target_psi_deg'])) @ (load_n * w)  # the plant applies R^T(psi) b, eq. (1)
    changes: dict[str, Any] = dict(
        ship__start_xy_m=[float(x) for x in sc['ship.target_xy_m']], ship__start_psi_deg=sc['ship.target_psi_deg'],
        bias__T_s=[math.inf] * 3, bias__Psi=[0.0] * 3, bias__b0=[float(x) for x in b0],
        run__duration_s=VALIDATION['duration_s'])
    if observer_T_s is not None:
        changes['observer__T_s'] = [observer_T_s] * 3
    if lost_tug:
        changes.update(faults__tug_lost=int(lost_tug), faults__tug_lost_s=0.0,
                       faults__tug_back_s=VALIDATION['duration_s'])
    return sc.with_values(**changes)


def hold_run(sc: scenario.Scenario, direction_deg: float, load_n: float, observer_T_s: float | None,
             lost_tug: int = 0) -> dict[str, Any]:
    """One run: is B held (after settle_s) against the load? With what it measured."""
    from tugdp_sim import closed_loop
    run = closed_loop.simulate(hold_scenario(sc, direction_deg, load_n, observer_T_s, lost_tug))
    s = run.series
    B = core_build.target(run.scenario)
    late = s['t'] >= VALIDATION['settle_s'] - 1e-9
    dist = np.hypot(s['eta'][:, 0] - B[0], s['eta'][:, 1] - B[1])
    heading = np.degrees(np.abs(ssa_array(s['eta'][:, 2] - B[2])))
    b = s['b'][-1]
    b_hat = s['b_hat'][late].mean(axis=0)
    far = bool(dist[late].max() > VALIDATION['hold_radius_m'])
    turned = bool(heading[late].max() > VALIDATION['hold_heading_deg'])
    return {'load_n': load_n, 'held': not (far or turned),
            'failed_on': [name for name, bad in (('position', far), ('heading', turned)) if bad],
            'max_distance_m': float(dist[late].max()), 'mean_distance_m': float(dist[late].mean()),
            'max_heading_error_deg': float(heading[late].max()), 'mean_heading_error_deg': float(heading[late].mean()),
            'transient_max_distance_m': float(dist.max()),
            'b_hat_share': [float(e / t) if abs(t) > 1e-9 else None for e, t in zip(b_hat, b, strict=True)],
            'at_f_max_share': np.mean(s['saturated_high'][late], axis=0).tolist()}


def bisect(job: dict[str, Any]) -> dict[str, Any]:
    """Largest load held in one direction, by bisection from the bracket around the LP value
    (job: path, direction_deg, lp_n, observer_T_s, lost_tug). A single run at job['load_n'] if given."""
    sc = bundled.load(job['path'])
    runs: list[dict[str, Any]] = []

    def test(load: float) -> bool:
        r = hold_run(sc, job['direction_deg'], load, job['observer_T_s'], job['lost_tug'])
        runs.append(r)
        return bool(r['held'])

    if 'load_n' in job:
        test(job['load_n'])
        return {'held_n': None, 'failed_n': None, 'runs': runs}
    lp_n = job['lp_n']
    lo_f, hi_f = VALIDATION['bracket']
    lo, hi = lo_f * lp_n, hi_f * lp_n
    if not test(lo):
        lo, hi = 0.0, lo
    while test(hi):  # held above the LP's value: widen (capped, then reported as a lower bound)
        lo, hi = hi, hi * 1.25
        if hi > 2.0 * lp_n:
            return {'held_n': None, 'held_at_least_n': lo, 'failed_n': None, 'runs': runs}
    while hi - lo > VALIDATION['resolution'] * lp_n:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if test(mid) else (lo, mid)
    return {'held_n': lo, 'failed_n': hi, 'runs': runs}


def middle(values: list[float], degrees: list[float]) -> float | None:
    """The grid direction nearest the middle of the widest arc of positive values (deg), or None."""
    found = arcs(values, degrees)
    if not found:
        return None
    step = degrees[1] - degrees[0]
    a, b = max(found, key=lambda ab: (ab[1] - ab[0]) % 360.0)
    return float((a + step * round(((b - a) % 360.0) / 2.0 / step)) % 360.0)


def validate(sc: scenario.Scenario, lp: dict[str, Any], jobs: int) -> dict[str, Any]:
    """Bisection in every direction of VALIDATE_DEG for every observer variant, and per lost tug
    at the middle of its arc (matched observer), with two loads it cannot hold; on `jobs` processes.
    lp: the scenario's capability_lp.lp_result."""
    degrees = lp['directions_deg']
    intact = dict(zip(degrees, lp['intact_n'], strict=True))
    base = {'path': str(sc.path), 'lost_tug': 0}
    work: list[tuple[tuple[Any, ...], dict[str, Any]]] = [
        (('intact', float(d), v), {**base, 'direction_deg': float(d), 'lp_n': intact[float(d)], 'observer_T_s': T})
        for d in VALIDATE_DEG for v, T in OBSERVER_VARIANTS.items()]
    losses: dict[str, dict[str, Any]] = {}
    for k, values in lp['single_loss_n'].items():
        mid = middle(values, degrees)
        if mid is None:
            continue
        away = (mid + 180.0) % 360.0
        losses[k] = {'tug': int(k), 'direction_deg': mid, 'lp_n': values[degrees.index(mid)],
                     'zero_direction_deg': away, 'zero_direction_lp_n': values[degrees.index(away)],
                     'zero_direction_load_n': 0.1 * intact[away]}
        common = {**base, 'lost_tug': int(k), 'observer_T_s': OBSERVER_VARIANTS['matched']}
        work += [((k, 'matched'), {**common, 'direction_deg': mid, 'lp_n': losses[k]['lp_n']}),
                 ((k, 'zero_load'), {**common, 'direction_deg': mid, 'load_n': 0.0}),
                 ((k, 'zero_direction'), {**common, 'direction_deg': away, 'load_n': 0.1 * intact[away]})]
    t0 = time.monotonic()
    with Pool(max(1, jobs)) as pool:
        results = pool.map(bisect, [j for _, j in work], chunksize=1)
    rows: dict[float, dict[str, Any]] = {}
    for (tag, job), r in zip(work, results, strict=True):
        if tag[0] == 'intact':
            d = tag[1]
            row = rows.setdefault(d, {'direction_deg': d, 'lp_n': job['lp_n'],
                                      'lp_tugs_at_f_max': lp['intact_tugs_at_f_max'][degrees.index(d)]})
            row[tag[2]] = r
        else:
            losses[tag[0]][tag[1]] = r if tag[1] == 'matched' else r['runs'][0]
    return {'scenario': sc.name, 'seed': int(sc['run.seed']), 'protocol': VALIDATION,
            'observer_T_s': {'matched': 'inf', 'configured': list(sc['observer.T_s'])},
            'wall_s': time.monotonic() - t0, 'jobs': jobs, 'runs': sum(len(r['runs']) for r in results),
            'directions': list(rows.values()), 'single_loss': list(losses.values())}


def validation_report(v: dict[str, Any]) -> str:
    """The lines `capability --validate` prints: per direction, the LP value and the load each
    observer variant held (N)."""
    return '\n'.join(
        f'  {r["direction_deg"]:5g} deg: LP {r["lp_n"]:.3f} N, held ' + ', '.join(
            f'{k} {r[k]["held_n"] if r[k]["held_n"] is not None else float("nan"):.3f} N' for k in OBSERVER_VARIANTS)
        for r in v['directions'])


def warning(sc: scenario.Scenario) -> str | None:
    """A note when the validated scenario cannot be expected to reach the LP, or None."""
    if sc['smc.bias_feedforward']:
        return None
    return (f'note: {sc.name} has smc.bias_feedforward off, so the SMC alone must hold the load '
            '(expect far less than the LP)')
