"""`scripts/tugdp capability [--scenario NAME] [--out DIR]`: the DP capability plot of the tugs.

For every environmental load direction (5 deg steps, the direction the load comes FROM,
relative to the bow, clockwise seen from above: 0 = from ahead, 90 = from starboard), the
largest steady load the tugs hold with 0 <= f_i <= f_max_i, an exact LP
(tugdp_core.capability): intact and with each single tug lost. The load acts at the point
`capability.load_point_m` of the scenario, which sets its yaw moment. Writes
DIR/capability.json and DIR/capability.png (default DIR: runs/capability) and prints the
worst direction and value of each case.

`--validate` also holds B in time-domain runs of the in-process closed loop against a
constant load (a constant bias in the plant) in VALIDATE_DEG, finding by bisection the
largest load held (VALIDATION below), and writes docs/data/capability*.json,
docs/figures/capability.png and docs/capability.md (default scenario: paper-feasible, whose
bias feedforward cancels the load). `--render-only` renders docs/capability.md from the
committed data and runs nothing.

`--fleet-search` searches, per tug count, the fleet of pushing-only tugs on the hull outline
(pushing along its inward normal, the scenario's f_max; default scenario fleet-tolerant) that
keeps the most capability after the worst single loss (tugdp_core.fleet: fewer than six tugs
never keep every direction), and writes docs/data/fleet.json, docs/figures/capability_fleet.png
(the capability plot of the scenario's own fleet) and docs/capability.md, or fleet.json and
capability.png in --out.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import jinja2
import matplotlib.pyplot as plt
import numpy as np

from tugdp_core import build as core_build
from tugdp_core import fleet, scenario
from tugdp_core.capability import capability, load_directions
from tugdp_core.maths import R, ssa_array
from tugdp_core.tugs import configuration_matrix
from tugdp_sim import bundled

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / 'docs' / 'capability.md'
LP_DATA = ROOT / 'docs' / 'data' / 'capability.json'
VALIDATION_DATA = ROOT / 'docs' / 'data' / 'capability_validation.json'
FIGURE = ROOT / 'docs' / 'figures' / 'capability.png'
FLEET_DATA = ROOT / 'docs' / 'data' / 'fleet.json'
FLEET_FIGURE = ROOT / 'docs' / 'figures' / 'capability_fleet.png'
FLEET_SCENARIO = 'fleet-tolerant'
FLEET_LOSS = 'fleet-tolerant-loss'  # its fault scenario, run for the doc
# The fleet search (tugdp_core.fleet): counts tried, contact points every spacing_m along the
# hull outline, random starts of the local search and their seed.
FLEET_SEARCH = {'counts': [4, 5, 6], 'spacing_m': 0.1, 'starts': 30, 'seed': 0}
STEP_DEG = 5.0
CONVENTION = ('direction the environmental load comes FROM, relative to the bow, clockwise seen from above '
              '(towards starboard): 0 deg = from ahead (pushes the ship astern), 90 deg = from starboard')
# The time-domain protocol (a DNV-ST-0111 level 3 analogue). Directions: the axes, every 30 deg,
# and the four LP minima of the bundled tug set (45, 135, 225, 315 deg).
VALIDATE_DEG = (0, 30, 45, 60, 90, 120, 135, 150, 180, 210, 225, 240, 270, 300, 315, 330)
VALIDATION = {
    'duration_s': 900.0,  # each run: the ship starts at rest at B with the load on from t = 0
    'settle_s': 600.0,  # the hold criterion is judged over [settle_s, duration_s]
    'hold_radius_m': 0.1,  # low-frequency position (eta) within this distance of B ...
    'hold_heading_deg': 1.0,  # ... and heading within this of psi_B (the LP holds the heading exactly)
    'bracket': (0.5, 1.1),  # bisection starts from [0.5, 1.1] x the LP value (widened if needed)
    'resolution': 0.01,  # bisection stops when the bracket is narrower than this x the LP value
}
OBSERVER_VARIANTS = {  # observer.T_s per variant: None = the scenario's own
    'matched': math.inf,  # the observer's bias model matched to the constant load: a random walk
    'configured': None,
}


# --- the LP ---------------------------------------------------------------------------------

def worst(values: np.ndarray, degrees: list[float]) -> dict[str, Any]:
    """The smallest value, every direction at which it occurs, and how many directions are zero."""
    lo = float(values.min())
    at = [d for d, v in zip(degrees, values, strict=True) if v <= lo + 1e-9]
    return {'value_n': lo, 'directions_deg': at, 'zero_directions': int(np.sum(values <= 1e-9))}


def lp_result(sc: scenario.Scenario) -> dict[str, Any]:
    """capability.json: the LP's capability per direction, intact and per single loss."""
    tugs = core_build.tugs(sc)
    cap = capability(tugs, np.array(sc['capability.load_point_m'], dtype=float), STEP_DEG)
    degrees = [STEP_DEG * k for k in range(cap.directions.size)]
    leaf = sc.leaves['capability.load_point_m']
    return {
        'scenario': sc.name,
        'direction_convention': CONVENTION,
        'directions_deg': degrees,
        'load_model': {
            'point_m': [float(x) for x in leaf.value],
            'frame': 'base_link_frd (x forward, y starboard)',
            'wrench': 'tau_env = F [-cos t, -sin t, -x_p sin t + y_p cos t] (N, N, N m), body FRD, '
                      't the direction it comes from, (x_p, y_p) the point it acts at: N = x_p Y - y_p X',
            'held_when': 'B f = -tau_env for some 0 <= f <= f_max (f_max_i = 0 for a lost tug)',
            'key': 'capability.load_point_m', 'source': leaf.source, 'reason': leaf.reason,
        },
        'tugs': {'contact_x_m': tugs.contact_x.tolist(), 'contact_y_m': tugs.contact_y.tolist(),
                 'push_angle_deg': np.degrees(tugs.push_angle).tolist(), 'f_max_n': tugs.f_max.tolist()},
        'intact_n': cap.intact.tolist(),
        'intact_tugs_at_f_max': [list(t) for t in cap.limiting],
        'single_loss_n': {str(k): v.tolist() for k, v in cap.single_loss.items()},
        'worst_single_loss_n': cap.worst_single_loss.tolist(),
        'worst': {'intact': worst(cap.intact, degrees),
                  'single_loss': {str(k): worst(v, degrees) for k, v in cap.single_loss.items()},
                  'worst_single_loss': worst(cap.worst_single_loss, degrees)},
    }


def arcs(values: list[float], degrees: list[float]) -> list[tuple[float, float]]:
    """The runs of directions with a positive value, as (first, last) in degrees, cyclically."""
    pos = [v > 1e-9 for v in values]
    if all(pos):
        return [(degrees[0], degrees[-1])]
    start = pos.index(False)  # walk from a zero so no run is split at 0 deg
    out: list[tuple[float, float]] = []
    first = None
    for j in range(1, len(pos) + 1):
        i = (start + j) % len(pos)
        if pos[i] and first is None:
            first = degrees[i]
        if first is not None and (not pos[i] or j == len(pos)):
            out.append((first, degrees[(i - 1) % len(pos)]))
            first = None
    return out


def plot(lp: dict[str, Any], path: Path, validation: dict[str, Any] | None = None) -> None:
    """Polar capability plot in the DP style: north up = from ahead, clockwise; every case."""
    theta = np.radians(np.array(lp['directions_deg'] + [lp['directions_deg'][0]]))
    fig = plt.figure(figsize=(7.5, 8.4))
    ax = fig.add_subplot(projection='polar')
    ax.set_theta_zero_location('N')
    ax.set_theta_direction(-1)
    ax.plot(theta, lp['intact_n'] + lp['intact_n'][:1], color='black', lw=2.0, label='intact', zorder=3)
    styles = ('--', '-.', ':', (0, (5, 1, 1, 1, 1, 1)))
    colour = {}
    for j, (k, v) in enumerate(lp['single_loss_n'].items()):
        line, = ax.plot(theta, v + v[:1], ls=styles[j % len(styles)], lw=1.6, label=f'tug {k} lost')
        colour[k] = line.get_color()
        ax.fill(theta, v + v[:1], color=colour[k], alpha=0.08)
    if validation is not None:
        for name, marker in (('matched', 'o'), ('configured', 'x')):
            rows = [r for r in validation['directions'] if r[name]['held_n'] is not None]
            ax.plot(np.radians([r['direction_deg'] for r in rows]), [r[name]['held_n'] for r in rows], marker,
                    ls='none', color='tab:red' if name == 'matched' else 'tab:gray', ms=5,
                    label=f'time domain ({"observer bias model matched" if name == "matched" else "as configured"})')
        for r in validation['single_loss']:
            ax.plot(np.radians(r['direction_deg']), held_value(r['matched']), 'D', ms=6, mfc='none', zorder=4,
                    color=colour[str(r['tug'])], label=f'time domain, tug {r["tug"]} lost (matched)')
    ax.set_rlabel_position(100)
    ax.set_xticks(np.radians(np.arange(0, 360, 30)))
    ax.grid(alpha=0.4)
    ax.set_title(f'DP capability, scenario {lp["scenario"]}: largest steady load held (N)\n'
                 'angle = direction the load comes FROM, relative to the bow (0 = ahead, 90 = starboard)',
                 fontsize=10)
    ax.legend(loc='upper center', bbox_to_anchor=(0.5, -0.05), fontsize=8, ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)


def report(lp: dict[str, Any]) -> str:
    """The lines `capability` prints: the worst direction and value of every case."""
    def dirs(ds: list[float]) -> str:
        return ', '.join(f'{d:g}' for d in ds) + ' deg'
    w = lp['worst']
    n = len(lp['directions_deg'])
    lines = [f'capability of {lp["scenario"]} ({n} directions, load coming from, relative to the bow; '
             f'load point {lp["load_model"]["point_m"]} m):',
             f'  intact: worst {w["intact"]["value_n"]:.3f} N from {dirs(w["intact"]["directions_deg"])} (tugs '
             + '; '.join(', '.join(map(str, lp['intact_tugs_at_f_max'][lp['directions_deg'].index(d)]))
                         for d in w['intact']['directions_deg']) + ' at f_max)']
    for k, c in w['single_loss'].items():
        on = arcs(lp['single_loss_n'][k], lp['directions_deg'])
        lines.append(f'  tug {k} lost: worst {c["value_n"]:.3f} N; zero in {c["zero_directions"]} of {n} directions; '
                     f'positive only from ' + ', '.join(f'{a:g}-{b:g} deg' for a, b in on))
    c = w['worst_single_loss']
    lines.append(f'  worst single loss: {c["value_n"]:.3f} N; zero in {c["zero_directions"]} of {n} directions')
    return '\n'.join(lines)


# --- the smallest single-loss tolerant fleet --------------------------------------------------

def loss_run(name: str) -> dict[str, Any]:
    """A tug-loss scenario in process: final errors and the consequence levels' seconds
    (OK, WARN, ERROR) before and from its loss."""
    from tugdp_sim import closed_loop, metrics
    sc = bundled.load(name)
    run = closed_loop.simulate(sc)
    s, h = run.series, float(sc['run.control_period_s'])
    m = metrics.compute(s, sc)
    t0 = float(sc['faults.tug_lost_s'])
    before, level = s['t'] < t0, s['consequence_level']
    return {'scenario': name, 'tugs': int(s['f'].shape[1]), 'lost': int(sc['faults.tug_lost']), 'lost_s': t0,
            'final_position_error_m': m['final_position_error_m'],
            'final_heading_error_deg': m['final_heading_error_deg'],
            'before_s': [float(np.sum(level[before] == k) * h) for k in (0, 1, 2)],
            'after_s': [float(np.sum(level[~before] == k) * h) for k in (0, 1, 2)],
            'warn_share_before': float(np.mean(level[before] == 1))}


def loss_runs(name: str) -> dict[str, Any]:
    """The fleet's fault scenario beside the four-tug fleet's."""
    return {'seed': int(bundled.load(name)['run.seed']), 'fleet': loss_run(name), 'four': loss_run('tug-loss')}


def fleet_result(sc: scenario.Scenario, search: dict[str, Any] | None = None, run_loss: bool = True) -> dict[str, Any]:
    """fleet.json: per tug count, the most tolerant fleet the search found on the hull outline
    (tugs with the scenario's f_max, its load point), and the LP of the scenario's own fleet."""
    cfg = dict(FLEET_SEARCH if search is None else search)
    limits = sorted({float(x) for x in sc["tugs.f_max_n"]})
    if len(limits) != 1:
        raise ValueError(f'{sc.path}: tugs.f_max_n = {sc["tugs.f_max_n"]}: the fleet search needs one f_max for '
                         'every tug')
    cand = fleet.candidates(float(cfg['spacing_m']))
    w = fleet.load_wrenches(np.array(sc['capability.load_point_m'], dtype=float), STEP_DEG)
    rows = []
    for n in cfg['counts']:
        t0 = time.monotonic()
        found = fleet.search(int(n), cand, limits[0], w, starts=int(cfg['starts']), seed=int(cfg['seed']))
        rows.append({'tugs': found.n, 'covered': found.covered, 'cases': found.cases, 'worst_n': found.worst_n,
                     'tolerant': found.worst_n > 0.0, 'evaluations': found.evaluations,
                     'wall_s': time.monotonic() - t0,
                     'fleet': [{'edge': cand.edge[i], 'x_m': float(cand.x[i]), 'y_m': float(cand.y[i]),
                                'push_angle_deg': float(np.degrees(cand.alpha[i]))} for i in found.index]})
    tolerant = [r['tugs'] for r in rows if r['tolerant']]
    return {'scenario': sc.name, 'f_max_n': limits[0], 'search': cfg, 'candidates': int(cand.x.size),
            'runs': loss_runs(FLEET_LOSS) if run_loss else None,
            'hull': {'length_m': fleet.HULL_L_M, 'beam_m': fleet.HULL_B_M, 'outline_m': fleet.hull_outline().tolist()},
            'lower_bound': fleet.LOWER_BOUND, 'counts': rows, 'minimum_found': min(tolerant) if tolerant else None,
            'lp': lp_result(sc)}


def fleet_report(fr: dict[str, Any]) -> str:
    lines = [f'fleet search on the {fr["hull"]["length_m"]:g} m hull ({fr["candidates"]} contact points, pushing along '
             f'the inward normal, f_max {fr["f_max_n"]:g} N, {fr["search"]["starts"]} starts per count):']
    for r in fr['counts']:
        lines.append(f'  {r["tugs"]} tugs: worst single-loss capability {r["worst_n"]:.4f} N, '
                     f'{r["covered"]} of {r["cases"]} (loss, direction) cases > 0 '
                     f'({"tolerant" if r["tolerant"] else "not tolerant"}; {r["evaluations"]} fleets, '
                     f'{r["wall_s"]:.0f} s)')
    lines.append(f'  smallest tolerant fleet found: {fr["minimum_found"]} tugs (no fleet of fewer than '
                 f'{fr["lower_bound"]} can be, tugdp_core.fleet)')
    w = fr['lp']['worst']
    lines.append(f'  scenario {fr["scenario"]}: intact worst {w["intact"]["value_n"]:.4f} N, worst single loss '
                 f'{w["worst_single_loss"]["value_n"]:.4f} N')
    return '\n'.join(lines)


# --- the time-domain validation --------------------------------------------------------------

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
    at the middle of its arc (matched observer), with two loads it cannot hold; on `jobs` processes."""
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


# --- the document ----------------------------------------------------------------------------

TEMPLATE = r"""<!-- Generated by `scripts/tugdp capability --validate` (or `--render-only` from
docs/data/capability.json and docs/data/capability_validation.json; the fleet section from
docs/data/fleet.json, by `--fleet-search`); edit src/tugdp_analysis/tugdp_analysis/capability.py, not this file. -->
# DP capability of the pushing tugs

A DP capability plot (DNV-ST-0111, IMCA M140) gives, per direction of the environment, the
largest steady load the actuators hold, intact and after each worst-case failure. Here the
actuators are the {{ n_tugs|words }} pushing-only tugs of scenario `{{ lp.scenario }}`
(0 <= f_i <= f_max_i = {{ fmax }} N), and the answer is computed twice: by a linear program
(`scripts/tugdp capability`, the analogue of DNV's level 1) and by bisection over time-domain
runs of the closed loop holding B (`scripts/tugdp capability --validate`, the analogue of
level 3). Every number below is read from docs/data/capability.json and
docs/data/capability_validation.json.

![capability plot: LP intact and per lost tug, time-domain points](figures/capability.png)

## Load model and convention

Directions are those the load comes **from**, relative to the bow, clockwise seen from above:
0 deg is from ahead (the load pushes the ship astern), 90 deg from starboard. A load of
magnitude F from direction t acts at the point (x_p, y_p) = ({{ point[0]|num }}, {{ point[1]|num }}) m of the hull
(body FRD; `capability.load_point_m`, {{ lp.load_model.source }}: {{ lp.load_model.reason }}). In the body frame it is

    tau_env = F [-cos t, -sin t, -x_p sin t + y_p cos t]    (X in N, Y in N, N in N m; N = x_p Y - y_p X)

and the tugs hold it when B f = -tau_env for some 0 <= f <= f_max (eq. 6; a lost tug has
f_max = 0). The capability is the largest such F. `tugdp_core.capability` solves this LP
exactly for every direction at once: F is the distance from the origin along -tau_env to the
boundary of the zonotope {B f : 0 <= f <= f_max}, whose facets are normal to pairs of tug
columns. tests/test_capability.py checks it against `scipy.optimize.linprog` in every
direction, intact and after each loss, for this tug set and for random ones.

## The LP, intact and after each single loss

| case | worst (N) | from (deg) | best (N) | directions with capability > 0 | directions with none |
| --- | --- | --- | --- | --- | --- |
{% for row in lp_rows %}
{{ row }}
{% endfor %}

Intact, the tugs hold at least {{ lp.worst.intact.value_n|f3 }} N from every direction{% if weakest_single %}.
In the weakest directions ({{ lp.worst.intact.directions_deg|map('num')|join(', ') }} deg) the capability is one tug's
f_max: the tug pushing along the load (tug {{ weakest_tugs }} respectively) is at its limit and the others
cannot add to it without a cross component that must be cancelled{% endif %}.

**The structural result.** Pushing-only tugs hold loads from every direction only if their push
wrenches positively span the wrench space (X, Y, N), i.e. every wrench is a non-negative
combination of them. That takes at least four vectors in R^3, since three span at most a pointed
cone{{ ', and four tugs are exactly that minimum' if n_tugs == 4 else '' }}. After any single loss the
remaining {{ (n_tugs - 1)|words }} columns of B{{ ' (of rank 3, as here)' if loss_rank3 else '' }} generate a pointed
cone; the load wrenches of all
directions lie in one plane through the origin (tau_env is linear in (cos t, sin t)), and a pointed
cone meets a plane in a sector narrower than 180 deg. So after a loss the ship holds loads from an arc
of less than half the compass and none at all from the rest. Here the arcs hold
{{ positive_counts }}, and {{ survive }}.
A fifth tug lets some losses keep every direction (tests/test_capability.py checks a five-tug set
that does after losing its fifth), but no five tugs survive every single loss: that takes six
(below).
{% if fl %}

## The smallest fleet that survives any single tug loss

From docs/data/fleet.json (`scripts/tugdp capability --fleet-search`). A fleet is
**single-loss tolerant** when after losing any one tug the others still hold a non-zero load from
every one of the {{ n_dirs }} directions (the LP above, load point
({{ fl.lp.load_model.point_m|map('num')|join(', ') }}) m).

**Fewer than six cannot be, on any hull.** The load wrenches of all directions span a plane P
through the origin. If the tugs' cone holds P, every half-space {c'x > 0} whose normal c is not
normal to P holds a tug column (write a p of P with c'p > 0 as a non-negative combination of
columns: some column has c'b_i > 0). Surviving any single loss, each such half-space holds at
least two columns. A fleet that controls the heading has B of rank 3, so some column b_1 lies
off P and some b_2 is not parallel to it; c = b_1 x b_2 is not normal to P (P would be
span(b_1, b_2), which holds b_1). b_1 and b_2 lie on c'x = 0, at least two columns lie in c'x > 0
and two more in c'x < 0: n >= 2 + 2 + 2 = 6. (Without the plane, the same count shows that vectors
of R^3 that still positively span after any one is removed number at least 6.) So four tugs
lose directions after every loss (shown above), and five tugs always leave some loss that does.

**The search.** Contact points every {{ fl.search.spacing_m|num }} m along the outline of the
{{ fl.hull.length_m|num }} m hull ({{ fl.hull.beam_m|num }} m beam, transom stern, bow tapering from
{{ (fl.hull.outline_m[1][0])|num }} m forward: {{ fl.candidates }} points, none at a corner), each tug
pushing along the inward normal: a tug's fendered bow pushes perpendicular to the hull (at an angle it
would slide), with f_max = {{ fl.f_max_n|num }} N each. Per count, a local search from
{{ fl.search.starts }} random fleets (seed {{ fl.search.seed }}) moves one tug at a time to the point
that most raises, in order, the number of (lost tug, direction) cases with capability > 0, the worst
single-loss capability and its mean over directions (`tugdp_core.fleet.search`; its single-loss LP equals
`capability.max_load`, and tests/test_fleet.py checks the found fleet with `scipy.optimize.linprog`).

| tugs | worst single-loss capability (N) | (loss, direction) cases with capability > 0 | tolerant | fleets evaluated |
| --- | --- | --- | --- | --- |
{% for row in fleet_count_rows %}
{{ row }}
{% endfor %}

{% if fl.minimum_found %}
The smallest tolerant fleet found has {{ fl.minimum_found|words }} tugs
{{- ', the lower bound: six is the minimum' if fl.minimum_found == fl.lower_bound else '' }}.
For fewer, the search's best keeps some (loss, direction) case at zero, as the bound says it must.
{% else %}
The search found no tolerant fleet up to {{ fl.counts[-1].tugs }} tugs.
{% endif %}
Scenario `{{ fl.scenario }}` is that fleet:

| tug | edge | x (m) | y (m) | push angle (deg) |
| --- | --- | --- | --- | --- |
{% for row in fleet_tug_rows %}
{{ row }}
{% endfor %}

![capability plot of the tolerant fleet: intact and per lost tug](figures/capability_fleet.png)

| case | worst (N) | from (deg) | best (N) | directions with capability > 0 | directions with none |
| --- | --- | --- | --- | --- | --- |
{% for row in fleet_rows %}
{{ row }}
{% endfor %}

The LP proof: after the loss of any one tug the fleet still holds at least
{{ fl.lp.worst.worst_single_loss.value_n|f3 }} N from every direction (tug {{ fleet_worst_tug }} is the worst to
lose: {{ fleet_worst_tug_n|f3 }} N at worst). `fleet-tolerant-loss` loses it mid-run
(tests/test_fleet.py runs it).
{% if fl.runs %}

**Losing it in the time domain** (in-process, seed {{ fl.runs.seed }}; the four-tug fleet's `tug-loss`
beside it, which loses its tug 1 at {{ fl.runs.four.lost_s|num }} s and gets it back at {{ four_back_s|num }} s):

{% for row in fleet_run_rows %}
{{ row }}
{% endfor %}

The six tugs berth the ship within {{ fl.runs.fleet.final_position_error_m|mm }} of B after losing their
worst tug for good. Until the loss the consequence analysis says OK at every step, where the four-tug
fleet warns at {{ pct(fl.runs.four.warn_share_before) }} of its steps before its loss (a single loss would lose
position).
After the loss five tugs are left, and no five tugs are single-loss tolerant, so it warns for most of the
rest ({{ fl.runs.fleet.after_s[1]|round(1) }} s): the fleet as it is still holds the load (never ERROR), but a
second loss might not.
{% endif %}
{% endif %}

## Time-domain validation

Scenario `{{ v.scenario }}` (bias feedforward on, so the SMC asks the allocator for -b_hat
on top of its feedback), seed {{ v.seed }}. Each run starts with the ship at rest at B with a constant
load from t = 0 (`bias.T_s` = inf, `bias.Psi` = 0, `bias.b0` = R(psi_B) tau_env in NED, since the
plant applies R^T(psi) b, eq. 1); the scenario's waves and sensor noise stay on. B counts as
**held** when over {{ p.settle_s|num }} to {{ p.duration_s|num }} s the low-frequency position stays within
{{ p.hold_radius_m|num }} m of B and the heading within {{ p.hold_heading_deg|num }} deg of psi_B. The heading
bound is ours: the LP holds the heading exactly, and without a bound a yaw-moment deficit would be absorbed by
turning the ship, which changes the load's relative direction. The wave-frequency motion is not
counted: the observer filters it out on purpose and no tug force acts on it. Bisection starts from
[{{ p.bracket[0] }}, {{ p.bracket[1] }}] x the LP value (widened if an end is wrong) and stops when the bracket is
narrower than {{ pct(p.resolution) }} of the LP value; the tables give the largest load held (a load at most
{{ pct(p.resolution) }} of the LP value larger failed). Two observer variants:

- **matched**: the observer's bias model matched to the constant load (`observer.T_s` = inf, a
  random walk, so the bias estimate has integral action; 1/T < K3/K4 still holds);
- **as configured**: `observer.T_s` = {{ v.observer_T_s.configured|map('num')|join(', ') }} s, the scenario's own value.

"Fails on" names the criterion the smallest failing load broke.

{% for row in validation_rows %}
{{ row }}
{% endfor %}

{% if worst_dev.matched <= 0.10 %}
Matched, the time domain and the LP agree within {{ pct(worst_dev.matched) }} in every direction (the target is 10 %);
{% else %}
Matched, the time domain and the LP differ by up to {{ pct(worst_dev.matched) }}
(from {{ worst_dev_dir.matched|num }} deg), outside the 10 % target;
{% endif %}
the time domain holds {{ pct(mean_ratio.matched) }} of the LP's value on average. As configured, it holds
{{ pct(min_ratio.configured) }} to {{ pct(max_ratio.configured) }} of it. The validation took
{{ v.wall_s|round|int }} s on {{ v.jobs }} processes ({{ v.runs }} runs of {{ p.duration_s|num }} s).

### After a single loss

Per lost tug (matched observer): the bisection at the middle of its arc, and two loads it cannot
hold: none at all, and {{ pct(0.1) }} of the intact capability from the opposite direction, where the LP gives 0.

{% for row in loss_rows %}
{{ row }}
{% endfor %}

With a tug lost the ship
{{ 'cannot hold B even without any load' if not any_zero_held else 'holds B without load in some cases' }}:
zero wrench is the vertex of the remaining tugs' cone, and the feedback needs corrections in every
direction around it, most of which the remaining tugs cannot push: the ship ends up off B (up to
{{ zero_load_worst.distance|f3 }} m and {{ zero_load_worst.heading|round(1) }} deg after {{ p.settle_s|num }} s).
The load from outside the arc pushes it away (up to
{{ zero_dir_worst.distance|round(1) }} m, {{ zero_dir_worst.heading|round|int }} deg).

### Where and why LP and time domain differ

- **Matched, where the position limits** ({{ position_limited }} deg; held/LP {{ position_ratios }}):
  the load is switched on at t = 0 while the bias estimate is still 0, so the ship is first
  pushed off (up to {{ transient_at_held|f3 }} m at the largest loads held) and must come back with only
  the margin between the load and the tugs' limit. Close to the limit that return is slow:
{% if slow %}
  from {{ slow.direction|num }} deg, {{ pct(slow.ratio) }} of the LP value pushed the ship
  {{ slow.transient|f3 }} m off, and it was still {{ slow.late|f3 }} m off B after {{ p.settle_s|num }} s.
{% endif %}
  The feedback on noisy estimates also needs some thrust beyond the mean, which f_max clips.
{% if heading_limited %}
- **Matched, where the heading limits** ({{ heading_limited }} deg; held/LP {{ heading_ratios }}): the
  position stays within {{ heading_limited_distance|mm }} of B, but at the largest load held the limiting tug
  is at f_max {{ heading_limited_saturation }} of the time. Each time it clips, the feedback's yaw
  corrections are cut and the heading wanders (up to {{ heading_limited_heading|round(2) }} deg, mean
  {{ heading_limited_mean|round(2) }} deg): the margin the noisy feedback needs is the difference.
{% endif %}
- **As configured, far below the LP: the controller's steady offset.** With `observer.T_s` =
  {{ v.observer_T_s.configured[0]|num }} s the observer's bias model decays, so under a constant load the bias
  estimate settles short of it ({{ share_text }} at the largest loads held). The SMC has no
  integral action and makes up the rest from a steady pose error through its stiffness
  M G Lambda, which is smallest in surge (Lambda = {{ lam|map('num')|join(', ') }} 1/s). The criteria bind on
  that offset before the tugs saturate (no tug at f_max more than {{ configured_saturation }} of the
  time at the largest loads held): from ahead and astern the mean distance from B at the
  largest load held is {{ configured_offset_ahead|mm }} (of the {{ p.hold_radius_m|num }} m allowed); from elsewhere the
  heading offset reaches the {{ p.hold_heading_deg|num }} deg bound (mean heading error {{ configured_heading_text }}).
  This is a property of the controller as tuned, not of the tugs.
"""


RUN_HEADER = ('| run | tugs | lost at (s) | final position error (m) | final heading error (deg) '
              '| consequence before the loss: OK / WARN / ERROR (s) | after it: OK / WARN / ERROR (s) |\n'
              + '| --- ' * 7 + '|')
WORDS = ('zero', 'one', 'two', 'three', 'four', 'five', 'six', 'seven', 'eight', 'nine', 'ten')
VALIDATION_HEADER = ('| from (deg) | LP (N) | LP: tugs at f_max | held, matched (N) | / LP | fails on '
                     '| held, as configured (N) | / LP | fails on |\n' + '| --- ' * 9 + '|')
LOSS_HEADER = ('| tug lost | from (deg) | LP (N) | held (N) | / LP | no load: max distance (m), heading (deg) '
               '| from (deg), load (N): max distance (m), heading (deg) |\n' + '| --- ' * 7 + '|')


def pct(x: float) -> str:
    return f'{100 * x:.1f} %'


def span(xs: list[float], fmt: Any = pct) -> str:
    """'a' if every value prints the same, else 'a to b'."""
    lo, hi = fmt(min(xs)), fmt(max(xs))
    return lo if lo == hi else f'{lo} to {hi}'


def rows_lp(lp: dict[str, Any]) -> list[str]:
    """The LP table: intact, each single loss, and the worst per direction."""
    degrees, n = lp['directions_deg'], len(lp['directions_deg'])

    def arc_text(values: list[float]) -> str:
        found = arcs(values, degrees)
        if all(x > 1e-9 for x in values):
            return 'all'
        return 'none' if not found else ', '.join(f'{a:g}-{b:g} deg' for a, b in found)

    def row(case: str, values: list[float], w: dict[str, Any]) -> str:
        at = (f'the {w["zero_directions"]} with none' if w['zero_directions'] > 3
              else ', '.join(f'{d:g}' for d in w['directions_deg']))
        return (f'| {case} | {w["value_n"]:.3f} | {at} | {max(values):.3f} | {arc_text(values)} '
                f'| {w["zero_directions"]} of {n} |')

    out = [row('intact', lp['intact_n'], lp['worst']['intact'])]
    out += [row(f'tug {k} lost', v, lp['worst']['single_loss'][k]) for k, v in lp['single_loss_n'].items()]
    out.append(row('worst single loss per direction', lp['worst_single_loss_n'], lp['worst']['worst_single_loss']))
    return out


def held_value(r: dict[str, Any]) -> float:
    return float(r['held_at_least_n'] if r['held_n'] is None else r['held_n'])


def largest_held(r: dict[str, Any]) -> dict[str, Any] | None:
    held = [x for x in r['runs'] if x['held']]
    return max(held, key=lambda x: x['load_n']) if held else None


def smallest_failed(r: dict[str, Any]) -> dict[str, Any] | None:
    failed = [x for x in r['runs'] if not x['held']]
    return min(failed, key=lambda x: x['load_n']) if failed else None


def fails_on(r: dict[str, Any]) -> str:
    f = smallest_failed(r)
    return ' and '.join(f['failed_on']) if f else 'nothing up to 2x the LP'


def render(lp: dict[str, Any], v: dict[str, Any], fl: dict[str, Any] | None = None) -> str:
    """docs/capability.md from the LP and validation data (and the fleet search's, by default
    docs/data/fleet.json when it exists), checked against the scenarios now."""
    if fl is None and FLEET_DATA.is_file():
        fl = json.loads(FLEET_DATA.read_text())
    fleet_context: dict[str, Any] = {}
    if fl is not None:
        fresh_fleet = lp_result(bundled.load(fl['scenario']))
        for key in ('directions_deg', 'intact_n', 'single_loss_n', 'load_model', 'tugs'):
            if fresh_fleet[key] != fl['lp'][key]:
                raise ValueError(f'{FLEET_DATA}: {key} differs from the LP of scenario {fl["scenario"]} now; '
                                 'rerun scripts/tugdp capability --fleet-search')
        t = fl['lp']['tugs']
        edges = [fleet.edge_of(x, y, math.radians(a)) or 'off the outline' for x, y, a in zip(
            t['contact_x_m'], t['contact_y_m'], t['push_angle_deg'], strict=True)]
        per_loss = {k: c['value_n'] for k, c in fl['lp']['worst']['single_loss'].items()}
        worst_tug = min(per_loss, key=lambda k: per_loss[k])
        fleet_context = {
            'fleet_tug_rows': [f'| {i + 1} | {e} | {x:.3f} | {y:.3f} | {a:.1f} |' for i, (e, x, y, a) in enumerate(zip(
                edges, t['contact_x_m'], t['contact_y_m'], t['push_angle_deg'], strict=True))],
            'fleet_count_rows': [f'| {r["tugs"]} | {r["worst_n"]:.4f} | {r["covered"]} of {r["cases"]} | '
                                 f'{"yes" if r["tolerant"] else "no"} | {r["evaluations"]} |' for r in fl['counts']],
            'fleet_run_rows': [RUN_HEADER] + [
                f'| `{r["scenario"]}` | {r["tugs"]} | {r["lost_s"]:g} | {r["final_position_error_m"]:.4f} | '
                f'{r["final_heading_error_deg"]:.3f} | ' + ' / '.join(f'{x:.1f}' for x in r['before_s']) + ' | '
                + ' / '.join(f'{x:.1f}' for x in r['after_s']) + ' |'
                for r in ((fl['runs']['fleet'], fl['runs']['four']) if fl.get('runs') else ())],
            'fleet_rows': rows_lp(fl['lp']),
            'four_back_s': bundled.load(fl['runs']['four']['scenario'])['faults.tug_back_s'] if fl.get('runs') else 0,
            'fleet_worst_tug': worst_tug, 'fleet_worst_tug_n': per_loss[worst_tug]}
    sc = bundled.load(v['scenario'])
    fresh = lp_result(sc)
    for key in ('directions_deg', 'intact_n', 'single_loss_n', 'load_model', 'tugs'):
        if fresh[key] != lp[key]:
            raise ValueError(f'{LP_DATA}: {key} differs from the LP of scenario {sc.name} now; '
                             'rerun scripts/tugdp capability --validate')
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    env.filters.update(num=lambda x: f'{float(x):g}', f3=lambda x: f'{float(x):.3f}',
                       mm=lambda x: f'{1000 * float(x):.0f} mm',
                       words=lambda n: WORDS[n] if 0 <= n < len(WORDS) else str(n))
    degrees, n = lp['directions_deg'], len(lp['directions_deg'])
    rows = v['directions']
    ratio = {k: [held_value(r[k]) / r['lp_n'] for r in rows] for k in OBSERVER_VARIANTS}
    dev = {k: [abs(x - 1.0) for x in ratio[k]] for k in OBSERVER_VARIANTS}
    validation_rows = [VALIDATION_HEADER] + [
        f'| {r["direction_deg"]:g} | {r["lp_n"]:.3f} | {", ".join(map(str, r["lp_tugs_at_f_max"]))} | '
        + ' | '.join(f'{"&ge; " if r[k]["held_n"] is None else ""}{held_value(r[k]):.3f} | '
                     f'{held_value(r[k]) / r["lp_n"]:.3f} | {fails_on(r[k])}' for k in OBSERVER_VARIANTS) + ' |'
        for r in rows]
    loss_rows = [LOSS_HEADER]
    for r in v['single_loss']:
        z, a = r['zero_load'], r['zero_direction']
        loss_rows.append(
            f'| {r["tug"]} | {r["direction_deg"]:g} | {r["lp_n"]:.3f} | {held_value(r["matched"]):.3f} | '
            f'{held_value(r["matched"]) / r["lp_n"]:.3f} | '
            f'{z["max_distance_m"]:.3f}, {z["max_heading_error_deg"]:.1f} | '
            f'{r["zero_direction_deg"]:g}, {r["zero_direction_load_n"]:.3f}: {a["max_distance_m"]:.2f}, '
            f'{a["max_heading_error_deg"]:.0f} |')
    matched_fail = {r['direction_deg']: smallest_failed(r['matched']) for r in rows}
    by_heading = [r for r in rows if matched_fail[r['direction_deg']] and
                  matched_fail[r['direction_deg']]['failed_on'] == ['heading']]
    by_position = [r for r in rows if r not in by_heading]
    at_held = {r['direction_deg']: largest_held(r['matched']) for r in rows}

    def listing(rs: list[dict[str, Any]]) -> str:
        return ', '.join(f'{r["direction_deg"]:g}' for r in rs)

    def ratios(rs: list[dict[str, Any]]) -> str:
        return span([held_value(r['matched']) / r['lp_n'] for r in rs])

    slow_rows = [(r, x) for r in by_position for x in r['matched']['runs']
                 if not x['held'] and x['load_n'] < r['lp_n'] and 'position' in x['failed_on']]
    slow_r, slow_x = max(slow_rows, key=lambda rx: rx[1]['load_n'] / rx[0]['lp_n']) if slow_rows else (None, None)
    slow = ({'direction': slow_r['direction_deg'], 'ratio': slow_x['load_n'] / slow_r['lp_n'],
             'transient': slow_x['transient_max_distance_m'], 'late': slow_x['max_distance_m']} if slow_r else None)
    heading_runs = [at_held[r['direction_deg']] for r in by_heading if at_held[r['direction_deg']]]
    limiting = [r['lp_tugs_at_f_max'] for r in by_heading]
    saturation = [max(x['at_f_max_share'][t - 1] for t in tugs) for x, tugs in zip(heading_runs, limiting, strict=True)]
    conf_held = [largest_held(r['configured']) for r in rows]
    shares = [s for x in conf_held if x for s in x['b_hat_share'] if s is not None]
    ahead = [x['mean_distance_m'] for r, x in zip(rows, conf_held, strict=True)
             if x and r['direction_deg'] % 180.0 == 0.0]
    conf_heading = [x['mean_heading_error_deg'] for r, x in zip(rows, conf_held, strict=True)
                    if x and r['direction_deg'] % 180.0 != 0.0]
    losses = v['single_loss']
    survive = n - lp['worst']['worst_single_loss']['zero_directions']
    weakest = [lp['intact_tugs_at_f_max'][degrees.index(d)] for d in lp['worst']['intact']['directions_deg']]
    worst_n = lp['worst']['intact']['value_n']
    t = lp['tugs']
    B = configuration_matrix(np.array(t['contact_x_m']), np.array(t['contact_y_m']), np.radians(t['push_angle_deg']))
    loss_rank3 = all(np.linalg.matrix_rank(np.delete(B, i, axis=1)) == 3 for i in range(B.shape[1]))
    return env.from_string(TEMPLATE).render(
        fl=fl, **fleet_context, lp=lp, v=v, p=v['protocol'], n_tugs=len(lp['tugs']['f_max_n']), n_dirs=n, pct=pct,
        fmax=', '.join(sorted({f'{x:g}' for x in lp['tugs']['f_max_n']})), point=lp['load_model']['point_m'],
        lp_rows=rows_lp(lp), validation_rows=validation_rows, loss_rows=loss_rows,
        loss_rank3=loss_rank3, weakest_tugs=', '.join('+'.join(map(str, t)) for t in weakest),
        weakest_single=all(len(t) == 1 and abs(worst_n - lp['tugs']['f_max_n'][t[0] - 1]) < 1e-9 for t in weakest),
        positive_counts=', '.join(str(n - c['zero_directions']) for c in lp['worst']['single_loss'].values())
        + f' of the {n} directions (tugs ' + ', '.join(lp['worst']['single_loss']) + ' lost)',
        survive='no direction keeps capability after every single loss' if survive == 0
        else f'{survive} directions keep capability after every single loss',
        worst_dev={k: max(x) for k, x in dev.items()},
        worst_dev_dir={k: rows[int(np.argmax(x))]['direction_deg'] for k, x in dev.items()},
        mean_ratio={k: float(np.mean(x)) for k, x in ratio.items()},
        min_ratio={k: min(x) for k, x in ratio.items()}, max_ratio={k: max(x) for k, x in ratio.items()},
        any_zero_held=any(r['zero_load']['held'] for r in losses),
        zero_load_worst={'distance': max(r['zero_load']['max_distance_m'] for r in losses),
                         'heading': max(r['zero_load']['max_heading_error_deg'] for r in losses)},
        zero_dir_worst={'distance': max(r['zero_direction']['max_distance_m'] for r in losses),
                        'heading': max(r['zero_direction']['max_heading_error_deg'] for r in losses)},
        position_limited=listing(by_position), slow=slow, position_ratios=ratios(by_position),
        transient_at_held=max(at_held[r['direction_deg']]['transient_max_distance_m'] for r in by_position),
        heading_limited=listing(by_heading), heading_ratios=ratios(by_heading) if by_heading else '',
        heading_limited_distance=max((x['max_distance_m'] for x in heading_runs), default=0.0),
        heading_limited_heading=max((x['max_heading_error_deg'] for x in heading_runs), default=0.0),
        heading_limited_mean=max((x['mean_heading_error_deg'] for x in heading_runs), default=0.0),
        heading_limited_saturation=span(saturation) if saturation else '',
        share_text=f'{span(shares)} of it per component' if shares else 'n/a',
        configured_saturation=pct(max(max(x['at_f_max_share']) for x in conf_held if x)),
        lam=sc['smc.Lambda'], configured_offset_ahead=max(ahead) if ahead else 0.0,
        configured_heading_text=span(conf_heading, lambda x: f'{x:.2f}') + ' deg' if conf_heading else 'n/a')


def fleet_main(name: str, out: Path | None) -> int:
    try:
        sc = bundled.load(name)
        fr = fleet_result(sc)
    except (scenario.ScenarioError, ValueError) as exc:
        print(f'tugdp capability: {exc}', file=sys.stderr)
        return 2
    print(fleet_report(fr))
    data, figure = (out / 'fleet.json', out / 'capability.png') if out else (FLEET_DATA, FLEET_FIGURE)
    data.parent.mkdir(parents=True, exist_ok=True)
    data.write_text(json.dumps(fr, indent=1) + '\n')
    plot(fr['lp'], figure)
    if out is None:
        DOC.write_text(render(json.loads(LP_DATA.read_text()), json.loads(VALIDATION_DATA.read_text()),
                              json.loads(FLEET_DATA.read_text())))
    print(f'tugdp capability: wrote {data} and {figure}' + ('' if out else f', rendered {DOC}'), file=sys.stderr)
    return 0


# --- the command -----------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp capability', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--scenario', help='bundled name or YAML file (default: paper; paper-feasible with --validate)')
    ap.add_argument('--out', type=Path, help='output directory (default: runs/capability; docs/ with --validate)')
    ap.add_argument('--validate', action='store_true',
                    help='also run the time-domain validation and regenerate docs/capability.md (minutes)')
    ap.add_argument('--render-only', action='store_true', help='render docs/capability.md from the committed data')
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1, help='processes for --validate')
    ap.add_argument('--fleet-search', action='store_true',
                    help=f'search the smallest fleet that survives any single tug loss (tugs of the scenario, '
                         f'default {FLEET_SCENARIO}); writes docs/data/fleet.json, docs/figures/capability_fleet.png '
                         'and docs/capability.md, or fleet.json and capability.png in --out')
    a = ap.parse_args(argv)
    if a.fleet_search:
        if a.validate or a.render_only:
            ap.error('--fleet-search runs alone (no --validate or --render-only)')
        return fleet_main(a.scenario or FLEET_SCENARIO, a.out)
    if a.render_only:
        if a.validate or a.out or a.scenario:
            ap.error('--render-only reads docs/data/capability*.json: no other option')
        lp, v = json.loads(LP_DATA.read_text()), json.loads(VALIDATION_DATA.read_text())
        try:
            DOC.write_text(render(lp, v))
        except ValueError as exc:
            print(f'tugdp capability: {exc}', file=sys.stderr)
            return 1
        plot(lp, FIGURE, v)
        print(f'tugdp capability: rendered {DOC}', file=sys.stderr)
        return 0
    if a.validate and a.out:
        ap.error('--validate writes docs/data/capability*.json, docs/figures/capability.png and docs/capability.md')
    try:
        sc = bundled.load(a.scenario or ('paper-feasible' if a.validate else 'paper'))
    except scenario.ScenarioError as exc:
        print(f'tugdp capability: {exc}', file=sys.stderr)
        return 2
    lp = lp_result(sc)
    print(report(lp))
    if not a.validate:
        out = a.out or Path('runs') / 'capability'
        out.mkdir(parents=True, exist_ok=True)
        (out / 'capability.json').write_text(json.dumps(lp, indent=1) + '\n')
        plot(lp, out / 'capability.png')
        print(f'tugdp capability: wrote {out / "capability.json"} and {out / "capability.png"}', file=sys.stderr)
        return 0
    if not sc['smc.bias_feedforward']:
        print(f'tugdp capability: note: {sc.name} has smc.bias_feedforward off, so the SMC alone must '
              'hold the load (expect far less than the LP)', file=sys.stderr)
    print(f'tugdp capability: time-domain validation, {len(VALIDATE_DEG)} directions x '
          f'{len(OBSERVER_VARIANTS)} observer variants on {a.jobs} processes ...', file=sys.stderr)
    v = validate(sc, lp, a.jobs)
    for r in v['directions']:
        print(f'  {r["direction_deg"]:5g} deg: LP {r["lp_n"]:.3f} N, held ' + ', '.join(
            f'{k} {r[k]["held_n"] if r[k]["held_n"] is not None else float("nan"):.3f} N' for k in OBSERVER_VARIANTS))
    LP_DATA.parent.mkdir(parents=True, exist_ok=True)
    LP_DATA.write_text(json.dumps(lp, indent=1) + '\n')
    VALIDATION_DATA.write_text(json.dumps(v, indent=1) + '\n')
    DOC.write_text(render(json.loads(LP_DATA.read_text()), json.loads(VALIDATION_DATA.read_text())))
    plot(lp, FIGURE, v)
    print(f'tugdp capability: wrote {DOC}, {LP_DATA}, {VALIDATION_DATA} and {FIGURE} '
          f'({v["wall_s"]:.0f} s)', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
