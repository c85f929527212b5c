"""A real viewer on a recorded run and on a live one: Foxglove Studio's web build (1.48) in
headless Chromium (src/tugdp_dev/tugdp_dev/viewer.py, installed on demand), with the bundled
layout (tugdp_analysis.layout, docs/foxglove-layout.json).

The `viewer` tests are out of the default suite: `scripts/tugdp test -m viewer tests/test_viewer.py`.
They open one in-process `paper` bag at the start, mid-transit and in station keeping and check
from the page and its pixels that every panel shows data; a second look with only the hull
marker drawn finds the hull where the bag's scene/odometry puts it. TUGDP_VIEWER_SAVE=1 saves the
screenshots of passing views also as docs/figures/viewer-<name>.png (all are in the tests' tmp_path).
The layout test at the top is pure and fast, and in the default suite.
"""
from __future__ import annotations

import copy
import math
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tugdp_analysis import layout, live
from tugdp_core import graph, scene

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / 'docs'
TUGDP = ROOT / 'scripts' / 'tugdp'
SAVE = os.environ.get('TUGDP_VIEWER_SAVE') == '1'

N_TUGS = 4  # the paper's fleet
DURATION_S = 900.0  # of the `paper` run: transit to about 400 s, station keeping from 600 s
TIMES = {'start': 0.0, 'transit': 250.0, 'station-keeping': 800.0}  # on the 2 Hz scene grid (s)
FLEET_TUGS = 6  # fleet-tolerant's
FLEET_DURATION_S = 300.0
FLEET_TIME_S = 250.0  # in transit
SCENE_PANEL = '3D!scene'
HULL_TOL_M = 0.04  # the hull pixels' middle against the odometry position (m; 1.8 px; 0.01 m seen)
AXIS_TOL_DEG = 2.0  # their principal axis against the odometry's yaw (deg)
LOAD_S = 300.0  # for the page to show everything asked (s; 15 to 100 s seen on 2 loaded cores)


def test_the_committed_layouts_are_the_generated_ones() -> None:
    """docs/foxglove-layout.json is layout(4), docs/foxglove-layout-6.json layout(6): regenerate
    with `python -m tugdp_analysis.layout docs`."""
    for n, name in layout.FILES.items():
        assert (DOCS / name).read_text() == layout.text(n), f'docs/{name} is not layout({n})'
    six = layout.layout(6)
    assert [p['value'] for p in six['configById']['Plot!tug_forces']['paths']] == \
        [f'/tugs/status.force_delivered[{i}]' for i in range(6)]
    assert [p['value'] for p in six['configById']['Plot!tug_commands']['paths']] == \
        [f'/tugs/command.force[{i}]' for i in range(6)]
    assert not six['userNodes']
    errors = {p['value'] for p in six['configById']['Plot!position_error']['paths']} | \
        {p['value'] for p in six['configById']['Plot!heading_error']['paths']}
    assert errors == {'/scene/error/position.data', '/scene/error/north.data', '/scene/error/east.data',
                      '/scene/error/heading.data.@rad2deg'}


def test_the_viewer_server_answers_range_requests(tmp_path: Path) -> None:
    """The app refuses a remote file without Range support: 200 with Accept-Ranges and the size,
    206 with Content-Range for a range and a suffix, 416 past the end; layouts.json serves the
    layouts by id. (No browser: pure and fast.)"""
    import json
    import urllib.error
    import urllib.request

    from tugdp_dev import viewer
    body = bytes(range(256)) * 4
    (tmp_path / 'f.mcap').write_bytes(body)

    def get(url: str, rng: str | None = None) -> tuple[int, dict[str, str], bytes]:
        req = urllib.request.Request(url, headers={'Range': rng} if rng else {})
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, dict(r.headers), r.read()
        except urllib.error.HTTPError as e:
            return e.code, dict(e.headers), b''
    with viewer.Server({'x': {'layout': 'a'}}, {'f.mcap': tmp_path / 'f.mcap'}) as srv:
        assert srv.url.startswith('http://127.0.0.1:')
        url = srv.file_url('f.mcap')
        status, headers, data = get(url)
        assert (status, headers['Accept-Ranges'], headers['Content-Length'], data) == (200, 'bytes', '1024', body)
        status, headers, data = get(url, 'bytes=10-19')
        assert (status, headers['Content-Range'], data) == (206, 'bytes 10-19/1024', body[10:20])
        status, headers, data = get(url, 'bytes=-5')
        assert (status, headers['Content-Range'], data) == (206, 'bytes 1019-1023/1024', body[-5:])
        status, headers, data = get(url, 'bytes=1000-')
        assert (status, data) == (206, body[1000:])
        assert get(url, 'bytes=2000-')[0] == 416
        assert get(srv.url + 'files/other.mcap')[0] == 404
        assert json.loads(get(srv.url + 'layouts.json')[2]) == {'x': {'name': 'x', 'data': {'layout': 'a'}}}


# --- the recorded run ------------------------------------------------------------------------

@dataclass(frozen=True)
class Recorded:
    bag: Path  # the .mcap file
    t0_ns: int  # its first log time
    poses: dict[int, tuple[float, float, float]] = field(repr=False)  # scene/odometry by log time (ns):
    # x, y (m, map), yaw (rad)


@pytest.fixture(scope='session')
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    """viewer.install() (a no-op once installed), then a DURATION_S in-process `paper` run's
    bag (its scene topics equal a node run's) and its truth odometry."""
    from tugdp_dev import viewer
    viewer.install()
    return record(tmp_path_factory, 'paper', DURATION_S)


@pytest.fixture(scope='session')
def fleet_recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    """The six-tug fleet's bag (`fleet-tolerant`, FLEET_DURATION_S in-process)."""
    return record(tmp_path_factory, 'fleet-tolerant', FLEET_DURATION_S)


def record(tmp_path_factory: pytest.TempPathFactory, scenario: str, duration_s: float) -> Recorded:
    """An in-process run's bag and the truth odometry of its scene."""
    from rosbags.highlevel import AnyReader

    from tugdp_dev import run
    out = tmp_path_factory.mktemp('viewer') / 'run'
    assert run.main(['--in-process', '--scenario', scenario, '--duration', f'{duration_s:g}', '--out', str(out),
                     '--no-plots']) == 0
    (mcap,) = (out / 'bag').glob('*.mcap')
    poses = {}
    with AnyReader([out / 'bag']) as reader:
        t0 = reader.start_time
        conns = [c for c in reader.connections if c.topic == '/' + graph.SCENE_TRUTH]
        for conn, t, raw in reader.messages(connections=conns):
            p = reader.deserialize(raw, conn.msgtype).pose.pose
            q = p.orientation
            poses[t] = (p.position.x, p.position.y, math.atan2(2 * (q.w * q.z + q.x * q.y),
                                                                1 - 2 * (q.y * q.y + q.z * q.z)))
    return Recorded(mcap, t0, poses)


def hull_only(data: dict[str, Any]) -> dict[str, Any]:
    """The layout's 3D panel alone, with only the hull marker of the scene drawn (and the grid)."""
    cfg = copy.deepcopy(data['configById'][SCENE_PANEL])
    topics = cfg['topics']
    topics['/' + graph.SCENE_MARKERS]['namespaces'] = {
        ns: {'visible': False} for ns in (scene.NS_ESTIMATE, scene.NS_REFERENCE, scene.NS_BERTH, scene.NS_TUG,
                                          scene.NS_FORCE)}
    for t in (graph.SCENE_TRUTH, graph.SCENE_ESTIMATE, graph.SCENE_REFERENCE):
        topics['/' + t]['visible'] = False
    return {**data, 'configById': {SCENE_PANEL: cfg}, 'layout': SCENE_PANEL}


@pytest.fixture(scope='session')
def browser(recorded: Recorded) -> Iterator[Any]:
    """One headless Chromium for the session (closed, its profile removed, at the end)."""
    from tugdp_dev import viewer
    with viewer.Browser() as b:
        yield b


@pytest.fixture(scope='session')
def server(recorded: Recorded, fleet_recorded: Recorded) -> Iterator[Any]:
    from tugdp_dev import viewer
    bundled = layout.layout(N_TUGS)
    with viewer.Server({'tugdp': bundled, 'hull': hull_only(bundled), 'tugdp6': layout.layout(FLEET_TUGS)},
                       {'run.mcap': recorded.bag, 'fleet.mcap': fleet_recorded.bag}) as s:
        yield s


def publish(v: Any, name: str) -> None:
    """With TUGDP_VIEWER_SAVE=1, a passing view's screenshot as docs/figures/viewer-<name>.png
    (every screenshot is in the test's tmp_path anyway)."""
    if SAVE:
        v.save(DOCS / 'figures' / f'viewer-{name}.png')


# --- what a panel must show ------------------------------------------------------------------

def rgb(rgba: tuple[float, ...]) -> tuple[int, int, int]:
    return round(rgba[0] * 255), round(rgba[1] * 255), round(rgba[2] * 255)


def berth_mask(image: np.ndarray) -> np.ndarray:
    from tugdp_dev import viewer
    chroma = image.max(axis=-1).astype(int) - image.min(axis=-1) >= 60
    return viewer.near(image, rgb(scene.BERTH_RGBA), 40) & chroma


def tug_mask(image: np.ndarray) -> np.ndarray:
    """The tugs' dark grey boxes (lit: a little lighter or darker than TUG_RGBA)."""
    hi, lo = image.max(axis=-1).astype(int), image.min(axis=-1).astype(int)
    return (hi <= 110) & (hi - lo <= 20)


def hull_mask(image: np.ndarray) -> np.ndarray:
    """The truth's blue (TRUTH_RGBA, antialiased over the background or the grid)."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return (b - r > 30) & (b > g)


B_M = (10.0, 10.0)  # berth B in map (ENU), m; its outline along north


def berth_unmet(v: Any, affine: Any) -> list[str]:
    """Berth B's green outline is drawn around B."""
    from tugdp_dev import viewer
    px = viewer.pixels(v, SCENE_PANEL, berth_mask)
    bx, by = affine.to_map(px[:, 0], px[:, 1])
    at_b = int(((np.abs(bx - B_M[0]) < scene.HULL_BEAM_M) & (np.abs(by - B_M[1]) < 0.6 * scene.HULL_LENGTH_M)).sum())
    return [] if at_b >= 50 else [f'{SCENE_PANEL}: {at_b} berth pixels around B {B_M} m, {len(px)} in all']


def scene_unmet(v: Any, pose: tuple[float, float, float], n_tugs: int = N_TUGS) -> list[str]:
    """The 3D panel: the grid calibrates map -> screen; the tugs' boxes are drawn around the
    ship's odometry pose and, while the ship is away from B, berth B's green around B (in
    station keeping the hull, the estimate and the reference cover it)."""
    from tugdp_dev import viewer
    try:
        affine = viewer.grid_affine(v, SCENE_PANEL, *layout.GRID_M)
    except viewer.ViewerError as e:
        return [str(e)]
    away = math.hypot(pose[0] - B_M[0], pose[1] - B_M[1]) > scene.HULL_LENGTH_M
    out = berth_unmet(v, affine) if away else []
    px = viewer.pixels(v, SCENE_PANEL, tug_mask)
    tx, ty = affine.to_map(px[:, 0], px[:, 1])
    near_ship = int((np.hypot(tx - pose[0], ty - pose[1]) < 1.6).sum())
    if near_ship < 30 * n_tugs:
        out.append(f'{SCENE_PANEL}: {near_ship} tug-box pixels within 1.6 m of the ship at '
                   f'({pose[0]:.2f}, {pose[1]:.2f}) m')
    return out


def plots_unmet(v: Any, data: dict[str, Any]) -> list[str]:
    """Each plot: its legend lists its series, every series is drawn (one per tug of the fleet,
    each in its colour) and at least one to the end of the run (its chart's right edge)."""
    from tugdp_dev import viewer
    out = []
    for pid, cfg in data['configById'].items():
        if not pid.startswith('Plot!'):
            continue
        labels = tuple(p['label'] for p in cfg['paths'])
        if pid not in v.panels or v.panels[pid].legend != labels:
            out.append(f'{pid}: legend {v.panels[pid].legend if pid in v.panels else None}, expected {labels}')
            continue
        drawn = viewer.series_pixels(v, pid, [p['color'] for p in cfg['paths']])
        faint = [p['label'] for p in cfg['paths'] if drawn.get(p['color'], (0, 0.0))[0] < SERIES_PX]
        if faint:
            out.append(f'{pid}: series not drawn: {faint} (pixels, rightmost share by colour: {drawn})')
        elif not any(n >= 50 and right >= 0.9 for n, right in drawn.values()):
            out.append(f'{pid}: no series drawn to the end of the run (pixels, rightmost share of the chart '
                       f'by colour: {drawn})')
    return out


SERIES_PX = 20  # pixels of its colour that show a series is drawn (a line, not a stray dot)
SEEK_ON_START_S = 0.099  # Studio's own first seek past a bag's start (its players' SEEK_ON_START_NS)


def time_unmet(v: Any, t_s: float, start_s: float | None = None) -> list[str]:
    """The time shown is t_s; at the bag's start (`start_s`) Studio's own first seek, 99 ms
    later, may land after the URL's (seen once in five runs): no scene step lies between."""
    try:
        shown = float(v.time)
    except ValueError:
        return [f'playback time shows {v.time!r}']
    allowed = [t_s] + ([start_s + SEEK_ON_START_S] if start_s is not None and t_s == start_s else [])
    return [] if any(abs(shown - a) < 1e-6 for a in allowed) else [f'playback time {shown} s, expected {t_s} s']


def pose_at(rec: Recorded, t_s: float) -> tuple[float, float, float]:
    t = rec.t0_ns + round(t_s * 1e9)
    assert t in rec.poses, f'no scene at {t_s} s (the scene is drawn at 2 Hz)'
    return rec.poses[t]


def page_faults(v: Any) -> list[str]:
    """Uncaught exceptions and console errors of the page (its warnings are allowed)."""
    return [c for c in v.console if c.startswith(('exception:', 'console.error:', 'log.error:'))]


# --- the tests -------------------------------------------------------------------------------

@pytest.mark.viewer
@pytest.mark.parametrize('name', list(TIMES))
def test_the_recorded_run_in_the_bundled_layout_shows_data_in_every_panel(
        name: str, recorded: Recorded, server: Any, browser: Any, tmp_path: Path) -> None:
    """The bag at `name`: the page is at that time, lists the layout's topics, has no problems;
    the 3D panel draws the berth at B and the tugs around the ship where its odometry is; each
    plot draws a series over the whole run."""
    from tugdp_dev import viewer
    t_s = TIMES[name]
    data = layout.layout(N_TUGS)
    pose = pose_at(recorded, t_s)
    topics = {'/' + t for t in (graph.SCENE_MARKERS, graph.TUG_STATUS, graph.TUG_COMMAND, *graph.SCENE_ERROR)}

    def unmet(v: Any) -> list[str]:
        missing = sorted(topics - set(v.topics))
        start_s = recorded.t0_ns / 1e9
        return [*time_unmet(v, start_s + t_s, start_s), *([f'topics not listed: {missing}'] if missing else []),
                *scene_unmet(v, pose), *plots_unmet(v, data)]

    v = viewer.view(browser, viewer.bag_url(server, 'run.mcap', 'tugdp', t_s, recorded.t0_ns), unmet, LOAD_S)
    shot = v.save(tmp_path / f'viewer-{name}.png')
    unmet = v.unmet
    assert not unmet, f'after {v.elapsed_s:.0f} s ({shot}): {unmet}'
    assert v.problems == [], f'Problems tab: {v.problems} ({shot})'
    assert {p.title for p in v.panels.values()} == {c['foxglovePanelTitle'] for c in data['configById'].values()}
    assert not page_faults(v), page_faults(v)
    publish(v, name)


@pytest.mark.viewer
def test_the_six_tug_fleet_in_its_layout_shows_every_tug(fleet_recorded: Recorded, server: Any, browser: Any,
                                                        tmp_path: Path) -> None:
    """fleet-tolerant's bag in the six-tug layout: the tugs' six boxes around the ship, every
    plot with one series per tug, all drawn; no problems."""
    from tugdp_dev import viewer
    data = layout.layout(FLEET_TUGS)
    pose = pose_at(fleet_recorded, FLEET_TIME_S)

    def unmet(v: Any) -> list[str]:
        start_s = fleet_recorded.t0_ns / 1e9
        return [*time_unmet(v, start_s + FLEET_TIME_S), *scene_unmet(v, pose, FLEET_TUGS), *plots_unmet(v, data)]

    v = viewer.view(browser, viewer.bag_url(server, 'fleet.mcap', 'tugdp6', FLEET_TIME_S, fleet_recorded.t0_ns),
                    unmet, LOAD_S)
    shot = v.save(tmp_path / 'viewer-fleet.png')
    assert not v.unmet, f'after {v.elapsed_s:.0f} s ({shot}): {v.unmet}'
    assert v.problems == [], f'Problems tab: {v.problems} ({shot})'
    legends = [p.legend for pid, p in v.panels.items() if pid.startswith('Plot!') and 'tug' in ' '.join(p.legend)]
    assert legends and all(len(legend) == FLEET_TUGS for legend in legends), legends
    assert not page_faults(v), page_faults(v)


@pytest.mark.viewer
@pytest.mark.parametrize('name', list(TIMES))
def test_the_3d_panel_draws_the_hull_where_the_odometry_puts_it(
        name: str, recorded: Recorded, server: Any, browser: Any, tmp_path: Path) -> None:
    """The layout's 3D panel with only the hull marker drawn: its blue pixels, mapped to map
    by the grid, are a hull-sized box about the bag's scene/odometry position of that time,
    along its heading. Fails when the hull is missing, elsewhere, turned or of another size."""
    from tugdp_dev import viewer
    t_s = TIMES[name]
    x, y, yaw = pose_at(recorded, t_s)

    def unmet(v: Any) -> list[str]:
        out = time_unmet(v, recorded.t0_ns / 1e9 + t_s, recorded.t0_ns / 1e9)
        try:
            viewer.grid_affine(v, SCENE_PANEL, *layout.GRID_M)
        except viewer.ViewerError as e:
            out.append(str(e))
        n = len(viewer.pixels(v, SCENE_PANEL, hull_mask))
        return out + ([f'{n} hull pixels'] if n < 100 else [])

    v = viewer.view(browser, viewer.bag_url(server, 'run.mcap', 'hull', t_s, recorded.t0_ns), unmet, LOAD_S)
    shot = v.save(tmp_path / f'viewer-hull-{name}.png')  # an instrument, not a figure: never into docs/
    unmet = v.unmet
    assert not unmet, f'after {v.elapsed_s:.0f} s ({shot}): {unmet}'
    affine = viewer.grid_affine(v, SCENE_PANEL, *layout.GRID_M)
    px = viewer.pixels(v, SCENE_PANEL, hull_mask)
    mx, my = affine.to_map(px[:, 0], px[:, 1])
    points = np.column_stack([mx, my])
    # The pixels' extent along and across the odometry's heading: its middle is the pose (the
    # outline spans +-L/2 and +-B/2 about it), its size the hull's plus a line width. (The
    # pixels' centroid is not: how many pixels a line gets depends on its angle to the grid.)
    u = np.array([math.cos(yaw), math.sin(yaw)])
    along, across = (points - [x, y]) @ u, (points - [x, y]) @ np.array([-u[1], u[0]])
    mid_along, mid_across = (along.min() + along.max()) / 2, (across.min() + across.max()) / 2
    drawn = np.array([x, y]) + mid_along * u + mid_across * np.array([-u[1], u[0]])
    err = math.hypot(mid_along, mid_across)
    assert err < HULL_TOL_M, f'hull drawn about {drawn.round(3)} m, the odometry puts it at ({x:.3f}, {y:.3f}) m ' \
                             f'({err:.3f} m off; {shot})'
    size = (along.max() - along.min(), across.max() - across.min())
    hull = (scene.HULL_LENGTH_M + scene.LINE_M, scene.HULL_BEAM_M + scene.LINE_M)
    assert abs(size[0] - hull[0]) < 0.1 and abs(size[1] - hull[1]) < 0.1, \
        f'drawn {size[0]:.2f} m x {size[1]:.2f} m along the odometry heading, the hull is {hull[0]:.2f} x {hull[1]:.2f}'
    _, axis = viewer.centroid_and_axis(points)
    turned = math.degrees(abs(math.remainder(axis - yaw, math.pi)))
    assert turned < AXIS_TOL_DEG, f'hull drawn along {math.degrees(axis):.1f} deg, yaw {math.degrees(yaw):.1f} deg'


@pytest.mark.viewer
def test_the_live_view_shows_a_running_system(recorded: Recorded, server: Any, browser: Any, tmp_path: Path) -> None:
    """`scripts/tugdp run --live PORT` paced at x5: the viewer on ws://127.0.0.1:PORT lists the
    scene and tug topics, its 3D panel draws the berth and the tugs and its plots a series
    while the run goes on; then the run is stopped (SIGINT, as Ctrl-C)."""
    from tugdp_dev import viewer
    port = live.free_port()
    data = layout.layout(N_TUGS)
    run = subprocess.Popen([str(TUGDP), 'run', '--scenario', 'paper', '--duration', '600', '--live', str(port),
                            '--real-time-factor', '5', '--no-plots', '--out', str(tmp_path / 'run')],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = wait_for_line(run, f'live view on ws://127.0.0.1:{port}', 300.0)
        assert line, 'the run did not announce its live view'
        topics = {'/' + t for t in (graph.SCENE_MARKERS, graph.TUG_STATUS, graph.TUG_COMMAND)}

        def unmet(v: Any) -> list[str]:
            missing = sorted(topics - set(v.topics))
            out = [f'topics not listed: {missing}'] if missing else []
            return out + live_scene_unmet(v) + live_plots_unmet(v, data)

        v = viewer.view(browser, viewer.live_url(server, port, 'tugdp'), unmet, 240.0)
        shot = v.save(tmp_path / 'viewer-live.png')
        unmet = v.unmet
        assert not unmet, f'after {v.elapsed_s:.0f} s ({shot}): {unmet}; Problems tab: {v.problems}; ' \
                          f'page console: {page_faults(v)[-4:]}'
        assert not page_faults(v), page_faults(v)
        publish(v, 'live')
    finally:
        if run.poll() is None:
            run.send_signal(signal.SIGINT)  # the run stops its nodes and finalises the bag
        try:
            run.wait(timeout=90)
        except subprocess.TimeoutExpired:
            run.kill()
            run.wait()


def wait_for_line(proc: subprocess.Popen[str], text: str, timeout_s: float) -> str:
    """The first stderr line of proc holding text, read on a thread until timeout_s ('' if none
    came); the rest of its output is drained so it never blocks."""
    lines: queue.Queue[str] = queue.Queue()

    def pump(stream: Any) -> None:
        for ln in stream:
            lines.put(ln)
    for stream in (proc.stdout, proc.stderr):
        threading.Thread(target=pump, args=(stream,), daemon=True).start()
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            ln = lines.get(timeout=0.5)
        except queue.Empty:
            if proc.poll() is not None:
                return ''
            continue
        sys.stderr.write(ln)
        if text in ln:
            return ln
    return ''


def live_scene_unmet(v: Any) -> list[str]:
    """Live, the ship is wherever the run is (in transit: the first 600 s of sim time): the
    berth at B and the tug boxes drawn."""
    from tugdp_dev import viewer
    try:
        affine = viewer.grid_affine(v, SCENE_PANEL, *layout.GRID_M)
    except viewer.ViewerError as e:
        return [str(e)]
    tugs = len(viewer.pixels(v, SCENE_PANEL, tug_mask))
    return berth_unmet(v, affine) + ([f'{SCENE_PANEL}: {tugs} tug-box pixels'] if tugs < 30 * N_TUGS else [])


def live_plots_unmet(v: Any, data: dict[str, Any]) -> list[str]:
    from tugdp_dev import viewer
    out = []
    for pid, cfg in data['configById'].items():
        if pid.startswith('Plot!'):
            drawn = viewer.series_pixels(v, pid, [p['color'] for p in cfg['paths']])
            if not any(n >= 50 for n, _ in drawn.values()):
                out.append(f'{pid}: no series drawn ({drawn})')
    return out
