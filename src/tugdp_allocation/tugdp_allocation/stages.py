"""The allocator and the consequence check as stages (tugdp_core.stage). No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from tugdp_allocation.build import AllocatorConfig, ConsequenceConfig, Reach, allocator_of, consequence_of
from tugdp_core import graph
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_core.values import AllocationStatus, ConsequenceResult, ObserverState, TugCommand, TugStatus, Wrench


class AllocatorStage(Stage[AllocatorConfig]):
    """The demanded wrench of step k to pushing-only tug forces within the limits the tugs
    reported for step k (tugs/status); a failed solve gives the safe output f = 0."""

    NAME = 'allocator'
    Config = AllocatorConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.WRENCH: Wrench, graph.TUG_STATUS: TugStatus}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.TUG_COMMAND: TugCommand, graph.ALLOCATION_STATUS: AllocationStatus}

    def __init__(self, config: AllocatorConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.allocator = allocator_of(config)
        self.reach = Reach(self.allocator.tugs)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[TugCommand, AllocationStatus]:
        tau = inputs[graph.WRENCH].value.tau_c
        status: TugStatus = inputs[graph.TUG_STATUS].value
        a = self.allocator.allocate(tau, status.f_max)
        tugs = self.allocator.tugs
        return (TugCommand(a.f, status.available, tugs.push_angle, tugs.contact_x, tugs.contact_y),
                AllocationStatus(tau, a.tau_achieved, a.residual, a.f, a.status, a.status_text, a.iterations,
                                 a.saturated_low, a.saturated_high, status.available, self.reach(status.available)))


class ConsequenceStage(Stage[ConsequenceConfig]):
    """Can the tugs hold the present load (the bias estimate) intact and after any single
    tug loss? Off the chain: it feeds nothing back."""

    NAME = 'consequence'
    Config = ConsequenceConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.OBSERVER_STATE: ObserverState, graph.TUG_STATUS: TugStatus}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.CONSEQUENCE: ConsequenceResult}

    def __init__(self, config: ConsequenceConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.check = consequence_of(config)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ConsequenceResult]:
        e: ObserverState = inputs[graph.OBSERVER_STATE].value
        status: TugStatus = inputs[graph.TUG_STATUS].value
        return (self.check.check(e.b_hat, float(e.eta_hat[2]), status.available, status.f_max),)
