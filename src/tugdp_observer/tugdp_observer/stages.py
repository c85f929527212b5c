"""The observer as a stage (tugdp_core.stage): the passive one or the Kalman filter. No rclpy."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from tugdp_core import graph
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_core.values import NO_COVARIANCE, Measurement, ObserverState, TugStatus
from tugdp_observer.build import ObserverConfig, observer_of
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

    def __init__(self, config: ObserverConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.observer = observer_of(config)
        self.started = False

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ObserverState]:
        m: Measurement = inputs[graph.MEASUREMENT].value
        obs = self.observer
        used = self.started and (m.position_valid or m.heading_valid)
        if not self.started:
            obs.reset(m.y)
            self.started = True
        else:  # the wrench the tugs delivered over the period (N, N, N m), body FRD
            obs.step(m.y, m.position_valid, m.heading_valid, inputs[graph.TUG_STATUS].value.tau_delivered, tick.dt_s)
        e = obs.estimate()
        cov = obs.covariance() if isinstance(obs, KalmanObserver) else NO_COVARIANCE
        omega = obs.omega_hat  # the wave peak frequency its wave model holds: estimated or as told
        return (ObserverState(e.eta_hat, e.nu_hat, e.b_hat, e.xi_hat, obs.innovation, bool(used),
                              obs.position_rejected, obs.rejected, obs.since_fix_s, cov, omega.copy()),)
