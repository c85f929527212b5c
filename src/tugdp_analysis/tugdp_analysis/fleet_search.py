"""The fleet search (fleet.json): per tug count, the fleet of pushing-only tugs on the hull
outline (pushing along its inward normal, the scenario's f_max) that keeps the most capability
after the worst single loss (tugdp_core.fleet: fewer than six tugs never keep every direction),
the LP of the scenario's own fleet, and its fault scenario run in process beside the four-tug
fleet's.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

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
    rows: list[dict[str, Any]] = []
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
