"""Nothing lost when things crash: a bag cut at any byte is recovered to exactly its complete
chunks, the recorder's flushes bound what a kill loses, a killed recorder leaves a bag every
reader opens, and a full or read-only disk ends a run with one line."""
from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
CUTS = 50  # seeded byte offsets a recorded bag is cut at
DURATION_S = 40.0


@pytest.fixture(scope='module')
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 40 s in-process bag (the recorder's writer and flush policy)."""
    from tugdp_analysis import bagseries
    from tugdp_sim import bundled, closed_loop, launching
    out = tmp_path_factory.mktemp('recorded')
    sc = launching.load('paper', 3, DURATION_S)
    launching.write_scenario(out / 'scenario.yaml', sc, 3)
    run = closed_loop.simulate(sc, seed=3, keep=True)
    bagseries.write_inprocess(run, out / 'bag', out / 'scenario.yaml', 0.0)
    assert bundled.resolve('paper').is_file()
    return out / 'bag'


def stream_messages(data: bytes) -> list[tuple[str, int, bytes]]:
    """(topic, log time, payload) of every message the mcap package's own StreamReader yields
    from these bytes before it fails: an independent count of the complete chunks' messages."""
    from mcap.records import Channel, Message
    from mcap.stream_reader import StreamReader
    channels: dict[int, str] = {}
    out: list[tuple[str, int, bytes]] = []
    with contextlib.suppress(Exception):  # it fails where the file is cut: what came before counts
        for r in StreamReader(io.BytesIO(data), validate_crcs=True).records:
            if isinstance(r, Channel):
                channels[r.id] = r.topic
            elif isinstance(r, Message):
                out.append((channels[r.channel_id], r.log_time, bytes(r.data)))
    return out


def indexed_counts(path: Path) -> list[tuple[int, int]]:
    """(end offset, message count) of each chunk of a finished file, from its summary's chunk
    index and message indexes (the mcap package's seeking reader)."""
    from mcap.reader import make_reader
    with path.open('rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        counts = []
        for ci in summary.chunk_indexes:
            n = 0
            for _channel, offset in ci.message_index_offsets.items():
                f.seek(offset)
                header = f.read(9)
                length = int.from_bytes(header[1:], 'little')
                body = f.read(length)
                entries = int.from_bytes(body[2:6], 'little')  # channel id (u16), then the entries' byte length
                n += entries // 16  # each entry: log time (u64), offset (u64)
            counts.append((ci.chunk_start_offset + ci.chunk_length, n))
    return counts


@pytest.mark.slow
def test_recover_keeps_every_message_of_every_complete_chunk_and_nothing_else(recorded: Path,
                                                                              tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from tugdp_analysis import recover
    from tugdp_sim import bag
    path = bag.mcap_file(recorded)
    data = path.read_bytes()
    chunks = indexed_counts(path)
    assert len(chunks) >= DURATION_S  # one chunk per second of sim time at most (the flush policy)
    rng = np.random.default_rng(2012)
    offsets = sorted(int(o) for o in rng.integers(0, len(data), CUTS))
    kept_any = 0
    for i, offset in enumerate(offsets):
        cut = tmp_path / f'cut{i}'
        cut.mkdir()
        (cut / 'cut_0.mcap').write_bytes(data[:offset])
        expected = stream_messages(data[:offset])
        assert len(expected) == sum(n for end, n in chunks if end <= offset), offset
        # the readers take what is complete without recover (and a file with no complete chunk is an error)
        if expected:
            assert sorted((m.topic, m.log_time_ns, m.data) for m in bag.read(cut)) == sorted(expected)
        else:
            with pytest.raises(bag.BagError, match='no complete chunk'):
                list(bag.read(cut))
        result = recover.recover(cut, tmp_path / f'rec{i}')
        assert result.kept == len(expected), offset
        if not expected:
            assert result.out is None
            continue
        kept_any += 1
        got = [(m.topic, m.log_time_ns, m.data) for m in bag.read(result.out)]
        assert sorted(got) == sorted(expected)
        meta = (result.out / 'metadata.yaml').read_text()
        assert f'message_count: {len(expected)}' in meta and 'tugdp.bag_state: recovered' in meta
        with AnyReader([result.out]) as r:
            assert sum(1 for _ in r.messages()) == len(expected)
            assert r.message_count == len(expected)
    assert kept_any >= CUTS // 2  # most cuts fall after the first chunk


def test_a_writer_killed_at_any_moment_loses_only_the_window_in_progress(recorded: Path, tmp_path: Path) -> None:
    """What a SIGKILL leaves is what the writer had handed to the OS: its file's bytes at that
    moment. At 40 seeded moments, every message given before the flush window in progress
    began (the first /clock of the window) is in a complete chunk of those bytes."""
    from tugdp_core import graph
    from tugdp_sim import bag, bagscan
    msgs = list(bag.read(recorded))
    topics = sorted({(m.topic, m.type) for m in msgs})
    h_ns = graph.period_ns(0.1)
    window_ns = 10 * h_ns  # recording.flush_period_s = 1 s: 10 steps
    moments = {int(i) for i in np.random.default_rng(7).integers(1, len(msgs), 40)}
    w = bag.BagWriter(tmp_path / 'live', [bag.Topic(t, ty, bag.qos_profiles(graph.DEPTH)) for t, ty in topics],
                      flush_every_ns=window_ns)
    window_start = 0  # index of the message that opened the window in progress
    checked = 0
    for i, m in enumerate(msgs):
        if m.topic == '/clock' and m.log_time_ns % window_ns == 0:
            window_start = i
        w.write(m.topic, m.data, m.log_time_ns)
        if i + 1 in moments:
            on_disk = w.path.read_bytes()
            snap = tmp_path / f'snap{i}' / 'snap_0.mcap'
            snap.parent.mkdir()
            snap.write_bytes(on_disk)
            kept = {(k.channel_id, k.log_time) for k in bagscan.salvage(snap).messages}
            assert len(kept) >= window_start, (i, len(kept), window_start)
            lost = i + 1 - len(kept)
            assert 0 <= lost <= i + 1 - window_start
            checked += 1
    w.close()
    assert checked == len(moments) and bagscan.is_finished(w.path)


@contextlib.contextmanager
def tmpfs(size: str, read_only: bool = False) -> Iterator[Path]:
    """A small tmpfs of the test's own (root only), unmounted whatever happens."""
    if os.geteuid() != 0 or shutil.which('mount') is None:
        pytest.skip('needs root and mount(8) for a tmpfs of its own')
    mnt = Path(tempfile.mkdtemp(prefix='tugdp-tmpfs-'))
    opts = f'size={size}' + (',ro' if read_only else '')
    p = subprocess.run(['mount', '-t', 'tmpfs', '-o', opts, 'tmpfs', str(mnt)], capture_output=True, text=True)
    if p.returncode != 0:
        mnt.rmdir()
        pytest.skip(f'cannot mount a tmpfs here: {p.stderr.strip()}')
    try:
        yield mnt
    finally:
        subprocess.run(['umount', '-l', str(mnt)], check=False)
        mnt.rmdir()


def tugdp_run(*args: str, timeout_s: float = 300.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--no-plots', *args], cwd=ROOT,
                          env=dict(os.environ), text=True, capture_output=True, timeout=timeout_s)


def kill_scenario(tmp_path: Path, node: str, kill_s: float, scene_hz: float | None = None) -> Path:
    f = tmp_path / f'kill-{node}.yaml'
    f.write_text(f'extends: {ROOT / "src/tugdp_sim/scenarios/paper.yaml"}\n'
                 'meta:\n  name: {value: kill, source: ours, reason: test}\n'
                 '  description: {value: a node killed, source: ours, reason: test}\n'
                 f'overrides:\n  faults.kill_node: {{value: {node}, source: ours, reason: test}}\n'
                 f'  faults.kill_s: {{value: {kill_s}, source: ours, reason: test}}\n'
                 + (f'  scene.rate_hz: {{value: {scene_hz}, source: ours, reason: test}}\n' if scene_hz else ''))
    return f


@pytest.mark.system
@pytest.mark.parametrize('seed', [11, 12, 13, 14])
def test_a_recorder_killed_mid_run_loses_at_most_its_flush_window(tmp_path: Path, seed: int) -> None:
    """The launcher's own fault kills the recorder (SIGKILL) at a seeded sim time; the bag's
    complete part reaches the window before the kill, every reader opens it, recover makes it
    whole and rosbags reads that, and summary.json says it is partial and up to which step."""
    from nav_msgs.msg import Odometry
    from rosbags.highlevel import AnyReader

    from tugdp_analysis import recover
    from tugdp_core import graph
    from tugdp_ros import qos
    from tugdp_ros.tool import ToolNode
    from tugdp_sim import bag
    kill_s = round(float(np.random.default_rng(seed).uniform(5.0, 50.0)), 1)
    out = tmp_path / 'run'
    # A witness of what the recorder had received: it publishes scene/odometry of step k only
    # once it holds step k, so the last one heard is a step it had (it may lag /clock under
    # load); the scene at the control rate (10 Hz) makes that witness one of every step
    scene_steps: list[int] = []
    with ToolNode('tugdp_test_scene') as probe:
        probe.node.create_subscription(Odometry, '/' + graph.SCENE_TRUTH, lambda m: scene_steps.append(
            (m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec) // 100_000_000), qos.SUB)
        # paced at x5: seconds of wall time for the probe to match the recorder's writer, also under
        # load (unpaced, 16 s of sim time passed before it heard anything once)
        proc = subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', '--no-plots', '--scenario',
                                 str(kill_scenario(tmp_path, 'recorder', kill_s, scene_hz=10.0)), '--duration', '60',
                                 '--out', str(out), '--real-time-factor', '5'], cwd=ROOT, env=dict(os.environ),
                                text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        while proc.poll() is None:
            probe.spin_once(0.05)
        _, stderr = proc.communicate(timeout=60)
        p = subprocess.CompletedProcess(proc.args, proc.returncode, '', stderr)
    assert p.returncode == 1 and 'node recorder died (exit code -9)' in p.stderr, p.stderr[-2000:]
    assert 'the bag was not finished' in p.stderr and 'scripts/tugdp recover' in p.stderr
    events = json.loads((out / 'logs' / 'launcher.json').read_text())
    kill_step = events['kills'][0]['clock_ns'] // 100_000_000  # the launcher's /clock at the kill
    assert kill_step >= round(kill_s * 10)
    states = [m.log_time_ns // 100_000_000 for m in bag.read(out / 'bag', ['/ship/state'])]
    window = 10  # recording.flush_period_s / run.control_period_s
    assert states == list(range(len(states)))
    # lost: at most the window in progress of what the recorder had received
    assert scene_steps, 'no scene/odometry heard before the kill'
    assert max(scene_steps) - states[-1] <= window, (max(scene_steps), states[-1], kill_step)
    assert sorted(set(scene_steps)) == list(range(max(scene_steps) + 1))[-len(set(scene_steps)):]  # a step each
    summary = json.loads((out / 'summary.json').read_text())
    # its last step: the last whose /clock is in the bag too (the plant sends /clock after the state)
    assert summary['bag_state']['partial'] and states[-1] - 1 <= summary['bag_state']['last_step'] <= states[-1]
    assert 'recorder died' in summary['failed']
    import yaml
    info = yaml.safe_load((out / 'bag' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == ['bag_0.mcap']  # written at the start, made true by recover
    result = recover.recover(out / 'bag')
    assert result.out == out / 'bag' and (out / 'bag' / 'bag_0.mcap.unfinished').is_file()
    with AnyReader([out / 'bag']) as r:
        assert r.message_count == result.kept == sum(1 for _ in r.messages())


@pytest.mark.system
def test_a_disk_that_fills_mid_run_ends_it_with_one_line_and_a_recoverable_bag(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from tugdp_analysis import recover
    with tmpfs('1m') as mnt:
        out = mnt / 'run'
        p = tugdp_run('--duration', '600', '--out', str(out))
        last = p.stderr.strip().splitlines()[-1]
        assert p.returncode == 1 and 'Traceback' not in p.stderr, p.stderr[-3000:]
        assert last.startswith('tugdp run: FAILED: node recorder died (could not write its output: no space left'), last
        assert 'scripts/tugdp recover' in last
        result = recover.recover(out / 'bag', tmp_path / 'recovered')
    assert result.kept > 1000 and result.out is not None
    with AnyReader([result.out]) as r:
        assert r.message_count == result.kept
        assert r.duration > 10e9  # some tens of seconds of sim before the disk filled


@pytest.mark.system
def test_an_output_folder_on_a_read_only_disk_is_one_line_before_any_node_starts() -> None:
    with tmpfs('1m', read_only=True) as mnt:
        p = tugdp_run('--duration', '10', '--out', str(mnt / 'run'), timeout_s=60.0)
    assert p.returncode == 2 and p.stderr.count('\n') == 1 and 'Traceback' not in p.stderr, p.stderr
    assert f'--out {mnt / "run"}: cannot write there (Read-only file system)' in p.stderr


def test_the_readers_take_what_is_complete_and_say_what_was_lost(recorded: Path, tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """summary and series on a bag cut mid-run (no footer, no index): they read its complete
    chunks, warn naming the file and `recover`, and summary.json says partial and up to which step."""
    from tugdp_analysis import bagseries, summary
    from tugdp_sim import bag
    data = bag.mcap_file(recorded).read_bytes()
    cut = tmp_path / 'bag'
    cut.mkdir()
    (cut / 'bag_0.mcap').write_bytes(data[:len(data) // 2])
    assert summary.main([str(cut), '--no-plots', '--out', str(tmp_path / 'out')]) == 0
    err = capsys.readouterr().err
    assert f'warning: {cut / "bag_0.mcap"} was not finished' in err and f'scripts/tugdp recover {cut}' in err, err
    state = json.loads((tmp_path / 'out' / 'summary.json').read_text())['bag_state']
    assert state['partial'] and 0 < state['last_step'] < DURATION_S * 10 and state['unreadable_bytes'] > 0
    assert bagseries.main([str(cut), '--out', str(tmp_path / 's.npz')]) == 0
    s = np.load(tmp_path / 's.npz')
    assert len(s['t']) == state['last_step'] + 1 and np.isfinite(s['eta']).all()


@pytest.mark.slow  # matplotlib and ffmpeg: a few seconds
def test_plot_and_animate_draw_the_complete_part_of_a_cut_bag(recorded: Path, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    from tugdp_analysis import animate, plot
    from tugdp_sim import bag
    data = bag.mcap_file(recorded).read_bytes()
    cut = tmp_path / 'bag'
    cut.mkdir()
    (cut / 'bag_0.mcap').write_bytes(data[:len(data) // 2])
    assert plot.main([str(cut), '--out', str(tmp_path / 'plots')]) == 0
    assert f'{cut / "bag_0.mcap"} was not finished' in capsys.readouterr().err
    pngs = sorted((tmp_path / 'plots').glob('*.png'))
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
    gif = tmp_path / 'cut.gif'
    assert animate.main([str(cut), '--out', str(gif), '--fps', '2', '--speed', '5']) == 0  # warned once a process
    assert gif.read_bytes()[:6] in (b'GIF87a', b'GIF89a')


def test_summary_failed_writes_what_a_cut_bag_holds_marked_failed(recorded: Path, tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """`summary BAG --failed CAUSE` (what the launch file runs after a failed run, and `scripts/
    tugdp run` does itself): summary.json of the complete part, marked failed and partial; one line."""
    from tugdp_analysis import summary
    from tugdp_sim import bag
    data = bag.mcap_file(recorded).read_bytes()
    cut = tmp_path / 'bag'
    cut.mkdir()
    (cut / 'bag_0.mcap').write_bytes(data[:len(data) // 3])
    assert summary.main([str(cut), '--out', str(tmp_path), '--failed', 'node smc exited with code -9']) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('summary: FAILED: node smc exited with code -9; the bag was not '
                                               'finished'), err
    written = json.loads((tmp_path / 'summary.json').read_text())
    assert written['failed'] == 'node smc exited with code -9' and written['bag_state']['partial']
    assert not (tmp_path / 'plots').exists() and not (tmp_path / 'summary.json.tmp').exists()


def test_the_recover_report_gives_each_topic_its_own_period() -> None:
    """Kept steps as ranges of the topic's own period; the steps missing after them only for a
    periodic topic (not one published at the start or the end of a run)."""
    from tugdp_analysis.recover import TopicKept
    every_step = TopicKept('/ship/state', 121, list(range(100)) + list(range(110, 131)))
    assert every_step.stride() == 1 and every_step.ranges() == '0-99, 110-130'
    assert every_step.missing_after(400) == '131-400' and every_step.missing_after(130) == ''
    scene = TopicKept('/scene/odometry', 27, list(range(0, 131, 5)))
    assert scene.ranges() == '0-130 (every 5)' and scene.missing_after(400) == '135-400 (every 5)'
    ready = TopicKept('/system/ready', 2, [0, 1])
    assert ready.stride() is None and ready.ranges() == '0-1' and ready.missing_after(400) == ''
    assert TopicKept('/x').ranges() == 'none'


def test_recover_reports_a_cut_bag_by_topic(recorded: Path, tmp_path: Path) -> None:
    from tugdp_analysis import recover
    from tugdp_sim import bag
    data = bag.mcap_file(recorded).read_bytes()
    cut = tmp_path / 'bag'
    cut.mkdir()
    (cut / 'bag_0.mcap').write_bytes(data[:len(data) // 2])
    lines = recover.recover(cut, tmp_path / 'whole').lines()
    state = next(line for line in lines if line.split()[:1] == ['/ship/state'])
    scene = next(line for line in lines if line.split()[:1] == ['/scene/odometry'])
    last = round(DURATION_S * 10)
    assert state.split()[2].startswith('0-') and ' / ' in state and state.endswith(f'-{last}'), state
    assert '(every 5) / ' in scene and scene.endswith(f'-{last} (every 5)'), scene
    assert all(' / ' not in line for line in lines if line.split()[:1] == ['/system/ready']), lines
