"""The observer as a stage (tugdp_core.stage): the passive one or the Kalman filter; and the
converter of standard sensor messages into its measurement. No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from tugdp_core import build as core
from tugdp_core import graph
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_core.values import NO_COVARIANCE, Clock, GnssFix, ImuHeading, Measurement, ObserverState, TugStatus
from tugdp_observer.build import NavSatConfig, ObserverConfig, observer_of, sensor_input_of
from tugdp_observer.kalman import KalmanObserver


class ObserverStage(Stage[ObserverConfig]):
    """The estimate at t_k: at its first run it starts at the measurement; after, it
    integrates the time since it last ran with the measurement held and the wrench the tugs
    delivered over that time (tugs/status: what they did, not what was asked of them). It
    never sees the truth."""

    NAME = 'observer'
    Config = ObserverConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: Measurement, graph.TUG_STATUS: TugStatus}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.OBSERVER_STATE: ObserverState}
    SEQUENTIAL = True
    PREDICTS = True  # off the lockstep, through a stale measurement: as through a GNSS and gyro outage

    def __init__(self, config: ObserverConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.observer = observer_of(config)
        self.started = False
        self.y: Any = None  # the last measurement's y (predicting without one, it is not used)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ObserverState]:
        got = inputs.get(graph.MEASUREMENT)
        if got is None and not self.started:
            raise ValueError('observer: its first step needs a measurement (it starts at it)')
        m: Measurement | None = None if got is None else got.value
        y, position, heading = (self.y, False, False) if m is None else (m.y, m.position_valid, m.heading_valid)
        self.y = y
        obs = self.observer
        used = self.started and (position or heading)
        if not self.started:
            obs.reset(y)
            self.started = True
        else:  # the wrench the tugs delivered over the period (N, N, N m), body FRD
            obs.step(y, position, heading, inputs[graph.TUG_STATUS].value.tau_delivered, tick.dt_s)
        e = obs.estimate()
        cov = obs.covariance() if isinstance(obs, KalmanObserver) else NO_COVARIANCE
        omega = obs.omega_hat  # the wave peak frequency its wave model holds: estimated or as told
        return (ObserverState(e.eta_hat, e.nu_hat, e.b_hat, e.xi_hat, obs.innovation, bool(used),
                              obs.position_rejected, obs.rejected, obs.since_fix_s, cov, omega.copy()),)


class NavSatStage(Stage[NavSatConfig]):
    """sensor_msgs/NavSatFix and Imu into the observer's measurement (tugdp_observer.navsat):
    each step the latest position and heading in map_ned with their covariance, fresh where a
    sample came since the step before, held where none did. A fix without a position (status
    NO_FIX, or not a number) gives none; its counts (`no_fix`, `bad_heading`) are the core's.
    In the lockstep it runs every step (on /clock) and takes a sensor's message at the steps
    that sensor publishes at (its rate, a divisor of the control rate). Off the lockstep it
    runs on each heading sample (a converter keeps the gyro's rate) with the newest fix, used
    once."""

    NAME = 'navsat'
    Config = NavSatConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.CLOCK: Clock, graph.GNSS_FIX: GnssFix, graph.GNSS_IMU: ImuHeading}
    SAMPLED = frozenset({graph.GNSS_FIX, graph.GNSS_IMU})
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: Measurement}
    SEQUENTIAL = True  # it holds the last sample: steps in order
    TRIGGER = graph.GNSS_IMU

    def __init__(self, config: NavSatConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.input = sensor_input_of(config)
        self.dividers = {graph.GNSS_FIX: core.rate_divider(config.gnss_rate_hz, config.h, 'sensors.gnss_rate_hz'),
                         graph.GNSS_IMU: core.rate_divider(config.gyro_rate_hz, config.h, 'sensors.gyro_rate_hz')}

    def samples(self, topic: str, k: int) -> bool:
        return k % self.dividers[topic] == 0

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Measurement]:
        fix, heading = inputs.get(graph.GNSS_FIX), inputs.get(graph.GNSS_IMU)
        if fix is not None:
            f: GnssFix = fix.value
            self.input.fix(f.status, f.latitude_deg, f.longitude_deg, f.altitude_m, f.covariance_enu,
                           f.covariance_type)
        if heading is not None:
            self.input.heading(heading.value.orientation_xyzw, heading.value.orientation_covariance)
        y, position, psi, cov = self.input.take()
        return (Measurement(y, position, psi, cov.ravel()),)
