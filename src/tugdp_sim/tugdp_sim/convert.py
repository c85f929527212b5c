"""The scene's messages (the data topics' are tugdp_ros.codecs', the control plane's tugdp_ros.control's)."""
from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64
from visualization_msgs.msg import Marker, MarkerArray

from tugdp_core import frames, graph
from tugdp_core.scene import Scene, Shape, tracking_error
from tugdp_msgs.msg import ObserverState, Reference, ShipState, TugCommand, TugStatus
from tugdp_ros.convert import header

MARKER_TYPES = {'line_strip': Marker.LINE_STRIP, 'arrow': Marker.ARROW, 'cube': Marker.CUBE}


def set_pose(pose: Pose, eta: Any) -> Pose:
    """Set a Pose in place to that of base_link in map (ENU, FLU) for eta = [N (m), E (m), psi (rad)]
    in map_ned; return it."""
    p, q = frames.pose_enu(np.asarray(eta, dtype=float))
    pose.position.x, pose.position.y, pose.position.z = float(p[0]), float(p[1]), float(p[2])
    o = pose.orientation
    o.x, o.y, o.z, o.w = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    return pose


def set_stamp_ns(h: Any, t_ns: int) -> None:
    h.stamp.sec, h.stamp.nanosec = divmod(t_ns, 1_000_000_000)


def set_odometry(odom: Odometry, t_ns: int, eta: Any, nu: Any) -> Odometry:
    """Set a nav_msgs/Odometry in place: stamp t_ns, pose eta (NED) in map, body velocity nu
    (FRD) as the twist in its child frame (FLU), as Odometry defines it. Covariances 0 (not
    estimated). Return it."""
    set_stamp_ns(odom.header, t_ns)
    set_pose(odom.pose.pose, eta)
    linear, angular = frames.twist_flu(np.asarray(nu, dtype=float))
    tw = odom.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = (float(e) for e in linear)
    tw.angular.x, tw.angular.y, tw.angular.z = (float(e) for e in angular)
    return odom


def marker_msg(t_ns: int, shape: Shape) -> Marker:
    """A scene shape as a Marker in map: ADD, lifetime 0 (until replaced)."""
    m = Marker(header=header(t_ns, frames.FRAME_MAP_ENU), ns=shape.ns, id=shape.id, type=MARKER_TYPES[shape.kind],
               action=Marker.ADD)
    m.points = [Point() for _ in shape.points]
    return set_marker(m, t_ns, shape)


def set_marker(m: Marker, t_ns: int, shape: Shape) -> Marker:
    """Set a Marker of the same shape (ns, id, kind, number of points) in place to `shape` at t_ns."""
    if (m.ns, m.id, len(m.points)) != (shape.ns, shape.id, len(shape.points)):
        raise ValueError(f'marker {m.ns}/{m.id} with {len(m.points)} points is not shape {shape.ns}/{shape.id}')
    set_stamp_ns(m.header, t_ns)
    pos, q = m.pose.position, m.pose.orientation
    pos.x, pos.y, pos.z = (float(e) for e in shape.position)
    q.x, q.y, q.z, q.w = (float(e) for e in shape.orientation)
    m.scale.x, m.scale.y, m.scale.z = (float(e) for e in shape.scale)
    c = m.color
    c.r, c.g, c.b, c.a = shape.rgba
    for point, xyz in zip(m.points, shape.points, strict=True):
        point.x, point.y, point.z = float(xyz[0]), float(xyz[1]), float(xyz[2])
    return m


class SceneMessages:
    """The scene topics' messages of a run, built at the first scene step and then updated in
    place (building a Marker costs tens of microseconds, setting its pose a few): serialise
    what `update` returns before the next update."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.truth = Odometry(header=header(0, frames.FRAME_MAP_ENU), child_frame_id=frames.FRAME_BODY_FLU)
        self.estimate = Odometry(header=header(0, frames.FRAME_MAP_ENU),
                                 child_frame_id=frames.FRAME_BODY_FLU_ESTIMATE)
        self.reference = PoseStamped(header=header(0, frames.FRAME_MAP_ENU))
        self.markers: MarkerArray | None = None
        self.errors = [Float64() for _ in graph.SCENE_ERROR]

    def update(self, t_ns: int, state: ShipState, est: ObserverState, ref: Reference, status: TugStatus,
               command: TugCommand) -> list[tuple[str, Any]]:
        """The scene topics of step t_k (ns) from that step's messages, in graph.AT_SCENE_RATE's
        order: truth and estimate odometry, the reference pose, the markers."""
        shapes = self.scene.shapes(np.asarray(state.eta, dtype=float), np.asarray(est.eta_hat, dtype=float),
                                   np.asarray(ref.eta_d, dtype=float), np.asarray(status.force_delivered, dtype=float),
                                   np.asarray(command.force, dtype=float), np.asarray(status.available, dtype=bool))
        if self.markers is None:
            self.markers = MarkerArray(markers=[marker_msg(t_ns, sh) for sh in shapes])
        else:
            for m, sh in zip(self.markers.markers, shapes, strict=True):
                set_marker(m, t_ns, sh)
        set_stamp_ns(self.reference.header, t_ns)
        set_pose(self.reference.pose, ref.eta_d)
        for msg, value in zip(self.errors, tracking_error(state.eta, ref.eta_d), strict=True):
            msg.data = value
        return [(graph.SCENE_TRUTH, set_odometry(self.truth, t_ns, state.eta, state.nu)),
                (graph.SCENE_ESTIMATE, set_odometry(self.estimate, t_ns, est.eta_hat, est.nu_hat)),
                (graph.SCENE_REFERENCE, self.reference), (graph.SCENE_MARKERS, self.markers),
                *zip(graph.SCENE_ERROR, self.errors, strict=True)]
