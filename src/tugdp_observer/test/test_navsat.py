"""NavSatFix and Imu fields into the observer's measurement (tugdp_observer.navsat): positions
through the datum's plane, the fix status honoured, covariances turned from ENU into NED."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_core.geodesy import Datum, geodetic_of, quaternion_of_heading
from tugdp_observer.navsat import COVARIANCE_TYPE_UNKNOWN, SensorInput

DATUM = Datum(63.4305, 10.3951)
DIAGONAL_KNOWN = 2  # sensor_msgs/NavSatFix COVARIANCE_TYPE_DIAGONAL_KNOWN
KNOWN = 3  # COVARIANCE_TYPE_KNOWN


def sensor() -> SensorInput:
    return SensorInput(DATUM, gnss_sigma_m=0.005, gyro_sigma_rad=math.radians(0.05))


def test_a_fix_and_a_heading_give_the_point_and_heading_they_were_made_from() -> None:
    s = sensor()
    lat, lon, h = geodetic_of(DATUM, 10.25, -3.5)
    assert s.fix(0, lat, lon, h, np.zeros(9), COVARIANCE_TYPE_UNKNOWN)
    assert s.heading(quaternion_of_heading(math.radians(30.0)), np.zeros(9))
    y, pos, hdg, cov = s.take()
    assert pos and hdg
    assert y == pytest.approx([10.25, -3.5, math.radians(30.0)], abs=1e-9)
    assert np.allclose(cov, np.diag([0.005 ** 2, 0.005 ** 2, math.radians(0.05) ** 2]))  # the stated noise
    y2, pos2, hdg2, _ = s.take()  # nothing fresh: held, flagged stale
    assert not pos2 and not hdg2 and np.array_equal(y2, y)


def test_no_fix_is_no_position_and_the_last_one_is_held() -> None:
    s = sensor()
    lat, lon, h = geodetic_of(DATUM, 1.0, 2.0)
    s.fix(0, lat, lon, h, np.zeros(9), COVARIANCE_TYPE_UNKNOWN)
    s.take()
    far = geodetic_of(DATUM, 50.0, 50.0)
    assert not s.fix(-1, *far, np.zeros(9), COVARIANCE_TYPE_UNKNOWN)  # STATUS_NO_FIX
    assert not s.fix(0, math.nan, far[1], 0.0, np.zeros(9), COVARIANCE_TYPE_UNKNOWN)
    y, pos, _, _ = s.take()
    assert not pos and y[:2] == pytest.approx([1.0, 2.0], abs=1e-9) and s.no_fix == 2
    assert s.fix(2, *far, np.zeros(9), COVARIANCE_TYPE_UNKNOWN)  # STATUS_GBAS_FIX: a fix


def test_an_enu_covariance_becomes_ned() -> None:
    s = sensor()
    # ENU: var east 4e-4, var north 1e-4, cov(e, n) 5e-5
    c = np.array([[4e-4, 5e-5, 0.0], [5e-5, 1e-4, 0.0], [0.0, 0.0, 9e-4]]).ravel()
    s.fix(1, *geodetic_of(DATUM, 0.0, 0.0), c, KNOWN)
    s.heading(quaternion_of_heading(0.0), np.diag([1e-6, 1e-6, 2e-6]).ravel())
    _, _, _, cov = s.take()
    assert np.allclose(cov, [[1e-4, 5e-5, 0.0], [5e-5, 4e-4, 0.0], [0.0, 0.0, 2e-6]])


def test_an_orientation_not_estimated_or_not_a_rotation_gives_no_heading() -> None:
    s = sensor()
    assert not s.heading(quaternion_of_heading(0.3), [-1.0] + [0.0] * 8)
    assert not s.heading([0.0, 0.0, 0.0, 0.0], np.zeros(9))
    assert s.bad_heading == 2 and not s.take()[2]


def test_bad_settings_name_the_culprit() -> None:
    with pytest.raises(ValueError, match='gnss_sigma_m'):
        SensorInput(DATUM, gnss_sigma_m=0.0, gyro_sigma_rad=0.001)
