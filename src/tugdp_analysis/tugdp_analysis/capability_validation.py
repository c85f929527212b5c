"""The time-domain validation of the LP capability (capability_validation.json), a DNV-ST-0111
level 3 analogue: in-process closed-loop runs holding B against a constant load (a constant
bias in the plant), the largest load held found by bisection per direction of VALIDATE_DEG and
observer variant, and per lost tug at the middle of its arc. Each bisection is a task on the
sweep layer (tugdp_analysis.sweep: local worker processes or a Dask cluster), stored as it
finishes, so an interrupted validation resumes without redoing a finished direction.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import sweep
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
                  lost_tug: int = 0, protocol: dict[str, Any] | None = None) -> scenario.Scenario:
    """The ship at rest at B from t = 0 against a constant load of load_n (N) coming from
    direction_deg relative to the bow: the plant's bias b = R(psi_B) tau_env (NED), constant;
    observer.T_s set to observer_T_s (s) unless None; tug `lost_tug` (1..n) lost throughout.
    protocol: the VALIDATION values to use (default VALIDATION)."""
    p = VALIDATION if protocol is None else protocol
    if not (load_n >= 0.0 and math.isfinite(load_n)):
        raise ValueError(f'capability: load must be a finite number >= 0 N, got {load_n}')
    w = load_directions(np.radians([direction_deg]), np.array(sc['capability.load_point_m'], dtype=float))[0]
    b0 = R(math.radians(sc['ship.target_psi_deg'])) @ (load_n * w)  # the plant applies R^T(psi) b, eq. (1)
    changes: dict[str, Any] = dict(
        ship__start_xy_m=[float(x) for x in sc['ship.target_xy_m']], ship__start_psi_deg=sc['ship.target_psi_deg'],
        bias__T_s=[math.inf] * 3, bias__Psi=[0.0] * 3, bias__b0=[float(x) for x in b0],
        run__duration_s=p['duration_s'])
    if observer_T_s is not None:
        changes['observer__T_s'] = [observer_T_s] * 3
    if lost_tug:
        changes.update(faults__tug_lost=int(lost_tug), faults__tug_lost_s=0.0,
                       faults__tug_back_s=p['duration_s'])
    return sc.with_values(**changes)


def hold_run(sc: scenario.Scenario, direction_deg: float, load_n: float, observer_T_s: float | None,
             lost_tug: int = 0, protocol: dict[str, Any] | None = None) -> dict[str, Any]:
    """One run: is B held (after settle_s) against the load? With what it measured."""
    from tugdp_sim import closed_loop
    p = VALIDATION if protocol is None else protocol
    run = closed_loop.simulate(hold_scenario(sc, direction_deg, load_n, observer_T_s, lost_tug, p))
    s = run.series
    B = core_build.target(run.scenario)
    late = s['t'] >= p['settle_s'] - 1e-9
    dist = np.hypot(s['eta'][:, 0] - B[0], s['eta'][:, 1] - B[1])
    heading = np.degrees(np.abs(ssa_array(s['eta'][:, 2] - B[2])))
    b = s['b'][-1]
    b_hat = s['b_hat'][late].mean(axis=0)
    far = bool(dist[late].max() > p['hold_radius_m'])
    turned = bool(heading[late].max() > p['hold_heading_deg'])
    return {'load_n': load_n, 'held': not (far or turned),
            'failed_on': [name for name, bad in (('position', far), ('heading', turned)) if bad],
            'max_distance_m': float(dist[late].max()), 'mean_distance_m': float(dist[late].mean()),
            'max_heading_error_deg': float(heading[late].max()), 'mean_heading_error_deg': float(heading[late].mean()),
            'transient_max_distance_m': float(dist.max()),
            'b_hat_share': [float(e / t) if abs(t) > 1e-9 else None for e, t in zip(b_hat, b, strict=True)],
            'at_f_max_share': np.mean(s['saturated_high'][late], axis=0).tolist()}


def bisect(job: dict[str, Any]) -> dict[str, Any]:
    """Largest load held in one direction, by bisection from the bracket around the LP value
    (job: path, direction_deg, lp_n, observer_T_s, lost_tug). A single run at job['load_n'] if given.
    The job may carry the complete scenario as text (`scenario`, scenario.dump; then `path` only
    names it: a worker on another machine needs the code, not the file) and the protocol
    (`protocol`, default VALIDATION)."""
    sc = scenario.load_text(job['scenario'], Path(job['path'])) if 'scenario' in job else bundled.load(job['path'])
    p = job.get('protocol', VALIDATION)
    runs: list[dict[str, Any]] = []

    def test(load: float) -> bool:
        r = hold_run(sc, job['direction_deg'], load, job['observer_T_s'], job['lost_tug'], p)
        runs.append(r)
        return bool(r['held'])

    if 'load_n' in job:
        test(job['load_n'])
        return {'held_n': None, 'failed_n': None, 'runs': runs}
    lp_n = job['lp_n']
    lo_f, hi_f = p['bracket']
    lo, hi = lo_f * lp_n, hi_f * lp_n
    if not test(lo):
        lo, hi = 0.0, lo
    while test(hi):  # held above the LP's value: widen (capped, then reported as a lower bound)
        lo, hi = hi, hi * 1.25
        if hi > 2.0 * lp_n:
            return {'held_n': None, 'held_at_least_n': lo, 'failed_n': None, 'runs': runs}
    while hi - lo > p['resolution'] * lp_n:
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


Work = list[tuple[str, tuple[Any, ...], dict[str, Any]]]  # (store key, tag, bisect's job)


def plan(sc: scenario.Scenario, lp: dict[str, Any]) -> tuple[Work, dict[str, dict[str, Any]]]:
    """The validation's jobs, each with its key (`intact-45-matched`, `loss-2-zero_load`) and tag,
    and the single-loss rows they fill (without their runs)."""
    degrees = lp['directions_deg']
    intact = dict(zip(degrees, lp['intact_n'], strict=True))
    base = {'path': str(sc.path), 'scenario': scenario.dump(sc), 'protocol': dict(VALIDATION), 'lost_tug': 0}
    work: Work = [
        (f'intact-{float(d):g}-{v}', ('intact', float(d), v),
         {**base, 'direction_deg': float(d), 'lp_n': intact[float(d)], 'observer_T_s': T})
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
        work += [(f'loss-{k}-matched', (k, 'matched'), {**common, 'direction_deg': mid, 'lp_n': losses[k]['lp_n']}),
                 (f'loss-{k}-zero_load', (k, 'zero_load'), {**common, 'direction_deg': mid, 'load_n': 0.0}),
                 (f'loss-{k}-zero_direction', (k, 'zero_direction'),
                  {**common, 'direction_deg': away, 'load_n': 0.1 * intact[away]})]
    return work, losses


def label(tag: tuple[Any, ...]) -> str:
    """How a failure names a job: its direction and case."""
    if tag[0] == 'intact':
        return f'direction {tag[1]:g} deg, {tag[2]} observer'
    return f'tug {tag[0]} lost, {tag[1]}'


def sweep_name(sc: scenario.Scenario) -> str:
    return f'capability-validation {sc.name}'


def validate(sc: scenario.Scenario, lp: dict[str, Any], jobs: int, store: Path, address: str | None = None,
             fresh: bool = False) -> dict[str, Any]:
    """Bisection in every direction of VALIDATE_DEG for every observer variant, and per lost tug
    at the middle of its arc (matched observer), with two loads it cannot hold: a task each on
    the sweep layer, on `jobs` local worker processes or the Dask scheduler at `address`,
    stored in `store` (SQLite) as each finishes (a later call resumes; fresh: start over).
    lp: the scenario's capability_lp.lp_result. A job that fails twice raises SweepError
    naming it (nothing is returned as if complete)."""
    work, losses = plan(sc, lp)
    used = {k: lp[k] for k in ('directions_deg', 'intact_n', 'single_loss_n')}
    fp = sweep.fingerprint(scenario.dump(sc), VALIDATION, OBSERVER_VARIANTS, used,
                           [(key, {k: v for k, v in job.items() if k not in ('path', 'scenario')})
                            for key, _, job in work])
    tasks = [sweep.Task(key, (job,), f'{key} ({label(tag)})') for key, tag, job in work]
    outcome = sweep.run(sweep_name(sc), bisect, tasks, store, fp, address=address, workers=max(1, jobs), fresh=fresh)
    results = sweep.complete(outcome, f'capability validation of {sc.name}', tasks, store)
    print(f'capability validation: {outcome.ran} jobs run, {outcome.resumed} from {store} ({outcome.engine})',
          file=sys.stderr)
    return assemble(sc, lp, work, losses, results, outcome.wall_s, jobs)


def assemble(sc: scenario.Scenario, lp: dict[str, Any], work: Work, losses: dict[str, dict[str, Any]],
             results: dict[str, Any], wall_s: float, jobs: int) -> dict[str, Any]:
    """capability_validation.json from every job's bisect result (key -> result)."""
    degrees = lp['directions_deg']
    rows: dict[float, dict[str, Any]] = {}
    for key, tag, job in work:
        r = results[key]
        if tag[0] == 'intact':
            d = tag[1]
            row = rows.setdefault(d, {'direction_deg': d, 'lp_n': job['lp_n'],
                                      'lp_tugs_at_f_max': lp['intact_tugs_at_f_max'][degrees.index(d)]})
            row[tag[2]] = r
        else:
            losses[tag[0]][tag[1]] = r if tag[1] == 'matched' else r['runs'][0]
    return {'scenario': sc.name, 'seed': int(sc['run.seed']), 'protocol': VALIDATION,
            'observer_T_s': {'matched': 'inf', 'configured': list(sc['observer.T_s'])},
            'wall_s': wall_s, 'jobs': jobs, 'runs': sum(len(results[key]['runs']) for key, _, _ in work),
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
