"""scene: the run for RViz and Foxglove, in their frames (map ENU, base_link FLU) and types.

On the steps k of the scene (scene.rate_hz of sim time: multiples of the divider, and the
last step) it takes ship/state, observer/state, guidance/reference, tugs/status and
tugs/command stamped t_k and publishes, stamped t_k: scene/odometry (truth) and
scene/odometry_estimate (nav_msgs/Odometry), scene/reference (geometry_msgs/PoseStamped)
and scene/markers (visualization_msgs/MarkerArray, tugdp_core.scene). It reads the truth
to draw it, as the recorder records it: nothing in the loop reads what it publishes, and
nothing waits for it (off the lockstep chain).

Its inputs arrive every step as raw CDR: a step without a scene costs reading the stamp;
only a scene step's messages are deserialised and admitted (on the grid, later than the
last, finite, as many tugs as the scenario). With scene.rate_hz 0 it subscribes to none of
them and ends on the plant's run outcome.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message

from tugdp_core import graph, scene
from tugdp_msgs.msg import TugCommand, TugStatus
from tugdp_ros.convert import topic_class
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import PLANT_STATUS, TugdpNode
from tugdp_sim import bag
from tugdp_sim.convert import scene_msgs

NAME = 'scene'


class SceneNode(TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME)
        self.scene = scene.from_values(self.values)
        self.n_tugs = self.scene.tugs.n
        spec = graph.NODES[NAME]
        self.pending: dict[int, dict[str, Any]] = {}
        # Its writers exist even without a scene: the recorder's readers match them, so the graph starts
        self.pubs = {t: self.add_publisher(topic_class(t), t) for t in spec.publishes}
        if self.scene.divider == 0:  # no scene: nothing per step, the end from the plant's outcome
            self.add_subscription(DiagnosticArray, graph.DIAGNOSTICS, self.on_diagnostics, raw=True)
            return
        self.classes = {t: topic_class(t) for t in spec.reads}
        self.names = {t: self.add_subscription(self.classes[t], t, lambda data, t=t: self.on_raw(t, data),
                                               raw=True).topic_name for t in spec.reads}  # fully qualified

    def check_tugs_status(self, msg: TugStatus) -> str | None:
        if len(msg.available) != self.n_tugs or len(msg.force_delivered) != self.n_tugs:
            return f'{len(msg.available)} tugs, {len(msg.force_delivered)} forces: expected {self.n_tugs} tugs'
        return None

    def check_tugs_command(self, msg: TugCommand) -> str | None:
        if len(msg.force) != self.n_tugs:
            return f'{len(msg.force)} forces: expected {self.n_tugs} tugs'
        f, limit = np.asarray(msg.force, dtype=float), self.scene.tugs.f_max  # the tugs' own limits (N)
        if np.any(f < 0.0) or np.any(f > limit * (1 + 1e-9)):
            return f'force {f.tolist()} N outside [0, f_max = {limit.tolist()}]'
        return None

    def on_diagnostics(self, data: bytes) -> None:
        if any(st.name == PLANT_STATUS for st in deserialize_message(data, DiagnosticArray).status):
            self.get_logger().info('no scene (scene.rate_hz 0) and the run is over: finishing')
            self.done = True

    def on_raw(self, topic: str, data: bytes) -> None:
        """A step without a scene is dropped on its stamp; one off the grid goes to admission
        (which rejects and counts it), as does every message of a scene step."""
        try:
            t_ns = bag.cdr_stamp_ns(data)
        except bag.BagError:
            t_ns = -1
        k, off = divmod(t_ns, self.h_ns)
        if t_ns >= 0 and not off and not self.scene.publishes(k):
            return
        msg = deserialize_message(data, self.classes[topic])
        k_admitted = self.admission.admit(self.names[topic], msg)
        if k_admitted is None:
            return
        got = self.pending.setdefault(k_admitted, {})
        got[topic] = msg
        if len(got) == len(self.classes):
            del self.pending[k_admitted]
            self.draw(k_admitted, got)

    def draw(self, k: int, msgs: dict[str, Any]) -> None:
        for topic, msg in scene_msgs(graph.stamp_ns(k, self.h_ns), self.scene, msgs[graph.SHIP_STATE],
                                     msgs[graph.OBSERVER_STATE], msgs[graph.REFERENCE], msgs[graph.TUG_STATUS],
                                     msgs[graph.TUG_COMMAND]):
            self.send(self.pubs[topic], msg)


def main() -> int:
    return run_node(SceneNode)
