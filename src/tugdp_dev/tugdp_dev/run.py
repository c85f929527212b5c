"""`scripts/tugdp run`: the berthing scenario across the real nodes (or in-process), recorded
to a rosbag2/MCAP folder, with summary.json computed from that bag.

Outputs in --out: bag/ (metadata.yaml + one .mcap), summary.json, plots/ (the paper's figures,
from the bag), scenario.yaml (every value of the run), params.yaml (every node's parameters,
usable with ros2 run), logs/, berthing.mp4 (the animation, from the bag).
"""
from __future__ import annotations

import argparse
import contextlib
import os
import shlex
import signal
import sys
import time
from collections.abc import Callable
from contextlib import AbstractContextManager
from datetime import UTC, datetime
from pathlib import Path
from types import FrameType

from tugdp_analysis import bagseries, live, summary
from tugdp_core import build as core_build
from tugdp_core import graph, scenario
from tugdp_dev import hosts
from tugdp_ros import launcher
from tugdp_sim import closed_loop, fleet_status, launching
from tugdp_sim.bag import BagError
from tugdp_tug import build as tug_build

LAYOUTS = ('processes', 'composed', 'hosts')
# The layouts that place the nodes elsewhere: given the run's directory, a context manager
# yielding launcher.run_nodes' extra keyword arguments (placement, listener) while it lasts.
PLACED: dict[str, Callable[[Path], AbstractContextManager[hosts.Placed]]] = {
    'hosts': hosts.layout,  # three network namespaces as hosts (tugdp_dev.hosts)
}


def _in_place(_out: Path) -> AbstractContextManager[hosts.Placed]:
    """A layout that places nothing (processes, composed): no extra arguments."""
    return contextlib.nullcontext(hosts.Placed())


def _progress_printer(enabled: bool) -> Callable[[float, float, float, int], None]:
    """The launcher's progress callback: (sim s, total sim s, wall s, missed deadlines) on one line."""
    def show(t: float, total: float, wall: float, missed: int) -> None:
        if enabled:
            rtf = t / wall if wall > 0 else 0.0
            extra = f', {missed} missed deadlines' if missed else ''
            print(f'\r  sim {t:7.1f} / {total:.0f} s, x{rtf:6.1f} real time{extra}   ', end='', file=sys.stderr,
                  flush=True)
    return show


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp run', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML file (default: paper)')
    ap.add_argument('--seed', type=int, help="noise seed (default: the scenario's)")
    ap.add_argument('--duration', type=float, help="sim time (s) (default: the scenario's)")
    ap.add_argument('--out', type=Path, help='output directory (default: runs/<timestamp>)')
    ap.add_argument('--in-process', action='store_true', help='run the in-process closed loop instead of the nodes')
    ap.add_argument('--oracle', action='store_true',
                    help='feed the SMC the true low-frequency state and bias instead of the estimate: the floor a '
                         'tuning is measured against (in-process only: the node system keeps the truth from the '
                         'controller; the bag says mode in-process-oracle)')
    ap.add_argument('--real-time-factor', type=float, metavar='X',
                    help='pace the node system at X times wall time (default: lockstep, as fast as it goes; 1 '
                         'with --live)')
    ap.add_argument('--live', nargs='?', const=str(live.DEFAULT_PORT), metavar='PORT',
                    help='serve the run live on the Foxglove WebSocket protocol at ws://127.0.0.1:PORT (default '
                         f'{live.DEFAULT_PORT}) for Foxglove or Lichtblick; paces the run at x1 unless '
                         '--real-time-factor says otherwise')
    ap.add_argument('--deadline', type=float, default=2.0, metavar='S',
                    help='wall-clock wait (s) for each tug command before the plant holds the last one')
    ap.add_argument('--layout', choices=LAYOUTS, default='processes',
                    help='how the nodes are deployed: processes (one per node, default), composed (all in one '
                         'process on one executor: the fastest), hosts (ship, bridge, shore: network namespaces '
                         'on a private subnet, UDP between them; needs root)')
    ap.add_argument('--no-plots', action='store_true',
                    help='skip the figures and the animation (scripts/tugdp plot BAG and scripts/tugdp animate BAG '
                         'make them later)')
    ap.add_argument('--replace', action='append', default=[], metavar='NODE=COMMAND',
                    help='start COMMAND (shlex-split) instead of the bundled node NODE ('
                         + ', '.join(w for w in graph.WORKERS if w != graph.TUG)
                         + ' or a tug: tug_1 .. tug_N); it must keep docs/interfaces.md; repeatable')
    args = ap.parse_args(argv)
    try:  # the tugs are known once the scenario is (below); the form of each is checked now
        replacements(args.replace, tuple(v.partition('=')[0].strip() for v in args.replace if graph.tug_of(
            v.partition('=')[0].strip())) + graph.WORKERS)
    except ValueError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    if args.replace and (args.in_process or args.oracle or args.layout == 'composed'):
        print('tugdp run: --replace needs nodes in processes of their own (not --in-process, --oracle or '
              '--layout composed)', file=sys.stderr)
        return 2
    try:
        sc = launching.load(args.scenario, args.seed, args.duration)
    except scenario.ScenarioError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    try:
        args.replace = replacements(args.replace, replaceable(sc))
    except ValueError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    if (args.in_process or args.oracle) and args.layout in PLACED:
        print(f'tugdp run: --layout {args.layout} places nodes; --in-process and --oracle run none', file=sys.stderr)
        return 2
    if args.replace and args.layout in PLACED:
        print(f'tugdp run: --replace is not supported with --layout {args.layout}', file=sys.stderr)
        return 2
    if hosts.net_links(sc) and args.layout != 'hosts':
        print(f'tugdp run: note: links.netem_* and links.cut_* act on the network of --layout hosts only; '
              f'--layout {args.layout if not args.in_process else "(in-process)"} runs without them', file=sys.stderr)
    tug_fault = bool(graph.tug_of(str(sc['faults.kill_node'])))  # in-process, the tugs' cores play it
    if launcher.faults_of(sc) and (args.layout == 'composed' or (not tug_fault and (args.in_process or args.oracle))):
        print(f'tugdp run: faults.kill_node = {sc["faults.kill_node"]} kills a node process: it needs nodes in '
              'processes of their own (not --in-process, --oracle or --layout composed)', file=sys.stderr)
        return 2
    if args.live is not None:
        try:
            args.live = live.port_of(args.live)
        except ValueError as exc:
            print(f'tugdp run: {exc}', file=sys.stderr)
            return 2
        if args.in_process or args.oracle or args.layout in PLACED:
            print('tugdp run: --live serves the topics of nodes on this host\'s loopback (--layout processes or '
                  'composed), not --in-process, --oracle or --layout hosts', file=sys.stderr)
            return 2
    if args.real_time_factor is None:
        args.real_time_factor = 1.0 if args.live is not None else 0.0
    if args.real_time_factor < 0 or args.deadline <= 0:
        print('tugdp run: --real-time-factor must be >= 0 and --deadline > 0', file=sys.stderr)
        return 2
    seed = int(sc['run.seed'])
    out = args.out or Path('runs') / datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')
    bag_dir = out / 'bag'
    if bag_dir.exists():
        print(f'tugdp run: {bag_dir} exists; choose a new --out', file=sys.stderr)
        return 2
    scenario_file = out / 'scenario.yaml'
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / 'summary.json').unlink(missing_ok=True)
        launching.write_scenario(scenario_file, sc, seed)
    except OSError as exc:
        print(f'tugdp run: --out {out}: cannot write there ({exc.strerror or exc})', file=sys.stderr)
        return 2
    tty = sys.stderr.isatty()
    t0 = time.perf_counter()
    try:
        if args.in_process or args.oracle:
            show = _progress_printer(tty)
            last = [0.0]

            def progress(k: int, total: int) -> None:
                now = time.perf_counter()
                if now - last[0] > 0.5 or k == total:
                    last[0] = now
                    h = float(sc['run.control_period_s'])
                    show(k * h, total * h, now - t0, 0)

            run = closed_loop.simulate(sc, seed=seed, progress=progress, oracle=args.oracle, keep=True)
            bagseries.write_inprocess(run, bag_dir, scenario_file, time.perf_counter() - t0)
        else:
            run_nodes(sc, seed, out, bag_dir, scenario_file, args, tty)
    except launcher.LaunchError as exc:
        print(f'\ntugdp run: FAILED: {exc}{summary.write_failed(bag_dir, out, str(exc))}', file=sys.stderr)
        return 1
    except (hosts.HostsError, live.LiveError) as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'\ntugdp run: interrupted; every node stopped, bag finalised in {bag_dir}', file=sys.stderr)
        return 130
    if tty:
        print(file=sys.stderr)
    try:
        summary.finish(bag_dir, out, plots=not args.no_plots,
                       layout='' if args.in_process or args.oracle else args.layout, prog='tugdp run')
    except BagError as exc:
        print(f'tugdp run: FAILED: {exc}', file=sys.stderr)
        return 1
    return 0


def replaceable(sc: scenario.Scenario) -> tuple[str, ...]:
    """Every node of a run of `sc` but the time authority and the recorder (each tug_i too)."""
    return graph.workers(tug_build.count(sc))


def replacements(values: list[str], names: tuple[str, ...]) -> dict[str, list[str]]:
    """--replace NODE=COMMAND values to {node: argv}, NODE one of `names` (replaceable);
    ValueError naming a bad one."""
    out: dict[str, list[str]] = {}
    for value in values:
        name, eq, command = value.partition('=')
        name = name.strip()
        if not eq:
            raise ValueError(f'--replace {value!r}: expected NODE=COMMAND')
        if name not in names:
            raise ValueError(f'--replace {value!r}: {name!r} is not a replaceable node ({", ".join(names)})')
        if name in out:
            raise ValueError(f'--replace {value!r}: {name} is replaced twice')
        try:
            argv = shlex.split(command)
        except ValueError as exc:
            raise ValueError(f'--replace {value!r}: {exc}') from None
        if not argv:
            raise ValueError(f'--replace {value!r}: the command for {name} is empty')
        out[name] = argv
    return out


def run_nodes(sc: scenario.Scenario, seed: int, out: Path, bag_dir: Path, scenario_file: Path,
              args: argparse.Namespace, tty: bool) -> None:
    extra = launching.run_options(sc, seed, bag_dir, scenario_file, args.deadline, args.real_time_factor)
    names = launching.node_names(sc)
    if args.replace:  # the recorder waits for no exit diagnostics a replacement never sends, the plant for no word
        extra[graph.RECORDER]['expected_nodes'] = [n for n in names if n not in args.replace]
        extra[graph.TIME_AUTHORITY]['ready_nodes'] = [n for n in names
                                                      if n not in args.replace and n != graph.TIME_AUTHORITY]
    cuts = args.layout == 'hosts' and any(link.cut for link in hosts.net_links(sc).values())
    if launcher.faults_of(sc) or cuts:  # sim time waits until the launcher hears /clock, to play the fault in time
        ready = extra[graph.TIME_AUTHORITY].get('ready_nodes', [n for n in names if n != graph.TIME_AUTHORITY])
        extra[graph.TIME_AUTHORITY]['ready_nodes'] = [*ready, launcher.LISTENER]
        extra[graph.TIME_AUTHORITY]['fault_gates'] = list(fleet_status.gates(sc)) or [-1]  # a tug's: on its step
    params_file = out / 'params.yaml'
    if args.layout not in PLACED:
        print(f'tugdp run: nodes as {args.layout} on ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID")} (loopback); '
              '`scripts/tugdp topics list` joins it', file=sys.stderr)
    launching.write_parameters(params_file, launching.parameters(sc, seed, extra))
    stop: list[int] = []

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        stop.append(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    view = live.serving(args.live, launcher.fleet_of(params_file), out / 'logs' / 'live.log', dict(os.environ)) \
        if args.live is not None \
        else contextlib.nullcontext('')
    try:
        with view as url, PLACED.get(args.layout, _in_place)(out) as placed:
            if url:
                print(f'tugdp run: live view on {url} (Foxglove or Lichtblick: Open connection, Foxglove '
                      f'WebSocket); paced at x{args.real_time_factor:g}', file=sys.stderr, flush=True)
            if args.layout == 'composed':
                reports = launcher.run_composed(out, params_file, dict(os.environ), core_build.steps(sc),
                                              _progress_printer(tty), interrupted=lambda: bool(stop))
            else:
                reports = launcher.run_nodes(out, params_file, dict(os.environ), core_build.steps(sc),
                                           _progress_printer(tty), interrupted=lambda: bool(stop),
                                           replace=args.replace, faults=launcher.faults_of(sc), **placed)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    launcher.check_counts(reports)


if __name__ == '__main__':
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # Every file of the run is closed by now: skip the interpreter's teardown of numpy, scipy
    # and matplotlib (about 2 s on this machine kind), so a failed run is reported at once.
    os._exit(code)
