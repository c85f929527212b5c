"""Build every core from scenario values (a Scenario or any key -> value mapping).

Each package builds its own cores (tugdp_<pkg>.build); this module adds the plant and the
sensors and gathers them all. The in-process loop and the nodes build from the same values
with the same functions, so both run bit-identical maths. No rclpy here.
"""
from __future__ import annotations

import math

import numpy as np

from tugdp_allocation.build import KEYS_TUGS, Reach, allocator, tugs  # noqa: F401 (re-exported)
from tugdp_common.spec import Values
from tugdp_control.build import KEYS_POSES, guidance, reference_limits, smc, start, target  # noqa: F401
from tugdp_observer.build import observer  # noqa: F401
from tugdp_sim.plant import Plant
from tugdp_sim.sensors import Sensors, rate_divider

# Index of each noise stream under the run's seed; never reorder (bags would change).
STREAMS = {'bias': 0, 'wave': 1, 'gnss': 2, 'gyro': 3, 'outlier': 4}

KEYS_RUN = ('run.seed', 'run.duration_s', 'run.control_period_s')
KEYS_PLANT = KEYS_RUN + KEYS_POSES + KEYS_TUGS + (
    'ship.M', 'ship.D', 'run.plant_substeps', 'bias.T_s', 'bias.Psi', 'bias.b0', 'waves.omega_0', 'waves.zeta',
    'waves.sigma', 'faults.tug_lost', 'faults.tug_lost_s', 'faults.tug_back_s')
KEYS_SENSORS = ('run.seed', 'run.control_period_s', 'sensors.gnss_rate_hz', 'sensors.gnss_sigma_m',
                'sensors.gyro_rate_hz', 'sensors.gyro_sigma_deg', 'faults.gnss_outage_s',
                'faults.gnss_outlier_probability', 'faults.gnss_outlier_size_m')


def rng(seed: int, stream: str) -> np.random.Generator:
    """The generator of one noise stream: independent of the others, fixed by the seed."""
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(STREAMS[stream],)))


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
    start, end = (float(x) for x in sc['faults.gnss_outage_s'])
    first, stop = (math.ceil(start / h - 1e-9), math.ceil(end / h - 1e-9)) if end > start else (0, 0)
    p = float(sc['faults.gnss_outlier_probability'])
    if p > 1.0:
        raise ValueError(f'faults.gnss_outlier_probability = {p}: must be <= 1')
    return Sensors(gnss_sigma=float(sc['sensors.gnss_sigma_m']),
                   gyro_sigma=math.radians(sc['sensors.gyro_sigma_deg']),
                   gnss_divider=rate_divider(float(sc['sensors.gnss_rate_hz']), h, 'sensors.gnss_rate_hz'),
                   gyro_divider=rate_divider(float(sc['sensors.gyro_rate_hz']), h, 'sensors.gyro_rate_hz'),
                   rng_gnss=rng(seed, 'gnss'), rng_gyro=rng(seed, 'gyro'), outage_k=(first, stop),
                   outlier_probability=p, outlier_size=float(sc['faults.gnss_outlier_size_m']),
                   rng_outlier=rng(seed, 'outlier'))


def steps(sc: Values) -> int:
    """Number of control periods in the run."""
    return int(round(float(sc['run.duration_s']) / float(sc['run.control_period_s'])))
