"""consequence: can the tugs hold the present load intact and after any single tug loss?

On observer/state stamped t_k (the bias estimate b_hat, NED, and heading psi_hat) with
tugs/status of t_k (which tugs push, each one's limit), it publishes dp/consequence stamped
t_k: a DiagnosticArray, OK, WARN (naming the tugs whose loss would lose position) or ERROR
(the fleet as it is cannot hold the load), with the margins (tugdp_allocation.consequence).
Nothing waits for it: it is off the lockstep's chain; the recorder records it. The stage
(tugdp_allocation.stages.ConsequenceStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_allocation.stages import ConsequenceStage
from tugdp_ros.stage_node import main_of, node_of

ConsequenceNode = node_of(ConsequenceStage, __name__)


def main() -> int:
    return main_of(ConsequenceStage)
