"""Off the lockstep's joins and watchdogs (tugdp_core.join.LatestJoin, tugdp_core.wallclock.Watchdog):
a trigger runs with the newest of the rest at or before its step, waits a bounded time for its
own step's, never uses an input older than the limit, and a silence is seen on the steady clock."""
from __future__ import annotations

import pytest

from tugdp_core.join import LatestJoin, StepJoin
from tugdp_core.wallclock import Watchdog


def _join(limit: int = 3, wait_s: float = 0.005, **kw: object) -> tuple[LatestJoin, list[tuple[int, dict]]]:
    ran: list[tuple[int, dict]] = []
    return LatestJoin('m', ['s'], lambda k, got: ran.append((k, dict(got))), limit, wait_s, **kw), ran


def test_in_time_inputs_give_the_step_joins_pairs_in_any_arrival_order() -> None:
    latest, ran = _join()
    step: list[tuple[int, dict]] = []
    steps = StepJoin(['m', 's'], lambda k, got: step.append((k, dict(got))))
    order = [('s', 0), ('m', 0), ('m', 1), ('s', 1), ('s', 2), ('m', 2), ('m', 3), ('s', 3)]
    for i, (topic, k) in enumerate(order):
        latest.add(topic, k, f'{topic}{k}', now=0.001 * i)  # each within the wait of its pair
        steps.add(topic, k, f'{topic}{k}')
    assert ran == step and [k for k, _ in ran] == [0, 1, 2, 3]
    assert latest.age_steps['s'] == {0: 4} and latest.waited == 0


def test_a_late_input_is_waited_for_a_bounded_time_then_the_newest_is_used() -> None:
    latest, ran = _join()
    latest.add('s', 0, 's0', 0.0)
    latest.add('m', 0, 'm0', 0.0)
    latest.add('m', 1, 'm1', 0.100)  # s1 not in: it waits
    latest.poll(0.103)
    assert [k for k, _ in ran] == [0]
    latest.poll(0.106)  # the wait is over: step 1 with s of step 0 (age 1)
    assert ran[-1] == (1, {'m': 'm1', 's': 's0'}) and latest.waited == 1
    assert latest.age_steps['s'] == {0: 1, 1: 1} and latest.age_ms['s'][-1] == pytest.approx(106.0)
    latest.add('s', 1, 's1', 0.107)  # too late for step 1: held for the next
    latest.add('m', 2, 'm2', 0.2)
    latest.add('m', 3, 'm3', 0.3)  # a newer trigger runs the waiting one first
    assert [(k, got['s']) for k, got in ran[2:]] == [(2, 's1')]


def test_the_first_step_waits_for_every_input() -> None:
    latest, ran = _join()
    latest.add('m', 0, 'm0', 0.0)
    latest.poll(10.0)
    assert ran == []
    latest.add('s', 0, 's0', 10.5)
    assert ran == [(0, {'m': 'm0', 's': 's0'})]


def test_an_input_older_than_the_limit_is_stale_and_the_step_does_not_run() -> None:
    latest, ran = _join(limit=2, wait_s=0.0)
    latest.add('s', 0, 's0', 0.0)
    latest.add('m', 0, 'm0', 0.0)
    for k in (1, 2, 3, 4):
        latest.add('m', k, f'm{k}', 0.1 * k)
        latest.poll(0.1 * k)
    assert [k for k, _ in ran] == [0, 1, 2] and latest.stale == {'s': 2} and latest.skipped == 2
    latest.add('s', 5, 's5', 0.5)  # a message of a later step than the trigger's is not used for it
    latest.add('m', 4, 'm4-again', 0.5)  # an older or repeated step never runs
    latest.add('m', 5, 'm5', 0.5)
    assert ran[-1] == (5, {'m': 'm5', 's': 's5'})


def test_a_fresh_sample_is_used_once_and_awaited_only_at_its_own_steps() -> None:
    ran: list[tuple[int, dict]] = []
    latest = LatestJoin('imu', ['clock', 'fix'], lambda k, got: ran.append((k, dict(got))), 3, 0.005,
                        fresh=['fix'], expects=lambda topic, k: k % 2 == 0)
    for k in range(4):
        latest.add('clock', k, f'c{k}', 0.1 * k)
        if k % 2 == 0:
            latest.add('imu', k, f'i{k}', 0.1 * k)  # the fix of an even step comes after its heading
            assert len(ran) == k  # waiting for its fix
            latest.add('fix', k, f'f{k}', 0.1 * k + 0.001)
        else:
            latest.add('imu', k, f'i{k}', 0.1 * k)  # no fix expected: runs at once, without one
    assert [(k, sorted(got)) for k, got in ran] == [(0, ['clock', 'fix', 'imu']), (1, ['clock', 'imu']),
                                                   (2, ['clock', 'fix', 'imu']), (3, ['clock', 'imu'])]
    assert latest.stale == {'clock': 0, 'fix': 0}


def test_predicting_without_the_trigger_uses_the_others_and_moves_the_step_on() -> None:
    latest, ran = _join()
    latest.add('s', 0, 's0', 0.0)
    latest.add('m', 0, 'm0', 0.0)
    latest.add('s', 1, 's1', 0.1)
    assert latest.run(1, {}, 0.15) and ran[-1] == (1, {'s': 's1'})
    latest.add('m', 1, 'm1-late', 0.2)  # the trigger of a step already predicted: dropped
    assert len(ran) == 2


def test_bad_joins_are_refused() -> None:
    for trigger, others, limit, wait in [('m', ['m'], 1, 0.0), ('m', ['s'], -1, 0.0), ('m', ['s'], 1, -0.1)]:
        with pytest.raises(ValueError):
            LatestJoin(trigger, others, lambda k, g: None, limit, wait)
    with pytest.raises(ValueError, match='fresh'):
        LatestJoin('m', ['s'], lambda k, g: None, 1, 0.0, fresh=['x'])


def test_a_watchdog_fires_once_per_silence_from_the_second_message_on() -> None:
    dog = Watchdog('sensors/measurement', limit_s=0.06)
    assert dog.heard(0.0) is None and dog.check(5.0) is None  # step 0: the run's handshake, not watched
    assert dog.heard(5.0) is None and dog.check(5.05) is None
    assert dog.check(5.07) == ('stale', pytest.approx(0.07)) and dog.is_stale and dog.fired == 1
    assert dog.check(5.2) is None  # the same silence: one episode
    assert dog.heard(5.5) == ('back', pytest.approx(0.5)) and not dog.is_stale
    assert dog.heard(5.52) is None and dog.worst_s == pytest.approx(0.5)
    with pytest.raises(ValueError, match='sensors/measurement'):
        Watchdog('sensors/measurement', limit_s=0.0)
