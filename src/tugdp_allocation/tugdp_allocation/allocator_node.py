"""allocator: the demanded wrench to pushing-only tug forces (OSQP, warm-started).

On control/wrench stamped t_k, with tugs/status of t_k (which tugs push, each one's limit),
it publishes tugs/command (force per tug, N; push angle, rad; contact point, m,
base_link_frd) and then allocation/status (demanded and achieved wrench, saturation, solver
status), both stamped t_k: the command first, the plant waits for it. A failed solve gives
the safe output f = 0. The stage (tugdp_allocation.stages.AllocatorStage) run by the node
adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_allocation.stages import AllocatorStage
from tugdp_ros.stage_node import main_of, node_of

AllocatorNode = node_of(AllocatorStage, __name__)


def main() -> int:
    return main_of(AllocatorStage)
