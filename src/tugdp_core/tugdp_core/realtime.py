"""Off the lockstep: a stage run as data arrives, the ages of its inputs, watchdogs and
latency histograms. Pure Python (no rclpy): a node feeds it what it receives and the steady
(monotonic) clock's time, so that everything here also runs, and is tested, in process.

- LatestJoin: a stage's inputs without a step grid. A message of a trigger topic (the
  observer's measurement, the SMC's estimate, the allocator's wrench) runs the stage at once
  with the latest message of every other input; the run carries each input's age (steady
  clock, from its receipt) and which ones are older than their limit. Before every input has
  arrived once, nothing runs (counted).
- Watchdog: per topic a limit (s) on the steady clock; `check(now)` says which topics lapsed
  since the last check (an edge: a lapse is counted once, however long it lasts) and which
  came back, so a node that stops publishing is seen within one limit and a timer's period.
- Histogram: samples (ms) with their median, 99th percentile and fixed log-spaced bins.

The steady clock, not the graph's /clock: a stalled plant stops /clock, and a watchdog on it
would never fire.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np


class Arrival(NamedTuple):
    """A received message: its value, its header stamp (ns, the graph's clock) and when it
    was received (ns, the steady clock)."""

    msg: Any
    stamp_ns: int
    received_ns: int


class Run(NamedTuple):
    """What a LatestJoin hands its stage: the trigger, every input's latest arrival, each
    input's age when used (s, steady clock) and the inputs older than their limit."""

    trigger: str
    inputs: dict[str, Arrival]
    ages_s: dict[str, float]
    stale: tuple[str, ...]


class LatestJoin:
    """`done(run)` on every message of a trigger topic, with the latest of the others (see
    the module's docstring). `limits_s`: the age limit of each input that is not a trigger
    (s); a trigger is fresh by construction."""

    def __init__(self, topics: Sequence[str], triggers: Sequence[str], limits_s: Mapping[str, float],
                 done: Callable[[Run], None]) -> None:
        self.topics = tuple(dict.fromkeys(topics))
        self.triggers = frozenset(triggers)
        if not self.triggers or not self.triggers <= set(self.topics):
            raise ValueError(f'latest join: triggers {sorted(self.triggers)} must be among its topics {self.topics}')
        others = set(self.topics) - self.triggers
        missing = sorted(others - set(limits_s))
        if missing:
            raise ValueError(f'latest join: no age limit for {missing}')
        for t, lim in limits_s.items():
            if not (math.isfinite(lim) and lim > 0.0):
                raise ValueError(f'latest join: the age limit of {t} must be finite and > 0 s, got {lim}')
        self.limits_s = {t: float(limits_s[t]) for t in others}
        self.done = done
        self.latest: dict[str, Arrival] = {}
        self.waiting = 0  # trigger messages that came before every input had arrived once
        self.stale_used: dict[str, int] = dict.fromkeys(sorted(others), 0)  # runs with the input too old

    def add(self, topic: str, msg: Any, stamp_ns: int, now_ns: int) -> None:
        if topic not in self.topics:
            return
        self.latest[topic] = Arrival(msg, stamp_ns, now_ns)
        if topic not in self.triggers:
            return
        if len(self.latest) < len(self.topics):
            self.waiting += 1
            return
        ages = {t: (now_ns - a.received_ns) * 1e-9 for t, a in self.latest.items()}
        stale = tuple(t for t, lim in self.limits_s.items() if ages[t] > lim)
        for t in stale:
            self.stale_used[t] += 1
        self.done(Run(topic, dict(self.latest), ages, stale))


class Lapse(NamedTuple):
    """A topic older than its limit at a check: its age and the limit it broke (s)."""

    topic: str
    age_s: float
    limit_s: float


@dataclass
class Watchdog:
    """Per topic a limit (s) on the steady clock, from `start_ns` until its first message."""

    limits_s: Mapping[str, float]
    start_ns: int
    last_ns: dict[str, int] = field(default_factory=dict)
    lapsed: set[str] = field(default_factory=set)
    lapses: dict[str, int] = field(default_factory=dict)  # per topic: how many times it lapsed

    def __post_init__(self) -> None:
        for t, lim in self.limits_s.items():
            if not (math.isfinite(lim) and lim > 0.0):
                raise ValueError(f'watchdog: the limit of {t} must be finite and > 0 s, got {lim}')
        self.lapses = dict.fromkeys(self.limits_s, 0)

    def seen(self, topic: str, now_ns: int) -> None:
        if topic in self.limits_s:
            self.last_ns[topic] = now_ns

    def age_s(self, topic: str, now_ns: int) -> float:
        return (now_ns - self.last_ns.get(topic, self.start_ns)) * 1e-9

    def check(self, now_ns: int) -> tuple[list[Lapse], list[str]]:
        """The topics that lapsed since the last check, and those that came back."""
        new, back = [], []
        for t, lim in self.limits_s.items():
            age = self.age_s(t, now_ns)
            if age > lim and t not in self.lapsed:
                self.lapsed.add(t)
                self.lapses[t] += 1
                new.append(Lapse(t, age, float(lim)))
            elif age <= lim and t in self.lapsed:
                self.lapsed.discard(t)
                back.append(t)
        return new, back


BINS_MS = tuple(float(b) for b in np.round(np.geomspace(0.1, 10_000.0, 51), 6))  # 0.1 ms to 10 s, 10 a decade


@dataclass
class Histogram:
    """Samples (ms) and their summary: n, median, 99th percentile, max and counts per bin of
    BINS_MS (the first bin from 0, the last to infinity)."""

    samples: list[float] = field(default_factory=list)

    def add(self, ms: float) -> None:
        if not math.isfinite(ms):
            raise ValueError(f'histogram: a sample must be finite, got {ms}')
        self.samples.append(float(ms))

    def summary(self) -> dict[str, Any]:
        edges = [0.0, *BINS_MS, math.inf]
        if not self.samples:
            return {'n': 0, 'p50': None, 'p99': None, 'max': None, 'bins_ms': list(BINS_MS),
                    'counts': [0] * (len(edges) - 1)}
        x = np.asarray(self.samples)
        counts, _ = np.histogram(x, bins=np.array(edges))
        return {'n': int(x.size), 'p50': float(np.percentile(x, 50)), 'p99': float(np.percentile(x, 99)),
                'max': float(x.max()), 'bins_ms': list(BINS_MS), 'counts': counts.astype(int).tolist()}
