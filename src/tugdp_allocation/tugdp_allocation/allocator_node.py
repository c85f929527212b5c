"""allocator: the demanded wrench to four pushing-only tug forces (OSQP, warm-started).

On control/wrench stamped t_k it publishes allocation/status (demanded and achieved wrench,
saturation, solver status) and then tugs/command (force per tug, N; push angle, rad; contact
point, m, base_link_frd), both stamped t_k. A failed solve gives the safe output f = 0.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped

from tugdp_allocation import build
from tugdp_allocation.allocator import Allocation
from tugdp_allocation.tugs import TugConfig
from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_msgs.msg import AllocationStatus, TugCommand

NAME = 'allocator'


def status_msg(t_ns: int, tau: np.ndarray, a: Allocation) -> AllocationStatus:
    return AllocationStatus(header=rt.header(t_ns, topics.FRAME_BODY), tau_demanded=tau, tau_achieved=a.tau_achieved,
                            residual=a.residual, force=a.f, saturated_low=a.saturated_low.tolist(),
                            saturated_high=a.saturated_high.tolist(), status=int(a.status),
                            status_text=a.status_text, iterations=int(a.iterations))


def command_msg(t_ns: int, tugs: TugConfig, f: np.ndarray, available: np.ndarray) -> TugCommand:
    return TugCommand(header=rt.header(t_ns, topics.FRAME_BODY), force=f, push_angle=tugs.push_angle,
                      contact_x=tugs.contact_x, contact_y=tugs.contact_y, available=available.tolist())


class AllocatorNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS)
        self.h_ns = topics.period_ns(float(self.values['run.control_period_s']))
        self.allocator = build.allocator(self.values)
        self.available = np.ones(self.allocator.tugs.n, dtype=bool)
        self.pub_status = self.add_publisher(AllocationStatus, topics.ALLOCATION_STATUS)
        self.pub_command = self.add_publisher(TugCommand, topics.TUG_COMMAND)
        self.add_subscription(WrenchStamped, topics.WRENCH, self.on_wrench)

    def on_wrench(self, msg: WrenchStamped) -> None:
        t_ns = topics.stamp_ns(rt.step_of(msg.header, self.h_ns), self.h_ns)
        tau = rt.wrench_of(msg)
        a = self.allocator.allocate(tau, self.available)
        self.send(self.pub_status, status_msg(t_ns, tau, a))
        self.send(self.pub_command, command_msg(t_ns, self.allocator.tugs, a.f, self.available))


def main() -> int:
    return rt.main(AllocatorNode)
