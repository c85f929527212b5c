"""The control plane's messages, and the decoder of the words bags carried before them."""
from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Header

from tugdp_msgs.msg import FleetEvent, Handshake, NodeExit, RunOutcome
from tugdp_ros import control, legacy


def fields(msg: Handshake) -> tuple[int, str, str, int]:
    return msg.kind, msg.node, msg.nonce, msg.k


def test_every_old_word_reads_as_its_handshake() -> None:
    assert fields(legacy.handshake('observer')) == (Handshake.READY, 'observer', '', 0)
    assert fields(legacy.handshake('tugdp_launcher')) == (Handshake.READY, 'tugdp_launcher', '', 0)
    assert fields(legacy.handshake('tug_3 join 9f2c')) == (Handshake.JOIN, 'tug_3', '9f2c', 0)
    assert fields(legacy.handshake('plant grants tug_3 9f2c from 120')) == (Handshake.GRANT, 'tug_3', '9f2c', 120)
    assert fields(legacy.handshake('plant lost tug_2')) == (Handshake.LOST, 'tug_2', '', 0)
    assert fields(legacy.handshake('tugdp_launcher@300')) == (Handshake.RELEASE, '', '', 300)
    assert fields(legacy.handshake('tugdp_launcher@300 tug_2')) == (Handshake.RELEASE, 'tug_2', '', 300)
    assert fields(legacy.handshake('plant grants tug_3 9f2c from 120')) == fields(control.grant('tug_3', '9f2c', 120))


@pytest.mark.parametrize('word', ['', 'plant grants tug_3 9f2c from x', 'tug_0 join n', 'plant lost observer',
                                  'tugdp_launcher@x', 'tugdp_launcher@3 tug_1 more', 'a b'])
def test_a_word_of_no_kind_is_refused_by_name(word: str) -> None:
    with pytest.raises(ValueError, match='/system/ready: not a word of the old handshake'):
        legacy.handshake(word)


def status(name: str, hardware_id: str, values: dict[str, str], message: str = '') -> DiagnosticStatus:
    return DiagnosticStatus(name=name, hardware_id=hardware_id, message=message,
                            values=[KeyValue(key=k, value=v) for k, v in values.items()])


def test_old_diagnostics_read_as_the_outcome_the_exits_and_the_fleet_events() -> None:
    header = Header()
    header.stamp.sec, header.stamp.nanosec = 30, 100_000_000
    msg = DiagnosticArray(header=header, status=[
        status('tugdp/plant', 'simulation', {'steps': '301', 'steps_expected': '301', 'missed_deadlines': '2',
                                            'stale_commands': '1', 'wall_time_s': '12.5', 'lost_tugs': 'tug_2,tug_4'}),
        status('tugdp/observer', 'tugdp', {'received /sensors/measurement': '301', 'rejected /tugs/status': '3'}),
        status('tugdp/fleet', 'fleet', {'tug': 'tug_2', 'event': 'lost', 'detected_by': 'liveliness'}, 'gone'),
        status('tugdp/consequence', 'tugdp', {}),
        status('someone/else', 'x', {'steps': 'many'}),
    ])
    outcome, observer, event, consequence = legacy.diagnostics(msg)
    assert isinstance(outcome, RunOutcome) and isinstance(observer, NodeExit) and isinstance(event, FleetEvent)
    assert (outcome.steps, outcome.steps_expected, outcome.missed_deadlines, outcome.stale_commands,
            outcome.wall_time_s, list(outcome.lost_tugs)) == (301, 301, 2, 1, 12.5, ['tug_2', 'tug_4'])
    assert outcome.header.stamp.sec == 30 and outcome.header.stamp.nanosec == 100_000_000
    assert observer.node == 'observer' and list(observer.topics) == ['/sensors/measurement', '/tugs/status']
    assert list(observer.received) == [301, 0] and list(observer.rejected) == [0, 3]
    assert (event.tug, event.event, event.detected_by, event.text) == (2, FleetEvent.LOST, FleetEvent.LIVELINESS,
                                                                       'gone')
    assert control.event_name(event) == ('lost', 'liveliness')
    assert isinstance(consequence, NodeExit) and consequence.node == 'consequence' and not consequence.topics


def test_today_s_builders_carry_every_field() -> None:
    e = control.node_exit(5 * 10**8, 'smc', {'/a': 3, '/b': 1}, {'/b': 1, '/c': 2})
    assert (list(e.topics), list(e.received), list(e.rejected)) == (['/a', '/b', '/c'], [3, 1, 0], [0, 1, 2])
    assert e.header.stamp.nanosec == 5 * 10**8 and e.header.frame_id == ''
    f = control.fleet_event(0, 3, 'rejoined', 'handshake', 'back')
    assert control.event_name(f) == ('rejoined', 'handshake')
    with pytest.raises(KeyError):
        control.fleet_event(0, 3, 'vanished', 'handshake', '')
