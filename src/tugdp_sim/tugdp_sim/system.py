"""The system: each node of the graph (tugdp_core.graph.NODES) that runs an algorithm, by
its stage class, in the graph's order. The in-process lockstep (tugdp_sim.scheduler) runs
them in this order each step; the node adapter (tugdp_ros.stage_node) runs any one of them
as a node. The recorder and the lockstep's coordinator are infrastructure, not stages.
With sensors.output: navsatfix the sensors publish standard messages and the navsat
converter makes the measurement of them (stages_of)."""
from __future__ import annotations

from typing import Any

from tugdp_allocation.stages import AllocatorStage, ConsequenceStage
from tugdp_control.stages import GuidanceStage, SmcStage
from tugdp_core import graph
from tugdp_core.spec import Values
from tugdp_core.stage import Stage
from tugdp_observer.stages import NavSatStage, ObserverStage
from tugdp_sim.stages import NavSatSensorsStage, PlantStage, SensorsStage
from tugdp_tug.stages import TugStage

STAGES: dict[str, type[Stage[Any]]] = {
    'plant': PlantStage, 'sensors': SensorsStage, 'observer': ObserverStage, 'guidance': GuidanceStage,
    'smc': SmcStage, 'allocator': AllocatorStage, 'tug': TugStage, 'consequence': ConsequenceStage,
}

# sensors.output -> the system with those sensors
OUTPUTS: dict[str, dict[str, type[Stage[Any]]]] = {
    'measurement': STAGES,
    'navsatfix': {'plant': PlantStage, 'drivers': NavSatSensorsStage, 'navsat': NavSatStage,
                  **{k: v for k, v in STAGES.items() if k not in ('plant', 'sensors')}},
}

# Every row's stage, of either sensors.output
ALL_STAGES: dict[str, type[Stage[Any]]] = {n: s[n] for n in graph.NODES for s in OUTPUTS.values() if n in s}


def stages_of(v: Values) -> dict[str, type[Stage[Any]]]:
    """The system of scenario values `v` (its sensors.output: graph.nodes' rows); ValueError
    naming the key."""
    graph.nodes(v['sensors.output'])  # a sensors.output of the graph's
    return OUTPUTS[v['sensors.output']]
