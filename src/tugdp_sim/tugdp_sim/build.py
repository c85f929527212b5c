"""The plant, the tug status and the sensors from scenario values (a Scenario or any key ->
value mapping). The in-process loop and the nodes build from the same values with the same
functions, so both run bit-identical maths.
"""
from __future__ import annotations

import math

import numpy as np

from tugdp_core import build as core
from tugdp_core.spec import Values
from tugdp_sim.plant import Plant
from tugdp_sim.sensors import Sensors

# Index of each noise stream under the run's seed; never reorder (bags would change).
STREAMS = {'bias': 0, 'wave': 1, 'gnss': 2, 'gyro': 3, 'outlier': 4}


def rng(seed: int, stream: str) -> np.random.Generator:
    """The generator of one noise stream: independent of the others, fixed by the seed."""
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(STREAMS[stream],)))


def plant(v: Values, seed: int | None = None) -> Plant:
    """The ship at A at rest with the initial bias; noise from `seed` (default: run.seed)."""
    seed = int(v['run.seed']) if seed is None else int(seed)
    p = Plant(M=np.array(v['ship.M'], dtype=float), D=np.array(v['ship.D'], dtype=float),
              T_b=np.array(v['bias.T_s'], dtype=float), Psi=np.array(v['bias.Psi'], dtype=float),
              omega_0=np.array(v['waves.omega_0'], dtype=float), zeta_w=np.array(v['waves.zeta'], dtype=float),
              sigma_w=np.array(v['waves.sigma'], dtype=float), substeps=int(v['run.plant_substeps']),
              rng_bias=rng(seed, 'bias'), rng_wave=rng(seed, 'wave'))
    p.reset(core.start(v), np.zeros(3), np.array(v['bias.b0'], dtype=float))
    return p


def sensors(v: Values, seed: int | None = None) -> Sensors:
    """GNSS and gyro with their rates, noise and faults; noise from `seed` (default: run.seed)."""
    seed = int(v['run.seed']) if seed is None else int(seed)
    h = float(v['run.control_period_s'])
    start, end = (float(x) for x in v['faults.gnss_outage_s'])
    first, stop = (core.step_at(start, h), core.step_at(end, h)) if end > start else (0, 0)
    return Sensors(gnss_sigma=float(v['sensors.gnss_sigma_m']),
                   gyro_sigma=math.radians(v['sensors.gyro_sigma_deg']),
                   gnss_divider=core.rate_divider(float(v['sensors.gnss_rate_hz']), h, 'sensors.gnss_rate_hz'),
                   gyro_divider=core.rate_divider(float(v['sensors.gyro_rate_hz']), h, 'sensors.gyro_rate_hz'),
                   rng_gnss=rng(seed, 'gnss'), rng_gyro=rng(seed, 'gyro'), outage_k=(first, stop),
                   outlier_probability=float(v['faults.gnss_outlier_probability']),
                   outlier_size=float(v['faults.gnss_outlier_size_m']), rng_outlier=rng(seed, 'outlier'))


steps = core.steps
