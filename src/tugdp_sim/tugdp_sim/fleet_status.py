"""The fleet as the ship knows it: assembled each step from the tugs' own reports (tugdp_tug),
what tugs/status says and the plant sums. No rclpy: the plant node and the in-process loop
both keep one.

Step k: every tug counted in the fleet reports what it did over [t_k, t_k+1]; the plant takes
those reports (`take`) and integrates with their mean forces, and the fleet's status of step
k+1 is theirs: who pushes, each one's limit, what each delivered. A tug whose report of step k
does not come (its process died, its link is cut, it hangs) is counted lost from step k
(`lose`): it pushes nothing, the allocator sees it unavailable from step k+1, and the plant no
longer waits for it. A lost tug that says it is back (the restart handshake,
docs/interfaces.md) is counted again from the step named (`rejoin`).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.spec import Values
from tugdp_core.tugs import TugConfig
from tugdp_tug import build as tug_build
from tugdp_tug.link import Link
from tugdp_tug.tug import OFF, PUSHING, Report, Tug


@dataclass(frozen=True)
class Event:
    """A change in who the fleet counts: tug `tug` lost (or back) from step `k`, and how it was seen."""

    k: int
    tug: int  # 1..N
    what: str  # 'lost' or 'rejoined'
    how: str  # for a loss: 'deadline' (its report of step k missed the step deadline) or 'liveliness'

    def text(self, h: float) -> str:
        return f'tug_{self.tug} {self.what} from step {self.k} (t = {self.k * h:.1f} s)' + \
            (f', detected by {self.how}' if self.what == 'lost' else '')


class FleetStatus:
    def __init__(self, tugs: TugConfig, available: np.ndarray, f_max: np.ndarray) -> None:
        """`available`, `f_max`: what each tug offers at t_0 (tugdp_tug.build.offers)."""
        self.tugs, self.n = tugs, tugs.n
        self.available = np.array(available, dtype=bool)  # at t_k, for the allocation of step k
        self.f_max = np.array(f_max, dtype=float)  # each tug's limit at t_k (N)
        self.force = np.zeros(self.n)  # mean delivered force over [t_k-1, t_k] (N)
        self.state = np.full(self.n, PUSHING, dtype=np.uint8)  # over [t_k-1, t_k]
        self.received = np.ones(self.n, dtype=bool)  # its link delivered its command of step k-1
        self.lost = np.zeros(self.n, dtype=bool)  # counted lost: silent
        self.events: list[Event] = []

    def counted(self) -> list[int]:
        """The tugs (1..N) whose report of a step the plant waits for."""
        return [i + 1 for i in range(self.n) if not self.lost[i]]

    def lose(self, tug: int, k: int, how: str) -> None:
        """Tug `tug` did not report step k: lost from k (no force over [t_k, t_k+1])."""
        if not self.lost[tug - 1]:
            self.lost[tug - 1] = True
            self.events.append(Event(k, tug, 'lost', how))

    def rejoin(self, tug: int, k: int) -> None:
        """Tug `tug` is back: its report of step k is awaited and counted."""
        if self.lost[tug - 1]:
            self.lost[tug - 1] = False
            self.events.append(Event(k, tug, 'rejoined', 'handshake'))

    def take(self, k: int, reports: dict[int, Report]) -> np.ndarray:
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

    @property
    def tau(self) -> np.ndarray:
        """The wrench the delivered forces give, B f (N, N, N m), body FRD."""
        return self.tugs.B @ self.force


class LocalFleet:
    """Every tug of a scenario stepped here (tugdp_tug's cores, one per tug, each on its radio
    link), and the fleet's status assembled from their reports: the in-process loop's tugs,
    and the plant's while the tugs run inside it (`local_fleet` builds it). A tug whose
    process faults.kill_node kills reports nothing from the kill's step (and is counted lost);
    with faults.restart_s it rejoins at that step as a fresh tug on the link where it was."""

    def __init__(self, tugs: dict[int, Tug], links: dict[int, Link], status: FleetStatus,
                 killed: tuple[int, int, int], fresh: Callable[[int], tuple[Tug, Link]]) -> None:
        self.tugs, self.links, self.status = tugs, links, status
        self.killed, self.dead_from, self.back_at = killed
        self.fresh = fresh  # tug i as its process starts again

    def step(self, k: int, command: np.ndarray) -> np.ndarray:
        """Step k with the allocator's command f_k (N): each tug's mean force over [t_k, t_k+1] (N)."""
        fleet, i = self.status, self.killed
        if i and k == self.back_at:
            self.tugs[i], self.links[i] = self.fresh(i)
            fleet.rejoin(i, k)
        if i and self.dead_from <= k < self.back_at:
            fleet.lose(i, k, 'deadline')
        reports = {}
        for j in fleet.counted():
            self.links[j].send(k, float(command[j - 1]))
            reports[j] = self.tugs[j].step(k, self.links[j].receive(k))
        return fleet.take(k, reports)


def local_fleet(v: Values, seed: int | None = None) -> LocalFleet:
    """The scenario's tugs and links (noise from `seed`, default run.seed) and their status."""
    seed = int(v['run.seed']) if seed is None else int(seed)
    n = tug_build.count(v)
    tugs = {i: tug_build.tug(v, i) for i in range(1, n + 1)}
    links = {i: tug_build.link(v, i, seed) for i in range(1, n + 1)}
    status = FleetStatus(core_build.tugs(v), *tug_build.offers(v))

    def fresh(i: int) -> tuple[Tug, Link]:
        return tug_build.tug(v, i), tug_build.link(v, i, seed)
    return LocalFleet(tugs, links, status, killed_tug(v), fresh)


def killed_tug(v: Values) -> tuple[int, int, int]:
    """The tug whose process faults.kill_node kills: (its number or 0, the step from which it
    is silent, the step at which it is back, or past the end)."""
    i = graph.tug_of(str(v['faults.kill_node']))
    if not i:
        return 0, 0, 0
    h = float(v['run.control_period_s'])
    restart = float(v['faults.restart_s'])
    back = tug_build.step_at(restart, h) if restart else core_build.steps(v) + 1
    return i, tug_build.step_at(float(v['faults.kill_s']), h), back
