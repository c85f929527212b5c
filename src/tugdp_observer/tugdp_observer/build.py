"""The observer (the passive one, or the Kalman filter: observer.kind) from its typed
configuration (tugdp_core.stage), read from scenario values (keys of tugdp_core.spec)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core import build as core
from tugdp_core.geodesy import datum_of
from tugdp_core.maths import Vec
from tugdp_core.spec import Values
from tugdp_core.stage import StageConfig, key
from tugdp_observer.kalman import KalmanNoise, KalmanObserver
from tugdp_observer.navsat import SensorInput
from tugdp_observer.passive_observer import ObserverGains, PassiveObserver
from tugdp_observer.wave_frequency import WaveFrequencyEstimator


@dataclass(frozen=True)
class ObserverConfig(StageConfig):
    """The observer: Fossen & Strand's passive one (eq. 10: its wave model, gains and GNSS
    gate) or the Kalman filter (the same wave and bias models; its noise from what the
    scenario states of the plant's disturbances and of the sensors)."""

    ship: core.Ship
    omega_0: Vec = key('observer.omega_0')  # wave model peak frequency (rad/s)
    zeta: Vec = key('observer.zeta')  # wave model damping (-)
    zeta_n: Vec = key('observer.zeta_n')  # notch damping (-)
    omega_c: Vec = key('observer.omega_c')  # cut-off (rad/s)
    T_s: Vec = key('observer.T_s')  # bias time constants (s)
    K3: Vec = key('observer.K3')
    K4: Vec = key('observer.K4')
    gamma: float = key('observer.gamma')
    substeps: int = key('run.observer_substeps')
    gate_m: float = key('observer.gate_m')  # innovation gate (m)
    gate_reacquire: int = key('observer.gate_reacquire')
    kind: str = key('observer.kind')  # passive | kalman
    q_scale: float = key('observer.q_scale')  # kalman
    r_scale: float = key('observer.r_scale')  # kalman
    q_bias_scale: float = key('observer.q_bias_scale')  # kalman
    gate_confidence: float = key('observer.gate_confidence')  # kalman (-)
    sigma_w: Vec = key('waves.sigma')  # kalman: the stated wave intensity (m/s, m/s, rad/s)
    Psi: Vec = key('bias.Psi')  # kalman: the stated bias intensity (N/sqrt(s), N/sqrt(s), N m/sqrt(s))
    gnss_sigma_m: float = key('sensors.gnss_sigma_m')  # kalman (m)
    gyro_sigma_deg: float = key('sensors.gyro_sigma_deg')  # kalman (deg)
    adapt_omega: bool = key('observer.adapt_omega')  # estimate the wave peak frequency
    adapt_rate_per_s: float = key('observer.adapt_rate_per_s')  # (1/s)
    adapt_filter_ratio: float = key('observer.adapt_filter_ratio')  # (-)
    adapt_highpass_ratio: float = key('observer.adapt_highpass_ratio')  # (-)
    adapt_power_s: float = key('observer.adapt_power_s')  # (s)
    adapt_omega_bounds: Vec = key('observer.adapt_omega_bounds')  # (rad/s)
    M_scale: float = key('observer.M_scale')  # the model's M = ship.M M_scale (-)
    D_scale: float = key('observer.D_scale')  # the model's D = ship.D D_scale (-)


def estimator_of(c: ObserverConfig) -> WaveFrequencyEstimator | None:
    """The wave peak frequency estimate, or None when observer.adapt_omega is off."""
    if not c.adapt_omega:
        return None
    lo, hi = (float(b) for b in c.adapt_omega_bounds)
    return WaveFrequencyEstimator(np.array(c.omega_0, dtype=float), c.adapt_rate_per_s, c.adapt_filter_ratio,
                                  c.adapt_highpass_ratio, c.adapt_power_s, (lo, hi), gate_m=c.gate_m)


def observer_of(c: ObserverConfig) -> PassiveObserver | KalmanObserver:
    M = np.array(c.ship.M, dtype=float) * c.M_scale  # x 1.0 is exact: the ship's own, to the bit
    D = np.array(c.ship.D, dtype=float) * c.D_scale
    if c.kind == 'kalman':
        noise = KalmanNoise(np.array(c.sigma_w, dtype=float), np.array(c.Psi, dtype=float), c.gnss_sigma_m,
                            math.radians(c.gyro_sigma_deg), c.q_scale, c.r_scale, c.q_bias_scale)
        return KalmanObserver(M=M, D=D, omega_0=np.array(c.omega_0, dtype=float), zeta=np.array(c.zeta, dtype=float),
                              T=np.array(c.T_s, dtype=float), noise=noise, gate_confidence=c.gate_confidence,
                              gate_reacquire=c.gate_reacquire, adapt=estimator_of(c))
    if c.kind != 'passive':
        raise ValueError(f'observer.kind = {c.kind!r}: not passive or kalman')
    gains = ObserverGains(omega_0=np.array(c.omega_0, dtype=float), zeta=np.array(c.zeta, dtype=float),
                          zeta_n=np.array(c.zeta_n, dtype=float), omega_c=np.array(c.omega_c, dtype=float),
                          T=np.array(c.T_s, dtype=float), K3=np.array(c.K3, dtype=float),
                          K4=np.array(c.K4, dtype=float), gamma=c.gamma)
    return PassiveObserver(M=M, D=D, gains=gains, substeps=c.substeps, gate_m=c.gate_m,
                           gate_reacquire=c.gate_reacquire, adapt=estimator_of(c))


def observer(v: Values) -> PassiveObserver | KalmanObserver:
    return observer_of(ObserverConfig.from_values(v))


@dataclass(frozen=True)
class NavSatConfig(StageConfig):
    """The navsat converter: the datum of map_ned, the noise that stands in where a driver
    states none, and (in the lockstep) the steps each sensor publishes at."""

    h: float = key('run.control_period_s')  # (s)
    datum_lat_deg: float = key('sensors.datum_lat_deg')
    datum_lon_deg: float = key('sensors.datum_lon_deg')
    gnss_sigma_m: float = key('sensors.gnss_sigma_m')  # (m)
    gyro_sigma_deg: float = key('sensors.gyro_sigma_deg')  # (deg)
    gnss_rate_hz: float = key('sensors.gnss_rate_hz')
    gyro_rate_hz: float = key('sensors.gyro_rate_hz')


def sensor_input_of(c: NavSatConfig) -> SensorInput:
    """The converter's core at the scenario's datum (ValueError naming the keys of a bad one)."""
    return SensorInput(datum_of(c.datum_lat_deg, c.datum_lon_deg), c.gnss_sigma_m, math.radians(c.gyro_sigma_deg))
