"""The plant's dynamics and the sensors as stages (tugdp_core.stage), and the oracle that
feeds the SMC the truth in process. No rclpy."""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tugdp_core import build as core
from tugdp_core import graph, vessel
from tugdp_core.geodesy import (
    COVARIANCE_TYPE_DIAGONAL_KNOWN,
    COVARIANCE_TYPE_UNKNOWN,
    STATUS_FIX,
    STATUS_NO_FIX,
    UNKNOWN_VARIANCE_RAD2,
    datum_of,
    geodetic_of,
    quaternion_of_heading,
)
from tugdp_core.maths import ssa
from tugdp_core.stage import Stage, StageConfig, Stamped, Tick
from tugdp_core.values import GnssFix, ImuHeading, Measurement, ObserverState, ShipState, TugStatus
from tugdp_sim.build import NavSatSensorsConfig, PlantConfig, SensorsConfig, plant_of, sensors_of
from tugdp_sim.fleet_status import FleetStatus
from tugdp_tug.build import TugsConfig, tug_of

ORACLE = 'oracle/state'  # in process only: the true low-frequency state in place of the estimate
NO_FIX_COVARIANCE = np.zeros(9)  # a NavSatFix without a fix: its covariance unknown
NO_FIX_COVARIANCE.setflags(write=False)


class SensorsStage(Stage[SensorsConfig]):
    """GNSS position and gyro heading from the true output y = eta + eta_w, with noise, and
    the covariance of that noise as the scenario states it."""

    NAME = 'sensors'
    Config = SensorsConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: ShipState}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: Measurement}
    SEEDED = True
    SEQUENTIAL = True  # its sensors sample on the step grid, step by step

    def __init__(self, config: SensorsConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.sensors = sensors_of(config, seed)
        # y's covariance (m^2, m^2, rad^2), 3 x 3 row-major: the stated noise, independent per axis
        sigma = np.array([config.gnss_sigma_m, config.gnss_sigma_m, math.radians(config.gyro_sigma_deg)])
        self.covariance = np.diag(sigma ** 2).ravel()
        self.covariance.setflags(write=False)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Measurement]:
        s: ShipState = inputs[graph.SHIP_STATE].value
        m = self.sensors.sample(tick.k, vessel.output(s.eta, s.eta_w))
        return (Measurement(m.y, m.position_valid, m.heading_valid, self.covariance),)


class NavSatSensorsStage(Stage[NavSatSensorsConfig]):
    """The same GNSS and gyro (the same samples of the same noise) publishing what a receiver
    and a gyro compass give, each at its own rate (sensors.output: navsatfix): a NavSatFix of
    the sample's latitude and longitude about the datum (pymap3d), with status NO_FIX and no
    position at a GNSS step without a fix (an outage), and an Imu orientation of the heading."""

    NAME = 'drivers'
    Config = NavSatSensorsConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: ShipState}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.GNSS_FIX: GnssFix, graph.GNSS_IMU: ImuHeading}
    SPARSE = frozenset(OUTPUTS)
    SEEDED = True
    SEQUENTIAL = True

    def __init__(self, config: NavSatSensorsConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.sensors = sensors_of(config, seed)
        self.datum = datum_of(config.datum_lat_deg, config.datum_lon_deg)
        var_p, var_psi = config.gnss_sigma_m ** 2, math.radians(config.gyro_sigma_deg) ** 2
        self.fix_covariance = np.diag([var_p, var_p, var_p]).ravel()  # ENU (m^2): the stated noise, up as well
        # roll and pitch are not measured by a gyro compass: their variance stands for "unknown"
        self.imu_covariance = np.diag([UNKNOWN_VARIANCE_RAD2, UNKNOWN_VARIANCE_RAD2, var_psi]).ravel()

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[GnssFix | None, ImuHeading | None]:
        s: ShipState = inputs[graph.SHIP_STATE].value
        m = self.sensors.sample(tick.k, vessel.output(s.eta, s.eta_w))
        fix = heading = None
        if tick.k % self.sensors.gnss_divider == 0:
            if m.position_valid:
                lat, lon, alt = geodetic_of(self.datum, float(m.y[0]), float(m.y[1]))
                fix = GnssFix(STATUS_FIX, lat, lon, alt, self.fix_covariance, COVARIANCE_TYPE_DIAGONAL_KNOWN)
            else:  # the receiver still publishes: no fix, no position
                fix = GnssFix(STATUS_NO_FIX, math.nan, math.nan, math.nan, NO_FIX_COVARIANCE, COVARIANCE_TYPE_UNKNOWN)
        if m.heading_valid:
            heading = ImuHeading(quaternion_of_heading(float(m.y[2])), self.imu_covariance)
        return (fix, heading)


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


