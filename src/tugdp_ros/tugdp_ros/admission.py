"""What every subscriber checks before it computes: a stamp on the step grid, later than
the last one admitted, finite numbers, and the rule of the topic's message type, registered
for the topic by whoever subscribes (tugdp_ros.rules holds every type's rule). Off the
lockstep a standard sensor's driver stamps on its own clock: its topic is admitted off the
grid (registered `off_grid`), each message at the step its stamp falls in, later than the
topic's last stamp.

The float fields of a message type are found once, from a default instance, and kept as a
plan (path, attribute chain, array or scalar): checking a message then costs a few
microseconds instead of walking its fields again on every message.
"""
from __future__ import annotations

import array
import math
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np

from tugdp_core import graph
from tugdp_core.maths import all_finite
from tugdp_ros.convert import stamp_of

Plan = tuple[tuple[str, tuple[str, ...], bool], ...]  # (dotted path, attribute chain, is an array)
_PLANS: dict[type, Plan] = {}


def _is_message(v: Any) -> bool:
    return hasattr(v, 'get_fields_and_field_types')


def _plan(sample: Any, chain: tuple[str, ...] = ()) -> list[tuple[str, tuple[str, ...], bool]]:
    out: list[tuple[str, tuple[str, ...], bool]] = []
    for name in sample.get_fields_and_field_types():
        v = getattr(sample, name)
        here = (*chain, name)
        if isinstance(v, float):
            out.append(('.'.join(here), here, False))
        elif (isinstance(v, np.ndarray) and v.dtype.kind == 'f') or (isinstance(v, array.array) and
                                                                      v.typecode in 'fd'):
            out.append(('.'.join(here), here, True))
        elif _is_message(v):
            out.extend(_plan(v, here))
    return out


def plan_of(msg_type: type) -> Plan:
    """The float fields of a message type (nested messages flattened), cached."""
    plan = _PLANS.get(msg_type)
    if plan is None:
        plan = _PLANS[msg_type] = tuple(_plan(msg_type()))
    return plan


def non_finite(msg: Any) -> str | None:
    """Dotted name of the first NaN/Inf field of a ROS message (nested messages too), or None."""
    for path, chain, is_array in plan_of(type(msg)):
        v = msg
        for attr in chain:
            v = getattr(v, attr)
        if is_array:
            if not all_finite(v):
                return path
        elif not math.isfinite(v):
            return path
    return None


Check = Callable[[Any], 'str | None']


class Admission:
    """The admission of one node's subscriptions, with its counts of rejections."""

    def __init__(self, h_ns: int, warn: Callable[[str], None]) -> None:
        self.h_ns = h_ns  # control period (ns)
        self.rejected: Counter[str] = Counter()
        self.next_step: Counter[str] = Counter()  # per topic: the least step still acceptable
        self._checks: dict[str, Check] = {}
        self._own_finite: set[str] = set()  # topics whose rule checks its own numbers
        self._off_grid: dict[str, int] = {}  # topics stamped on their own clock -> the last stamp admitted (ns)
        self._warn = warn

    def register(self, topic: str, check: Check | None, own_finite: bool = False, off_grid: bool = False) -> None:
        """The rule of `topic`'s messages beyond stamp and finiteness (None: none); once per
        topic. `own_finite`: the rule checks its own numbers, a NaN alone does not reject;
        `off_grid`: its stamps need not be on the step grid (a driver on its own clock)."""
        if topic in self._checks:
            raise ValueError(f'{topic}: an admission rule is registered already')
        if check is not None:
            self._checks[topic] = check
        if own_finite:
            self._own_finite.add(topic)
        if off_grid:
            self._off_grid[topic] = -1

    def admit(self, topic: str, msg: Any) -> int | None:
        """Step index of an acceptable message, or None after rejecting it."""
        stamp = stamp_of(msg)
        last_ns = self._off_grid.get(topic)
        why = None
        if last_ns is not None:  # the step its stamp falls in, later than the topic's last stamp
            t_ns = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
            k = t_ns // self.h_ns
            if t_ns <= last_ns:
                why = f'stamp {t_ns * 1e-9:.3f} s is not later than the last one ({last_ns * 1e-9:.3f} s)'
        else:
            try:
                k = graph.step_of(stamp.sec, stamp.nanosec, self.h_ns)
            except ValueError as exc:
                return self.reject(topic, f'{exc}')
        if why is None and last_ns is None and k < self.next_step[topic]:
            why = (f'stamp {k * self.h_ns * 1e-9:.3f} s goes backwards (expected >= '
                   f'{self.next_step[topic] * self.h_ns * 1e-9:.3f} s)')
        bad = non_finite(msg) if why is None and topic not in self._own_finite else None
        if bad:
            why = f'{bad} is not finite'
        if why is None:
            check = self._checks.get(topic)
            why = check(msg) if check is not None else None
        if why:
            return self.reject(topic, why)
        self.next_step[topic] = k + 1
        if last_ns is not None:
            self._off_grid[topic] = t_ns
        return k

    def reject(self, topic: str, why: str) -> int | None:
        """Count and warn about a message that fails admission; None (what admit returns then)."""
        self.rejected[topic] += 1
        self._warn(f'{topic}: rejected a message: {why} ({self.rejected[topic]} so far)')
        return None

    def last_step(self) -> int:
        """The last step admitted on any topic (0 before any)."""
        return max(max(self.next_step.values(), default=1) - 1, 0)
