"""Topic introspection on a running system without ros2cli; joining a run's domain."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import waits

ROOT = Path(__file__).resolve().parent.parent


def tool(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'tugdp_analysis.topics', *args], cwd=ROOT, env=dict(os.environ),
                          text=True, capture_output=True, timeout=60)


@pytest.mark.system
def test_list_echo_hz_on_a_running_system(tmp_path: Path) -> None:
    from tugdp_core import graph as topics
    out = tmp_path / 'run'
    # paced at 2x real time: /clock ticks at 20 Hz of wall time
    run = subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', '--duration', '600', '--real-time-factor',
                            '2', '--no-plots', '--out', str(out)], cwd=ROOT, env=dict(os.environ), text=True,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        waits.sim_time_started(out, run)
        r = tool('list', '--wait', '3')
        assert r.returncode == 0, r.stderr
        listed = dict(re.findall(r'^(\S+) \[(.+)\]$', r.stdout, re.M))
        # every topic of a lockstep run (not /diagnostics: the watchdogs' off the lockstep), each tug's report
        lockstep = tuple(t for t in topics.TYPES if t not in topics.foreign() and t not in topics.WALL_PUBLISHES)
        for name in topics.expand(lockstep, 4):
            assert listed.get(name if name.startswith('/') else '/' + name) == topics.type_of(name), (name, r.stdout)
        r = tool('echo', '/observer/state', '--count', '2')
        assert r.returncode == 0 and r.stdout.count('---') == 2 and 'eta_hat: [' in r.stdout, r.stdout + r.stderr
        assert "frame_id: 'map_ned'" in r.stdout
        # 8 s: a pacing hiccup (the plant catches up without sleeping) averages out
        r = tool('hz', '/clock', '--duration', '8')
        assert r.returncode == 0, r.stderr
        rate = float(re.findall(r'average rate: ([0-9.]+) Hz', r.stdout)[-1])
        assert abs(rate - 20.0) < 2.0, r.stdout
    finally:
        run.send_signal(signal.SIGINT)
        run.communicate(timeout=90)
    assert run.returncode == 130


def test_a_tool_finds_the_domain_of_the_one_active_run() -> None:
    from tugdp_env import bootstrap
    env: dict[str, str] = {}
    lock = bootstrap.hold_domain_id(env, 'run')
    try:
        mine = int(env['ROS_DOMAIN_ID'])
        assert (mine, os.getpid()) in bootstrap.active_domains('run')
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    finally:
        lock.close()
    assert (mine, os.getpid()) not in bootstrap.active_domains('run')
