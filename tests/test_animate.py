"""scripts/tugdp animate: the golden bag (tests/data/golden) as an MP4 whose frames show the hull
where the bag says the ship is, a read-out whose numbers are the bag's, GIF through Pillow,
one-line errors; and the setup step that installs ffmpeg."""
from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from tugdp_analysis import animate, bagseries
from tugdp_analysis.plot import hull
from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.maths import ssa
from tugdp_sim import bag

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / 'tests' / 'data' / 'golden'
FPS, SPEED = 10.0, 5.0  # the golden 30 s at 5x: 0.5 s of sim per frame, 5 steps
STRIDE = 5


@pytest.fixture(scope='module')
def golden() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    return bagseries.read_series(GOLDEN / 'bag', only=animate.NEEDED)


@pytest.fixture(scope='module')
def frames() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The golden series as the animation reads it: a row per frame."""
    return bagseries.read_series(GOLDEN / 'bag', only=animate.NEEDED, stride=STRIDE)


@pytest.fixture(scope='module')
def mp4(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return animate.animate(GOLDEN / 'bag', tmp_path_factory.mktemp('animate') / 'golden.mp4', FPS, SPEED)


def probe(path: Path) -> dict[str, Any]:
    out = subprocess.run(['ffprobe', '-v', 'error', '-count_frames', '-select_streams', 'v:0', '-show_entries',
                          'stream=codec_name,width,height,pix_fmt,nb_read_frames,duration', '-of', 'json', str(path)],
                         capture_output=True, text=True, check=True)
    return dict(json.loads(out.stdout)['streams'][0])


def video_frames(path: Path, js: list[int], folder: Path) -> list[np.ndarray]:
    """Frames js (ascending) of the video as RGB (rows top first), picked by their index."""
    pick = '+'.join(f'eq(n\\,{j})' for j in js)
    subprocess.run(['ffmpeg', '-v', 'error', '-y', '-i', str(path), '-vf', f'select={pick}', '-fps_mode',
                    'passthrough', str(folder / 'f%d.png')], check=True)
    return [np.asarray(Image.open(folder / f'f{i + 1}.png').convert('RGB'), dtype=float) for i in range(len(js))]


@pytest.mark.slow
def test_a_frame_every_stride_steps_and_the_last(golden: Any, frames: Any) -> None:
    assert animate.frame_stride(0.1, FPS, SPEED) == STRIDE
    assert animate.frame_stride(0.1, 25.0, 1.0) == 1  # never less than a step per frame
    s, full = frames[0], golden[0]
    np.testing.assert_array_equal(s['t'], full['t'][::STRIDE])  # 301 steps: 0, 5, ..., 300
    for name in ('eta', 'eta_hat', 'eta_d', 'force_delivered', 'available'):
        np.testing.assert_array_equal(s[name], full[name][::STRIDE])
    odd, _ = bagseries.read_series(GOLDEN / 'bag', only=animate.NEEDED, stride=7)
    np.testing.assert_array_equal(odd['t'], full['t'][[*range(0, 301, 7), 300]])  # the last step is always drawn
    np.testing.assert_array_equal(odd['eta'][-1], full['eta'][-1])
    # The default run (1500 s) makes a clip of CLIP_S at FPS; the golden 30 s one a step per frame.
    assert animate.default_speed(1500.0, 0.1, animate.FPS) * animate.CLIP_S == pytest.approx(1500.0)
    assert animate.default_speed(30.0, 0.1, animate.FPS) == pytest.approx(animate.FPS * 0.1)


@pytest.mark.slow
def test_the_mp4_is_h264_of_every_frame_at_the_frame_rate(mp4: Path) -> None:
    n = 61  # steps 0, 5, ..., 300
    st = probe(mp4)
    assert (st['codec_name'], st['pix_fmt'], st['width'], st['height']) == ('h264', 'yuv420p', 1280, 720)
    assert int(st['nb_read_frames']) == n == 61
    assert float(st['duration']) == pytest.approx(n / FPS, abs=0.5 / FPS)
    assert not mp4.with_name(mp4.name + '.part').exists()


def hull_pixels(rgb: np.ndarray, scene: animate.Scene) -> np.ndarray:
    """(column, row) of the pixels of the true hull's fill colour inside the map axes."""
    fill = np.array([int(animate.HULL_COLOUR[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
    blended = animate.HULL_ALPHA * fill + (1 - animate.HULL_ALPHA) * 255.0  # over the white map
    box = scene.ax.get_window_extent()
    left, top = math.ceil(box.x0), math.ceil(animate.HEIGHT_PX - box.y1)
    inside = rgb[top:math.floor(animate.HEIGHT_PX - box.y0), left:math.floor(box.x1)]
    rows, cols = np.nonzero(np.linalg.norm(inside - blended, axis=2) < 25.0)
    return np.column_stack([cols + left, rows + top]).astype(float)


def read_out(rgb: np.ndarray, scene: animate.Scene, width: int = 8) -> list[str]:
    """The read-out's numbers as a frame shows them: each character cell of each line read as
    the glyph nearest to it (least squares)."""
    g = scene.glyphs
    glyphs = {c: cell[..., :3].astype(float) for c, cell in g.cells.items()}

    def nearest(cell: np.ndarray) -> str:
        return min(glyphs, key=lambda c: float(np.sum((glyphs[c] - cell) ** 2)))

    lines = []
    for right, row in scene.readout_at:
        top = row - g.baseline
        chars = [nearest(rgb[top:top + g.height, right - (i + 1) * g.width:right - i * g.width])
                 for i in range(width)]
        lines.append(''.join(reversed(chars)).strip())
    return lines


def centroid(outline: np.ndarray) -> np.ndarray:
    """Area centroid of a closed polygon (shoelace)."""
    x, y = outline[:, 0], outline[:, 1]
    cross = x[:-1] * y[1:] - x[1:] * y[:-1]
    area = cross.sum() / 2
    return np.array([((x[:-1] + x[1:]) * cross).sum(), ((y[:-1] + y[1:]) * cross).sum()]) / (6 * area)


@pytest.mark.slow
def test_each_frame_shows_the_hull_where_the_bag_has_the_ship_and_its_numbers(mp4: Path, frames: Any,
                                                                             tmp_path: Path) -> None:
    s, info = frames
    scene = animate.Scene(s, info['scenario'])  # the video's layout: the same series, the same axes
    target = core_build.target(info['scenario'])
    m_per_px = abs(1.0 / (scene.pixel(1.0, 0.0)[0] - scene.pixel(0.0, 0.0)[0]))
    seen = []
    js = [0, 30, s['t'].size - 1]
    for j, rgb in zip(js, video_frames(mp4, js, tmp_path), strict=True):
        eta = s['eta'][j]
        assert read_out(rgb, scene) == animate.readout(s, target, j).values()  # the numbers of this step
        px = hull_pixels(rgb, scene)
        outline = hull(*eta)  # (east, north) (m)
        want = np.array(scene.pixel(*centroid(outline)))
        got = px.mean(axis=0)
        assert np.linalg.norm(got - want) < 3.0, f'frame {j} (t = {s["t"][j]} s): hull at {got}, bag {want}'
        area_m2 = 0.5 * abs(np.sum(outline[:-1, 0] * outline[1:, 1] - outline[1:, 0] * outline[:-1, 1]))
        assert len(px) * m_per_px ** 2 == pytest.approx(area_m2, rel=0.25)  # the whole hull, at the map's scale
        # Its long axis along the heading: (east, north) = (sin psi, cos psi), image rows point south.
        _, v = np.linalg.eigh(np.cov((px - got).T))
        axis = v[:, 1] * np.array([1.0, -1.0])
        assert abs(math.degrees(ssa(2 * (math.atan2(axis[0], axis[1]) - eta[2])))) / 2 < 3.0
        seen.append(got)
    assert np.linalg.norm(seen[-1] - seen[0]) > 20.0  # the ship moved 0.8 m: these frames are not all the first


@pytest.mark.slow
def test_the_readout_numbers_are_the_bags(golden: Any) -> None:
    s, info = golden
    target = core_build.target(info['scenario'])
    last = animate.readout(s, target, s['t'].size - 1)
    summary = json.loads((GOLDEN / 'summary.json').read_text())  # computed by tugdp_sim.metrics from the bag
    assert last.to_b_m == pytest.approx(summary['final_position_error_m'], abs=1e-12)
    assert abs(last.to_b_deg) == pytest.approx(summary['final_heading_error_deg'], abs=1e-9)
    k = 150
    eta, eta_d = s['eta'][k], s['eta_d'][k]
    want = [s['t'][k], math.hypot(*(eta[:2] - target[:2])), math.degrees(ssa(eta[2] - target[2])),
            math.hypot(*(eta[:2] - eta_d[:2])), math.degrees(ssa(eta[2] - eta_d[2])), s['force_delivered'][k].max()]
    values = animate.readout(s, target, k).values()
    assert len(values) == len(animate.READOUT_LABELS)
    for text, w, digits in zip(values, want, (1, 3, 2, 3, 2, 3), strict=True):
        assert float(text) == pytest.approx(w, abs=0.51 * 10 ** -digits), (text, w)
    assert values != animate.readout(s, target, 0).values()


@pytest.mark.slow
def test_only_reads_the_same_series_of_fewer_topics(golden: Any) -> None:
    s, info = golden
    full, full_info = bagseries.read_series(GOLDEN / 'bag')
    for name in ('eta', 'eta_hat', 'eta_d', 'force_delivered', 'available'):
        np.testing.assert_array_equal(s[name], full[name])
    assert 'f' in full and 'f' not in s
    assert set(info['counts']) < set(full_info['counts'])


@pytest.mark.slow
def test_a_gif_through_pillow(tmp_path: Path) -> None:
    out = animate.animate(GOLDEN / 'bag', tmp_path / 'golden.gif', speed=30.0)
    with Image.open(out) as gif:
        assert gif.size == (1280, 720)
        assert gif.n_frames == 11  # 3 s of sim a frame: steps 0, 30, ..., 300
        assert gif.info['duration'] == 1000 / animate.GIF_FPS


def without(topic: str, src: Path, dst: Path) -> Path:
    """A copy of bag src without one topic (its scenario and custom_data kept)."""
    _, custom = bagseries.read_scenario(src)
    names = [t for t in bagseries.data_topics(4) if t != topic]
    w = bag.BagWriter(dst, bagseries.bag_topics(names), custom_data=custom,
                      attachments={bagseries.SCENARIO_ATTACHMENT: bag.attachment(src, bagseries.SCENARIO_ATTACHMENT)})
    decode = bagseries.Decoder()  # written with today's definitions: the messages as today's types
    for m in bag.read(src, [bagseries.fq(t) for t in names]):
        w.write(m.topic, decode.current_bytes(m), m.log_time_ns)
    w.close()
    return dst


def test_one_line_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    assert animate.main([str(tmp_path / 'nope'), '--out', str(tmp_path / 'a.mp4')]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f'tugdp animate: {tmp_path / "nope"}: no such bag folder or file'
    no_tugs = without(graph.TUG_STATUS, GOLDEN / 'bag', tmp_path / 'no_tugs')
    assert animate.main([str(no_tugs), '--out', str(tmp_path / 'b.mp4')]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'no /tugs/status messages' in err and str(no_tugs) in err
    assert animate.main([str(GOLDEN / 'bag'), '--out', str(tmp_path / 'c.avi')]) == 2
    assert 'written as .mp4 or .gif' in capsys.readouterr().err
    monkeypatch.setattr(animate.shutil, 'which', lambda name: None)
    assert animate.main([str(GOLDEN / 'bag'), '--out', str(tmp_path / 'd.mp4')]) == 2
    assert capsys.readouterr().err.strip() == ('tugdp animate: ffmpeg not found on PATH: run scripts/tugdp setup '
                                               '(or apt-get install ffmpeg)')
    assert not list(tmp_path.glob('*.mp4*'))


@pytest.mark.slow
def test_run_makes_the_animation_unless_no_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from tugdp_analysis import plot
    from tugdp_dev import run
    monkeypatch.setattr(plot, 'plot', lambda bag_dir, out: [])  # the figures have their own tests
    assert run.main(['--in-process', '--duration', '5', '--out', str(tmp_path / 'a')]) == 0
    video = tmp_path / 'a' / 'berthing.mp4'
    assert capsys.readouterr().out.splitlines()[-1].endswith(f', the animation {video}')
    st = probe(video)
    assert (st['codec_name'], int(st['nb_read_frames'])) == ('h264', 51)  # 5 s: a step per frame, 0..50
    assert run.main(['--in-process', '--duration', '5', '--out', str(tmp_path / 'b'), '--no-plots']) == 0
    assert capsys.readouterr().out.splitlines()[-1].endswith('no figures')
    assert not (tmp_path / 'b' / 'berthing.mp4').exists()
    monkeypatch.setattr(animate.shutil, 'which', lambda name: None)  # no ffmpeg: the run stands, with a warning
    assert run.main(['--in-process', '--duration', '5', '--out', str(tmp_path / 'c')]) == 0
    out, err = capsys.readouterr()
    assert 'WARNING: no animation: ffmpeg not found on PATH' in err and out.splitlines()[-1].endswith('no figures')
    assert not (tmp_path / 'c' / 'berthing.mp4').exists() and (tmp_path / 'c' / 'summary.json').exists()


def test_the_run_table_lists_the_animation() -> None:
    from tugdp_analysis import summary
    result = json.loads((GOLDEN / 'summary.json').read_text())
    files = summary.table(result, Path('r'), Path('r/bag'), 4, Path('r/berthing.mp4')).splitlines()[-1]
    assert files.endswith('r/bag, 4 figures in r/plots, the animation r/berthing.mp4')
    assert summary.table(result, Path('r'), Path('r/bag'), 0).endswith('r/bag, no figures')


class FakeApt:
    """apt-get as _run sees it: the calls, and which of them fail with what log."""

    def __init__(self, log: Path, fails: dict[str, str]) -> None:
        self.calls: list[list[str]] = []
        self.log, self.fails = log, dict(fails)

    def __call__(self, cmd: list[str], env: Any, what: str, log: Path | None = None) -> None:
        from tugdp_env import bootstrap
        self.calls.append(cmd)
        text = self.fails.pop(cmd[1], '')
        self.log.write_text(text)
        if text:
            raise bootstrap.SetupError(f'{what} failed (exit 100)')


def test_setup_installs_ffmpeg_only_when_it_is_missing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from tugdp_env import bootstrap
    monkeypatch.setattr(bootstrap, 'APT_LOG', tmp_path / 'apt.log')
    on_path: set[str] = {'apt-get', 'ffmpeg'}
    monkeypatch.setattr(bootstrap.shutil, 'which', lambda exe: f'/usr/bin/{exe}' if exe in on_path else None)
    apt = FakeApt(tmp_path / 'apt.log', {})
    monkeypatch.setattr(bootstrap, '_run', apt)
    bootstrap.ensure_system_tools()
    assert apt.calls == []  # present: nothing runs
    on_path.discard('ffmpeg')
    monkeypatch.setattr(bootstrap.os, 'geteuid', lambda: 1000)
    with pytest.raises(bootstrap.SetupError, match=r'not root: run `sudo apt-get install -y --no-install-recommends '
                                                   r'ffmpeg`'):
        bootstrap.ensure_system_tools()
    assert apt.calls == []
    monkeypatch.setattr(bootstrap.os, 'geteuid', lambda: 0)
    apt.fails = {'install': 'E: Unable to locate package ffmpeg'}
    with pytest.raises(bootstrap.SetupError, match='still not on PATH'):
        bootstrap.ensure_system_tools()  # the fake apt-get installs nothing
    install = ['apt-get', 'install', '-y', '--no-install-recommends', 'ffmpeg']
    assert apt.calls == [install, ['apt-get', 'update'], install]  # update only after a missing package list
    apt.calls, apt.fails = [], {'install': 'E: dpkg was interrupted'}
    with pytest.raises(bootstrap.SetupError, match='failed'):
        bootstrap.ensure_system_tools()
    assert apt.calls == [install]  # any other failure: no update, the error as it is
