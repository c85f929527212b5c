"""The plant's dynamics and the sensors as stages (tugdp_core.stage), and the oracle that
feeds the SMC the truth in process. No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tugdp_core import build as core
from tugdp_core import graph, vessel
from tugdp_core.maths import ssa
from tugdp_core.stage import Stage, StageConfig, Stamped, Tick
from tugdp_core.values import Measurement, ObserverState, ShipState, TugStatus
from tugdp_sim.build import PlantConfig, SensorsConfig, plant_of, sensors_of
from tugdp_sim.fleet_status import FleetStatus
from tugdp_tug.build import TugsConfig, tug_of

ORACLE = 'oracle/state'  # in process only: the true low-frequency state in place of the estimate


class SensorsStage(Stage[SensorsConfig]):
    """GNSS position and gyro heading from the true output y = eta + eta_w, with noise."""

    NAME = 'sensors'
    Config = SensorsConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: ShipState}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: Measurement}
    SEEDED = True
    SEQUENTIAL = True  # its sensors sample on the step grid, step by step

    def __init__(self, config: SensorsConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.sensors = sensors_of(config, seed)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Measurement]:
        s: ShipState = inputs[graph.SHIP_STATE].value
        return (self.sensors.sample(tick.k, vessel.output(s.eta, s.eta_w)),)


@dataclass(frozen=True)
class PlantStageConfig(StageConfig):
    plant: PlantConfig
    fleet: core.Fleet  # the tug set whose reports it sums
    tugs: TugsConfig  # what each tug offers at t_0, before its first report


class PlantStage(Stage[PlantStageConfig]):
    """The ship plus bias and waves, driven by what the tugs delivered: at step k it
    integrates [t_k-1, t_k] with the mean forces of the reports of step k-1 (B f) and gives
    the truth and the fleet's status of t_k. A counted tug without a report is lost from
    that step; a lost tug that reports again is counted again (tugdp_sim.fleet_status)."""

    NAME = graph.TIME_AUTHORITY
    Config = PlantStageConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.TUG_REPORT: dict}  # {tug i: its Report}, of the tugs that reported
    PREVIOUS = frozenset({graph.TUG_REPORT})
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: ShipState, graph.TUG_STATUS: TugStatus}
    SEEDED = True

    def __init__(self, config: PlantStageConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.plant = plant_of(config.plant, seed)
        self.fleet = FleetStatus(config.fleet.tugs(), [tug_of(config.tugs, i).p for i in range(1, config.tugs.n + 1)])
        self.force = np.zeros(self.fleet.n)  # mean force each tug delivered over [t_k-1, t_k] (N)
        self.tau = np.zeros(3)  # its wrench B f (N, N, N m), body FRD

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ShipState, TugStatus]:
        came = inputs.get(graph.TUG_REPORT)
        if came is not None:
            self.force = self.fleet.update(tick.k - 1, came.value)
            self.tau = self.fleet.tau
            self.plant.step(self.tau, tick.dt_s)
        p, f = self.plant, self.fleet
        return (ShipState(p.eta, p.nu, p.b, p.xi, p.eta_w),
                TugStatus(f.available.copy(), f.f_max.copy(), self.force, self.tau, f.state.copy(), f.received.copy(),
                          f.lost.copy()))


class OracleStage(Stage[StageConfig]):
    """The SMC's floor: the true low-frequency pose (heading wrapped, as estimates are),
    velocity and bias in place of the observer's estimate."""

    NAME = 'oracle'
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: ShipState}
    OUTPUTS: ClassVar[Mapping[str, type]] = {ORACLE: ObserverState}

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ObserverState]:
        s: ShipState = inputs[graph.SHIP_STATE].value
        eta = s.eta.copy()
        eta[2] = ssa(float(eta[2]))
        return (ObserverState(eta, s.nu, s.b, s.xi, np.zeros(3), False, False, 0, 0.0),)


