"""allocator: the demanded wrench to four pushing-only tug forces (OSQP, warm-started).

On control/wrench stamped t_k it publishes tugs/command (force per tug, N; push angle, rad;
contact point, m, base_link_frd) and then allocation/status (demanded and achieved wrench,
saturation, solver status), both stamped t_k. A failed solve gives the safe output f = 0.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped

from tugdp_allocation import build
from tugdp_allocation.allocator import Allocation
from tugdp_allocation.tugs import TugConfig
from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_msgs.msg import AllocationStatus, TugCommand, TugStatus

NAME = 'allocator'


def status_msg(t_ns: int, tau: np.ndarray, a: Allocation, available: np.ndarray,
               unreachable: np.ndarray) -> AllocationStatus:
    return AllocationStatus(header=rt.header(t_ns, topics.FRAME_BODY), tau_demanded=tau, tau_achieved=a.tau_achieved,
                            residual=a.residual, force=a.f, saturated_low=a.saturated_low.tolist(),
                            saturated_high=a.saturated_high.tolist(), status=int(a.status),
                            status_text=a.status_text, iterations=int(a.iterations),
                            available=available.tolist(), unreachable=unreachable.tolist())


def command_msg(t_ns: int, tugs: TugConfig, f: np.ndarray, available: np.ndarray) -> TugCommand:
    return TugCommand(header=rt.header(t_ns, topics.FRAME_BODY), force=f, push_angle=tugs.push_angle,
                      contact_x=tugs.contact_x, contact_y=tugs.contact_y, available=available.tolist())


class AllocatorNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS)
        self.allocator = build.allocator(self.values)
        self.unreachable = build.Reach(self.allocator.tugs)
        self.pub_status = self.add_publisher(AllocationStatus, topics.ALLOCATION_STATUS)
        self.pub_command = self.add_publisher(TugCommand, topics.TUG_COMMAND)
        rt.StepJoin(self, {topics.WRENCH: WrenchStamped, topics.TUG_STATUS: TugStatus}, self.run)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        """Allocate step k with its demand and the tugs' availability."""
        tau = rt.wrench_of(msgs[topics.WRENCH])
        available = np.array(msgs[topics.TUG_STATUS].available, dtype=bool)
        t_ns = topics.stamp_ns(k, self.h_ns)
        a = self.allocator.allocate(tau, available)
        # The command first: the plant waits for it; the observer needs the status a step later.
        self.send(self.pub_command, command_msg(t_ns, self.allocator.tugs, a.f, available))
        self.send(self.pub_status, status_msg(t_ns, tau, a, available, self.unreachable(available)))


def main() -> int:
    return rt.main(AllocatorNode)
