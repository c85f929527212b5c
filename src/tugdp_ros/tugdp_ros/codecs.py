"""The graph's data topics as ROS messages: each topic's typed value (tugdp_core.values) to its
message and back. One table for every user: the node adapter (tugdp_ros.stage_node), the
plant and tug nodes, the in-process bag (tugdp_analysis.bagseries) and the tools. Floats
pass unchanged both ways, so a value that goes through a message comes back equal.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from tugdp_core import graph
from tugdp_core import values as v
from tugdp_core.maths import ssa
from tugdp_msgs.msg import AllocationStatus, Measurement, ObserverState, Reference, ShipState, TugCommand, TugReport
from tugdp_msgs.msg import TugStatus as TugStatusMsg
from tugdp_ros.convert import header, stamp_of, time_msg, wrench_msg, wrench_of

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels (dp/consequence)
CONSEQUENCE_NAME = 'tugdp/consequence'
LOAD_KEYS = ('load_x_n', 'load_y_n', 'load_n_nm')  # tau_env, body FRD


def _a(x: Any) -> np.ndarray:
    return np.array(x, dtype=float)


def _b(x: Any) -> np.ndarray:
    return np.array(x, dtype=bool)


# -- each topic -----------------------------------------------------------------------------
def clock_msg(t_ns: int, _value: Any = None) -> ClockMsg:
    return ClockMsg(clock=time_msg(t_ns))


def clock_of(msg: Any, _k: int = 0) -> v.Clock:
    t = stamp_of(msg)
    return v.Clock(t.sec * 1_000_000_000 + t.nanosec)


def ship_state_msg(t_ns: int, s: v.ShipState) -> ShipState:
    """The truth with its heading wrapped (and kept unwrapped in psi_unwrapped)."""
    eta = s.eta.copy()
    eta[2] = ssa(float(s.eta[2]))
    return ShipState(header=header(t_ns, graph.FRAME_MAP), eta=eta, nu=s.nu, b=s.b, eta_w=s.eta_w, xi=s.xi,
                     psi_unwrapped=float(s.eta[2]))


def ship_state_of(msg: Any, _k: int = 0) -> v.ShipState:
    eta = _a(msg.eta)
    eta[2] = msg.psi_unwrapped
    return v.ShipState(eta, _a(msg.nu), _a(msg.b), _a(msg.xi), _a(msg.eta_w))


def measurement_msg(t_ns: int, m: v.Measurement) -> Measurement:
    return Measurement(header=header(t_ns, graph.FRAME_MAP), y=m.y, position_valid=bool(m.position_valid),
                       heading_valid=bool(m.heading_valid), covariance=m.covariance)


def measurement_of(msg: Any, _k: int = 0) -> v.Measurement:
    return v.Measurement(_a(msg.y), bool(msg.position_valid), bool(msg.heading_valid), _a(msg.covariance))


def fix_msg(t_ns: int, f: v.GnssFix) -> NavSatFix:
    """A GNSS fix as sensor_msgs/NavSatFix of the antenna's frame (GPS service)."""
    return NavSatFix(header=header(t_ns, graph.FRAME_SENSOR),
                     status=NavSatStatus(status=int(f.status), service=NavSatStatus.SERVICE_GPS),
                     latitude=float(f.latitude_deg), longitude=float(f.longitude_deg), altitude=float(f.altitude_m),
                     position_covariance=f.covariance_enu, position_covariance_type=int(f.covariance_type))


def fix_of(msg: Any, _k: int = 0) -> v.GnssFix:
    return v.GnssFix(int(msg.status.status), float(msg.latitude), float(msg.longitude), float(msg.altitude),
                     _a(msg.position_covariance), int(msg.position_covariance_type))


def imu_msg(t_ns: int, h: v.ImuHeading) -> Imu:
    """A heading as sensor_msgs/Imu: its orientation only; angular velocity and linear
    acceleration not given (element 0 of their covariance -1, as sensor_msgs/Imu says)."""
    x, y, z, w = (float(q) for q in h.orientation_xyzw)
    none = np.zeros(9)
    none[0] = -1.0
    return Imu(header=header(t_ns, graph.FRAME_SENSOR), orientation=Quaternion(x=x, y=y, z=z, w=w),
               orientation_covariance=h.orientation_covariance, angular_velocity_covariance=none,
               linear_acceleration_covariance=none)


def imu_of(msg: Any, _k: int = 0) -> v.ImuHeading:
    q = msg.orientation
    return v.ImuHeading(np.array([q.x, q.y, q.z, q.w], dtype=float), _a(msg.orientation_covariance))


def observer_state_msg(t_ns: int, e: v.ObserverState) -> ObserverState:
    return ObserverState(header=header(t_ns, graph.FRAME_MAP), eta_hat=e.eta_hat, nu_hat=e.nu_hat, b_hat=e.b_hat,
                         eta_w_hat=e.xi_hat[3:6], xi_hat=e.xi_hat, innovation=e.innovation,
                         measurement_used=bool(e.measurement_used), position_rejected=bool(e.position_rejected),
                         rejected_total=int(e.rejected_total), since_position_fix_s=float(e.since_fix_s),
                         covariance=e.covariance, omega_hat=e.omega_hat)


def observer_state_of(msg: Any, _k: int = 0) -> v.ObserverState:
    return v.ObserverState(_a(msg.eta_hat), _a(msg.nu_hat), _a(msg.b_hat), _a(msg.xi_hat), _a(msg.innovation),
                           bool(msg.measurement_used), bool(msg.position_rejected), int(msg.rejected_total),
                           float(msg.since_position_fix_s), _a(msg.covariance), _a(msg.omega_hat))


def reference_msg(t_ns: int, r: v.Reference) -> Reference:
    return Reference(header=header(t_ns, graph.FRAME_MAP), eta_d=r.eta_d, eta_d_dot=r.eta_d_dot,
                     eta_d_ddot=r.eta_d_ddot)


def reference_of(msg: Any, _k: int = 0) -> v.Reference:
    return v.Reference(_a(msg.eta_d), _a(msg.eta_d_dot), _a(msg.eta_d_ddot))


def wrench_value_msg(t_ns: int, w: v.Wrench) -> Any:
    return wrench_msg(t_ns, w.tau_c)


def wrench_value_of(msg: Any, _k: int = 0) -> v.Wrench:
    return v.Wrench(wrench_of(msg), np.full(3, math.nan))  # s stays in process


def command_msg(t_ns: int, c: v.TugCommand) -> TugCommand:
    return TugCommand(header=header(t_ns, graph.FRAME_BODY), force=c.f, push_angle=c.push_angle,
                      contact_x=c.contact_x, contact_y=c.contact_y, available=c.available.tolist())


def command_of(msg: Any, _k: int = 0) -> v.TugCommand:
    return v.TugCommand(_a(msg.force), _b(msg.available), _a(msg.push_angle), _a(msg.contact_x), _a(msg.contact_y))


def allocation_msg(t_ns: int, a: v.AllocationStatus) -> AllocationStatus:
    return AllocationStatus(header=header(t_ns, graph.FRAME_BODY), tau_demanded=a.tau_c, tau_achieved=a.tau_achieved,
                            residual=a.residual, force=a.f, saturated_low=a.saturated_low.tolist(),
                            saturated_high=a.saturated_high.tolist(), status=int(a.status),
                            status_text=a.status_text, iterations=int(a.iterations),
                            available=a.available.tolist(), unreachable=a.unreachable.tolist())


def allocation_of(msg: Any, _k: int = 0) -> v.AllocationStatus:
    return v.AllocationStatus(_a(msg.tau_demanded), _a(msg.tau_achieved), _a(msg.residual), _a(msg.force),
                              int(msg.status), str(msg.status_text), int(msg.iterations), _b(msg.saturated_low),
                              _b(msg.saturated_high), _b(msg.available), _b(msg.unreachable))


def tug_status_msg(t_ns: int, s: v.TugStatus) -> TugStatusMsg:
    """The fleet at t_k: which tugs push and each one's limit now (N, 0 for a tug that does not
    push), what each delivered over the last period (N) with its wrench B f (N, N, N m; body
    FRD), what each did (tugdp_tug.tug states), whether its command came, and who is lost."""
    return TugStatusMsg(header=header(t_ns, graph.FRAME_BODY), available=s.available.tolist(), f_max=s.f_max,
                        force_delivered=s.force_delivered, tau_delivered=s.tau_delivered,
                        state=[int(x) for x in s.tug_state], command_received=[bool(x) for x in s.command_received],
                        lost=[bool(x) for x in s.lost])


def tug_status_of(msg: Any, _k: int = 0) -> v.TugStatus:
    return v.TugStatus(_b(msg.available), _a(msg.f_max), _a(msg.force_delivered), _a(msg.tau_delivered),
                       np.array(msg.state, dtype=np.uint8), _b(msg.command_received), _b(msg.lost))


def report_msg(t_ns: int, r: v.TugReport) -> TugReport:
    """Tug r.tug's report of step k = r.k, stamped t_k (ns), in base_link_frd."""
    return TugReport(header=header(t_ns, graph.FRAME_BODY), tug=r.tug, state=r.state, force=float(r.force),
                     command_received=bool(r.received), available=bool(r.available), f_max=float(r.f_max))


def report_of(msg: Any, k: int) -> v.TugReport:
    """The report of step k that a TugReport carries (admitted: tugdp_ros.rules.tug_report)."""
    return v.TugReport(tug=int(msg.tug), k=k, state=int(msg.state), force=float(msg.force),
                       received=bool(msg.command_received), available=bool(msg.available), f_max=float(msg.f_max))


def consequence_text(r: v.ConsequenceResult) -> str:
    """The DiagnosticStatus message of a result."""
    if r.level == ERROR:
        return f'the intact fleet cannot hold the load (margin {r.intact_margin:.3f})'
    if r.level == WARN:
        tugs = ' or '.join(str(i) for i in r.critical)
        return f'losing tug {tugs} would lose position (margin {r.margin:.3f})'
    return f'holds intact and after any single tug loss (margin {r.margin:.3f})'


def consequence_msg(t_ns: int, r: v.ConsequenceResult) -> DiagnosticArray:
    """dp/consequence: one status (level, text) with the margins and the load as values
    (floats as repr, so they read back exactly)."""
    values = [KeyValue(key='margin', value=repr(r.margin)), KeyValue(key='intact_margin', value=repr(r.intact_margin))]
    values += [KeyValue(key=f'margin_without_tug_{i + 1}', value=repr(float(m))) for i, m in enumerate(r.loss_margin)]
    values += [KeyValue(key=k, value=repr(float(x))) for k, x in zip(LOAD_KEYS, r.load, strict=True)]
    values.append(KeyValue(key='critical_tugs', value=','.join(str(i) for i in r.critical)))
    status = DiagnosticStatus(level=bytes([r.level]), name=CONSEQUENCE_NAME, hardware_id='tugdp',
                              message=consequence_text(r), values=values)
    return DiagnosticArray(header=header(t_ns, graph.FRAME_BODY), status=[status])


def consequence_of(msg: Any, _k: int = 0) -> v.ConsequenceResult:
    """The result a dp/consequence message carries."""
    st = msg.status[0]
    kv = {x.key: x.value for x in st.values}
    n = sum(1 for key in kv if key.startswith('margin_without_tug_'))
    level = st.level
    return v.ConsequenceResult(level=level[0] if isinstance(level, bytes) else int(level),
                               margin=float(kv.get('margin', math.nan)),
                               intact_margin=float(kv.get('intact_margin', math.nan)),
                               loss_margin=_a([float(kv[f'margin_without_tug_{i + 1}']) for i in range(n)]),
                               load=_a([float(kv[key]) for key in LOAD_KEYS]))


# -- the table ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Codec:
    """A topic's value to its message (stamped t_ns) and back (of step k)."""

    encode: Callable[[int, Any], Any]
    decode: Callable[[Any, int], Any]


CODECS: dict[str, Codec] = {
    graph.CLOCK: Codec(clock_msg, clock_of),
    graph.SHIP_STATE: Codec(ship_state_msg, ship_state_of),
    graph.MEASUREMENT: Codec(measurement_msg, measurement_of),
    graph.GNSS_FIX: Codec(fix_msg, fix_of),
    graph.GNSS_IMU: Codec(imu_msg, imu_of),
    graph.OBSERVER_STATE: Codec(observer_state_msg, observer_state_of),
    graph.REFERENCE: Codec(reference_msg, reference_of),
    graph.WRENCH: Codec(wrench_value_msg, wrench_value_of),
    graph.TUG_COMMAND: Codec(command_msg, command_of),
    graph.ALLOCATION_STATUS: Codec(allocation_msg, allocation_of),
    graph.TUG_STATUS: Codec(tug_status_msg, tug_status_of),
    graph.TUG_REPORT: Codec(report_msg, report_of),
    graph.CONSEQUENCE: Codec(consequence_msg, consequence_of),
}


def codec(topic: str) -> Codec:
    """The codec of a data topic of the graph (tug_i/report: the report's); KeyError naming it."""
    try:
        return CODECS[graph.base_topic(topic)]
    except KeyError:
        raise KeyError(f'{topic}: no codec (tugdp_ros.codecs.CODECS holds the data topics of the graph)') from None


def watchdog_msg(t_ns: int, node: str, topic: str, stale: bool, age_s: float, limit_s: float) -> DiagnosticArray:
    """/diagnostics off the lockstep: node's watchdog of topic went stale (WARN: silent for
    age_s, over limit_s of the steady clock) or is back (OK: it was silent for age_s).
    Stamped with the last step the node admitted (sim time: the plant may be what stalled)."""
    text = (f'stale: no message for {age_s * 1e3:.0f} ms (limit {limit_s * 1e3:.0f} ms)' if stale else
            f'back after {age_s * 1e3:.0f} ms without a message (limit {limit_s * 1e3:.0f} ms)')
    status = DiagnosticStatus(level=bytes([WARN if stale else OK]), name=f'{node}: {topic}', hardware_id=node,
                              message=text, values=[KeyValue(key='topic', value=topic),
                                                    KeyValue(key='age_ms', value=repr(age_s * 1e3)),
                                                    KeyValue(key='limit_ms', value=repr(limit_s * 1e3))])
    return DiagnosticArray(header=header(t_ns, ''), status=[status])
