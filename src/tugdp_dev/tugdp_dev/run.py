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
from pathlib import Path
from types import FrameType

from tugdp_analysis import bagseries, live, summary
from tugdp_core import graph, scenario
from tugdp_dev import hosts
from tugdp_ros import launcher
from tugdp_ros.faults import faults_of
from tugdp_ros.node import TRACE_ENV
from tugdp_sim import closed_loop, launching
from tugdp_sim.bag import BagError
from tugdp_tug import build as tug_build

LAYOUTS = launching.LAYOUTS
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


def parser() -> argparse.ArgumentParser:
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
                         'with --live or --clock wall)')
    ap.add_argument('--clock', choices=('lockstep', 'wall'),
                    help="run.clock: lockstep (the plant waits for each step's command; the scenario's default) or "
                         'wall (the plant steps on its own timer in wall time, x1 unless --real-time-factor says '
                         'otherwise, and holds the latest force each tug reported)')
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
    return ap


def checked(args: argparse.Namespace) -> scenario.Scenario:
    """The run's scenario, once the arguments agree with each other and with it; ValueError
    (a ScenarioError too) says which do not."""
    in_process = args.in_process or args.oracle
    # the tugs are known once the scenario is (below); the form of each is checked first
    replacements(args.replace, tuple(v.partition('=')[0].strip() for v in args.replace if graph.tug_of(
        v.partition('=')[0].strip())) + graph.WORKERS)
    if args.replace and (in_process or args.layout == 'composed'):
        raise ValueError('--replace needs nodes in processes of their own (not --in-process, --oracle or '
                         '--layout composed)')
    sc = launching.load(args.scenario, args.seed, args.duration)
    if args.clock is not None and args.clock != sc['run.clock']:
        sc = sc.with_values(run__clock=args.clock)
    wall = sc['run.clock'] == 'wall'
    if wall and in_process:
        raise ValueError('run.clock wall runs the nodes in wall time; --in-process and --oracle are the lockstep')
    if wall and args.real_time_factor == 0:
        raise ValueError('run.clock wall: --real-time-factor must be > 0 (the plant steps in wall time)')
    args.replace = replacements(args.replace, replaceable(sc))
    if in_process and args.layout in PLACED:
        raise ValueError(f'--layout {args.layout} places nodes; --in-process and --oracle run none')
    if args.replace and args.layout in PLACED:
        raise ValueError(f'--replace is not supported with --layout {args.layout}')
    if hosts.net_links(sc) and args.layout != 'hosts':
        print(f'tugdp run: note: links.netem_* and links.cut_* act on the network of --layout hosts only; '
              f'--layout {args.layout if not args.in_process else "(in-process)"} runs without them', file=sys.stderr)
    tug_fault = bool(graph.tug_of(str(sc['faults.kill_node'])))  # in-process, the tugs' cores play it
    paused = sc['faults.pause_node'] != 'none' and sc['faults.pause_s'] > 0
    if faults_of(sc) and (args.layout == 'composed' or ((not tug_fault or paused) and in_process)):
        what = (f'faults.pause_node = {sc["faults.pause_node"]} stops' if paused else
                f'faults.kill_node = {sc["faults.kill_node"]} kills')
        raise ValueError(f'{what} a node process: it needs nodes in processes of their own (not --in-process, '
                         '--oracle or --layout composed)')
    if args.live is not None:
        args.live = live.port_of(args.live)
        if in_process or args.layout in PLACED:
            raise ValueError('--live serves the topics of nodes on this host\'s loopback (--layout processes or '
                             'composed), not --in-process, --oracle or --layout hosts')
    if args.real_time_factor is None:
        args.real_time_factor = 1.0 if args.live is not None or wall else 0.0
    if args.real_time_factor < 0 or args.deadline <= 0:
        raise ValueError('--real-time-factor must be >= 0 and --deadline > 0')
    return sc


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        sc = checked(args)
    except ValueError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    cuts = args.layout == 'hosts' and any(link.cut for link in hosts.net_links(sc).values())
    plan = launching.RunPlan(sc, args.out or launching.default_out(), args.layout,
                             {n: tuple(c) for n, c in args.replace.items()}, args.deadline, args.real_time_factor,
                             clock_actions=cuts)
    try:
        plan.out.mkdir(parents=True, exist_ok=True)
        (plan.out / 'summary.json').unlink(missing_ok=True)
        plan.write()
    except ValueError as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'tugdp run: --out {plan.out}: cannot write there ({exc.strerror or exc})', file=sys.stderr)
        return 2
    tty = sys.stderr.isatty()
    try:
        if args.in_process or args.oracle:
            run_in_process(plan, args.oracle, tty)
        else:
            run_nodes(plan, args.live, tty)
    except launcher.LaunchError as exc:
        print(f'\ntugdp run: FAILED: {exc}{summary.write_failed(plan.bag_dir, plan.out, str(exc))}', file=sys.stderr)
        return 1
    except (hosts.HostsError, live.LiveError) as exc:
        print(f'tugdp run: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'\ntugdp run: interrupted; every node stopped, bag finalised in {plan.bag_dir}', file=sys.stderr)
        return 130
    if tty:
        print(file=sys.stderr)
    try:
        summary.finish(plan.bag_dir, plan.out, plots=not args.no_plots,
                       layout='' if args.in_process or args.oracle else args.layout, prog='tugdp run')
    except BagError as exc:
        print(f'tugdp run: FAILED: {exc}', file=sys.stderr)
        return 1
    return 0


def run_in_process(plan: launching.RunPlan, oracle: bool, tty: bool) -> None:
    """The plan's scenario in process (no nodes), its bag written from the stages' outputs."""
    show, last, t0 = _progress_printer(tty), [0.0], time.perf_counter()

    def progress(k: int, total: int) -> None:
        now = time.perf_counter()
        if now - last[0] > 0.5 or k == total:
            last[0] = now
            show(k * plan.period_s, total * plan.period_s, now - t0, 0)

    run = closed_loop.simulate(plan.scenario, seed=plan.seed, progress=progress, oracle=oracle, keep=True)
    bagseries.write_inprocess(run, plan.bag_dir, plan.scenario_file, time.perf_counter() - t0)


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


def run_nodes(plan: launching.RunPlan, live_port: int | None, tty: bool) -> None:
    """Carry out the plan's node system in its layout, with the live view if asked."""
    if plan.layout not in PLACED:
        print(f'tugdp run: nodes as {plan.layout} on ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID")} (loopback); '
              '`scripts/tugdp topics list` joins it', file=sys.stderr)
    stop: list[int] = []

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        stop.append(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    view = live.serving(live_port, tug_build.count(plan.scenario), plan.out / 'logs' / 'live.log',
                        dict(os.environ)) if live_port is not None else contextlib.nullcontext('')
    try:
        with view as url, PLACED.get(plan.layout, _in_place)(plan.out) as placed:
            if url:
                print(f'tugdp run: live view on {url} (Foxglove or Lichtblick: Open connection, Foxglove '
                      f'WebSocket); paced at x{plan.real_time_factor:g}', file=sys.stderr, flush=True)
            env = dict(os.environ)
            if plan.scenario['run.clock'] == 'wall':  # the nodes' traces: latency_ms of summary.json
                env[TRACE_ENV] = str(plan.out / 'logs' / 'trace')
            if plan.layout == 'composed':
                reports = launcher.run_composed(plan, env, _progress_printer(tty), interrupted=lambda: bool(stop))
            else:
                reports = launcher.run_nodes(plan, env, _progress_printer(tty), interrupted=lambda: bool(stop),
                                             **placed)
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
