"""sensors: GNSS position and gyro heading from the true output y = eta + eta_w, with noise.

Subscribes to the truth (ship/state): it is the measurement model, the only consumer of
truth in the loop. Publishes sensors/measurement stamped with the state's t_k.
"""
from __future__ import annotations

from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_msgs.msg import Measurement, ShipState
from tugdp_sim import build, plant, sensors

NAME = 'sensors'


def measurement_msg(t_ns: int, m: sensors.Measurement) -> Measurement:
    return Measurement(header=rt.header(t_ns, topics.FRAME_MAP), y=m.y, position_valid=bool(m.position_valid),
                       heading_valid=bool(m.heading_valid))


class SensorsNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS_SENSORS)
        self.sensors = build.sensors(self.values, int(self.values['run.seed']))
        self.next_k = 0
        self.pub = self.add_publisher(Measurement, topics.MEASUREMENT)
        self.add_subscription(ShipState, topics.SHIP_STATE, self.on_state)

    def on_state(self, msg: ShipState, k: int) -> None:
        if k != self.next_k:
            self.get_logger().error(f'{topics.SHIP_STATE}: expected step {self.next_k}, got {k}; dropped')
            return
        self.next_k += 1
        eta = msg.eta.copy()
        eta[2] = msg.psi_unwrapped
        y_true = plant.output(eta, msg.eta_w)
        self.send(self.pub, measurement_msg(topics.stamp_ns(k, self.h_ns), self.sensors.sample(k, y_true)))


def main() -> int:
    return rt.main(SensorsNode)
