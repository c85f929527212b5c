"""The plant's wall clock (tugdp_core.wallclock): periods end on wall time alone, each held at
the latest report of every tug, late where one lagged, silent tugs found by the limit."""
from __future__ import annotations

import math

import pytest

from tugdp_core.wallclock import FreeRun


def test_periods_end_on_wall_time_and_hold_the_latest_report() -> None:
    f = FreeRun(n=3, period_s=0.1, report_limit_s=0.5)
    assert not f.due(0, 10.0)  # not started
    f.start(10.0)
    assert not f.due(0, 10.09) and f.due(0, 10.1) and f.end_of(2) == pytest.approx(10.3)
    f.command_in(0, 10.01)
    f.report_in(1, 0, 10.02, 'r1@0')
    f.report_in(2, 0, 10.03, 'r2@0')
    assert f.period(0, (1, 2), 10.1) == {1: 'r1@0', 2: 'r2@0'} and f.late == []
    # tug 2's report of step 1 comes after the period's end: it is held at step 0's
    f.command_in(1, 10.11)
    f.report_in(1, 1, 10.12, 'r1@1')
    assert f.period(1, (1, 2), 10.2) == {1: 'r1@1', 2: 'r2@0'} and f.late == [1]
    f.report_in(2, 0, 10.21, 'old')  # an older report than the one held: ignored
    assert f.reports[2][2] == 'r2@0'
    assert f.command_age_steps == [0, 0] and f.command_age_ms == [pytest.approx(90.0), pytest.approx(90.0)]
    assert not f.due(3, 11.0)  # step N: no period after it


def test_a_tug_silent_beyond_the_limit_is_found_from_its_grant_or_last_report() -> None:
    f = FreeRun(n=100, period_s=0.1, report_limit_s=0.5)
    f.start(0.0)
    f.report_in(1, 0, 0.05, 'r')
    assert f.silent((1, 2), 0.5, {}) == []
    assert f.silent((1, 2), 0.56, {}) == [1, 2]  # tug 2 never reported since t_0
    assert f.silent((1, 2), 0.56, {2: 0.3}) == [1]  # tug 2 granted at 0.3 s
    f.forget(1)
    assert f.silent((1,), 0.56, {1: 0.4}) == []
    period = f.period(5, (1,), 0.6)
    assert period == {} and f.late == [5] and f.command_age_steps == [-1] and math.isnan(f.command_age_ms[0])


@pytest.mark.parametrize('bad', [{'period_s': 0.0}, {'period_s': math.inf}, {'report_limit_s': -1.0}])
def test_a_bad_period_or_limit_is_named(bad: dict) -> None:
    with pytest.raises(ValueError, match='wall clock'):
        FreeRun(**{'n': 1, 'period_s': 0.1, 'report_limit_s': 1.0, **bad})
