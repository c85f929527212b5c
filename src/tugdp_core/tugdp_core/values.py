"""The value each graph topic carries between stages (tugdp_core.stage), typed: NamedTuples of
numpy arrays, SI units, frames as the topic's (tugdp_core.graph). The message converters of
each package turn them into the topics' ROS messages and back; in process they pass as they
are. A stage's own result types (a tug's Report, the consequence's Result) are declared by
the stage that makes them.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from tugdp_core.maths import Vec

Flags = NDArray[np.bool_]


class ShipState(NamedTuple):
    """ship/state, the truth at t_k (map_ned; nu body FRD)."""

    eta: Vec  # [x (m), y (m), psi (rad)], psi unwrapped
    nu: Vec  # [u (m/s), v (m/s), r (rad/s)]
    b: Vec  # bias (N, N, N m), NED
    xi: Vec  # wave state (6): [xi_1, eta_w]
    eta_w: Vec  # wave-induced motion (m, m, rad)


NO_MEASUREMENT_COVARIANCE: Vec = np.zeros(0)  # a measurement without a stated covariance (a bag older than it)
NO_MEASUREMENT_COVARIANCE.setflags(write=False)


class Measurement(NamedTuple):
    """sensors/measurement at t_k: GNSS position and gyro heading, held between samples."""

    y: Vec  # [x (m), y (m), psi (rad)] NED, psi wrapped by ssa
    position_valid: bool  # a fresh GNSS fix this step
    heading_valid: bool  # a fresh gyro sample this step
    covariance: Vec = NO_MEASUREMENT_COVARIANCE  # of y, 3 x 3 row-major (m^2, m^2, rad^2); empty: not stated


class GnssFix(NamedTuple):
    """sensors/fix: what a GNSS receiver publishes at its rate, the fields of
    sensor_msgs/NavSatFix (WGS-84; its covariance ENU, REP-103)."""

    status: int  # sensor_msgs/NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS (RTK)
    latitude_deg: float  # NaN without a fix
    longitude_deg: float
    altitude_m: float  # above the ellipsoid
    covariance_enu: Vec  # 3 x 3 row-major (m^2), east, north, up
    covariance_type: int  # sensor_msgs/NavSatFix: 0 unknown, 1 approximated, 2 diagonal known, 3 known


class ImuHeading(NamedTuple):
    """sensors/imu: what a gyro compass or an IMU publishes at its rate, the orientation of
    sensor_msgs/Imu (of the body, FLU, in ENU; REP-103/145)."""

    orientation_xyzw: Vec  # unit quaternion
    orientation_covariance: Vec  # 3 x 3 row-major (rad^2) about ENU x, y, z; [0] = -1: no orientation


NO_COVARIANCE: Vec = np.zeros(0)  # an observer without a covariance (the passive one)
NO_COVARIANCE.setflags(write=False)
NO_WAVE_MODEL: Vec = np.zeros(3)  # an estimate without a wave model (the oracle's): no frequency
NO_WAVE_MODEL.setflags(write=False)


class ObserverState(NamedTuple):
    """observer/state at t_k: the estimate (map_ned; nu_hat body FRD) and how it was made."""

    eta_hat: Vec  # (m, m, rad), heading wrapped
    nu_hat: Vec  # (m/s, m/s, rad/s)
    b_hat: Vec  # (N, N, N m), NED
    xi_hat: Vec  # wave state estimate (6)
    innovation: Vec  # y - y_hat where a fresh sample was used (m, m, rad)
    measurement_used: bool
    position_rejected: bool  # this step's fix was gated out
    rejected_total: int  # fixes gated out so far
    since_fix_s: float  # time since the last position fix used (s)
    covariance: Vec = NO_COVARIANCE  # diagonal of the estimate's covariance over [xi, eta, b, nu]; empty: none
    omega_hat: Vec = NO_WAVE_MODEL  # the wave peak frequency its wave model holds per DOF (rad/s)


class Reference(NamedTuple):
    """guidance/reference at t_k: (eta_d, eta_d_dot, eta_d_ddot), map_ned."""

    eta_d: Vec
    eta_d_dot: Vec
    eta_d_ddot: Vec


class Wrench(NamedTuple):
    """control/wrench at t_k: the SMC's demand (base_link_frd)."""

    tau_c: Vec  # (N, N, N m)
    s: Vec  # its sliding variable (in process only: no message field)


class TugCommand(NamedTuple):
    """tugs/command at t_k: one force per tug of the fleet (N)."""

    f: Vec
    available: Flags  # the tugs it counted on
    push_angle: Vec  # each tug's push direction (rad), as the allocator knows the fleet
    contact_x: Vec  # contact points (m)
    contact_y: Vec


class AllocationStatus(NamedTuple):
    """allocation/status at t_k (base_link_frd)."""

    tau_c: Vec  # demanded (N, N, N m)
    tau_achieved: Vec  # B f
    residual: Vec  # tau_c - B f
    f: Vec  # the forces (N)
    status: int
    status_text: str
    iterations: int
    saturated_low: Flags
    saturated_high: Flags
    available: Flags
    unreachable: Flags  # +X, -X, +Y, -Y, +N, -N the available tugs cannot push in


class TugStatus(NamedTuple):
    """tugs/status at t_k: the fleet as its tugs reported over [t_k-1, t_k] (base_link_frd)."""

    available: Flags  # may be counted on for step k
    f_max: Vec  # each one's limit at t_k (N)
    force_delivered: Vec  # mean force over [t_k-1, t_k] (N)
    tau_delivered: Vec  # their wrench B f (N, N, N m)
    tug_state: NDArray[np.uint8]  # PUSHING .. OFF (tugdp_tug.tug)
    command_received: Flags  # its link delivered its command of step k-1
    lost: Flags  # counted lost: silent


class Clock(NamedTuple):
    """/clock: sim time t_k (ns)."""

    t_ns: int


class TugReport(NamedTuple):
    """tug_i/report of step k: what tug i did over [t_k, t_k+1] and what it offers for step
    k+1 (its entries of tugs/status k+1), base_link_frd."""

    tug: int  # its number 1..N
    k: int
    state: int  # PUSHING .. OFF over the period (tugdp_tug.tug)
    force: float  # mean delivered force over the period (N)
    received: bool  # its command of step k came through its link
    available: bool  # at t_k+1 it follows commands: the allocator may count on it
    f_max: float  # its limit at t_k+1 (N): f_max if available, else 0


class ConsequenceResult(NamedTuple):
    """dp/consequence at t_k: can the tugs hold the load intact and after any single tug loss?"""

    level: int  # OK, WARN or ERROR (diagnostic_msgs/DiagnosticStatus levels)
    margin: float  # smallest margin over the cases (s - 1; +inf for a zero load)
    intact_margin: float  # margin of the fleet as it is
    loss_margin: Vec  # per tug: margin with it lost as well (NaN for a tug already lost)
    load: Vec  # tau_env (N, N, N m), body FRD

    @property
    def critical(self) -> tuple[int, ...]:
        """Tugs (numbers 1..n) whose loss would lose position (a tug already lost, NaN, is not)."""
        return tuple(i + 1 for i, m in enumerate(self.loss_margin.tolist()) if m < 0.0)  # NaN < 0 is False
