"""The base of every tugdp node: scenario keys as parameters (tugdp_ros.params), counted
publishers, admitted subscriptions (tugdp_ros.admission), readiness on system/ready
(information), the end of the run, a JSON report and its exit counts on system/exit
(tugdp_ros.control). Its process life is tugdp_ros.lifecycle.

The end of the run: a worker of the graph (tugdp_core.graph.WORKERS) also takes run.duration_s
(`TugdpNode.scenario_keys`) and is done once it has sent the last of its per-step topics for the last
step N; it then publishes its exit counts, waits for their acknowledgement and exits by
itself. The plant publishes its outcome on system/outcome after step N; the recorder ends on
it and every node's exit.

A node is thin glue: it names itself, builds its cores from its parameters, converts
messages (its package's convert module) and calls the cores.
"""
from __future__ import annotations

import json
import os
import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.join import LatestJoin, StepJoin
from tugdp_core.tugs import TugConfig
from tugdp_core.wallclock import Watchdog
from tugdp_msgs.msg import NodeExit
from tugdp_ros import codecs, control, qos, rules
from tugdp_ros.admission import Admission
from tugdp_ros.convert import stamp_of, topic_class
from tugdp_ros.lifecycle import cpu_s
from tugdp_ros.params import BASE_KEYS, declare_option, declare_values

TRACE_ENV = 'TUGDP_TRACE_DIR'
END_KEYS = ('run.duration_s',)  # what a worker needs to know its last step
ACK_S = 10.0  # longest wait (s, wall) at exit for every subscriber to acknowledge everything sent: past the
# 3 s discovery lease (scripts/tugdp_env/fastdds_profile.xml) in which a killed tug's readers are removed, and
# the recorder's backlog at the end of a loaded run (off the chain, it may trail the lockstep by seconds)
INTERRUPTED_ACK_S = 0.25  # the same when a signal stops the node: a dead reader never acknowledges


def stamp_ns(msg: Any) -> int:
    """A traced message's stamp (ns), or -1 for one without (the control plane's)."""
    try:
        t = stamp_of(msg)
    except (AttributeError, ValueError):
        return -1
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


class TugdpNode(Node):
    """Base of every tugdp node.

    A subclass names its row of tugdp_core.graph.NODES (`NAME`) and what it builds from the
    scenario (`CONFIGS`: stage classes and stage configs, tugdp_core.stage): its scenario keys
    are what they declare (their scenario_keys()). Its endpoints are its row's, and only
    those: the base creates a publisher for every topic the row publishes or announces
    (`self.pubs`), `join` subscribes to the row's reads, joined by step, and `listen` to its
    listens. Each read topic is admitted with the
    rule of its message type (tugdp_ros.rules)."""

    NAME: ClassVar[str] = ''  # its row of tugdp_core.graph.NODES ('': a node outside the graph, e.g. a test's)
    CONFIGS: ClassVar[tuple[Any, ...]] = ()  # stage classes and configs whose keys it reads (scenario_keys())
    TEARDOWN_S = 15.0  # longest finish + destroy + shutdown (s): acks take at most ACK_S

    @classmethod
    def scenario_keys(cls) -> tuple[str, ...]:
        """The scenario keys it declares as parameters: the period, what its CONFIGS declare,
        and for a worker the run's length, to end after step N."""
        if not cls.CONFIGS:
            return ()
        keys = BASE_KEYS + tuple(k for c in cls.CONFIGS for k in c.scenario_keys()) + (
            END_KEYS if cls.NAME in graph.WORKERS else ())
        return tuple(dict.fromkeys(keys))

    def __init__(self, name: str | None = None, keys: Sequence[str] | None = None, namespace: str | None = None,
                 graph_name: str | None = None) -> None:
        """`name`: the ROS node name (default NAME); `keys`: the scenario keys to declare
        (default: scenario_keys()); `namespace`: its ROS namespace (default: the one it is
        started in); `graph_name`: its name in the graph (default the node name; a fleet
        node's is tug_i), which its readiness, its exit and its report carry."""
        super().__init__(name or self.NAME, namespace=namespace)
        self.graph_name = graph_name or self.get_name()
        self.row = graph.NODES.get(self.NAME, graph.Node('', ''))  # no endpoints outside the graph
        self.values = declare_values(self, self.scenario_keys() if keys is None else keys)
        self.report_file = str(self.declare_option('report_file', '', 'JSON report written at exit ("" = none)'))
        self.published: Counter[str] = Counter()
        self.received: Counter[str] = Counter()
        self.h_ns = graph.period_ns(float(self.values.get('run.control_period_s', 0.1)))
        self.admission = Admission(self.h_ns, lambda text: self.get_logger().warning(text, throttle_duration_sec=2.0))
        self.rejected = self.admission.rejected
        self.done = False  # set by a node that has finished its job
        self.interrupted = False  # set when a signal ends the node before it is done
        self.exit_code = 0
        self.unacked: list[str] = []  # topics some subscriber had not acknowledged at exit (finish)
        self._pubs: dict[str, Publisher] = {}
        self._pub_names: dict[Publisher, str] = {}
        # A worker is done once it has sent its last per-step topic of the last step.
        self._end_topic = self.row.publishes[-1] if self.row.publishes and self.NAME in graph.WORKERS else None
        self.last_step = core_build.steps(self.values) if 'run.duration_s' in self.values else None
        self._end_pub: Publisher | None = None
        # With TUGDP_TRACE_DIR set, every publish and receive is timed (monotonic ns, the same
        # clock in every process) with the message's stamp (ns; -1: none, or a raw message) and
        # written to <dir>/<node>.trace.json at exit: a sample followed through the chain by its
        # stamp, which every stage's output carries on (tugdp_analysis.latency).
        trace_dir = os.environ.get(TRACE_ENV, '')
        self._trace: list[tuple[int, str, str, int]] | None = [] if trace_dir else None
        self._trace_dir = trace_dir
        # Its publishers: those of every tugdp node, then its row's, by graph topic name
        self.pubs: dict[str, Publisher] = {
            t: self._publisher(topic_class(t), t)
            for t in dict.fromkeys((*graph.NODE_BASE_PUBLISHES, *self.row.publishes, *self.row.announces))}
        self._ready_pub = self.pubs[graph.READY]
        self.exit_pub = self.pubs[graph.EXIT]
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        # Off the lockstep (run.clock: wall, a node that reads it; the plant aside: it is the
        # clock) the node's watchdogs, on the steady clock, report on /diagnostics.
        self.wall = self.values.get('run.clock') == 'wall' and self.NAME != graph.TIME_AUTHORITY
        self.watchdogs: dict[str, Watchdog] = {}
        self.rtf = 0.0
        if self.wall:
            self.rtf = float(self.declare_option('real_time_factor', 1.0, 'off the lockstep: the plant\'s sim time '
                                                 'per wall time (the watchdogs\' limits in wall time)', 1e-3))
            self.pubs.update({t: self._publisher(topic_class(t), t) for t in graph.WALL_PUBLISHES})
        self._ready_timer = self.create_timer(0.02, self._check_ready, clock=self._wall)
        self.is_ready = False
        self.cpu_ready_s = 0.0  # CPU time (s) used until every subscription matched

    def get_logger(self) -> Any:
        """rclpy's logger of this node (rclpy's own method carries no annotations)."""
        return super().get_logger()  # type: ignore[no-untyped-call]

    # -- endpoints ---------------------------------------------------------------------
    def topic_name(self, topic: str) -> str:
        """The name it uses for a graph topic: as is, but for a fleet node (in namespace
        <parent>/tug_i) a topic of the whole system is <parent>'s (tugs/command, not
        tug_i/tugs/command), so a tug needs no remapping to join the ship's graph."""
        if not self.row.fleet or topic in graph.FLEET_TOPICS or topic.startswith('/'):
            return topic
        parent = self.get_namespace().rstrip('/').rpartition('/')[0]
        return f'{parent}/{topic}'

    def _publisher(self, msg_type: Any, topic: str) -> Publisher:
        pub = self.create_publisher(msg_type, self.topic_name(topic), qos.pub(topic))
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
            stamp = stamp_ns(msg)
            self._trace.append((time.monotonic_ns(), 'publish', name, stamp))
            pub.publish(msg)
            self._trace.append((time.monotonic_ns(), 'published', name, stamp))
        self.published[name] += 1
        if pub is self._end_pub and not self.done and self.last_step is not None:
            stamp = stamp_of(msg)
            if graph.step_of(stamp.sec, stamp.nanosec, self.h_ns) >= self.last_step:
                self.get_logger().info(f'step {self.last_step}, the last of the run, is sent: finishing')
                self.done = True

    def join(self, done: Callable[[int, dict[str, Any]], None], in_order: bool = False,
             tugs: TugConfig | None = None, profiles: dict[str, Any] | None = None,
             sampled: Mapping[str, Callable[[int], bool]] | None = None) -> StepJoin:
        """Subscribe to every topic the node's row reads (a fleet topic: every tug's of
        `tugs`); `done(k, {topic: msg})` runs once every one's message of step k is in
        (tugdp_core.join.StepJoin; `in_order`: steps in sequence from 0). Each message is first
        admitted: its stamp on the step grid and later than the topic's last, every float
        finite, and the rule of its type (tugdp_ros.rules, knowing the fleet `tugs` if given).
        A message that fails is rejected: counted, warned about (throttled), never passed on.
        `profiles`: a topic's own QoS profile (with event callbacks), else the system's;
        `sampled`: the topics at their own rate and the steps each comes at (StepJoin)."""
        joined = StepJoin(graph.expand(self.row.reads, tugs.n if tugs is not None else 0), done, in_order, sampled)
        self.each(joined.add, tugs, profiles)
        return joined

    def each(self, callback: Callable[[str, int, Any], None], tugs: TugConfig | None = None,
             profiles: dict[str, Any] | None = None, off_grid: Sequence[str] = ()) -> None:
        """Subscribe to every topic the node's row reads, as `join` does (admitted alike), but
        without the step join: `callback(topic, k, msg)` on every admitted message as it comes
        (the plant off the lockstep, which holds the latest of each). `off_grid`: topics
        admitted off the step grid (a driver stamping on its own clock)."""
        for topic in graph.expand(self.row.reads, tugs.n if tugs is not None else 0):
            self._subscribe(topic_class(topic), topic, lambda msg, k, t=topic: callback(t, k, msg),
                            rules.rule(graph.type_of(topic), tugs), admitted=True,
                            profile=(profiles or {}).get(topic), own_finite=graph.type_of(topic) in rules.OWN_FINITE,
                            off_grid=topic in off_grid)

    def latest(self, done: Callable[[int, dict[str, Any]], None], trigger: str, limit_steps: int,
               fresh: Sequence[str] = (), expects: Callable[[str, int], bool] | None = None,
               tugs: TugConfig | None = None) -> LatestJoin:
        """Off the lockstep: subscribe to every topic the row reads, admitted as `join` does,
        with the chain's QoS off the lockstep (tugdp_ros.qos.wall_sub: the latest sample);
        `done(k, {topic: msg})` runs on each message of `trigger`, with the newest of the others
        at or before its step, each at most `limit_steps` old (tugdp_core.join.LatestJoin),
        having waited for those of its own step at most a quarter period of wall time (a
        one-shot timer on the steady clock). Every topic's arrival feeds its watchdog, if it
        has one (`watch`)."""
        topics = graph.expand(self.row.reads, tugs.n if tugs is not None else 0)
        if trigger not in topics:
            raise ValueError(f'{self.NAME}: its trigger {trigger} is not among the topics its row reads')
        wait_s = self.h_ns * 1e-9 / (4.0 * self.rtf)
        joined = LatestJoin(trigger, [t for t in topics if t != trigger], done, limit_steps, wait_s, fresh, expects)

        def waited() -> None:
            waiter.cancel()
            joined.poll(self.wall_time())

        waiter = self.create_timer(wait_s, waited, clock=self._wall)
        waiter.cancel()

        def heard(topic: str, k: int, msg: Any) -> None:
            now = self.wall_time()
            dog = self.watchdogs.get(topic)
            if dog is not None:
                self._diagnose(dog, dog.heard(now))
            joined.add(topic, k, msg, now)
            if joined.pending is not None and waiter.is_canceled():
                waiter.reset()

        # a standard sensor's driver stamps on its own clock: off the grid
        self.each(heard, tugs, {t: (qos.wall_sub(t), None) for t in topics}, off_grid=graph.SENSOR_DRIVER_TOPICS)
        return joined

    def watch(self, topics: Sequence[str], limit_s: float) -> None:
        """Off the lockstep: a watchdog per topic (tugdp_core.wallclock.Watchdog, from its
        second message on), checked on the steady clock once a limit until the node is done (a
        silence is seen before it is two limits long, and a timer costs the chain's processes
        little: rclpy's executor wakes for every timer); a topic going stale or coming back is
        a status on /diagnostics (its age, the limit) and a log line; then `on_watchdog(now)`
        (a node acting on staleness)."""
        for t in topics:
            self.watchdogs[t] = Watchdog(self.topic_name(t), limit_s)
        self.create_timer(limit_s, self._check_watchdogs, clock=self._wall)

    def _check_watchdogs(self) -> None:
        if self.done:
            return
        now = self.wall_time()
        for dog in self.watchdogs.values():
            self._diagnose(dog, dog.check(now))
        self.on_watchdog(now)

    def on_watchdog(self, now: float) -> None:
        """After each check of the watchdogs (`now`: steady clock, s): a subclass acts on a stale input."""

    def _diagnose(self, dog: Watchdog, change: tuple[str, float] | None) -> None:
        if change is None:
            return
        stale, age = change[0] == 'stale', change[1]
        msg = codecs.watchdog_msg(self.admission.last_step() * self.h_ns, self.graph_name, dog.topic, stale, age,
                                  dog.limit_s)
        if stale:
            self.get_logger().warning(f'{dog.topic}: {msg.status[0].message}')
        else:
            self.get_logger().info(f'{dog.topic}: {msg.status[0].message}')
        self.send(self.pubs[graph.DIAGNOSTICS], msg)

    def listen(self, topic: str, callback: Callable[[Any], None]) -> Any:
        """Subscribe to a topic of the row's `listens`: every message as it comes (no stamp rule)."""
        if topic not in self.row.listens:
            raise ValueError(f'{self.NAME}: {topic} is not among the topics its row of the graph listens to')
        return self._subscribe(topic_class(topic), topic, callback, None, admitted=False)

    def record(self, msg_type: Any, topic: str, callback: Callable[[bytes], None]) -> Any:
        """A raw (CDR) subscription of a topic to record, counted, not admitted: the recorder
        keeps garbage too, and judges only what it draws (the scene)."""
        return self._subscribe(msg_type, topic, callback, None, admitted=False, raw=True)

    def _subscribe(self, msg_type: Any, topic: str, callback: Callable[..., None], check: Any, admitted: bool,
                   raw: bool = False, profile: Any = None, own_finite: bool = False, off_grid: bool = False) -> Any:
        """Subscribe with the system's QoS, counting what arrives; admitted: the callback gets
        (msg, k) of what passes admission, else (msg)."""
        holder: list[str] = []  # the fully qualified topic name, once the subscription exists

        def counted(msg: Any) -> None:
            name = holder[0]
            if self._trace is not None:
                self._trace.append((time.monotonic_ns(), 'received', name, -1 if raw else stamp_ns(msg)))
            self.received[name] += 1
            if not admitted:
                callback(msg)
                return
            k = self.admission.admit(name, msg)
            if k is not None:
                callback(msg, k)

        if profile is None:
            sub = self.create_subscription(msg_type, self.topic_name(topic), counted, qos.SUB, raw=raw)
        else:  # (QoS, event callbacks)
            sub = self.create_subscription(msg_type, self.topic_name(topic), counted, profile[0], raw=raw,
                                           event_callbacks=profile[1])
        holder.append(sub.topic_name)
        if admitted:
            self.admission.register(sub.topic_name, check, own_finite, off_grid)
        return sub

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
            self.send(self._ready_pub, control.ready(self.graph_name))
            self.get_logger().debug('ready: every subscription matched')

    # -- exit -----------------------------------------------------------------------------
    def report(self) -> dict[str, Any]:
        out = {'node': self.graph_name, 'published': dict(self.published), 'received': dict(self.received),
               'rejected': dict(self.rejected), 'exit_code': self.exit_code, 'unacked': list(self.unacked),
               'cpu_s': cpu_s(), 'cpu_ready_s': self.cpu_ready_s}
        if self.watchdogs:  # off the lockstep: each watchdog's limit, episodes and longest silence (ms)
            out['watchdogs'] = {d.topic: {'limit_ms': d.limit_s * 1e3, 'fired': d.fired, 'worst_ms': d.worst_s * 1e3}
                                for d in self.watchdogs.values()}
        return out

    def final_exit(self) -> NodeExit:
        """What this node received and rejected, published once at exit (and so recorded),
        stamped with the last step it admitted."""
        return control.node_exit(self.admission.last_step() * self.h_ns, self.graph_name, self.received,
                                 self.rejected)

    def finish(self, executor: Any, exit_sent: bool = False) -> None:
        """Publish the exit counts, wait (at most ACK_S in all) until every subscriber
        has acknowledged everything published, then write the report. Interrupted (SIGINT,
        SIGTERM: the run is being stopped, perhaps because a reader died, which never acks),
        the wait is INTERRUPTED_ACK_S and a missing acknowledgement is only logged."""
        limit = INTERRUPTED_ACK_S if self.interrupted else ACK_S
        end = self.wall_time() + limit
        if not exit_sent:
            self._await_recorder(end)
            self.send(self.exit_pub, self.final_exit())
        for topic, pub in self._pubs.items():
            if self.published[topic] and not pub.wait_for_all_acked(
                    Duration(seconds=max(end - self.wall_time(), 0.01))):
                if self.interrupted:
                    self.get_logger().warning(f'{topic}: not every subscriber acknowledged within {limit:g} s '
                                              '(interrupted)')
                    continue
                self.get_logger().error(f'{topic}: not every subscriber acknowledged within {limit:g} s')
                self.unacked.append(topic)
                self.exit_code = self.exit_code or 1
        if self._trace is not None:
            path = Path(self._trace_dir) / f'{self.graph_name}.trace.json'
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self._trace))
        self.write_report()

    def _await_recorder(self, end: float) -> None:
        """Wait (until wall time `end`) for the recorder's system/exit reader to match this
        node's writer, when the recorder is in the graph. Sent before it matched, the exit
        counts would be acknowledged by nobody and leave with this process (its
        transient-local history goes with it): seen in the hosts layout under load, where
        discovery of this one endpoint came after the run's last step."""
        if graph.RECORDER not in self.get_node_names() or self.graph_name == graph.RECORDER:
            return
        while self.exit_pub.get_subscription_count() == 0 and self.wall_time() < end:
            time.sleep(0.01)
        if self.exit_pub.get_subscription_count() == 0:
            self.get_logger().warning(f'{graph.EXIT}: the recorder\'s reader had not matched by the exit '
                                      'deadline; the exit counts may not be recorded')

    def write_report(self) -> None:
        """The JSON report to `report_file` (if set), whole or not at all (a temporary, renamed)."""
        if self.report_file:
            path = Path(self.report_file)
            tmp = path.with_suffix('.tmp')
            try:
                tmp.write_text(json.dumps(self.report(), indent=2) + '\n')
                tmp.replace(path)
            except OSError as exc:  # a full disk: the launcher sees no report and says so
                tmp.unlink(missing_ok=True)
                self.get_logger().error(f'cannot write the report {path}: {exc.strerror}')

