"""docs/reproduction.md and docs/reliability.md: their numbers are those of fresh runs with the
same seeds, each doc is its template rendered from docs/data (so a hand edit or a stale doc
fails), and the claims in them follow the data they are rendered from."""
from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import numpy as np
import pytest

from tugdp_sim import bundled

DOCS = Path(__file__).resolve().parent.parent / 'docs'
METRIC_KEYS = ('final_position_error_m', 'final_heading_error_deg', 'max_tracking_error_m', 'rms_tracking_error_m',
               'min_tug_thrust_n', 'max_tug_thrust_n', 'tug_saturation_fraction', 'observer_rms_position_error_m',
               'measurement_rms_position_error_m', 'observer_rms_heading_error_deg', 'bias_rms_error_rel')


def same(stored: object, fresh: object, rel: float = 1e-9) -> bool:
    """Equal, numbers to `rel` (a fresh run on another CPU may differ in the last bits: numpy's
    SIMD paths round differently; the docs print far fewer digits)."""
    if isinstance(stored, list) and isinstance(fresh, list):
        return len(stored) == len(fresh) and all(same(a, b, rel) for a, b in zip(stored, fresh, strict=True))
    if isinstance(stored, float | int) and isinstance(fresh, float | int) and not isinstance(stored, bool):
        return stored == pytest.approx(fresh, rel=rel, abs=1e-15)
    return stored == fresh


@pytest.fixture(scope='module')
def doc() -> str:
    return (DOCS / 'reproduction.md').read_text()


@pytest.fixture
def data() -> dict:
    from tugdp_dev import reproduction
    return reproduction.load_data()


@pytest.fixture
def faults() -> dict:
    return json.loads((DOCS / 'data' / 'faults.json').read_text())


def test_default_run_numbers_equal_a_fresh_run(doc: str, shared_runs: dict) -> None:
    from tugdp_dev.reproduction import SUMMARY_ROWS, fmt, num
    from tugdp_sim import metrics
    stored = json.loads((DOCS / 'data' / 'default_run_summary.json').read_text())
    sc = bundled.load('paper')
    assert stored['seed'] == sc['run.seed'] and stored['mode'] == 'nodes' and stored['steps'] == 15000
    fresh = metrics.compute(shared_runs[('paper', None, False)].series, sc)  # fresh, in-process, its own seed
    for key in METRIC_KEYS:
        assert same(stored[key], fresh[key]), (key, stored[key], fresh[key])
    for key, label, unit in SUMMARY_ROWS:
        row = f'| {label.format(end=num(fresh["sim_duration_s"]))} (`{key}`) | {fmt(fresh[key])} | {unit} |'
        assert row in doc, key


def test_montecarlo_rows_equal_fresh_runs_and_the_table(doc: str, paper_runs) -> None:
    from tugdp_dev import montecarlo
    from tugdp_sim import metrics
    mc = json.loads((DOCS / 'data' / 'montecarlo.json').read_text())
    assert mc['seeds'] == 20 and [r['seed'] for r in mc['runs']] == list(range(1, 21))
    rows = {r['seed']: r for r in mc['runs']}
    for run in paper_runs:  # seeds 1, 2, 3, computed afresh for the closed-loop tests
        fresh = metrics.compute(run.series, run.scenario)
        for key in METRIC_KEYS:
            assert same(rows[run.seed][key], fresh[key]), (run.seed, key)
    # the distribution and the table the montecarlo tool itself computes and prints
    assert mc['distribution'] == montecarlo.distribution(mc['runs'])
    assert montecarlo.table(montecarlo.distribution(mc['runs']), 20, 'paper') in doc
    assert mc['failures'] == montecarlo.failures(mc['runs'])
    if mc['failures']:  # the doc says which seed and why
        assert all(f in doc for f in mc['failures'])
        for seed in {int(f.split(':')[0].split()[1]) for f in mc['failures']}:
            assert f'- seed {seed} ' in doc.split('Why (each seed outside the criteria')[1]
    else:
        assert f'All {mc["seeds"]} seeds meet the closed-loop criteria' in doc and 'Outside the criteria' not in doc


@pytest.mark.slow
def test_the_monte_carlo_with_confidence_is_over_1000_seeds_of_fresh_runs(doc: str) -> None:
    """docs/data/montecarlo_confidence.json: paper and dp-tuned, each over seeds
    1..N >= 1000, its rates those of its rows (reproduction.render checks it too), its first
    and last seeds equal to fresh runs, and the doc shows its tables and figure."""
    from tugdp_dev import montecarlo, reproduction
    from tugdp_sim import closed_loop, metrics
    conf = json.loads((DOCS / 'data' / 'montecarlo_confidence.json').read_text())
    assert set(conf) == set(reproduction.CONFIDENCE_SCENARIOS) == {'paper', 'dp-tuned'}
    for name, mc in conf.items():
        rows = montecarlo.expand(mc)
        assert mc['seeds'] >= 1000 and [r['seed'] for r in rows] == list(range(1, mc['seeds'] + 1))
        assert mc['criteria'] == montecarlo.rates(rows, len(mc['failed_tasks']))
        assert mc['distribution'] == montecarlo.distribution(rows)
        assert mc['worst'] == montecarlo.worst(rows, name)
        sc = bundled.load(name)
        for seed in (1, mc['seeds']):
            fresh = metrics.compute(closed_loop.simulate(sc, seed=seed, record=metrics.READS).series, sc)
            for key in montecarlo.COLUMNS[1:]:
                assert same(rows[seed - 1][key], fresh[key]), (name, seed, key)
        assert montecarlo.markdown(mc) in doc
        assert f'figures/montecarlo_{name}.png' in doc and (DOCS / 'figures' / f'montecarlo_{name}.png').is_file()


def test_option_study_rows_are_fresh_runs_and_its_figures_exist(doc: str, shared_runs: dict) -> None:
    """The option study's rows against fresh runs (both options off is the default run; both
    on is paper-feasible at the default seed, simulated here), and every figure the doc shows
    is there."""
    from tugdp_dev.reproduction import VARIANT_KEYS, fmt
    from tugdp_sim import closed_loop, metrics
    options = {(o['thrust_aware'], o['bias_feedforward']): o
               for o in json.loads((DOCS / 'data' / 'options.json').read_text())}
    assert set(options) == {(False, False), (True, False), (False, True), (True, True)}
    fresh = {(False, False): metrics.compute(shared_runs[('paper', None, False)].series, bundled.load('paper'))}
    feasible = bundled.load('paper-feasible').with_values(run__seed=bundled.load('paper')['run.seed'])
    fresh[(True, True)] = metrics.compute(closed_loop.simulate(feasible).series, feasible)
    for flags, m in fresh.items():
        for key in VARIANT_KEYS:
            assert same(options[flags][key], m[key]), (flags, key)
        row = (f'| {"on" if flags[0] else "off"} | {"on" if flags[1] else "off"} | '
               + ' | '.join(fmt(m[k]) for k in VARIANT_KEYS) + ' |')
        assert row in doc
    for fig in ('fig3_track.png', 'fig4_waves_bias.png', 'fig5_thrusts.png', 'errors.png', 'montecarlo_hist.png'):
        assert f'figures/{fig}' in doc and (DOCS / 'figures' / fig).stat().st_size > 10_000


@pytest.mark.slow
def test_feasibility_numbers_are_those_of_a_fresh_analysis(doc: str) -> None:
    from tugdp_dev import reproduction
    stored = json.loads((DOCS / 'data' / 'feasibility.json').read_text())
    fresh = reproduction.feasibility()
    for key in stored:
        np.testing.assert_allclose(stored[key], fresh[key], rtol=1e-12, atol=1e-15, err_msg=key)
    assert f'X = {fresh["capacity_pos"][0]:.3f} N of surge' in doc and f'|X| = {fresh["peak_tau_d"][0]:.3f} N' in doc


def test_the_docs_are_their_templates_rendered_from_docs_data(data: dict, faults: dict) -> None:
    """What `scripts/tugdp docs --render-only` and `scripts/tugdp reliability --render-only`
    would write is what is committed: no hand edit, no doc older than its data or templates."""
    from tugdp_dev import reliability, reproduction
    assert (DOCS / 'reproduction.md').read_text() == reproduction.render(data)
    assert (DOCS / 'reliability.md').read_text() == reliability.render(faults)
    assert set(faults) == set(reliability.SCENARIOS)


def test_reproduction_claims_follow_the_data(data: dict) -> None:
    from tugdp_dev import reproduction
    doc = reproduction.render(data)
    assert 'The ship ends at B within' in doc and 'it still ends at B' in doc
    assert 'removes the saturation' in doc and 'The surge demand exceeds' in doc
    d = copy.deepcopy(data)
    d['default_run_summary']['final_position_error_m'] = 0.05
    d['options'][0]['final_position_error_m'] = 0.05
    d['options'][1]['tug_saturation_fraction'] = 0.01
    d['feasibility']['peak_tau_d'][0] = 0.5
    d['feasibility']['peak_tau_d'][1] = 0.8
    doc = reproduction.render(d)
    assert 'The ship ends at B' not in doc and 'it still ends at B' not in doc
    assert 'not final position error <= 0.02 m' in doc
    assert 'removes the saturation' not in doc and 'reduces the saturation, but does not remove it' in doc
    assert 'The sway demand exceeds' in doc and 'The surge demand' not in doc
    d['default_run_summary']['seed'] += 1  # data from another scenario than the one now bundled
    with pytest.raises(reproduction.StaleData):
        reproduction.render(d)


@pytest.mark.slow
def test_a_seed_outside_the_criteria_is_explained_from_its_run(data: dict) -> None:
    """The explanation of a seed is a condition on explain()'s measurements; 'nothing diverges'
    only where they show it."""
    from tugdp_dev import montecarlo, reproduction
    d = copy.deepcopy(data)
    run = d['montecarlo']['runs'][0]
    run['final_heading_error_deg'] = 1.0  # as if seed 1 had ended outside the heading criterion
    d['montecarlo']['failures'] = montecarlo.failures(d['montecarlo']['runs'])
    e = reproduction.explain(run['seed'])
    d['outside_criteria'] = [e]
    doc = reproduction.render(d)
    why = doc.split('Why (each seed outside the criteria, over the settled window t >= 1000 s)')[1]
    assert f'- seed {run["seed"]} (not final heading error <= 0.2 deg)' in why
    assert f'{e["final_heading_deg"]:.3f} deg' in why and f'{1000 * e["settled_position_max_m"]:.1f} mm of B' in why
    assert ('Nothing diverges' in why) == (e['settled_heading_rms_within_criterion']
                                           and e['settled_position_within_criterion'])
    e['settled_position_within_criterion'] = False
    why = reproduction.render(d).split('Why (each')[1]
    assert 'Nothing diverges' not in why and 'the position leaves `final position error <= 0.02 m`' in why
    d['outside_criteria'] = []
    with pytest.raises(reproduction.StaleData):
        reproduction.render(d)


@pytest.mark.slow
def test_reliability_claims_follow_the_data(faults: dict) -> None:
    from tugdp_dev import reliability
    doc = reliability.render(faults)
    assert 'rejects them and counts them' in doc and 'takes the fixes again after' in doc
    f = copy.deepcopy(faults)
    f['gnss-outliers']['faults']['gnss_outliers']['good_fixes_rejected'] = 3
    f['gnss-outage']['faults']['gnss_outage']['max_time_without_fix_s'] = 119.9
    f['tug-loss']['faults']['tug_loss']['unreachable_directions_while_lost'] = []
    doc = reliability.render(f)
    assert 'rejects them and counts them' not in doc and 'and 3 good fixes' in doc
    assert 'takes the fixes again after' not in doc and 'finds every direction still reachable' in doc
    f['tug-loss']['faults']['tug_loss']['lost_s'] = 600.0  # a run of another tug-loss scenario
    with pytest.raises(reliability.StaleData):
        reliability.render(f)


def test_paper_notes_quote_the_scenario_matrices() -> None:
    sc = bundled.load('paper')
    notes = (DOCS / 'paper-notes.md').read_text()
    for name, key in (('D', 'ship.D'), ('M', 'ship.M')):
        quoted = re.search(rf'{name} = (\[\[[^=]*?\]\])', notes)
        assert quoted, name
        assert np.array_equal(np.array(json.loads(quoted.group(1))), np.array(sc[key])), name
    lam = re.search(r'Lambda = diag\(([^)]*)\)', notes)
    assert lam and [float(x) for x in lam.group(1).split(',')] == sc['smc.Lambda']
    assert 'omega_n = (0.01, 0.015, 0.01) rad/s' in notes and sc['guidance.omega_n'] == [0.01, 0.015, 0.01]
