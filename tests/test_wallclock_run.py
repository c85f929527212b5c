"""run.clock wall across the nodes: the plant steps on its own timer in wall time and holds the
latest force each tug reported, so a run takes its sim time over the real-time factor, and
while every report came within its period the run is the lockstep's, bit for bit."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.system
SEED, DURATION_S, RTF = 7, 30.0, 5.0


def _run(out: Path, *extra: str) -> dict:
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', 'dp-tuned', '--seed', str(SEED),
                        '--duration', str(DURATION_S), '--no-plots', '--out', str(out), *extra], cwd=ROOT,
                       env=dict(os.environ), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads((out / 'summary.json').read_text())


def _truth(bag_dir: Path) -> list[tuple[int, np.ndarray]]:
    from rosbags.highlevel import AnyReader
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic == '/ship/state']
        return [(t, np.array(reader.deserialize(raw, c.msgtype).eta)) for c, t, raw in reader.messages(conns)]


def test_a_wall_clock_run_takes_its_time_and_is_the_lockstep_while_the_chain_keeps_up(tmp_path: Path) -> None:
    lock = _run(tmp_path / 'lock')
    wall = _run(tmp_path / 'wall', '--clock', 'wall', '--real-time-factor', str(RTF))
    steps = round(DURATION_S / 0.1)
    plant = json.loads((tmp_path / 'wall' / 'logs' / 'plant.json').read_text())
    assert plant['clock'] == 'wall' and plant['steps'] == steps and plant['finished']
    assert sum(plant['command_age_steps'].values()) == steps and plant['command_age_ms']['n'] >= steps - 1
    assert plant['missed_deadlines'] == len(plant['late_periods'])
    # the end-to-end latency from the nodes' traces: a GNSS sample (5 Hz) to each of the four tugs
    g = wall['latency_ms']['gnss_to_command']
    assert g['n'] >= 4 * (steps // 2) - 8 and 0.0 < g['p50'] <= g['p99'] <= g['max']
    assert 'latency_ms' not in lock and 'timing' not in lock  # the lockstep runs without traces
    # each input's age when used, from the nodes' reports: the observer used a tug status every step
    timing = wall['timing']
    assert timing['input_age_ms']['observer']['tugs/status']['n'] >= steps - 2
    assert set(timing['watchdogs']) >= {'sensors', 'observer', 'smc', 'allocator', *(f'tug_{i}' for i in range(1, 5))}
    assert timing['command_age_at_plant_ms']['n'] >= steps - 1 and timing['late_periods'] == len(plant['late_periods'])
    # paced by the wall: N periods of h / x, not as fast as the chain goes
    assert wall['wall_time_s'] >= 0.95 * DURATION_S / RTF and lock['steps'] == wall['steps'] == steps
    a, b = _truth(tmp_path / 'lock' / 'bag'), _truth(tmp_path / 'wall' / 'bag')
    assert [t for t, _ in a] == [t for t, _ in b]  # every step t_k, in both
    first_late = min(plant['late_periods'], default=steps)
    for k in range(first_late + 1):  # step k+1 integrates period k: equal up to the first late one's start
        assert np.array_equal(a[k][1], b[k][1]), k


def _messages(bag_dir: Path, topic: str) -> list[tuple[int, object]]:
    from rosbags.highlevel import AnyReader
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [(t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages(conns)]


def test_a_node_paused_half_a_second_leaves_the_plant_going_off_the_lockstep(tmp_path: Path) -> None:
    """faults.pause_node: the observer stopped (SIGSTOP) at 10 s of sim time for 0.5 s of wall
    time. Off the lockstep the plant goes on; the DP system's watchdogs see the silence on the
    steady clock: the SMC, the allocator and every tug report the stale topic on /diagnostics
    (and back after it), the tugs step on without commands (their loss policy: hold 1 s, then
    ramp down), and the observer, resumed, acts on the latest measurement, not on the backlog."""
    sc = tmp_path / 'paused.yaml'
    sc.write_text('extends: dp-tuned\n'
                  'meta:\n'
                  '  name: {value: paused, source: ours, reason: "test"}\n'
                  '  description: {value: "dp-tuned, the observer stalled", source: ours, reason: "test"}\n'
                  'overrides:\n'
                  '  faults.pause_node: {value: observer, source: ours, reason: "test"}\n'
                  '  faults.pause_at_s: {value: 10.0, source: ours, reason: "test"}\n'
                  '  faults.pause_s: {value: 0.5, source: ours, reason: "test"}\n')
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', str(sc), '--seed', str(SEED),
                        '--duration', '20', '--no-plots', '--out', str(tmp_path / 'wall'), '--clock', 'wall',
                        '--real-time-factor', str(RTF)], cwd=ROOT, env=dict(os.environ), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert 'SIGSTOP to observer' in r.stderr and 'SIGCONT to observer' in r.stderr
    events = json.loads((tmp_path / 'wall' / 'logs' / 'launcher.json').read_text())
    (pause,) = events['pauses']
    assert 0.45 <= pause['continued_wall'] - pause['stopped_wall'] <= 1.5
    logs = tmp_path / 'wall' / 'logs'
    plant = json.loads((logs / 'plant.json').read_text())
    stalled = 0.5 * RTF / 0.1  # periods of sim time the stall covers (25)
    # the plant went on with commands up to the stall old (the tugs' reports during it are theirs)
    assert max(int(a) for a in plant['command_age_steps']) >= 0.8 * stalled and plant['finished']
    summary = json.loads((tmp_path / 'wall' / 'summary.json').read_text())
    assert summary['steps'] == 200 and summary['latency_ms']['gnss_to_command']['n'] > 0
    # the steps the stalled chain did not compute hold its last outputs in the series: every metric a number
    assert np.isfinite([summary['rms_tracking_error_m'], summary['max_tug_thrust_n'], summary['min_tug_thrust_n'],
                        *summary['thrust_impulse_ns']]).all()
    paused_periods = (pause['continued_wall'] - pause['stopped_wall']) * RTF / 0.1  # as long as SIGCONT took
    # the watchdogs downstream of the observer fired once each, for about the stall's length
    limit_ms = 0.3 / RTF * 1e3
    for node, topic in [('smc', 'observer/state'), ('allocator', 'control/wrench'),
                        *((f'tug_{i}', '/tugs/command') for i in range(1, 5))]:
        dog = json.loads((logs / f'{node}.json').read_text())['watchdogs'][topic]
        assert dog['limit_ms'] == pytest.approx(limit_ms) and dog['fired'] >= 1, (node, dog)
        assert 400.0 <= dog['worst_ms'] <= 1500.0, (node, dog)
    for i in range(1, 5):  # each tug stepped the stall's steps without a command, less the limit's 3
        commands = json.loads((logs / f'tug_{i}.json').read_text())['commands']
        # (and the chain's catching up after SIGCONT: a resumed process, its timers due at once)
        assert 0.6 * stalled <= commands['unheard_steps'] <= paused_periods + 10, (commands, paused_periods)
    observer = json.loads((logs / 'observer.json').read_text())['inputs']
    assert observer['ran'] <= 200 - 0.5 * stalled  # the measurements of the stall not worked off one by one
    # on /diagnostics in the bag: the SMC's stale estimate, then back; tugs holding, then ramping
    bag = tmp_path / 'wall' / 'bag'
    statuses = [(t, st) for t, m in _messages(bag, '/diagnostics') for st in m.status]
    smc = [(t, st.level, st.message) for t, st in statuses if st.name == 'smc: observer/state']
    # WARN (stale), then OK (back) after the stall; later, on 2 loaded cores, at most short
    # blips of the 60 ms limit's kind (one of 110 ms seen), never a second stall
    assert [lv for _, lv, _ in smc[:2]] == [1, 0] and 'limit 60 ms' in smc[0][2], smc
    assert [lv for _, lv, _ in smc[2:]] == [1, 0] * (len(smc[2:]) // 2), smc
    backs_ms = [float(re.search(r'back after (\d+) ms', m).group(1)) for _, lv, m in smc if lv == 0]
    assert backs_ms[0] >= 400.0 and all(b < 300.0 for b in backs_ms[1:]), smc
    states = {int(m.state) for t, m in _messages(bag, '/tug_1/report') if 100 <= t // 100_000_000 <= 130}
    assert {1, 2} <= states, states  # HOLDING, then RAMPING (tugdp_msgs/TugReport)


@pytest.mark.heavy
def test_under_a_cpu_hog_per_core_dp_tuned_berths_off_the_lockstep_and_reports_what_was_late(tmp_path: Path) -> None:
    """The whole of dp-tuned (1500 s) at x5 off the lockstep, with one busy-looping process per
    core at normal priority beside the nodes (started and stopped by the test; each ends by
    itself after the run's length, should the test die): the run still meets all four
    criteria, and what the load did is reported: the end-to-end latency, every input's age, the
    watchdogs, the periods integrated with an earlier step's report. About 6 min."""
    from tugdp_dev import montecarlo
    limit_s = 1500.0 / RTF + 180.0
    hog = f'import time\nend = time.monotonic() + {limit_s}\nwhile time.monotonic() < end:\n    pass\n'
    hogs = [subprocess.Popen([sys.executable, '-c', hog], start_new_session=True) for _ in range(os.cpu_count() or 1)]
    try:
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', 'dp-tuned', '--seed', str(SEED),
                            '--no-plots', '--out', str(tmp_path / 'wall'), '--clock', 'wall', '--real-time-factor',
                            str(RTF)], cwd=ROOT, env=dict(os.environ), capture_output=True, text=True,
                           timeout=limit_s)
    finally:
        for p in hogs:
            p.kill()
            p.wait()
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads((tmp_path / 'wall' / 'summary.json').read_text())
    failed = [name for name, ok in montecarlo.CRITERIA if not ok(summary)]
    assert failed == [], (failed, {k: summary[k] for k in ('final_position_error_m', 'final_heading_error_deg')})
    latency, timing = summary['latency_ms']['gnss_to_command'], summary['timing']
    assert latency['n'] > 0 and latency['p50'] <= latency['p99'] <= latency['max']
    assert timing['command_age_at_plant_ms']['n'] >= 14_999
    assert {'observer', 'smc', 'allocator'} <= set(timing['input_age_ms']) and 'watchdogs_fired' in timing
    print(json.dumps({'latency_ms': {k: latency[k] for k in ('n', 'p50', 'p99', 'max')},
                      'command_age_at_plant_ms': timing['command_age_at_plant_ms'],
                      'late_periods': timing['late_periods'], 'watchdogs_fired': timing['watchdogs_fired'],
                      'stale_inputs': timing['stale_inputs'], 'missed_deadlines': summary['missed_deadlines'],
                      'final_position_error_m': summary['final_position_error_m'],
                      'final_heading_error_deg': summary['final_heading_error_deg'],
                      'station_keeping_rms_tracking_error_m': summary['station_keeping_rms_tracking_error_m'],
                      'thrust_rate_rms_n_per_s': summary['thrust_rate_rms_n_per_s']}, indent=1))
