"""sensors.output: navsatfix in process: the sensors publish sensor_msgs/NavSatFix and Imu
values at their own rates about the datum, the navsat converter makes the observer's
measurement of them, and the run is the paper's but for the rounding of the round trip
through latitude and longitude; deterministic bit for bit."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from tugdp_core import graph
from tugdp_sim import bundled, closed_loop


def _run(name: str, **values: object) -> closed_loop.Run:
    sc = bundled.load(name)
    return closed_loop.simulate(sc.with_values(**values) if values else sc, keep=True)


@pytest.mark.slow
def test_a_run_on_navsatfix_sensors_ends_within_a_micrometre_of_the_same_run_on_the_measurement() -> None:
    a, b = _run('paper'), _run('sensors-navsatfix')
    assert b.scenario['sensors.output'] == 'navsatfix' and a.scenario['sensors.output'] == 'measurement'
    for flag in ('position_valid', 'heading_valid'):
        assert np.array_equal(a.series[flag], b.series[flag])
    assert np.max(np.abs(a.series['y'] - b.series['y'])) < 1e-6  # the measurement, every step
    assert np.max(np.abs(a.series['eta'][-1, :2] - b.series['eta'][-1, :2])) < 1e-6  # the final position (m)
    assert abs(a.series['eta'][-1, 2] - b.series['eta'][-1, 2]) < 1e-6  # and heading (rad)
    again = _run('sensors-navsatfix')
    for name, series in b.series.items():
        np.testing.assert_array_equal(series, again.series[name], err_msg=name)  # bit for bit
    # what the converter gave: the sensors' stated noise as y's covariance, as the measurement's has it
    assert b.values is not None and a.values is not None
    cov_a, cov_b = a.values[graph.MEASUREMENT][-1].covariance, b.values[graph.MEASUREMENT][-1].covariance
    assert np.allclose(cov_a, cov_b, rtol=1e-12, atol=0.0)
    sigma_psi = math.radians(float(a.scenario['sensors.gyro_sigma_deg']))
    assert np.allclose(cov_a.reshape(3, 3), np.diag([0.005 ** 2, 0.005 ** 2, sigma_psi ** 2]), rtol=1e-12, atol=0.0)


def test_a_fix_without_a_position_gives_none_and_the_fixes_come_at_the_gnss_rate() -> None:
    """In an outage the receiver still publishes, with status NO_FIX and no position: the
    measurement has no fresh position there, as today's sensors have none."""
    outage = {'faults__gnss_outage_s': [2.0, 4.0], 'run__duration_s': 6.0}
    a, b = _run('paper', **outage), _run('sensors-navsatfix', **outage)
    assert np.array_equal(a.series['position_valid'], b.series['position_valid'])
    k = np.arange(len(b.series['t']))
    gnss_steps = k % 2 == 0  # 5 Hz on the 10 Hz loop
    in_outage = (b.series['t'] >= 2.0) & (b.series['t'] < 4.0)
    assert np.array_equal(b.series['position_valid'], gnss_steps & ~in_outage)
    assert np.max(np.abs(a.series['y'] - b.series['y'])) < 1e-6


def test_a_bad_datum_or_output_is_named() -> None:
    sc = bundled.load('sensors-navsatfix')
    bad = 'sensors.datum_lat_deg, sensors.datum_lon_deg: datum latitude 90.0'
    with pytest.raises(ValueError, match=re.escape(bad)):
        closed_loop.simulate(sc.with_values(sensors__datum_lat_deg=90.0), duration_s=1.0)
    with pytest.raises(ValueError, match=re.escape("sensors.output = 'nmea': not one of measurement, navsatfix")):
        closed_loop.simulate(sc.with_values(sensors__output='nmea'), duration_s=1.0)
