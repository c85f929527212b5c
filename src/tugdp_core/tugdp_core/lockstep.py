"""The lockstep's coordination as a pure core: events in, actions out. No rclpy, no clock.

The time authority (the plant node) feeds it what it sees and carries out what it returns:

events                                        actions
  graph(now, ready)    the graph is matched     Publish(k)        publish step k (truth, /clock, status)
  published(now)       step k went out          Grant(tug, nonce, k)  say tug is counted from step k
  word_join(tug, nonce), word_release(k, tug)   Lose(tug, k, how) / Rejoin(tug, k)  count it out / in
  liveliness_lost(tug)                          Await(k, tugs)    the join awaits the command (and these)
  step_in(k, reported, now)  command and reports in   Integrate(k)  take step k's reports, step the plant
  tick(now, command_in, reported)  what step k has    Hold(k, zero, limit_s)  no command in time: hold
                                                      (or zero) the forces
                                                Wait(k)           at a gate, until the launcher releases it
                                                Finish(k)         the run is over (its outcome follows)

Step k starts once step k-1 integrated (Publish(k)); it ends when the allocator's command of
step k and the report of every tug counted are in (step_in), then Integrate and Publish(k+1).
Deadlines (wall time, from `now` of the events): the first command may take
`first_command_s`, any other `command_s`: past it the step is a missed deadline (the tugs'
last forces held for `hold_missed` in a row, then zero: the chain is gone). A counted tug
whose report is not in `report_s` after the step started, the command being in, or whose
writer's liveliness was lost, is lost from that step. A tug that asked to join is granted
from the next step published (at the start: every tug, from step 0); a counted tug asking
again (a new process of it) is granted once the old one is lost. `gates`: steps before which
the launcher plays a tug's process fault; sim time waits there until the launcher releases
the gate (and the tug it names asked to join), so the fault falls on the same step in every
run and the node run equals the in-process one.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple


class Publish(NamedTuple):
    k: int


class Grant(NamedTuple):
    tug: int
    nonce: str
    k: int


class Lose(NamedTuple):
    tug: int
    k: int
    how: str  # 'deadline' (no report in time), 'liveliness' (its writer's lost), 'unexpected' (another tug's number)


class Rejoin(NamedTuple):
    tug: int
    k: int


class Await(NamedTuple):
    k: int
    tugs: tuple[int, ...]  # whose reports step k awaits besides the command (none at step N)


class Integrate(NamedTuple):
    k: int  # take step k's reports and integrate [t_k, t_k+1]


class Hold(NamedTuple):
    k: int
    zero: bool  # the chain is gone: zero thrust, else the last forces held
    limit_s: float  # the deadline it missed (s)


class Wait(NamedTuple):
    k: int  # at the gate before step k


class Finish(NamedTuple):
    k: int


Action = Publish | Grant | Lose | Rejoin | Await | Integrate | Hold | Wait | Finish


@dataclass(frozen=True)
class Deadlines:
    command_s: float = 2.0  # the tug command of a step (s, wall)
    report_s: float = 2.0  # a counted tug's report, from the step's start, the command being in (s)
    first_command_s: float = 30.0  # the command of step 0, while the last pairs of the graph match (s)
    hold_missed: int = 1  # missed deadlines in a row with the last forces held; after them zero


@dataclass
class Lockstep:
    """The coordination of a run of steps 0 .. n with `tugs` tugs (see the module)."""

    n: int
    tugs: int
    deadlines: Deadlines = field(default_factory=Deadlines)
    gates: frozenset[int] = frozenset()
    k: int = -1  # the step published last (-1: waiting for the graph)
    done: bool = False
    gated: int = -1  # the gate it waits at (-1: none)
    missed: int = 0  # missed deadlines of the DP chain
    stale: int = 0  # steps that completed after the plant had gone on
    lost: set[int] = field(default_factory=set)
    dead: set[int] = field(default_factory=set)  # liveliness lost, not yet counted lost
    # tugs that have reported since they were last counted: only their liveliness is judged (a
    # tug not yet heard from is judged by the step deadline alone: at the start of a run on a
    # loaded machine a live tug's lease has lapsed before its first report)
    heard: set[int] = field(default_factory=set)
    requests: dict[int, str] = field(default_factory=dict)  # tug -> the nonce of its latest request to join
    released: dict[int, int] = field(default_factory=dict)  # gate step -> the tug whose join it also awaits (0 none)
    t_step: float = 0.0  # wall time step k started (s)
    _in_a_row: int = 0

    def counted(self) -> tuple[int, ...]:
        """The tugs (1..n) whose report of a step is awaited."""
        return tuple(i for i in range(1, self.tugs + 1) if i not in self.lost)

    # -- events --------------------------------------------------------------------------
    def word_join(self, tug: int, nonce: str) -> None:
        if 1 <= tug <= self.tugs:
            self.requests[tug] = nonce

    def word_release(self, k: int, tug: int) -> None:
        self.released[k] = tug

    def liveliness_lost(self, tug: int) -> None:
        if tug not in self.lost and tug in self.heard:
            self.dead.add(tug)

    def missing(self) -> list[int]:
        """The tugs that have not asked to join yet (before the start)."""
        return [i for i in range(1, self.tugs + 1) if i not in self.requests]

    def graph(self, now: float, ready: bool) -> list[Action]:
        """Before the start: the graph is matched as the node sees it (`ready`) and every tug
        asked to join: step 0 starts."""
        if self.k >= 0 or not ready or self.missing():
            return []
        return self._publish(0, now)

    def published(self, now: float) -> None:
        """Step k went out at wall time `now`: its deadlines run from here."""
        self.t_step = now

    def step_in(self, k: int, reported: tuple[int, ...], now: float) -> list[Action]:
        """Step k's command and the reports it awaited are in; `reported`: the tugs whose report
        is theirs (a counted tug missing from it, a report carrying another tug's number, is
        lost from step k: Lose(how='unexpected'))."""
        if self.k < 0 or self.done or self.gated >= 0:
            return []
        if k != self.k:
            self.stale += 1
            return []
        self._in_a_row = 0
        out: list[Action] = []
        if k < self.n:
            self.heard.update(i for i in reported if i not in self.lost)
            out += self._lose([(i, 'unexpected') for i in self.counted() if i not in reported])
            out.append(Integrate(k))
        return out + self._advance(now)

    def tick(self, now: float, command_in: bool, reported: tuple[int, ...]) -> list[Action]:
        """Wall time `now`: what step k has so far (its command, the tugs that reported)."""
        if self.k < 0 or self.done:
            return []
        if self.gated >= 0:
            return self._pass_gate(now)
        wait = now - self.t_step
        silent = [i for i in self.counted() if i not in reported] if self.k < self.n else []
        late = [(i, 'liveliness') for i in silent if i in self.dead]
        if command_in and wait > self.deadlines.report_s:
            late += [(i, 'deadline') for i in silent if i not in self.dead]
        if late:
            return [*self._lose(late), self._await()]
        if command_in:
            return []
        d = self.deadlines
        limit = d.command_s if self.k > 0 else max(d.command_s, d.first_command_s)
        if wait <= limit:
            return []
        self.missed += 1
        self._in_a_row += 1
        return [Hold(self.k, self._in_a_row > d.hold_missed, limit), *self._advance(now)]

    # -- off the lockstep (run.clock: wall; tugdp_core.wallclock keeps the time) ------------
    def lose(self, tugs: list[tuple[int, str]]) -> list[Action]:
        """Count these tugs (number, how) lost from step k, as the step deadline does."""
        return self._lose(tugs)

    def advance(self, now: float) -> list[Action]:
        """Period k has ended in wall time: publish step k+1 (and grant), or finish after N."""
        if self.k < 0 or self.done:
            return []
        return self._advance(now)

    # -- what follows ---------------------------------------------------------------------
    def _lose(self, tugs: list[tuple[int, str]]) -> list[Action]:
        k = max(self.k, 0)
        out: list[Action] = []
        for i, how in tugs:
            self.lost.add(i)
            self.dead.discard(i)
            self.heard.discard(i)
            self.requests.pop(i, None)
            out.append(Lose(i, k, how))
        return out

    def _await(self) -> Await:
        return Await(self.k, self.counted() if self.k < self.n else ())

    def _advance(self, now: float) -> list[Action]:
        if self.k >= self.n:
            self.done = True
            return [Finish(self.k)]
        return self._publish(self.k + 1, now)

    def _publish(self, k: int, now: float) -> list[Action]:
        if k in self.gates and k not in self.released:
            self.k, self.gated = k, k
            return [Wait(k)]
        self.k, self.gated, self.t_step = k, -1, now  # (published() moves t_step to when it went out)
        return [Publish(k), *self._grant(k), self._await()]

    def _pass_gate(self, now: float) -> list[Action]:
        k = self.gated
        if k not in self.released or (self.released[k] and self.released[k] not in self.requests):
            return []
        return self._publish(k, now)

    def _grant(self, k: int) -> list[Action]:
        """Every lost tug (at the start: every tug) that asked to join is counted from step k."""
        out: list[Action] = []
        for i, nonce in sorted(self.requests.items()):
            if k > 0 and i not in self.lost:
                continue  # counted: a new process of it is granted once the old one is lost
            del self.requests[i]
            self.dead.discard(i)
            if k > 0:
                self.lost.discard(i)
                out.append(Rejoin(i, k))
            out.append(Grant(i, nonce, k))
        return out
