"""recorder: every topic of the system into a rosbag2 folder (MCAP), nothing lost.

Raw (CDR) subscriptions with reliable keep-all QoS, written as received. Log times are sim
time: the stamp a message opens with (header or /clock; a MarkerArray's first marker's), else
the node's sim clock.

It also draws the scene for RViz and Foxglove (tugdp_core.scene) at scene.rate_hz of sim time:
on a scene step k it deserialises that step's ship/state, observer/state, guidance/reference,
tugs/status and tugs/command, once each has passed the admission every node applies (its own
count, as it records garbage too), and publishes and records scene/odometry,
scene/odometry_estimate, scene/reference and scene/markers stamped t_k. Every other step costs
reading five stamps. Nothing waits for the scene and no node reads it.

It ends by itself once it holds the plant's run outcome (system/outcome) and the exit counts
(system/exit) of every node of `expected_nodes` but the tugs the outcome says are lost (at
most `exit_timeout_s` after the outcome, then naming who is missing, exit 1), or on
SIGINT/SIGTERM; either way it first drains what has arrived, then finalises the bag.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from rclpy.serialization import deserialize_message

from tugdp_core import build as core_build
from tugdp_core import graph, scene
from tugdp_core.join import StepJoin
from tugdp_msgs.msg import NodeExit, RunOutcome
from tugdp_ros import cdr, rules
from tugdp_ros.admission import Admission
from tugdp_ros.convert import message_class, time_msg, topic_class
from tugdp_ros.lifecycle import OUTPUT_FAILED
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_sim import bag
from tugdp_sim.convert import SceneMessages

NAME = 'recorder'


class RecorderNode(TugdpNode):
    NAME = NAME
    CONFIGS = (scene.SceneConfig, core_build.Recording, core_build.Layout)
    TEARDOWN_S = 45.0  # the drain takes up to 30 s (finish), the launcher waits 60 s

    def __init__(self) -> None:
        super().__init__()
        param = self.declare_option
        out = str(param('output', '', 'bag folder to create (required; must not exist or be empty)'))
        spec = self.row
        self.scene = scene.from_values(self.values)
        output = core_build.Layout.from_values(self.values).sensors_output  # the graph's rows of this run
        reads = graph.recorded(self.scene.tugs.n, output)
        names = list(param('topics', list(reads), 'topics to record (the scene topics it draws come beside)'))
        types = list(param('types', [graph.type_of(t) for t in reads], 'message type of each topic'))
        extra = list(param('custom_data', [''], 'key=value pairs for metadata.yaml custom_data'))
        files = list(param('attachments', [''], 'files stored in the MCAP as attachments'))
        self.expected = set(param('expected_nodes', list(graph.start_order(self.scene.tugs.n, output)),
                                  "nodes whose exit counts end the recording once the plant's outcome is in "
                                  '(but the tugs it counts lost at the end)'))
        self.expected.discard(self.graph_name)
        self.exit_timeout_s = float(param('exit_timeout_s', 20.0, "longest wait (s, wall) after the plant's "
                                          'outcome for the exit counts of the expected nodes', 0.1))
        self.run_over_at: float | None = None  # wall time of the plant's outcome
        self.exited: set[str] = set()  # nodes whose exit counts are recorded
        self.output_error = ''  # why the bag could not be written ('' if it could)
        if not out:
            raise ValueError("parameter 'output': the bag folder is required")
        if len(names) != len(types):
            raise ValueError(f'parameters topics and types: {len(names)} topics but {len(types)} types')
        custom = dict(kv.split('=', 1) for kv in extra if kv)
        attach: dict[str, bytes] = {}
        for f in (f for f in files if f):
            try:
                attach[Path(f).name] = Path(f).read_bytes()
            except OSError as exc:
                raise ValueError(f'parameter attachments: cannot read {f}: {exc.strerror}') from None
        self.first_field: dict[str, str] = {}  # topic -> the type of its messages' first field (their stamp)
        records: list[bag.Topic] = []
        for name, type_name in zip(names, types, strict=True):
            try:
                cls = message_class(type_name)
            except ValueError as exc:
                raise ValueError(f'parameter types: {exc}') from None
            sub = self.record(cls, name, self._writer_for(len(records)))
            fq = sub.topic_name
            self.first_field[fq] = bag.first_field(cls)
            records.append(bag.Topic(fq, type_name, bag.qos_profiles(graph.DEPTH)))
        self.topic_names = [r.name for r in records]
        # What ends the recording: the plant's outcome and every node's exit
        self.ends = {self.resolve_topic_name(graph.OUTCOME): RunOutcome, self.resolve_topic_name(graph.EXIT): NodeExit}
        # The scene: its writers (for live viewers) and its topics in the bag, whatever its rate
        self.scene_pubs = {t: self.pubs[t] for t in spec.publishes}
        records += [bag.Topic(p.topic_name, graph.TYPES[t], bag.qos_profiles(graph.DEPTH))
                    for t, p in self.scene_pubs.items()]
        self.scene_inputs = {self.resolve_topic_name(t): t for t in graph.SCENE_FROM} if self.scene.divider else {}
        # What the scene draws passes the admission every reader of those types applies
        self.scene_admission = Admission(self.h_ns, lambda text: self.get_logger().warning(
            f'scene: {text}', throttle_duration_sec=2.0))
        for fq, t in self.scene_inputs.items():
            self.scene_admission.register(fq, rules.rule(graph.TYPES[t], self.scene.tugs))
        self.scene_join = StepJoin(graph.SCENE_FROM, self._draw)
        self.scene_msgs = SceneMessages(self.scene)
        self.create_timer(0.2, self._check_end, clock=self._wall)
        try:
            flush_steps = core_build.Recording.from_values(self.values).flush_steps()
            self.writer = bag.BagWriter(Path(out), records, custom, attach, flush_every_ns=flush_steps * self.h_ns,
                                        clock_topic=self.resolve_topic_name(graph.CLOCK))
        except (bag.BagError, OSError) as exc:
            raise ValueError(f'parameter output: {exc}') from None

    def _writer_for(self, i: int) -> Any:
        def write(data: bytes) -> None:
            topic = self.topic_names[i]
            if self.writer.closed:  # only our own exit counts, already written, or a failed disk
                return
            t = bag.cdr_log_time_ns(data, self.first_field[topic])
            if t is None:
                t = self.get_clock().now().nanoseconds
            if not self._write(topic, data, t):
                return
            if topic in self.ends:
                self._on_end_raw(topic, data)
            elif topic in self.scene_inputs:
                self._scene_input(topic, data)
        return write

    def _write(self, topic: str, data: bytes, t_ns: int) -> bool:
        """Into the bag; a write that fails (a full disk) ends the recording: what is on disk
        stays (every complete chunk), the node exits with OUTPUT_FAILED."""
        if self.writer.closed:
            return False
        try:
            self.writer.write(topic, data, t_ns)
            return True
        except OSError as exc:
            self.writer.abandon()
            self.get_logger().error(f'cannot write the bag {self.writer.path}: {exc.strerror or exc} at sim time '
                                    f'{t_ns * 1e-9:.1f} s; recording stopped, its complete chunks are readable')
            self.output_error = exc.strerror or str(exc)
            self.exit_code = OUTPUT_FAILED
            self.done = True
            return False

    # -- the scene ------------------------------------------------------------------------
    def _scene_input(self, topic: str, data: bytes) -> None:
        """A step without a scene is dropped on its stamp; one off the grid, and every message
        of a scene step, goes to the scene's admission; a complete scene step is drawn."""
        try:
            t_ns = bag.cdr_stamp_ns(data)
        except bag.BagError:
            return
        k, off = divmod(t_ns, self.h_ns)
        if not off and not self.scene.publishes(k):
            return
        name = self.scene_inputs[topic]
        msg = deserialize_message(data, topic_class(name))
        k_admitted = self.scene_admission.admit(topic, msg)
        if k_admitted is not None:
            self.scene_join.add(name, k_admitted, msg)

    def _draw(self, k: int, got: dict[str, Any]) -> None:
        """A complete scene step: drawn, published and recorded."""
        t = graph.stamp_ns(k, self.h_ns)
        for out, scene_msg in self.scene_msgs.update(t, got[graph.SHIP_STATE], got[graph.OBSERVER_STATE],
                                                     got[graph.REFERENCE], got[graph.TUG_STATUS],
                                                     got[graph.TUG_COMMAND]):
            pub, data = self.scene_pubs[out], cdr.serialize(scene_msg)  # serialised once: sent and recorded
            self.send(pub, data)
            self._write(pub.topic_name, data, t)

    def _on_end_raw(self, topic: str, data: bytes) -> None:
        """Note the plant's outcome (its lost tugs send nothing more) and each node's exit."""
        try:
            msg = deserialize_message(data, self.ends[topic])
        except Exception:  # not of its type (garbage from outside the system): recorded, no end
            return
        if isinstance(msg, RunOutcome) and self.run_over_at is None:
            self.run_over_at = self.wall_time()
            self.expected -= set(msg.lost_tugs)
        elif isinstance(msg, NodeExit):
            self.exited.add(msg.node)
        self._check_end()

    def _check_end(self) -> None:
        if self.done or self.run_over_at is None:
            return
        missing = sorted(self.expected - self.exited)
        if not missing:
            self.get_logger().info("the plant's outcome and every node's exit counts are in: finishing")
            self.done = True
        elif self.wall_time() - self.run_over_at > self.exit_timeout_s:
            self.get_logger().error(f'no exit counts from {", ".join(missing)} within {self.exit_timeout_s:g} s '
                                    "of the plant's outcome: finishing without them")
            self.exit_code = 1
            self.done = True

    def finish(self, executor: Any, exit_sent: bool = True) -> None:
        """Drain: spin until nothing has arrived for 0.3 s (at most 30 s), then close the bag;
        at once when the bag could not be written (nothing more would reach it)."""
        idle_since = self.wall_time()
        start = idle_since
        seen = sum(self.received.values())
        while not self.writer.closed and self.wall_time() - idle_since < 0.3 and self.wall_time() - start < 30.0:
            executor.spin_once(timeout_sec=0.05)
            now_seen = sum(self.received.values())
            if now_seen != seen:
                seen, idle_since = now_seen, self.wall_time()
        own = self.final_exit()
        own.header.stamp = time_msg(self.writer.t_max)  # the bag's last sim time
        data = cdr.serialize(own)  # serialised once: sent and recorded as the same bytes
        self.send(self.exit_pub, data)
        if self.exit_pub.topic_name in self.first_field:  # recorded directly: our own subscription would be late
            self._write(self.exit_pub.topic_name, data, self.writer.t_max)
        if not self.writer.closed:
            try:
                self.writer.close()
            except OSError as exc:
                self.get_logger().error(f'cannot finish the bag {self.writer.path}: {exc.strerror or exc}; its '
                                        'complete chunks are readable')
                self.output_error = exc.strerror or str(exc)
                self.exit_code = OUTPUT_FAILED
        super().finish(executor, exit_sent=True)

    def report(self) -> dict[str, Any]:
        return {**super().report(), 'bag': str(self.writer.folder), 'recorded': dict(self.writer.counts),
                'output_error': self.output_error, 'flushes': self.writer.flushes,
                'scene_rejected': dict(self.scene_admission.rejected), 'exits_recorded': sorted(self.exited)}


def main() -> int:
    return run_node(RecorderNode)
