"""composed: every node of the graph in ONE process, on one executor (ROS 2 composition).

The same node classes as the separate executables, unchanged, with the same names, topics,
QoS and parameters (one --params-file keyed by node name serves them all); only the process
boundary is gone, so a step costs what the nodes compute plus rclpy's in-process delivery
(Fast DDS hands a sample to a reader of the same participant without a transport):

    ros2 run tugdp_sim composed --ros-args --params-file params.yaml

Each node ends as it does alone (tugdp_ros.node): a worker once it has sent its last step,
the plant after its outcome, the recorder last once it holds every node's exit diagnostics.
A node whose callback raises ends the run: its name and the exception go to stderr, the other
nodes leave the executor, the recorder drains what has arrived and finalises the bag, and
the process exits 1. SIGINT/SIGTERM end every node cleanly, the bag finalised, exit 0.

The tugs are one TugNode each (node `tug` in namespace /tug_i), as many as the parameters
file has (its keys /tug_i/tug).

Options before --ros-args: `--reports DIR` writes each node's JSON report to DIR/<node>.json
and this process's own (which node failed, if one did) to DIR/composed.json.
"""
from __future__ import annotations

import argparse
import faulthandler
import json
import signal
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import rclpy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import remove_ros_args

from tugdp_core import graph
from tugdp_ros.launcher import fleet_of, sensors_output_of
from tugdp_ros.lifecycle import freeze_startup, make_executor, spin_for, teardown
from tugdp_ros.node import TugdpNode
from tugdp_sim.launching import node_class

NAME = 'composed'


def culprit(tb: TracebackType | None, nodes: Sequence[TugdpNode]) -> str:
    """The node whose code raised: the innermost frame of the traceback that runs on one of
    `nodes` (a bound method's or a closure's `self`)."""
    ids = {id(n): n.graph_name for n in nodes}
    name = 'unknown node'
    while tb is not None:
        owner = tb.tb_frame.f_locals.get('self')
        if id(owner) in ids:
            name = ids[id(owner)]
        tb = tb.tb_next
    return name


def main(args: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if args is None else args)
    ap = argparse.ArgumentParser(prog='composed', description=__doc__.split('\n\n')[0])
    ap.add_argument('--reports', type=Path, help='write every node report (JSON) to this folder')
    opts = ap.parse_args(remove_ros_args(argv)[1:])
    if opts.reports is not None:
        opts.reports.mkdir(parents=True, exist_ok=True)
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop: list[int] = []
    stopping = Future()  # done on a signal: the spinning returns at once (spin_for)

    def on_signal(signum: int, _frame: Any) -> None:
        stop.append(signum)
        if not stopping.done():
            stopping.set_result(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    nodes: list[TugdpNode] = []
    executor: Any = None
    outcome: dict[str, Any] = {'node': NAME, 'exit_code': 0, 'failed_node': None, 'error': None}
    try:
        files = [Path(argv[i + 1]) for i, a in enumerate(argv[:-1]) if a == '--params-file']
        fleet = fleet_of(files[-1]) if files else 0
        output = sensors_output_of(files[-1]) if files else graph.DEFAULT_OUTPUT
        for name in graph.start_order(fleet, output):
            try:
                node = node_class(name)(namespace=graph.namespace(name)) if graph.tug_of(name) else node_class(name)()
            except ValueError as exc:  # ParameterError, or a core rejecting its values
                print(f'{NAME}: node {name}: {exc}', file=sys.stderr, flush=True)
                outcome.update(exit_code=2, failed_node=name, error=str(exc))
                return 2
            if opts.reports is not None:
                node.report_file = str(opts.reports / f'{name}.json')
            nodes.append(node)
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        freeze_startup()
        outcome['exit_code'] = spin(executor, nodes, stop, outcome, stopping)
        return int(outcome['exit_code'])
    finally:
        if opts.reports is not None:
            (opts.reports / f'{NAME}.json').write_text(json.dumps(outcome, indent=2) + '\n')
        teardown(executor, nodes, max((n.TEARDOWN_S for n in nodes), default=10.0))


def spin(executor: Any, nodes: list[TugdpNode], stop: list[int], outcome: dict[str, Any],
         stopping: Future | None = None) -> int:
    """Spin until every node is done (or a signal, or a node raises), finishing each node as
    it gets done; the recorder finishes last, alone on the executor. The exit code."""
    recorder = next(n for n in nodes if n.graph_name == graph.RECORDER)
    running = list(nodes)  # not finished yet, the recorder last
    code = 0
    try:
        while not stop and recorder in running:
            spin_for(executor, until=stopping)
            for node in [n for n in running if n.done and (n is not recorder or len(running) == 1)]:
                node.finish(executor)
                running.remove(node)
                code = code or node.exit_code
    except Exception as exc:  # a node's callback raised: stop the run, keep the bag
        name = culprit(exc.__traceback__, nodes)
        outcome.update(failed_node=name, error=f'{type(exc).__name__}: {exc}')
        print(f'{NAME}: node {name} raised {type(exc).__name__}: {exc}; stopping the run, finalising the bag',
              file=sys.stderr, flush=True)
        traceback.print_exception(exc, file=sys.stderr)
        code = 1
    if recorder in running:
        # Interrupted: every node finishes as it would alone (exit diagnostics, report). Failed:
        # each only writes its report. Then the others leave the executor (the plant must not
        # step on while the recorder drains) and the recorder finalises the bag.
        for node in running:
            if node is recorder:
                continue
            if code == 0:
                node.interrupted = True
                node.finish(executor)
                code = node.exit_code
            else:
                node.write_report()  # it cannot finish: the run failed
        for node in nodes:
            if node is not recorder:
                executor.remove_node(node)
        recorder.finish(executor)
        code = code or recorder.exit_code
    return code


if __name__ == '__main__':
    sys.exit(main())
