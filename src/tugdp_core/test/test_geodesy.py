"""map_ned as the tangent plane at the datum (tugdp_core.geodesy, on pymap3d) against a second
library, PROJ (pyproj: geodetic -> ECEF -> topocentric ENU), and the round trips a NavSatFix
and an IMU orientation take."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_core.geodesy import Datum, geodetic_of, heading_of_quaternion, ned_of, quaternion_of_heading

DATUMS = (Datum(63.4305, 10.3951), Datum(-33.86, 151.21, 12.0), Datum(0.0, -179.99), Datum(78.2, 15.6))


def proj_enu(datum: Datum):  # type: ignore[no-untyped-def]
    from pyproj import Transformer
    return Transformer.from_pipeline(
        f'+proj=pipeline +step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 '
        f'+lat_0={datum.lat_deg} +lon_0={datum.lon_deg} +h_0={datum.h_m}')


@pytest.mark.parametrize('datum', DATUMS, ids=lambda d: f'{d.lat_deg},{d.lon_deg}')
def test_the_plane_equals_projs_topocentric_frame_within_2_km(datum: Datum) -> None:
    rng = np.random.default_rng(5)
    enu = proj_enu(datum)
    for north, east in rng.uniform(-2000.0, 2000.0, size=(200, 2)):
        lat, lon, h = geodetic_of(datum, north, east)
        e, n, u = enu.transform(lon, lat, h)
        assert (n, e, u) == pytest.approx((north, east, 0.0), abs=1e-6)  # 1 mm asked; both agree to 1 um
        n2, e2, d2 = ned_of(datum, lat, lon, h)
        assert (n2, e2, d2) == pytest.approx((north, east, 0.0), abs=1e-8)  # the round trip: rounding only


def test_the_plane_leaves_the_ellipsoid_as_the_docstring_says() -> None:
    """At 2 km the plane's point lies d^2 / (2 R) above the ellipsoid (about 0.31 m)."""
    datum = Datum(45.0, 7.0)
    _, _, h = geodetic_of(datum, 2000.0, 0.0)
    assert h == pytest.approx(2000.0 ** 2 / (2.0 * 6.371e6), rel=0.02)


def test_a_level_heading_round_trips_through_an_enu_quaternion() -> None:
    for psi in np.linspace(-math.pi, math.pi, 73, endpoint=False):
        q = quaternion_of_heading(psi)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        assert heading_of_quaternion(q) == pytest.approx(psi, abs=1e-12)
    # north (psi 0) is ENU yaw +90 deg; east (psi 90 deg) is yaw 0
    assert np.allclose(quaternion_of_heading(0.0), [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
    assert np.allclose(quaternion_of_heading(math.pi / 2), [0.0, 0.0, 0.0, 1.0])


def test_the_heading_of_a_rolled_and_pitched_body_is_its_yaw() -> None:
    """An IMU on a ship that rolls and pitches: the heading is the z-y-x yaw, whatever the roll."""
    from scipy.spatial.transform import Rotation
    for yaw, pitch, roll in ((0.3, 0.1, -0.2), (-2.5, -0.05, 0.3), (3.0, 0.2, 0.1)):
        q = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()  # [x, y, z, w]
        assert heading_of_quaternion(q) == pytest.approx(math.remainder(math.pi / 2 - yaw, 2 * math.pi), abs=1e-12)


def test_bad_input_names_the_culprit() -> None:
    with pytest.raises(ValueError, match=r'datum latitude 90\.0 deg'):
        Datum(90.0, 0.0)
    with pytest.raises(ValueError, match='datum longitude nan deg'):
        Datum(10.0, math.nan)
    with pytest.raises(ValueError, match='not a unit quaternion'):
        heading_of_quaternion([0.0, 0.0, 0.0, 0.0])
