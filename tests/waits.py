"""Bounded waits for the tests: on an event, never a fixed sleep. The event is a condition
(a log file's line), a line of a process's output, processes' exits, the ROS graph as a probe
node sees it, or the plant's progress on system/progress as a probe hears it. On timeout each
fails naming what it waited for; if the process under test died first, the failure says so,
with the end of its stderr."""
from __future__ import annotations

import contextlib
import subprocess
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import IO, Any

POLL_S = 0.05  # how often a condition without a notification (a file) is looked at


def exited(proc: subprocess.Popen[str]) -> str:
    """Why a wait ended early: the process's exit code and the end of its stderr."""
    err = ''
    if proc.stderr is not None:
        with contextlib.suppress(subprocess.TimeoutExpired, ValueError):
            err = proc.communicate(timeout=5)[1] or ''
    return f'the process exited with code {proc.returncode} first; its stderr ends:\n{err[-3000:]}'


def until(done: Callable[[], bool], what: str, timeout_s: float = 60.0,
          proc: subprocess.Popen[str] | None = None, idle: Callable[[float], Any] = time.sleep) -> None:
    """Return once done() holds; AssertionError after timeout_s, or as soon as proc exits.
    Between looks, idle(POLL_S): a sleep, or a probe's spin_once."""
    end = time.monotonic() + timeout_s
    while not done():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f'waiting for {what}: {exited(proc)}')
        if time.monotonic() > end:
            raise AssertionError(f'timed out after {timeout_s:g} s waiting for {what}')
        idle(POLL_S)


def log_has(path: Path, needle: str) -> Callable[[], bool]:
    return lambda: path.exists() and needle in path.read_text()


def sim_time_started(out: Path, proc: subprocess.Popen[str], timeout_s: float = 60.0,
                     log_name: str = 'plant') -> None:
    """A `tugdp run` into `out` has matched its graph: the plant logged that sim time starts
    (in logs/plant.log, or logs/composed.log of the composed layout)."""
    log = out / 'logs' / f'{log_name}.log'
    until(log_has(log, 'sim time starts'), f"'sim time starts' in {log}", timeout_s, proc)


class Lines:
    """A process's text stream, read line by line by a thread; wait_for() blocks until a
    line holds a needle, text() is everything read so far (all of it once the stream ended)."""

    def __init__(self, stream: IO[str]) -> None:
        self._lines: list[str] = []
        self._changed = threading.Condition()
        self._ended = False
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream: IO[str]) -> None:
        for line in stream:
            with self._changed:
                self._lines.append(line)
                self._changed.notify_all()
        with self._changed:
            self._ended = True
            self._changed.notify_all()

    def wait_for(self, needle: str, what: str, timeout_s: float = 30.0) -> str:
        """The first line holding `needle`; AssertionError if the stream ends or time runs out."""
        return self.wait_until(lambda ln: needle in ln, f'{what} ({needle!r})', timeout_s)

    def wait_until(self, match: Callable[[str], bool], what: str, timeout_s: float = 30.0) -> str:
        """The first line for which match(line) holds; otherwise as wait_for()."""
        end = time.monotonic() + timeout_s
        with self._changed:
            while True:
                hit = next((ln for ln in self._lines if match(ln)), None)
                if hit is not None:
                    return hit
                left = end - time.monotonic()
                if self._ended or left <= 0:
                    why = 'the stream ended' if self._ended else f'timed out after {timeout_s:g} s'
                    raise AssertionError(f'{why} waiting for {what}; read so far:\n'
                                         + ''.join(self._lines)[-3000:])
                self._changed.wait(left)

    def text(self, timeout_s: float = 10.0) -> str:
        """Everything the stream held; waits (bounded) for its end."""
        self._thread.join(timeout_s)
        with self._changed:
            return ''.join(self._lines)


def spin_until(tool: Any, done: Callable[[], bool], what: str, timeout_s: float = 60.0,
               proc: subprocess.Popen[str] | None = None) -> None:
    """Spin a probe (a tugdp_ros.tool.ToolNode of the test's own) until done() holds, its
    callbacks running meanwhile; otherwise as until()."""
    until(done, what, timeout_s, proc, idle=tool.spin_once)


def exits(procs: Mapping[str, subprocess.Popen[Any]], timeout_s: float) -> dict[str, tuple[int, float]]:
    """Each process's exit code and the time.monotonic() it exited at, as a thread blocked in its
    wait() sees it; returns once every one has exited or timeout_s has passed (those still
    running are left out: the caller kills them, which also ends their threads)."""
    ended: dict[str, tuple[int, float]] = {}
    changed = threading.Condition()

    def watch(name: str, proc: subprocess.Popen[Any]) -> None:
        code = proc.wait()
        with changed:
            ended[name] = (code, time.monotonic())
            changed.notify_all()

    for name, proc in procs.items():
        threading.Thread(target=watch, args=(name, proc), daemon=True).start()
    end = time.monotonic() + timeout_s
    with changed:
        while len(ended) < len(procs) and (left := end - time.monotonic()) > 0:
            changed.wait(left)
        return dict(ended)


class Progress:
    """The plant's progress on system/progress (JSON, every progress_period_s of wall time, as
    the launcher hears it) heard by a probe (a tugdp_ros.tool.ToolNode of the test's own); `t`
    is the latest sim time (s) it announced, -1 before the first. Not a per-step topic: the
    probe's reader changes nothing the plant waits for."""

    def __init__(self, tool: Any) -> None:
        from tugdp_core import graph
        from tugdp_msgs.msg import Progress
        from tugdp_ros import qos
        self.tool = tool
        self.t = -1.0
        tool.node.create_subscription(Progress, graph.PROGRESS, self._on, qos.SUB)

    def _on(self, msg: Any) -> None:
        if msg.started:  # not the plant's report of what the graph lacks, before the start
            self.t = max(self.t, float(msg.t_s))

    def reached(self, t_s: float, proc: subprocess.Popen[str] | None = None, timeout_s: float = 60.0) -> None:
        """Spin the probe until the plant has announced sim time t_s (s): so many steps are done."""
        try:
            spin_until(self.tool, lambda: self.t >= t_s, f'the plant to announce t >= {t_s:g} s on system/progress',
                       timeout_s, proc)
        except AssertionError as exc:
            raise AssertionError(f'{exc} (last heard: t = {self.t:g} s)') from None
