"""smc: the sliding mode controller on the observer's estimates.

For step k it waits for observer/state and guidance/reference both stamped t_k, then
publishes the demanded body-frame wrench tau_c on control/wrench (WrenchStamped, force x/y
in N, torque z in N m, frame base_link_frd).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from tugdp_control import build
from tugdp_core import graph
from tugdp_ros.convert import wrench_msg
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode

NAME = 'smc'


class SmcNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.smc,)

    def __init__(self) -> None:
        super().__init__()
        self.smc = build.smc(self.values)
        self.pub = self.pubs[graph.WRENCH]
        self.join(self.run)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        e, r = msgs[graph.OBSERVER_STATE], msgs[graph.REFERENCE]
        out = self.smc.control(np.array(e.eta_hat), np.array(e.nu_hat), np.array(r.eta_d), np.array(r.eta_d_dot),
                               np.array(r.eta_d_ddot), np.array(e.b_hat))
        self.send(self.pub, wrench_msg(graph.stamp_ns(k, self.h_ns), out.tau_c))


def main() -> int:
    return run_node(SmcNode)
