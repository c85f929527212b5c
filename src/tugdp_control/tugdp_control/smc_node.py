"""smc: the sliding mode controller on the observer's estimates.

For step k it waits for observer/state and guidance/reference both stamped t_k, then
publishes the demanded body-frame wrench tau_c on control/wrench (WrenchStamped, force x/y
in N, torque z in N m, frame base_link_frd).
"""
from __future__ import annotations

from typing import Any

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
        self.pub = self.add_publisher(WrenchStamped, topics.WRENCH)
        rt.StepJoin(self, {topics.OBSERVER_STATE: ObserverState, topics.REFERENCE: Reference}, self.run)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        e, r = msgs[topics.OBSERVER_STATE], msgs[topics.REFERENCE]
        out = self.smc.control(np.array(e.eta_hat), np.array(e.nu_hat), np.array(r.eta_d), np.array(r.eta_d_dot),
                               np.array(r.eta_d_ddot), np.array(e.b_hat))
        self.send(self.pub, rt.wrench_msg(topics.stamp_ns(k, self.h_ns), out.tau_c))


def main() -> int:
    return rt.main(SmcNode)
