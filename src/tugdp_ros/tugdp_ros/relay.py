"""The launcher's progress listener, in a process of its own.

`python -m tugdp_ros.relay [--clock]` joins the graph as the node `launcher`
(ProgressListener) and prints what it hears as JSON lines on stdout: the plant's progress
(system/progress), what the graph lacks before sim time starts and, with `--clock`, /clock,
the plant's fault gates and the handshakes on system/ready; each line it reads on stdin (a
Handshake's fields) it says on system/ready (the launcher releasing a gate). The launcher
reads those lines through RelayedProgress and holds no DDS participant of its own.

Why a process: Fast DDS 2.14 can deadlock two threads of a participant by themselves (the
receive thread, handling a remote endpoint's removal, holds the discovery (PDP) mutex and
waits for the event thread, which waits for that mutex in a remote participant's lease
check; an upstream Fast DDS bug, still open). Deleting any entity of that participant then blocks
for good, holding the GIL, so no Python timeout can end the wait. Measured here: the
launcher's own listener so deadlocked at the end of 1 run in 48, while the nodes exited, and
the launcher hung until killed. A relay that hangs so ends by its teardown guard
(tugdp_ros.lifecycle) or is killed; the launcher goes on.
"""
from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import IO, Any

from rosgraph_msgs.msg import Clock

from tugdp_core import graph
from tugdp_msgs.msg import Handshake
from tugdp_msgs.msg import Progress as ProgressMsg
from tugdp_ros import control, qos
from tugdp_ros.lifecycle import arm_teardown_guard
from tugdp_ros.tool import ToolNode

LISTENER = graph.LAUNCHER  # the listener's node name (and its name on system/ready)
CLOSE_S = 5.0  # the longest the relay's node may take to close (s); then its guard ends it
POLL_S = 0.05  # how often (s) the relay looks at stdin between messages

Progress = Callable[[float, float, float, int], None]  # (sim time s, end s, wall s, missed deadlines)


class RelayError(RuntimeError):
    """The relay process ended before it was closed; the message names its log."""


class ProgressListener:
    """The relay's rclpy node: the plant's progress on system/progress (sim time, end, wall
    time, missed deadlines), the first started message meaning that sim time has started."""

    def __init__(self, progress: Progress | None, clock: bool = False) -> None:
        self.tool = ToolNode(LISTENER)
        self.started = False
        self.gate = -1  # the plant's gate it waits at for a fault to be played (-1: none)
        self.heard: list[Handshake] = []  # what was said on system/ready (with a fault due)
        self.clock_ns = -1  # /clock only when asked (a process fault is due): it costs a wake per step
        self.waiting: list[str] = []  # what the plant last said the graph lacks
        self.progress = progress
        self.tool.node.create_subscription(ProgressMsg, graph.PROGRESS, self._on, qos.SUB)
        self.clock_sub: Any = self.tool.node.create_subscription(Clock, graph.CLOCK, self._on_clock, qos.SUB) \
            if clock else None
        # Hearing /clock, the listener is one of the plant's ready_nodes (run.py adds it): sim
        # time waits for its readiness, sent once the plant's /clock has matched, so no fault comes too late
        self.ready_pub = self.tool.node.create_publisher(Handshake, graph.READY, qos.PUB) if clock else None
        self.say_pub = self.tool.node.create_publisher(Handshake, graph.READY, qos.PUB) if clock else None
        if clock:
            self.tool.node.create_subscription(Handshake, graph.READY, self.heard.append, qos.SUB)

    def _on_clock(self, msg: Clock) -> None:
        self.clock_ns = max(self.clock_ns, msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def _on(self, msg: Any) -> None:
        """The plant's tugdp_msgs/Progress."""
        if not msg.started:  # what the graph lacks
            self.waiting = list(msg.waiting)
            return
        self.started = True
        if msg.gate >= 0:
            self.gate = int(msg.gate)
        if self.progress is not None:
            self.progress(float(msg.t_s), float(msg.total_s), float(msg.wall_s), int(msg.missed))

    def spin(self, timeout_s: float) -> None:
        self.tool.spin_once(timeout_s)
        if self.ready_pub is not None and self.clock_sub.get_publisher_count():  # both exist or neither
            self.ready_pub.publish(control.ready(LISTENER))
            self.ready_pub = None

    def say(self, msg: Handshake) -> None:
        """A message on system/ready (a gate released)."""
        if self.say_pub is not None:
            self.say_pub.publish(msg)

    def close(self) -> None:
        self.tool.close()


def fields(msg: Handshake) -> dict[str, Any]:
    """A Handshake's fields, for the pipe between the launcher and its relay."""
    return {'kind': msg.kind, 'node': msg.node, 'nonce': msg.nonce, 'k': msg.k}


class RelayedProgress:
    """The launcher's side of a relay started by `cmd` (this machine's `python -m
    tugdp_ros.relay`, or that behind a layout's prefix, e.g. `ip netns exec` to a host): the
    same attributes as ProgressListener, read from the relay's JSON lines. `where` names the
    relay's place in errors (e.g. 'on host shore')."""

    def __init__(self, cmd: list[str], env: dict[str, str], log: Path, progress: Progress | None,
                 where: str = 'here') -> None:
        self.started = False
        self.clock_ns = -1
        self.gate = -1  # the plant's gate for a process fault (-1: none)
        self.heard: list[Handshake] = []  # the Handshake messages the relay heard on system/ready
        self.waiting: list[str] = []  # what the graph lacks
        self.progress = progress
        self.where = where
        self.log = log
        log.parent.mkdir(parents=True, exist_ok=True)
        self._log: IO[bytes] = log.open('wb')
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._log, env=env,
                                     start_new_session=True)
        assert self.proc.stdout is not None
        self.fd = self.proc.stdout.fileno()
        os.set_blocking(self.fd, False)
        self.buffer = b''

    def spin(self, timeout_s: float) -> None:
        if not select.select([self.fd], [], [], timeout_s)[0]:
            return
        data = os.read(self.fd, 1 << 16)
        if not data:
            code = self.proc.wait()
            raise RelayError(f'the progress relay ({self.where}) exited with code {code} (log: {self.log})')
        self.buffer += data
        *lines, self.buffer = self.buffer.split(b'\n')
        for line in lines:
            self._take(json.loads(line))

    def _take(self, p: dict[str, Any]) -> None:
        if 'clock_ns' in p:
            self.clock_ns = max(self.clock_ns, int(p['clock_ns']))
        elif 'handshake' in p:
            self.heard.append(Handshake(**p['handshake']))
        elif 'waiting' in p:
            self.waiting = [str(w) for w in p['waiting']]
        else:
            self.started = True
            if 'gate' in p:
                self.gate = int(p['gate'])
            elif self.progress is not None:
                self.progress(float(p['t']), float(p['total']), float(p['wall']), int(p['missed']))

    def say(self, msg: Handshake) -> None:
        """A Handshake on system/ready, said by the relay (a gate released)."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(fields(msg)).encode() + b'\n')
        self.proc.stdin.flush()

    def close(self) -> None:
        """SIGINT; the relay closes its node within CLOSE_S or its guard ends it; killed
        (its process group) if it is still there a second later."""
        if self.proc.stdin is not None:
            with contextlib.suppress(OSError):  # a relay already gone
                self.proc.stdin.close()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=CLOSE_S + 1.0)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        assert self.proc.stdout is not None
        self.proc.stdout.close()
        self._log.close()


def here(logs: Path, env: dict[str, str]) -> Callable[[Progress | None, bool], RelayedProgress]:
    """The launcher's listener on this machine: a relay in the run's environment, its log in `logs`."""
    relay_env = dict(env, ROS_LOG_DIR=str(logs / 'ros'), PYTHONUNBUFFERED='1')

    def make(progress: Progress | None, clock: bool = False) -> RelayedProgress:
        return RelayedProgress(command(clock), relay_env, logs / 'progress-relay.log', progress)
    return make


def command(clock: bool) -> list[str]:
    """The relay's command line (this interpreter)."""
    return [sys.executable, '-m', 'tugdp_ros.relay', *(['--clock'] if clock else [])]


def relay(clock: bool = False) -> int:
    """Print the messages heard as JSON lines until SIGINT, SIGTERM or the end of stdin; say
    on system/ready each line read from stdin."""
    stop: list[int] = []

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        stop.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    def show(t: float, total: float, wall: float, missed: int) -> None:
        say_line({'t': t, 'total': total, 'wall': wall, 'missed': missed})

    listener = ProgressListener(show, clock)
    clock_ns, gate, heard, waiting = -1, -1, 0, list[str]()
    os.set_blocking(sys.stdin.fileno(), False)
    pending = b''
    try:
        while not stop:
            listener.spin(POLL_S)
            if listener.waiting != waiting:
                waiting = list(listener.waiting)
                say_line({'waiting': waiting})
            if listener.clock_ns != clock_ns:  # sim time too, for the launcher's process faults
                clock_ns = listener.clock_ns
                say_line({'clock_ns': clock_ns})
            if listener.gate != gate:
                gate = listener.gate
                if gate >= 0:
                    say_line({'gate': gate})
            for msg in listener.heard[heard:]:
                say_line({'handshake': fields(msg)})
            heard = len(listener.heard)
            try:
                data = os.read(sys.stdin.fileno(), 1 << 12)
            except BlockingIOError:
                continue
            if not data:  # the launcher closed our stdin: it is done with us
                break
            *lines, pending = (pending + data).split(b'\n')
            for line in lines:
                if line.strip():
                    listener.say(Handshake(**json.loads(line)))
    except BrokenPipeError:  # the launcher is gone
        pass
    finally:
        arm_teardown_guard(CLOSE_S)
        listener.close()
    return 0


def say_line(p: dict[str, Any]) -> None:
    print(json.dumps(p), flush=True)


if __name__ == '__main__':
    if sys.argv[1:] not in ([], ['--clock']):
        print('usage: python -m tugdp_ros.relay [--clock]', file=sys.stderr)
        sys.exit(2)
    code = relay(clock=sys.argv[1:] == ['--clock'])
    # Its node closed and every line flushed, the relay skips the interpreter's exit (the
    # collector over rclpy's objects, then Fast DDS's): the launcher waits for this process.
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # the launcher gone: nothing to keep
            stream.flush()
    os._exit(code)
