"""The system: each node of the graph (tugdp_core.graph.NODES) that runs an algorithm, by
its stage class, in the graph's order. The in-process lockstep (tugdp_sim.scheduler) runs
them in this order each step; the node adapter (tugdp_ros.stage_node) runs any one of them
as a node. The recorder and the lockstep's coordinator are infrastructure, not stages."""
from __future__ import annotations

from typing import Any

from tugdp_allocation.stages import AllocatorStage, ConsequenceStage
from tugdp_control.stages import GuidanceStage, SmcStage
from tugdp_core.stage import Stage
from tugdp_observer.stages import ObserverStage
from tugdp_sim.stages import PlantStage, SensorsStage
from tugdp_tug.stages import TugStage

STAGES: dict[str, type[Stage[Any]]] = {
    'plant': PlantStage, 'sensors': SensorsStage, 'observer': ObserverStage, 'guidance': GuidanceStage,
    'smc': SmcStage, 'allocator': AllocatorStage, 'tug': TugStage, 'consequence': ConsequenceStage,
}
