"""One process of the benchmark ring: the rclpy floor of a lockstep chain.

N processes form a ring bench/ring_0 -> process 1 -> bench/ring_1 -> ... -> process 0. Each
forwards what it receives to the next, on the executor and with the QoS the tugdp nodes use,
either typed (taken as the chain's message type and published again, as a node does) or raw
(serialised bytes, no conversion). Process 0 injects one token at a time and times its
rounds; it prints one JSON line {"ms_per_round": [...]} on stdout and exits, and the others
exit when they see the stop token (sequence number -1). With --index N (one past the ring) a
process is a sink instead: it subscribes raw to every ring topic, as the recorder does to
every topic of the system, and counts.

    python -m tugdp_dev.ring --index I --count N [--rounds R] [--mode typed|raw] [--qos system|default]

With --composed every node of the ring (and the sink, with --sink) is in ONE process, on one
executor: the floor of the composed layout (tugdp_sim.composed). It prints as process 0 does.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from collections.abc import Callable
from typing import Any, Protocol

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from tugdp_core import graph as topics
from tugdp_msgs.msg import ObserverState
from tugdp_ros import qos as system_qos
from tugdp_ros.lifecycle import make_executor, teardown

MSG_TYPE = ObserverState  # the chain's largest per-step message (observer -> SMC)
STOP = -1
TEARDOWN_S = 10.0  # longest teardown after the job is done (s); see tugdp_ros.lifecycle.teardown


class Spinner(Protocol):
    """What the ring needs of an executor (make_executor's: rclpy's EventsExecutor or its
    SingleThreadedExecutor, which share no base class)."""

    def spin_once(self, timeout_sec: float | None = None) -> None: ...

    def spin_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None: ...


def topic(i: int) -> str:
    return f'bench/ring_{i}'


def token(seq: int) -> ObserverState:
    msg = ObserverState()
    msg.header.stamp.sec = seq  # the sequence number travels in the stamp
    msg.header.frame_id = topics.FRAME_MAP
    return msg


def seq_of(msg: Any) -> int:  # CDR bytes or an ObserverState (untyped ROS class)
    if isinstance(msg, bytes):  # CDR: 4-byte encapsulation header, then header.stamp.sec (int32 LE)
        return int.from_bytes(msg[4:8], 'little', signed=True)
    return int(msg.header.stamp.sec)


class Sink(Node):
    """Every ring topic, raw, counted: the recorder's share of the traffic."""

    def __init__(self, count: int, qos: str) -> None:
        super().__init__('ring_sink')
        sub_qos = system_qos.SUB if qos == 'system' else 10
        self.received = 0
        self.stops = 0
        self.subs = [self.create_subscription(MSG_TYPE, topic(i), self.on_message, sub_qos, raw=True)
                     for i in range(count)]
        self.stopped = False
        self.matched = False  # every ring topic has had a writer
        self.count = count

    def on_message(self, msg: bytes) -> None:
        self.received += 1
        if seq_of(msg) == STOP:
            self.stops += 1
            self.stopped = self.stops == self.count

    def orphaned(self) -> bool:
        """Every ring writer it had matched is gone: a stop token it never got (a writer that
        ended before this reader matched it) will not come, so it ends too."""
        counts = [s.get_publisher_count() for s in self.subs]
        self.matched = self.matched or all(counts)
        return self.matched and not any(counts)


class Ring(Node):
    def __init__(self, index: int, count: int, raw: bool, qos: str) -> None:
        super().__init__(f'ring_{index}')
        self.index, self.raw = index, raw
        pub_qos, sub_qos = (system_qos.PUB, system_qos.SUB) if qos == 'system' else (10, 10)
        self.pub = self.create_publisher(MSG_TYPE, topic((index + 1) % count), pub_qos)
        self.sub = self.create_subscription(MSG_TYPE, topic(index), self.on_message, sub_qos, raw=raw)
        self.returned: list[int] = []
        self.back: Future | None = None
        self.stopped = False

    def on_message(self, msg: Any) -> None:  # CDR bytes with raw, else an ObserverState
        seq = seq_of(msg)
        if self.index == 0:
            self.returned.append(seq)
            if self.back is not None and not self.back.done():
                self.back.set_result(seq)
            return
        self.pub.publish(msg)
        if seq == STOP:
            self.stopped = True

    def send(self, seq: int) -> None:
        msg = token(seq)
        self.pub.publish(serialize_message(msg) if self.raw else msg)


def spin_until(executor: Spinner, done: Callable[[], bool], timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > end:
            return False
        executor.spin_once(timeout_sec=0.05)  # as a node process spins (tugdp_ros.lifecycle)
    return True


def lead(node: Ring, executor: Spinner, rounds: int, timeout_s: float) -> list[float]:
    """Process 0: prove the ring closed, then time `rounds` single-token rounds (ms)."""
    seq = 1_000_000  # probes count up from here until one comes back
    end = time.monotonic() + timeout_s
    while not node.returned:
        if time.monotonic() > end:
            raise TimeoutError(f'the ring did not close within {timeout_s} s')
        node.send(seq)
        seq += 1
        spin_until(executor, lambda: bool(node.returned), 0.2)
    spin_until(executor, lambda: False, 0.5)  # drain stray probes
    node.returned.clear()
    times: list[float] = []
    for k in range(rounds):
        t0 = time.perf_counter()
        node.back = Future()  # completed by the token's return: the wait stays in rclpy's loop
        node.send(k)
        while k not in node.returned:
            executor.spin_until_future_complete(node.back, timeout_sec=1.0)
        times.append((time.perf_counter() - t0) * 1e3)
        node.returned.clear()
    node.send(STOP)
    spin_until(executor, lambda: STOP in node.returned, 5.0)
    return times


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--index', type=int, help='this process\'s place in the ring (required without --composed)')
    ap.add_argument('--composed', action='store_true', help='the whole ring in this one process')
    ap.add_argument('--sink', action='store_true', help='with --composed: add the sink')
    ap.add_argument('--count', type=int, required=True)
    ap.add_argument('--rounds', type=int, default=2000)
    ap.add_argument('--mode', choices=('typed', 'raw'), default='typed')
    ap.add_argument('--qos', choices=('system', 'default'), default='system',
                    help="the nodes' QoS (system) or rclpy's default (reliable, volatile, depth 10)")
    ap.add_argument('--timeout', type=float, default=30.0, help='to close the ring (s)')
    args = ap.parse_args(argv)
    rclpy.init(args=['--ros-args'], signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    if args.composed:
        return composed(args)
    if args.index is None or not 0 <= args.index <= args.count:
        ap.error(f'--index {args.index}: must be in 0 .. {args.count} (= the sink)')
    node: Sink | Ring = (Sink(args.count, args.qos) if args.index == args.count
                         else Ring(args.index, args.count, args.mode == 'raw', args.qos))
    executor = make_executor()
    executor.add_node(node)
    try:
        if isinstance(node, Ring) and args.index == 0:
            times = lead(node, executor, args.rounds, args.timeout)
            print(json.dumps({'ms_per_round': times}), flush=True)
        elif isinstance(node, Sink):
            sink = node
            spin_until(executor, lambda: sink.stopped or sink.orphaned(), args.timeout + 600.0)
        else:
            ring = node
            spin_until(executor, lambda: ring.stopped, args.timeout + 600.0)
            # stay until the stop token is acknowledged downstream
            ring.pub.wait_for_all_acked(Duration(seconds=2.0))
        return 0
    finally:
        teardown(executor, node, TEARDOWN_S)


def composed(args: argparse.Namespace) -> int:
    """The whole ring (and the sink) as nodes of this one process, on one executor."""
    ring = [Ring(i, args.count, args.mode == 'raw', args.qos) for i in range(args.count)]
    nodes: list[Node] = [*ring, *([Sink(args.count, args.qos)] if args.sink else [])]
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    try:
        times = lead(ring[0], executor, args.rounds, args.timeout)
        print(json.dumps({'ms_per_round': times}), flush=True)
        return 0
    finally:
        teardown(executor, nodes, TEARDOWN_S)


if __name__ == '__main__':
    sys.exit(main())
