"""smc: the sliding mode controller on the observer's estimates.

For step k it waits for observer/state and guidance/reference both stamped t_k, then
publishes the demanded body-frame wrench tau_c on control/wrench (WrenchStamped, force x/y
in N, torque z in N m, frame base_link_frd). The stage (tugdp_control.stages.SmcStage) run
by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_control.stages import SmcStage
from tugdp_ros.stage_node import main_of, node_of

SmcNode = node_of(SmcStage, __name__)


def main() -> int:
    return main_of(SmcStage)
