"""rclpy QoS profiles of the graph's QoS (tugdp_core.graph.QOS): writers keep the last
`depth` samples for late joiners, readers keep all."""
from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from tugdp_core.graph import FLEET_LEASE_S, FLEET_TOPICS, QOS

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
