"""`scripts/tugdp observers --front`: what dp-tuned's final-error targets would cost the tugs.

The final error is one instant (t = run.duration_s) of the station-keeping error, a stationary
process once the reference has settled: the share of the time from FROM_S on that its error
exceeds a bound, pooled over seeds, estimates the chance that the final error does, with far
less noise than the seeds' finals. A median below the bound needs that share at most 1/2; all
four criteria on 995 of 1000 seeds need the share beyond the criterion (0.2 deg, 0.02 m) at most
0.5 %. Each point of GRID is dp-tuned with its SMC's Lambda = G changed (surge and sway, yaw),
on SEEDS (never used for tuning) with its own observer and with the oracle (the same SMC on the
true state and bias), so that each thrust rate is judged against its own floor. Writes
docs/data/observer_front.json; docs/observers.md renders it under its targets.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import sweep
from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_core.maths import ssa_array
from tugdp_dev.observer_tuning import ALL_TARGET, FINAL_TARGET, THRUST_RATE_TARGET
from tugdp_sim import bundled

SCENARIO = 'dp-tuned'
# (surge and sway, yaw) Lambda = G (1/s): dp-tuned's (0.05, 0.3) first, the yaw loop stiffer,
# then the position loops stiffer
GRID: tuple[tuple[float, float], ...] = ((0.05, 0.3), (0.05, 0.4), (0.05, 0.5), (0.05, 0.7),
                                         (0.07, 0.3), (0.1, 0.3))
SEEDS = tuple(range(1001, 1013))
FROM_S = 1200.0  # s: the reference has reached the berth by about 1000 s (guidance.speed_share's reason)
MEDIAN_BOUND = FINAL_TARGET  # the targets' median final position (m) and heading (deg) error
TAIL_SHARE = 1.0 - ALL_TARGET[0] / ALL_TARGET[1]  # 995 of 1000: at most 0.5 % beyond a criterion
SHARES = ('position_over_median', 'position_over_criterion', 'heading_over_median', 'heading_over_criterion')


def changes(gains: tuple[float, float]) -> dict[str, Any]:
    xy, yaw = gains
    return {'smc__Lambda': [xy, xy, yaw], 'smc__G': [xy, xy, yaw]}


def shares(position_error_m: np.ndarray, heading_error_deg: np.ndarray) -> dict[str, float]:
    """The share of samples beyond the median bounds and beyond the criteria."""
    over = (position_error_m > MEDIAN_BOUND[0], position_error_m > POSITION_CRITERION_M,
            heading_error_deg > MEDIAN_BOUND[1], heading_error_deg > HEADING_CRITERION_DEG)
    return {k: float(np.mean(o)) for k, o in zip(SHARES, over, strict=True)}


def one(gains: tuple[float, float], seed: int, oracle: bool) -> dict[str, Any]:
    """The sweep's task: one run, its station-keeping shares, finals and thrust rate."""
    from tugdp_core import build
    from tugdp_sim import closed_loop, metrics
    sc = bundled.load(SCENARIO).with_values(**changes(gains))
    run = closed_loop.simulate(sc, seed=seed, record=metrics.READS, oracle=oracle)
    s = run.series
    m = metrics.compute(s, sc)
    target = build.target(sc)
    after = s['t'] >= FROM_S
    pos = np.hypot(s['eta'][after, 0] - target[0], s['eta'][after, 1] - target[1])
    hdg = np.abs(np.degrees(ssa_array(s['eta'][after, 2] - target[2])))
    return {'seed': seed, **shares(pos, hdg), 'final_position_error_m': m['final_position_error_m'],
            'final_heading_error_deg': m['final_heading_error_deg'],
            'thrust_rate_max_n_per_s': max(m['thrust_rate_rms_n_per_s'])}


def study(store: Path, workers: int | None = None, fresh: bool = False) -> dict[str, Any]:
    """Every point of GRID on every seed, with its observer and the oracle; the data file."""
    tasks = [sweep.Task(f'{xy}-{yaw}-{seed}-{"oracle" if oracle else "estimate"}', ((xy, yaw), seed, oracle))
             for xy, yaw in GRID for seed in SEEDS for oracle in (False, True)]
    inputs = sweep.fingerprint(SCENARIO, GRID, SEEDS, FROM_S)
    out = sweep.run('front', one, tasks, store, inputs, workers=workers, fresh=fresh)
    if out.failed:
        raise sweep.SweepError(f'front: {len(out.failed)} runs failed: {sorted(out.failed)[:3]}')
    points = []
    for xy, yaw in GRID:
        est = [out.results[f'{xy}-{yaw}-{seed}-estimate'] for seed in SEEDS]
        ora = [out.results[f'{xy}-{yaw}-{seed}-oracle'] for seed in SEEDS]
        points.append({'lambda_xy': xy, 'lambda_yaw': yaw,
                       **{k: float(np.mean([r[k] for r in est])) for k in SHARES},
                       'thrust_rate_n_per_s': float(np.median([r['thrust_rate_max_n_per_s'] for r in est])),
                       'oracle_thrust_rate_n_per_s': float(np.median([r['thrust_rate_max_n_per_s'] for r in ora])),
                       'oracle_heading_over_median': float(np.mean([r['heading_over_median'] for r in ora])),
                       'final_heading_error_deg': float(np.median([r['final_heading_error_deg'] for r in est])),
                       'final_position_error_m': float(np.median([r['final_position_error_m'] for r in est]))})
    return {'scenario': SCENARIO, 'seeds': list(SEEDS), 'from_s': FROM_S, 'points': points}


def verdicts(p: dict[str, Any]) -> dict[str, bool]:
    """Which targets a point of the front meets."""
    rate = p['thrust_rate_n_per_s']
    return {'rate': rate <= THRUST_RATE_TARGET and rate <= 2.0 * p['oracle_thrust_rate_n_per_s'],
            'median': p['position_over_median'] <= 0.5 and p['heading_over_median'] <= 0.5,
            'tail': p['position_over_criterion'] <= TAIL_SHARE and p['heading_over_criterion'] <= TAIL_SHARE}


def render(front: dict[str, Any]) -> str:
    """The front's table and what it says about the targets, from its data."""
    seeds = front['seeds']
    lines = ['#### What the final-error targets cost', '',
             f"The final error is one instant of the station-keeping error. Pooled over seeds {seeds[0]}-{seeds[-1]} "
             f"from {front['from_s']:g} s on, the share of the time the error is beyond a bound estimates the chance "
             'that the final error is: a median within the bound needs at most 50 %, '
             f'{ALL_TARGET[0]} of {ALL_TARGET[1]} seeds within the criteria '
             f'({1000 * POSITION_CRITERION_M:g} mm, {HEADING_CRITERION_DEG:g} deg) at most '
             f'{100 * TAIL_SHARE:g} %. `{front["scenario"]}` with its SMC\'s Lambda = G changed '
             '(`scripts/tugdp observers --front`); thrust rate: the largest tug thrust-rate RMS in station keeping, '
             'median over the seeds, against the oracle with the same SMC. At dp-tuned\'s own gains (the first row) '
             'the shares are the rates of its 1000-seed Monte Carlo on seeds 1-1000 (docs/reproduction.md) to within '
             '0.05 and, beyond the criteria, 0.01 (tests/test_observers_doc.py).', '',
             f'| Lambda = G (surge/sway, yaw; 1/s) | beyond {1000 * MEDIAN_BOUND[0]:g} mm '
             f'| beyond {MEDIAN_BOUND[1]:g} deg '
             f'| beyond {1000 * POSITION_CRITERION_M:g} mm | beyond {HEADING_CRITERION_DEG:g} deg '
             '| thrust rate (N/s) | / oracle | targets met |',
             '| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |']
    judged = [(p, verdicts(p)) for p in front['points']]
    tail = f'{ALL_TARGET[0]} of {ALL_TARGET[1]}'
    for p, v in judged:
        names = [n for n, ok in (('thrust rate', v['rate']), ('median', v['median']), (tail, v['tail'])) if ok]
        lines.append(f"| {p['lambda_xy']:g}, {p['lambda_yaw']:g} | {100 * p['position_over_median']:.0f} % "
                     f"| {100 * p['heading_over_median']:.0f} % | {100 * p['position_over_criterion']:.2f} % "
                     f"| {100 * p['heading_over_criterion']:.2f} % | {p['thrust_rate_n_per_s']:.4f} "
                     f"| {p['thrust_rate_n_per_s'] / p['oracle_thrust_rate_n_per_s']:.2f} "
                     f"| {', '.join(names) or 'none'} |")
    met_all = [p for p, v in judged if all(v.values())]
    quiet = [p for p, v in judged if v['rate']]
    stiff = [p for p, v in judged if v['tail']]
    if met_all:
        lines += ['', 'The three targets are met together at ' + '; '.join(
            f"Lambda = G = {p['lambda_xy']:g}, {p['lambda_yaw']:g}" for p in met_all) + '.']
    else:
        text = ['No point meets the three targets together.']
        if quiet:
            text.append(f"Within the thrust-rate target the heading is beyond {HEADING_CRITERION_DEG:g} deg at least "
                        f"{100 * min(p['heading_over_criterion'] for p in quiet):.2f} % of the time "
                        f'({tail} needs {100 * TAIL_SHARE:g} %).')
        if stiff:
            first = stiff[0]
            text.append(f"The tail target is first met at Lambda = G = {first['lambda_xy']:g}, "
                        f"{first['lambda_yaw']:g}, at {first['thrust_rate_n_per_s']:.4f} N/s "
                        f"({first['thrust_rate_n_per_s'] / first['oracle_thrust_rate_n_per_s']:.1f}x the oracle's).")
        else:
            least = min(front['points'], key=lambda p: p['heading_over_criterion'])
            text.append(f"No point meets the tail target: the least share beyond {HEADING_CRITERION_DEG:g} deg is "
                        f"{100 * least['heading_over_criterion']:.2f} % (Lambda = G = {least['lambda_xy']:g}, "
                        f"{least['lambda_yaw']:g}).")
        text.append(f"The oracle, holding the same SMC on the true state and bias, is beyond {MEDIAN_BOUND[1]:g} deg "
                    "at most "
                    f"{100 * max(p['oracle_heading_over_median'] for p in front['points']):.1f} % of the time: "
                    'the heading wanders with the bias, whose drive (bias.Psi) reaches into the yaw loop\'s '
                    'bandwidth. An observer estimates a change of the bias only after the ship has moved, and '
                    'only a stiffer loop holds the heading closer, its stiffness acting on the estimate\'s noise too.')
        lines += ['', ' '.join(text)]
    return '\n'.join(lines) + '\n'

