"""Build every core from scenario values (a Scenario or any key -> value mapping).

The in-process loop and the nodes both build their cores here, from the same values, so
both run bit-identical maths. No rclpy here.
"""
from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from tugdp_allocation.allocator import Allocator
from tugdp_allocation.tugs import TugConfig
from tugdp_control.guidance import ReferenceLimits, ReferenceModel, limits_from_tugs
from tugdp_control.smc import SlidingModeController
from tugdp_observer.passive_observer import ObserverGains, PassiveObserver
from tugdp_sim.plant import Plant
from tugdp_sim.sensors import Sensors, rate_divider

# Index of each noise stream under the run's seed; never reorder (bags would change).
STREAMS = {'bias': 0, 'wave': 1, 'gnss': 2, 'gyro': 3}


class Values(Protocol):
    def __getitem__(self, key: str) -> Any: ...


def rng(seed: int, stream: str) -> np.random.Generator:
    """The generator of one noise stream: independent of the others, fixed by the seed."""
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(STREAMS[stream],)))


def start(sc: Values) -> np.ndarray:
    """Start pose A [x (m), y (m), psi (rad)]."""
    x, y = sc['ship.start_xy_m']
    return np.array([float(x), float(y), math.radians(sc['ship.start_psi_deg'])])


def target(sc: Values) -> np.ndarray:
    """Target pose B [x (m), y (m), psi (rad)]."""
    x, y = sc['ship.target_xy_m']
    return np.array([float(x), float(y), math.radians(sc['ship.target_psi_deg'])])


def tugs(sc: Values) -> TugConfig:
    return TugConfig(contact_x=np.array(sc['tugs.contact_x_m'], dtype=float),
                     contact_y=np.array(sc['tugs.contact_y_m'], dtype=float),
                     push_angle=np.radians(np.array(sc['tugs.push_angle_deg'], dtype=float)),
                     f_max=np.array(sc['tugs.f_max_n'], dtype=float))


def allocator(sc: Values) -> Allocator:
    return Allocator(tugs(sc), W=np.array(sc['allocation.W'], dtype=float), eps=float(sc['allocation.eps']))


def observer(sc: Values) -> PassiveObserver:
    gains = ObserverGains(omega_0=np.array(sc['observer.omega_0'], dtype=float),
                          zeta=np.array(sc['observer.zeta'], dtype=float),
                          zeta_n=np.array(sc['observer.zeta_n'], dtype=float),
                          omega_c=np.array(sc['observer.omega_c'], dtype=float),
                          T=np.array(sc['observer.T_s'], dtype=float),
                          K3=np.array(sc['observer.K3'], dtype=float),
                          K4=np.array(sc['observer.K4'], dtype=float),
                          gamma=float(sc['observer.gamma']))
    return PassiveObserver(M=np.array(sc['ship.M'], dtype=float), D=np.array(sc['ship.D'], dtype=float),
                           gains=gains, substeps=int(sc['run.observer_substeps']))


def reference_limits(sc: Values) -> ReferenceLimits:
    if not sc['guidance.thrust_aware']:
        return ReferenceLimits()
    return limits_from_tugs(tugs(sc), np.array(sc['ship.M'], dtype=float),
                            np.array(sc['ship.D'], dtype=float), float(sc['guidance.speed_share']),
                            float(sc['guidance.accel_share']))


def guidance(sc: Values) -> ReferenceModel:
    ref = ReferenceModel(omega_n=np.array(sc['guidance.omega_n'], dtype=float),
                         zeta=np.array(sc['guidance.zeta'], dtype=float),
                         limits=reference_limits(sc), substeps=int(sc['run.guidance_substeps']))
    ref.reset(start(sc), target(sc))
    return ref


def smc(sc: Values) -> SlidingModeController:
    return SlidingModeController(M=np.array(sc['ship.M'], dtype=float), D=np.array(sc['ship.D'], dtype=float),
                                 Lambda=np.array(sc['smc.Lambda'], dtype=float),
                                 G=np.array(sc['smc.G'], dtype=float), K=np.array(sc['smc.K'], dtype=float),
                                 delta=np.array(sc['smc.delta'], dtype=float),
                                 bias_feedforward=bool(sc['smc.bias_feedforward']))


def plant(sc: Values, seed: int) -> Plant:
    p = Plant(M=np.array(sc['ship.M'], dtype=float), D=np.array(sc['ship.D'], dtype=float),
              T_b=np.array(sc['bias.T_s'], dtype=float), Psi=np.array(sc['bias.Psi'], dtype=float),
              omega_0=np.array(sc['waves.omega_0'], dtype=float), zeta_w=np.array(sc['waves.zeta'], dtype=float),
              sigma_w=np.array(sc['waves.sigma'], dtype=float), substeps=int(sc['run.plant_substeps']),
              rng_bias=rng(seed, 'bias'), rng_wave=rng(seed, 'wave'))
    p.reset(start(sc), np.zeros(3), np.array(sc['bias.b0'], dtype=float))
    return p


def sensors(sc: Values, seed: int) -> Sensors:
    h = float(sc['run.control_period_s'])
    return Sensors(gnss_sigma=float(sc['sensors.gnss_sigma_m']),
                   gyro_sigma=math.radians(sc['sensors.gyro_sigma_deg']),
                   gnss_divider=rate_divider(float(sc['sensors.gnss_rate_hz']), h, 'sensors.gnss_rate_hz'),
                   gyro_divider=rate_divider(float(sc['sensors.gyro_rate_hz']), h, 'sensors.gyro_rate_hz'),
                   rng_gnss=rng(seed, 'gnss'), rng_gyro=rng(seed, 'gyro'))


def steps(sc: Values) -> int:
    """Number of control periods in the run."""
    return int(round(float(sc['run.duration_s']) / float(sc['run.control_period_s'])))
