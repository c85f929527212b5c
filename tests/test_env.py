"""The environment the scripts hand to child processes keeps DDS on loopback, per-run domain."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT

from tugdp_env import bootstrap


def _child_env(*args: str) -> dict[str, str]:
    out = subprocess.run([str(ROOT / 'scripts' / 'tugdp'), 'exec', '--', *args, sys.executable,
                          '-c', 'import json, os; print(json.dumps(dict(os.environ)))'],
                         capture_output=True, text=True, timeout=120, check=True)

    return json.loads(out.stdout.strip().splitlines()[-1])


def test_this_suite_runs_confined() -> None:
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert int(os.environ['ROS_DOMAIN_ID']) in bootstrap.DOMAIN_RANGE
    assert 'ROS_STATIC_PEERS' not in os.environ


def test_exec_hands_loopback_env_and_a_domain_of_its_own() -> None:
    child = _child_env()
    assert child['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 'ROS_STATIC_PEERS' not in child and 'ROS_LOCALHOST_ONLY' not in child
    # This suite holds its own domain's lock, so a nested run must get a different one.
    assert child['ROS_DOMAIN_ID'] != os.environ['ROS_DOMAIN_ID']
    assert int(child['ROS_DOMAIN_ID']) in bootstrap.DOMAIN_RANGE


def test_outside_settings_are_overridden(monkeypatch) -> None:
    env = bootstrap.loopback_env({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                                  'ROS_STATIC_PEERS': '10.0.0.1', 'ROS_LOCALHOST_ONLY': '0'}, 42)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['ROS_DOMAIN_ID'] == '42'
    assert 'ROS_STATIC_PEERS' not in env and 'ROS_LOCALHOST_ONLY' not in env


def test_domain_locks_are_exclusive() -> None:
    env_a: dict[str, str] = {}
    env_b: dict[str, str] = {}
    lock_a = bootstrap.hold_domain_id(env_a)
    lock_b = bootstrap.hold_domain_id(env_b)
    try:
        assert env_a['ROS_DOMAIN_ID'] != env_b['ROS_DOMAIN_ID']
        assert env_a['ROS_DOMAIN_ID'] != os.environ['ROS_DOMAIN_ID']
    finally:
        lock_a.close()
        lock_b.close()


def test_cmake_fixup_left_no_builder_path() -> None:
    if bootstrap.system_jazzy():
        pytest.skip("system Jazzy: no wheels were installed")
    for path in (bootstrap.VENV / 'share').glob('*/cmake/*.cmake'):
        text = path.read_text()
        assert bootstrap.WHEEL_PY_INCLUDE not in text, path
        assert bootstrap.WHEEL_NUMPY_INCLUDE not in text, path


def test_the_environment_has_exactly_the_locked_versions() -> None:
    """Every pin of requirements.lock is exact and is the version installed in this run's
    environment (system mode: the pure-Python section minus numpy, as setup installs it)."""
    from importlib import metadata
    sections = bootstrap.lock_sections()
    system = bootstrap.system_jazzy()
    pins = sections['python'] + ([] if system else sections['ros-wheels'])
    for req in pins:
        name, version = req.split('==')
        assert name and version and not any(c in version for c in '<>=*,'), req
        if system and name.lower() == 'numpy':
            continue
        assert metadata.version(name) == version, req


def _collected(expr: str) -> set[str]:
    out = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q', '-m', expr,
                          '-p', 'no:cacheprovider', str(ROOT / 'tests')],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return {line for line in out.stdout.splitlines() if '::' in line}


@pytest.mark.slow  # collects the whole suite four times in subprocesses: about 10 s
def test_viewer_and_heavy_tests_run_only_when_named() -> None:
    """A -m on the command line replaces pyproject's default one: the quick selection and
    `-m "not system"` must still leave out the real viewer and the heavy runs, and `-m viewer`
    select the viewer's tests (tests/conftest.py)."""
    viewer, heavy = _collected('viewer'), _collected('heavy')
    assert viewer and all(i.startswith('tests/test_viewer.py::') for i in viewer), sorted(viewer)[:3]
    assert heavy and not heavy & viewer
    for expr in ('not system and not slow', 'not system'):
        chosen = _collected(expr)
        assert chosen and not chosen & (viewer | heavy), (expr, sorted(chosen & (viewer | heavy))[:3])
