"""Standard sensor messages into the observer's measurement: a GNSS fix (the fields of
sensor_msgs/NavSatFix) and a heading (the orientation of sensor_msgs/Imu) as y = [N (m),
E (m), psi (rad)] in map_ned with its covariance, held between samples as the observer expects.

No rclpy here: the converter node hands in the messages' fields. Positions go through the
datum's tangent plane (tugdp_core.geodesy, pymap3d). NavSatFix's status is honoured: below
STATUS_FIX (-1, no fix) or with a latitude or longitude that is not a number there is no
position. Its position_covariance is ENU (east, north, up; REP-103) and is turned into NED;
where the driver does not know it (COVARIANCE_TYPE_UNKNOWN) the scenario's stated GNSS noise
stands in. The IMU's orientation is of its body (FLU) in ENU; its orientation_covariance
about the ENU z axis is psi's variance (the sign of the angle flips, not its spread); a
first element of -1 (REP: orientation not estimated) gives no heading.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.geodesy import COVARIANCE_TYPE_UNKNOWN, STATUS_NO_FIX, Datum, heading_of_quaternion, ned_of
from tugdp_core.maths import Mat, Vec


@dataclass
class SensorInput:
    """The latest GNSS position and heading, and whether each is fresh since the last
    measurement. Counts what it could not use (`no_fix`, `bad_heading`)."""

    datum: Datum
    gnss_sigma_m: float  # stands in for an unknown fix covariance (m)
    gyro_sigma_rad: float  # stands in for an unknown orientation covariance (rad)
    y: Vec = field(default_factory=lambda: np.full(3, math.nan))  # [N (m), E (m), psi (rad)], held
    covariance: Mat = field(default_factory=lambda: np.full((3, 3), math.nan))  # of y (m^2, rad^2), held
    position_fresh: bool = False
    heading_fresh: bool = False
    no_fix: int = 0
    bad_heading: int = 0

    def __post_init__(self) -> None:
        for name in ('gnss_sigma_m', 'gyro_sigma_rad'):
            x = float(getattr(self, name))
            if not (math.isfinite(x) and x > 0.0):
                raise ValueError(f'sensor input {name} = {x}: must be finite and > 0')

    def fix(self, status: int, lat_deg: float, lon_deg: float, alt_m: float, covariance_enu: Vec,
            covariance_type: int) -> bool:
        """A NavSatFix's fields; True when it gave a position."""
        if status <= STATUS_NO_FIX or not (math.isfinite(lat_deg) and math.isfinite(lon_deg)):
            self.no_fix += 1
            return False
        n, e, _ = ned_of(self.datum, lat_deg, lon_deg, alt_m if math.isfinite(alt_m) else 0.0)
        c = np.asarray(covariance_enu, dtype=float).reshape(3, 3)
        if covariance_type == COVARIANCE_TYPE_UNKNOWN or not np.all(np.isfinite(c[:2, :2])):
            cov = np.eye(2) * self.gnss_sigma_m ** 2
        else:  # ENU (e, n) -> NED (n, e): swap the two horizontal axes
            cov = np.array([[c[1, 1], c[1, 0]], [c[0, 1], c[0, 0]]])
        self.y[0], self.y[1] = n, e
        self.covariance[:2, :2] = cov
        self.covariance[2, :2] = self.covariance[:2, 2] = 0.0  # GNSS and compass noise independent
        self.position_fresh = True
        return True

    def heading(self, q_xyzw: Vec, orientation_covariance: Vec) -> bool:
        """An Imu's orientation and its covariance (row-major 3 x 3 about ENU x, y, z); True
        when it gave a heading."""
        c = np.asarray(orientation_covariance, dtype=float).reshape(3, 3)
        if c[0, 0] == -1.0:
            self.bad_heading += 1
            return False
        try:
            psi = heading_of_quaternion(q_xyzw)
        except ValueError:
            self.bad_heading += 1
            return False
        var = float(c[2, 2]) if math.isfinite(c[2, 2]) and c[2, 2] > 0.0 else self.gyro_sigma_rad ** 2
        self.y[2] = psi
        self.covariance[2, 2] = var
        self.covariance[2, :2] = self.covariance[:2, 2] = 0.0  # GNSS and compass noise independent
        self.heading_fresh = True
        return True

    def take(self) -> tuple[Vec, bool, bool, Mat]:
        """The measurement now: y (held values where nothing fresh came), whether the position
        and the heading are fresh, and y's covariance; the fresh flags cleared."""
        out = (self.y.copy(), self.position_fresh, self.heading_fresh, self.covariance.copy())
        self.position_fresh = self.heading_fresh = False
        return out
