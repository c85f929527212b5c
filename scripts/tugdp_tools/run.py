"""`scripts/tugdp run`: the berthing scenario, writing summary.json and the time series.

The node system (issue 4) is not built yet: for now every run goes through the in-process
closed loop (`--in-process`), which the node system will reproduce exactly.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from tugdp_sim import build, closed_loop, metrics, scenario


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp run', description=__doc__)
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML file (default: paper)')
    ap.add_argument('--seed', type=int, help="noise seed (default: the scenario's)")
    ap.add_argument('--duration', type=float, help="sim time (s) (default: the scenario's)")
    ap.add_argument('--out', type=Path, help='output directory (default: runs/<timestamp>)')
    ap.add_argument('--in-process', action='store_true', help='run the in-process closed loop')
    args = ap.parse_args(argv)
    try:
        sc = scenario.load(args.scenario)
        if args.duration is not None:
            sc = sc.with_values(run__duration_s=args.duration)
    except scenario.ScenarioError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    if not args.in_process:
        print('tugdp run: the node system is not built yet (issue 4); running in-process', file=sys.stderr)
    out = args.out or Path('runs') / datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%SZ')
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    last = [0.0]

    def progress(k: int, n: int) -> None:
        now = time.perf_counter()
        if now - last[0] > 0.5 or k == n:
            last[0] = now
            t_sim = k * sc['run.control_period_s']
            print(f'\r  sim {t_sim:7.1f} / {n * sc["run.control_period_s"]:.0f} s, '
                  f'x{t_sim / max(now - t0, 1e-9):6.1f} real time', end='', file=sys.stderr, flush=True)

    run = closed_loop.simulate(sc, seed=args.seed, progress=progress if sys.stderr.isatty() else None)
    wall = time.perf_counter() - t0
    if sys.stderr.isatty():
        print(file=sys.stderr)
    summary = {'scenario': sc.name, 'seed': run.seed, 'mode': 'in-process', 'wall_time_s': wall,
               **metrics.compute(run.series, build.target(sc), sc['run.transient_s'])}
    summary['real_time_factor'] = summary['sim_duration_s'] / wall
    summary['missed_deadlines'] = 0
    np.savez_compressed(out / 'series.npz', **run.series)
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    print(json.dumps(summary, indent=2))
    print(f'tugdp run: wrote {out / "summary.json"} and {out / "series.npz"}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
