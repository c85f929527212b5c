"""What every subscriber checks before it computes: finite numbers. No rclpy here."""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def non_finite(msg: Any, prefix: str = '') -> str | None:
    """Name of the first NaN/Inf field of a ROS message (recursively), or None."""
    for name in msg.get_fields_and_field_types():
        v = getattr(msg, name)
        path = f'{prefix}{name}'
        if isinstance(v, float):
            if not math.isfinite(v):
                return path
        elif isinstance(v, np.ndarray):
            if v.dtype.kind == 'f' and not np.all(np.isfinite(v)):
                return path
        elif hasattr(v, 'get_fields_and_field_types'):
            bad = non_finite(v, path + '.')
            if bad:
                return bad
    return None
