"""The lockstep's coordination, events in and actions out, without rclpy or a clock: start,
steps, deadlines, lost and rejoining tugs, gates, stale steps."""
from __future__ import annotations

from tugdp_core.lockstep import Await, Deadlines, Finish, Grant, Hold, Integrate, Lockstep, Lose, Publish, Rejoin, Wait

D = Deadlines(command_s=2.0, report_s=1.0, first_command_s=30.0, hold_missed=1)


def started(n: int = 3, tugs: int = 2, gates: frozenset[int] = frozenset()) -> Lockstep:
    ls = Lockstep(n, tugs, D, gates)
    ls.word_join(1, 'a')
    assert ls.graph(0.0, True) == []  # tug 2 has not asked to join: sim time waits
    assert ls.missing() == [2]
    ls.word_join(2, 'b')
    assert ls.graph(0.0, False) == []  # the graph is not matched yet
    assert ls.graph(0.0, True) == [Publish(0), Grant(1, 'a', 0), Grant(2, 'b', 0), Await(0, (1, 2))]
    ls.published(0.0)
    return ls


def test_a_run_steps_on_each_complete_step_and_finishes_after_the_last() -> None:
    ls = started()
    assert ls.tick(0.5, True, (1,)) == []  # within the report deadline
    assert ls.step_in(0, (1, 2), 0.6) == [Integrate(0), Publish(1), Await(1, (1, 2))]
    ls.published(0.6)
    assert ls.step_in(1, (1, 2), 0.7) == [Integrate(1), Publish(2), Await(2, (1, 2))]
    assert ls.step_in(2, (1, 2), 0.8) == [Integrate(2), Publish(3), Await(3, ())]  # step N: the command only
    assert ls.step_in(3, (), 0.9) == [Finish(3)]
    assert ls.done and ls.tick(100.0, False, ()) == [] and ls.missed == 0


def test_a_step_completing_late_is_stale_and_changes_nothing() -> None:
    ls = started()
    assert ls.step_in(1, (1, 2), 0.1) == [] and ls.stale == 1 and ls.k == 0


def test_a_silent_tug_is_lost_at_the_report_deadline_and_not_awaited() -> None:
    ls = started()
    assert ls.tick(1.5, False, (1,)) == []  # no command yet: the tug is not judged
    assert ls.tick(1.5, True, (1,)) == [Lose(2, 0, 'deadline'), Await(0, (1,))]
    assert ls.counted() == (1,)
    assert ls.step_in(0, (1,), 1.6)[0] == Integrate(0)


def test_a_tug_whose_liveliness_is_lost_is_lost_at_once_and_rejoins_at_the_next_step() -> None:
    ls = started()
    assert ls.step_in(0, (1, 2), 0.05)[0] == Integrate(0)  # both heard from
    ls.published(0.05)
    ls.liveliness_lost(2)
    assert ls.tick(0.1, False, (1,)) == [Lose(2, 1, 'liveliness'), Await(1, (1,))]
    ls.word_join(2, 'c')  # its process again
    assert ls.step_in(1, (1,), 0.2) == [Integrate(1), Publish(2), Rejoin(2, 2), Grant(2, 'c', 2), Await(2, (1, 2))]
    ls.word_join(1, 'd')  # a second process of a counted tug: granted only once the first is lost
    ls.published(0.3)
    assert Grant(1, 'd', 3) not in ls.step_in(2, (1, 2), 0.4)


def test_a_tug_not_yet_heard_from_is_judged_by_the_deadline_not_its_liveliness() -> None:
    """At the start of a run on a loaded machine a live tug's lease can lapse before its first
    report: its liveliness is judged only once it has reported since it was counted."""
    ls = started()
    ls.liveliness_lost(2)  # before its first report: not counted against it
    assert ls.tick(0.1, False, (1,)) == []
    assert ls.tick(1.5, True, (1,)) == [Lose(2, 0, 'deadline'), Await(0, (1,))]  # silent: the deadline
    ls.word_join(2, 'c')
    ls.step_in(0, (1,), 1.6)
    ls.published(1.6)
    ls.liveliness_lost(2)  # granted again, not yet reported: again only the deadline judges it
    assert ls.tick(1.7, False, (1,)) == []


def test_a_report_of_another_tug_loses_the_tug_it_came_for() -> None:
    ls = started()
    assert ls.step_in(0, (1,), 0.1)[:2] == [Lose(2, 0, 'unexpected'), Integrate(0)]


def test_a_missed_command_holds_the_forces_then_zeroes_them_and_the_run_goes_on() -> None:
    ls = started()
    assert ls.tick(29.0, False, ()) == []  # step 0 has the first command's deadline
    assert ls.tick(31.0, False, ()) == [Hold(0, False, 30.0), Publish(1), Await(1, (1, 2))]
    ls.published(31.0)
    assert ls.tick(33.5, False, ()) == [Hold(1, True, 2.0), Publish(2), Await(2, (1, 2))]  # two in a row: zero
    assert ls.missed == 2
    ls.published(34.0)
    assert ls.step_in(2, (1, 2), 34.1)[0] == Integrate(2)  # a step in time resets the count
    ls.published(34.1)
    assert ls.tick(36.2, False, ())[0] == Hold(3, False, 2.0)


def test_a_gate_waits_for_the_launcher_and_the_tug_it_names() -> None:
    ls = started(n=5, gates=frozenset({2}))
    ls.published(0.0)
    ls.step_in(0, (1, 2), 0.1)
    assert ls.step_in(1, (1, 2), 0.2) == [Integrate(1), Wait(2)]
    assert ls.tick(10.0, False, ()) == []  # no deadline runs at a gate
    ls.word_release(2, 2)
    assert ls.tick(10.1, False, ()) == []  # the release names tug 2: its request to join first
    ls.word_join(2, 'e')
    assert ls.tick(10.2, False, ()) == [Publish(2), Await(2, (1, 2))]  # counted: not granted again
    assert ls.k == 2 and ls.gated == -1
