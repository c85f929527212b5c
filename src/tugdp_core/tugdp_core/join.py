"""The joins of a node's inputs: the lockstep's step join (messages of several topics
matched by step k) and, off the lockstep, the latest join (a trigger and the newest of the
rest, each input's age checked).

Every node that waits for more than one topic of step k (observer, smc, allocator,
consequence, the recorder's scene) and every single-topic reader joins through it, so the
rule "step k runs once every topic's message of step k is in" exists once. Pure Python: the
node base feeds it admitted messages (tugdp_ros.node.TugdpNode.join).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

Done = Callable[[int, dict[str, Any]], None]


class StepJoin:
    """`done(k, {topic: msg})` runs once every topic's message of step k is in.

    Unordered (the default), a step runs as soon as it is complete, in whichever order the
    messages arrived. `in_order` runs steps strictly as k = 0, 1, ...: a complete step waits
    for every earlier one (a node integrating over [t_k-1, t_k], the observer, must not skip
    a step). `sampled`: topics that come at their own rate, each with the steps it comes at
    (`comes(k)`): step k needs one of them only at those steps, and one that comes at another
    step is dropped (it is not of the grid its reader was told)."""

    def __init__(self, topics: Sequence[str], done: Done, in_order: bool = False,
                 sampled: Mapping[str, Callable[[int], bool]] | None = None) -> None:
        if not topics:
            raise ValueError('a step join needs at least one topic')
        self.topics = frozenset(topics)
        self.need = len(self.topics)
        self.done = done
        self.in_order = in_order
        self.sampled = dict(sampled or {})
        if set(self.sampled) - self.topics or set(self.sampled) == self.topics:
            raise ValueError('a step join\'s sampled topics are some of its topics, not all')
        self.next_k = 0  # in order: the next step to run
        self.pending: dict[int, dict[str, Any]] = {}

    def add(self, topic: str, k: int, msg: Any) -> None:
        """Message `msg` of `topic`, step k (admitted: on the grid, later than the topic's last)."""
        if topic not in self.topics:  # no longer awaited (require): dropped
            return
        comes = self.sampled.get(topic)
        if comes is not None and not comes(k):
            return
        if self.need == 1 and not self.in_order:
            self.done(k, {topic: msg})
            return
        got = self.pending.setdefault(k, {})
        got[topic] = msg
        if not self.in_order:
            if len(got) == self._needs(k):
                del self.pending[k]
                self.done(k, got)
            return
        self._run_in_order()

    def _needs(self, k: int) -> int:
        """How many topics step k needs: every one but the sampled ones that do not come at k."""
        if not self.sampled:
            return self.need
        return self.need - sum(1 for t, comes in self.sampled.items() if t in self.topics and not comes(k))

    def _run_in_order(self) -> None:
        while len(self.pending.get(self.next_k, ())) == self._needs(self.next_k):
            k_run = self.next_k
            self.next_k += 1
            self.done(k_run, self.pending.pop(k_run))

    def require(self, topics: Sequence[str]) -> None:
        """From now on a step needs these topics (a fleet whose members come and go: the
        plant awaits the reports of the tugs it counts). What is pending loses the messages of
        topics no longer needed, and every step now complete runs (in step order)."""
        if not topics:
            raise ValueError('a step join needs at least one topic')
        self.topics = frozenset(topics)
        self.need = len(self.topics)
        for k in sorted(self.pending):
            got = {t: m for t, m in self.pending[k].items() if t in self.topics}
            self.pending[k] = got
        if self.in_order:
            self._run_in_order()
            return
        for k in sorted(self.pending):
            if len(self.pending.get(k, ())) == self._needs(k):
                self.done(k, self.pending.pop(k))


class LatestJoin:
    """Off the lockstep (run.clock: wall): step k runs on the trigger topic's message of step k
    with the newest message of each other topic stamped at or before t_k; no node waits for
    another. The trigger waits at most `wait_s` (steady clock) for the other inputs of its own
    step (those of a `fresh` topic only at the steps `expects(topic, k)` says it comes), then
    runs with the newest it has; a newer trigger runs the waiting one first. The first step
    waits for every input (the DP system is up once it has answered step 0).

    An input's age when used is k minus its step (steps of the grid: the stamps are the
    plant's sim time) and, on the steady clock, how long it was held (ms); both are kept per
    topic. An input older than `limit_steps`, or missing, is stale: counted, and the step does
    not run (the stage's last output stands, which its readers in turn see grow old). A fresh
    topic (a sensor's own-rate sample) is passed only when a newer message than the one used
    last has come, and is never stale.

    While every input of step k comes within `wait_s` of its trigger, a run through it is the
    StepJoin's: the same messages, step for step."""

    KEEP = 32  # messages held per other topic (the newest at or before a late trigger's step is among them)

    def __init__(self, trigger: str, others: Sequence[str], done: Done, limit_steps: int, wait_s: float = 0.0,
                 fresh: Sequence[str] = (), expects: Callable[[str, int], bool] | None = None) -> None:
        if trigger in others:
            raise ValueError(f'a latest join\'s trigger {trigger} is not one of its other topics')
        if limit_steps < 0 or not wait_s >= 0.0:
            raise ValueError(f'a latest join\'s age limit ({limit_steps} steps) and wait ({wait_s} s) must be >= 0')
        if set(fresh) - set(others):
            raise ValueError('a latest join\'s fresh topics are some of its other topics')
        self.trigger = trigger
        self.others = tuple(others)
        self.done = done
        self.limit_steps = limit_steps
        self.wait_s = wait_s
        self.fresh = frozenset(fresh)
        self.expects = expects or (lambda topic, k: True)
        self.held: dict[str, list[tuple[int, float, Any]]] = {t: [] for t in self.others}  # (k, received s, msg)
        self.used: dict[str, int] = dict.fromkeys(self.fresh, -1)  # the step of the fresh sample used last
        self.pending: tuple[int, Any, float] | None = None  # the trigger waiting: its step, message, arrival
        self.last_k = -1  # the step that ran last
        self.ran = 0
        self.skipped = 0  # triggers that did not run: an input stale
        self.waited = 0  # triggers that ran after waiting the whole wait for some input of their step
        self.stale: dict[str, int] = dict.fromkeys(self.others, 0)
        self.age_steps: dict[str, dict[int, int]] = {t: {} for t in self.others}  # topic -> {age: count}
        self.age_ms: dict[str, list[float]] = {t: [] for t in (trigger, *self.others)}

    def add(self, topic: str, k: int, msg: Any, now: float) -> None:
        """Message `msg` of `topic`, step k (admitted), received at `now` (s, steady clock)."""
        if topic == self.trigger:
            if self.pending is not None:
                self._run_pending(now)
            self.pending = (k, msg, now)
        else:
            held = self.held.get(topic)
            if held is None:
                return
            held.append((k, now, msg))
            if len(held) > self.KEEP:
                del held[0]
        if self.pending is not None and self._complete(self.pending[0]):
            self._run_pending(now)

    def poll(self, now: float) -> None:
        """At `now`: a trigger that has waited `wait_s` runs with what there is (not the first step's)."""
        if self.pending is not None and self.last_k >= 0 and now - self.pending[2] >= self.wait_s:
            self.waited += 1
            self._run_pending(now)

    def _complete(self, k: int) -> bool:
        """Whether every other input of step k is in (a fresh one's only if it comes at k)."""
        for topic in self.others:
            if topic in self.fresh and not self.expects(topic, k):
                continue
            held = self.held[topic]
            if not any(e[0] == k for e in reversed(held)):
                return False
        return True

    def _run_pending(self, now: float) -> None:
        assert self.pending is not None
        k, msg, at = self.pending
        self.pending = None
        self.run(k, {self.trigger: msg}, now, at)

    def run(self, k: int, got: dict[str, Any], now: float, trigger_at: float = math.nan) -> bool:
        """Step k with `got` (its trigger's message, or none: a stage predicting without it) and
        the newest of every other topic at or before k; whether it ran. A step not later than
        the last one run is dropped (it would integrate backwards)."""
        if k <= self.last_k:
            return False
        picked: dict[str, tuple[int, float, Any]] = {}
        stale = False
        for topic in self.others:
            entry = next((e for e in reversed(self.held[topic]) if e[0] <= k), None)
            if topic in self.fresh:
                if entry is not None and entry[0] > self.used[topic]:
                    picked[topic] = entry
                continue
            if entry is None or k - entry[0] > self.limit_steps:
                self.stale[topic] += 1
                stale = True
                continue
            picked[topic] = entry
        if stale:
            self.skipped += 1
            return False
        if self.trigger in got and math.isfinite(trigger_at):
            self.age_ms[self.trigger].append(1000.0 * (now - trigger_at))
        for topic, (k_o, at, msg) in picked.items():
            got[topic] = msg
            ages = self.age_steps[topic]
            ages[k - k_o] = ages.get(k - k_o, 0) + 1
            self.age_ms[topic].append(1000.0 * (now - at))
            if topic in self.fresh:
                self.used[topic] = k_o
        self.last_k = k
        self.ran += 1
        self.done(k, got)
        return True
