"""`scripts/tugdp bench`: how fast the lockstep runs, against the rclpy floor measured in the
same run on the same machine; the in-process loop; the allocator against scipy's lsq_linear.

    floor       a ring of as many rclpy processes as the lockstep chain has hops (topics.CHAIN),
                each forwarding the chain's largest message (typed, as a node takes it) on the
                nodes' executor and QoS; also raw bytes, and with a sink on every ring topic
                (what the recorder adds)
    graph floor the node system's graph with nothing computed (tugdp_dev.skeleton): its seven
                processes, endpoints, types, QoS, sim-time clocks and joins
    lockstep    the node system on the scenario (default paper, its full duration, 10 Hz),
                traced: where a step's wall time goes (tugdp_dev.steptrace); with the
                graph floor, every process's CPU time per step
    composed    the same node system as ONE process, every node on one executor (--layout
                composed), against its own floor: the ring's nodes in one process; traced
                too, for where a composed step goes
    in-process  the closed loop of the cores on the same scenario (best of 5 runs)
    allocation  Allocator.allocate on every demand the lockstep run recorded, and
                scipy.optimize.lsq_linear on the same demands: time and optimal cost
    scene       the lockstep with the scene at the scenario's scene.rate_hz over the lockstep
                with none (0 Hz), alternating short runs, best of each (`scene_slowdown`);
                --scene-only measures this alone

    flush       the lockstep with the recorder flushing every recording.flush_period_s (what
                bounds a crash's loss) over flushing once, alternating runs, best of each
                (`flush_slowdown`); --flush-only measures this alone
    node death  kill -9 of the observer mid-run to the launcher's exit, against the 2 s exit
                target (`death_exit_max_s`); --death-only measures this alone
    live view   --live-only (tugdp_dev.bench_live): the lockstep with the live view on and a
                viewer taking every channel over the same run without (`live_slowdown`)
    observers   --observers-only (tugdp_dev.bench_observers): an observer step in process, the
                Kalman filter over the passive observer, each with and without the adaptive
                wave peak estimate (`kalman_over_passive`, `kalman_over_passive_adaptive`)
    sweep       --sweep-only (tugdp_dev.bench_sweep): the sweep layer's task alone (x real time,
                where its step goes), tasks/s on 1 and 2 workers against a plain process pool,
                a two-node Dask cluster in network namespaces against the same seeds run locally;
                with --doc into docs/data/sweep_bench.json and docs/sweeps.md

Writes JSON (--out FILE, default runs/bench-<timestamp>.json) and prints a table. --scaling
adds the cost per step at other control rates and run lengths; --doc adds both executors,
writes docs/data/bench.json and then, from it, every generated block of docs/performance.md
and docs/usage.md (tugdp_dev.bench_doc, which turns the JSON into text and measures nothing;
`--doc --render-only` runs only that). --quick shortens everything (for the test suite; its
numbers are not the benchmark).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
from rclpy.serialization import serialize_message
from scipy.optimize import lsq_linear

from tugdp_allocation import build as allocation_build
from tugdp_analysis import bagseries, replay, sweep
from tugdp_core import graph as topics
from tugdp_core import scenario
from tugdp_dev import bench_doc, bench_live, bench_observers, bench_sweep, bench_tugs, benchrun, hosts, ring, skeleton
from tugdp_ros.convert import message_class
from tugdp_sim import bag, bundled


def chain_message_bytes() -> dict[str, int]:
    """CDR size of each message on the lockstep chain (default content: every array is fixed size)."""
    return {topic: len(serialize_message(message_class(topics.TYPES[topic])())) for topic in topics.CHAIN_TOPICS}


def best_lockstep(sc: scenario.Scenario, work: Path, label: str, repeats: int,
                  layout: str = 'processes') -> dict[str, Any]:
    """The best of `repeats` untraced runs (best_of), with the timeline of one more, traced run."""
    best = benchrun.best_of([benchrun.lockstep(sc, work, f'{label}-{i}', trace=False, layout=layout)
                             for i in range(repeats)], 'ms_per_step')
    traced = benchrun.lockstep(sc, work, f'{label}-traced', layout=layout)
    return {**best, 'timeline': traced['timeline'], 'traced_ms_per_step': traced['ms_per_step']}


def layout_run(sc: scenario.Scenario, work: Path, layout: str, reference_bag: Path) -> dict[str, Any]:
    """One untraced run of `layout`, its bag compared message for message with `reference_bag`
    (replay.compare_bags: stamps identical, floats within 1e-9). `hosts` needs root and iproute2:
    without them the result says why and nothing is run."""
    if layout == 'hosts':
        try:
            hosts.check_usable()
        except hosts.HostsError as exc:
            return {'skipped': str(exc)}
    run = benchrun.lockstep(sc, work, f'layout-{layout}', trace=False, layout=layout)
    problems = replay.compare_bags(reference_bag, Path(run['bag']))
    return {**{k: v for k, v in run.items() if k != 'bag'}, 'bag_problems': problems}


def node_death(sc: scenario.Scenario, work: Path, runs: int, node: str = 'observer') -> dict[str, Any]:
    """Wall seconds from `kill -9` of `node` to the exit of `scripts/tugdp run` (processes,
    paced at 10 x real time so the kill lands mid-run), `runs` times, against the 2 s exit
    target (bench_doc.TARGETS).
    Each run must fail naming the node and leave its bag readable."""
    times = []
    for i in range(runs):
        out = work / f'death-{i}'
        scenario_file = work / f'death-{i}.yaml'
        scenario_file.write_text(scenario.dump(sc.with_values(run__duration_s=600.0)))
        err_file = work / f'death-{i}.stderr'  # a file, not a pipe: nobody reads it until the run ends
        with err_file.open('w') as err_out:
            proc = subprocess.Popen(benchrun.python('tugdp_dev.run', '--scenario', str(scenario_file), '--out',
                                                    str(out), '--no-plots', '--real-time-factor', '10'),
                                    env=benchrun.child_env(), stdout=subprocess.DEVNULL, stderr=err_out)
        try:
            log, end = out / 'logs' / f'{topics.TIME_AUTHORITY}.log', time.monotonic() + 120.0
            while not (log.exists() and 'sim time starts' in log.read_text(errors='replace')):
                if proc.poll() is not None or time.monotonic() > end:
                    raise benchrun.BenchError(f'node death run {i}: sim time did not start (see {out / "logs"})')
                time.sleep(0.05)
            time.sleep(2.0)  # some 20 s of sim time recorded
            found = subprocess.run(['pgrep', '-f', f'lib/.*/{node} --ros-args.*{out}'], capture_output=True,
                                   text=True).stdout.split()
            if len(found) != 1:
                raise benchrun.BenchError(f'node death run {i}: expected one {node} process, found {found}')
            os.kill(int(found[0]), signal.SIGKILL)
            t0 = time.perf_counter()
            proc.wait(timeout=120)
            times.append(time.perf_counter() - t0)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        err = err_file.read_text(errors='replace')
        if proc.returncode != 1 or f'node {node} died' not in err:
            raise benchrun.BenchError(f'node death run {i}: exit {proc.returncode}, expected 1 naming {node}: '
                                      f'{err[-500:]}')
        if not sum(1 for _ in bag.read(out / 'bag')):  # finalised: readable to the end (BagError if not)
            raise benchrun.BenchError(f'node death run {i}: the bag {out / "bag"} holds no message')
    return {'node': node, 'runs': runs, 'runs_s': times, 'max_s': max(times), 'median_s': statistics.median(times)}


def allocation(sc: scenario.Scenario, bag_dir: Path) -> dict[str, Any]:
    """The allocator and lsq_linear on the demands recorded in a bag; time per call and cost."""
    series, _ = bagseries.read_series(bag_dir)
    demands, available = series['tau_c'], series['available']
    alloc = allocation_build.allocator(sc)
    W_half = np.linalg.cholesky(alloc.W).T  # W = W_half' W_half
    A = np.vstack([W_half @ alloc.B, np.sqrt(alloc.eps) * np.eye(alloc.tugs.n)])
    uppers = [np.where(avail, alloc.tugs.f_max, 0.0) for avail in available]
    # Each solver in a pass of its own over the demands, as it runs in a node (one call a step).
    t_osqp, f_osqp = [], []
    for tau, upper in zip(demands, uppers, strict=True):
        t0 = time.perf_counter()
        res = alloc.allocate(tau, upper)
        t_osqp.append(time.perf_counter() - t0)
        f_osqp.append(res.f)
    t_lsq, f_lsq = [], []
    for tau, upper in zip(demands, uppers, strict=True):
        b = np.concatenate([W_half @ tau, np.sqrt(alloc.eps) * np.full(alloc.tugs.n, alloc.preload)])
        t0 = time.perf_counter()
        ref = lsq_linear(A, b, bounds=(np.zeros(alloc.tugs.n), np.maximum(upper, 1e-300)), method='bvls', tol=1e-12)
        t_lsq.append(time.perf_counter() - t0)
        f_lsq.append(np.clip(ref.x, 0.0, upper))  # lsq_linear needs lo < hi: a lost tug's 1e-300 N goes
    gaps = [abs(alloc.cost(f, tau) - alloc.cost(g, tau)) / max(alloc.cost(g, tau), 1e-12)
            for f, g, tau in zip(f_osqp, f_lsq, demands, strict=True)]
    us = 1e6 * np.array(t_osqp)
    recorded = np.asarray(series['f'], dtype=float)
    return {'calls': len(us), 'median_us': float(np.median(us)), 'p99_us': float(np.percentile(us, 99)),
            'lsq_median_us': float(np.median(1e6 * np.array(t_lsq))), 'max_cost_gap': float(max(gaps)),
            'max_force_vs_recorded_n': float(np.max(np.abs(np.array(f_osqp) - recorded)))}


def scene_slowdown(sc: scenario.Scenario, work: Path, sim_s: float, pairs: int) -> dict[str, Any]:
    """ms per step of the node system with the scene (the scenario's scene.rate_hz) and without
    (0 Hz), in `pairs` alternating pairs of runs of sim_s; the slowdown is the best with over
    the best without (on a shared machine other load only adds time, so each best is the
    system's own cost)."""
    rate = float(sc['scene.rate_hz'])
    if rate <= 0.0:
        raise benchrun.BenchError(f'scene.rate_hz of {sc.name} is {rate}: no scene to measure')
    runs = benchrun.alternating(sc, work, sim_s, pairs, 'scene', {'with': {'scene__rate_hz': rate},
                                                          'without': {'scene__rate_hz': 0.0}})
    walls = {label: [r['ms_per_step'] for r in rs] for label, rs in runs.items()}
    drawn = {label: [int(json.loads((Path(r['bag']).parent / 'summary.json').read_text())['message_counts']
                         .get('/' + topics.SCENE_MARKERS, 0)) for r in rs]
             for label, rs in runs.items()}  # scene/markers messages of each run
    return {'rate_hz': rate, 'sim_s': sim_s, 'pairs': pairs, 'with_ms_per_step': walls['with'],
            'without_ms_per_step': walls['without'], 'with_scenes': drawn['with'], 'without_scenes': drawn['without'],
            'slowdown': min(walls['with']) / min(walls['without'])}


def flush_slowdown(sc: scenario.Scenario, work: Path, sim_s: float, pairs: int) -> dict[str, Any]:
    """ms per step of the node system with the recorder flushing every recording.flush_period_s
    (the crash bound) and flushing once (a period of the whole run: chunks closed only at their
    1 MiB), alternating pairs of sim_s runs, best of each; also the recorder's own CPU per step
    and the bag's size with and without."""
    period = float(sc['recording.flush_period_s'])
    runs = benchrun.alternating(sc, work, sim_s, pairs, 'flush', {'with': {'recording__flush_period_s': period},
                                                          'without': {'recording__flush_period_s': sim_s}})
    walls = {label: [r['ms_per_step'] for r in rs] for label, rs in runs.items()}
    cpus = {label: [r['cpu_ms_per_step'][topics.RECORDER] for r in rs] for label, rs in runs.items()}
    sizes = {label: bag.mcap_file(Path(rs[-1]['bag'])).stat().st_size for label, rs in runs.items()}
    return {'period_s': period, 'sim_s': sim_s, 'pairs': pairs, 'with_ms_per_step': walls['with'],
            'without_ms_per_step': walls['without'], 'with_bytes': sizes['with'], 'without_bytes': sizes['without'],
            'recorder_cpu_with_ms_per_step': cpus['with'], 'recorder_cpu_without_ms_per_step': cpus['without'],
            'recorder_cpu_ratio': statistics.median(cpus['with']) / statistics.median(cpus['without']),
            'slowdown': min(walls['with']) / min(walls['without'])}


def scaling(base: scenario.Scenario, work: Path, quick: bool) -> dict[str, Any]:
    """Cost per step against the control rate (fixed sim time) and the run length (fixed rate)."""
    rates = (10.0, 20.0) if quick else (10.0, 20.0, 40.0)
    sim = 30.0 if quick else 150.0
    lengths = (30.0, 60.0) if quick else (150.0, 600.0, 1500.0)
    runs = [(f'rate{hz:g}', base.with_values(run__control_period_s=1.0 / hz, run__duration_s=sim)) for hz in rates]
    runs += [(f'len{length:g}', base.with_values(run__duration_s=length)) for length in lengths]
    rows = []
    for label, sc in runs:
        node = benchrun.lockstep(sc, work, label, trace=False)
        ip = benchrun.inprocess(sc, repeats=1 if quick else 3)
        rows.append({'control_hz': 1.0 / float(sc['run.control_period_s']), 'sim_s': float(sc['run.duration_s']),
                     'steps': node['steps'], 'lockstep_ms_per_step': node['ms_per_step'],
                     'lockstep_real_time_factor': node['real_time_factor'], 'inprocess_us_per_step': ip['us_per_step']})
    return {'rows': rows}


def executors(sc: scenario.Scenario, work: Path, rounds: int, sim_s: float) -> dict[str, Any]:
    """Floor and lockstep on each executor a node can spin (TUGDP_EXECUTOR), same run."""
    out = {}
    saved = os.environ.get('TUGDP_EXECUTOR')
    try:
        for name in ('events', 'single'):
            os.environ['TUGDP_EXECUTOR'] = name
            f = benchrun.floor(rounds, 'typed')
            node = benchrun.lockstep(sc.with_values(run__duration_s=sim_s), work, f'executor-{name}', trace=False)
            out[name] = {'floor_ms_per_round': f['ms_per_round'], 'lockstep_ms_per_step': node['ms_per_step'],
                         'lockstep_real_time_factor': node['real_time_factor']}
    finally:
        if saved is None:
            os.environ.pop('TUGDP_EXECUTOR', None)
        else:
            os.environ['TUGDP_EXECUTOR'] = saved
    return out


# The parts of the bench that also run by themselves (--scene-only, --flush-only, --death-only):
# each one's top-level figures, as {key in the bench JSON: field of the part's result}
PART_FIGURES = {'scene': {'scene_slowdown': 'slowdown'},
                'flush': {'flush_slowdown': 'slowdown', 'flush_recorder_cpu_ratio': 'recorder_cpu_ratio'},
                'death': {'death_exit_max_s': 'max_s'}}


def part_entries(part: str, r: dict[str, Any]) -> dict[str, Any]:
    """What part `part` (of PART_FIGURES) with result `r` puts in the bench JSON."""
    return {**{key: r[field] for key, field in PART_FIGURES[part].items()}, part: r}


def alone(scenario_name: str, out: Path, part: str, measure: Callable[[Path], dict[str, Any]],
          line: Callable[[dict[str, Any]], str], doc: bool = False) -> int:
    """One part of the bench by itself (PART_FIGURES): measured in a scratch folder, written to
    `out` as {scenario, its part_entries}, its line printed. With `doc`, `out` is the
    documents' bench data: the part and its figures replace theirs there, the rest stays as
    measured, and the generated blocks are rendered again."""
    result: dict[str, Any] = {'scenario': scenario_name}
    if doc:  # read before measuring: a missing or foreign file fails at once
        try:
            result = json.loads(out.read_text())
        except (OSError, ValueError) as exc:
            print(f'tugdp bench: --doc --{part}-only updates the full bench data of {out}: {exc}; '
                  f'run scripts/tugdp bench --doc first', file=sys.stderr)
            return 2
        if result.get('scenario') != scenario_name or part not in result:
            print(f'tugdp bench: {out} holds no {part!r} part of scenario {scenario_name!r}; '
                  f'run scripts/tugdp bench --doc first', file=sys.stderr)
            return 2
    try:
        with tempfile.TemporaryDirectory(prefix='tugdp-bench-') as tmp:
            print(f'tugdp bench: {part} ...', file=sys.stderr, flush=True)
            r = measure(Path(tmp))
    except (benchrun.BenchError, OSError, ValueError, subprocess.TimeoutExpired) as exc:
        print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
        return 1
    # in the documents' data, measured after the rest: the doc says when
    result.update(part_entries(part, {**r, 'measured_alone': datetime.now(UTC).strftime('%Y-%m-%d')} if doc else r))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + '\n')
    print(line(result))
    print(f'tugdp bench: wrote {out}', file=sys.stderr)
    return bench_doc.main(['--json', str(out)]) if doc else 0


def sweep_only(args: argparse.Namespace) -> int:
    """--sweep-only (tugdp_dev.bench_sweep): measured, written, and with --doc rendered into docs/sweeps.md."""
    if args.render_only:
        if not args.doc:
            print('tugdp bench: --render-only goes with --doc', file=sys.stderr)
            return 2
        try:
            changed = bench_sweep.write_doc(json.loads(bench_sweep.DATA.read_text()))
        except (bench_doc.DocError, OSError, ValueError, KeyError) as exc:
            print(f'tugdp bench: FAILED: {exc!r}', file=sys.stderr)
            return 1
        print(f'tugdp bench: {bench_sweep.DOC} {"rewritten" if changed else "unchanged"} from {bench_sweep.DATA}',
              file=sys.stderr)
        return 0
    try:
        sc = bundled.load(args.scenario)
    except scenario.ScenarioError as exc:
        print(f'tugdp bench: {exc}', file=sys.stderr)
        return 2
    stamp = time.strftime('%Y%m%dT%H%M%S')
    target = bench_sweep.DATA if args.doc else (args.out or Path('runs') / f'bench-sweep-{stamp}.json')

    # SIGTERM as Ctrl-C: every cluster and namespace cleaned up
    def stop(_signum: int, _frame: FrameType | None) -> None:
        raise KeyboardInterrupt('SIGTERM')
    old = signal.signal(signal.SIGTERM, stop)
    try:
        with tempfile.TemporaryDirectory(prefix='tugdp-bench-') as tmp:
            r = bench_sweep.measure(sc, args.scenario, Path(tmp), quick=args.quick)
    except (benchrun.BenchError, OSError, ValueError, subprocess.TimeoutExpired, sweep.SweepError) as exc:
        print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('tugdp bench: interrupted; nothing written', file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, old)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(r, indent=2) + '\n')
    if args.doc:
        try:
            if bench_sweep.write_doc(r):
                print(f'tugdp bench: wrote {bench_sweep.DOC}', file=sys.stderr)
        except (bench_doc.DocError, OSError, KeyError) as exc:
            print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
            return 1
    print(bench_sweep.line(r))
    print(f'tugdp bench: wrote {target}', file=sys.stderr)
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='scripts/tugdp bench', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', type=Path, help='JSON file (default: runs/bench-<timestamp>.json)')
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML file (default: paper)')
    ap.add_argument('--scaling', action='store_true', help='also the cost per step at other rates and lengths')
    ap.add_argument('--quick', action='store_true', help='short runs (a check of the tool, not the benchmark)')
    ap.add_argument('--doc', action='store_true',
                    help='--scaling plus both executors; write docs/data/bench.json, then the generated blocks '
                         'of docs/performance.md and docs/usage.md from it')
    ap.add_argument('--scene-only', action='store_true',
                    help="only the scene's slowdown of the lockstep (scene_slowdown; with --doc it replaces "
                         "that part of docs/data/bench.json, and the blocks are rendered again)")
    ap.add_argument('--flush-only', action='store_true',
                    help="only the recorder's crash-bound flushes' slowdown of the lockstep (flush_slowdown; "
                         "with --doc as --scene-only)")
    ap.add_argument('--death-only', action='store_true',
                    help='only the exit after a node death (death_exit_max_s; with --doc as --scene-only)')
    ap.add_argument('--tugs-only', action='store_true',
                    help='only the tugs as nodes: a killed tug counted lost, processes over their ring floor, '
                         'composed real time (tugdp_dev.bench_tugs; with --doc into docs/data/tugs_bench.json)')
    ap.add_argument('--live-only', action='store_true',
                    help='only the live view\'s cost: the lockstep with --live and a viewer taking every channel '
                         'over the same run without (tugdp_dev.bench_live; with --doc into docs/data/'
                         'live_bench.json and docs/visualisation.md)')
    ap.add_argument('--observers-only', action='store_true',
                    help='only the observer step: the Kalman filter over the passive observer (bench_observers)')
    ap.add_argument('--sweep-only', action='store_true',
                    help='only the sweep layer: the task alone and where its step goes, tasks/s on 1 and 2 workers '
                         'against a plain process pool, a two-node cluster in network namespaces '
                         '(tugdp_dev.bench_sweep; with --doc into docs/data/sweep_bench.json and docs/sweeps.md)')
    ap.add_argument('--render-only', action='store_true',
                    help='with --doc: only rewrite the generated blocks from docs/data/bench.json, no run '
                         '(python -m tugdp_dev.bench_doc); with --sweep-only, docs/sweeps.md\'s from '
                         'docs/data/sweep_bench.json')
    return ap


def tugs_only(sc: scenario.Scenario, args: argparse.Namespace) -> int:
    """--tugs-only (tugdp_dev.bench_tugs): measured and written (with --doc to its data file)."""
    stamp = time.strftime('%Y%m%dT%H%M%S')
    target = bench_tugs.DATA if args.doc else (args.out or Path('runs') / f'bench-tugs-{stamp}.json')
    try:
        with tempfile.TemporaryDirectory(prefix='tugdp-bench-') as tmp:
            r = bench_tugs.measure(sc, Path(tmp), silence_runs=2 if args.quick else 5,
                                   repeats=1 if args.quick else 2)
    except (benchrun.BenchError, OSError, ValueError, subprocess.TimeoutExpired) as exc:
        print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
        return 1
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(r, indent=2) + '\n')
    print(bench_tugs.line(r))
    print(f'tugdp bench: wrote {target}', file=sys.stderr)
    return 0


def observers_only(sc: scenario.Scenario, args: argparse.Namespace) -> int:
    """--observers-only (tugdp_dev.bench_observers): measured and written."""
    target = args.out or Path('runs') / f'bench-observers-{time.strftime("%Y%m%dT%H%M%S")}.json'
    r = bench_observers.measure(sc, steps=300 if args.quick else 3000, repeats=1 if args.quick else 5)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps({'scenario': sc.name, **r}, indent=2) + '\n')
    print(bench_observers.line(r))
    print(f'tugdp bench: wrote {target}', file=sys.stderr)
    return 0


def live_only(sc: scenario.Scenario, args: argparse.Namespace) -> int:
    """--live-only (tugdp_dev.bench_live), in a scratch folder."""
    try:
        with tempfile.TemporaryDirectory(prefix='tugdp-bench-') as tmp:
            return bench_live.main(sc, Path(tmp), args.quick, args.doc, args.out)
    except (benchrun.BenchError, OSError, ValueError, subprocess.TimeoutExpired) as exc:
        print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
        return 1


def header(sc: scenario.Scenario, quick: bool, repeats: int) -> dict[str, Any]:
    """The full bench's JSON before any measurement: the run, the machine, the ring's message
    and the graph's size."""
    return {
        'scenario': sc.name, 'control_period_s': float(sc['run.control_period_s']),
        'executor': os.environ.get('TUGDP_EXECUTOR', 'events'), 'quick': quick, 'repeats': repeats,
        'machine': {'cpus': os.cpu_count(), 'python': platform.python_version(), 'platform': platform.platform()},
        'floor_hops': len(topics.CHAIN), 'floor_message': ring.MSG_TYPE.__name__,
        'floor_message_bytes': len(serialize_message(ring.MSG_TYPE())), 'chain_message_bytes': chain_message_bytes(),
        'graph_processes': len(skeleton.NAMES), 'graph_topics': len(skeleton.PER_STEP),
        'graph_readers': topics.deliveries(skeleton.TUGS)}


@dataclass(frozen=True)
class Layouts:
    """What the full bench measures first, each the result of its measuring function: the ring
    floor (typed, raw bytes, with a sink), the graph floor, the node system across processes,
    the composed floors (ring, graph, graph with raw CDR) and run, the hosts run, the in-process
    loop and the allocator."""
    typed: dict[str, Any]
    raw: dict[str, Any]
    sink: dict[str, Any]
    graph: dict[str, Any]
    node: dict[str, Any]
    cfloor: dict[str, Any]
    cgraph: dict[str, Any]
    cgraph_raw: dict[str, Any]
    comp: dict[str, Any]
    on_hosts: dict[str, Any]
    ip: dict[str, Any]
    al: dict[str, Any]


def measure_layouts(sc: scenario.Scenario, work: Path, rounds: int, repeats: int, quick: bool) -> Layouts:
    """The floors, the node system in each layout (the composed and hosts bags compared with the
    processes' one), the in-process loop and the allocator, in this order."""
    print('tugdp bench: floor ...', file=sys.stderr, flush=True)
    typed = benchrun.floor(rounds, 'typed', repeats=repeats)
    raw, sink = benchrun.floor(rounds, 'raw'), benchrun.floor(rounds, 'typed', sink=True)
    print('tugdp bench: graph floor ...', file=sys.stderr, flush=True)
    graph = benchrun.graph_floor(rounds, work)
    print('tugdp bench: lockstep ...', file=sys.stderr, flush=True)
    node = best_lockstep(sc, work, 'lockstep', repeats)
    print('tugdp bench: composed ...', file=sys.stderr, flush=True)
    cfloor = benchrun.floor(rounds, 'typed', composed=True, repeats=repeats)
    cgraph = benchrun.graph_floor(rounds, work, composed=True, repeats=repeats)
    cgraph_raw = benchrun.graph_floor(rounds, work, composed=True, raw=True, repeats=repeats)
    comp = best_lockstep(sc, work, 'composed', repeats, layout='composed')
    comp['process_cpu_ms_per_step'] = comp['cpu_ms_per_step'][topics.TIME_AUTHORITY]  # one process: any node's
    comp['bag_problems'] = replay.compare_bags(Path(node['bag']), Path(comp['bag']))
    print('tugdp bench: hosts ...', file=sys.stderr, flush=True)
    on_hosts = layout_run(sc, work, 'hosts', Path(node['bag']))
    print('tugdp bench: in-process, allocation ...', file=sys.stderr, flush=True)
    ip = benchrun.inprocess(sc, repeats=1 if quick else 5)
    al = allocation(sc, Path(node['bag']))
    return Layouts(typed, raw, sink, graph, node, cfloor, cgraph, cgraph_raw, comp, on_hosts, ip, al)


def layout_figures(sc: scenario.Scenario, m: Layouts) -> dict[str, Any]:
    """The bench JSON's entries from those measurements: each time, its ratios to the floors,
    the bounds the composed graph floor and the cores leave, and every measurement itself."""
    typed, raw, sink, graph, node, comp, on_hosts = m.typed, m.raw, m.sink, m.graph, m.node, m.comp, m.on_hosts
    cfloor, cgraph, cgraph_raw, ip, al = m.cfloor, m.cgraph, m.cgraph_raw, m.ip, m.al
    h_ms = 1e3 * float(sc['run.control_period_s'])
    bound_ms = cgraph['ms_per_step'] + 1e-3 * ip['us_per_step']  # the graph and the cores, no glue
    bound_raw_ms = cgraph_raw['ms_per_step'] + 1e-3 * ip['us_per_step']  # the same with no conversion
    return {
        'floor_ms_per_round': typed['ms_per_round'], 'floor_raw_ms_per_round': raw['ms_per_round'],
        'floor_with_sink_ms_per_round': sink['ms_per_round'],
        'graph_floor_ms_per_step': graph['ms_per_step'],
        'graph_floor_over_floor': graph['ms_per_step'] / typed['ms_per_round'],
        'lockstep_ms_per_step': node['ms_per_step'], 'lockstep_real_time_factor': node['real_time_factor'],
        'lockstep_over_floor': node['ms_per_step'] / typed['ms_per_round'],
        'floor_mean_ms_per_round': typed['mean_ms'],
        'lockstep_over_floor_mean': node['ms_per_step'] / typed['mean_ms'],
        'lockstep_over_graph_floor': node['ms_per_step'] / graph['ms_per_step'],
        'lockstep_cpu_ms_per_step': sum(node['cpu_ms_per_step'].values()),
        'lockstep_cpu_bound_over_floor': (sum(node['cpu_ms_per_step'].values()) / (os.cpu_count() or 1)
                                          / typed['ms_per_round']),
        'graph_floor': {k: v for k, v in graph.items() if k != 'ms'},
        'composed_floor_ms_per_round': cfloor['ms_per_round'],
        'composed_ms_per_step': comp['ms_per_step'], 'composed_real_time_factor': comp['real_time_factor'],
        'composed_over_floor': comp['ms_per_step'] / cfloor['ms_per_round'],
        'composed_graph_floor_ms_per_step': cgraph['ms_per_step'],
        'composed_over_graph_floor': comp['ms_per_step'] / cgraph['ms_per_step'],
        'composed_bound_real_time_factor': h_ms / bound_ms,
        'composed_glue_ms_per_step': comp['ms_per_step'] - bound_ms,
        'composed_raw_graph_floor_ms_per_step': cgraph_raw['ms_per_step'],
        'composed_raw_bound_real_time_factor': h_ms / bound_raw_ms,
        'composed_graph_floor': {k: v for k, v in cgraph.items() if k != 'ms'},
        'composed_raw_graph_floor': {k: v for k, v in cgraph_raw.items() if k != 'ms'},
        'composed': {k: v for k, v in comp.items() if k not in ('bag', 'cpu_ms_per_step')},
        'composed_bag_differences': len(comp['bag_problems']),
        **({} if 'skipped' in on_hosts else {
            'hosts_ms_per_step': on_hosts['ms_per_step'],
            'hosts_real_time_factor': on_hosts['real_time_factor'],
            'hosts_bag_differences': len(on_hosts['bag_problems'])}),
        'hosts': on_hosts,
        'inprocess_us_per_step': ip['us_per_step'], 'inprocess_real_time_factor': ip['real_time_factor'],
        'alloc_median_us': al['median_us'], 'alloc_p99_us': al['p99_us'],
        'alloc_lsq_median_us': al['lsq_median_us'], 'alloc_max_cost_gap': al['max_cost_gap'],
        'floor': {'typed': typed, 'raw': raw, 'with_sink': sink},
        'lockstep': {k: v for k, v in node.items() if k != 'bag'}, 'inprocess': ip, 'allocation': al}


def measure_parts(sc: scenario.Scenario, work: Path, quick: bool, scene_sim_s: float, scene_pairs: int,
                  death_runs: int) -> dict[str, Any]:
    """The parts that also run alone (PART_FIGURES), in the full bench: their JSON entries."""
    out: dict[str, Any] = {}
    print('tugdp bench: scene ...', file=sys.stderr, flush=True)
    out.update(part_entries('scene', scene_slowdown(sc, work, scene_sim_s, scene_pairs)))
    print('tugdp bench: recorder flushes ...', file=sys.stderr, flush=True)
    out.update(part_entries('flush', flush_slowdown(sc, work, 30.0 if quick else scene_sim_s,
                                                    1 if quick else scene_pairs)))
    print('tugdp bench: node death ...', file=sys.stderr, flush=True)
    out.update(part_entries('death', node_death(sc, work, death_runs)))
    return out


def write(out: Path, result: dict[str, Any], doc: bool) -> int:
    """The full bench's JSON to `out` (with `doc`, the generated blocks rendered from it), its table printed."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + '\n')
    if doc:
        try:
            changed = bench_doc.write_docs(result)
        except (bench_doc.DocError, OSError, KeyError) as exc:
            print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
            return 1
        for path in changed:
            print(f'tugdp bench: wrote {path}', file=sys.stderr)
    print(bench_doc.table(result))
    print(f'tugdp bench: wrote {out}', file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.sweep_only:
        return sweep_only(args)
    if args.render_only:
        if not args.doc:
            ap.error('--render-only goes with --doc')
        return bench_doc.main(['--json', str(args.out or bench_doc.DOC_JSON)])
    if args.doc:
        args.scaling = True
        args.out = args.out or bench_doc.DOC_JSON
    try:
        sc = bundled.load(args.scenario)
    except scenario.ScenarioError as exc:
        print(f'tugdp bench: {exc}', file=sys.stderr)
        return 2
    out = args.out or Path('runs') / f'bench-{datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")}.json'
    rounds = 300 if args.quick else 3000
    repeats = 1 if args.quick else 3  # the best of: floors, lockstep and composed runs
    scene_sim_s, scene_pairs = (60.0, 2) if args.quick else (300.0, 3)
    death_runs = 1 if args.quick else 5
    if args.scene_only:
        return alone(sc.name, out, 'scene', lambda work: scene_slowdown(sc, work, 30.0 if args.quick else 120.0, 3),
                     bench_doc.scene_line, args.doc)
    if args.flush_only:
        return alone(sc.name, out, 'flush', lambda work: flush_slowdown(sc, work, 30.0 if args.quick else 300.0, 5),
                     bench_doc.flush_line, args.doc)
    if args.tugs_only:
        return tugs_only(sc, args)
    if args.live_only:
        return live_only(sc, args)
    if args.observers_only:
        return observers_only(sc, args)
    if args.death_only:
        return alone(sc.name, out, 'death', lambda work: node_death(sc, work, death_runs), bench_doc.death_line,
                     args.doc)
    if args.quick:
        sc = sc.with_values(run__duration_s=60.0)
    result = header(sc, args.quick, repeats)
    if result['floor_message_bytes'] < max(result['chain_message_bytes'].values()):
        print('tugdp bench: the ring message is smaller than the chain\'s largest', file=sys.stderr)
        return 2
    try:
        with tempfile.TemporaryDirectory(prefix='tugdp-bench-') as tmp:
            work = Path(tmp)
            result.update(layout_figures(sc, measure_layouts(sc, work, rounds, repeats, args.quick)))
            result.update(measure_parts(sc, work, args.quick, scene_sim_s, scene_pairs, death_runs))
            if args.scaling:
                print('tugdp bench: scaling ...', file=sys.stderr, flush=True)
                result['scaling'] = scaling(sc, work, args.quick)
            if args.doc:
                print('tugdp bench: executors ...', file=sys.stderr, flush=True)
                result['executors_sim_s'] = 30.0 if args.quick else 300.0
                result['executors'] = executors(sc, work, rounds, result['executors_sim_s'])
    except (benchrun.BenchError, OSError, ValueError, subprocess.TimeoutExpired) as exc:
        print(f'tugdp bench: FAILED: {exc}', file=sys.stderr)
        return 1
    return write(out, result, args.doc)


if __name__ == '__main__':
    sys.exit(main())
