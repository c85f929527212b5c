"""The ROS tools' view (REP-103/105): NED/FRD to ENU/FLU against rotations built here from the
frames' definitions, and the scene's messages (frames, namespaces and ids, poses equal to the
odometries, arrows proportional to the delivered force, colours by saturation, the rate)."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from tugdp_core import frames, graph, scenario
from tugdp_core import scene as scene_core
from tugdp_core.maths import ssa
from tugdp_core.tugs import TugConfig
from tugdp_sim import bundled

RNG = np.random.default_rng(103)
# Axes of each frame written in the other's coordinates, from REP-103's definitions:
# NED x north, y east, z down; ENU x east, y north, z up; FRD x forward, y starboard, z down; FLU y port, z up.
NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # v_enu = NED_TO_ENU v_ned
FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])  # v_flu = FRD_TO_FLU v_frd


def rot_ned_frd(psi: float) -> np.ndarray:
    """Body FRD -> NED for heading psi (rad from north towards east, about z down)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def quat_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion [x, y, z, w] (Hamilton)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def headings(n: int = 50) -> list[float]:
    return [0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 3 * math.pi, *RNG.uniform(-10, 10, n)]


@pytest.mark.parametrize('psi', headings())
def test_orientation_is_the_ned_rotation_seen_in_enu_and_flu(psi: float) -> None:
    """R_map<-base_link = NED_TO_ENU R_ned<-frd(psi) FLU_TO_FRD, a proper rotation about z, w >= 0."""
    eta = np.array([RNG.normal(), RNG.normal(), psi])
    position, q = frames.pose_enu(eta)
    assert np.allclose(position, [eta[1], eta[0], 0.0])
    expected = NED_TO_ENU @ rot_ned_frd(psi) @ FRD_TO_FLU.T
    assert np.allclose(quat_matrix(q), expected, atol=1e-12)
    assert np.linalg.norm(q) == pytest.approx(1.0) and q[3] >= 0.0 and q[0] == q[1] == 0.0
    yaw = 2.0 * math.atan2(q[2], q[3])
    assert -math.pi <= frames.yaw_enu(psi) < math.pi
    assert ssa(math.pi / 2 - yaw) == pytest.approx(ssa(psi), abs=1e-12)  # round trip to the NED heading


@pytest.mark.parametrize('psi_deg, bow_enu, starboard_enu', [
    (0.0, (0.0, 1.0), (1.0, 0.0)),  # facing north: bow north, starboard east
    (90.0, (1.0, 0.0), (0.0, -1.0)),  # facing east: starboard south
    (180.0, (0.0, -1.0), (-1.0, 0.0)),
    (-90.0, (-1.0, 0.0), (0.0, 1.0)),  # facing west: starboard north
])
def test_bow_and_starboard_points_land_where_the_compass_says(psi_deg: float, bow_enu: tuple,
                                                              starboard_enu: tuple) -> None:
    eta = np.array([3.0, -2.0, math.radians(psi_deg)])  # 3 m north, 2 m west
    pts = frames.body_to_map(eta, np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    origin = np.array([-2.0, 3.0, 0.0])  # (x east, y north)
    assert np.allclose(pts[0] - origin, [*bow_enu, 0.0], atol=1e-12)
    assert np.allclose(pts[1] - origin, [*starboard_enu, 0.0], atol=1e-12)
    # the same points through base_link: the marker's pose applied to its FLU points
    position, q = frames.pose_enu(eta)
    flu = frames.body_to_flu(np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    assert np.allclose((quat_matrix(q) @ flu.T).T + position, pts, atol=1e-12)


@pytest.mark.parametrize('psi', headings(20))
def test_twist_is_the_body_velocity_in_flu_and_moves_the_pose_as_in_ned(psi: float) -> None:
    nu = RNG.normal(size=3)
    linear, angular = frames.twist_flu(nu)
    assert np.allclose(linear, FRD_TO_FLU @ np.array([nu[0], nu[1], 0.0]))
    assert np.allclose(angular, FRD_TO_FLU @ np.array([0.0, 0.0, nu[2]]))
    # velocity in the world: NED eta_dot = R(psi) nu, seen in ENU, equals the FLU twist rotated into map
    _, q = frames.pose_enu(np.array([0.0, 0.0, psi]))
    v_ned = rot_ned_frd(psi) @ np.array([nu[0], nu[1], 0.0])
    assert np.allclose(quat_matrix(q) @ linear, NED_TO_ENU @ v_ned, atol=1e-12)
    # yaw rate: the ENU yaw of a pose psi + r dt, differentiated
    dt = 1e-6
    d_yaw = ssa(frames.yaw_enu(psi + nu[2] * dt) - frames.yaw_enu(psi)) / dt
    assert d_yaw == pytest.approx(angular[2], rel=1e-6, abs=1e-9)


# --- the scene's messages ------------------------------------------------------------------

SIX_TUGS = TugConfig(contact_x=np.array([-0.7, -0.7, 0.7, 0.7, 0.0, 0.0]),
                     contact_y=np.array([-0.2, 0.2, -0.2, 0.2, -0.2, 0.2]),
                     push_angle=np.radians([45.0, -45.0, 135.0, -135.0, 90.0, -90.0]),
                     f_max=np.array([0.5, 0.5, 0.5, 0.5, 0.3, 0.3]))


def step_messages(tugs: TugConfig, f_delivered: np.ndarray, f_command: np.ndarray, available: np.ndarray,
                  t_ns: int = 12_500_000_000) -> dict:
    """One step's input messages, built by the nodes' own converters."""
    from tugdp_core import values as v
    from tugdp_ros import codecs
    eta = np.array([4.0, 2.5, math.radians(200.0)])  # unwrapped heading beyond pi
    state = v.ShipState(eta, np.array([0.1, -0.02, 0.003]), np.zeros(3), np.zeros(6), np.zeros(3))
    est = v.ObserverState(np.array([4.01, 2.49, math.radians(-161.0)]), np.array([0.09, -0.01, 0.002]), np.zeros(3),
                          np.zeros(6), np.zeros(3), True, False, 0, 0.0)
    ref = v.Reference(np.array([4.2, 2.6, math.radians(-150.0)]), np.zeros(3), np.zeros(3))
    status = v.TugStatus(available, np.where(available, tugs.f_max, 0.0), f_delivered, tugs.B @ f_delivered,
                         np.zeros(tugs.n, dtype=np.uint8), available, ~available)
    command = v.TugCommand(f_command, available, tugs.push_angle, tugs.contact_x, tugs.contact_y)
    return {
        'state': codecs.ship_state_msg(t_ns, state),
        'est': codecs.observer_state_msg(t_ns, est),
        'ref': codecs.reference_msg(t_ns, ref),
        'status': codecs.tug_status_msg(t_ns, status),
        'command': codecs.command_msg(t_ns, command),
    }


def scene_of(tugs: TugConfig, **kw: np.ndarray) -> tuple[scene_core.Scene, dict, dict]:
    from tugdp_sim import convert as sim_convert
    n = tugs.n
    args = {'f_delivered': np.linspace(0.05, 0.25, n), 'f_command': np.linspace(0.05, 0.25, n),
            'available': np.ones(n, dtype=bool), **kw}
    sc = scene_core.Scene(tugs=tugs, target=np.array([10.0, 10.0, 0.0]), divider=5, last_step=1000)
    inputs = step_messages(tugs, **args)
    out = dict(sim_convert.SceneMessages(sc).update(12_500_000_000, inputs['state'], inputs['est'], inputs['ref'],
                                                    inputs['status'], inputs['command']))
    return sc, inputs, out


def pose_of(pose) -> tuple[np.ndarray, np.ndarray]:
    p, q = pose.position, pose.orientation
    return np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w])


def test_scene_messages_are_in_map_with_stable_namespaces_ids_and_stamps() -> None:
    from visualization_msgs.msg import Marker
    for tugs in (SIX_TUGS, scenario_tugs()):
        _, _, out = scene_of(tugs, f_delivered=np.full(tugs.n, 0.1), f_command=np.full(tugs.n, 0.1))
        assert list(out) == list(graph.AT_SCENE_RATE)
        truth, est = out[graph.SCENE_TRUTH], out[graph.SCENE_ESTIMATE]
        assert (truth.header.frame_id, truth.child_frame_id) == (frames.FRAME_MAP_ENU, frames.FRAME_BODY_FLU)
        assert (est.header.frame_id, est.child_frame_id) == (frames.FRAME_MAP_ENU, frames.FRAME_BODY_FLU_ESTIMATE)
        assert out[graph.SCENE_REFERENCE].header.frame_id == frames.FRAME_MAP_ENU
        markers = out[graph.SCENE_MARKERS].markers
        keys = [(m.ns, m.id) for m in markers]
        assert len(keys) == len(set(keys))
        assert set(keys) == {('hull', 0), ('estimate', 0), ('reference', 0), ('berth', 0),
                             *(('tug', i) for i in range(tugs.n)), *(('tug_force', i) for i in range(tugs.n))}
        for m in markers:
            assert m.header.frame_id == frames.FRAME_MAP_ENU and m.action == Marker.ADD
            assert (m.header.stamp.sec, m.header.stamp.nanosec) == (12, 500_000_000)
            assert (m.lifetime.sec, m.lifetime.nanosec) == (0, 0) and not m.frame_locked
        for msg in (truth, est, out[graph.SCENE_REFERENCE]):
            assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 500_000_000)


def scenario_tugs() -> TugConfig:
    from tugdp_core import build
    return build.tugs(bundled.load('paper'))


def test_hull_ghost_reference_and_berth_sit_at_their_poses() -> None:
    _, inputs, out = scene_of(SIX_TUGS)
    markers = {m.ns: m for m in out[graph.SCENE_MARKERS].markers if m.id == 0}
    for ns, odom_pose in (('hull', out[graph.SCENE_TRUTH].pose.pose), ('estimate', out[graph.SCENE_ESTIMATE].pose.pose),
                          ('reference', out[graph.SCENE_REFERENCE].pose)):
        assert pose_of(markers[ns].pose)[0].tolist() == pose_of(odom_pose)[0].tolist(), ns
        assert pose_of(markers[ns].pose)[1].tolist() == pose_of(odom_pose)[1].tolist(), ns
    assert markers['estimate'].color.a < 0.5 < markers['hull'].color.a  # the estimate is a ghost
    # the truth odometry is the ship's state, the estimate the observer's, in ENU
    eta, eta_hat = np.asarray(inputs['state'].eta), np.asarray(inputs['est'].eta_hat)
    for odom, pose in ((out[graph.SCENE_TRUTH], eta), (out[graph.SCENE_ESTIMATE], eta_hat)):
        p, q = pose_of(odom.pose.pose)
        assert np.allclose(p, [pose[1], pose[0], 0.0])
        assert np.allclose(quat_matrix(q), NED_TO_ENU @ rot_ned_frd(pose[2]) @ FRD_TO_FLU.T)
    lin = out[graph.SCENE_TRUTH].twist.twist.linear
    assert [lin.x, lin.y] == [inputs['state'].nu[0], -inputs['state'].nu[1]]
    assert out[graph.SCENE_TRUTH].twist.twist.angular.z == -inputs['state'].nu[2]
    p, q = pose_of(markers['berth'].pose)
    assert np.allclose(p, [10.0, 10.0, 0.0]) and np.allclose(quat_matrix(q), NED_TO_ENU @ FRD_TO_FLU.T)
    # the hull's points are the 2.05 m outline in base_link: bow 1.025 m ahead of the pose
    pts = np.array([[pt.x, pt.y, pt.z] for pt in markers['hull'].points])
    bow = (quat_matrix(q := pose_of(markers['hull'].pose)[1]) @ pts[0]) + pose_of(markers['hull'].pose)[0]
    ahead = NED_TO_ENU @ rot_ned_frd(eta[2]) @ np.array([scene_core.HULL_LENGTH_M / 2, 0.0, 0.0])
    assert np.allclose(bow, np.array([eta[1], eta[0], 0.0]) + ahead)
    assert np.allclose(pts[0], pts[-1])  # closed
    assert np.ptp(pts[:, 0]) == pytest.approx(scene_core.HULL_LENGTH_M)
    assert np.ptp(pts[:, 1]) == pytest.approx(scene_core.HULL_BEAM_M)


def test_tug_arrows_start_at_the_contact_points_along_the_push_with_length_proportional_to_delivered_force() -> None:
    delivered = np.array([0.0, 0.1, 0.2, 0.3, 0.05, 0.25])
    _, inputs, out = scene_of(SIX_TUGS, f_delivered=delivered, f_command=np.full(6, 0.1))
    eta = np.asarray(inputs['state'].eta)
    arrows = {m.id: m for m in out[graph.SCENE_MARKERS].markers if m.ns == 'tug_force'}
    lengths = []
    for i, m in arrows.items():
        start, end = (np.array([pt.x, pt.y, pt.z]) for pt in m.points)
        contact_ned = np.array([eta[0], eta[1], 0.0]) + rot_ned_frd(eta[2]) @ np.array(
            [SIX_TUGS.contact_x[i], SIX_TUGS.contact_y[i], 0.0])
        assert np.allclose(start, NED_TO_ENU @ contact_ned)
        lengths.append(np.linalg.norm(end - start))
        if delivered[i] > 0:
            a = SIX_TUGS.push_angle[i]
            push_ned = rot_ned_frd(eta[2]) @ np.array([math.cos(a), math.sin(a), 0.0])
            assert np.allclose((end - start) / lengths[-1], NED_TO_ENU @ push_ned)
    assert np.allclose(lengths, scene_core.ARROW_M_PER_N * delivered)
    # the tug's box sits outside the hull: behind the contact point, against the push
    boxes = {m.id: m for m in out[graph.SCENE_MARKERS].markers if m.ns == 'tug'}
    for i, m in boxes.items():
        arrow_start = np.array([arrows[i].points[0].x, arrows[i].points[0].y, 0.0])
        centre = pose_of(m.pose)[0]
        assert np.linalg.norm(centre - arrow_start) == pytest.approx(scene_core.TUG_SIZE_M[0] / 2
                                                                     + scene_core.TUG_GAP_M)


def test_arrow_colours_follow_saturation_of_delivered_or_commanded_force() -> None:
    f_max = SIX_TUGS.f_max
    delivered = np.array([0.5, 0.1, 0.1, 0.2, 0.29, 0.0])  # tug 0 at f_max
    commanded = np.array([0.5, 0.49, 0.1, 0.2, 0.1, 0.3])  # tug 1 commanded near f_max; tug 5 lost
    available = np.array([True, True, True, True, True, False])
    _, _, out = scene_of(SIX_TUGS, f_delivered=delivered, f_command=commanded, available=available)
    colour = {m.id: (m.color.r, m.color.g, m.color.b, m.color.a) for m in out[graph.SCENE_MARKERS].markers
              if m.ns == 'tug_force'}
    share = np.maximum(delivered, commanded) / f_max
    red = np.float32(scene_core.SATURATED_RGBA)
    for i in range(SIX_TUGS.n):
        got = np.array(colour[i], dtype=np.float32)
        if not available[i]:
            assert np.allclose(got, scene_core.LOST_RGBA)
        elif share[i] >= scene_core.SATURATED_SHARE:
            assert np.allclose(got, red), i
        else:
            assert np.allclose(got, scene_core.FORCE_RGBA), i
    assert {i for i in range(6) if np.allclose(colour[i], red)} == {0, 1, 4}  # 0.29 of 0.3 is 97 %


def test_a_scene_with_the_wrong_number_of_tugs_names_the_array() -> None:
    sc = scene_core.Scene(tugs=SIX_TUGS, target=np.zeros(3), divider=1, last_step=10)
    with pytest.raises(ValueError, match='force_delivered has 4 entries for 6 tugs'):
        sc.shapes(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(4), np.zeros(6), np.ones(6, dtype=bool))


# --- the rate -----------------------------------------------------------------------------------

@pytest.mark.parametrize('rate, duration, expected', [(2.0, 1500.0, 3001), (2.0, 20.3, 42), (10.0, 1.0, 11),
                                                     (0.5, 60.0, 31), (0.0, 60.0, 0)])
def test_scene_steps_are_the_multiples_of_the_divider_and_the_last(rate: float, duration: float,
                                                                   expected: int) -> None:
    sc = bundled.load('paper').with_values(scene__rate_hz=rate, run__duration_s=duration)
    s = scene_core.from_values(sc)
    n = round(duration / 0.1)
    steps = [k for k in range(n + 1) if s.publishes(k)]
    assert len(steps) == s.count() == expected
    if expected:
        gaps = np.diff(steps)
        assert steps[0] == 0 and steps[-1] == n
        assert np.all(gaps[:-1] == round(1.0 / (rate * 0.1))) and 0 < gaps[-1] <= round(1.0 / (rate * 0.1))


def test_scene_rate_is_a_checked_scenario_key_and_old_bags_have_none(tmp_path: Path) -> None:
    sc = bundled.load('paper')
    assert sc['scene.rate_hz'] == 2.0 and sc.leaves['scene.rate_hz'].reason
    with pytest.raises(scenario.ScenarioError, match=r'scene\.rate_hz'):
        scenario.validate_cross(sc.with_values(scene__rate_hz=3.0))  # 10 Hz / 3 Hz is no integer
    with pytest.raises(scenario.ScenarioError, match=r'scene\.rate_hz'):
        sc.with_values(scene__rate_hz=-1.0)
    stored = sc.to_yaml_dict()
    del stored['scene']
    import yaml
    old = scenario.load_text(yaml.safe_dump(stored), tmp_path / 'scenario.yaml')
    assert old['scene.rate_hz'] == 0.0 and scene_core.from_values(old).count() == 0


@pytest.fixture(scope='module')
def inproc_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, list]]:
    """A 12.3 s in-process run's bag, and its messages by topic as (log time, message),
    deserialised by the independent rosbags library."""
    from rosbags.highlevel import AnyReader

    from tugdp_analysis import bagseries
    from tugdp_sim import closed_loop
    tmp = tmp_path_factory.mktemp('inproc')
    sc = bundled.load('paper').with_values(run__duration_s=12.3)
    f = tmp / 'scenario.yaml'
    f.write_text(scenario.dump(sc))
    bagseries.write_inprocess(closed_loop.simulate(sc, keep=True), tmp / 'bag', f, 0.0)
    got: dict[str, list] = {}
    with AnyReader([tmp / 'bag']) as reader:
        for conn, t, raw in reader.messages():
            got.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return tmp / 'bag', got


def test_inprocess_bag_has_the_scene_at_its_rate_stamped_on_its_steps(inproc_bag: tuple[Path, dict]) -> None:
    from tugdp_analysis import bagseries
    bag_dir, got = inproc_bag
    sc = bundled.load('paper').with_values(run__duration_s=12.3)
    expected = [k * 100_000_000 for k in range(124) if k % 5 == 0 or k == 123]
    assert len(expected) == scene_core.from_values(sc).count() == 26
    for topic in graph.AT_SCENE_RATE:
        assert [t for t, _ in got['/' + topic]] == expected, topic
    series, _ = bagseries.read_series(bag_dir)  # the series ignore the scene
    assert series['eta'].shape == (124, 3)


LAYOUT = Path(__file__).resolve().parent.parent / 'docs' / 'foxglove-layout.json'


def field(msg: object, path: str) -> object:
    """The value at a Foxglove message path's field part, e.g. 'force_delivered[3]'."""
    for part in path.split('.'):
        m = re.fullmatch(r'(\w+)(?:\[(\d+)\])?', part)
        assert m, path
        msg = getattr(msg, m[1])
        if m[2] is not None:
            msg = msg[int(m[2])]  # type: ignore[index]
    return msg


def test_the_foxglove_layout_uses_topics_and_fields_of_a_recorded_bag(inproc_bag: tuple[Path, dict]) -> None:
    """Every path the layout plots resolves to a number on the bag's messages (a Foxglove math
    modifier such as .@rad2deg aside), one series per tug of the bag's fleet; its 3D panel shows
    the scene's drawable topics in map; no user script (it would run only while playing)."""
    _, got = inproc_bag
    layout = json.loads(LAYOUT.read_text())
    assert not layout['userNodes']
    plotted, tugs = 0, set()
    for panel, cfg in layout['configById'].items():
        if panel.startswith('3D!'):
            assert cfg['followTf'] == frames.FRAME_MAP_ENU
            assert set(cfg['topics']) == {'/' + t for t in graph.AT_SCENE_RATE if t not in graph.SCENE_ERROR}
        elif panel.startswith('Plot!'):
            for p in cfg['paths']:
                topic, path = p['value'].split('.', 1)
                path = re.sub(r'\.@\w+$', '', path)
                assert isinstance(field(got[topic][-1][1], path), float), p
                if m := re.fullmatch(r'(?:force_delivered|force)\[(\d+)\]', path):
                    tugs.add(int(m[1]))
                plotted += 1
    assert tugs == set(range(len(got['/tugs/status'][-1][1].force_delivered)))
    assert plotted == 2 * len(tugs) + 4  # each tug's force delivered and commanded; four errors
    panels = set(re.findall(r'"((?:3D|Plot)![\w]+)"', json.dumps(layout['layout'])))
    assert panels == set(layout['configById'])


def test_scene_messages_updated_in_place_equal_fresh_ones() -> None:
    """SceneMessages builds the messages once and updates them: after a step with other
    poses, forces and a lost tug, they serialise exactly as messages built for that step alone."""
    from rclpy.serialization import deserialize_message, serialize_message

    from tugdp_sim import convert as sim_convert
    sc = scene_core.Scene(tugs=SIX_TUGS, target=np.array([10.0, 10.0, 0.0]), divider=5, last_step=1000)
    reused = sim_convert.SceneMessages(sc)
    first = step_messages(SIX_TUGS, np.full(6, 0.1), np.full(6, 0.2), np.ones(6, dtype=bool), t_ns=0)
    reused.update(0, first['state'], first['est'], first['ref'], first['status'], first['command'])
    second = step_messages(SIX_TUGS, np.linspace(0.0, 0.3, 6), np.full(6, 0.29), np.array([1, 1, 0, 1, 1, 1], bool),
                           t_ns=500_000_000)
    second['state'].eta[:] = [1.0, -2.0, 0.7]
    second['ref'].eta_d[:] = [0.5, 0.4, -0.2]
    args = (second['state'], second['est'], second['ref'], second['status'], second['command'])
    again = reused.update(500_000_000, *args)
    fresh = sim_convert.SceneMessages(sc).update(500_000_000, *args)
    assert [t for t, _ in again] == [t for t, _ in fresh]
    # field by field (the messages' own ==, floats exactly): their CDR bytes are not comparable,
    # Fast CDR leaves the alignment padding after a string as it finds it in its buffer
    for (topic, a), (_, b) in zip(again, fresh, strict=True):
        assert a == b, topic
        sent = [deserialize_message(serialize_message(m), type(m)) for m in (a, b)]  # as sent (float32 colours)
        assert sent[0] == sent[1], topic
    assert again[0][1] != sim_convert.SceneMessages(sc).update(
        0, first['state'], first['est'], first['ref'], first['status'], first['command'])[0][1]  # the steps did differ
