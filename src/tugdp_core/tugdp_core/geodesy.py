"""The local frame map_ned as the tangent plane at a datum, and GNSS fixes in it.

map_ned (x north, y east, z down; eta's frame) is the local tangent plane of the WGS-84
ellipsoid at the datum (sensors.datum_lat_deg, sensors.datum_lon_deg, height 0): its origin the
datum, x along the meridian towards north, y towards east, z along the ellipsoid normal
downwards. The conversions are pymap3d's (geodetic <-> ECEF <-> the tangent plane, exact on the
ellipsoid), not ours. A ship on the water stays at down = 0 only near the datum: the ellipsoid
falls away under the plane by about d^2 / (2 R), 8 mm at 320 m and 0.3 m at 2 km (R = 6371 km),
and its north axis turns from the local meridian by about (east distance / R) tan(lat), 0.1 mrad
at 2 km east at 60 deg of latitude: over a basin's few hundred metres both lie far below the
GNSS's noise; over kilometres a plane is no longer the sea's surface.

Heading and orientation follow REP-103: an IMU's orientation is of its body (FLU) in the ENU
world, so its yaw is measured from east towards north; psi = pi/2 - yaw (tugdp_core.frames).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core.frames import yaw_enu
from tugdp_core.maths import Vec, ssa

# sensor_msgs/NavSatStatus and NavSatFix constants, as the messages define them
STATUS_NO_FIX = -1
STATUS_FIX = 0
COVARIANCE_TYPE_UNKNOWN = 0
COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
# An orientation angle a sensor does not measure (a gyro compass's roll and pitch): a variance
# far above any angle's square (rad^2)
UNKNOWN_VARIANCE_RAD2 = 1e6


@dataclass(frozen=True)
class Datum:
    """The origin of map_ned on the WGS-84 ellipsoid (deg, deg, m)."""

    lat_deg: float
    lon_deg: float
    h_m: float = 0.0

    def __post_init__(self) -> None:
        lat, lon, h = float(self.lat_deg), float(self.lon_deg), float(self.h_m)
        if not (math.isfinite(lat) and abs(lat) < 90.0):  # at a pole the tangent plane has no north
            raise ValueError(f'datum latitude {lat} deg: must be finite and within (-90, 90)')
        if not (math.isfinite(lon) and -180.0 <= lon <= 180.0):
            raise ValueError(f'datum longitude {lon} deg: must be finite and within [-180, 180]')
        if not math.isfinite(h):
            raise ValueError(f'datum height {h} m: must be finite')


def geodetic_of(datum: Datum, north_m: float, east_m: float, down_m: float = 0.0) -> tuple[float, float, float]:
    """Latitude (deg), longitude (deg) and ellipsoidal height (m) of a point of map_ned (m, m, m)."""
    import pymap3d
    lat, lon, h = pymap3d.ned2geodetic(float(north_m), float(east_m), float(down_m), datum.lat_deg, datum.lon_deg,
                                       datum.h_m)
    return float(lat), float(lon), float(h)


def ned_of(datum: Datum, lat_deg: float, lon_deg: float, h_m: float) -> tuple[float, float, float]:
    """The point of map_ned (north, east, down; m) of a geodetic position (deg, deg, m)."""
    import pymap3d
    n, e, d = pymap3d.geodetic2ned(float(lat_deg), float(lon_deg), float(h_m), datum.lat_deg, datum.lon_deg,
                                   datum.h_m)
    return float(n), float(e), float(d)


def quaternion_of_heading(psi: float) -> Vec:
    """The ENU orientation [x, y, z, w] of a level body (FLU) whose NED heading is psi (rad)."""
    a = yaw_enu(psi)
    return np.array([0.0, 0.0, math.sin(a / 2.0), math.cos(a / 2.0)])


def heading_of_quaternion(q_xyzw: Vec) -> float:
    """The NED heading psi (rad, in [-pi, pi)) of an ENU orientation [x, y, z, w] of a body
    (FLU): the yaw of its z-y-x Euler angles, from east towards north, as psi = pi/2 - yaw.
    Raises ValueError for a quaternion that is not finite or far from unit length."""
    x, y, z, w = (float(v) for v in q_xyzw)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or abs(norm - 1.0) > 1e-3:
        raise ValueError(f'orientation [x, y, z, w] = {[x, y, z, w]}: not a unit quaternion (norm {norm})')
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return ssa(math.pi / 2.0 - yaw)


def datum_of(lat_deg: float, lon_deg: float) -> Datum:
    """The datum of scenario keys sensors.datum_lat_deg and sensors.datum_lon_deg (height 0);
    ValueError naming them if they are not a datum."""
    try:
        return Datum(lat_deg, lon_deg)
    except ValueError as exc:
        raise ValueError(f'sensors.datum_lat_deg, sensors.datum_lon_deg: {exc}') from None
