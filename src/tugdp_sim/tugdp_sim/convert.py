"""Messages of the plant and the sensors, from and to the cores' arrays (tools import these)."""
from __future__ import annotations

from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from tugdp_core import frames, graph
from tugdp_core.maths import ssa
from tugdp_core.scene import Scene, Shape
from tugdp_msgs.msg import Measurement, ObserverState, Reference, ShipState, TugCommand, TugStatus
from tugdp_ros.convert import header, time_msg
from tugdp_sim import sensors

MARKER_TYPES = {'line_strip': Marker.LINE_STRIP, 'arrow': Marker.ARROW, 'cube': Marker.CUBE}


def state_msg(t_ns: int, x: np.ndarray) -> ShipState:
    """Plant state x = [eta (heading unwrapped), nu, b, xi] as ShipState (heading wrapped)."""
    eta = x[0:3].copy()
    eta[2] = ssa(float(x[2]))
    return ShipState(header=header(t_ns, graph.FRAME_MAP), eta=eta, nu=x[3:6], b=x[6:9], eta_w=x[12:15],
                     xi=x[9:15], psi_unwrapped=float(x[2]))


def diagnostics_msg(t_ns: int, steps: int, expected: int, missed: int, stale: int, wall_s: float) -> DiagnosticArray:
    """The run's outcome, published once at the end: recorded, so a bag tells its own story."""
    ok = steps == expected and missed == 0
    values = {'steps': steps, 'steps_expected': expected, 'missed_deadlines': missed, 'stale_commands': stale,
              'wall_time_s': repr(wall_s)}
    st = DiagnosticStatus(level=DiagnosticStatus.OK if ok else DiagnosticStatus.WARN, name='tugdp/plant',
                          message='run complete' if ok else f'{missed} missed deadlines, {steps}/{expected} steps',
                          hardware_id='simulation', values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    return DiagnosticArray(header=header(t_ns, graph.FRAME_MAP), status=[st])


def tug_status_msg(t_ns: int, available: np.ndarray, f_max: np.ndarray, f_delivered: np.ndarray,
                   B: np.ndarray) -> TugStatus:
    """Which tugs push and each one's limit now (N, 0 for a tug that does not push), and what
    each delivered over the last period (N) with its wrench B f (N, N, N m; body FRD)."""
    return TugStatus(header=header(t_ns, graph.FRAME_BODY), available=available.tolist(), f_max=f_max,
                     force_delivered=f_delivered, tau_delivered=B @ f_delivered)


def clock_msg(t_ns: int) -> Clock:
    return Clock(clock=time_msg(t_ns))


def measurement_msg(t_ns: int, m: sensors.Measurement) -> Measurement:
    return Measurement(header=header(t_ns, graph.FRAME_MAP), y=m.y, position_valid=bool(m.position_valid),
                       heading_valid=bool(m.heading_valid))


def pose_msg(eta: Any) -> Pose:
    """Pose of base_link in map (ENU, FLU) of eta = [N (m), E (m), psi (rad)] in map_ned."""
    p, q = frames.pose_enu(np.asarray(eta, dtype=float))
    return Pose(position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                orientation=Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))


def odometry_msg(t_ns: int, child_frame: str, eta: Any, nu: Any) -> Odometry:
    """nav_msgs/Odometry in map of pose eta (NED) and body velocity nu (FRD): the twist in
    child_frame (FLU), as Odometry defines it. Covariances 0 (not estimated)."""
    odom = Odometry(header=header(t_ns, frames.FRAME_MAP_ENU), child_frame_id=child_frame)
    odom.pose.pose = pose_msg(eta)
    linear, angular = frames.twist_flu(np.asarray(nu, dtype=float))
    tw = odom.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = (float(e) for e in linear)
    tw.angular.x, tw.angular.y, tw.angular.z = (float(e) for e in angular)
    return odom


def marker_msg(t_ns: int, shape: Shape) -> Marker:
    """A scene shape as a Marker in map: ADD, lifetime 0 (until replaced)."""
    m = Marker(header=header(t_ns, frames.FRAME_MAP_ENU), ns=shape.ns, id=shape.id, type=MARKER_TYPES[shape.kind],
               action=Marker.ADD)
    m.pose.position = Point(x=float(shape.position[0]), y=float(shape.position[1]), z=float(shape.position[2]))
    q = shape.orientation
    m.pose.orientation = Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))
    m.scale.x, m.scale.y, m.scale.z = (float(e) for e in shape.scale)
    m.color = ColorRGBA(r=shape.rgba[0], g=shape.rgba[1], b=shape.rgba[2], a=shape.rgba[3])
    m.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in shape.points]
    return m


def scene_msgs(t_ns: int, scene: Scene, state: ShipState, est: ObserverState, ref: Reference, status: TugStatus,
               command: TugCommand) -> list[tuple[str, Any]]:
    """The scene topics of step t_k (ns) from that step's messages, in the scene node's publish
    order: truth and estimate odometry, the reference pose, the markers."""
    ref_pose = PoseStamped(header=header(t_ns, frames.FRAME_MAP_ENU), pose=pose_msg(ref.eta_d))
    shapes = scene.shapes(np.asarray(state.eta, dtype=float), np.asarray(est.eta_hat, dtype=float),
                          np.asarray(ref.eta_d, dtype=float), np.asarray(status.force_delivered, dtype=float),
                          np.asarray(command.force, dtype=float), np.asarray(status.available, dtype=bool))
    return [(graph.SCENE_TRUTH, odometry_msg(t_ns, frames.FRAME_BODY_FLU, state.eta, state.nu)),
            (graph.SCENE_ESTIMATE, odometry_msg(t_ns, frames.FRAME_BODY_FLU_ESTIMATE, est.eta_hat, est.nu_hat)),
            (graph.SCENE_REFERENCE, ref_pose),
            (graph.SCENE_MARKERS, MarkerArray(markers=[marker_msg(t_ns, sh) for sh in shapes]))]
