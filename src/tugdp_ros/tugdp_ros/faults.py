"""The process faults of a run plan, played by the launcher as sim time passes: a node's
process group killed with SIGKILL once /clock reaches the fault's time, as a crash would, or
stopped with SIGSTOP and continued with SIGCONT after the pause's wall time, as a stall; a
tug's (faults.kill_node = tug_i) on an exact step: the plant pauses before the step (its
fault_gates, the gate on system/progress), the launcher kills the tug's process and sees it
gone, or at faults.restart_s starts it again and hears it ask to join (a Handshake JOIN), and
releases the gate (RELEASE on system/ready). A layout's clock actions (the hosts layout's link
cuts) are played the same way."""
from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from tugdp_core import graph
from tugdp_core.build import step_at
from tugdp_msgs.msg import Handshake
from tugdp_ros import control


class FaultError(RuntimeError):
    """A fault could not be played; the message says which and why."""


@dataclass(frozen=True)
class ProcessFault:
    """Kill `node`'s process group with SIGKILL once /clock reaches `kill_s` of sim time; a
    tug's at the plant's gate of that step, and started again at `restart_s` (0: never). With
    `pause_s` > 0, stop it (SIGSTOP) at `kill_s` instead and continue it (SIGCONT) after
    pause_s of wall time: sim time may stand still meanwhile (the lockstep waits for it)."""

    node: str
    kill_s: float
    restart_s: float = 0.0
    pause_s: float = 0.0

    @property
    def pause(self) -> bool:
        return self.pause_s > 0.0


@dataclass(frozen=True)
class ClockAction:
    """Something a layout does once /clock reaches `t_s` of sim time (a tug's link cut, then up)."""

    t_s: float
    what: str
    run: Callable[[], None]


def faults_of(values: Any) -> tuple[ProcessFault, ...]:
    """The process faults a scenario asks for (faults.kill_node, kill_s, restart_s; faults.
    pause_node, pause_at_s, pause_s)."""
    out: tuple[ProcessFault, ...] = ()
    node = str(values['faults.kill_node'])
    if node in graph.NODES:
        out = (ProcessFault(node, float(values['faults.kill_s'])),)
    elif graph.tug_of(node):
        out = (ProcessFault(node, float(values['faults.kill_s']), float(values['faults.restart_s'])),)
    paused = str(values['faults.pause_node'])
    if paused != 'none' and float(values['faults.pause_s']) > 0.0:
        out += (ProcessFault(paused, float(values['faults.pause_at_s']), pause_s=float(values['faults.pause_s'])),)
    return out


class FaultPlayer:
    """Plays `faults` and `actions` on a running system (the launcher's System: kill, start,
    gone, procs, out), told sim time and the plant's gate by its progress listener (clock_ns,
    gate, heard, spin, say). `h_s`: the control period (s), which places a tug's fault on its step."""

    def __init__(self, faults: tuple[ProcessFault, ...], actions: list[ClockAction], h_s: float,
                 poll_s: float) -> None:
        self.gated = [f for f in faults if graph.tug_of(f.node) and not f.pause]  # played at the plant's gates
        self.pending = sorted((f for f in faults if not graph.tug_of(f.node) or f.pause), key=lambda f: f.kill_s)
        self.paused: list[tuple[float, ProcessFault]] = []  # (wall time to continue it, the pause)
        self.due = sorted(actions, key=lambda a: a.t_s)
        self.h_s, self.poll_s = h_s, poll_s

    @property
    def listens(self) -> bool:
        """Something is due at a sim time: the listener must hear /clock."""
        return bool(self.pending or self.gated or self.due)

    @property
    def urgent(self) -> bool:
        """A process fault is due: the launcher looks often."""
        return bool(self.pending or self.gated or self.paused)

    def resume_all(self, system: Any) -> None:
        """Continue every paused node now (the run is being stopped: a stopped process hears no signal)."""
        while self.paused:
            system.resume(self.paused.pop(0)[1].node)

    def play(self, system: Any, listener: Any, placement: Any, events: dict[str, Any]) -> None:
        """Whatever is due by the listener's sim time (events: what was done, with wall times)."""
        while self.paused and time.monotonic() >= self.paused[0][0]:
            events['pauses'][-1].update(system.resume(self.paused.pop(0)[1].node))
        while self.pending and listener.clock_ns >= round(self.pending[0].kill_s * 1e9):
            fault = self.pending.pop(0)
            if fault.pause:
                events.setdefault('pauses', []).append(system.pause(fault.node, listener.clock_ns))
                self.paused.append((time.monotonic() + fault.pause_s, fault))
                continue
            events['kills'].append(system.kill(fault.node, listener.clock_ns))
        while self.due and listener.clock_ns >= round(self.due[0].t_s * 1e9):
            action = self.due.pop(0)
            action.run()
            events['actions'].append({'what': action.what, 'clock_ns': listener.clock_ns, 'wall': time.time()})
        if self.gated and getattr(listener, 'gate', -1) >= 0:
            for fault in self.gated:
                if self.gate(system, listener, fault, placement, events):
                    break

    def gate(self, system: Any, listener: Any, fault: ProcessFault, placement: Any, events: dict[str, Any],
             timeout_s: float = 30.0) -> bool:
        """The plant waits at gate k for `fault` (a tug's): kill the tug at its kill step, start
        it again at its restart step (and hear it ask to join). True once the gate is released."""
        k, tug, h_s = listener.gate, fault.node, self.h_s
        if k == step_at(fault.kill_s, h_s) and tug not in system.gone:
            events['kills'].append(system.kill(tug, k * round(h_s * 1e9)))
            listener.gate = -1
            listener.say(control.release(k))
            return True
        if not (fault.restart_s and k == step_at(fault.restart_s, h_s) and tug in system.gone):
            return False
        listener.heard.clear()
        system.start((tug,), placement, again=True)
        system.gone.discard(tug)
        started = time.monotonic()
        print(f'tugdp run: fault: {tug} started again at sim time {k * h_s:.1f} s', file=sys.stderr, flush=True)
        log = system.out / 'logs' / f'{tug}.log'
        while not any(m.kind == Handshake.JOIN and m.node == tug for m in listener.heard):
            if time.monotonic() - started > timeout_s:
                raise FaultError(f'{tug}, started again, did not ask to join within {timeout_s:g} s; see {log}')
            if system.procs[tug].popen.poll() is not None:
                raise FaultError(f'{tug}, started again, exited with code {system.procs[tug].popen.returncode}; '
                                 f'see {log}')
            listener.spin(self.poll_s / 10)
        events['restarts'].append({'node': tug, 'clock_ns': k * round(h_s * 1e9), 'started_wall': time.time()})
        listener.gate = -1
        listener.say(control.release(k, tug))
        return True
