"""smc: the sliding mode controller on the observer's estimates.

For step k it waits for observer/state and guidance/reference both stamped t_k, then
publishes the demanded body-frame wrench tau_c on control/wrench (WrenchStamped, force x/y
in N, torque z in N m, frame base_link_frd).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped

from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_control import build
from tugdp_msgs.msg import ObserverState, Reference

NAME = 'smc'


class SmcNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS_SMC)
        self.smc = build.smc(self.values)
        self.estimates: dict[int, ObserverState] = {}
        self.references: dict[int, Reference] = {}
        self.pub = self.add_publisher(WrenchStamped, topics.WRENCH)
        self.add_subscription(ObserverState, topics.OBSERVER_STATE, self.on_estimate)
        self.add_subscription(Reference, topics.REFERENCE, self.on_reference)

    def on_estimate(self, msg: ObserverState, k: int) -> None:
        self.estimates[k] = msg
        self.run(k)

    def on_reference(self, msg: Reference, k: int) -> None:
        self.references[k] = msg
        self.run(k)

    def run(self, k: int) -> None:
        if k not in self.estimates or k not in self.references:
            return
        e, r = self.estimates.pop(k), self.references.pop(k)
        out = self.smc.control(np.array(e.eta_hat), np.array(e.nu_hat), np.array(r.eta_d), np.array(r.eta_d_dot),
                               np.array(r.eta_d_ddot), np.array(e.b_hat))
        self.send(self.pub, rt.wrench_msg(topics.stamp_ns(k, self.h_ns), out.tau_c))


def main() -> int:
    return rt.main(SmcNode)
