"""Topic names, types, QoS and step stamps of the tugdp graph.

Names are relative (remappable, namespaceable) except /clock. Step k of the lockstep is
stamped t_k = k h exactly in integer nanoseconds, so every node recovers k from a stamp.
"""
from __future__ import annotations

from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

CLOCK = '/clock'
SHIP_STATE = 'ship/state'  # truth: for recording and evaluation only
MEASUREMENT = 'sensors/measurement'
OBSERVER_STATE = 'observer/state'
REFERENCE = 'guidance/reference'
WRENCH = 'control/wrench'
TUG_COMMAND = 'tugs/command'
TUG_STATUS = 'tugs/status'  # which tugs push (beyond the paper: tug loss)
ALLOCATION_STATUS = 'allocation/status'
DIAGNOSTICS = 'diagnostics'  # the plant's run outcome (steps, missed deadlines, wall time)
READY = 'system/ready'  # each node's name once its subscriptions are matched

TRUTH = (SHIP_STATE,)

TYPES: dict[str, str] = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    SHIP_STATE: 'tugdp_msgs/msg/ShipState',
    MEASUREMENT: 'tugdp_msgs/msg/Measurement',
    OBSERVER_STATE: 'tugdp_msgs/msg/ObserverState',
    REFERENCE: 'tugdp_msgs/msg/Reference',
    WRENCH: 'geometry_msgs/msg/WrenchStamped',
    TUG_COMMAND: 'tugdp_msgs/msg/TugCommand',
    TUG_STATUS: 'tugdp_msgs/msg/TugStatus',
    ALLOCATION_STATUS: 'tugdp_msgs/msg/AllocationStatus',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    READY: 'std_msgs/msg/String',
}

# Every node of the system, by its default name.
NODES = ('plant', 'sensors', 'observer', 'guidance', 'smc', 'allocator', 'recorder')

# The data flow: node -> (topics it computes from, topics it publishes). /clock of sim time,
# system/ready and the recorder (every topic) aside. Only `sensors` reads the truth.
GRAPH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    'plant': ((TUG_COMMAND,), (CLOCK, SHIP_STATE, TUG_STATUS, DIAGNOSTICS)),
    'sensors': ((SHIP_STATE,), (MEASUREMENT,)),
    'observer': ((MEASUREMENT, ALLOCATION_STATUS), (OBSERVER_STATE,)),
    'guidance': ((CLOCK,), (REFERENCE,)),
    'smc': ((OBSERVER_STATE, REFERENCE), (WRENCH,)),
    'allocator': ((WRENCH, TUG_STATUS), (ALLOCATION_STATUS, TUG_COMMAND)),
}

# The lockstep's critical path: each node computes step k from the previous one's message of
# step k, and the plant needs the allocator's to advance. Its length is the number of hops of
# the rclpy floor that scripts/tugdp bench measures.
CHAIN = ('plant', 'sensors', 'observer', 'smc', 'allocator')
CHAIN_TOPICS = (SHIP_STATE, MEASUREMENT, OBSERVER_STATE, WRENCH, TUG_COMMAND)  # CHAIN[i] publishes CHAIN_TOPICS[i]

FRAME_MAP = 'map_ned'
FRAME_BODY = 'base_link_frd'

# Reliable and transient-local everywhere: a reader that matches its writer after the first
# messages went out still receives them from the writer's history (discovery is not
# symmetric in time), so no step is lost at start-up. Writers keep the last DEPTH samples
# for late joiners; readers keep all, and acknowledge samples as soon as they are in their
# history, so a reader that is slow to take them (the recorder) loses nothing.
DEPTH = 1000
QOS_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
QOS_SUB = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def period_ns(h: float) -> int:
    """Control period h (s) in integer nanoseconds; ValueError unless exact to 1 ns."""
    ns = round(h * 1e9)
    if ns <= 0 or abs(ns - h * 1e9) > 1e-3:
        raise ValueError(f'run.control_period_s: {h} s is not a whole number of nanoseconds')
    return int(ns)


def stamp_ns(k: int, h_ns: int) -> int:
    return k * h_ns


def stamp_of(msg: Any) -> Any:
    """The stamp a stamped message carries: /clock's `clock`, else `header.stamp`."""
    return msg.clock if hasattr(msg, 'clock') else msg.header.stamp


def set_stamp(msg: Any, t_ns: int) -> Any:
    """Stamp a message in place with t_ns (ns) and return it."""
    target = stamp_of(msg)
    target.sec, target.nanosec = divmod(t_ns, 1_000_000_000)
    return msg


def step_of(sec: int, nanosec: int, h_ns: int) -> int:
    """Step index k of a stamp; ValueError if the stamp is not on the step grid."""
    t = sec * 1_000_000_000 + nanosec
    k, rem = divmod(t, h_ns)
    if rem:
        raise ValueError(f'stamp {sec}.{nanosec:09d} s is not a multiple of the control period')
    return k
