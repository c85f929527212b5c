"""The plant and the sensors from their typed configurations (tugdp_core.stage), read from
scenario values (a Scenario or any key -> value mapping). The in-process loop and the nodes
build from the same values with the same functions, so both run bit-identical maths.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core import build as core
from tugdp_core.maths import Vec
from tugdp_core.stage import StageConfig, key
from tugdp_sim.plant import Plant
from tugdp_sim.sensors import Sensors
from tugdp_sim.waves import JonswapMotion

# Index of each noise stream under the run's seed; never reorder (bags would change).
STREAMS = {'bias': 0, 'wave': 1, 'gnss': 2, 'gyro': 3, 'outlier': 4}


def rng(seed: int, stream: str) -> np.random.Generator:
    """The generator of one noise stream: independent of the others, fixed by the seed."""
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(STREAMS[stream],)))


@dataclass(frozen=True)
class PlantConfig(StageConfig):
    """The ship, its bias and its waves (eq. 1-9), started at A at rest."""

    ship: core.Ship
    poses: core.Poses
    T_b: Vec = key('bias.T_s')  # bias time constants (s)
    Psi: Vec = key('bias.Psi')  # bias noise intensity
    b0: Vec = key('bias.b0')  # initial bias (N, N, N m), NED
    omega_0: Vec = key('waves.omega_0')  # wave peak frequency (rad/s)
    zeta_w: Vec = key('waves.zeta')  # wave damping (-)
    sigma_w: Vec = key('waves.sigma')  # wave intensity
    spectrum: str = key('waves.spectrum')  # second_order | jonswap
    hs_m: float = key('waves.hs_m')  # jonswap (m)
    tp_s: float = key('waves.tp_s')  # jonswap (s)
    gamma: float = key('waves.gamma')  # jonswap (-)
    components: int = key('waves.components')  # jonswap
    rao: Vec = key('waves.rao')  # jonswap (m/m, m/m, rad/m)
    substeps: int = key('run.plant_substeps')


@dataclass(frozen=True)
class SensorsConfig(StageConfig):
    """GNSS and gyro: rates, noise and faults."""

    h: float = key('run.control_period_s')  # (s)
    gnss_rate_hz: float = key('sensors.gnss_rate_hz')
    gnss_sigma_m: float = key('sensors.gnss_sigma_m')
    gyro_rate_hz: float = key('sensors.gyro_rate_hz')
    gyro_sigma_deg: float = key('sensors.gyro_sigma_deg')
    gnss_outage_s: tuple[float, float] = key('faults.gnss_outage_s')  # [start, end) (s); empty: none
    outlier_probability: float = key('faults.gnss_outlier_probability')
    outlier_size_m: float = key('faults.gnss_outlier_size_m')


@dataclass(frozen=True)
class NavSatSensorsConfig(SensorsConfig):
    """The same sensors publishing what a GNSS receiver and a gyro compass give, about a datum."""

    datum_lat_deg: float = key('sensors.datum_lat_deg')
    datum_lon_deg: float = key('sensors.datum_lon_deg')


def plant_of(c: PlantConfig, seed: int) -> Plant:
    """The ship at A at rest with the initial bias; noise from `seed`."""
    sea = None
    if c.spectrum == 'jonswap':  # its components drawn from the wave stream
        sea = JonswapMotion(c.hs_m, c.tp_s, c.gamma, c.components, np.array(c.rao, dtype=float), rng(seed, 'wave'))
    elif c.spectrum != 'second_order':
        raise ValueError(f'waves.spectrum = {c.spectrum!r}: not second_order or jonswap')
    p = Plant(M=np.array(c.ship.M, dtype=float), D=np.array(c.ship.D, dtype=float), T_b=np.array(c.T_b, dtype=float),
              Psi=np.array(c.Psi, dtype=float), omega_0=np.array(c.omega_0, dtype=float),
              zeta_w=np.array(c.zeta_w, dtype=float), sigma_w=np.array(c.sigma_w, dtype=float),
              substeps=c.substeps, rng_bias=rng(seed, 'bias'), rng_wave=rng(seed, 'wave'), sea=sea)
    p.reset(c.poses.start(), np.zeros(3), np.array(c.b0, dtype=float))
    return p


def sensors_of(c: SensorsConfig, seed: int) -> Sensors:
    """GNSS and gyro with their rates, noise and faults; noise from `seed`."""
    start, end = c.gnss_outage_s
    first, stop = (core.step_at(start, c.h), core.step_at(end, c.h)) if end > start else (0, 0)
    return Sensors(gnss_sigma=c.gnss_sigma_m, gyro_sigma=math.radians(c.gyro_sigma_deg),
                   gnss_divider=core.rate_divider(c.gnss_rate_hz, c.h, 'sensors.gnss_rate_hz'),
                   gyro_divider=core.rate_divider(c.gyro_rate_hz, c.h, 'sensors.gyro_rate_hz'),
                   rng_gnss=rng(seed, 'gnss'), rng_gyro=rng(seed, 'gyro'), outage_k=(first, stop),
                   outlier_probability=c.outlier_probability, outlier_size=c.outlier_size_m,
                   rng_outlier=rng(seed, 'outlier'))

