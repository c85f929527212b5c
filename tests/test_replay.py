"""Replay: a recorded run's inputs into fresh observer, SMC and allocator nodes give the
recorded outputs; damaged bags give a one-line error and exit 2 (before any node starts: those
tests take the committed golden bag, tests/data/golden, and are not `system` tests)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
GOLDEN_BAG = ROOT / 'tests' / 'data' / 'golden' / 'bag'


def tool(module: str, *args: str, timeout: float = 240.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', module, *args], cwd=ROOT, env=dict(os.environ), text=True,
                          capture_output=True, timeout=timeout)


@pytest.fixture(scope='module')
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp('replay') / 'run'
    r = tool('tugdp_dev.run', '--seed', '11', '--duration', '120', '--layout', 'composed', '--no-plots',
             '--out', str(out))
    assert r.returncode == 0, r.stderr[-3000:]
    return out / 'bag'


def by_stamp(bag_dir: Path, topic: str) -> dict[int, object]:
    from rosbags.highlevel import AnyReader
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return {t: reader.deserialize(raw, c.msgtype) for c, t, raw in reader.messages(connections=conns)}


FIELDS = {'/observer/state': ('eta_hat', 'nu_hat', 'b_hat', 'eta_w_hat', 'xi_hat', 'innovation'),
          '/control/wrench': (), '/tugs/command': ('force',), '/allocation/status': ('tau_achieved', 'force')}


def values(topic: str, msg: object) -> np.ndarray:
    if topic == '/control/wrench':
        w = msg.wrench
        return np.array([w.force.x, w.force.y, w.torque.z])
    return np.concatenate([np.asarray(getattr(msg, f), dtype=float) for f in FIELDS[topic]])


@pytest.mark.system
@pytest.mark.parametrize('node,outputs', [('observer', ['/observer/state']), ('smc', ['/control/wrench']),
                                          ('allocator', ['/allocation/status', '/tugs/command'])])
def test_replayed_node_reproduces_the_recording(recorded: Path, tmp_path: Path, node: str, outputs: list[str]) -> None:
    r = tool('tugdp_analysis.replay', str(recorded), '--node', node, '--out', str(tmp_path / node))
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    for topic in outputs:
        assert f'{topic}: 1201 messages' in r.stdout and 'equal' in r.stdout, r.stdout
        # independently: the captured outputs, read by rosbags, against the recording
        rec, cap = by_stamp(recorded, topic), by_stamp(tmp_path / node / 'bag', topic)
        assert sorted(rec) == sorted(cap) and len(rec) == 1201
        worst = max(float(np.max(np.abs(values(topic, rec[t]) - values(topic, cap[t])))) for t in rec)
        assert worst <= 1e-9, (topic, worst)


def test_compare_sees_a_difference() -> None:
    from tugdp_analysis.replay import compare
    from tugdp_msgs.msg import ObserverState
    a, b = ObserverState(), ObserverState()
    b.eta_hat[1] = 1e-6
    b.measurement_used = True
    n, worst, problems = compare({0: a}, {0: b})
    assert n == 1 and worst == pytest.approx(1e-6) and any('measurement_used' in p for p in problems)
    assert compare({0: a, 5_000_000_000: a}, {0: a})[2] == ['no output stamped 5.000 s']


def _one_line_error(r: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


@pytest.mark.system
def test_a_bag_cut_mid_run_replays_its_complete_part(recorded: Path, tmp_path: Path) -> None:
    """No footer, no index (a recorder killed, a disk full): the replay takes the complete
    chunks, says the file was not finished, and the node reproduces every step it was given."""
    import re

    from tugdp_sim import bag
    cut = tmp_path / 'cut'
    cut.mkdir()
    data = bag.mcap_file(recorded).read_bytes()
    (cut / 'bag_0.mcap').write_bytes(data[:len(data) * 3 // 5])
    r = tool('tugdp_analysis.replay', str(cut), '--node', 'observer', '--out', str(tmp_path / 'observer'))
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert 'was not finished' in r.stderr and 'scripts/tugdp recover' in r.stderr, r.stderr[-2000:]
    m = re.search(r'/observer/state: (\d+) messages', r.stdout)
    assert m and 300 < int(m.group(1)) < 1201 and 'equal' in r.stdout, r.stdout


@pytest.mark.slow
def test_truncated_bag_gives_exit_2_naming_the_file(tmp_path: Path) -> None:
    broken = tmp_path / 'broken'
    shutil.copytree(GOLDEN_BAG, broken)
    (mcap,) = broken.glob('*.mcap')
    data = mcap.read_bytes()
    from mcap.records import Chunk

    from tugdp_sim import bagscan
    # cut inside the first chunk: nothing complete is left (a later cut keeps what is, by design)
    first = next(r for r in bagscan.records(data, decode_chunks=False) if isinstance(r.record, Chunk))
    mcap.write_bytes(data[: (first.offset + first.end) // 2])
    _one_line_error(tool('tugdp_analysis.replay', str(broken), '--node', 'observer'), str(mcap))


@pytest.mark.slow
def test_missing_topic_and_missing_bag_give_exit_2(tmp_path: Path) -> None:
    _one_line_error(tool('tugdp_analysis.replay', str(GOLDEN_BAG), '--topics', '/no/such', '--rate', '0'),
                    '/no/such', 'no topic')
    _one_line_error(tool('tugdp_analysis.replay', str(tmp_path / 'nothing'), '--node', 'smc'), 'nothing')


@pytest.mark.slow
def test_empty_bag_gives_exit_2(tmp_path: Path) -> None:
    from tugdp_sim import bag
    w = bag.BagWriter(tmp_path / 'empty', [bag.Topic('/clock', 'rosgraph_msgs/msg/Clock', bag.qos_profiles(1000))])
    w.close()
    _one_line_error(tool('tugdp_analysis.replay', str(tmp_path / 'empty'), '--topics', '/clock', '--rate', '0'),
                    'no messages')
