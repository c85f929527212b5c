"""What every part of the bench measures with: its helper processes run and checked, a lockstep
run of the node system timed by the plant (and traced), the ring and graph floors, the
in-process loop, runs alternated between two settings, the best of repeated runs.

`scripts/tugdp bench` (tugdp_dev.bench) and its parts run by themselves (tugdp_dev.bench_live,
bench_sweep, bench_tugs) import this; it imports none of them.
"""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_core import build as core_build
from tugdp_core import graph as topics
from tugdp_core import scenario
from tugdp_dev import skeleton, steptrace
from tugdp_ros import lifecycle
from tugdp_ros import node as rt
from tugdp_sim import closed_loop
from tugdp_tug import build as tug_build

TEARDOWN_WAIT_S = 15.0  # a helper's teardown watchdog (ring/skeleton TEARDOWN_S) ends it before this


class BenchError(RuntimeError):
    pass


def python(module: str, *args: str) -> list[str]:
    """The command running `module` (python -m) in this interpreter."""
    return [sys.executable, '-m', module, *args]


def child_env(**extra: str) -> dict[str, str]:
    """This process's environment (loopback, our domain; the tools installed) with `extra`."""
    return dict(os.environ, **extra)


def processes(what: str, lead: list[str], others: list[list[str]], timeout_s: float) -> str:
    """Run `others` in the background and `lead` to its end; the lead's last stdout line.

    Every process must exit 0, or with TEARDOWN_HUNG once its work is done (rclpy's teardown
    hung and its watchdog ended it: a warning, the measurement stands); BenchError otherwise.
    """
    env = child_env()
    bg = [subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL) for cmd in others]
    try:
        done = subprocess.run(lead, env=env, capture_output=True, text=True, timeout=timeout_s, check=False)
    finally:
        for p in bg:
            try:
                p.wait(timeout=TEARDOWN_WAIT_S)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    codes = [done.returncode] + [p.returncode for p in bg]
    lines = done.stdout.strip().splitlines()
    if not lines or any(c not in (0, lifecycle.TEARDOWN_HUNG) for c in codes):
        raise BenchError(f'{what} failed (exit codes {codes}): {done.stderr.strip()[-500:]}')
    if lifecycle.TEARDOWN_HUNG in codes:
        hung = codes.count(lifecycle.TEARDOWN_HUNG)
        print(f'tugdp bench: warning: {what}: {hung} process(es) hung in rclpy\'s teardown '
              'after their work and were ended by their watchdog', file=sys.stderr, flush=True)
    return lines[-1]


def best_of(runs: list[dict[str, Any]], key: str) -> dict[str, Any]:
    """The run with the least `key`, with every run's `key` beside it as runs_<key> (on a
    shared machine load from elsewhere only adds time, so the best run is the system's own cost)."""
    return {**min(runs, key=lambda r: r[key]), f'runs_{key}': [r[key] for r in runs]}


def floor(rounds: int, mode: str = 'typed', sink: bool = False, composed: bool = False,
          repeats: int = 1) -> dict[str, Any]:
    """Median ms per round of the ring (one process per hop of topics.CHAIN; with `composed`
    every hop a node of one process), the best of `repeats` rings."""
    n = len(topics.CHAIN)
    common = ['--count', str(n), '--rounds', str(rounds), '--mode', mode]
    runs = []
    for _ in range(repeats):
        if composed:
            out = processes('ring (composed)', python('tugdp_dev.ring', '--composed', *common,
                                                      *(['--sink'] if sink else [])), [], 120 + rounds * 0.05)
        else:
            ring_of = [python('tugdp_dev.ring', '--index', str(i), *common) for i in range(n + (1 if sink else 0))]
            out = processes(f'ring ({mode}{", sink" if sink else ""})', ring_of[0], ring_of[1:], 120 + rounds * 0.05)
        times = json.loads(out)['ms_per_round']
        runs.append({'ms_per_round': statistics.median(times), 'p90_ms': float(np.percentile(times, 90)),
                     'mean_ms': statistics.fmean(times), 'rounds': rounds})
    return best_of(runs, 'ms_per_round')


def cpu_ms_per_step(reports: dict[str, dict[str, Any]], steps: int) -> dict[str, float]:
    """Each process's CPU time (ms, every thread) per step, from readiness to exit."""
    return {name: 1e3 * (r['cpu_s'] - r['cpu_ready_s']) / steps for name, r in reports.items()}


def graph_floor(steps: int, work: Path, composed: bool = False, raw: bool = False, repeats: int = 1,
                sim_time: bool = True) -> dict[str, Any]:
    """ms per step of the graph's traffic with nothing computed (tugdp_dev.skeleton): the
    processes (a tug each), endpoints, types, QoS, sim-time clocks and joins of the node system.
    With `composed` every node in one process on one executor, as --layout composed (`raw`:
    CDR bytes, no message conversion); without `sim_time` no time source on /clock (what the
    seven cost). The best of `repeats` runs."""
    runs = []
    flags = [*(['--raw'] if raw else []), *([] if sim_time else ['--no-sim-time'])]
    kind = 'composed' if composed else 'processes'
    what = ', '.join([kind, *(f.lstrip('-').replace('-', ' ') for f in flags)])
    names = ('plant', *(n for n in skeleton.NAMES if n != 'plant'))  # the plant leads
    for i in range(repeats):
        tag = '-'.join([kind, *(f.lstrip('-') for f in flags), str(i)])
        if composed:
            report = work / f'skeleton-{tag}.json'
            cmd = python('tugdp_dev.skeleton', '--composed', '--steps', str(steps), '--report', str(report), *flags)
            run = json.loads(processes(f'graph floor ({what})', cmd, [], 120 + steps * 0.05))
            run['cpu_ms_per_step'] = cpu_ms_per_step({'composed': json.loads(report.read_text())}, steps)
        else:
            reports = {name: work / f'skeleton-{tag}-{name}.json' for name in names}
            cmds = [python('tugdp_dev.skeleton', '--node', name, '--steps', str(steps), '--report',
                           str(reports[name]), *flags) for name in names]
            run = json.loads(processes(f'graph floor ({what})', cmds[0], cmds[1:], 120 + steps * 0.05))
            run['cpu_ms_per_step'] = cpu_ms_per_step({n: json.loads(f.read_text()) for n, f in reports.items()},
                                                     steps)
        runs.append(run)
    return best_of(runs, 'ms_per_step')


def lockstep(sc: scenario.Scenario, work: Path, label: str, trace: bool = True,
             layout: str = 'processes', extra: tuple[str, ...] = ()) -> dict[str, Any]:
    """The node system through `scripts/tugdp run --layout LAYOUT [EXTRA]` (no plots), timed by the plant."""
    out = work / label
    scenario_file = work / f'{label}.yaml'
    scenario_file.write_text(scenario.dump(sc))
    env = child_env(**{rt.TRACE_ENV: str(out / 'trace')}) if trace else child_env()
    proc = subprocess.run(python('tugdp_dev.run', '--scenario', str(scenario_file), '--out', str(out),
                                 '--no-plots', '--layout', layout, *extra), env=env, capture_output=True, text=True,
                          timeout=600 + 0.1 * core_build.steps(sc), check=False)
    if proc.returncode != 0:
        raise BenchError(f'lockstep run {label} failed (exit {proc.returncode}): {proc.stderr.strip()[-800:]}')
    summary = json.loads((out / 'summary.json').read_text())
    if summary['missed_deadlines']:
        raise BenchError(f'lockstep run {label}: {summary["missed_deadlines"]} missed deadlines; not a lockstep time')
    result = {'steps': summary['steps'], 'sim_s': summary['sim_duration_s'], 'wall_s': summary['wall_time_s'],
              'ms_per_step': 1e3 * summary['wall_time_s'] / summary['steps'],
              'real_time_factor': summary['real_time_factor'], 'bag': str(out / 'bag')}
    result['cpu_ms_per_step'] = cpu_ms_per_step(
        {name: json.loads((out / 'logs' / f'{name}.json').read_text())
         for name in topics.start_order(tug_build.count(sc))}, summary['steps'])
    if trace:
        result['timeline'] = steptrace.timeline(out / 'trace')
    return result


def inprocess(sc: scenario.Scenario, repeats: int = 5) -> dict[str, Any]:
    """The whole closed loop (construction included), best of `repeats` runs: on a shared
    machine other load only ever adds time, so the best run is the loop's own cost; the
    median is kept beside it."""
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run = closed_loop.simulate(sc)
        walls.append(time.perf_counter() - t0)
    steps = len(run.series['t']) - 1
    wall = min(walls)
    return {'steps': steps, 'wall_s': wall, 'us_per_step': 1e6 * wall / steps,
            'real_time_factor': float(sc['run.duration_s']) / wall, 'runs_s': walls, 'runs': repeats,
            'median_us_per_step': 1e6 * statistics.median(walls) / steps}


Runner = Callable[[scenario.Scenario, Path, str], dict[str, Any]]  # (scenario, work, label) -> a lockstep run


def alternating(sc: scenario.Scenario, work: Path, sim_s: float, pairs: int, name: str,
                settings: dict[str, dict[str, Any]], runners: dict[str, Runner] | None = None
                ) -> dict[str, list[dict[str, Any]]]:
    """Lockstep runs of sim_s with each of two settings ({'with': values, 'without': values},
    scenario keys as with_values takes them), `pairs` times, in turn ABBA so neither always
    goes first: each setting's runs, in order. A setting in `runners` is run by its runner
    instead of an untraced lockstep."""
    runs: dict[str, list[dict[str, Any]]] = {label: [] for label in settings}
    labels = list(settings)
    for i in range(pairs):
        for label in labels if i % 2 == 0 else labels[::-1]:
            run = (runners or {}).get(label) or (lambda s, w, lab: lockstep(s, w, lab, trace=False))
            runs[label].append(run(sc.with_values(run__duration_s=sim_s, **settings[label]), work,
                                   f'{name}-{label}-{i}'))
    return runs
