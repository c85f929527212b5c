"""The public node contract (docs/interfaces.md): `scripts/tugdp run --replace NODE=COMMAND`
starts a plain rclpy node of the user's instead of a bundled one, and the run still goes in
lockstep. The stand-ins below import only rclpy and the message packages (no tugdp)."""
from __future__ import annotations

import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
DURATION_S = 30.0
H_NS = 100_000_000  # the paper's control period h = 0.1 s (ns)
STEPS = round(DURATION_S / 0.1)

# The endpoints every stand-in shares: the graph's QoS, sim time, the stamp of step k.
COMMON = '''
import faulthandler
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# The graph's QoS: reliable, transient-local; writers keep the last 1000, readers keep all.
PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
SUB = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
TEARDOWN_S = 5  # the longest the node's teardown may take (s)


def make(name):
    return Node(name, parameter_overrides=[Parameter('use_sim_time', value=True)])  # a /clock time source


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def spin(node):
    """Until SIGINT (the launcher's stop at the end of the run) or node.finished. Fast DDS
    can deadlock a participant's teardown holding the GIL (about one exit in 200): the
    kernel's alarm then ends the process, every thread's stack in its log."""
    try:
        while rclpy.ok() and not getattr(node, 'finished', False):
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    faulthandler.register(signal.SIGALRM, all_threads=True, chain=True)
    signal.alarm(TEARDOWN_S)
    node.destroy_node()
    rclpy.try_shutdown()
'''

# A PD controller in place of the SMC: tau = -Kp R(psi)^T e - Kd (nu_hat - R(psi)^T eta_d_dot),
# e = eta_hat - eta_d (heading error wrapped), body FRD. Runs until SIGINT; given a step
# (argv[1]) it dies there with exit code 3 instead, as a crashing node would.
PD_SCRIPT = COMMON + '''
import math
import os

from geometry_msgs.msg import WrenchStamped
from tugdp_msgs.msg import ObserverState, Reference

KP = (0.4, 0.4, 0.3)  # N/m, N/m, N m/rad
KD = (4.0, 4.0, 2.0)  # N s/m, N s/m, N m s/rad
DIE_AT_NS = int(sys.argv[1]) * 100_000_000 if len(sys.argv) > 1 else None


class Pd:
    def __init__(self):
        self.node = make('pd_controller')
        self.pub = self.node.create_publisher(WrenchStamped, 'control/wrench', PUB)
        self.pending = {}  # stamp (ns) -> {topic: msg}
        self.node.create_subscription(ObserverState, 'observer/state', lambda m: self.add('e', m), SUB)
        self.node.create_subscription(Reference, 'guidance/reference', lambda m: self.add('r', m), SUB)

    def add(self, key, msg):
        got = self.pending.setdefault(ns(msg.header.stamp), {})
        got[key] = msg
        if len(got) < 2:
            return
        del self.pending[ns(msg.header.stamp)]
        e, r = got['e'], got['r']
        if DIE_AT_NS is not None and ns(e.header.stamp) >= DIE_AT_NS:
            os._exit(3)
        psi = e.eta_hat[2]
        c, s = math.cos(psi), math.sin(psi)
        err = [e.eta_hat[0] - r.eta_d[0], e.eta_hat[1] - r.eta_d[1],
               (e.eta_hat[2] - r.eta_d[2] + math.pi) % (2 * math.pi) - math.pi]
        body_err = [c * err[0] + s * err[1], -s * err[0] + c * err[1], err[2]]
        body_vd = [c * r.eta_d_dot[0] + s * r.eta_d_dot[1], -s * r.eta_d_dot[0] + c * r.eta_d_dot[1],
                   r.eta_d_dot[2]]
        tau = [-KP[i] * body_err[i] - KD[i] * (e.nu_hat[i] - body_vd[i]) for i in range(3)]
        out = WrenchStamped()
        out.header.stamp = e.header.stamp  # t_k, as it came
        out.header.frame_id = 'base_link_frd'
        out.wrench.force.x, out.wrench.force.y, out.wrench.torque.z = tau
        self.pub.publish(out)


rclpy.init(args=sys.argv)
spin(Pd().node)
'''

# An observer stand-in: the measurement as the estimate, zero velocity, bias and waves. It
# reads tugs/status too (the bundled observer's endpoints) and ends by itself once it has
# sent the run's last step N (h and the duration from the run's parameters file, given with
# --ros-args) and its readers have acknowledged it.
PASS_SCRIPT = COMMON + '''
from rclpy.duration import Duration
from tugdp_msgs.msg import Measurement, ObserverState, TugStatus


class PassThrough:
    def __init__(self):
        self.node = make('pass_through')
        h = self.node.declare_parameter('run.control_period_s', 0.0).value  # s
        duration = self.node.declare_parameter('run.duration_s', 0.0).value  # s
        if h <= 0.0 or duration <= 0.0:
            sys.exit('pass_through: parameters run.control_period_s and run.duration_s not set')
        self.last_ns = round(duration / h) * round(h * 1e9)  # t_N (ns)
        self.node.finished = False
        self.pub = self.node.create_publisher(ObserverState, 'observer/state', PUB)
        self.node.create_subscription(Measurement, 'sensors/measurement', self.on_measurement, SUB)
        self.node.create_subscription(TugStatus, 'tugs/status', lambda m: None, SUB)

    def on_measurement(self, m):
        out = ObserverState()
        out.header.stamp = m.header.stamp
        out.header.frame_id = 'map_ned'
        out.eta_hat = m.y
        out.measurement_used = bool(m.position_valid or m.heading_valid)
        self.pub.publish(out)
        if ns(m.header.stamp) >= self.last_ns:
            self.pub.wait_for_all_acked(Duration(seconds=2.0))
            print('last step sent: exiting', flush=True)
            self.node.finished = True


rclpy.init(args=sys.argv)
spin(PassThrough().node)
'''


# A tug of the user's in place of tug_2: node `tug` in namespace /tug_2, ideal (it delivers its
# command: the paper's tugs have no lag and no rate limit), on a perfect link. It keeps the
# tug's contract of docs/interfaces.md: its slot of /tugs/command, its report on
# /tug_2/report (liveliness AUTOMATIC, lease 1 s), the handshake on /system/ready; it ends by
# itself after step N-1, the last a tug reports. argv: its number, its limit (N), N.
TUG_SCRIPT = COMMON + '''
import secrets

from rclpy.duration import Duration
from rclpy.qos import LivelinessPolicy
from tugdp_msgs.msg import Handshake, TugCommand, TugReport

I, F_MAX, N = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
NAME = f'tug_{I}'
REPORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL, liveliness=LivelinessPolicy.AUTOMATIC,
                    liveliness_lease_duration=Duration(seconds=1.0))


class MyTug:
    def __init__(self):
        self.node = Node('tug', namespace=f'/{NAME}')
        self.node.finished = False
        self.nonce = secrets.token_hex(4)
        self.first = None  # granted from this step
        self.pending = {}  # step -> command heard before the grant
        self.asked = False
        self.report = self.node.create_publisher(TugReport, f'/{NAME}/report', REPORT)
        self.ready = self.node.create_publisher(Handshake, '/system/ready', PUB)
        self.commands = self.node.create_subscription(TugCommand, '/tugs/command', self.on_command, SUB)
        self.node.create_subscription(Handshake, '/system/ready', self.on_word, SUB)
        self.node.create_timer(0.05, self.ask)

    def ask(self):
        if not self.asked and self.commands.get_publisher_count() and self.report.get_subscription_count() >= 2:
            self.asked = True
            self.ready.publish(Handshake(kind=Handshake.READY, node=NAME))
            self.ready.publish(Handshake(kind=Handshake.JOIN, node=NAME, nonce=self.nonce))

    def on_word(self, msg):
        if msg.kind == Handshake.GRANT and msg.node == NAME and msg.nonce == self.nonce and self.first is None:
            self.first = msg.k
            for k in sorted(self.pending):
                self.step(k, self.pending[k])

    def on_command(self, msg):
        k = ns(msg.header.stamp) // 100_000_000
        if self.first is None:
            self.pending[k] = msg
        elif self.first <= k < N:
            self.step(k, msg)

    def step(self, k, cmd):
        if k < self.first or k >= N:
            return
        out = TugReport(tug=I, state=TugReport.STATE_PUSHING, force=cmd.force[I - 1], command_received=True,
                        available=True, f_max=F_MAX)
        out.header.stamp = cmd.header.stamp
        out.header.frame_id = 'base_link_frd'
        self.report.publish(out)
        if k == N - 1:
            self.report.wait_for_all_acked(Duration(seconds=2.0))
            self.node.finished = True


rclpy.init(args=sys.argv)
spin(MyTug().node)
'''


def tugdp_run(out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--seed', '7', '--duration', str(DURATION_S),
                           '--no-plots', '--out', str(out), *args], cwd=ROOT, env=dict(os.environ), text=True,
                          capture_output=True, timeout=240)


def script(tmp_path: Path, name: str, text: str) -> str:
    f = tmp_path / name
    f.write_text(text)
    return f'{shlex.quote(sys.executable)} {shlex.quote(str(f))}'


def messages(bag_dir: Path, topic: str) -> list[tuple[int, Any]]:
    from rclpy.serialization import deserialize_message

    from tugdp_ros.convert import message_class
    from tugdp_sim import bag
    return [(m.log_time_ns, deserialize_message(m.data, message_class(m.type))) for m in bag.read(bag_dir, [topic])]


def stamp_ns(msg: Any) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def ended_well(out: Path, replaced: str, r: subprocess.CompletedProcess[str]) -> None:
    """The replacement ended with exit 0 (no note from the launcher), or its teardown hit Fast
    DDS's deadlock after its work: its alarm ended it (status -SIGALRM) with its stacks in
    rclpy's teardown, which is the only other ending let through."""
    notes = [line for line in r.stderr.splitlines() if f'note: replacement {replaced}:' in line]
    if not notes:
        return
    log = (out / 'logs' / f'{replaced}.log').read_text()
    teardown = re.search(r'line \d+ in (destroy_node|try_shutdown|shutdown)\n.*line \d+ in spin\n', log)
    assert notes == [notes[0]] and f'exited with code {-signal.SIGALRM} ' in notes[0] and teardown, \
        (notes, log[-3000:])


def lockstep_done(out: Path, replaced: str, r: subprocess.CompletedProcess[str]) -> None:
    """The run passed, the plant ran every step on time, the recorder was satisfied, and the
    replacement wrote its log and no tugdp report."""
    assert r.returncode == 0, r.stderr[-3000:]
    plant = json.loads((out / 'logs' / 'plant.json').read_text())
    assert plant['steps'] == STEPS and plant['finished'] and plant['missed_deadlines'] == 0, plant
    assert json.loads((out / 'logs' / 'recorder.json').read_text())['exit_code'] == 0
    assert not (out / 'logs' / f'{replaced}.json').exists()
    assert (out / 'logs' / f'{replaced}.log').exists()
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['steps'] == STEPS and summary['missed_deadlines'] == 0


def on_grid(msgs: list[tuple[int, Any]]) -> None:
    """One message per step k = 0..N, stamped t_k = k h exactly and logged at it."""
    assert [stamp_ns(m) for _, m in msgs] == [k * H_NS for k in range(STEPS + 1)]
    assert [t for t, _ in msgs] == [k * H_NS for k in range(STEPS + 1)]


def pd_law(e: Any, r: Any) -> np.ndarray:
    """The stand-in's law, recomputed with numpy: tau = -Kp R^T e - Kd (nu_hat - R^T eta_d_dot)."""
    kp, kd = np.diag([0.4, 0.4, 0.3]), np.diag([4.0, 4.0, 2.0])
    psi = e.eta_hat[2]
    rot = np.array([[math.cos(psi), -math.sin(psi), 0.0], [math.sin(psi), math.cos(psi), 0.0], [0.0, 0.0, 1.0]])
    err = np.asarray(e.eta_hat) - np.asarray(r.eta_d)
    err[2] = (err[2] + math.pi) % (2 * math.pi) - math.pi
    return -kp @ rot.T @ err - kd @ (np.asarray(e.nu_hat) - rot.T @ np.asarray(r.eta_d_dot))


@pytest.mark.system
def test_a_plain_rclpy_pd_controller_replaces_the_smc(tmp_path: Path) -> None:
    out = tmp_path / 'pd'
    r = tugdp_run(out, '--replace', f'smc={script(tmp_path, "pd.py", PD_SCRIPT)}')
    lockstep_done(out, 'smc', r)
    ended_well(out, 'smc', r)  # stopped at the end by SIGINT, exit 0
    bag_dir = out / 'bag'
    wrench = messages(bag_dir, '/control/wrench')
    on_grid(wrench)
    est = {stamp_ns(m): m for _, m in messages(bag_dir, '/observer/state')}
    ref = {stamp_ns(m): m for _, m in messages(bag_dir, '/guidance/reference')}
    for _, w in wrench:
        k = stamp_ns(w)
        tau = np.array([w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z])
        np.testing.assert_allclose(tau, pd_law(est[k], ref[k]), rtol=1e-12, atol=1e-15, err_msg=f't = {k} ns')
        assert w.header.frame_id == 'base_link_frd'
    assert max(abs(w.wrench.force.x) for _, w in wrench) > 1e-3  # the law did act
    # the allocator took the PD's wrench: what it was asked for is the wrench of the same step
    status = messages(bag_dir, '/allocation/status')
    assert len(status) == STEPS + 1
    for (_, w), (_, a) in zip(wrench, status, strict=True):
        assert stamp_ns(a) == stamp_ns(w)
        assert list(a.tau_demanded) == [w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z]


@pytest.mark.system
def test_a_tug_of_the_users_replaces_tug_2_and_the_ship_moves_as_with_the_bundled_one(tmp_path: Path) -> None:
    """A tug written here (rclpy and the message packages only) takes tug_2's place: the plant
    grants it, sums its reports, and the ship's state is the bundled tugs' to the last bit."""
    out, ref = tmp_path / 'mytug', tmp_path / 'bundled'
    r = tugdp_run(out, '--replace', f'tug_2={script(tmp_path, "mytug.py", TUG_SCRIPT)} 2 0.5 {STEPS}')
    lockstep_done(out, 'tug_2', r)
    assert r.returncode == 0 and tugdp_run(ref, '--in-process').returncode == 0
    reports = messages(out / 'bag', '/tug_2/report')
    assert [stamp_ns(m) for _, m in reports] == [k * H_NS for k in range(STEPS)]  # steps 0..N-1
    states = [m for _, m in messages(out / 'bag', '/ship/state')]
    want = [m for _, m in messages(ref / 'bag', '/ship/state')]
    assert len(states) == len(want) == STEPS + 1
    for a, b in zip(states, want, strict=True):
        assert list(a.eta) == list(b.eta) and list(a.nu) == list(b.nu), stamp_ns(a)
    said = [m for _, m in messages(out / 'bag', '/system/ready')]
    assert any((m.kind, m.node, m.k) == (m.GRANT, 'tug_2', 0) for m in said), said


@pytest.mark.system
def test_a_pass_through_observer_replaces_the_observer_and_ends_by_itself(tmp_path: Path) -> None:
    out = tmp_path / 'pass'
    # as docs/interfaces.md shows: the run's parameters under the replaced node's name
    command = (f'{script(tmp_path, "obs.py", PASS_SCRIPT)} --ros-args -r __node:=$TUGDP_NODE '
               '--params-file $TUGDP_PARAMS_FILE')
    r = tugdp_run(out, '--replace', f'observer=sh -c {shlex.quote("exec " + command)}')
    lockstep_done(out, 'observer', r)
    ended_well(out, 'observer', r)  # by itself, exit 0, before the launcher's SIGINT
    assert 'last step sent: exiting' in (out / 'logs' / 'observer.log').read_text()
    bag_dir = out / 'bag'
    est = messages(bag_dir, '/observer/state')
    on_grid(est)
    y = {stamp_ns(m): m for _, m in messages(bag_dir, '/sensors/measurement')}
    for _, e in est:
        assert list(e.eta_hat) == list(y[stamp_ns(e)].y)
        assert not any(e.nu_hat) and not any(e.b_hat) and e.header.frame_id == 'map_ned'
    # the bundled SMC ran on the stand-in's estimate: one wrench per step, on the grid
    on_grid(messages(bag_dir, '/control/wrench'))


@pytest.mark.system
def test_a_replacement_that_dies_is_named_and_the_bag_finalised(tmp_path: Path) -> None:
    out = tmp_path / 'dies'
    r = tugdp_run(out, '--replace', f'smc={script(tmp_path, "pd.py", PD_SCRIPT)} 50')
    assert r.returncode == 1, r.stderr[-3000:]
    assert 'node smc (replaced by' in r.stderr and 'died (exit code 3)' in r.stderr, r.stderr[-3000:]
    assert 'node smc (replaced by' in json.loads((out / 'summary.json').read_text())['failed']  # what the bag holds
    # the others were stopped, the recorder finalised the bag: the wrenches of steps 0..49
    wrench = messages(out / 'bag', '/control/wrench')
    assert [stamp_ns(m) for _, m in wrench] == [k * H_NS for k in range(50)]
    assert json.loads((out / 'logs' / 'plant.json').read_text())['steps'] < STEPS


# An observer that breaks the contract: its writer is best effort, and it does not read tugs/status.
BAD_SCRIPT = COMMON + '''
from tugdp_msgs.msg import Measurement, ObserverState

rclpy.init(args=sys.argv)
node = make('bad_observer')
pub = node.create_publisher(ObserverState, 'observer/state', QoSProfile(depth=10,
                                                                        reliability=ReliabilityPolicy.BEST_EFFORT))
node.create_subscription(Measurement, 'sensors/measurement', lambda m: None, SUB)
spin(node)
'''


@pytest.mark.system
def test_the_plant_names_what_the_graph_lacks(tmp_path: Path) -> None:
    import signal

    import waits
    out = tmp_path / 'bad'
    proc = subprocess.Popen([sys.executable, '-m', 'tugdp_dev.run', '--duration', '10', '--no-plots', '--out',
                             str(out), '--replace', f'observer={script(tmp_path, "bad.py", BAD_SCRIPT)}'],
                            cwd=ROOT, env=dict(os.environ), text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    log = out / 'logs' / 'plant.log'
    try:
        waits.until(waits.log_has(log, 'waiting for the graph'), f"'waiting for the graph' in {log}", 60.0, proc)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=90)
    assert proc.returncode == 130
    text = log.read_text()
    assert 'sim time starts' not in text
    line = next(ln for ln in text.splitlines() if 'waiting for the graph' in ln)
    assert 'tugs/status: 3 of 4 readers (seen: allocator, consequence, recorder;' in line, line
    assert "observer/state: no writer; not the graph's QoS (reliable, transient-local): bad_observer" in line, line
    # the readers of the estimate have no writer to match, so they have not said so on system/ready
    assert 'system/ready: not ready yet: consequence, recorder, smc' in line, line
    assert line.count(' | ') == 2, line  # nothing else lacks


def test_the_contract_doc_holds_todays_tables() -> None:
    from tugdp_core import graph
    from tugdp_dev import interfaces
    assert set(interfaces.CONTENT) == set(graph.TOPICS)  # no topic without a description, none stale
    text = interfaces.DOC.read_text()
    assert interfaces.render(text) == text, 'docs/interfaces.md is stale: python -m tugdp_dev.interfaces'
    for name in (*(t for t in graph.TOPICS if t not in graph.FLEET_TOPICS), *graph.NODES,
                 *(graph.fleet_topic(t, 1).replace('1', 'i') for t in graph.FLEET_TOPICS)):
        assert f'| `{name}` |' in text, name


# -- fast: the argument's parsing -----------------------------------------------------------

@pytest.mark.parametrize('value,message', [
    ('plant=python3 x.py', "'plant' is not a replaceable node"),
    ('recorder=python3 x.py', "'recorder' is not a replaceable node"),
    ('smcc=python3 x.py', "'smcc' is not a replaceable node"),
    ('smc', 'expected NODE=COMMAND'),
    ('smc=', 'the command for smc is empty'),
    ('smc=   ', 'the command for smc is empty'),
    ('smc=python3 "x.py', 'No closing quotation'),
])
def test_a_bad_replace_is_exit_2_naming_it(value: str, message: str, capsys: pytest.CaptureFixture[str]) -> None:
    from tugdp_dev import run
    assert run.main(['--replace', value]) == 2
    err = capsys.readouterr().err
    assert message in err and value in err and err.count('\n') == 1, err


def test_replace_needs_processes_of_their_own(capsys: pytest.CaptureFixture[str]) -> None:
    from tugdp_dev import run
    for extra in (['--layout', 'composed'], ['--in-process']):
        assert run.main(['--replace', 'smc=python3 x.py', *extra]) == 2
        assert 'needs nodes in processes of their own' in capsys.readouterr().err


def test_replace_values_become_commands() -> None:
    from tugdp_dev import run
    from tugdp_sim import bundled
    names = run.replaceable(bundled.load('paper'))
    got = run.replacements(['smc=python3 "my pd.py" --gain 2', 'observer = ./obs', 'tug_2=./tug.py'], names)
    assert got == {'smc': ['python3', 'my pd.py', '--gain', '2'], 'observer': ['./obs'], 'tug_2': ['./tug.py']}
    with pytest.raises(ValueError, match='smc is replaced twice'):
        run.replacements(['smc=a', 'smc=b'], names)
    assert set(names) == {'sensors', 'observer', 'guidance', 'smc', 'allocator', 'consequence', 'tug_1', 'tug_2',
                          'tug_3', 'tug_4'}
    assert {'tug_5', 'tug_6'} <= set(run.replaceable(bundled.load('fleet-tolerant')))
    with pytest.raises(ValueError, match="'tug_5' is not a replaceable node"):
        run.replacements(['tug_5=./tug.py'], names)


def test_the_launcher_keeps_what_the_plant_says_is_missing() -> None:
    from types import SimpleNamespace

    from tugdp_msgs.msg import Progress
    from tugdp_ros import relay
    shown: list[tuple] = []
    listener = SimpleNamespace(started=False, waiting=[], gate=-1, progress=lambda *a: shown.append(a))
    relay.ProgressListener._on(listener, Progress(started=False, gate=-1, waiting=['control/wrench: no writer']))
    assert not listener.started and listener.waiting == ['control/wrench: no writer'] and not shown
    relay.ProgressListener._on(listener, Progress(started=True, t_s=1.0, total_s=9.0, wall_s=0.5, missed=0, gate=-1))
    assert listener.started and shown == [(1.0, 9.0, 0.5, 0)]
    # and the launcher's side of the relay, from the relay's JSON lines
    relayed = SimpleNamespace(started=False, waiting=[], gate=-1, clock_ns=-1, heard=[],
                              progress=lambda *a: shown.append(a))
    relay.RelayedProgress._take(relayed, {'waiting': ['control/wrench: no writer']})
    assert not relayed.started and relayed.waiting == ['control/wrench: no writer'] and len(shown) == 1
    relay.RelayedProgress._take(relayed, {'gate': 40})
    assert relayed.started and relayed.gate == 40 and len(shown) == 1
    relay.RelayedProgress._take(relayed, {'t': 2.0, 'total': 9.0, 'wall': 1.0, 'missed': 0})
    assert shown[-1] == (2.0, 9.0, 1.0, 0)
