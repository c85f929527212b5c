"""The base of every tugdp node: scenario keys as parameters (tugdp_ros.params), counted
publishers, admitted subscriptions (tugdp_ros.admission), readiness on system/ready (information), the end
of the run, a JSON report and exit diagnostics. Its process life is tugdp_ros.lifecycle.

The end of the run: a worker of the graph (tugdp_core.graph.WORKERS) also takes run.duration_s
(`scenario_keys`) and is done once it has sent the last of its per-step topics for the last
step N; it then publishes its exit diagnostics, waits for their acknowledgement and exits by
itself. The plant publishes its outcome on diagnostics (status 'tugdp/plant') after step N;
the recorder ends on it and every node's exit diagnostics.

A node is thin glue: it names itself, builds its cores from its parameters, converts
messages (its package's convert module) and calls the cores.
"""
from __future__ import annotations

import json
import os
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher
from std_msgs.msg import String

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_ros import qos
from tugdp_ros.admission import Admission
from tugdp_ros.convert import header, stamp_of
from tugdp_ros.lifecycle import cpu_s
from tugdp_ros.params import declare_option, declare_values, node_keys

TRACE_ENV = 'TUGDP_TRACE_DIR'
PLANT_STATUS = f'tugdp/{graph.TIME_AUTHORITY}'  # the plant's diagnostics: the run outcome, then its exit
END_KEYS = ('run.duration_s',)  # what a worker needs to know its last step
ACK_S = 2.0  # longest wait (s, wall) at exit for every subscriber to acknowledge everything sent
INTERRUPTED_ACK_S = 0.25  # the same when a signal stops the node: a dead reader never acknowledges


def scenario_keys(name: str) -> tuple[str, ...]:
    """The scenario keys of node `name` of the graph: those its builders read
    (tugdp_ros.params.node_keys), and for a worker the run's length, to end after step N."""
    keys = node_keys(name)
    return tuple(dict.fromkeys(keys + END_KEYS)) if name in graph.WORKERS and keys else keys


class StepJoin:
    """Messages of several topics matched by step: `done(k, {topic: msg})` runs once every
    topic's message of step k is in (in whichever order they arrive)."""

    def __init__(self, node: TugdpNode, subscriptions: dict[str, Any],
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

    def __init__(self, name: str, keys: Sequence[str] | None = None) -> None:
        """`keys`: the scenario keys to declare; default: those of node `name` of the graph."""
        super().__init__(name)
        self.values = declare_values(self, scenario_keys(name) if keys is None else keys)
        self.report_file = str(self.declare_option('report_file', '', 'JSON report written at exit ("" = none)'))
        self.published: Counter[str] = Counter()
        self.received: Counter[str] = Counter()
        self.h_ns = graph.period_ns(float(self.values.get('run.control_period_s', 0.1)))
        self.admission = Admission(self.h_ns, self._check_for,
                                   lambda text: self.get_logger().warning(text, throttle_duration_sec=2.0))
        self.rejected = self.admission.rejected
        self.done = False  # set by a node that has finished its job
        self.interrupted = False  # set when a signal ends the node before it is done
        self.exit_code = 0
        self._pubs: dict[str, Publisher] = {}
        self._pub_names: dict[Publisher, str] = {}
        # A worker is done once it has sent its last per-step topic of the last step.
        spec = graph.NODES.get(name)
        self._end_topic = spec.publishes[-1] if spec and spec.publishes and name in graph.WORKERS else None
        self.last_step = core_build.steps(self.values) if 'run.duration_s' in self.values else None
        self._end_pub: Publisher | None = None
        # With TUGDP_TRACE_DIR set, every publish and receive is timed (monotonic ns, the same
        # clock in every process) and written to <dir>/<node>.trace.json at exit.
        trace_dir = os.environ.get(TRACE_ENV, '')
        self._trace: list[tuple[int, str, str]] | None = [] if trace_dir else None
        self._trace_dir = trace_dir
        self._ready_pub = self.add_publisher(String, graph.READY)
        self.diag_pub = self.add_publisher(DiagnosticArray, graph.DIAGNOSTICS)
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = self.create_timer(0.02, self._check_ready, clock=self._wall)
        self.is_ready = False
        self.cpu_ready_s = 0.0  # CPU time (s) used until every subscription matched

    # -- endpoints ---------------------------------------------------------------------
    def add_publisher(self, msg_type: Any, topic: str) -> Publisher:
        pub = self.create_publisher(msg_type, topic, qos.PUB)
        self._pubs[pub.topic_name] = pub
        self._pub_names[pub] = pub.topic_name  # (a call into rcl each time otherwise)
        if topic == self._end_topic and self.last_step is not None:
            self._end_pub = pub
        return pub

    def send(self, pub: Publisher, msg: Any) -> None:
        name = self._pub_names[pub]
        if self._trace is None:
            pub.publish(msg)
        else:
            self._trace.append((time.monotonic_ns(), 'publish', name))
            pub.publish(msg)
            self._trace.append((time.monotonic_ns(), 'published', name))
        self.published[name] += 1
        if pub is self._end_pub and not self.done and self.last_step is not None:
            stamp = stamp_of(msg)
            if graph.step_of(stamp.sec, stamp.nanosec, self.h_ns) >= self.last_step:
                self.get_logger().info(f'step {self.last_step}, the last of the run, is sent: finishing')
                self.done = True

    def add_subscription(self, msg_type: Any, topic: str, callback: Callable[..., None], raw: bool = False) -> Any:
        """Subscribe with the system's QoS, counting what arrives.

        A stamped message (header or /clock) is first admitted: its stamp must be on the step
        grid and later than the last one admitted on this topic, every float in it finite, and
        `self.check_<topic>(msg)` (if the node has one) must find no problem. A message that
        fails is rejected: counted, warned about (throttled), never passed on. The callback
        then gets (msg, k), k the step of the stamp. Raw and unstamped messages go through as is.
        """
        holder: list[str] = []  # the fully qualified topic name, once the subscription exists
        stamped = not raw and (hasattr(msg_type, 'header') or msg_type.__name__ == 'Clock')

        def counted(msg: Any) -> None:
            name = holder[0]
            if self._trace is not None:
                self._trace.append((time.monotonic_ns(), 'received', name))
            self.received[name] += 1
            if not stamped:
                callback(msg)
                return
            k = self.admission.admit(name, msg)
            if k is not None:
                callback(msg, k)

        sub = self.create_subscription(msg_type, topic, counted, qos.SUB, raw=raw)
        holder.append(sub.topic_name)
        return sub

    def _check_for(self, topic: str) -> Callable[[Any], str | None] | None:
        """The node's own check of a topic's messages: its method check_<topic>, if any."""
        return getattr(self, 'check_' + topic.strip('/').replace('/', '_'), None)

    def declare_option(self, name: str, default: Any, description: str, lo: float | None = None) -> Any:
        """A node's own read-only parameter (not a scenario key), with an optional lower bound."""
        return declare_option(self, name, default, description, lo)

    def wall_time(self) -> float:
        """Steady wall-clock seconds: only for deadlines and pacing, never for the maths."""
        return self._wall.now().nanoseconds * 1e-9

    # -- readiness ----------------------------------------------------------------------
    def _check_ready(self) -> None:
        """Announce readiness on system/ready once every subscription (incl. /clock of sim
        time) has matched a publisher. Information only (replay and the tests wait for it):
        the plant starts sim time by graph matching, so a node that sends nothing can join."""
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
        return DiagnosticArray(header=header(self.admission.last_step() * self.h_ns, graph.FRAME_MAP),
                               status=[self.diagnostics()])

    def finish(self, executor: Any, diagnostics_sent: bool = False) -> None:
        """Publish the final diagnostics, wait (at most ACK_S in all) until every subscriber
        has acknowledged everything published, then write the report. Interrupted (SIGINT,
        SIGTERM: the run is being stopped, perhaps because a reader died, which never acks),
        the wait is INTERRUPTED_ACK_S and a missing acknowledgement is only logged."""
        if not diagnostics_sent:
            self.send(self.diag_pub, self.final_diagnostics())
        limit = INTERRUPTED_ACK_S if self.interrupted else ACK_S
        end = self.wall_time() + limit
        for topic, pub in self._pubs.items():
            if self.published[topic] and not pub.wait_for_all_acked(
                    Duration(seconds=max(end - self.wall_time(), 0.01))):
                if self.interrupted:
                    self.get_logger().warning(f'{topic}: not every subscriber acknowledged within {limit:g} s '
                                              '(interrupted)')
                    continue
                self.get_logger().error(f'{topic}: not every subscriber acknowledged within {limit:g} s')
                self.exit_code = self.exit_code or 1
        if self._trace is not None:
            path = Path(self._trace_dir) / f'{self.get_name()}.trace.json'
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self._trace))
        self.write_report()

    def write_report(self) -> None:
        """The JSON report to `report_file` (if set), whole or not at all (a temporary, renamed)."""
        if self.report_file:
            path = Path(self.report_file)
            tmp = path.with_suffix('.tmp')
            tmp.write_text(json.dumps(self.report(), indent=2) + '\n')
            tmp.replace(path)

