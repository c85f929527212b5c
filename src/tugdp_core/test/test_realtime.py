"""The pieces of the real-time mode (tugdp_core.realtime): a stage run on each trigger with the
latest of its other inputs and their ages, watchdogs that fire once per lapse within one limit,
latency histograms."""
from __future__ import annotations

import numpy as np
import pytest

from tugdp_core.realtime import BINS_MS, Histogram, LatestJoin, Run, Watchdog

MS = 1_000_000  # ns


def test_a_trigger_runs_with_the_latest_of_the_others_and_their_ages() -> None:
    runs: list[Run] = []
    j = LatestJoin(['sensors/measurement', 'tugs/status'], ['sensors/measurement'], {'tugs/status': 0.3},
                   runs.append)
    j.add('sensors/measurement', 'y0', 0, 0)  # nothing from the tugs yet: waits
    assert runs == [] and j.waiting == 1
    j.add('tugs/status', 's0', 0, 10 * MS)
    j.add('tugs/status', 's1', 100 * MS, 110 * MS)  # not a trigger: only kept
    assert runs == []
    j.add('sensors/measurement', 'y1', 200 * MS, 250 * MS)
    (r,) = runs
    assert r.trigger == 'sensors/measurement' and r.inputs['tugs/status'].msg == 's1'
    assert r.ages_s == pytest.approx({'sensors/measurement': 0.0, 'tugs/status': 0.14})
    assert r.stale == ()
    j.add('sensors/measurement', 'y2', 300 * MS, 500 * MS)  # the tugs' status is now 0.39 s old
    assert runs[-1].stale == ('tugs/status',) and j.stale_used == {'tugs/status': 1}
    assert runs[-1].inputs['tugs/status'].msg == 's1'  # used, held, and said to be stale


def test_bad_joins_name_the_culprit() -> None:
    with pytest.raises(ValueError, match=r"no age limit for \['b'\]"):
        LatestJoin(['a', 'b'], ['a'], {}, print)
    with pytest.raises(ValueError, match='triggers'):
        LatestJoin(['a'], ['c'], {}, print)
    with pytest.raises(ValueError, match='age limit of b'):
        LatestJoin(['a', 'b'], ['a'], {'b': 0.0}, print)


def test_a_watchdog_fires_once_per_lapse_within_one_limit_and_sees_the_return() -> None:
    w = Watchdog({'observer/state': 0.5}, start_ns=0)
    assert w.check(400 * MS) == ([], [])
    new, _ = w.check(510 * MS)  # never heard of: lapsed from the start
    assert [(x.topic, round(x.age_s, 3), x.limit_s) for x in new] == [('observer/state', 0.51, 0.5)]
    assert w.check(900 * MS) == ([], [])  # still lapsed: not counted again
    w.seen('observer/state', 1000 * MS)
    assert w.check(1010 * MS) == ([], ['observer/state'])
    for t in range(1100, 3000, 100):  # publishing every 0.1 s: quiet
        w.seen('observer/state', t * MS)
        assert w.check(t * MS + 5 * MS) == ([], [])
    new, _ = w.check(3400 * MS + 1)  # stopped at 2.9 s: seen 0.5 s later
    assert [x.topic for x in new] == ['observer/state'] and w.lapses == {'observer/state': 2}


def test_the_histogram_gives_median_99th_percentile_and_bins() -> None:
    h = Histogram()
    assert h.summary()['n'] == 0 and h.summary()['p99'] is None
    rng = np.random.default_rng(1)
    x = rng.lognormal(np.log(5.0), 0.5, size=5000)
    for v in x:
        h.add(float(v))
    s = h.summary()
    assert s['n'] == 5000 and s['p50'] == pytest.approx(np.median(x))
    assert s['p99'] == pytest.approx(np.percentile(x, 99))
    assert sum(s['counts']) == 5000 and len(s['counts']) == len(BINS_MS) + 1
    with pytest.raises(ValueError, match='finite'):
        h.add(float('nan'))
