"""The fleet as the ship knows it: assembled each step from the tugs' own reports (tugdp_tug),
what tugs/status says and the plant sums. No rclpy: the plant's stage (tugdp_sim.stages)
keeps one, in process and in the plant node alike.

Step k: every tug counted in the fleet reports what it did over [t_k, t_k+1]; the plant takes
those reports (`take`) and integrates with their mean forces, and the fleet's status of step
k+1 is theirs: who pushes, each one's limit, what each delivered. A tug whose report of step k
does not come (its process died, its link is cut, it hangs) is counted lost from step k
(`lose`): it pushes nothing, the allocator sees it unavailable from step k+1, and the plant no
longer waits for it. A lost tug that is back (its process started again) is counted again
from the step it rejoins at (`rejoin`).
"""
from __future__ import annotations

import numpy as np

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.spec import Values
from tugdp_core.tugs import TugConfig
from tugdp_core.values import TugReport
from tugdp_tug.tug import OFF, PUSHING, TugParams


class FleetStatus:
    def __init__(self, tugs: TugConfig, start: list[TugParams]) -> None:
        """`start`: each tug, for what it offers at t_0 before any report (in contact: its f_max)."""
        self.tugs, self.n = tugs, tugs.n
        self.available = np.array([p.in_contact(0.0) for p in start], dtype=bool)  # at t_k, for step k's allocation
        self.f_max = np.where(self.available, [p.f_max for p in start], 0.0)  # each tug's limit at t_k (N)
        self.force = np.zeros(self.n)  # mean delivered force over [t_k-1, t_k] (N)
        self.state = np.full(self.n, PUSHING, dtype=np.uint8)  # over [t_k-1, t_k]
        self.received = np.ones(self.n, dtype=bool)  # its link delivered its command of step k-1
        self.lost = np.zeros(self.n, dtype=bool)  # counted lost: silent

    def counted(self) -> list[int]:
        """The tugs (1..N) whose report of a step the plant waits for."""
        return [i + 1 for i in range(self.n) if not self.lost[i]]

    def lose(self, tug: int) -> None:
        """Tug `tug` did not report this step: lost from it (no force over the period)."""
        self.lost[tug - 1] = True

    def rejoin(self, tug: int) -> None:
        """Tug `tug` is back: its report of this step is awaited and counted."""
        self.lost[tug - 1] = False

    def take(self, k: int, reports: dict[int, TugReport]) -> np.ndarray:
        """The reports of step k of every counted tug (by number); the mean force each tug
        delivered over [t_k, t_k+1] (N). The status becomes that of step k+1. KeyError naming
        a counted tug without a report (`lose` it first)."""
        for i in range(self.n):
            if self.lost[i]:
                self.force[i], self.available[i], self.f_max[i] = 0.0, False, 0.0
                self.state[i], self.received[i] = OFF, False
                continue
            r = reports.get(i + 1)
            if r is None:
                raise KeyError(f'tug_{i + 1}: no report of step {k} and not counted lost')
            self.force[i], self.available[i], self.f_max[i] = r.force, r.available, r.f_max
            self.state[i], self.received[i] = r.state, r.received
        return self.force.copy()

    def update(self, k: int, reports: dict[int, TugReport]) -> np.ndarray:
        """`take` of the reports of step k that came (by tug number): a counted tug without one
        is lost from step k, a lost tug with one is counted again. The forces (N)."""
        lost = self.lost
        for i in range(1, self.n + 1):
            if i in reports:
                if lost[i - 1]:
                    self.rejoin(i)
            elif not lost[i - 1]:
                self.lose(i)
        return self.take(k, reports)

    def hold(self, k: int, zero: bool) -> np.ndarray:
        """Step k without the tugs' reports (the DP computer sent no command within its
        deadline, so no tug could report): the forces of the last reports held, or none
        (`zero`: the chain is gone); who is counted and their limits stay. The forces (N)."""
        if zero:
            self.force[:] = 0.0
        return self.force.copy()

    @property
    def tau(self) -> np.ndarray:
        """The wrench the delivered forces give, B f (N, N, N m), body FRD."""
        return self.tugs.B @ self.force


def gates(v: Values) -> tuple[int, ...]:
    """The steps before which the plant waits for the launcher to play a tug's process
    fault (killed_tug): the kill's, and the restart's if it comes within the run."""
    i, dead_from, back_at = killed_tug(v)
    if not i:
        return ()
    return (dead_from, back_at) if back_at <= core_build.steps(v) else (dead_from,)


def killed_tug(v: Values) -> tuple[int, int, int]:
    """The tug whose process faults.kill_node kills: (its number or 0, the step from which it
    is silent, the step at which it is back, or past the end)."""
    i = graph.tug_of(str(v['faults.kill_node']))
    if not i:
        return 0, 0, 0
    h = float(v['run.control_period_s'])
    restart = float(v['faults.restart_s'])
    back = core_build.step_at(restart, h) if restart else core_build.steps(v) + 1
    return i, core_build.step_at(float(v['faults.kill_s']), h), back
