"""What tugdp serialises itself is a function of the message alone: the CDR padding that
rclpy's serialize_message leaves as it found it in the allocator's buffer is zero
(tugdp_ros.cdr), so the same seed gives the same bytes on every data topic of a bag."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from tugdp_core import graph, scenario
from tugdp_ros import cdr
from tugdp_ros.convert import message_class
from tugdp_sim import bag, bundled, closed_loop


def samples() -> list:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Point
    from nav_msgs.msg import Odometry
    from visualization_msgs.msg import Marker, MarkerArray

    from tugdp_msgs.msg import AllocationStatus, ShipState, TugStatus
    state = ShipState()
    state.header.frame_id, state.eta, state.psi_unwrapped = 'map_ned', np.array([1.0, 2.0, 3.0]), math.pi
    status = TugStatus(available=[True, False, True], f_max=[0.5, 0.0, 0.5], force_delivered=[0.1, 0.2, 0.3],
                       state=[0, 1, 2], command_received=[True, True, False], lost=[False, False, True])
    status.header.frame_id = 'base_link_frd'
    alloc = AllocationStatus(force=[1.0, 2.0], saturated_low=[True, False], status_text='solved')
    diag = DiagnosticArray(status=[DiagnosticStatus(level=b'\x01', name='tugdp/x', message='hello',
                                                    values=[KeyValue(key='k', value='vv'), KeyValue(key='kk')])])
    marker = Marker(ns='hull', points=[Point(x=1.0), Point(y=2.0), Point(z=3.0)])
    marker.header.frame_id = 'map'
    return [state, status, alloc, diag, MarkerArray(markers=[marker, marker]), Odometry(child_frame_id='base_link')]


@pytest.mark.parametrize('msg', samples(), ids=lambda m: type(m).__name__)
def test_canonical_bytes_decode_to_the_message_and_ignore_the_heap(msg: object) -> None:
    seen = set()
    for i in range(30):
        junk = [bytes([i * 7 % 256]) * 400 for _ in range(40)]  # the allocator's buffers hold something else each time
        raw = serialize_message(msg)
        del junk
        c = cdr.canonical(raw, type(msg))
        assert len(c) == len(raw) and deserialize_message(c, type(msg)) == msg
        assert all(a == b or b == 0 for a, b in zip(raw, c, strict=True))  # only padding changed, to zero
        seen.add(c)
    assert len(seen) == 1


def test_a_truncated_message_is_refused_naming_its_type() -> None:
    raw = cdr.serialize(samples()[1])
    with pytest.raises(ValueError, match='TugStatus'):
        cdr.canonical(raw[:40], type(samples()[1]))


def test_two_in_process_bags_of_one_seed_hold_the_same_bytes(tmp_path: Path) -> None:
    from tugdp_analysis import bagseries
    sc = bundled.load('paper').with_values(run__duration_s=20.0)
    f = tmp_path / 'paper.yaml'
    f.write_text(scenario.dump(sc))
    folders = []
    for name in ('a', 'b'):
        bagseries.write_inprocess(closed_loop.simulate(sc, seed=3, keep=True), tmp_path / name, f, 0.0)
        folders.append(tmp_path / name)
    a, b = (list(bag.read(d)) for d in folders)
    assert len(a) == len(b) > 200 * 10
    for ma, mb in zip(a, b, strict=True):
        assert (ma.topic, ma.log_time_ns) == (mb.topic, mb.log_time_ns)
        assert ma.data == mb.data, (ma.topic, ma.log_time_ns)
    # and each message is the canonical form of what it decodes to
    for m in a[:400]:
        assert cdr.serialize(deserialize_message(m.data, message_class(m.type))) == m.data
    assert {m.topic for m in a} >= {'/' + t for t in (graph.SHIP_STATE, graph.SCENE_MARKERS)}
