"""The reference model and the SMC from their typed configurations (tugdp_core.stage), read
from scenario values (keys of tugdp_core.spec)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tugdp_control.guidance import ReferenceLimits, ReferenceModel, limits_from_tugs
from tugdp_control.smc import SlidingModeController
from tugdp_core import build as core
from tugdp_core.maths import Vec
from tugdp_core.spec import Values
from tugdp_core.stage import StageConfig, key


@dataclass(frozen=True)
class GuidanceConfig(StageConfig):
    """The reference model of eq. (29) from A to B, thrust-aware (ours) if asked."""

    timing: core.Timing
    poses: core.Poses
    ship: core.Ship
    fleet: core.Fleet
    omega_n: Vec = key('guidance.omega_n')  # (rad/s)
    zeta: Vec = key('guidance.zeta')  # (-)
    substeps: int = key('run.guidance_substeps')
    thrust_aware: bool = key('guidance.thrust_aware')
    speed_share: float = key('guidance.speed_share')  # of the tugs' steady capacity (-)
    accel_share: float = key('guidance.accel_share')  # of their acceleration capacity (-)


@dataclass(frozen=True)
class SmcConfig(StageConfig):
    """The sliding mode controller of eq. (19)-(27)."""

    ship: core.Ship
    Lambda: Vec = key('smc.Lambda')
    G: Vec = key('smc.G')
    K: Vec = key('smc.K')
    delta: Vec = key('smc.delta')  # boundary layer of sat()
    bias_feedforward: bool = key('smc.bias_feedforward')


def limits_of(c: GuidanceConfig) -> ReferenceLimits:
    """The thrust-aware limits (ours) when `guidance.thrust_aware`, else none."""
    if not c.thrust_aware:
        return ReferenceLimits()
    return limits_from_tugs(c.fleet.tugs(), np.array(c.ship.M, dtype=float), np.array(c.ship.D, dtype=float),
                            c.speed_share, c.accel_share)


def guidance_of(c: GuidanceConfig) -> ReferenceModel:
    ref = ReferenceModel(omega_n=np.array(c.omega_n, dtype=float), zeta=np.array(c.zeta, dtype=float),
                         limits=limits_of(c), substeps=c.substeps)
    ref.reset(c.poses.start(), c.poses.target())
    return ref


def smc_of(c: SmcConfig) -> SlidingModeController:
    return SlidingModeController(M=np.array(c.ship.M, dtype=float), D=np.array(c.ship.D, dtype=float),
                                 Lambda=np.array(c.Lambda, dtype=float), G=np.array(c.G, dtype=float),
                                 K=np.array(c.K, dtype=float), delta=np.array(c.delta, dtype=float),
                                 bias_feedforward=c.bias_feedforward)


def reference_limits(v: Values) -> ReferenceLimits:
    return limits_of(GuidanceConfig.from_values(v))


def guidance(v: Values) -> ReferenceModel:
    return guidance_of(GuidanceConfig.from_values(v))


def smc(v: Values) -> SlidingModeController:
    return smc_of(SmcConfig.from_values(v))

