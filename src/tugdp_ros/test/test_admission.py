"""Message validation: every float field of every message type of the graph is checked."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tugdp_core import graph as topics
from tugdp_ros import admission as validate
from tugdp_ros.convert import message_class


def float_fields(msg: Any, prefix: str = '') -> list[str]:
    """Independent walk of the fields: the dotted path of every float scalar or float array."""
    out = []
    for name, kind in msg.get_fields_and_field_types().items():
        v = getattr(msg, name)
        if kind in ('double', 'float') or (kind.startswith(('double[', 'float[', 'sequence<double', 'sequence<float'))):
            out.append(prefix + name)
        elif '/' in kind and '[' not in kind and 'sequence' not in kind:
            out.extend(float_fields(v, f'{prefix}{name}.'))
    return out


def set_path(msg: Any, path: str, value: float) -> None:
    *parents, leaf = path.split('.')
    for p in parents:
        msg = getattr(msg, p)
    v = getattr(msg, leaf)
    if isinstance(v, float):
        setattr(msg, leaf, value)
    else:
        arr = np.array(v, dtype=float)
        if arr.size == 0:
            arr = np.zeros(1)
        arr[-1] = value
        setattr(msg, leaf, arr)


@pytest.mark.parametrize('type_name', sorted(set(topics.TYPES.values())))
def test_every_float_field_is_checked(type_name: str) -> None:
    cls = message_class(type_name)
    assert validate.non_finite(cls()) is None
    expected = float_fields(cls())
    assert [p for p, _, _ in validate.plan_of(cls)] == expected
    for path in expected:
        for bad in (math.nan, math.inf, -math.inf):
            msg = cls()
            set_path(msg, path, bad)
            assert validate.non_finite(msg) == path, (path, bad)
