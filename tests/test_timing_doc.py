"""docs/timing.md is what its committed data renders to, of the bundled timing scenarios as
they are; the paired differences' intervals against scipy's."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tugdp_dev import timing
from tugdp_sim import bundled

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope='module')
def data() -> dict:
    return json.loads((ROOT / 'docs' / 'data' / 'timing.json').read_text())


@pytest.fixture(scope='module')
def wall() -> dict:
    return json.loads((ROOT / 'docs' / 'data' / 'timing_wall.json').read_text())


def test_the_document_is_its_data_rendered(data: dict, wall: dict) -> None:
    assert (ROOT / 'docs' / 'timing.md').read_text() == timing.render(data, wall)


@pytest.mark.slow  # one in-process run of 600 s
def test_the_wall_data_pairs_each_seed_and_its_lockstep_rows_are_the_scenarios_as_it_is(wall: dict) -> None:
    """Off the lockstep against the lockstep: every seed has both runs; the lockstep row of the
    first seed is what the bundled station-keeping scenario gives now, to the bit; each wall run
    measured its timing; the margins are those of its delays."""
    n, first = wall['seeds'], wall['first_seed']
    assert n >= 20 and wall['scenario'] == timing.WALL and wall['real_time_factor'] == timing.WALL_RTF
    for rows in (wall['lockstep'], wall['wall']):
        assert [r['seed'] for r in rows] == list(range(first, first + n))
    assert wall['lockstep'][0] == json.loads(json.dumps(timing.one(timing.WALL, first)))
    for r in wall['wall']:
        assert 0.0 < r['latency_p50_ms'] <= r['latency_p99_ms'] <= r['latency_max_ms']
        assert 0 <= r['late_periods'] <= r['steps'] == round(bundled.load(timing.WALL)['run.duration_s'] / 0.1)
    sc, h = bundled.load(timing.WALL), wall['control_period_s']
    assert wall['late_share'] == pytest.approx(np.mean([r['late_periods'] / r['steps'] for r in wall['wall']]))
    assert wall['margins_mean_delay'] == timing.loop_margins(sc, h * wall['late_share'])
    assert wall['margins_one_period'] == timing.loop_margins(sc, h)


def test_the_data_is_of_the_bundled_scenarios_as_they_are(data: dict) -> None:
    assert list(data['rows']) == [timing.BASE, *timing.TIMING] and data['seeds'] >= 20
    for name, rows in data['rows'].items():
        assert [r['seed'] for r in rows] == list(range(timing.FIRST_SEED, timing.FIRST_SEED + data['seeds']))
        assert {r['scenario'] for r in rows} == {name}
        assert data['margins'][name] == timing.loop_margins(bundled.load(timing.BASE),
                                                            timing.delay_of(bundled.load(name)))
    assert data['scenarios']['tug-delay-200ms']['delay_s'] == pytest.approx(0.2)
    assert data['scenarios']['gnss-1hz']['gnss_rate_hz'] == 1.0
    # a delay only takes phase: the margin with it is below the margin without, per DOF
    for base, late in zip(data['margins'][timing.BASE], data['margins']['tug-delay-200ms'], strict=True):
        assert late['pm_delayed_deg'] < base['pm_deg'] == base['pm_delayed_deg']


def test_a_paired_difference_and_its_interval_are_scipys() -> None:
    from scipy import stats
    rng = np.random.default_rng(3)
    a = rng.normal(1.0, 0.1, 20)
    b = a + rng.normal(0.05, 0.02, 20)
    p = timing.paired(list(a), list(b))
    d = b - a
    lo, hi = stats.t.interval(0.95, d.size - 1, loc=d.mean(), scale=stats.sem(d))
    assert (p['n'], p['mean'], p['base_mean']) == (20, pytest.approx(d.mean()), pytest.approx(a.mean()))
    assert (p['lo'], p['hi']) == (pytest.approx(lo, rel=1e-12), pytest.approx(hi, rel=1e-12))
