"""One tug on its radio link as a stage (tugdp_core.stage). No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from tugdp_core import graph
from tugdp_core.stage import Stage, StageConfig, Stamped, Tick
from tugdp_core.values import TugCommand, TugReport
from tugdp_tug.build import LinksConfig, TugsConfig, link_of, tug_of


@dataclass(frozen=True)
class TugStageConfig(StageConfig):
    tugs: TugsConfig
    links: LinksConfig


class TugStage(Stage[TugStageConfig]):
    """Tug i: its slot of tugs/command through its radio link (latency, loss), then its
    dynamics and loss policy (tugdp_tug.tug); its report of step k is what it delivered
    over [t_k, t_k+1]. It reports steps 0 .. N-1 (the command of step N would act past the
    run's end). A tug that joins (or rejoins) is a new stage: PUSHING a held 0 N, its link
    where the run's seed puts it."""

    NAME = graph.TUG
    Config = TugStageConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.TUG_COMMAND: TugCommand}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.TUG_REPORT: TugReport}
    SEEDED = True
    STOPS_BEFORE_LAST = True

    def __init__(self, config: TugStageConfig, seed: int = 0, tug: int = 1) -> None:
        super().__init__(config, seed)
        if not 1 <= tug <= config.tugs.n:
            raise ValueError(f'tug {tug} is not a tug of the fleet (1..{config.tugs.n})')
        self.i = tug
        self.tug = tug_of(config.tugs, tug)
        self.link = link_of(config.links, tug, seed)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[TugReport]:
        command = inputs.get(graph.TUG_COMMAND)
        if command is not None:  # none came (a gap in the DP computer's steps): a missing command
            self.link.send(tick.k, float(command.value.f[self.i - 1]))
        return (self.tug.step(tick.k, self.link.receive(tick.k)),)
