"""The rclpy runtime every tugdp node shares: parameters from the key spec, counted
publishers, readiness, clean shutdown on SIGINT/SIGTERM, a JSON report at exit.

A node is thin glue: it declares the scenario keys it needs as read-only parameters
(ParameterDescriptor with the spec's description and range), converts messages, calls its
core. `main()` spins it until SIGINT/SIGTERM or until it says it is done, then waits until
every subscriber has acknowledged what it published (nothing is lost when it exits) and
writes its report (counts, faults) to the `report_file` parameter if set.
"""
from __future__ import annotations

import faulthandler
import json
import math
import os
import resource
import signal
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Header, String

from tugdp_common import topics, validate
from tugdp_common.spec import SPEC, Key

_ROS_TYPE = {'float': Parameter.Type.DOUBLE, 'int': Parameter.Type.INTEGER, 'bool': Parameter.Type.BOOL,
             'str': Parameter.Type.STRING, 'vec': Parameter.Type.DOUBLE_ARRAY, 'mat3': Parameter.Type.DOUBLE_ARRAY}


TRACE_ENV = 'TUGDP_TRACE_DIR'


class ParameterError(ValueError):
    """A parameter is missing, of the wrong type or out of range; the message names it."""


def descriptor(key: str, spec: Key) -> ParameterDescriptor:
    d = ParameterDescriptor(name=key, type=_ROS_TYPE[spec.kind].value, description=spec.description,
                            read_only=True)
    if spec.kind == 'float' and math.isfinite(spec.lo):
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.lo), to_value=math.inf)]
    if spec.kind == 'int' and math.isfinite(spec.lo):
        d.integer_range = [IntegerRange(from_value=int(spec.lo), to_value=2 ** 63 - 1)]
    if spec.kind in ('vec', 'mat3'):
        n = spec.n if spec.kind == 'vec' else 9
        d.additional_constraints = f'{n} values' + (f', each {spec._bound()}' if math.isfinite(spec.lo) else '')
    return d


def declare_values(node: Node, keys: Sequence[str]) -> dict[str, Any]:
    """Declare each scenario key as a read-only parameter without default; return the values.

    Raises ParameterError naming every unset parameter, or the first mistyped or invalid one.
    """
    values: dict[str, Any] = {}
    unset: list[str] = []
    for key in dict.fromkeys(keys):
        spec = SPEC[key]
        try:
            node.declare_parameter(key, _ROS_TYPE[spec.kind], descriptor(key, spec))
            raw = node.get_parameter(key).value
        except ParameterUninitializedException:
            unset.append(key)
            continue
        except ParameterException as exc:
            raise ParameterError(f'parameter {key!r} ({spec.description}): {exc}') from None
        value = spec.from_param(list(raw) if isinstance(raw, (list, tuple)) or hasattr(raw, 'tolist') else raw)
        problem = spec.check(value)
        if problem:
            raise ParameterError(f'parameter {key!r} = {value!r}: {problem}')
        values[key] = value
    if unset:
        raise ParameterError('parameters not set: ' + ', '.join(repr(k) for k in unset) +
                             ' (pass --ros-args --params-file FILE; every `scripts/tugdp run` writes one as '
                             '<out>/params.yaml)')
    return values


def _no_problem(_msg: Any) -> None:
    return None


class StepJoin:
    """Messages of several topics matched by step: `done(k, {topic: msg})` runs once every
    topic's message of step k is in (in whichever order they arrive)."""

    def __init__(self, node: 'TugdpNode', subscriptions: dict[str, Any],
                 done: Callable[[int, dict[str, Any]], None]) -> None:
        self.pending: dict[int, dict[str, Any]] = {}
        self.need = len(subscriptions)
        self.done = done
        for topic, msg_type in subscriptions.items():
            node.add_subscription(msg_type, topic, lambda msg, k, topic=topic: self.add(topic, k, msg))

    def add(self, topic: str, k: int, msg: Any) -> None:
        got = self.pending.setdefault(k, {})
        got[topic] = msg
        if len(got) == self.need:
            del self.pending[k]
            self.done(k, got)


class TugdpNode(Node):
    """Base of every tugdp node."""

    TEARDOWN_S = 10.0  # longest finish + destroy + shutdown (s): acks take at most 2 s

    def __init__(self, name: str, keys: Sequence[str] = ()) -> None:
        super().__init__(name)
        self.values = declare_values(self, keys)
        self.report_file = str(self.declare_option('report_file', '', 'JSON report written at exit ("" = none)'))
        self.published: Counter[str] = Counter()
        self.received: Counter[str] = Counter()
        self.rejected: Counter[str] = Counter()
        self._next_step: Counter[str] = Counter()  # per topic: the least step still acceptable
        self.h_ns = topics.period_ns(float(self.values.get('run.control_period_s', 0.1)))
        self.done = False  # set by a node that has finished its job
        self.exit_code = 0
        self._pubs: dict[str, Publisher] = {}
        self._checks: dict[str, Callable[[Any], str | None]] = {}  # per topic: its check_<topic> method
        # With TUGDP_TRACE_DIR set, every publish and receive is timed (monotonic ns, the same
        # clock in every process) and written to <dir>/<node>.trace.json at exit.
        trace_dir = os.environ.get(TRACE_ENV, '')
        self._trace: list[tuple[int, str, str]] | None = [] if trace_dir else None
        self._trace_dir = trace_dir
        self._ready_pub = self.add_publisher(String, topics.READY)
        self.diag_pub = self.add_publisher(DiagnosticArray, topics.DIAGNOSTICS)
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = self.create_timer(0.02, self._check_ready, clock=self._wall)
        self.is_ready = False
        self.cpu_ready_s = 0.0  # CPU time (s) used until every subscription matched

    # -- endpoints ---------------------------------------------------------------------
    def add_publisher(self, msg_type: Any, topic: str) -> Publisher:
        pub = self.create_publisher(msg_type, topic, topics.QOS_PUB)
        self._pubs[pub.topic_name] = pub
        return pub

    def send(self, pub: Publisher, msg: Any) -> None:
        if self._trace is None:
            pub.publish(msg)
        else:
            self._trace.append((time.monotonic_ns(), 'publish', pub.topic_name))
            pub.publish(msg)
            self._trace.append((time.monotonic_ns(), 'published', pub.topic_name))
        self.published[pub.topic_name] += 1

    def add_subscription(self, msg_type: Any, topic: str, callback: Callable[..., None], raw: bool = False) -> Any:
        """Subscribe with the system's QoS, counting what arrives.

        A stamped message (header or /clock) is first admitted: its stamp must be on the step
        grid and later than the last one admitted on this topic, every float in it finite, and
        `self.check_<topic>(msg)` (if the node has one) must find no problem. A message that
        fails is rejected: counted, warned about (throttled), never passed on. The callback
        then gets (msg, k), k the step of the stamp. Raw and unstamped messages go through as is.
        """
        holder: list[Any] = []
        stamped = not raw and (hasattr(msg_type, 'header') or msg_type.__name__ == 'Clock')

        def counted(msg: Any) -> None:
            name = holder[0].topic_name
            if self._trace is not None:
                self._trace.append((time.monotonic_ns(), 'received', name))
            self.received[name] += 1
            if not stamped:
                callback(msg)
                return
            k = self.admit(name, msg)
            if k is not None:
                callback(msg, k)

        sub = self.create_subscription(msg_type, topic, counted, topics.QOS_SUB, raw=raw)
        holder.append(sub)
        return sub

    def admit(self, topic: str, msg: Any) -> int | None:
        """Step index of an acceptable message, or None after rejecting it."""
        stamp = topics.stamp_of(msg)
        try:
            k = topics.step_of(stamp.sec, stamp.nanosec, self.h_ns)
        except ValueError as exc:
            return self.reject(topic, f'{exc}')
        if k < self._next_step[topic]:
            return self.reject(topic, f'stamp {k * self.h_ns * 1e-9:.3f} s goes backwards (expected >= '
                                      f'{self._next_step[topic] * self.h_ns * 1e-9:.3f} s)')
        bad = validate.non_finite(msg)
        if bad:
            return self.reject(topic, f'{bad} is not finite')
        check = self._checks.get(topic)
        if check is None:
            check = self._checks[topic] = getattr(self, 'check_' + topic.strip('/').replace('/', '_'), _no_problem)
        problem = check(msg)
        if problem:
            return self.reject(topic, problem)
        self._next_step[topic] = k + 1
        return k

    def reject(self, topic: str, why: str) -> None:
        self.rejected[topic] += 1
        self.get_logger().warning(f'{topic}: rejected a message: {why} ({self.rejected[topic]} so far)',
                                  throttle_duration_sec=2.0)
        return None

    def declare_option(self, name: str, default: Any, description: str, lo: float | None = None) -> Any:
        """A node's own read-only parameter (not a scenario key), with an optional lower bound."""
        d = ParameterDescriptor(description=description, read_only=True)
        if lo is not None:
            d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=math.inf)]
        return self.declare_parameter(name, default, d).value

    def wall_time(self) -> float:
        """Steady wall-clock seconds: only for deadlines and pacing, never for the maths."""
        return self._wall.now().nanoseconds * 1e-9

    # -- readiness ----------------------------------------------------------------------
    def _check_ready(self) -> None:
        """Announce readiness once every subscription (incl. /clock of sim time) has matched a
        publisher: with one publisher per topic, every edge of the graph is then matched."""
        if all(s.get_publisher_count() > 0 for s in self.subscriptions):
            self.is_ready = True
            self.cpu_ready_s = cpu_s()
            self._ready_timer.cancel()
            self.send(self._ready_pub, String(data=self.get_name()))
            self.get_logger().debug('ready: every subscription matched')

    # -- exit -----------------------------------------------------------------------------
    def report(self) -> dict[str, Any]:
        return {'node': self.get_name(), 'published': dict(self.published), 'received': dict(self.received),
                'rejected': dict(self.rejected), 'exit_code': self.exit_code,
                'cpu_s': cpu_s(), 'cpu_ready_s': self.cpu_ready_s}

    def diagnostics(self) -> DiagnosticStatus:
        """What this node received and rejected, published once at exit (and so recorded)."""
        values = [KeyValue(key=f'received {t}', value=str(n)) for t, n in sorted(self.received.items())]
        values += [KeyValue(key=f'rejected {t}', value=str(n)) for t, n in sorted(self.rejected.items())]
        total = sum(self.rejected.values())
        return DiagnosticStatus(level=DiagnosticStatus.WARN if total else DiagnosticStatus.OK,
                                name=f'tugdp/{self.get_name()}', hardware_id='tugdp',
                                message=f'{total} messages rejected' if total else 'no message rejected',
                                values=values)

    def final_diagnostics(self) -> DiagnosticArray:
        """The exit diagnostics, stamped with the last step this node admitted."""
        last = max(self._next_step.values(), default=1) - 1
        return DiagnosticArray(header=header(max(last, 0) * self.h_ns, topics.FRAME_MAP), status=[self.diagnostics()])

    def finish(self, executor: SingleThreadedExecutor, diagnostics_sent: bool = False) -> None:
        """Publish the final diagnostics, wait (at most 2 s in all) until every subscriber has
        acknowledged everything published, then write the report."""
        if not diagnostics_sent:
            self.send(self.diag_pub, self.final_diagnostics())
        end = self.wall_time() + 2.0
        for topic, pub in self._pubs.items():
            if self.published[topic] and not pub.wait_for_all_acked(
                    Duration(seconds=max(end - self.wall_time(), 0.01))):
                self.get_logger().error(f'{topic}: not every subscriber acknowledged within 2 s')
                self.exit_code = self.exit_code or 1
        if self._trace is not None:
            path = Path(self._trace_dir) / f'{self.get_name()}.trace.json'
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self._trace))
        if self.report_file:
            path = Path(self.report_file)
            tmp = path.with_suffix('.tmp')
            tmp.write_text(json.dumps(self.report(), indent=2) + '\n')
            tmp.replace(path)


def cpu_s() -> float:
    """CPU time (s, user + system, every thread) this process has used so far."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def make_executor() -> Any:
    """The executor every node spins, driven by spin_once: rclpy's EventsExecutor (default; the
    lockstep ran 1.7x faster on it than on the SingleThreadedExecutor), or with
    TUGDP_EXECUTOR=single the SingleThreadedExecutor."""
    if os.environ.get('TUGDP_EXECUTOR', 'events') == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def main(factory: Callable[[], TugdpNode], args: Sequence[str] | None = None) -> int:
    """Run one node until SIGINT/SIGTERM or until it is done; return its exit code.

    Never hangs: SIGUSR1 dumps every thread's Python stack to the log (the launcher sends it
    before it kills a node that did not stop), and a teardown (finish, destroy, shutdown)
    longer than the node's TEARDOWN_S dumps the stacks and exits with code 1.
    """
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=list(args) if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    stop: list[int] = []

    def on_signal(signum: int, _frame: Any) -> None:
        stop.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node: TugdpNode | None = None
    executor: Any = None
    try:
        try:
            node = factory()
        except ValueError as exc:  # ParameterError, or a core rejecting its values
            print(f'{getattr(factory, "NAME", "tugdp node")}: {exc}', file=sys.stderr, flush=True)
            return 2
        executor = make_executor()
        executor.add_node(node)
        while not stop and not node.done:
            executor.spin_once(timeout_sec=0.1)
        faulthandler.dump_traceback_later(node.TEARDOWN_S, exit=True)
        node.finish(executor)
        return node.exit_code
    finally:
        faulthandler.cancel_dump_traceback_later()  # finish is over: teardown() guards the rest
        teardown(executor, node, node.TEARDOWN_S if node is not None else 10.0)


# Exit status of a process whose rclpy teardown hung after its work was done (report written,
# everything acknowledged): killed by its own SIGALRM after the stacks went to stderr.
TEARDOWN_HUNG = -signal.SIGALRM


def teardown(executor: Any, node: Node | None, limit_s: float) -> None:
    """End a process's rclpy: executor, then node, then context, while all are alive; the
    process ends within `limit_s` seconds whatever happens.

    rclpy's teardown can deadlock holding the GIL (seen here about once in 200 process exits:
    Node.destroy_node spinning in the participant's deletion; once an EventsExecutor
    collected at interpreter exit, in EventHandler.__exit__). No Python code runs then, so the
    guard is the kernel's: SIGALRM, whose faulthandler hook dumps every thread's stack to
    stderr and re-raises it, ending the process with status TEARDOWN_HUNG. The alarm stays
    armed through interpreter exit: call this only at the end of a process's entry point.
    """
    faulthandler.register(signal.SIGALRM, all_threads=True, chain=True)
    signal.alarm(max(1, math.ceil(limit_s)))
    if executor is not None:
        executor.shutdown(timeout_sec=2.0)
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()


def time_msg(t_ns: int) -> Time:
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def header(t_ns: int, frame_id: str) -> Header:
    return Header(stamp=time_msg(t_ns), frame_id=frame_id)


def wrench_msg(t_ns: int, tau: Any) -> WrenchStamped:
    """Body-frame wrench tau = [X (N), Y (N), N (N m)] as WrenchStamped in base_link_frd."""
    w = WrenchStamped(header=header(t_ns, topics.FRAME_BODY))
    w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z = (float(tau[0]), float(tau[1]), float(tau[2]))
    return w


def wrench_of(msg: WrenchStamped) -> np.ndarray:
    return np.array([msg.wrench.force.x, msg.wrench.force.y, msg.wrench.torque.z])
