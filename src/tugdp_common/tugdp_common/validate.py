"""What every subscriber checks before it computes: finite numbers. No rclpy here.

The float fields of a message type are found once, from a default instance, and kept as a
plan (path, attribute chain, array or scalar): checking a message then costs a few
microseconds instead of walking its fields again on every message.
"""
from __future__ import annotations

import array
import math
from typing import Any

import numpy as np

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


def all_finite(arr: Any) -> bool:
    """True if no entry of an array (any shape) is NaN or Inf. For the small arrays of a control
    step this is several times faster than np.all(np.isfinite(arr)), whose per-call cost dominates."""
    return all(map(math.isfinite, np.ravel(arr).tolist()))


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
