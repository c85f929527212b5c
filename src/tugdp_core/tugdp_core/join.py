"""The one step join of the lockstep: messages of several topics matched by step k.

Every node that waits for more than one topic of step k (observer, smc, allocator,
consequence, the recorder's scene) and every single-topic reader joins through it, so the
rule "step k runs once every topic's message of step k is in" exists once. Pure Python: the
node base feeds it admitted messages (tugdp_ros.node.TugdpNode.join).
"""
from __future__ import annotations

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
