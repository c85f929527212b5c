"""guidance: the reference model of eq. (29) from A to B, one output per /clock tick.

At /clock = t_k it publishes guidance/reference (eta_d, eta_d_dot, eta_d_ddot)(t_k). The
stage (tugdp_control.stages.GuidanceStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_control.stages import GuidanceStage
from tugdp_ros.stage_node import main_of, node_of

GuidanceNode = node_of(GuidanceStage, __name__)


def main() -> int:
    return main_of(GuidanceStage)
