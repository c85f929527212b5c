"""Conversions every node package shares: stamps, headers, the body wrench, and the message
class of a type name (tools import these, never a node module)."""
from __future__ import annotations

import importlib
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import Header

from tugdp_core import graph


def time_msg(t_ns: int) -> Time:
    """builtin_interfaces/Time of t_ns (ns)."""
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def header(t_ns: int, frame_id: str) -> Header:
    return Header(stamp=time_msg(t_ns), frame_id=frame_id)


def stamp_of(msg: Any) -> Any:
    """The stamp a stamped message carries: /clock's `clock`, a MarkerArray's first marker's
    (ValueError if it has none), else `header.stamp`."""
    if hasattr(msg, 'clock'):
        return msg.clock
    if hasattr(msg, 'markers'):
        if not msg.markers:
            raise ValueError('an empty MarkerArray carries no stamp')
        return msg.markers[0].header.stamp
    return msg.header.stamp


def set_stamp(msg: Any, t_ns: int) -> Any:
    """Stamp a message in place with t_ns (ns) and return it (every marker of a MarkerArray)."""
    targets = [m.header.stamp for m in msg.markers] if hasattr(msg, 'markers') else [stamp_of(msg)]
    for target in targets:
        target.sec, target.nanosec = divmod(t_ns, 1_000_000_000)
    return msg


def wrench_msg(t_ns: int, tau: Any) -> WrenchStamped:
    """Body-frame wrench tau = [X (N), Y (N), N (N m)] as WrenchStamped in base_link_frd."""
    w = WrenchStamped(header=header(t_ns, graph.FRAME_BODY))
    w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z = (float(tau[0]), float(tau[1]), float(tau[2]))
    return w


def wrench_of(msg: WrenchStamped) -> np.ndarray:
    """[X (N), Y (N), N (N m)] of a body-frame WrenchStamped."""
    return np.array([msg.wrench.force.x, msg.wrench.force.y, msg.wrench.torque.z])


def message_class(type_name: str) -> Any:
    """The Python class of a ROS message type 'pkg/msg/Type'; ValueError if not installed."""
    pkg, _, name = type_name.split('/')
    try:
        return getattr(importlib.import_module(f'{pkg}.msg'), name)
    except (ImportError, AttributeError):
        raise ValueError(f'no message type {type_name!r} installed') from None


def topic_class(topic: str) -> Any:
    """The message class of a topic of the graph."""
    return message_class(graph.type_of(topic))
