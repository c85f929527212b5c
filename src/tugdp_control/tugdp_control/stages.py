"""The reference model and the sliding mode controller as stages (tugdp_core.stage). No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from tugdp_control.build import GuidanceConfig, SmcConfig, guidance_of, smc_of
from tugdp_control.guidance import ReferenceModel
from tugdp_core import graph
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_core.values import Clock, ObserverState, Reference, Wrench

# The reference is the same for every seed: the rows computed so far for a configuration,
# shared by every stage of the process with that configuration (a sweep's worker computes
# them once). Read-only: a write would be a bug. The last few configurations are kept.
_ROWS: dict[str, list[Reference]] = {}


class GuidanceStage(Stage[GuidanceConfig]):
    """(eta_d, eta_d_dot, eta_d_ddot)(t_k) of the reference model from A to B at each tick."""

    NAME = 'guidance'
    Config = GuidanceConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.CLOCK: Clock}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.REFERENCE: Reference}

    def __init__(self, config: GuidanceConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.model: ReferenceModel | None = None  # built once rows are needed that no stage has computed
        self.next_k = 0  # the step the model stands at
        name = repr(config)
        if name not in _ROWS and len(_ROWS) >= 4:
            _ROWS.pop(next(iter(_ROWS)))
        self.rows = _ROWS.setdefault(name, [])

    def at(self, k: int) -> Reference:
        """The reference at t_k (a skipped step is stepped through); the floats of stepping it."""
        rows, h = self.rows, self.config.timing.h
        while len(rows) <= k:
            if self.model is None:
                self.model = guidance_of(self.config)
            while self.next_k < len(rows):  # another stage of this configuration went further
                self.model.step(h)
                self.next_k += 1
            out = self.model.output()
            for a in out:
                a.flags.writeable = False
            self.model.step(h)
            self.next_k += 1
            rows.append(Reference(*out))
        return rows[k]

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Reference]:
        return (self.at(tick.k),)


class SmcStage(Stage[SmcConfig]):
    """The demanded body-frame wrench tau_c from the estimate and the reference."""

    NAME = 'smc'
    Config = SmcConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.OBSERVER_STATE: ObserverState, graph.REFERENCE: Reference}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.WRENCH: Wrench}

    def __init__(self, config: SmcConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.smc = smc_of(config)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Wrench]:
        e: ObserverState = inputs[graph.OBSERVER_STATE].value
        r: Reference = inputs[graph.REFERENCE].value
        out = self.smc.control(e.eta_hat, e.nu_hat, r.eta_d, r.eta_d_dot, r.eta_d_ddot, e.b_hat)
        return (Wrench(out.tau_c, out.s),)


