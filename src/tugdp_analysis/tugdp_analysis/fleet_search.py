"""The fleet search (fleet.json): per tug count, the fleet of pushing-only tugs on the hull
outline (pushing along its inward normal, the scenario's f_max) that keeps the most capability
after the worst single loss (tugdp_core.fleet: fewer than six tugs never keep every direction),
the LP of the scenario's own fleet, and its fault scenario run in process beside the four-tug
fleet's. Each count's search and each loss run is a task on the sweep layer
(tugdp_analysis.sweep), stored as it finishes: an interrupted search resumes.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import sweep
from tugdp_analysis.capability_lp import STEP_DEG, lp_result
from tugdp_core import fleet, scenario
from tugdp_core.scene import HULL_BEAM_M, HULL_LENGTH_M
from tugdp_sim import bundled

FLEET_SCENARIO = 'fleet-tolerant'
FLEET_LOSS = 'fleet-tolerant-loss'  # its fault scenario
# The search (tugdp_core.fleet): counts tried, contact points every spacing_m (m) along the
# hull outline, random starts of the local search and their seed.
FLEET_SEARCH: dict[str, Any] = {'counts': [4, 5, 6], 'spacing_m': 0.1, 'starts': 30, 'seed': 0}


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


LOSS_RUNS = {'fleet': FLEET_LOSS, 'four': 'tug-loss'}  # fleet.json's runs: the fleet's fault scenario, the four tugs'


def count_search(n: int, spacing_m: float, f_max_n: float, load_point_m: list[float], starts: int,
                 seed: int) -> dict[str, Any]:
    """The most tolerant n-tug fleet the search finds (fleet.json's row of a count, but its wall_s)."""
    cand = fleet.candidates(spacing_m)
    w = fleet.load_wrenches(np.array(load_point_m, dtype=float), STEP_DEG)
    found = fleet.search(n, cand, f_max_n, w, starts=starts, seed=seed)
    return {'tugs': found.n, 'covered': found.covered, 'cases': found.cases, 'worst_n': found.worst_n,
            'tolerant': found.worst_n > 0.0, 'evaluations': found.evaluations,
            'fleet': [{'edge': cand.edge[i], 'x_m': float(cand.x[i]), 'y_m': float(cand.y[i]),
                       'push_angle_deg': float(np.degrees(cand.alpha[i]))} for i in found.index]}


def task(kind: str, args: tuple[Any, ...]) -> dict[str, Any]:
    """A task of the fleet sweep: ('count', count_search's arguments) or ('loss', (scenario name,))."""
    return count_search(*args) if kind == 'count' else loss_run(*args)


def fleet_result(sc: scenario.Scenario, store: Path, address: str | None = None, workers: int | None = None,
                 fresh: bool = False, search: dict[str, Any] | None = None, run_loss: bool = True) -> dict[str, Any]:
    """fleet.json: per tug count, the most tolerant fleet the search found on the hull outline
    (tugs with the scenario's f_max, its load point), and the LP of the scenario's own fleet.
    Each count's search and each loss run a task on the sweep layer (local worker processes,
    default one per core, or the Dask scheduler at `address`), stored in `store` (SQLite) as it
    finishes; fresh: start over. A task that fails twice raises SweepError naming it."""
    cfg = dict(FLEET_SEARCH if search is None else search)
    limits = sorted({float(x) for x in sc["tugs.f_max_n"]})
    if len(limits) != 1:
        raise ValueError(f'{sc.path}: tugs.f_max_n = {sc["tugs.f_max_n"]}: the fleet search needs one f_max for '
                         'every tug')
    cand = fleet.candidates(float(cfg['spacing_m']))
    point = [float(x) for x in sc['capability.load_point_m']]
    tasks = [sweep.Task(f'count-{int(n)}', ('count', (int(n), float(cfg['spacing_m']), limits[0], point,
                                                      int(cfg['starts']), int(cfg['seed']))),
                        f'{int(n)} tugs (count-{int(n)})') for n in cfg['counts']]
    if run_loss:
        tasks += [sweep.Task(f'loss-{k}', ('loss', (name,)), f'loss run {name} (loss-{k})')
                  for k, name in LOSS_RUNS.items()]
    losses = {k: scenario.dump(bundled.load(name)) for k, name in LOSS_RUNS.items()}  # what the loss runs load
    fp = sweep.fingerprint(scenario.dump(sc), cfg, losses)
    outcome = sweep.run(f'fleet-search {sc.name}', task, tasks, store, fp, address=address, workers=workers,
                        fresh=fresh)
    results = sweep.complete(outcome, f'fleet search of {sc.name}', tasks, store)
    print(f'fleet search: {outcome.ran} tasks run, {outcome.resumed} from {store} ({outcome.engine})', file=sys.stderr)
    rows: list[dict[str, Any]] = []
    for n in cfg['counts']:
        key = f'count-{int(n)}'
        r = results[key]
        rows.append({**{k: r[k] for k in ('tugs', 'covered', 'cases', 'worst_n', 'tolerant', 'evaluations')},
                     'wall_s': outcome.task_wall_s[key], 'fleet': r['fleet']})
    runs = ({'seed': int(bundled.load(FLEET_LOSS)['run.seed']),
             **{k: results[f'loss-{k}'] for k in LOSS_RUNS}} if run_loss else None)
    tolerant = [r['tugs'] for r in rows if r['tolerant']]
    return {'scenario': sc.name, 'f_max_n': limits[0], 'search': cfg, 'candidates': int(cand.x.size),
            'runs': runs,
            'hull': {'length_m': HULL_LENGTH_M, 'beam_m': HULL_BEAM_M, 'outline_m': fleet.hull_outline().tolist()},
            'lower_bound': fleet.LOWER_BOUND, 'counts': rows, 'minimum_found': min(tolerant) if tolerant else None,
            'lp': lp_result(sc)}


def fleet_report(fr: dict[str, Any]) -> str:
    """The lines `capability --fleet-search` prints: each count's best fleet and the scenario's LP."""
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
