"""The plant's clock off the lockstep (run.clock: wall): it steps on its own timer in wall
time and waits for nobody. Pure Python (no rclpy): the plant node feeds it wall time (the
steady clock, s) and what arrives; it says when a control period ends and keeps what each tug
last reported and how old it is.

Period k is [t_k, t_k+1]; it ends at wall time t_0 + (k + 1) h / x (h the control period, x
the real-time factor), and the plant then integrates it with the force each counted tug
reported delivering last (zero-order hold): the report of step k if it came in time (then
the period is exactly the lockstep's), else that of an earlier step (the chain or the tug
lagged: the period is `late`). A counted tug whose last report is older than the report
limit in wall time is silent: the plant counts it lost (the tug's own loss policy ramps it
down after its hold). What the tugs were last commanded is kept too: at each period's end the
age of the latest command, in steps and in wall time, is the command age at the plant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any


@dataclass
class FreeRun:
    """The wall clock of a run of periods 0 .. n-1 (steps 0 .. n): see the module."""

    n: int  # the last step N
    period_s: float  # one control period in wall time: h / x (s)
    report_limit_s: float  # a counted tug silent this long (wall, s) is lost
    t0: float = math.nan  # wall time step 0 went out (s)
    reports: dict[int, tuple[int, float, Any]] = field(default_factory=dict)  # tug -> (step, received (s), report)
    command: tuple[int, float] = (-1, math.nan)  # the latest command: its step and when it came (s)
    late: list[int] = field(default_factory=list)  # periods integrated with an earlier step's report of some tug
    command_age_steps: list[int] = field(default_factory=list)  # per period k: k - the latest command's step
    command_age_ms: list[float] = field(default_factory=list)  # per period: wall age of the latest command (ms)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period_s) and self.period_s > 0.0):
            raise ValueError(f'wall clock: a period must be finite and > 0 s of wall time, got {self.period_s}')
        if not (math.isfinite(self.report_limit_s) and self.report_limit_s > 0.0):
            raise ValueError(f'wall clock: the report limit must be finite and > 0 s, got {self.report_limit_s}')

    def start(self, now: float) -> None:
        """Period 0 starts at `now` (the plant starts it once the chain has answered step 0)."""
        self.t0 = now

    def started(self) -> bool:
        return math.isfinite(self.t0)

    def due(self, k: int, now: float) -> bool:
        """Whether period k (after step k went out) has ended at wall time `now`."""
        return self.started() and k < self.n and now >= self.t0 + (k + 1) * self.period_s

    def end_of(self, k: int) -> float:
        """The wall time period k ends (s)."""
        return self.t0 + (k + 1) * self.period_s

    def report_in(self, tug: int, k: int, now: float, report: Any) -> None:
        """Tug `tug`'s report of step k came at `now` (a report older than the one held is ignored)."""
        held = self.reports.get(tug)
        if held is None or k > held[0]:
            self.reports[tug] = (k, now, report)

    def command_in(self, k: int, now: float) -> None:
        if k > self.command[0]:
            self.command = (k, now)

    def forget(self, tug: int) -> None:
        """Tug `tug` is counted again (a fresh process): its old reports are not its."""
        self.reports.pop(tug, None)

    def silent(self, counted: tuple[int, ...], now: float, since: dict[int, float]) -> list[int]:
        """The counted tugs whose last report (or, before any, since[tug]: when it was granted;
        t_0 if not given) is older than the limit at `now`."""
        def last(i: int) -> float:
            return self.reports[i][1] if i in self.reports else since.get(i, self.t0)
        return [i for i in counted if now - last(i) > self.report_limit_s]

    def period(self, k: int, counted: tuple[int, ...], now: float) -> dict[int, Any]:
        """Period k ends at `now`: the report each counted tug is held at (those that have
        reported), and what it says of timing: whether a tug lagged, the command's age."""
        held = {i: self.reports[i][2] for i in counted if i in self.reports}
        if any(i not in self.reports or self.reports[i][0] < k for i in counted):
            self.late.append(k)
        k_cmd, at = self.command
        self.command_age_steps.append(k - k_cmd if k_cmd >= 0 else -1)
        self.command_age_ms.append(1000.0 * (now - at) if k_cmd >= 0 else math.nan)
        return held


@dataclass
class Watchdog:
    """A topic that must keep coming, off the lockstep: stale once its last message is older
    than `limit_s` on the steady clock, whatever sim time does (a stalled plant stops /clock;
    the watchdog still fires). It watches from the topic's second message: step 0 is the
    run's handshake (the plant's wall clock starts once the chain has answered it), the free
    run starts after. Episodes are counted; the worst age is kept. `check` and `heard` say
    when the state changes: ('stale', age) on going stale, ('back', how long it was out) on
    the first message after."""

    topic: str
    limit_s: float  # wall seconds
    last_at: float = math.nan  # the last message (s, steady)
    is_stale: bool = False
    fired: int = 0  # stale episodes
    worst_s: float = 0.0  # the longest silence seen (s)
    messages: int = 0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.limit_s) and self.limit_s > 0.0):
            raise ValueError(f'watchdog of {self.topic}: the limit must be finite and > 0 s, got {self.limit_s}')

    def heard(self, now: float) -> tuple[str, float] | None:
        """A message came at `now`."""
        back = None
        self.messages += 1
        if self.messages > 2:
            self.worst_s = max(self.worst_s, now - self.last_at)
        if self.is_stale:
            self.is_stale = False
            back = ('back', now - self.last_at)
        self.last_at = now
        return back

    def age(self, now: float) -> float:
        """How long it has been silent (s; 0 before it is watched)."""
        return now - self.last_at if self.messages >= 2 else 0.0

    def check(self, now: float) -> tuple[str, float] | None:
        """At `now`: ('stale', its age) if it has just gone stale, else None."""
        age = self.age(now)
        self.worst_s = max(self.worst_s, age)
        if not self.is_stale and age > self.limit_s:
            self.is_stale = True
            self.fired += 1
            return ('stale', age)
        return None
