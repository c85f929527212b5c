"""One process of the graph floor: the tugdp graph's per-step traffic with nothing computed.

The ring of tugdp_dev.ring is the floor of the lockstep's chain alone. The node system
carries more every step: its topics (a report per tug), /clock to guidance and to the time source of every
sim-time node, every topic to the recorder. This stand-in has the processes (the paper's four tugs), the
endpoints (tugdp_core.graph.NODES), the message types, the QoS, the sim-time clocks, the publish order
and the step joins of the real nodes, and no maths, no validation and no bag writing: each
node publishes default messages of step k as soon as it has what the real node needs for
step k. Its time per step is what the graph costs on this machine before any node computes.

    python -m tugdp_dev.skeleton --node NAME --steps N [--control-period S] [--timeout S]
    python -m tugdp_dev.skeleton --composed --steps N [--raw]   every node in this one process

With --no-sim-time no node runs on sim time: /clock has guidance and the recorder as readers
and no time source. Not the graph of docs/interfaces.md (there every worker is on sim time): a
measure of what its seven time sources cost.

With --composed the eight nodes are one process on one executor, spun in rclpy's C++ loop as
tugdp_sim.composed spins: the graph floor of the composed layout. With --raw every per-step
topic is taken as CDR bytes and published as bytes serialised once (only the stamp rewritten):
what rclpy and the middleware cost with no message conversion at all, the least any node
system of this graph could pay in Python.

The plant leads: once every node has announced that its endpoints are matched, it publishes
step 0, advances on each tugs/command and, after step N, prints one JSON line
{"ms_per_step": mean, "median_ms": ..., "steps": N} on stdout. The others exit after their
last step. Run all seven (scripts/tugdp bench does).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import statistics
import struct
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions

from tugdp_core import graph as topics
from tugdp_core.join import StepJoin
from tugdp_msgs.msg import Handshake
from tugdp_ros import convert, qos, transport
from tugdp_ros.convert import message_class
from tugdp_ros.lifecycle import cpu_s, make_executor, spin_for, teardown
from tugdp_sim.bag import cdr_stamp_ns

RECORDER = topics.RECORDER
TEARDOWN_S = 10.0  # longest teardown after the job is done (s); see tugdp_ros.lifecycle.teardown
TUGS = 4  # the paper's fleet: a tug node each (tug_i in namespace /tug_i)
PER_STEP = topics.per_step(TUGS)  # what the skeleton's recorder takes
SIM_TIME = topics.sim_time_nodes(TUGS)  # each has a time source on /clock
NAMES = topics.start_order(TUGS)  # one process each


def readers(topic: str, sim_time: bool = True) -> int:
    """DDS readers of a per-step topic (without sim time: /clock's time sources left out)."""
    n = topics.reader_count(topic, TUGS)
    return n if sim_time or topic != topics.CLOCK else n - len(SIM_TIME)


def shared(name: str, topic: str) -> str:
    """A tug's name for a topic of the whole system (from its namespace /tug_i: the root's)."""
    return topic if not topics.tug_of(name) or topic in topics.FLEET_TOPICS or topic.startswith('/') else '/' + topic


def stamp_offset(topic: str) -> int:
    """Byte of the stamp in a topic's CDR: 4, after the encapsulation header; 8 for a
    MarkerArray, whose first marker's header follows the sequence length."""
    return 8 if topics.type_of(topic).endswith('/MarkerArray') else 4


class Skeleton(Node):
    def __init__(self, name: str, steps: int, h_ns: int, raw: bool = False, sim_time: bool = True) -> None:
        super().__init__(topics.ros_node(name), namespace=topics.namespace(name),
                         parameter_overrides=[Parameter('use_sim_time', value=sim_time and name in SIM_TIME)])
        self.graph_name = name
        self.sim_time = sim_time
        self.steps, self.h_ns, self.raw = steps, h_ns, raw
        self.done = False
        self.started = False
        self.cpu_ready_s = 0.0
        self.last_heard = time.monotonic()
        self.heard: set[str] = set()
        self.ready_pub = self.create_publisher(Handshake, shared(name, topics.READY), qos.PUB)
        if name == 'plant':
            self.create_subscription(Handshake, topics.READY, self._on_ready, qos.PUB)
        self.pubs: dict[str, tuple[Publisher, Any]] = {}  # topic -> (publisher, its message: untyped ROS class)
        self.raw_pubs: dict[str, tuple[bytearray, int]] = {}  # with raw: topic -> (CDR, stamp offset)
        self.counts: dict[str, int] = {}
        self.role = topics.row(name)
        if name == RECORDER:
            self.subs = [self.create_subscription(message_class(topics.type_of(t)), t, self._counter(t), qos.SUB,
                                                  raw=True) for t in PER_STEP if t not in self.role.publishes]
        else:
            for t in self.role.publishes:
                msg = message_class(topics.type_of(t))()
                if hasattr(msg, 'header'):
                    msg.header.frame_id = topics.FRAME_MAP
                if hasattr(msg, 'markers'):  # a MarkerArray: one marker, which carries the stamp
                    msg.markers = [message_class('visualization_msgs/msg/Marker')()]
                full = topics.fleet_topic(t, topics.tug_of(name)) if t in topics.FLEET_TOPICS else t
                self.pubs[full] = (self.create_publisher(type(msg), shared(name, t), qos.pub(t)), msg)
                if raw:  # the CDR bytes, and where the stamp is
                    self.raw_pubs[full] = (bytearray(serialize_message(msg)), stamp_offset(t))
            reads = topics.reads(name, TUGS)
            self.join = StepJoin(reads, self._step, in_order=True)  # the nodes' own join
            self.subs = [self.create_subscription(message_class(topics.type_of(t)), shared(name, t), self._joiner(t),
                                                  qos.FLEET_SUB if topics.base_topic(t) in topics.FLEET_TOPICS
                                                  else qos.SUB, raw=raw) for t in reads]
        self.step_ns: list[int] = []
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = self.create_timer(0.02, self._check_ready, clock=self._wall)

    # -- start-up: every endpoint of the real graph matched, then the plant starts ---------
    def _on_ready(self, msg: Handshake) -> None:
        self.heard.add(msg.node)

    def _matched(self) -> bool:
        return (all(s.get_publisher_count() > 0 for s in self.subs)
                and all(p.get_subscription_count() >= readers(t, self.sim_time) for t, (p, _) in self.pubs.items()))

    def _check_ready(self) -> None:
        if self.started or not self._matched():
            return
        self.cpu_ready_s = cpu_s()
        if self.graph_name != 'plant':
            self.started = True
            self.ready_pub.publish(Handshake(kind=Handshake.READY, node=self.graph_name))
        elif self.heard >= set(NAMES) - {'plant'}:
            self.started = True
            self.t_last = time.perf_counter_ns()
            self.publish(0)
        if self.started:
            self.last_heard = time.monotonic()
            self._ready_timer.cancel()

    # -- steps ------------------------------------------------------------------------
    def publish(self, k: int) -> None:
        t_ns = k * self.h_ns
        if self.raw:
            for t, (pub, _) in self.pubs.items():
                data, at = self.raw_pubs[t]  # t: the graph name (tug_i/report)
                order = '<' if data[1] & 1 else '>'  # the CDR encapsulation's byte order
                struct.pack_into(f'{order}iI', data, at, *divmod(t_ns, 1_000_000_000))
                pub.publish(bytes(data))
            return
        for pub, msg in self.pubs.values():
            pub.publish(convert.set_stamp(msg, t_ns))

    def _counter(self, topic: str) -> Callable[[bytes], None]:
        self.counts[topic] = 0

        def count(_data: bytes) -> None:
            self.last_heard = time.monotonic()
            self.counts[topic] += 1
            self.done = all(n > self.steps for n in self.counts.values())
        return count

    def _joiner(self, topic: str) -> Callable[[Any], None]:
        at = stamp_offset(topic)

        def join(msg: Any) -> None:  # CDR bytes with raw, else a message (untyped ROS class)
            self.last_heard = time.monotonic()
            if self.raw:
                k = cdr_stamp_ns(msg, at) // self.h_ns
            else:
                s = convert.stamp_of(msg)
                k = topics.step_of(s.sec, s.nanosec, self.h_ns)
            self.join.add(topic, k, msg)
        return join

    def _step(self, k: int, _msgs: dict[str, Any]) -> None:
        if self.graph_name == 'plant':  # tugs/command and every tug's report of step k: step k+1
            now = time.perf_counter_ns()
            self.step_ns.append(now - self.t_last)
            self.t_last = now
            if k + 1 > self.steps:
                self.done = True
                return
            self.publish(k + 1)
        else:
            self.publish(k)
            self.done = k >= self.steps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--node', choices=NAMES, help='the node this process is (or --composed)')
    ap.add_argument('--composed', action='store_true', help='every node of the graph in this one process')
    ap.add_argument('--raw', action='store_true', help='per-step topics as CDR bytes, no message conversion')
    ap.add_argument('--no-sim-time', action='store_true',
                    help='no node on sim time: /clock without its time sources (what they cost)')
    ap.add_argument('--steps', type=int, required=True, help='steps after step 0 (>= 1)')
    ap.add_argument('--control-period', type=float, default=0.1, help='h (s), for the stamps')
    ap.add_argument('--timeout', type=float, default=60.0, help='to match the graph, and the longest silence after (s)')
    ap.add_argument('--report', default='', help='JSON file for this process\'s CPU time at exit')
    args = ap.parse_args(argv)
    if args.steps < 1:
        ap.error(f'--steps {args.steps}: must be >= 1')
    if (args.node is None) == (not args.composed):
        ap.error('give either --node NAME or --composed')
    if args.node and topics.tug_of(args.node):  # a vessel: UDPv4 on loopback, as the launcher runs a tug
        base = os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE')
        folder = Path(tempfile.mkdtemp(prefix='tugdp-vessel-'))
        try:
            (folder / 'vessel.xml').write_text(transport.udp_profile(Path(base) if base else None, transport.LOOPBACK))
            os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(folder / 'vessel.xml')
            return run(args)
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return run(args)


def run(args: argparse.Namespace) -> int:
    rclpy.init(args=['--ros-args'], signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    h_ns = topics.period_ns(args.control_period)
    nodes = [Skeleton(name, args.steps, h_ns, args.raw, not args.no_sim_time)
             for name in (NAMES if args.composed else (args.node,))]
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    plant = next((n for n in nodes if n.graph_name == 'plant'), None)
    try:
        end = time.monotonic() + args.timeout
        while not all(n.done for n in nodes):
            if not all(n.started for n in nodes) and time.monotonic() > end:
                late = ', '.join(n.get_name() for n in nodes if not n.started)
                print(f'skeleton {late}: the graph did not match within {args.timeout} s', file=sys.stderr)
                return 1
            if any(n.started and time.monotonic() - n.last_heard > args.timeout for n in nodes):
                print(f'skeleton: nothing received for {args.timeout} s', file=sys.stderr)
                return 1
            if args.composed:
                spin_for(executor, 0.05)  # as the composed process spins (tugdp_sim.composed)
            else:
                executor.spin_once(timeout_sec=0.05)  # as a node process spins (tugdp_ros.lifecycle)
        for node in nodes:  # nothing lost: every reader has the last step
            for pub, _ in node.pubs.values():
                pub.wait_for_all_acked(Duration(seconds=2.0))
        if args.report:
            with open(args.report, 'w', encoding='utf-8') as f:
                json.dump({'node': args.node or 'composed', 'cpu_s': cpu_s(),
                           'cpu_ready_s': max(n.cpu_ready_s for n in nodes)}, f)
        if plant is not None:
            ms = [t * 1e-6 for t in plant.step_ns]
            print(json.dumps({'ms_per_step': statistics.fmean(ms), 'median_ms': statistics.median(ms),
                              'steps': len(ms), 'ms': ms}), flush=True)
        return 0
    finally:
        teardown(executor, nodes, TEARDOWN_S)


if __name__ == '__main__':
    sys.exit(main())
