"""`scripts/tugdp montecarlo [--seeds N] [--out DIR]`: N seeds of the in-process loop.

Seeds 1..N of the scenario (every noise stream changes with the seed). Writes DIR/montecarlo.json
(per-seed metrics and the distribution), DIR/montecarlo.md (the table) and
DIR/montecarlo_hist.png; runs on every core.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_sim import bundled

# metric key -> (label, unit); the distribution table has one row each
METRICS = {
    'final_position_error_m': ('final position error', 'm'),
    'final_heading_error_deg': ('final heading error', 'deg'),
    'max_tracking_error_m': ('max tracking error', 'm'),
    'max_tug_thrust_n': ('max tug thrust', 'N'),
    'observer_rms_position_error_m': ('observer RMS position error', 'm'),
    'observer_rms_heading_error_deg': ('observer RMS heading error', 'deg'),
}
# the closed-loop criteria of the cores issue (tests/test_closed_loop.py, tests/test_observer.py)
CRITERIA = (
    (f'final position error <= {POSITION_CRITERION_M} m',
     lambda r: r['final_position_error_m'] <= POSITION_CRITERION_M),
    (f'final heading error <= {HEADING_CRITERION_DEG} deg',
     lambda r: r['final_heading_error_deg'] <= HEADING_CRITERION_DEG),
    ('0 <= f_i <= 0.5 N', lambda r: r['min_tug_thrust_n'] >= 0.0 and r['max_tug_thrust_n'] <= 0.5),
    ('observer RMS <= 0.2 x measurement RMS',
     lambda r: r['observer_rms_position_error_m'] <= 0.2 * r['measurement_rms_position_error_m']),
)


def one(scenario_name: str, seed: int) -> dict[str, Any]:
    from tugdp_sim import closed_loop, metrics
    sc = bundled.load(scenario_name)
    run = closed_loop.simulate(sc, seed=seed)
    return {'seed': seed, **metrics.compute(run.series, sc)}


def distribution(rows: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    out = {}
    for key in METRICS:
        v = np.array([r[key] for r in rows], dtype=float)
        out[key] = {'median': float(np.median(v)), 'p95': float(np.percentile(v, 95)), 'worst': float(v.max())}
    return out


def failures(rows: list[dict[str, Any]]) -> list[str]:
    return [f'seed {r["seed"]}: not {name}' for r in rows for name, ok in CRITERIA if not ok(r)]


def table(dist: dict[str, dict[str, float]], n: int, scenario_name: str) -> str:
    lines = [f'Monte Carlo: scenario `{scenario_name}`, seeds 1..{n}, in-process loop', '',
             '| metric | median | 95th percentile | worst |', '| --- | ---: | ---: | ---: |']
    for key, (label, unit) in METRICS.items():
        d = dist[key]
        lines.append(f'| {label} ({unit}) | {d["median"]:.4g} | {d["p95"]:.4g} | {d["worst"]:.4g} |')
    return '\n'.join(lines) + '\n'


def report(mc: dict[str, Any]) -> str:
    """The Markdown table and the criteria verdict of a montecarlo.json."""
    md = table(mc['distribution'], mc['seeds'], mc['scenario'])
    if not mc['failures']:
        return md + '\nEvery seed meets the closed-loop criteria (' + '; '.join(n for n, _ in CRITERIA) + ').\n'
    return md + '\nOutside the criteria: ' + '; '.join(mc['failures']) + '\n'


def histogram(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for a, (key, (label, unit)) in zip(axes.flat, METRICS.items(), strict=True):
        a.hist([r[key] for r in rows], bins=10, color='tab:blue', edgecolor='white')
        a.set_xlabel(f'{label} ({unit})')
        a.set_ylabel('seeds')
        a.grid(alpha=0.3)
    fig.suptitle(f'Monte Carlo over {len(rows)} seeds')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp montecarlo', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seeds', type=int, default=20, help='number of seeds, 1..N (default 20)')
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML file (default: paper)')
    ap.add_argument('--out', type=Path, default=Path('runs') / 'montecarlo', help='output directory')
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1, help='parallel processes')
    a = ap.parse_args(argv)
    if a.seeds < 1:
        print('tugdp montecarlo: --seeds must be >= 1', file=sys.stderr)
        return 2
    from tugdp_core import scenario
    try:
        bundled.load(a.scenario)
    except scenario.ScenarioError as exc:
        print(f'tugdp montecarlo: {exc}', file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        futures = [pool.submit(one, a.scenario, s) for s in range(1, a.seeds + 1)]
        for f in as_completed(futures):
            rows.append(f.result())
            done = len(rows)
            bar = '#' * (30 * done // a.seeds)
            if sys.stderr.isatty() or done == a.seeds:
                print(f'\r  [{bar:<30}] {done}/{a.seeds} seeds, {time.perf_counter() - t0:5.0f} s', end='',
                      file=sys.stderr, flush=True)
    print(file=sys.stderr)
    rows.sort(key=lambda r: r['seed'])
    dist = distribution(rows)
    bad = failures(rows)
    mc = {'scenario': a.scenario, 'seeds': a.seeds, 'distribution': dist, 'runs': rows, 'failures': bad}
    md = report(mc)
    (a.out / 'montecarlo.json').write_text(json.dumps(mc, indent=2) + '\n')
    (a.out / 'montecarlo.md').write_text(md)
    histogram(rows, a.out / 'montecarlo_hist.png')
    print(md)
    print(f'tugdp montecarlo: wrote {a.out}/montecarlo.json, montecarlo.md, montecarlo_hist.png', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
