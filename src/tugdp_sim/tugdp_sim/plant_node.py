"""plant: the ship plus bias and waves, the single time authority of the lockstep.

Publishes /clock and the true state (ship/state, for recording and evaluation only) at t_k,
then waits for the tug command stamped t_k, applies the wrench the tugs deliver (B f), and
integrates to t_k+1. Simulated time starts once every node of `expected_nodes` has announced
that its subscriptions are matched. A command missing for `command_deadline_s` of wall time
is a missed deadline: the last command is held (for `hold_missed_commands` periods in a row,
then zero thrust: the safe command once the chain is gone) and the miss counted and reported.
A lost tug (scenario faults) pushes nothing; tugs/status tells the allocator which tugs push.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from tugdp_allocation import build as alloc_build
from tugdp_common import node as rt
from tugdp_common import topics
from tugdp_msgs.msg import ShipState, TugCommand, TugStatus
from tugdp_observer.kinematics import ssa
from tugdp_sim import build, faults

NAME = 'plant'


def state_msg(t_ns: int, x: np.ndarray) -> ShipState:
    """Plant state x = [eta (heading unwrapped), nu, b, xi] as ShipState (heading wrapped)."""
    eta = x[0:3].copy()
    eta[2] = ssa(float(x[2]))
    return ShipState(header=rt.header(t_ns, topics.FRAME_MAP), eta=eta, nu=x[3:6], b=x[6:9], eta_w=x[12:15],
                     xi=x[9:15], psi_unwrapped=float(x[2]))


def diagnostics_msg(t_ns: int, steps: int, expected: int, missed: int, stale: int, wall_s: float) -> DiagnosticArray:
    """The run's outcome, published once at the end: recorded, so a bag tells its own story."""
    ok = steps == expected and missed == 0
    values = {'steps': steps, 'steps_expected': expected, 'missed_deadlines': missed, 'stale_commands': stale,
              'wall_time_s': repr(wall_s)}
    st = DiagnosticStatus(level=DiagnosticStatus.OK if ok else DiagnosticStatus.WARN, name='tugdp/plant',
                          message='run complete' if ok else f'{missed} missed deadlines, {steps}/{expected} steps',
                          hardware_id='simulation', values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    return DiagnosticArray(header=rt.header(t_ns, topics.FRAME_MAP), status=[st])


def tug_status_msg(t_ns: int, available: np.ndarray, f_max: np.ndarray) -> TugStatus:
    return TugStatus(header=rt.header(t_ns, topics.FRAME_BODY), available=available.tolist(),
                     f_max=np.where(available, f_max, 0.0))


def clock_msg(t_ns: int) -> Clock:
    return Clock(clock=rt.time_msg(t_ns))


class PlantNode(rt.TugdpNode):
    NAME = NAME

    def __init__(self) -> None:
        super().__init__(NAME, build.KEYS_PLANT)
        v = self.values
        param = self.declare_option
        self.deadline_s = float(param('command_deadline_s', 2.0, 'wall-clock wait for the tug command (s)', 1e-3))
        self.hold_missed = int(param('hold_missed_commands', 1, 'missed deadlines in a row during which the last '
                                     'command is held; after them zero thrust'))
        self.rtf = float(param('real_time_factor', 0.0, 'pace sim time at this multiple of wall time (0 = lockstep '
                                                        'as fast as the chain runs)', 0.0))
        self.progress_s = float(param('progress_period_s', 0.0, 'print a PROGRESS line on stdout every so many '
                                                                'wall seconds (0 = never)', 0.0))
        self.expected = set(param('expected_nodes', list(topics.NODES),
                                  'nodes that must announce readiness before sim time starts'))
        self.expected.discard(NAME)
        self.h = float(v['run.control_period_s'])
        self.n = build.steps(v)
        self.plant = build.plant(v, int(v['run.seed']))
        tugs = alloc_build.tugs(v)
        self.B, self.f_max = tugs.B, tugs.f_max
        self.f = np.zeros(self.B.shape[1])  # last command applied (N)
        self.available = np.ones(self.B.shape[1], dtype=bool)
        self.tugs_available = faults.TugAvailability(self.values, self.B.shape[1])
        self.k = -1  # -1: waiting for the graph
        self.missed = 0
        self.missed_in_a_row = 0
        self.stale = 0
        self.heard: set[str] = set()
        self.t_start = 0.0
        self.t_published = 0.0
        self.t_progress = 0.0
        self.pub_clock = self.add_publisher(Clock, topics.CLOCK)
        self.pub_state = self.add_publisher(ShipState, topics.SHIP_STATE)
        self.pub_tugs = self.add_publisher(TugStatus, topics.TUG_STATUS)
        self.add_subscription(TugCommand, topics.TUG_COMMAND, self.on_command)
        self.add_subscription(String, topics.READY, self.on_ready)
        self.create_timer(min(0.01, self.deadline_s / 4), self.on_tick, clock=self._wall)

    def on_ready(self, msg: String) -> None:
        self.heard.add(msg.data)

    def on_tick(self) -> None:
        now = self.wall_time()
        if self.k < 0:
            if self.is_ready and self.expected <= self.heard:
                self.get_logger().info(f'graph matched ({", ".join(sorted(self.heard))}): sim time starts')
                self.t_start = now
                self.k = 0
                if self.progress_s:
                    print('STARTED', flush=True)
                self.publish_step()
            return
        if self.done:
            return
        if self.progress_s and now - self.t_progress >= self.progress_s:
            self.t_progress = now
            print(f'PROGRESS {self.k * self.h:.3f} {self.n * self.h:.3f} {now - self.t_start:.3f} {self.missed}',
                  flush=True)
        if now - self.t_published > self.deadline_s:
            self.missed += 1
            self.missed_in_a_row += 1
            if self.missed_in_a_row > self.hold_missed:
                self.f = np.zeros_like(self.f)  # the chain is gone: the safe command is no push
            self.get_logger().warning(
                f'no {topics.TUG_COMMAND} stamped t = {self.k * self.h:.1f} s within {self.deadline_s} s: '
                f'{"zero thrust" if self.missed_in_a_row > self.hold_missed else "holding the last command"} '
                f'(missed {self.missed})')
            self.advance()

    def check_tugs_command(self, msg: TugCommand) -> str | None:
        f = np.asarray(msg.force)
        if np.any(f < 0.0) or np.any(f > self.f_max * (1 + 1e-9)):
            return f'force {f.tolist()} N outside [0, f_max = {self.f_max.tolist()}]'
        return None

    def on_command(self, msg: TugCommand, k: int) -> None:
        if self.k < 0 or self.done:
            return
        if k != self.k:
            self.stale += 1
            return
        self.f = np.array(msg.force, dtype=float)
        self.missed_in_a_row = 0
        self.advance()

    def advance(self) -> None:
        """Apply the held command over [t_k, t_k+1] and publish step k+1; done after step N."""
        if self.k >= self.n:
            self.done = True
            self.wall_s = self.wall_time() - self.t_start
            self.send(self.diag_pub, diagnostics_msg(topics.stamp_ns(self.k, self.h_ns), self.k, self.n, self.missed,
                                                     self.stale, self.wall_s))
            return
        self.plant.step(self.B @ (self.f * self.available), self.h)  # a lost tug pushes nothing
        self.k += 1
        if self.rtf > 0.0:  # paced mode: wall time by definition, never used by the maths
            wait = self.t_start + self.k * self.h / self.rtf - self.wall_time()
            if wait > 0.0:
                time.sleep(wait)
        self.publish_step()

    def publish_step(self) -> None:
        t_ns = topics.stamp_ns(self.k, self.h_ns)
        self.available = self.tugs_available(self.k * self.h)
        # The lockstep's critical path first: ship/state starts the chain (sensors), /clock
        # (guidance) and tugs/status (allocator) are needed hops later. A write takes 0.25 ms
        # of wall time here, /clock with its 8 readers 0.8 ms (docs/performance.md).
        self.send(self.pub_state, state_msg(t_ns, self.plant.state))
        self.send(self.pub_clock, clock_msg(t_ns))
        self.send(self.pub_tugs, tug_status_msg(t_ns, self.available, self.f_max))
        self.t_published = self.wall_time()

    def report(self) -> dict[str, Any]:
        return {**super().report(), 'steps': max(self.k, 0), 'steps_expected': self.n, 'finished': self.done,
                'missed_deadlines': self.missed, 'stale_commands': self.stale,
                'wall_time_s': getattr(self, 'wall_s', self.wall_time() - self.t_start if self.k >= 0 else 0.0)}


def main() -> int:
    return rt.main(PlantNode)
