"""One node graph, several deployments: the composed layout (every node in one process, one
executor) gives the bag of separate processes and of the in-process loop, ends naming a node
whose callback raised with the bag finalised, and stops cleanly on SIGINT."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import waits

from tugdp_sim import bag

pytestmark = pytest.mark.system
ROOT = Path(__file__).resolve().parent.parent
SEED = 11
DURATION_S = 30.0
NODES_ONLY = ('/system/exit', '/system/fleet')  # what an in-process bag lacks: it has no nodes


def tugdp_run(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', '--no-plots', *args], cwd=ROOT,
                            env=dict(os.environ), text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def finished(proc: subprocess.Popen[str], timeout_s: float = 240.0) -> str:
    out, err = proc.communicate(timeout=timeout_s)
    assert proc.returncode == 0, f'tugdp run failed ({proc.returncode}):\n{err[-3000:]}'
    return out


@pytest.fixture(scope='module')
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp('layouts')
    common = ('--seed', str(SEED), '--duration', str(DURATION_S))
    runs = {'composed': ('--layout', 'composed'), 'processes': ('--layout', 'processes'),
            'in-process': ('--in-process',)}
    for label, extra in runs.items():
        finished(tugdp_run(*common, *extra, '--out', str(base / label)))
    return {label: base / label / 'bag' for label in runs}


def test_composed_bag_equals_the_processes_bag_message_for_message(bags: dict[str, Path]) -> None:
    from tugdp_analysis.replay import bag_messages, compare_bags
    assert compare_bags(bags['composed'], bags['processes']) == []
    got = bag_messages(bags['composed'])
    steps = round(DURATION_S / 0.1) + 1
    assert all(len(got[t]) == steps for t in ('/ship/state', '/tugs/command', '/dp/consequence'))
    # every node's exit counts and the plant's outcome, as from separate processes
    assert {name for _, name in got['/system/exit']} >= {'plant', 'observer', 'smc'}
    assert len(got['/system/outcome']) == 1


def test_composed_bag_equals_the_in_process_loop(bags: dict[str, Path]) -> None:
    from tugdp_analysis.replay import compare_bags
    # the loop has no nodes, so no exits and no fleet events: every data topic and the outcome must agree
    assert compare_bags(bags['composed'], bags['in-process'], skip=NODES_ONLY) == []


def test_compare_bags_sees_a_different_seed(bags: dict[str, Path], tmp_path: Path) -> None:
    from tugdp_analysis.replay import compare_bags
    other = tmp_path / 'other'
    finished(tugdp_run('--seed', str(SEED + 1), '--duration', str(DURATION_S), '--in-process', '--out', str(other)))
    problems = compare_bags(bags['in-process'], other / 'bag', skip=NODES_ONLY)
    assert any(p.startswith('/sensors/measurement') for p in problems), problems


RAISING = '''
import sys
from tugdp_observer.observer_node import ObserverNode
from tugdp_sim import composed

run = ObserverNode.run


def failing(self, k, msgs):
    if k >= 30:
        raise RuntimeError('injected failure at step 30')
    run(self, k, msgs)


ObserverNode.run = failing
sys.exit(composed.main(sys.argv))
'''


def test_a_composed_node_raising_ends_the_run_naming_it_with_the_bag_finalised(tmp_path: Path) -> None:
    from tugdp_sim import launching
    out = tmp_path / 'run'
    params = launching.from_arguments('paper', seed=str(SEED), duration='60', out=str(out)).params_file
    script = tmp_path / 'raising.py'
    script.write_text(RAISING)
    r = subprocess.run([sys.executable, str(script), '--reports', str(out / 'logs'), '--ros-args', '--params-file',
                        str(params)], cwd=ROOT, env=dict(os.environ), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr[-3000:]
    assert 'node observer raised RuntimeError: injected failure at step 30' in r.stderr, r.stderr[-3000:]
    report = json.loads((out / 'logs' / 'composed.json').read_text())
    assert report['failed_node'] == 'observer' and 'injected failure' in report['error']
    # the bag is finalised (its summary and metadata written) and holds the steps up to the failure
    states = [m for m in bag.read(out / 'bag') if m.topic == '/observer/state']
    assert 25 <= len(states) <= 31, len(states)
    assert (out / 'bag' / 'metadata.yaml').is_file()


@pytest.mark.slow  # a composed run started, then stopped: some 6 s
def test_sigint_stops_a_composed_run_with_a_readable_bag(tmp_path: Path) -> None:
    from tugdp_ros.tool import ToolNode
    out = tmp_path / 'paced'
    p = tugdp_run('--layout', 'composed', '--seed', str(SEED), '--duration', '600', '--real-time-factor', '20',
                  '--out', str(out))
    try:
        with ToolNode('tugdp_test_probe') as tool:
            progress = waits.Progress(tool)
            waits.sim_time_started(out, p, log_name='composed')
            progress.reached(40.0, proc=p)  # 400 steps done: some for the bag
    finally:  # stopped however the wait went
        p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err[-2000:]
    assert 'interrupted' in err
    n = sum(1 for m in bag.read(out / 'bag') if m.topic == '/ship/state')
    # stopped at the signal, not at the run's end (6001 states): a paced graph keeps the
    # executor busy, and only the signal's completing its future ends the spinning
    assert 400 <= n < 3000, n
