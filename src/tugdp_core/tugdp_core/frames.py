"""From our frames to the ROS tools' (REP-103/105): the one place NED/FRD meets ENU/FLU.

Inside tugdp: world `map_ned` (x north, y east, z down), body `base_link_frd` (x forward,
y starboard, z down), eta = [N (m), E (m), psi (rad)], psi from north towards east (Fossen).
For RViz and Foxglove: world `map` ENU (x east, y north, z up), body `base_link` FLU (x forward,
y port, z up). Both worlds share the origin, both bodies the origin and the forward axis, so

    position  (x, y, z)_map = (E, N, -D), here (E, N, 0) in the horizontal plane;
    heading   yaw_enu = pi/2 - psi (wrapped to [-pi, pi)), from east towards north;
    body      (x, y, z)_FLU = (x, -y, -z)_FRD, so the twist [u, v, r]_FRD is
              linear (u, -v, 0) and angular (0, 0, -r) in base_link (the child frame of an Odometry).
"""
from __future__ import annotations

import math

import numpy as np

from tugdp_core.maths import Vec, ssa

FRAME_MAP_ENU = 'map'  # REP-105 world frame, ENU
FRAME_BODY_FLU = 'base_link'  # REP-103 body frame, FLU: the true ship
# The estimate's body: its own child frame, so a tool building TF from both odometries never
# gives one frame two parents' worth of poses (truth and estimate are two bodies).
FRAME_BODY_FLU_ESTIMATE = 'base_link_estimate'


def yaw_enu(psi: float) -> float:
    """ENU yaw (rad, from east towards north, in [-pi, pi)) of the NED heading psi (rad)."""
    return ssa(math.pi / 2.0 - psi)


def quaternion_z(yaw: float) -> Vec:
    """Quaternion [x, y, z, w] of a rotation by yaw (rad) about z; w >= 0 for yaw in [-pi, pi)."""
    return np.array([0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)])


def pose_enu(eta: Vec) -> tuple[Vec, Vec]:
    """Pose eta = [N (m), E (m), psi (rad)] of base_link_frd in map_ned as the position
    [x = E, y = N, z = 0] (m) of base_link in map and its orientation quaternion [x, y, z, w]."""
    return (np.array([float(eta[1]), float(eta[0]), 0.0]), quaternion_z(yaw_enu(float(eta[2]))))


def twist_flu(nu: Vec) -> tuple[Vec, Vec]:
    """Body velocity nu = [u (m/s), v (m/s), r (rad/s)] in FRD as the FLU twist: linear
    [u, -v, 0] (m/s) and angular [0, 0, -r] (rad/s), both in base_link."""
    return np.array([float(nu[0]), -float(nu[1]), 0.0]), np.array([0.0, 0.0, -float(nu[2])])


def body_to_flu(x_frd: Vec, y_frd: Vec) -> Vec:
    """Points (x forward, y starboard) (m) of base_link_frd as n x 3 points of base_link (FLU, z = 0)."""
    x, y = np.asarray(x_frd, dtype=float), np.asarray(y_frd, dtype=float)
    return np.column_stack([x, -y, np.zeros(x.shape)])


def body_to_map(eta: Vec, x_frd: Vec, y_frd: Vec) -> Vec:
    """Points (x forward, y starboard) (m) of the body at pose eta (NED) as n x 3 points in map (ENU, z = 0)."""
    position, _ = pose_enu(eta)
    a = yaw_enu(float(eta[2]))
    c, s = math.cos(a), math.sin(a)
    flu = body_to_flu(x_frd, y_frd)
    return np.column_stack([position[0] + c * flu[:, 0] - s * flu[:, 1],
                            position[1] + s * flu[:, 0] + c * flu[:, 1], np.zeros(flu.shape[0])])
