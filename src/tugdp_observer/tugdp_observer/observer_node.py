"""observer: Fossen & Strand's passive observer on the GNSS/gyro measurements.

Step k uses the measurement y_k and the wrench the tugs delivered over [t_k-1, t_k]
(tugs/status tau_delivered stamped t_k: what the tugs did, not what was asked of them),
whichever arrives last; it publishes observer/state stamped t_k. It never sees the truth.
The stage (tugdp_observer.stages.ObserverStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_observer.stages import ObserverStage
from tugdp_ros.stage_node import main_of, node_of

ObserverNode = node_of(ObserverStage, __name__)


def main() -> int:
    return main_of(ObserverStage)
