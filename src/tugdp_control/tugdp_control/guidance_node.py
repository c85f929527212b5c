"""guidance: the reference model of eq. (29) from A to B, one output per /clock tick.

At /clock = t_k it publishes guidance/reference (eta_d, eta_d_dot, eta_d_ddot)(t_k) and
steps the model to t_k+1.
"""
from __future__ import annotations

import numpy as np
from rosgraph_msgs.msg import Clock

from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_control import build
from tugdp_msgs.msg import Reference

NAME = 'guidance'


def reference_msg(t_ns: int, eta_d: np.ndarray, eta_d_dot: np.ndarray, eta_d_ddot: np.ndarray) -> Reference:
    return Reference(header=rt.header(t_ns, topics.FRAME_MAP), eta_d=eta_d, eta_d_dot=eta_d_dot,
                     eta_d_ddot=eta_d_ddot)


class GuidanceNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS_GUIDANCE)
        self.h = float(self.values['run.control_period_s'])
        self.model = build.guidance(self.values)
        self.next_k = 0
        self.pub = self.add_publisher(Reference, topics.REFERENCE)
        self.add_subscription(Clock, topics.CLOCK, self.on_clock)

    def on_clock(self, msg: Clock, k: int) -> None:
        while self.next_k <= k:  # a skipped tick is stepped through, not published
            out = self.model.output()
            self.model.step(self.h)
            if self.next_k == k:
                self.send(self.pub, reference_msg(topics.stamp_ns(k, self.h_ns), *out))
            self.next_k += 1


def main() -> int:
    return rt.main(GuidanceNode)
