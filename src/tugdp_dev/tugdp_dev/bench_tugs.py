"""`scripts/tugdp bench --tugs-only`: what the tugs as nodes of their own cost and how soon a
silent one is counted lost, each against a baseline measured in the same run.

- silence: `kill -9` of a tug's process mid-run (paper, processes, paced at 10 x real time so
  the kill lands mid-step), the wall time until the plant counts it lost (its report's step
  deadline is report_deadline_s, 2 s; the target is that plus 0.5 s), and how it was seen;
- processes: the 1500 s paper run across processes (a tug process each) over the ring floor
  of as many processes as the chain has hops (tug included), measured the same minute, and
  beside both the graph floor of the same processes (tugdp_dev.skeleton: the graph's
  traffic with nothing computed), with and without the seven time sources on /clock: what
  the graph alone costs against the ring before any node computes;
- composed: the same run as one process, its real-time factor and its ratio to the composed
  graph floor (the graph's traffic with nothing computed, the paper's four tugs among it), and
  the bound the floor and the cores (the in-process step) leave: the real-time factor if the
  nodes' Python glue (messages, admission, bag writing) cost nothing.

Writes docs/data/tugs_bench.json with --doc; docs/reliability.md renders it.
"""
from __future__ import annotations

import json
import os
import signal
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

from tugdp_core import build as core_build
from tugdp_core import graph, scenario
from tugdp_dev import benchrun, checkout

ROOT = checkout.ROOT
DATA = ROOT / 'docs' / 'data' / 'tugs_bench.json'
REPORT_DEADLINE_S = 2.0  # the plant's report_deadline_s (its default)
SILENCE_TARGET_S = REPORT_DEADLINE_S + 0.5
COMPOSED_TARGET = 40.0  # x real time, 1500 s paper
PROCESSES_TARGET = 3.5  # x the ring floor


def silence(sc: scenario.Scenario, work: Path, runs: int) -> dict[str, Any]:
    """Wall seconds from `kill -9` of tug_(1 + i mod N)'s process to the plant counting it lost."""
    n = len(sc['tugs.contact_x_m'])
    rows = []
    for i in range(runs):
        tug = f'tug_{1 + i % n}'
        out = work / f'silence-{i}'
        f = work / f'silence-{i}.yaml'
        f.write_text(scenario.dump(sc.with_values(run__duration_s=120.0)))
        with (work / f'silence-{i}.stderr').open('w') as err:
            proc = subprocess.Popen(benchrun.python('tugdp_dev.run', '--scenario', str(f), '--out', str(out),
                                                    '--no-plots', '--real-time-factor', '10'),
                                    env=benchrun.child_env(), stdout=subprocess.DEVNULL, stderr=err)
        try:
            log, end = out / 'logs' / 'plant.log', time.monotonic() + 120.0
            while not (log.exists() and 'sim time starts' in log.read_text(errors='replace')):
                if proc.poll() is not None or time.monotonic() > end:
                    raise benchrun.BenchError(f'tug silence run {i}: sim time did not start (see {out / "logs"})')
                time.sleep(0.05)
            time.sleep(3.0 + 0.37 * i)  # some 30 s of sim time, a different moment within a step each run
            found = subprocess.run(['pgrep', '-f', f'lib/tugdp_tug/tug --ros-args .*__ns:=/{tug} .*{out}'],
                                   capture_output=True, text=True).stdout.split()
            if len(found) != 1:
                raise benchrun.BenchError(f'tug silence run {i}: expected one {tug} process, found {found}')
            os.kill(int(found[0]), signal.SIGKILL)
            killed = time.time()
            proc.wait(timeout=300)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        if proc.returncode != 0:
            raise benchrun.BenchError(f'tug silence run {i}: exit {proc.returncode}, expected 0 (the run survives)')
        events = json.loads((out / 'logs' / 'plant.json').read_text())['fleet_events']
        lost = [e for e in events if e['event'] == 'lost' and f'tug_{e["tug"]}' == tug]
        if not lost:
            raise benchrun.BenchError(f'tug silence run {i}: the plant never counted {tug} lost')
        rows.append({'tug': tug, 'to_lost_s': float(lost[0]['epoch_s']) - killed, 'step': lost[0]['step'],
                     'detected_by': lost[0]['detected_by']})
    times = [r['to_lost_s'] for r in rows]
    return {'runs': runs, 'rows': rows, 'max_s': max(times), 'median_s': statistics.median(times),
            'report_deadline_s': REPORT_DEADLINE_S, 'target_s': SILENCE_TARGET_S,
            'by': sorted({r['detected_by'] for r in rows})}


def measure(sc: scenario.Scenario, work: Path, repeats: int = 2, silence_runs: int = 5,
            rounds: int = 3000) -> dict[str, Any]:
    """Every figure of this part (the 1500 s runs at sc's length)."""
    out: dict[str, Any] = {'scenario': sc.name, 'tugs': len(sc['tugs.contact_x_m']), 'hops': len(graph.CHAIN),
                           'steps': core_build.steps(sc)}
    print('tugdp bench: tugs: a killed tug counted lost ...', flush=True)
    out['silence'] = silence(sc, work, silence_runs)
    print('tugdp bench: tugs: ring floor, processes ...', flush=True)
    ring = benchrun.floor(rounds, repeats=repeats)
    floor_steps = min(core_build.steps(sc), rounds)
    skeleton = benchrun.graph_floor(floor_steps, work, repeats=repeats)
    no_clock = benchrun.graph_floor(floor_steps, work, repeats=repeats, sim_time=False)
    procs = benchrun.best_of([benchrun.lockstep(sc, work, f'tugs-processes-{i}', trace=False) for i in range(repeats)],
                          'ms_per_step')
    out['processes'] = {'ms_per_step': procs['ms_per_step'], 'real_time_factor': procs['real_time_factor'],
                        'runs_ms_per_step': procs['runs_ms_per_step'], 'floor_ms_per_round': ring['ms_per_round'],
                        'runs_floor_ms_per_round': ring['runs_ms_per_round'],
                        'over_floor': procs['ms_per_step'] / ring['ms_per_round'], 'target': PROCESSES_TARGET,
                        # CPU (ms a step, every process from readiness to exit): over two cores
                        # the step is at least half the total; the tug processes' share of it
                        'cpu_ms_per_step': sum(procs['cpu_ms_per_step'].values()),
                        'tugs_cpu_ms_per_step': sum(v for k, v in procs['cpu_ms_per_step'].items()
                                                    if graph.tug_of(k)),
                        # the same processes' traffic alone, on the ring's scale
                        'graph_floor_ms_per_step': skeleton['ms_per_step'],
                        'graph_floor_over_floor': skeleton['ms_per_step'] / ring['ms_per_round'],
                        'graph_floor_cpu_ms_per_step': sum(skeleton['cpu_ms_per_step'].values()),
                        'no_sim_time_graph_floor_ms_per_step': no_clock['ms_per_step'],
                        'no_sim_time_graph_floor_over_floor': no_clock['ms_per_step'] / ring['ms_per_round'],
                        'no_sim_time_graph_floor_cpu_ms_per_step': sum(no_clock['cpu_ms_per_step'].values()),
                        'time_sources': len(graph.sim_time_nodes(out['tugs'])),
                        'deliveries': graph.deliveries(out['tugs'])}
    print('tugdp bench: tugs: composed ...', flush=True)
    floor = benchrun.graph_floor(min(core_build.steps(sc), 3000), work, composed=True, repeats=repeats)
    comp = benchrun.best_of([benchrun.lockstep(sc, work, f'tugs-composed-{i}', trace=False, layout='composed')
                          for i in range(repeats)], 'ms_per_step')
    # What the floors leave: the graph's traffic (the floor) plus the cores (the in-process
    # step) is a composed step with the nodes' Python glue costing nothing.
    cores = benchrun.inprocess(sc, repeats=2)
    h_ms = 1e3 * float(sc['run.control_period_s'])
    bound_ms = floor['ms_per_step'] + 1e-3 * cores['us_per_step']
    glue_ms = comp['ms_per_step'] - bound_ms
    out['composed'] = {'ms_per_step': comp['ms_per_step'], 'real_time_factor': comp['real_time_factor'],
                       'runs_ms_per_step': comp['runs_ms_per_step'], 'graph_floor_ms_per_step': floor['ms_per_step'],
                       'over_graph_floor': comp['ms_per_step'] / floor['ms_per_step'], 'target': COMPOSED_TARGET,
                       'cores_ms_per_step': 1e-3 * cores['us_per_step'],
                       'bound_real_time_factor': h_ms / bound_ms, 'glue_ms_per_step': glue_ms,
                       # the share of the glue the target needs gone (> 1: even none would not do)
                       'glue_cut_needed': (comp['ms_per_step'] - h_ms / COMPOSED_TARGET) / glue_ms}
    return out


def line(r: dict[str, Any]) -> str:
    s, p, c = r['silence'], r['processes'], r['composed']
    return (f'  tugs ({r["tugs"]} tug processes, {r["hops"]} hops): a killed tug counted lost after at most '
            f'{s["max_s"]:.3f} s (median {s["median_s"]:.3f}, {s["runs"]} runs, by {", ".join(s["by"])}; '
            f'target {s["target_s"]:g} s); processes {p["ms_per_step"]:.3f} ms a step, '
            f'{p["real_time_factor"]:.1f} x real time, {p["over_floor"]:.2f} x the {p["floor_ms_per_round"]:.3f} ms '
            f'ring (target <= {p["target"]:g}; {p["cpu_ms_per_step"]:.3f} ms of CPU a step, '
            f'{p["tugs_cpu_ms_per_step"]:.3f} of it the tugs\'; the graph alone {p["graph_floor_over_floor"]:.2f} x, '
            f'{p["no_sim_time_graph_floor_over_floor"]:.2f} x without its time sources); '
            f'composed {c["real_time_factor"]:.1f} x real time, {c["over_graph_floor"]:.2f} x its graph floor '
            f'(target >= {c["target"]:g} x; at most {c["bound_real_time_factor"]:.1f} x with no glue, the target '
            f'needs {100 * c["glue_cut_needed"]:.0f} % of the {c["glue_ms_per_step"]:.3f} ms glue gone)')
