"""guidance: the reference model of eq. (29) from A to B, one output per /clock tick.

At /clock = t_k it publishes guidance/reference (eta_d, eta_d_dot, eta_d_ddot)(t_k) and
steps the model to t_k+1.
"""
from __future__ import annotations

from typing import Any

from tugdp_control import build
from tugdp_control.convert import reference_msg
from tugdp_core import graph
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode

NAME = 'guidance'


class GuidanceNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.guidance,)

    def __init__(self) -> None:
        super().__init__()
        self.h = float(self.values['run.control_period_s'])
        self.model = build.guidance(self.values)
        self.next_k = 0
        self.pub = self.pubs[graph.REFERENCE]
        self.join(self.on_clock)

    def on_clock(self, k: int, _msgs: dict[str, Any]) -> None:
        while self.next_k <= k:  # a skipped tick is stepped through, not published
            out = self.model.output()
            self.model.step(self.h)
            if self.next_k == k:
                self.send(self.pub, reference_msg(graph.stamp_ns(k, self.h_ns), *out))
            self.next_k += 1


def main() -> int:
    return run_node(GuidanceNode)
