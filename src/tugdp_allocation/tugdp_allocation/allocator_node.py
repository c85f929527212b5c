"""allocator: the demanded wrench to pushing-only tug forces (OSQP, warm-started).

On control/wrench stamped t_k, with tugs/status of t_k (which tugs push, each one's limit),
it publishes tugs/command (force per tug, N; push angle, rad; contact point, m,
base_link_frd) and then allocation/status (demanded and achieved wrench, saturation, solver
status), both stamped t_k. A failed solve gives the safe output f = 0.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from tugdp_allocation import build
from tugdp_allocation.convert import command_msg, status_msg
from tugdp_core import graph
from tugdp_ros.convert import wrench_of
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode

NAME = 'allocator'


class AllocatorNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.allocator,)

    def __init__(self) -> None:
        super().__init__()
        self.allocator = build.allocator(self.values)
        self.unreachable = build.Reach(self.allocator.tugs)
        self.pub_status = self.pubs[graph.ALLOCATION_STATUS]
        self.pub_command = self.pubs[graph.TUG_COMMAND]
        self.join(self.run, tugs=self.allocator.tugs)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        """Allocate step k with its demand and the tugs' limits of step k."""
        tau = wrench_of(msgs[graph.WRENCH])
        status = msgs[graph.TUG_STATUS]
        available = np.array(status.available, dtype=bool)
        t_ns = graph.stamp_ns(k, self.h_ns)
        a = self.allocator.allocate(tau, np.array(status.f_max, dtype=float))
        # The command first: the plant waits for it; the observer needs the status a step later.
        self.send(self.pub_command, command_msg(t_ns, self.allocator.tugs, a.f, available))
        self.send(self.pub_status, status_msg(t_ns, tau, a, available, self.unreachable(available)))


def main() -> int:
    return run_node(AllocatorNode)
