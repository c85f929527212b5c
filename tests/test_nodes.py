"""The node system: separate processes in lockstep, recorded to MCAP, equal to the in-process loop.
Every test here starts node processes: all are `system` tests."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import waits

from tugdp_core import graph
from tugdp_core import scene as scene_core
from tugdp_ros import lifecycle
from tugdp_sim import bundled

pytestmark = pytest.mark.system
ROOT = Path(__file__).resolve().parent.parent
SEED = 7
DURATION_S = 60.0
SUMMARY_KEYS = {'scenario', 'seed', 'mode', 'sim_duration_s', 'wall_time_s', 'real_time_factor', 'steps',
                'missed_deadlines', 'final_position_error_m', 'final_heading_error_deg', 'max_tracking_error_m',
                'rms_tracking_error_m', 'min_tug_thrust_n', 'max_tug_thrust_n', 'tug_saturation_fraction',
                'observer_rms_position_error_m', 'measurement_rms_position_error_m',
                'observer_rms_heading_error_deg', 'bias_rms_error_rel', 'station_keeping_rms_tracking_error_m',
                'thrust_rate_rms_n_per_s', 'thrust_hf_share', 'mean_thrust_n', 'delivered_thrust_rate_rms_n_per_s',
                'delivered_thrust_hf_share', 'delivered_mean_thrust_n', 'thrust_impulse_ns',
                'rejected_messages', 'faults', 'consequence', 'bag', 'bag_state', 'message_counts'}


def tugdp_run(env: dict[str, str], *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', *args], cwd=ROOT, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def finished(proc: subprocess.Popen[str], timeout: float = 240.0) -> tuple[str, str]:
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, f'tugdp run failed ({proc.returncode}):\n{err[-3000:]}'
    return out, err


@pytest.fixture(scope='module')
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    env = dict(os.environ)
    base = tmp_path_factory.mktemp('runs')
    out = {'nodes': base / 'nodes', 'in-process': base / 'inproc'}
    common = ('--seed', str(SEED), '--duration', str(DURATION_S))
    finished(tugdp_run(env, *common, '--out', str(out['nodes'])))
    finished(tugdp_run(env, *common, '--in-process', '--out', str(out['in-process'])))
    return out


def summary(d: Path) -> dict:
    return json.loads((d / 'summary.json').read_text())


def messages(bag_dir: Path) -> dict[str, list]:
    """Every message of a bag deserialised by the independent rosbags library."""
    from rosbags.highlevel import AnyReader
    out: dict[str, list] = {}
    with AnyReader([bag_dir]) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return out


def test_summary_has_every_key_and_the_run_is_complete(runs: dict[str, Path]) -> None:
    for mode, d in runs.items():
        s = summary(d)
        assert set(s) == SUMMARY_KEYS, set(s) ^ SUMMARY_KEYS
        assert s['mode'] == mode and s['seed'] == SEED and s['scenario'] == 'paper'
        assert s['steps'] == round(DURATION_S / 0.1) and s['sim_duration_s'] == pytest.approx(DURATION_S)
        assert s['missed_deadlines'] == 0
        assert 0.0 <= s['min_tug_thrust_n'] <= s['max_tug_thrust_n'] <= 0.5


def test_bag_is_read_by_rosbags_and_counts_match(runs: dict[str, Path]) -> None:
    import yaml
    d = runs['nodes']
    msgs = messages(d / 'bag')
    counts = summary(d)['message_counts']
    assert {t: len(v) for t, v in msgs.items()} == counts
    assert {'/clock', '/ship/state', '/sensors/measurement', '/observer/state', '/guidance/reference',
            '/control/wrench', '/tugs/command', '/tugs/status', '/allocation/status', '/system/exit',
            '/system/outcome'} <= set(counts)
    n = round(DURATION_S / 0.1) + 1
    assert counts['/clock'] == counts['/ship/state'] == counts['/tugs/command'] == n
    # log times are sim time: the k-th state is logged at k h
    assert [t for t, _ in msgs['/ship/state']] == [k * 100_000_000 for k in range(n)]
    meta = yaml.safe_load((d / 'bag' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    declared = {e['topic_metadata']['name']: e['message_count'] for e in meta['topics_with_message_count']}
    assert {t: n for t, n in declared.items() if n} == counts  # and a topic nothing was sent on (system/fleet here)
    assert declared.get('/system/fleet') == 0


def test_mcap_is_a_ros2_profile_file_with_schemas_qos_and_statistics(runs: dict[str, Path]) -> None:
    from mcap.reader import make_reader
    (path,) = (runs['nodes'] / 'bag').glob('*.mcap')
    with path.open('rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summ = reader.get_summary()
    assert summ is not None and summ.statistics is not None
    assert summ.statistics.message_count == sum(summary(runs['nodes'])['message_counts'].values())
    for ch in summ.channels.values():
        schema = summ.schemas[ch.schema_id]
        assert ch.message_encoding == 'cdr' and schema.encoding == 'ros2msg'
        assert 'offered_qos_profiles' in ch.metadata and 'reliability: reliable' in ch.metadata['offered_qos_profiles']
    state = next(summ.schemas[c.schema_id] for c in summ.channels.values() if c.topic == '/ship/state')
    text = state.data.decode()
    assert state.name == 'tugdp_msgs/msg/ShipState'
    assert ('=' * 80 + '\nMSG: std_msgs/Header') in text and 'MSG: builtin_interfaces/Time' in text


def test_recorder_lost_nothing(runs: dict[str, Path]) -> None:
    logs = runs['nodes'] / 'logs'
    names = graph.start_order(4)
    reports = [json.loads(p.read_text()) for p in logs.glob('*.json') if p.stem in names]  # not launcher.json
    assert {r['node'] for r in reports} == set(names)  # every node of the graph, each tug
    published: dict[str, int] = {}
    for r in reports:
        for t, c in r['published'].items():
            published[t] = published.get(t, 0) + c
    recorder = next(r for r in reports if r['node'] == 'recorder')
    assert recorder['recorded'] == published
    assert summary(runs['nodes'])['message_counts'] == published


def test_node_run_equals_in_process_run(runs: dict[str, Path]) -> None:
    a, b = messages(runs['nodes'] / 'bag'), messages(runs['in-process'] / 'bag')
    truth_a, truth_b = a['/ship/state'], b['/ship/state']
    assert len(truth_a) == len(truth_b)
    for (ta, ma), (tb, mb) in zip(truth_a, truth_b, strict=True):
        assert ta == tb
        for f in ('eta', 'nu', 'b', 'eta_w', 'xi'):
            assert np.max(np.abs(getattr(ma, f) - getattr(mb, f))) <= 1e-9, (ta, f)
        assert abs(ma.psi_unwrapped - mb.psi_unwrapped) <= 1e-9
    # every other data topic carries the same values too (exact by design, not by tolerance)
    for topic in ('/sensors/measurement', '/observer/state', '/guidance/reference', '/control/wrench',
                  '/allocation/status', '/tugs/command', '/tugs/status', '/dp/consequence',
                  *('/' + t for t in graph.AT_SCENE_RATE)):
        assert len(a[topic]) == len(b[topic]), topic
        for (ta, ma), (tb, mb) in zip(a[topic], b[topic], strict=True):
            assert ta == tb and repr(ma) == repr(mb), (topic, ta)
    sa, sb = summary(runs['nodes']), summary(runs['in-process'])
    for k in SUMMARY_KEYS - {'mode', 'wall_time_s', 'real_time_factor', 'bag', 'message_counts'}:
        assert sa[k] == sb[k], k


def test_scene_is_recorded_at_its_rate_on_its_steps(runs: dict[str, Path]) -> None:
    """The recorder draws the scene at scene.rate_hz of sim time (and on the last step), each
    message logged at its step's t_k, the hull at the truth's odometry pose."""
    sc = bundled.load('paper').with_values(run__duration_s=DURATION_S)
    s = scene_core.from_values(sc)
    expected = [k * 100_000_000 for k in range(round(DURATION_S / 0.1) + 1) if s.publishes(k)]
    assert len(expected) == s.count() == round(DURATION_S * sc['scene.rate_hz']) + 1
    msgs = messages(runs['nodes'] / 'bag')
    for topic in graph.AT_SCENE_RATE:
        assert [t for t, _ in msgs['/' + topic]] == expected, topic
    for (_, odom), (_, markers) in zip(msgs['/scene/odometry'], msgs['/scene/markers'], strict=True):
        hull = next(m for m in markers.markers if m.ns == 'hull')
        assert repr(hull.pose) == repr(odom.pose.pose) and hull.header.stamp == odom.header.stamp
    report = json.loads((runs['nodes'] / 'logs' / 'recorder.json').read_text())
    assert {t: n for t, n in report['published'].items() if t.startswith('/scene/')} == {
        '/' + t: len(expected) for t in graph.AT_SCENE_RATE}
    assert report['scene_rejected'] == {} and sum(report['rejected'].values()) == 0


def test_summary_is_a_function_of_the_bag(runs: dict[str, Path]) -> None:
    from tugdp_analysis import summary as summ
    d = runs['nodes']
    again = summ.from_bag(d / 'bag')
    assert again == summary(d)


def test_graph_truth_isolation_and_sigint_leaves_a_readable_bag(tmp_path: Path) -> None:
    from tugdp_dev import skeleton
    from tugdp_ros.tool import ToolNode
    env = dict(os.environ)
    out = tmp_path / 'paced'
    proc = tugdp_run(env, '--seed', str(SEED), '--duration', '600', '--real-time-factor', '20', '--out', str(out))
    try:
        with ToolNode('tugdp_test_probe') as tool:
            probe = tool.node
            progress = waits.Progress(tool)
            want = {'plant', 'sensors', 'observer', 'guidance', 'smc', 'allocator', 'recorder'}
            waits.spin_until(tool, lambda: want <= set(probe.get_node_names()),
                             f'the nodes {sorted(want)} in the graph', proc=proc)
            waits.sim_time_started(out, proc)
            # sim time runs, so the nodes have matched each other: wait until the probe has
            # discovered their endpoints too, the writer and every reader of each per-step topic
            per_step = {(t if t.startswith('/') else '/' + t): skeleton.readers(t) for t in skeleton.PER_STEP}
            waits.spin_until(tool, lambda: all(probe.count_subscribers(t) >= n and probe.count_publishers(t) >= 1
                                               for t, n in per_step.items()),
                             f'the probe to see the writer and the readers of every per-step topic {per_step}',
                             proc=proc)
            subs = {n: {t for t, _ in probe.get_subscriber_names_and_types_by_node(n, '/')} for n in want}
            pubs = {n: {t for t, _ in probe.get_publisher_names_and_types_by_node(n, '/')} for n in want}
            for n in ('observer', 'guidance', 'smc', 'allocator'):
                assert '/ship/state' not in subs[n], f'{n} subscribes to the truth'
            assert '/ship/state' in subs['sensors'] and '/ship/state' in subs['recorder']
            for t in graph.AT_SCENE_RATE:  # the recorder draws the scene from the truth: no node reads it
                assert '/' + t in pubs['recorder'] and not any('/' + t in subs[n] for n in want), t
            assert '/ship/state' in pubs['plant'] and '/clock' in pubs['plant']
            assert subs['observer'] >= {'/sensors/measurement', '/tugs/status'}  # the delivered wrench
            assert subs['smc'] >= {'/observer/state', '/guidance/reference'}
            assert subs['allocator'] >= {'/control/wrench'} and subs['plant'] >= {'/tugs/command'}
            # the bench's graph floor (tugdp_dev.skeleton) carries each per-step topic to as many readers
            for name, n in per_step.items():
                assert probe.count_subscribers(name) == n, name
            # steps for the bag, however fast the checks were: 20 s of sim time, 200 steps done
            progress.reached(20.0, proc=proc)
    finally:  # stopped however the checks went
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=90)
    assert proc.returncode == 130, err[-2000:]
    assert not (out / 'summary.json').exists()
    left = subprocess.run(['pgrep', '-f', str(out / 'params.yaml')], capture_output=True, text=True)
    assert left.stdout.strip() == '', f'processes left behind: {left.stdout}'
    msgs = messages(out / 'bag')
    n = len(msgs['/ship/state'])
    assert 10 < n < 6001
    assert len(msgs['/clock']) == n


@pytest.mark.parametrize('pkg,exe,missing', [('tugdp_observer', 'observer', 'ship.M'),
                                              ('tugdp_allocation', 'allocator', 'tugs.contact_x_m')])
def test_node_without_parameters_names_the_missing_one(pkg: str, exe: str, missing: str) -> None:
    from ament_index_python.packages import get_package_prefix
    path = Path(get_package_prefix(pkg)) / 'lib' / pkg / exe
    r = subprocess.run([str(path)], env=dict(os.environ), capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert 'parameters not set' in r.stderr and f"'{missing}'" in r.stderr and 'Traceback' not in r.stderr, r.stderr


def test_node_with_a_bad_parameter_names_it(tmp_path: Path) -> None:
    from ament_index_python.packages import get_package_prefix

    from tugdp_sim import launching
    params = launching.parameters(bundled.load('paper'), SEED, {})
    params['allocator']['ros__parameters']['tugs']['f_max_n'] = [0.5, 0.5, -0.5, 0.5]
    f = tmp_path / 'params.yaml'
    launching.write_parameters(f, params)
    path = Path(get_package_prefix('tugdp_allocation')) / 'lib' / 'tugdp_allocation' / 'allocator'
    r = subprocess.run([str(path), '--ros-args', '--params-file', str(f)], env=dict(os.environ),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "parameter 'tugs.f_max_n'" in r.stderr and '-0.5' in r.stderr and 'Traceback' not in r.stderr, r.stderr


def test_run_writes_the_figures_from_its_bag(runs: dict[str, Path]) -> None:
    from PIL import Image

    from tugdp_analysis.plot import FIGURES
    for mode, d in runs.items():
        for name in FIGURES:
            img = np.asarray(Image.open(d / 'plots' / name).convert('L'), dtype=float)
            assert img.shape[0] > 400 and img.shape[1] > 800, (mode, name)
            assert img.std() > 5.0, (mode, name)  # not blank: axes, lines, text
        assert (d / 'berthing.mp4').stat().st_size > 10_000, mode  # the animation beside them


def test_missed_deadlines_hold_the_last_command_and_are_reported(tmp_path: Path) -> None:
    out = tmp_path / 'tight'
    proc = tugdp_run(dict(os.environ), '--seed', str(SEED), '--duration', '10', '--deadline', '0.001',
                     '--out', str(out))
    _, err = finished(proc)
    s = summary(out)
    plant = json.loads((out / 'logs' / 'plant.json').read_text())
    assert s['missed_deadlines'] == plant['missed_deadlines'] > 0
    assert s['steps'] == 100 and plant['finished']
    assert f'{s["missed_deadlines"]} missed deadlines' in err


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_node_stops_cleanly_on_a_signal(tmp_path: Path, sig: signal.Signals) -> None:
    """On the executor the nodes use (EventsExecutor by default): exit 0, report written."""
    from ament_index_python.packages import get_package_prefix

    from tugdp_sim import launching
    f = tmp_path / 'params.yaml'
    launching.write_parameters(f, launching.parameters(bundled.load('paper'), SEED, {}))
    report = tmp_path / 'sensors.json'
    exe = Path(get_package_prefix('tugdp_sim')) / 'lib' / 'tugdp_sim' / 'sensors'
    p = subprocess.Popen([str(exe), '--ros-args', '-r', '__node:=sensors', '--params-file', str(f), '-p',
                          f'report_file:={report}'], env=dict(os.environ), stderr=subprocess.PIPE, text=True)
    assert p.stderr is not None
    err = waits.Lines(p.stderr)
    try:
        up_and_spinning(p)
        p.send_signal(signal.SIGUSR1)  # what the launcher sends before it kills a node that hangs
        err.wait_for('most recent call first', 'the stack dump SIGUSR1 asks for')
        assert p.poll() is None, err.text()  # a stack dump, not a stop
        p.send_signal(sig)
        p.wait(timeout=10)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=10)
    text = err.text()
    assert p.returncode == 0, text  # within the 10 s guard above; how fast: the bench's node-death figures
    assert json.loads(report.read_text())['node'] == 'sensors'
    assert 'node.py' in text, text  # every thread's Python stack


def up_and_spinning(p: subprocess.Popen[str], name: str = 'sensors') -> None:
    """Wait until node `name` spins: a probe offers a writer on each topic the node reads,
    and the node, once its subscriptions matched, says so on system/ready (a timer of its
    executor: it only fires while the node spins)."""
    from tugdp_core import graph
    from tugdp_msgs.msg import Handshake
    from tugdp_ros import qos
    from tugdp_ros.convert import message_class
    from tugdp_ros.tool import ToolNode
    spec = graph.NODES[name]
    reads = set(spec.reads + spec.listens) | ({graph.CLOCK} if spec.sim_time else set())
    ready: list[str] = []
    with ToolNode('tugdp_test_writers') as tool:
        for t in sorted(reads):
            tool.node.create_publisher(message_class(graph.TYPES[t]), t, qos.PUB)
        tool.node.create_subscription(Handshake, graph.READY, lambda m: ready.append(m.node), qos.SUB)
        waits.spin_until(tool, lambda: name in ready, f'{name} on {graph.READY}', timeout_s=30.0, proc=p)


def interrupted_when_spinning(p: subprocess.Popen[str]) -> tuple[float, str, str]:
    """SIGINT to the peer tests/peers/hang_at_exit.py once it says SPINNING; (wall seconds
    until it exited, its stderr, its stdout)."""
    assert p.stdout is not None and p.stderr is not None
    out, err = waits.Lines(p.stdout), waits.Lines(p.stderr)
    try:
        out.wait_for('SPINNING', 'the peer to spin')
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        p.wait(timeout=10)
        return time.monotonic() - t0, err.text(), out.text()
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=10)


def test_a_node_whose_exit_hangs_is_ended_by_its_watchdog() -> None:
    """A teardown longer than TEARDOWN_S (1 s here): the stacks go to stderr, exit code 1."""
    p = subprocess.Popen([sys.executable, str(ROOT / 'tests' / 'peers' / 'hang_at_exit.py')], env=dict(os.environ),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    took_s, err, _ = interrupted_when_spinning(p)
    assert p.returncode == 1
    assert took_s >= 1.0  # not before TEARDOWN_S (how soon after: wall time, a bench matter)
    assert 'most recent call first' in err and 'hang_at_exit.py' in err and 'in finish' in err, err


def test_an_interrupted_node_skips_the_interpreters_exit_and_leaves_nothing(tmp_path: Path) -> None:
    """A node stopped before it was done (the run is failing) ends with os._exit once its
    report is written and rclpy torn down: its exit code, its output flushed, no atexit hook
    run (the interpreter's exit is what it skips), and no shared memory of its left behind."""
    from tugdp_ros import shm
    report = tmp_path / 'hanging.json'
    before = set(shm.dead_segments())
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONUNBUFFERED'}  # a pipe: block-buffered
    p = subprocess.Popen([sys.executable, str(ROOT / 'tests' / 'peers' / 'hang_at_exit.py'), 'clean',
                          '--ros-args', '-p', f'report_file:={report}'], env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, err, text = interrupted_when_spinning(p)
    assert p.returncode == json.loads(report.read_text())['exit_code'] == 0, err[-2000:]
    assert 'FINISHED' in text and 'INTERPRETER EXIT' not in text, text
    assert set(shm.dead_segments()) <= before


def test_a_node_whose_rclpy_teardown_hangs_after_its_work_ends_as_teardown_hung(tmp_path: Path) -> None:
    """finish() done (report written, exit code 0), then destroy_node spins holding the GIL: the
    SIGALRM watchdog dumps the stacks and ends the process with TEARDOWN_HUNG, which the launcher
    takes as a warning, not a failure; any other exit code stays a failure."""
    from types import SimpleNamespace

    from tugdp_ros import launcher
    report = tmp_path / 'hanging.json'
    p = subprocess.Popen([sys.executable, str(ROOT / 'tests' / 'peers' / 'hang_at_exit.py'), 'teardown',
                          '--ros-args', '-p', f'report_file:={report}'], env=dict(os.environ),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    took_s, err, _ = interrupted_when_spinning(p)
    assert p.returncode == lifecycle.TEARDOWN_HUNG == -signal.SIGALRM, err[-2000:]
    assert took_s >= lifecycle.INTERRUPTED_TEARDOWN_S  # not before its bound (interrupted: the shorter one)
    assert 'most recent call first' in err and 'in destroy_node' in err and 'in teardown' in err, err
    assert json.loads(report.read_text())['exit_code'] == 0
    system = SimpleNamespace(out=tmp_path)
    proc = launcher.Proc(name='hanging', popen=None, log=None, report=report)  # type: ignore[arg-type]
    assert launcher.System.exit_problem(system, proc, lifecycle.TEARDOWN_HUNG) is None
    assert 'exited with code 1' in launcher.System.exit_problem(system, proc, 1)
    report.write_text(json.dumps({'exit_code': 1}))  # the node had failed before its teardown hung
    assert 'exited with code -14' in launcher.System.exit_problem(system, proc, lifecycle.TEARDOWN_HUNG)


def test_a_node_whose_rclpy_teardown_crashes_after_its_work_is_a_warning(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    """finish() done (report written, exit code 0), then a SIGSEGV in destroy_node: the stack is
    in the log and the launcher warns, naming the signal; a node that had failed stays a failure."""
    from types import SimpleNamespace

    from tugdp_ros import launcher
    report = tmp_path / 'hanging.json'
    p = subprocess.Popen([sys.executable, str(ROOT / 'tests' / 'peers' / 'hang_at_exit.py'), 'crash',
                          '--ros-args', '-p', f'report_file:={report}'], env=dict(os.environ),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, err, _ = interrupted_when_spinning(p)
    assert p.returncode == -signal.SIGSEGV and p.returncode in lifecycle.TEARDOWN_CRASHED, err[-2000:]
    assert 'Segmentation fault' in err and 'in destroy_node' in err and 'in teardown' in err, err
    assert json.loads(report.read_text())['exit_code'] == 0
    system = SimpleNamespace(out=tmp_path)
    proc = launcher.Proc(name='hanging', popen=None, log=None, report=report)  # type: ignore[arg-type]
    assert launcher.System.exit_problem(system, proc, -signal.SIGSEGV) is None
    assert "hanging had done its work when rclpy's teardown crashed (SIGSEGV" in capsys.readouterr().err
    report.write_text(json.dumps({'exit_code': 1}))
    assert 'exited with code -11' in launcher.System.exit_problem(system, proc, -signal.SIGSEGV)


def test_unacknowledged_exit_diagnostics_are_judged_by_what_the_recorder_recorded(tmp_path: Path) -> None:
    """A node whose only fault is that no subscriber acknowledged its exit counts (exit 1,
    or its teardown hung after that): a warning if the recorder's report lists them as
    recorded, a failure naming the node if not; any other unacknowledged topic fails at once."""
    from tugdp_ros import launcher
    logs = tmp_path / 'logs'
    logs.mkdir()

    def proc(name: str, report: dict[str, object]) -> launcher.Proc:
        (logs / f'{name}.json').write_text(json.dumps(report))
        return launcher.Proc(name=name, popen=None, log=None, report=logs / f'{name}.json')  # type: ignore[arg-type]

    unacked = {'exit_code': 1, 'unacked': ['/system/exit']}
    system = launcher.System(tmp_path, tmp_path / 'params.yaml', {})
    system.procs = {'allocator': proc('allocator', unacked), 'smc': proc('smc', unacked),
                    'observer': proc('observer', {'exit_code': 1, 'unacked': ['/observer/state']}),
                    'recorder': proc('recorder', {'exit_code': 0, 'exits_recorded': ['allocator', 'plant']})}
    assert system.exit_problem(system.procs['allocator'], lifecycle.TEARDOWN_HUNG) is None
    assert system.exit_problem(system.procs['smc'], 1) is None
    assert 'observer: exited with code 1' in system.exit_problem(system.procs['observer'], 1)
    problems = system.unconfirmed_problems()
    assert len(problems) == 1 and problems[0].startswith('smc: exited with code 1') and 'not in the bag' in problems[0]


def test_an_adaptive_kalman_filter_in_a_jonswap_sea_runs_as_nodes_equal_to_in_process(tmp_path: Path) -> None:
    """The other observer, its wave model following its estimate, in the sea of components: the
    node system's every data topic equals the in-process loop's, message for message."""
    sc = tmp_path / 'kalman-jonswap.yaml'
    sc.write_text('extends: sea-jonswap\n'
                  'meta:\n'
                  '  name: {value: kalman-jonswap, source: ours, reason: "test"}\n'
                  '  description: {value: "sea-jonswap, the adaptive Kalman filter", source: ours, reason: "test"}\n'
                  'overrides:\n'
                  '  observer.kind: {value: kalman, source: ours, reason: "test"}\n'
                  '  observer.adapt_omega: {value: true, source: ours, reason: "test"}\n')
    env = dict(os.environ)
    common = ('--scenario', str(sc), '--seed', str(SEED), '--duration', str(DURATION_S))
    finished(tugdp_run(env, *common, '--out', str(tmp_path / 'nodes')))
    finished(tugdp_run(env, *common, '--in-process', '--out', str(tmp_path / 'inproc')))
    a, b = messages(tmp_path / 'nodes' / 'bag'), messages(tmp_path / 'inproc' / 'bag')
    for (_, ma), (_, mb) in zip(a['/ship/state'], b['/ship/state'], strict=True):
        assert np.max(np.abs(ma.xi - mb.xi)) <= 1e-9 and np.max(np.abs(ma.eta - mb.eta)) <= 1e-9
    for topic in ('/sensors/measurement', '/observer/state', '/control/wrench', '/tugs/command', '/tugs/status'):
        assert len(a[topic]) == len(b[topic]) == round(DURATION_S / 0.1) + 1, topic
        for (ta, ma), (tb, mb) in zip(a[topic], b[topic], strict=True):
            assert ta == tb and repr(ma) == repr(mb), (topic, ta)
    omega = np.array([m.omega_hat for _, m in a['/observer/state']])
    assert np.array_equal(omega[0], [0.8976] * 3) and not np.array_equal(omega[-1], omega[0])  # it adapted
    assert len(a['/observer/state'][-1][1].covariance) == 15


def test_navsatfix_sensors_run_as_nodes_through_the_converter_equal_to_in_process(tmp_path: Path) -> None:
    """sensors.output: navsatfix as nodes: the drivers publish sensor_msgs/NavSatFix at the
    GNSS rate and sensor_msgs/Imu at the gyro rate, the navsat node makes the measurement of
    them, and every data topic (those two too) equals the in-process loop's, message for
    message; the measurement is today's sensors' but for the round trip's rounding."""
    env = dict(os.environ)
    duration = 20.0  # 201 steps: every sensor's rate and the chain's replay, at a third of the others' cost
    common = ('--scenario', 'sensors-navsatfix', '--seed', str(SEED), '--duration', str(duration))
    finished(tugdp_run(env, *common, '--out', str(tmp_path / 'nodes')))
    finished(tugdp_run(env, *common, '--in-process', '--out', str(tmp_path / 'inproc')))
    a, b = messages(tmp_path / 'nodes' / 'bag'), messages(tmp_path / 'inproc' / 'bag')
    steps = round(duration / 0.1) + 1
    assert len(a['/sensors/fix']) == (steps + 1) // 2 and len(a['/sensors/imu']) == steps  # 5 Hz and 10 Hz
    fix, imu = a['/sensors/fix'][1][1], a['/sensors/imu'][1][1]
    assert (fix.header.frame_id, imu.header.frame_id) == ('base_link', 'base_link')
    assert fix.status.status == 0 and fix.position_covariance_type == 2 and imu.angular_velocity_covariance[0] == -1
    for topic in ('/sensors/fix', '/sensors/imu', '/sensors/measurement', '/observer/state', '/control/wrench',
                  '/tugs/command', '/tugs/status'):
        assert len(a[topic]) == len(b[topic]), topic
        for (ta, ma), (tb, mb) in zip(a[topic], b[topic], strict=True):
            assert ta == tb and repr(ma) == repr(mb), (topic, ta)
    reports = {p.stem for p in (tmp_path / 'nodes' / 'logs').glob('*.json')}  # each node's exit report
    assert {'drivers', 'navsat'} <= reports and 'sensors' not in reports
    from tugdp_sim import bundled, closed_loop
    today = closed_loop.simulate(bundled.load('paper'), seed=SEED, duration_s=duration)
    y = np.array([m.y for _, m in a['/sensors/measurement']])
    assert np.max(np.abs(y - today.series['y'])) < 1e-6
    # the chain on the recorded sensors, no plant: its commands are the closed loop's, bit for bit
    r = subprocess.run([sys.executable, '-m', 'tugdp_analysis.replay', str(tmp_path / 'nodes' / 'bag'), '--chain',
                        '--tolerance', '0'], env=env, capture_output=True, text=True, timeout=240, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    for topic in ('/sensors/measurement', '/observer/state', '/guidance/reference', '/control/wrench',
                  '/tugs/command', '/allocation/status'):
        assert f'{topic}: {steps} messages, max |difference| 0 (equal)' in r.stdout, (topic, r.stdout)
    # and in wall time at x5, the chain off the lockstep (each node on its trigger, best-effort sensor
    # readers): it answers at least 99 % of the steps, those within 1e-3 of the closed loop's
    r = subprocess.run([sys.executable, '-m', 'tugdp_analysis.replay', str(tmp_path / 'nodes' / 'bag'), '--chain',
                        '--clock', 'wall', '--rate', '5'], env=env, capture_output=True, text=True, timeout=240,
                       cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert r.stdout.count('of the recorded steps answered') == 6, r.stdout
