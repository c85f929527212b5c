"""docs/observers.md is what its committed sweep data renders to (the data's freshness is not
checked here: the sweep is `scripts/tugdp observers`)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_dev import observers
from tugdp_dev.observer_task import FIRST_SEED, SEAS, VARIANTS

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / 'docs' / 'data' / 'observers.json'
TUNING = ROOT / 'docs' / 'data' / 'observer_tuning.json'
FRONT = ROOT / 'docs' / 'data' / 'observer_front.json'


@pytest.fixture(scope='module')
def data() -> dict:
    return json.loads(DATA.read_text())


def test_the_document_is_its_data_rendered(data: dict, tmp_path: Path) -> None:
    tuning, front = json.loads(TUNING.read_text()), json.loads(FRONT.read_text())
    assert (ROOT / 'docs' / 'observers.md').read_text() == observers.render(data, tmp_path, tuning, front)
    assert {p.name for p in tmp_path.iterdir()} == {'observers_spectra.png', 'observers_bias.png'}


def test_every_cell_runs_consecutive_unseen_seeds_and_its_flags_agree_with_its_numbers(data: dict) -> None:
    cols = data['columns']
    assert data['first_seed'] == FIRST_SEED and data['band'] == list(observers.BAND)
    for key, cell in data['cells'].items():
        sea, variant = key.split('|')
        assert sea in SEAS and variant in VARIANTS
        rows = [dict(zip(cols, r, strict=True)) for r in cell['rows']]
        assert [r['seed'] for r in rows] == list(range(FIRST_SEED, FIRST_SEED + len(rows))), key
        for r in rows:
            assert r['criterion_0'] == (r['final_position_error_m'] <= POSITION_CRITERION_M), (key, r['seed'])
            assert r['criterion_1'] == (r['final_heading_error_deg'] <= HEADING_CRITERION_DEG), (key, r['seed'])
            assert (r['observer_rms_position_error_m'] is None) == (variant == 'oracle')


def test_dp_tuned_holds_each_observers_tuned_knobs_and_runs_the_compared_observer() -> None:
    """What the tuning chose is what dp-tuned states, for both observers (kind picks one), and
    dp-tuned's observer is one of the compared variants."""
    from tugdp_dev import observer_tuning
    from tugdp_dev.observer_task import dp_tuned_variant
    from tugdp_sim import bundled
    tuned = bundled.load('dp-tuned')
    tuning = json.loads(TUNING.read_text())
    assert set(tuning['studies']) == set(observer_tuning.SPECS)
    for observer, st in tuning['studies'].items():
        spec, stated = observer_tuning.SPECS[observer]
        assert st['space'] == {k: list(v) for k, v in spec.space.items()} and st['stated'] == stated
        # the same trials each, the chosen one a trial of the study
        assert len(st['trials']) == 1 + st['config']['trials'] == 1 + observer_tuning.STUDY['trials']
        assert st['chosen'] in {t['number'] for t in st['trials']} and st['changes'] == spec.changes(st['params'])
        for k, v in st['changes'].items():
            if k in ('observer__kind', 'observer__adapt_omega'):
                continue
            assert tuned[k.replace('__', '.')] == pytest.approx(v, rel=1e-12), (observer, k)
    ys = tuning['yaw_scan']
    assert [r['yaw'] for r in ys['grid']] == list(observer_tuning.YAW_GRID)
    assert ys['chosen'] == max(r['yaw'] for r in ys['grid'] if r['feasible']
                               and r['values'][1] <= observer_tuning.CHOICE_RATE)
    for k, v in ys['changes'].items():
        assert tuned[k.replace('__', '.')] == v
    assert tuned['observer.kind'] == observer_tuning.SCANNED
    assert dp_tuned_variant() in VARIANTS


def test_the_comparison_ran_on_dp_tuned_as_it_is(data: dict) -> None:
    """The data's controller and observer knobs are dp-tuned's: a retune reruns the comparison."""
    from tugdp_dev.observer_task import dp_tuned_variant
    assert data['base'] == observers.base() and data['variant'] == dp_tuned_variant()


def _fake_results(seeds: int) -> dict:
    """Task results of one cell as `one` returns them (no figure), with distinct values."""
    from tugdp_dev.observer_task import COLUMNS
    out = {}
    for i in range(seeds):
        seed = FIRST_SEED + i
        r = {c: 0.001 * (j + 1) + 1e-7 * seed for j, c in enumerate(COLUMNS)}
        r.update({'seed': seed, 'omega_ratio_at_300s': [1.01, 0.99, 1.0], 'omega_ratio_at_end': None})
        r.update({c: bool(seed % 2) for c in COLUMNS if c.startswith('criterion_')})
        out[f'matched|kalman|{seed}'] = r
    return out


def test_committed_runs_are_carried_over_only_when_a_first_seed_runs_again_to_its_row() -> None:
    """A sweep on a new machine takes a cell's committed runs if its first seed gives its
    committed row again to the bit, and nothing of that cell otherwise; the other cells' are
    taken on their own first seeds."""
    import copy
    results = _fake_results(4)
    prior = observers.gather(results)
    witness = f'matched|kalman|{FIRST_SEED}'
    kept, why = observers.carried(prior, {witness: results[witness]})
    assert why == '' and kept == results
    again = observers.gather(kept)
    assert again == prior  # carried rows write the same data
    other = copy.deepcopy(results[witness])
    other['final_position_error_m'] = float(np.nextafter(other['final_position_error_m'], 1.0))
    assert observers.carried(prior, {witness: other}) == ({}, f'{witness} runs to another row with this code')
    assert observers.carried(prior, {})[1] == f'{witness} was not run again'
    stale = copy.deepcopy(prior)
    stale['base']['smc.G'] = [1.0, 1.0, 1.0]
    assert observers.carried(stale, {witness: results[witness]})[0] == {}
    assert observers.carried(None, {}) == ({}, '')
    # two cells: one whose first seed runs to its row again is carried, the other is not
    two = {**results, **{k.replace('matched|kalman', 'sea-slow|kalman'): v for k, v in results.items()}}
    slow = f'sea-slow|kalman|{FIRST_SEED}'
    kept, why = observers.carried(observers.gather(two), {witness: results[witness], slow: other})
    assert kept == results and why == f'{slow} runs to another row with this code'


def test_a_carried_cell_keeps_the_figure_drawn_from_more_seeds() -> None:
    results = _fake_results(2)
    fig = {'omega': [0.1], 'seeds': 10, 'psd_north': [1.0], 'psd_heading': [2.0], 't': [0.0], 'b': [[0.0]],
           'b_hat': [[0.0]]}
    data = observers.gather(results, {'matched|kalman': fig, 'sea-slow|kalman': fig})
    assert data['figures'] == {'matched|kalman': fig}  # only for a cell the data holds


def test_the_fronts_shares_count_the_samples_beyond_each_bound() -> None:
    from tugdp_dev import heading_front
    pos = np.array([0.001, 0.004, 0.006, 0.03])  # m
    hdg = np.array([0.01, 0.06, 0.3, 0.04])  # deg
    got = heading_front.shares(pos, hdg)
    assert got == {'position_over_median': 0.5, 'position_over_criterion': 0.25,
                   'heading_over_median': 0.5, 'heading_over_criterion': 0.25}


def test_the_fronts_verdicts_follow_its_data() -> None:
    """Each committed point's thrust-rate verdict is its numbers'; with every point moved off
    the tail target but one moved onto all three, the text names that one, and once its thrust
    rate is over the target it says that none meets them."""
    from tugdp_dev import heading_front
    front = json.loads(FRONT.read_text())
    assert [[p['lambda_xy'], p['lambda_yaw']] for p in front['points']] == [list(g) for g in heading_front.GRID]
    assert front['seeds'] == list(heading_front.SEEDS)
    for p in front['points']:
        v = heading_front.verdicts(p)
        assert v['rate'] == (p['thrust_rate_n_per_s'] <= heading_front.THRUST_RATE_TARGET
                             and p['thrust_rate_n_per_s'] <= 2.0 * p['oracle_thrust_rate_n_per_s'])
    good = json.loads(json.dumps(front))
    for p in good['points']:
        p['heading_over_criterion'] = 0.02  # none meets the tail target
    p = good['points'][-1]
    p.update(position_over_median=0.4, heading_over_median=0.4, position_over_criterion=0.001,
             heading_over_criterion=0.004, thrust_rate_n_per_s=0.002, oracle_thrust_rate_n_per_s=0.0012)
    text = heading_front.render(good)
    assert f"The three targets are met together at Lambda = G = {p['lambda_xy']:g}, {p['lambda_yaw']:g}." in text
    p.update(thrust_rate_n_per_s=0.0026)
    assert 'No point meets the three targets together.' in heading_front.render(good)


def test_the_fronts_shares_at_dp_tuneds_own_point_are_its_monte_carlos_rates() -> None:
    """The pooled station-keeping shares estimate the chance of a final error beyond each bound:
    at dp-tuned's own gains (the front's first point, seeds 1001-1012) they equal the rates of
    its committed 1000-seed Monte Carlo (seeds 1-1000), within the sampling error of both."""
    from tugdp_dev import heading_front
    front = json.loads(FRONT.read_text())
    p = front['points'][0]
    from tugdp_sim import bundled
    sc = bundled.load('dp-tuned')
    assert [p['lambda_xy'], p['lambda_xy'], p['lambda_yaw']] == sc['smc.Lambda'] == sc['smc.G']
    mc = json.loads((ROOT / 'docs' / 'data' / 'montecarlo_confidence.json').read_text())['dp-tuned']
    cols = mc['columns']
    pos = np.array([r[cols.index('final_position_error_m')] for r in mc['rows']])
    hdg = np.array([r[cols.index('final_heading_error_deg')] for r in mc['rows']])
    want = heading_front.shares(pos, hdg)
    for k in ('position_over_median', 'heading_over_median'):
        assert abs(p[k] - want[k]) <= 0.05, (k, p[k], want[k])
    for k in ('position_over_criterion', 'heading_over_criterion'):
        assert abs(p[k] - want[k]) <= 0.01, (k, p[k], want[k])
