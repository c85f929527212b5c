"""Faults and bad input: tug loss, GNSS outage and outliers, a dying node, garbage on every
input topic, bad parameters and scenario files."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import waits

ROOT = Path(__file__).resolve().parent.parent
SEED = 5


def tugdp_run(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', '--no-plots', *args], cwd=ROOT,
                            env=dict(os.environ), text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def short(tmp_path: Path, base: str, **overrides: object) -> Path:
    """A 60 s version of a bundled fault scenario, faults moved early."""
    lines = [f'extends: {(ROOT / "src/tugdp_sim/scenarios" / base).with_suffix(".yaml")}',
             'meta:', f'  name: {{value: {base}-short, source: ours, reason: "test"}}',
             '  description: {value: "shortened for a test", source: ours, reason: "test"}', 'overrides:']
    lines += [f'  {k.replace("__", ".")}: {{value: {json.dumps(v)}, source: ours, reason: "test"}}'
              for k, v in {'run__duration_s': 60.0, **overrides}.items()]
    f = tmp_path / f'{base}-short.yaml'
    f.write_text('\n'.join(lines) + '\n')
    return f


@pytest.mark.parametrize('name', ['tug-loss', 'gnss-outage'])
def test_bundled_fault_scenarios_end_at_b(name: str, shared_runs: dict) -> None:
    from tugdp_sim import metrics
    run = shared_runs[(name, None, False)]  # the scenario's own seed, simulated in-process once for the suite
    m = metrics.compute(run.series, run.scenario)
    assert m['final_position_error_m'] <= 0.1 and np.all(np.isfinite(run.series['f']))


@pytest.mark.system
def test_tug_loss_across_the_nodes(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader
    f = short(tmp_path, 'tug-loss', faults__tug_lost_s=20.0, faults__tug_back_s=40.0)
    out = tmp_path / 'run'
    # the faults are tested, not the process boundary: the composed layout (one process)
    p = tugdp_run('--scenario', str(f), '--seed', str(SEED), '--layout', 'composed', '--out', str(out))
    _, err = p.communicate(timeout=240)
    assert p.returncode == 0, err[-2000:]
    s = json.loads((out / 'summary.json').read_text())
    loss = s['faults']['tug_loss']
    assert loss['steps_without_it'] == 200 and loss['thrust_of_lost_tug_while_lost_n'] == 0.0
    assert loss['unreachable_directions_while_lost'] == ['+X', '+Y', '-N']
    with AnyReader([out / 'bag']) as r:
        conns = [c for c in r.connections if c.topic in ('/tugs/command', '/allocation/status')]
        for c, t, raw in r.messages(connections=conns):
            m = r.deserialize(raw, c.msgtype)
            lost = 20e9 <= t < 40e9
            assert list(m.available) == [not lost, True, True, True], t
            if c.topic == '/tugs/command':
                assert np.all(np.isfinite(m.force)) and (m.force[0] == 0.0 if lost else True)
            else:
                assert bool(m.unreachable.any()) == lost
    # the node run equals the in-process run of the same faulty scenario
    inproc = tmp_path / 'inproc'
    q = tugdp_run('--scenario', str(f), '--seed', str(SEED), '--in-process', '--out', str(inproc))
    q.communicate(timeout=240)
    t = json.loads((inproc / 'summary.json').read_text())
    for k in ('final_position_error_m', 'max_tracking_error_m', 'faults'):
        assert s[k] == t[k], k


@pytest.mark.system
def test_gnss_outage_and_outliers_across_the_nodes(tmp_path: Path) -> None:
    f = short(tmp_path, 'gnss-outage', faults__gnss_outage_s=[20.0, 35.0], faults__gnss_outlier_probability=0.05)
    out = tmp_path / 'run'
    # the faults are tested, not the process boundary: the composed layout (one process)
    p = tugdp_run('--scenario', str(f), '--seed', str(SEED), '--layout', 'composed', '--out', str(out))
    _, err = p.communicate(timeout=240)
    assert p.returncode == 0, err[-2000:]
    s = json.loads((out / 'summary.json').read_text())
    outage, outliers = s['faults']['gnss_outage'], s['faults']['gnss_outliers']
    assert outage['max_time_without_fix_s'] == pytest.approx(15.1, abs=0.11)
    assert outage['observer_max_error_during_m'] > outage['observer_max_error_before_m']  # dead reckoning drifts
    assert outliers['outliers_injected'] > 5 and outliers['outliers_rejected'] == outliers['outliers_injected']
    assert outliers['good_fixes_rejected'] == 0


def _pid_of(out: Path, exe: str) -> int:
    r = subprocess.run(['pgrep', '-f', f'lib/.*/{exe} --ros-args.*{out}'], capture_output=True, text=True)
    pids = [int(p) for p in r.stdout.split()]
    assert len(pids) == 1, r.stdout
    return pids[0]


@pytest.mark.system
def test_killing_the_observer_stops_the_run_and_leaves_a_readable_bag(tmp_path: Path) -> None:
    from rclpy.qos import QoSProfile
    from rosbags.highlevel import AnyReader
    from rosgraph_msgs.msg import Clock

    from tugdp_ros.tool import ToolNode
    out = tmp_path / 'run'
    p = tugdp_run('--seed', str(SEED), '--duration', '600', '--real-time-factor', '10', '--out', str(out))
    waits.sim_time_started(out, p)
    # kill it 5 s of sim time in (some 50 steps recorded), as a probe sees /clock
    sim_s = [0.0]
    with ToolNode('tugdp_test_clock') as probe:
        probe.node.create_subscription(Clock, '/clock', lambda m: sim_s.__setitem__(0, m.clock.sec),
                                       QoSProfile(depth=1))
        waits.spin_until(probe, lambda: sim_s[0] >= 5, '/clock at 5 s of sim time', proc=p)
    os.kill(_pid_of(out, 'observer'), signal.SIGKILL)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 1 and 'node observer died' in err, err[-2000:]
    # the run ended at the death, not at its end (600 s of sim): how fast it ends (the target:
    # within 2 s of wall time) is a benchmark figure, `bench --death-only` (docs/performance.md)
    from tugdp_sim import bag
    last_clock_s = max(m.log_time_ns for m in bag.read(out / 'bag', ['/clock'])) * 1e-9
    assert 5.0 <= last_clock_s < 300.0, last_clock_s
    summary = json.loads((out / 'summary.json').read_text())  # what the bag holds, marked failed
    assert 'node observer died' in summary['failed'] and not summary['bag_state']['partial']
    left = subprocess.run(['pgrep', '-f', str(out / 'params.yaml')], capture_output=True, text=True)
    assert left.stdout.strip() == ''
    # the killed observer, a writer to the others' shared-memory ports, kept them counted as
    # used after their listeners closed them: the launcher removed them for the next run
    from tugdp_ros import shm
    events = json.loads((out / 'logs' / 'launcher.json').read_text())
    assert any(n.startswith('fastrtps_port') for n in events['stale_dds_removed_after']), events
    assert shm.unheld_ports(shm.domain_ports(int(os.environ['ROS_DOMAIN_ID']))) == []
    with AnyReader([out / 'bag']) as r:
        n = sum(1 for c, t, raw in r.messages() if r.deserialize(raw, c.msgtype) is not None)
    assert n > 100


GARBAGE_TOPICS = ('/ship/state', '/sensors/measurement', '/allocation/status', '/observer/state',
                  '/guidance/reference', '/control/wrench', '/tugs/status', '/tugs/command')


@pytest.mark.system
def test_garbage_on_every_input_topic_is_rejected_and_never_reaches_the_tugs(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader
    out = tmp_path / 'run'
    p = tugdp_run('--seed', str(SEED), '--duration', '300', '--real-time-factor', '20', '--out', str(out))
    waits.sim_time_started(out, p)
    g = subprocess.run([sys.executable, str(ROOT / 'tests' / 'peers' / 'garbage.py'), *GARBAGE_TOPICS],
                       env=dict(os.environ), capture_output=True, text=True, timeout=120)
    assert g.returncode == 0, g.stderr
    sent = json.loads(g.stdout)
    _, err = p.communicate(timeout=240)
    assert p.returncode == 0, err[-2000:]
    s = json.loads((out / 'summary.json').read_text())
    rejected: dict[str, int] = {}
    for per_node in s['rejected_messages'].values():
        for topic, n in per_node.items():
            rejected[topic] = rejected.get(topic, 0) + n
    from tugdp_core import graph
    for topic in GARBAGE_TOPICS:  # every consumer of the topic (the recorder keeps it all) rejects each
        consumers = [n for n in graph.readers(topic.lstrip('/'), 4) if n != graph.RECORDER]
        assert rejected.get(topic, 0) == sent[topic] * len(consumers), (topic, consumers, rejected, sent)
    with AnyReader([out / 'bag']) as r:
        conns = [c for c in r.connections if c.topic == '/tugs/command']
        forces = [np.asarray(r.deserialize(raw, c.msgtype).force) for c, _, raw in r.messages(connections=conns)]
    # the recorder keeps everything, the garbage too: no NaN anywhere, and exactly one valid
    # command per step (the garbage's default forces are empty now that per-tug fields are
    # unbounded, its one set of four is out of range)
    assert len(forces) == 3001 + sent['/tugs/command'] and all(np.all(np.isfinite(f)) for f in forces)
    valid = sum(1 for f in forces if f.shape == (4,) and np.all((f >= 0.0) & (f <= 0.5)))
    assert valid == 3001
    assert s['missed_deadlines'] == 0 and s['steps'] == 3000


@pytest.mark.parametrize('override,key,needle', [
    ('tugs.f_max_n: {value: [0.5, 0.5, -0.5, 0.5], source: ours, reason: t}', 'tugs.f_max_n', '-0.5'),
    ('ship.M: {value: [[1, 0], [0, 1]], source: ours, reason: t}', 'ship.M', '3x3'),
    ('tugs.push_angle_deg: {value: [90.0, -90.0, 90.0, -90.0], source: ours, reason: t}', 'rank', 'tug'),
    ('smc.typo: {value: 1, source: ours, reason: t}', 'smc.typo', 'unknown'),
    ('run.seed: {value: "seven", source: ours, reason: t}', 'run.seed', 'integer'),
    ('faults.kill_node: {value: pilot, source: ours, reason: t}', 'faults.kill_node', 'not a node of the graph'),
    ('faults.pause_node: {value: plant, source: ours, reason: t}', 'faults.pause_node', 'but the plant'),
    ('sensors.output: {value: nmea, source: ours, reason: t}', 'sensors.output', 'not one of measurement'),
    ('run.clock: {value: sundial, source: ours, reason: t}', 'run.clock', 'not one of lockstep, wall'),
    ('recording.flush_period_s: {value: 0.25, source: ours, reason: t}', 'recording.flush_period_s', 'whole number'),
    ('ship.D: {value: [[-17.4, 0, 0], [0, 6.7, 0.5], [0, 0.5, 1.78]], source: ours, reason: t}', 'ship.D',
     'positive definite'),
])
def test_bad_scenario_file_gives_one_line_naming_the_key(tmp_path: Path, override: str, key: str, needle: str,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """The command's own process for the first case (exit 2, one line on stderr, no traceback);
    the tool's main() in this process for the others (the same code path, without the start-up)."""
    f = tmp_path / 'bad.yaml'
    f.write_text(f'extends: {ROOT / "src/tugdp_sim/scenarios/paper.yaml"}\n'
                 'meta:\n  name: {value: bad, source: ours, reason: t}\n'
                 '  description: {value: bad, source: ours, reason: t}\n'
                 f'overrides:\n  {override}\n')
    out = tmp_path / 'run'
    if key == 'tugs.f_max_n':
        p = tugdp_run('--scenario', str(f), '--out', str(out))
        _, err = p.communicate(timeout=120)
        code = p.returncode
    else:
        from tugdp_dev import run
        code = run.main(['--scenario', str(f), '--out', str(out)])
        err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and 'Traceback' not in err, err
    assert key in lines[0] and needle in lines[0] and str(f) in lines[0], lines[0]
    assert not (out / 'summary.json').exists()


@pytest.mark.parametrize('out', ['/proc/tugdp-no-such-dir', '/dev/null/run'])
def test_an_output_folder_that_cannot_be_made_is_one_line_naming_it(out: str,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    from tugdp_dev import run
    assert run.main(['--duration', '1', '--out', out]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err and f'--out {out}: cannot write there' in err, err
