"""sensors: GNSS position and gyro heading from the true output y = eta + eta_w, with noise.

Subscribes to the truth (ship/state): it is the measurement model, the only consumer of
truth in the loop. Publishes sensors/measurement stamped with the state's t_k.
"""
from __future__ import annotations

from typing import Any

from tugdp_core import graph, vessel
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_sim import build
from tugdp_sim.convert import measurement_msg

NAME = 'sensors'


class SensorsNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.sensors,)

    def __init__(self) -> None:
        super().__init__()
        self.sensors = build.sensors(self.values)
        self.next_k = 0
        self.pub = self.pubs[graph.MEASUREMENT]
        self.join(self.on_state)

    def on_state(self, k: int, msgs: dict[str, Any]) -> None:
        msg = msgs[graph.SHIP_STATE]
        if k != self.next_k:
            self.get_logger().error(f'{graph.SHIP_STATE}: expected step {self.next_k}, got {k}; dropped')
            return
        self.next_k += 1
        eta = msg.eta.copy()
        eta[2] = msg.psi_unwrapped
        y_true = vessel.output(eta, msg.eta_w)
        self.send(self.pub, measurement_msg(graph.stamp_ns(k, self.h_ns), self.sensors.sample(k, y_true)))


def main() -> int:
    return run_node(SensorsNode)
