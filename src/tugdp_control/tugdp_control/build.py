"""Poses A and B, the reference model and the SMC from scenario values (keys of tugdp_common.spec)."""
from __future__ import annotations

import math

import numpy as np

from tugdp_allocation import build as alloc_build
from tugdp_common.spec import Values
from tugdp_control.guidance import ReferenceLimits, ReferenceModel, limits_from_tugs
from tugdp_control.smc import SlidingModeController

KEYS_POSES = ('ship.start_xy_m', 'ship.start_psi_deg', 'ship.target_xy_m', 'ship.target_psi_deg')
KEYS_GUIDANCE = ('run.control_period_s',) + KEYS_POSES + alloc_build.KEYS_TUGS + (
    'ship.M', 'ship.D', 'run.guidance_substeps', 'guidance.omega_n', 'guidance.zeta', 'guidance.thrust_aware',
    'guidance.speed_share', 'guidance.accel_share')
KEYS_SMC = ('run.control_period_s', 'ship.M', 'ship.D', 'smc.Lambda', 'smc.G', 'smc.K', 'smc.delta',
            'smc.bias_feedforward')


def start(v: Values) -> np.ndarray:
    """Start pose A [x (m), y (m), psi (rad)]."""
    x, y = v['ship.start_xy_m']
    return np.array([float(x), float(y), math.radians(v['ship.start_psi_deg'])])


def target(v: Values) -> np.ndarray:
    """Target pose B [x (m), y (m), psi (rad)]."""
    x, y = v['ship.target_xy_m']
    return np.array([float(x), float(y), math.radians(v['ship.target_psi_deg'])])


def reference_limits(v: Values) -> ReferenceLimits:
    if not v['guidance.thrust_aware']:
        return ReferenceLimits()
    return limits_from_tugs(alloc_build.tugs(v), np.array(v['ship.M'], dtype=float),
                            np.array(v['ship.D'], dtype=float), float(v['guidance.speed_share']),
                            float(v['guidance.accel_share']))


def guidance(v: Values) -> ReferenceModel:
    ref = ReferenceModel(omega_n=np.array(v['guidance.omega_n'], dtype=float),
                         zeta=np.array(v['guidance.zeta'], dtype=float),
                         limits=reference_limits(v), substeps=int(v['run.guidance_substeps']))
    ref.reset(start(v), target(v))
    return ref


def smc(v: Values) -> SlidingModeController:
    return SlidingModeController(M=np.array(v['ship.M'], dtype=float), D=np.array(v['ship.D'], dtype=float),
                                 Lambda=np.array(v['smc.Lambda'], dtype=float),
                                 G=np.array(v['smc.G'], dtype=float), K=np.array(v['smc.K'], dtype=float),
                                 delta=np.array(v['smc.delta'], dtype=float),
                                 bias_feedforward=bool(v['smc.bias_feedforward']))
