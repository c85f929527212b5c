"""rclpy QoS profiles of the graph's QoS (tugdp_core.graph.QOS): writers keep the last
`depth` samples for late joiners, readers keep all. Off the lockstep (run.clock: wall) the
chain's readers keep only what is current: the latest sample (a node resumed after a stall
acts on it, not on a backlog), reliable and transient-local as the writers; a standard
sensor's (NavSatFix, Imu) best-effort and volatile, so that a driver publishing with the
sensor-data profile, as most do, matches it."""
from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from tugdp_core.graph import FLEET_LEASE_S, FLEET_TOPICS, QOS, SENSOR_DRIVER_TOPICS

_RELIABILITY = ReliabilityPolicy.RELIABLE if QOS.reliable else ReliabilityPolicy.BEST_EFFORT
_DURABILITY = DurabilityPolicy.TRANSIENT_LOCAL if QOS.transient_local else DurabilityPolicy.VOLATILE

PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QOS.depth, reliability=_RELIABILITY, durability=_DURABILITY)
SUB = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=_RELIABILITY, durability=_DURABILITY)
# A fleet topic (a tug's report): the same, with AUTOMATIC liveliness within FLEET_LEASE_S
_LEASE = {'liveliness': LivelinessPolicy.AUTOMATIC, 'liveliness_lease_duration': Duration(seconds=FLEET_LEASE_S)}
FLEET_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QOS.depth, reliability=_RELIABILITY,
                       durability=_DURABILITY, **_LEASE)
FLEET_SUB = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=_RELIABILITY, durability=_DURABILITY, **_LEASE)


def pub(topic: str) -> QoSProfile:
    """The writer profile of a graph topic."""
    return FLEET_PUB if topic in FLEET_TOPICS else PUB

# Off the lockstep: a chain reader keeps the latest sample; a standard sensor's reader also
# matches a best-effort, volatile driver (rclpy's qos_profile_sensor_data)
LATEST_SUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=_RELIABILITY, durability=_DURABILITY)
SENSOR_SUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)


def wall_sub(topic: str) -> QoSProfile:
    """The reader profile of a chain topic off the lockstep."""
    return SENSOR_SUB if topic in SENSOR_DRIVER_TOPICS else LATEST_SUB
