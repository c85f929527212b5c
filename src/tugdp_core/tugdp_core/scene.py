"""The scene RViz and Foxglove draw, as plain geometry in map (ENU): the hull at the true
pose, the estimate as a ghost, the reference, berth B, and each tug at its contact point
with an arrow of its delivered force, coloured by saturation. No rclpy: tugdp_sim.convert
turns the shapes into visualization_msgs/Marker.

Every shape has a stable namespace and id (a tug's id is its index), so a tool replaces
the previous one in place. The scene is published at scene.rate_hz of sim time only (on the
steps k that are multiples of the divider, and on the last step), never on the lockstep chain.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core import build as core
from tugdp_core.frames import body_to_flu, body_to_map, pose_enu, quaternion_z, yaw_enu
from tugdp_core.maths import Vec, ssa
from tugdp_core.spec import Values
from tugdp_core.stage import StageConfig, key
from tugdp_core.tugs import TugConfig

HULL_LENGTH_M = 2.05  # model ship length over all (m), Kim & Jang 2012
HULL_BEAM_M = 0.4  # beam (m), assumed (the tug contact points sit at y = +-0.2 m)
ARROW_M_PER_N = 2.0  # drawn arrow length per newton of delivered force (m/N): f_max 0.5 N is 1 m
SATURATED_SHARE = 0.95  # delivered or commanded force at or above this share of f_max: saturated
LINE_M = 0.03  # outline line width (m)
TUG_SIZE_M = (0.3, 0.14, 0.1)  # a tug's box: length, beam, height (m)
TUG_GAP_M = 0.02  # between a tug's bow and its contact point (m)

# RGBA colours (0..1)
TRUTH_RGBA = (0.12, 0.47, 0.71, 1.0)
GHOST_RGBA = (1.0, 0.5, 0.05, 0.35)  # the estimate: transparent
REFERENCE_RGBA = (0.5, 0.5, 0.5, 0.7)
BERTH_RGBA = (0.17, 0.63, 0.17, 1.0)
TUG_RGBA = (0.25, 0.25, 0.25, 1.0)
FORCE_RGBA = (0.17, 0.63, 0.17, 1.0)  # pushing within its limit
SATURATED_RGBA = (0.84, 0.15, 0.16, 1.0)  # at its limit
LOST_RGBA = (0.6, 0.6, 0.6, 0.5)  # not available (tugs/status)

# Namespaces: one shape each, tugs one per tug (id = tug index, 0-based)
NS_TRUTH, NS_ESTIMATE, NS_REFERENCE, NS_BERTH, NS_TUG, NS_FORCE = (
    'hull', 'estimate', 'reference', 'berth', 'tug', 'tug_force')


def hull_outline() -> tuple[Vec, Vec]:
    """Closed hull outline (x forward, y starboard) in base_link_frd (m): a pointed bow from
    0.6 L/2 forward, a square stern."""
    half_l, half_b = HULL_LENGTH_M / 2.0, HULL_BEAM_M / 2.0
    x = np.array([half_l, 0.6 * half_l, -half_l, -half_l, 0.6 * half_l, half_l])
    y = np.array([0.0, half_b, half_b, -half_b, -half_b, 0.0])
    return x, y


@dataclass(frozen=True)
class Shape:
    """One marker: what it is, where (map, ENU), its size and colour."""

    ns: str
    id: int
    kind: str  # 'line_strip' (points in the shape's frame), 'arrow' (two points in map), 'cube'
    position: Vec  # (m), map
    orientation: Vec  # quaternion [x, y, z, w]
    scale: Vec  # line width; arrow shaft, head diameter, head length; box size (m)
    rgba: tuple[float, float, float, float]
    points: Vec  # n x 3 (m); empty for a cube


@dataclass(frozen=True)
class Scene:
    """The scene's fixed parts (tugs, berth) and its rate."""

    tugs: TugConfig
    target: Vec  # berth B [N (m), E (m), psi (rad)], map_ned
    divider: int  # control steps between two scenes; 0 = no scene
    last_step: int  # N, the run's last step (always drawn when there is a scene)

    def publishes(self, k: int) -> bool:
        """Whether step k has a scene."""
        return self.divider > 0 and (k % self.divider == 0 or k == self.last_step)

    def count(self) -> int:
        """Scenes in a run of steps 0..N."""
        if self.divider == 0:
            return 0
        return self.last_step // self.divider + 1 + (1 if self.last_step % self.divider else 0)

    def outline(self, ns: str, eta: Vec, rgba: tuple[float, float, float, float]) -> Shape:
        """The hull outline at pose eta (NED): its pose is the body's (as an Odometry gives it),
        its points in base_link (FLU)."""
        position, orientation = pose_enu(eta)
        return Shape(ns, 0, 'line_strip', position, orientation, np.array([LINE_M, 0.0, 0.0]), rgba,
                     body_to_flu(*hull_outline()))

    def shapes(self, eta: Vec, eta_hat: Vec, eta_d: Vec, f_delivered: Vec, f_command: Vec,
               available: np.ndarray) -> list[Shape]:
        """The scene of one step: true pose eta, estimate eta_hat, reference eta_d (NED); per tug
        the force delivered over the last period and the one commanded (N), and whether it is
        available. Any number of tugs: the arrays have one entry per tug of `tugs`."""
        n = self.tugs.n
        f_delivered, f_command = np.asarray(f_delivered, dtype=float), np.asarray(f_command, dtype=float)
        available = np.asarray(available, dtype=bool)
        for name, arr in (('force_delivered', f_delivered), ('force', f_command), ('available', available)):
            if arr.shape != (n,):
                raise ValueError(f'scene: {name} has {arr.size} entries for {n} tugs')
        out = [self.outline(NS_TRUTH, eta, TRUTH_RGBA), self.outline(NS_ESTIMATE, eta_hat, GHOST_RGBA),
               self.outline(NS_REFERENCE, eta_d, REFERENCE_RGBA), self.outline(NS_BERTH, self.target, BERTH_RGBA)]
        contact = body_to_map(eta, self.tugs.contact_x, self.tugs.contact_y)
        heading = yaw_enu(float(eta[2]))
        identity = quaternion_z(0.0)
        for i in range(n):
            a = float(self.tugs.push_angle[i])
            yaw = heading - a  # the push direction in map: FRD angle a from x towards starboard is -a in FLU
            d = np.array([math.cos(yaw), math.sin(yaw), 0.0])
            box_centre = contact[i] - d * (TUG_SIZE_M[0] / 2.0 + TUG_GAP_M)  # outside the hull, behind its push
            out.append(Shape(NS_TUG, i, 'cube', box_centre, quaternion_z(yaw), np.array(TUG_SIZE_M),
                             TUG_RGBA if available[i] else LOST_RGBA, np.zeros((0, 3))))
            tip = contact[i] + d * ARROW_M_PER_N * float(f_delivered[i])
            out.append(Shape(NS_FORCE, i, 'arrow', np.zeros(3), identity, np.array([0.04, 0.08, 0.08]),
                             self.force_colour(i, float(f_delivered[i]), float(f_command[i]), bool(available[i])),
                             np.vstack([contact[i], tip])))
        return out

    def force_colour(self, i: int, delivered: float, commanded: float,
                     available: bool) -> tuple[float, float, float, float]:
        """Tug i's arrow colour: grey when lost, red when delivered or commanded force is at
        SATURATED_SHARE of its f_max or more, else green."""
        if not available:
            return LOST_RGBA
        return SATURATED_RGBA if max(delivered, commanded) >= SATURATED_SHARE * float(self.tugs.f_max[i]) \
            else FORCE_RGBA


def tracking_error(eta: Vec, eta_d: Vec) -> tuple[float, float, float, float]:
    """The truth's error against the reference (graph.SCENE_ERROR's order): |p - p_d| (m),
    north and east (m), heading psi - psi_d (rad, ssa). eta, eta_d: [N, E, psi], map_ned."""
    north, east = float(eta[0] - eta_d[0]), float(eta[1] - eta_d[1])
    return math.hypot(north, east), north, east, ssa(float(eta[2] - eta_d[2]))


@dataclass(frozen=True)
class SceneConfig(StageConfig):
    """What the scene draws: the tugs, berth B, at scene.rate_hz over the run."""

    fleet: core.Fleet
    timing: core.Timing
    target_xy_m: Vec = key('ship.target_xy_m')
    target_psi_deg: float = key('ship.target_psi_deg')
    rate_hz: float = key('scene.rate_hz')  # 0: no scene


def from_config(c: SceneConfig) -> Scene:
    target = core.pose(c.target_xy_m, c.target_psi_deg)
    every = 0 if c.rate_hz == 0.0 else core.rate_divider(c.rate_hz, c.timing.h, 'scene.rate_hz')
    return Scene(tugs=c.fleet.tugs(), target=target, divider=every, last_step=c.timing.steps)


def from_values(v: Values) -> Scene:
    """The scene from scenario values (keys of tugdp_core.spec)."""
    return from_config(SceneConfig.from_values(v))
