"""`scripts/tugdp timing [--seeds N] [--render-only] [--wall]`: what slower sensing, a delayed
radio link and running off the lockstep cost dp-tuned's control, of docs/timing.md.

Each bundled timing scenario (TIMING: a 1 Hz GNSS, a 200 ms radio link to the tugs) is run
beside dp-tuned on the same seeds, in process (the lockstep, which the node system equals bit
for bit: its delays are exact, in control periods), and judged as paired differences against
dp-tuned on each seed: the station-keeping RMS error, the final errors, the largest tug
thrust-rate RMS and the saturation, each with its mean and 95 % confidence interval (Student's
t over the seeds) and as a share of dp-tuned's mean. Beside them, what the linearised loop
(tugdp_control.margins) says a delay costs: the SMC's phase margin per DOF with the tugs' lag
and with the link's delay added, and its delay margin. Writes docs/data/timing.json and renders
docs/timing.md from that file alone (--render-only: no runs), which the docs test checks.

`--wall`: the bundled station-keeping scenario on the same seeds as nodes off the lockstep
(run.clock: wall, at x5, one run at a time, nothing else on the machine) and in the lockstep
(in process: the node system's lockstep equals it bit for bit), judged as paired differences
wall minus lockstep, with what each wall run measured of its timing (the GNSS sample's way to
the tugs, the periods the plant integrated with an earlier step's report, the watchdogs).
Each wall run's folder is kept (runs/timing-wall/seed_N): a later call runs only the seeds
missing. Writes docs/data/timing_wall.json, rendered into docs/timing.md beside the rest.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import sweep
from tugdp_core import scenario
from tugdp_dev import checkout
from tugdp_sim import bundled

ROOT = checkout.ROOT
DATA = ROOT / 'docs' / 'data' / 'timing.json'
DOC = ROOT / 'docs' / 'timing.md'
BASE = 'dp-tuned'
TIMING = ('gnss-1hz', 'tug-delay-200ms')  # each against BASE
FIRST_SEED = 1
SEEDS = 20
DOF = ('surge', 'sway', 'yaw')
# The per-seed figures compared: (key of the row, its name in the tables, unit, digits)
WALL = 'station-keeping'  # --wall: run off the lockstep and in it
WALL_RTF = 5.0
WALL_DATA = ROOT / 'docs' / 'data' / 'timing_wall.json'
FIGURES = (('station_keeping_rms_tracking_error_m', 'station-keeping RMS error', 'mm', 1000.0),
           ('final_position_error_m', 'final position error', 'mm', 1000.0),
           ('final_heading_error_deg', 'final heading error', 'deg', 1.0),
           ('thrust_rate_max_n_per_s', 'largest tug thrust-rate RMS', 'N/s', 1.0),
           ('tug_saturation_fraction', 'share of steps with a tug at f_max', '-', 1.0))


def one(name: str, seed: int) -> dict[str, Any]:
    """The sweep's task: one in-process run of a bundled scenario on a seed, and its row."""
    from tugdp_sim import closed_loop, metrics
    sc = bundled.load(name)
    run = closed_loop.simulate(sc, seed=seed, record=metrics.READS)
    return {'scenario': name, 'seed': seed, **row_of(metrics.compute(run.series, sc))}


def row_of(m: dict[str, Any]) -> dict[str, Any]:
    """The compared figures of a run's metrics (metrics.compute, or a summary.json)."""
    row = {key: m[key] for key, *_ in FIGURES if key in m}
    row['thrust_rate_max_n_per_s'] = max(m['thrust_rate_rms_n_per_s'])
    return row


def wall_run(name: str, seed: int, out: Path, rtf: float = WALL_RTF) -> dict[str, Any]:
    """A node run of `name` off the lockstep at x`rtf` (scripts/tugdp run --clock wall) in
    `out`, unless `out` holds a finished one; its row with its timing. RuntimeError if it failed."""
    import os
    import shutil
    import subprocess
    summary = out / 'summary.json'
    starts = 0  # a run whose graph never matched (no step ran) is started again, once, and counted
    while not summary.exists():
        if out.exists():  # a run stopped half-way, or one that never started: started again
            shutil.rmtree(out)
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', name, '--seed', str(seed),
                            '--clock', 'wall', '--real-time-factor', str(rtf), '--no-plots', '--out', str(out)],
                           env=dict(os.environ), capture_output=True, text=True)
        starts += 1
        if r.returncode == 0 and summary.exists():
            break
        if 'the graph did not match' in r.stderr and starts < 2:
            print(f'tugdp timing: {name} seed {seed}: {r.stderr.strip().splitlines()[-1]}; starting it again',
                  file=sys.stderr, flush=True)
            continue
        raise RuntimeError(f'{name} seed {seed} off the lockstep failed ({r.returncode}): {r.stderr[-600:]}')
    s = json.loads(summary.read_text())
    lat, t = s['latency_ms']['gnss_to_command'], s['timing']
    return {'scenario': name, 'seed': seed, **row_of(s),
            'latency_p50_ms': lat['p50'], 'latency_p99_ms': lat['p99'], 'latency_max_ms': lat['max'],
            'late_periods': t['late_periods'], 'steps': s['steps'], 'watchdogs_fired': t['watchdogs_fired'],
            'stale_inputs': sum(n for node in t['stale_inputs'].values() for n in node.values()),
            'command_age_p50_ms': t['command_age_at_plant_ms']['p50'], 'wall_time_s': s['wall_time_s'],
            'started_again': max(starts - 1, 0)}


def wall_pairs(seeds: int, runs: Path) -> dict[str, Any]:
    """docs/data/timing_wall.json: WALL on seeds FIRST_SEED.. off the lockstep and in it."""
    lock, wall = [], []
    for i in range(seeds):
        seed = FIRST_SEED + i
        print(f'tugdp timing: {WALL} seed {seed} off the lockstep at x{WALL_RTF:g} ({i + 1} of {seeds})',
              file=sys.stderr, flush=True)
        wall.append(wall_run(WALL, seed, runs / f'seed_{seed}'))
        lock.append(one(WALL, seed))
    sc = bundled.load(WALL)
    h = float(sc['run.control_period_s'])
    late = float(np.mean([r['late_periods'] / r['steps'] for r in wall]))
    return {'scenario': WALL, 'description': sc['meta.description'], 'real_time_factor': WALL_RTF,
            'first_seed': FIRST_SEED, 'seeds': seeds, 'lockstep': lock, 'wall': wall,
            'late_share': late, 'control_period_s': h,
            # a late period integrates the report of the step before: on average a delay of h x that share
            'margins_mean_delay': loop_margins(sc, h * late), 'margins_one_period': loop_margins(sc, h)}


def delay_of(sc: scenario.Scenario) -> float:
    """The delay from the DP computer's command to a tug (s): the link's latency in periods."""
    return max(int(x) for x in sc['links.latency_steps']) * float(sc['run.control_period_s'])


def loop_margins(sc: scenario.Scenario, extra_delay_s: float) -> list[dict[str, Any]]:
    """Per DOF: the SMC's crossover, its phase margin with the tugs' lag alone and with the
    delay added, and its delay margin (tugdp_control.margins)."""
    from tugdp_control import margins
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    lag = max(sc['tugs.lag_s'])
    out = []
    for i in range(3):
        gains = margins.loop_gains(M[i, i], D[i, i], sc['smc.Lambda'][i], sc['smc.G'][i], sc['smc.K'][i],
                                   sc['smc.delta'][i])
        m = margins.margins(M[i, i], D[i, i], gains, lag_s=lag)
        d = margins.margins(M[i, i], D[i, i], gains, lag_s=lag, delay_s=extra_delay_s)
        out.append({'dof': DOF[i], 'crossover_rad_s': m.crossover_rad_s, 'pm_deg': m.phase_margin_deg,
                    'pm_delayed_deg': d.phase_margin_deg, 'delay_margin_s': m.delay_margin_s})
    return out


def t95(n: int) -> float:
    """Student's t quantile 0.975 with n - 1 degrees of freedom."""
    from scipy import stats
    return float(stats.t.ppf(0.975, n - 1))


def paired(base: list[float], other: list[float]) -> dict[str, float]:
    """The mean of other - base over the seeds, its 95 % confidence interval and base's mean."""
    d = np.asarray(other, dtype=float) - np.asarray(base, dtype=float)
    n = d.size
    half = t95(n) * float(np.std(d, ddof=1)) / math.sqrt(n) if n > 1 else math.inf
    return {'n': int(n), 'mean': float(d.mean()), 'lo': float(d.mean() - half), 'hi': float(d.mean() + half),
            'base_mean': float(np.mean(base))}


def gather(results: dict[str, dict[str, Any]], seeds: int) -> dict[str, Any]:
    """docs/data/timing.json: every scenario's rows by seed and the loop's margins."""
    rows = {name: [results[f'{name}|{FIRST_SEED + i}'] for i in range(seeds)] for name in (BASE, *TIMING)}
    base = bundled.load(BASE)
    return {'base': BASE, 'first_seed': FIRST_SEED, 'seeds': seeds, 'rows': rows,
            'scenarios': {name: {'description': bundled.load(name)['meta.description'],
                                 'gnss_rate_hz': float(bundled.load(name)['sensors.gnss_rate_hz']),
                                 'delay_s': delay_of(bundled.load(name))} for name in (BASE, *TIMING)},
            'margins': {name: loop_margins(base, delay_of(bundled.load(name))) for name in (BASE, *TIMING)}}


def render_wall(w: dict[str, Any]) -> list[str]:
    """The off-the-lockstep section of docs/timing.md from docs/data/timing_wall.json."""
    n, name = w['seeds'], w['scenario']
    lines = ['', WALL_HEAD.format(name=name, description=w['description'], x=w['real_time_factor'], n=n,
                                  first=w['first_seed'], last=w['first_seed'] + n - 1), '',
             '| ' + ' | '.join(f'{label} ({unit}): mean difference [95 % CI], share of the lockstep'
                               for _, label, unit, _ in FIGURES) + ' |',
             '|' + ' ---: |' * len(FIGURES)]
    cells, pairs = [], {}
    for key, _, _, scale in FIGURES:
        p = pairs[key] = paired([r[key] for r in w['lockstep']], [r[key] for r in w['wall']])
        share = f"{100.0 * p['mean'] / p['base_mean']:+.1f} %" if p['base_mean'] else '—'
        cells.append(f"{scale * p['mean']:+.4g} [{scale * p['lo']:+.3g}, {scale * p['hi']:+.3g}], {share}")
    lines.append('| ' + ' | '.join(cells) + ' |')
    significant = [label for key, label, _, _ in FIGURES if pairs[key]['lo'] > 0.0 or pairs[key]['hi'] < 0.0]
    widest = {label: 100.0 * max(abs(pairs[key]['lo']), abs(pairs[key]['hi'])) / pairs[key]['base_mean']
              for key, label, _, _ in FIGURES[:1] + FIGURES[3:4]}
    lines += ['', ('No difference is significant at 95 % (every interval holds 0).' if not significant else
                   'Significant at 95 % (the interval excludes 0): ' + ', '.join(significant) + '.')
              + ' The intervals reach ' + ' and '.join(f'{x:.1f} % of the lockstep\'s {label}'
                                                       for label, x in widest.items()) + '.']
    lines += ['', 'The lockstep itself over the same seeds (the base of the shares):', '',
              '| ' + ' | '.join(f'{label} ({unit})' for _, label, unit, _ in FIGURES) + ' |',
              '|' + ' ---: |' * len(FIGURES),
              '| ' + ' | '.join(f"{scale * float(np.mean([r[key] for r in w['lockstep']])):.4g}"
                                for key, _, _, scale in FIGURES) + ' |', '']
    wall = w['wall']

    def spread(key: str, unit: str, digits: int = 1) -> str:
        x = [r[key] for r in wall]
        return f'{np.median(x):.{digits}f} {unit} (from {min(x):.{digits}f} to {max(x):.{digits}f})'

    lines.append('What the wall runs measured, the median over the seeds (their range): a GNSS sample\'s way '
                 f"from the sensors to a tug's receipt of its command, p50 {spread('latency_p50_ms', 'ms')}, p99 "
                 f"{spread('latency_p99_ms', 'ms')}; the command's age at the end of a plant period "
                 f"{spread('command_age_p50_ms', 'ms')}; periods the plant integrated with an earlier step's "
                 f"report of some tug {spread('late_periods', 'of ' + str(wall[0]['steps']), 0)}; watchdogs "
                 f"fired {spread('watchdogs_fired', '', 0).replace('  ', ' ')}; stale inputs "
                 f"{spread('stale_inputs', '', 0).replace('  ', ' ')}.")
    mean, one_p = w['margins_mean_delay'], w['margins_one_period']
    base = {m['dof']: m['pm_deg'] for m in mean}
    lines += ['', f"A late period gives the ship the tugs' force of the step before: a delay of one period "
              f"(h = {w['control_period_s']:g} s) in {100.0 * w['late_share']:.1f} % of the periods, "
              f"{1000.0 * w['control_period_s'] * w['late_share']:.1f} ms on average. The linearised SMC loses "
              + ', '.join(f"{base[m['dof']] - m['pm_delayed_deg']:.2f} deg of {m['dof']}'s phase margin"
                          for m in mean)
              + ' to that mean delay, and '
              + ', '.join(f"{base[m['dof']] - m['pm_delayed_deg']:.1f} deg" for m in one_p)
              + ' to a whole period.']
    return lines


def render(data: dict[str, Any], wall: dict[str, Any] | None = None) -> str:
    """docs/timing.md from its data alone (and the off-the-lockstep data, if there is one)."""
    base, n = data['base'], data['seeds']
    lines = [HEAD.format(base=base, n=n, first=data['first_seed'], last=data['first_seed'] + n - 1), '',
             '| scenario | what differs | ' + ' | '.join(f'{label} ({unit}): mean difference [95 % CI], '
                                                       'share of the base' for _, label, unit, _ in FIGURES) + ' |',
             '| --- | --- |' + ' ---: |' * len(FIGURES)]
    for name in data['rows']:
        if name == base:
            continue
        cells = []
        for key, _, _, scale in FIGURES:
            p = paired([r[key] for r in data['rows'][base]], [r[key] for r in data['rows'][name]])
            share = f"{100.0 * p['mean'] / p['base_mean']:+.0f} %" if p['base_mean'] else '—'
            cells.append(f"{scale * p['mean']:+.4g} [{scale * p['lo']:+.3g}, {scale * p['hi']:+.3g}], {share}")
        lines.append(f"| `{name}` | {data['scenarios'][name]['description']} | " + ' | '.join(cells) + ' |')
    lines += ['', f'`{base}` itself over the same seeds (the base of the shares):', '',
              '| ' + ' | '.join(f'{label} ({unit})' for _, label, unit, _ in FIGURES) + ' |',
              '|' + ' ---: |' * len(FIGURES),
              '| ' + ' | '.join(f"{scale * float(np.mean([r[key] for r in data['rows'][base]])):.4g}"
                                for key, _, _, scale in FIGURES) + ' |', '', MARGINS_HEAD, '',
              '| scenario | delay to the tugs (s) | ' + ' | '.join(f'{d}: phase margin (deg)' for d in DOF) + ' |',
              '| --- | ---: |' + ' ---: |' * 3]
    for name, ms in data['margins'].items():
        lines.append(f"| `{name}` | {data['scenarios'][name]['delay_s']:g} | "
                     + ' | '.join(f"{m['pm_delayed_deg']:.1f}" for m in ms) + ' |')
    ms = data['margins'][base]
    lines += ['', "The loop's crossover and delay margin with the tugs' lag alone: "
              + '; '.join(f"{m['dof']} {m['crossover_rad_s']:.3f} rad/s, {m['delay_margin_s']:.2f} s" for m in ms)
              + '.']
    for name, sc in data['scenarios'].items():
        if name == base:
            continue
        if sc['delay_s'] == 0.0:
            lines.append(f"`{name}` adds no delay to the loop (its margins are `{base}`'s): the observer predicts "
                         f"between its fixes at {sc['gnss_rate_hz']:g} Hz, so what it costs is in the estimate.")
            continue
        lost = [(m['dof'], m['pm_deg'] - d['pm_delayed_deg']) for m, d in zip(ms, data['margins'][name], strict=True)]
        lines.append(f"`{name}`'s {sc['delay_s']:g} s takes " + ', '.join(f'{x:.1f} deg of {dof}\'s'
                                                                          for dof, x in lost)
                     + ' phase margin (the delay times each crossover).')
    if wall is not None:
        lines += render_wall(wall)
    return '\n'.join(lines) + '\n'


HEAD = """# Timing: what slower sensing, a delayed radio link and running off the lockstep cost

<!-- generated by `scripts/tugdp timing` from docs/data/timing.json: do not edit -->

`{base}` beside each bundled timing scenario on the same seeds ({first} to {last}, {n} seeds),
in the lockstep, where a delay is exact (whole control periods of 0.1 s) and the node system
equals the in-process run bit for bit. Each figure is the paired difference scenario minus
`{base}` on a seed, its mean over the seeds with the 95 % confidence interval (Student's t,
{n} - 1 degrees of freedom) and as a share of `{base}`'s mean. A link's latency holds a tug's
command back by whole periods (`links.latency_steps`); in the hosts layout `links.netem_delay_ms`
delays the packets on the tug's network link in wall time as well, which the lockstep waits out:
it costs wall time there, not control quality."""

WALL_HEAD = """## Off the lockstep against the lockstep

`{name}` ({description}) on seeds {first} to {last} ({n} seeds), each run twice: as nodes off
the lockstep (`run.clock: wall`, at x{x:g}, one run at a time on this 2-core machine with nothing
else on it; every stage on its trigger with the newest of its other inputs, the plant on its
own timer holding the tugs' latest reports) and in the lockstep (in process, which the node
system equals bit for bit). Each figure is the paired difference wall minus lockstep on a seed,
its mean over the seeds with the 95 % confidence interval (Student's t, {n} - 1 degrees of
freedom) and as a share of the lockstep's mean."""

MARGINS_HEAD = """What the linearised SMC says (tugdp_control.margins: the loop of each DOF with the tugs'
first-order lag and the delay e^(-s T) of the link, K_p = M Lambda G' and K_d = M (Lambda + G')
- D inside the boundary layer): its phase margin at the crossover, with each scenario's delay."""



def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp timing', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seeds', type=int, default=SEEDS, help=f'seeds per scenario (default {SEEDS})')
    ap.add_argument('--render-only', action='store_true', help='render docs/timing.md from its data, no runs')
    ap.add_argument('--store', type=Path, default=Path('runs') / 'timing' / sweep.STORE_NAME)
    ap.add_argument('--workers', type=int, help='local worker processes (default: one per core)')
    ap.add_argument('--fresh', action='store_true', help='forget the stored runs, start over')
    ap.add_argument('--wall', action='store_true', help=f'{WALL} off the lockstep against the lockstep (about '
                    f'{bundled.load(WALL)["run.duration_s"] / WALL_RTF / 60 + 0.5:.0f} min of wall time a seed)')
    ap.add_argument('--wall-runs', type=Path, default=Path('runs') / 'timing-wall',
                    help='where --wall keeps each wall run (a later call runs only the seeds missing)')
    a = ap.parse_args(argv)
    if a.wall:
        if a.seeds < 2:
            print('tugdp timing: --seeds must be at least 2 (a confidence interval needs two)', file=sys.stderr)
            return 2
        try:
            pairs = wall_pairs(a.seeds, a.wall_runs)
        except RuntimeError as exc:
            print(f'tugdp timing: {exc}', file=sys.stderr)
            return 1
        WALL_DATA.write_text(json.dumps(pairs, indent=1, allow_nan=False) + '\n')
    elif not a.render_only:
        if a.seeds < 2:
            print('tugdp timing: --seeds must be at least 2 (a confidence interval needs two)', file=sys.stderr)
            return 2
        tasks = [sweep.Task(f'{name}|{FIRST_SEED + i}', (name, FIRST_SEED + i), f'{name} seed {FIRST_SEED + i}')
                 for i in range(a.seeds) for name in (BASE, *TIMING)]
        inputs = sweep.fingerprint([scenario.dump(bundled.load(n)) for n in (BASE, *TIMING)])
        outcome = sweep.run('timing', one, tasks, a.store, inputs, workers=a.workers, fresh=a.fresh)
        if outcome.failed:
            print(f'tugdp timing: {len(outcome.failed)} runs failed: {sorted(outcome.failed)[:5]}', file=sys.stderr)
            return 1
        DATA.parent.mkdir(parents=True, exist_ok=True)
        DATA.write_text(json.dumps(gather(outcome.results, a.seeds), indent=1, allow_nan=False) + '\n')
    DOC.write_text(render(json.loads(DATA.read_text()),
                          json.loads(WALL_DATA.read_text()) if WALL_DATA.exists() else None))
    print(f'tugdp timing: {DOC} from {DATA}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
