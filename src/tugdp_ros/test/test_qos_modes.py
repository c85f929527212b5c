"""The readers' QoS by mode (tugdp_ros.qos, docs/interfaces.md): off the lockstep a standard
sensor's reader matches a driver publishing with rclpy's sensor-data profile, every other
chain reader keeps only the latest sample of the graph's writers, and the plant starts a run
whose sensor readers are best-effort only off the lockstep."""
from __future__ import annotations

from rclpy import qos as ros_qos
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSCompatibility, ReliabilityPolicy

from tugdp_core import graph
from tugdp_ros import qos


def _compatible(pub: object, sub: object) -> bool:
    """rclpy's check: ERROR never matches (WARNING: a policy left to the system default, as the graph's liveliness)."""
    return ros_qos.qos_check_compatible(pub, sub)[0] != QoSCompatibility.ERROR


def test_a_sensor_data_driver_feeds_the_chain_off_the_lockstep_only() -> None:
    for topic in graph.SENSOR_DRIVER_TOPICS:
        sub = qos.wall_sub(topic)
        assert sub.reliability == ReliabilityPolicy.BEST_EFFORT and sub.durability == DurabilityPolicy.VOLATILE
        assert _compatible(ros_qos.qos_profile_sensor_data, sub) and _compatible(qos.PUB, sub)
        assert not _compatible(ros_qos.qos_profile_sensor_data, qos.SUB)  # the lockstep: reliable, transient-local


def test_every_other_chain_reader_keeps_the_latest_of_the_graphs_writers() -> None:
    for topic in (graph.MEASUREMENT, graph.OBSERVER_STATE, graph.WRENCH, graph.TUG_COMMAND, graph.TUG_STATUS):
        sub = qos.wall_sub(topic)
        assert sub.history == HistoryPolicy.KEEP_LAST and sub.depth == 1
        assert sub.reliability == qos.SUB.reliability and sub.durability == qos.SUB.durability
        assert _compatible(qos.PUB, sub)


def test_the_plant_starts_on_best_effort_sensor_readers_only_off_the_lockstep() -> None:
    writer = [graph.Endpoint('drivers', True, True)]
    readers = [graph.Endpoint('recorder', True, True), graph.Endpoint('navsat', False, False)]
    assert graph.unmatched(graph.GNSS_FIX, writer, readers, 4, 'navsatfix', wall=True) is None
    lockstep = graph.unmatched(graph.GNSS_FIX, writer, readers, 4, 'navsatfix')
    assert lockstep is not None and 'navsat' in lockstep
    measurement_readers = [graph.Endpoint('observer', False, False), graph.Endpoint('recorder', True, True)]
    wrong = graph.unmatched(graph.MEASUREMENT, [graph.Endpoint('navsat', True, True)], measurement_readers, 4,
                            'navsatfix', wall=True)
    assert wrong is not None and 'observer' in wrong  # only a standard sensor's reader may be best-effort
