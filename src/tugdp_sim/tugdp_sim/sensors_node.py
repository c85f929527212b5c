"""sensors: GNSS position and gyro heading from the true output y = eta + eta_w, with noise.

Subscribes to the truth (ship/state): it is the measurement model, the only consumer of
truth in the loop. Publishes sensors/measurement stamped with the state's t_k. The stage
(tugdp_sim.stages.SensorsStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_ros.stage_node import main_of, node_of
from tugdp_sim.stages import SensorsStage

SensorsNode = node_of(SensorsStage, __name__)


def main() -> int:
    return main_of(SensorsStage)
