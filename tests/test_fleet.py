"""The smallest tug fleet that survives any single tug loss: the search's LP against scipy's
linprog, the bound (no five tugs survive every loss, on any geometry), the bundled six-tug
fleet proved tolerant by linprog, the search's command (tugdp_analysis.fleet_search through
`capability --fleet-search`), any tug count through the scenario checks, and the fault
scenario berthing after losing its worst tug, in process and as a node run."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from independent import lp_capability

from tugdp_core import build as core_build
from tugdp_core import fleet, scenario
from tugdp_core.capability import capability
from tugdp_core.scene import HULL_LENGTH_M
from tugdp_core.tugs import positively_spans
from tugdp_sim import bundled

LOSS = 'fleet-tolerant-loss'



@pytest.mark.slow
def test_single_loss_lp_equals_linprog_on_hull_fleets() -> None:
    cand = fleet.candidates(0.1)
    w = fleet.load_wrenches(np.array([0.2, 0.0]), 30.0)
    rng = np.random.default_rng(17)
    for n in (4, 5, 6, 7):
        idx = rng.choice(cand.x.size, size=n, replace=False)
        B, u = cand.B[:, idx], rng.uniform(0.2, 0.8, n)
        F = fleet.single_loss(B, u, w)
        for i in range(n):
            upper = u.copy()
            upper[i] = 0.0
            for d in range(w.shape[0]):
                assert F[i, d] == pytest.approx(lp_capability(B, upper, w[d])[0], abs=1e-7), (n, i, d)


@pytest.mark.slow
def test_no_five_tugs_survive_every_single_loss_on_any_geometry() -> None:
    """The bound of tugdp_core.fleet: with rank 3, fewer than six columns always leave some loss
    with a load direction held by nothing. Checked on random hull fleets and on random vectors
    of R^3 (no hull at all), and the search's best five-tug fleet keeps a zero."""
    w = fleet.load_wrenches(np.array([0.2, 0.0]))
    cand = fleet.candidates(0.1)
    rng = np.random.default_rng(5)
    for trial in range(300):
        n = 4 + trial % 2
        B = rng.normal(size=(3, n)) if trial % 3 else cand.B[:, rng.choice(cand.x.size, size=n, replace=False)]
        if np.linalg.matrix_rank(B) < 3:
            continue
        assert fleet.single_loss(B, np.full(n, 0.5), w).min() == 0.0, trial
        # the proof's half-space: c = b_1 x b_2 with b_1 off the load plane has < 2 columns on one side
        normal = np.cross(w[0], w[18])  # the load plane P is spanned by the loads from 0 and 90 deg
        b1 = int(np.argmax(np.abs(normal @ B)))
        b2 = next(j for j in range(n) if j != b1 and np.linalg.norm(np.cross(B[:, b1], B[:, j])) > 1e-9)
        c = np.cross(B[:, b1], B[:, b2])
        assert min(np.sum(c @ B > 1e-9), np.sum(c @ B < -1e-9)) < 2
    found = fleet.search(5, cand, 0.5, w, starts=3, seed=1)
    assert found.worst_n == 0.0 and found.covered < found.cases


@pytest.mark.slow
def test_the_bundled_fleet_is_six_tugs_on_the_outline_and_survives_every_loss_by_linprog() -> None:
    sc = bundled.load('fleet-tolerant')
    t = core_build.tugs(sc)
    assert t.n == fleet.LOWER_BOUND == 6
    for i in range(t.n):  # on an edge of the hull outline, pushing along its inward normal
        assert fleet.edge_of(t.contact_x[i], t.contact_y[i], t.push_angle[i]) is not None, i + 1
    point = np.array(sc['capability.load_point_m'], dtype=float)
    w = fleet.load_wrenches(point)
    cap = capability(t, point)
    worst = {}
    for k, F in cap.single_loss.items():
        upper = t.f_max.copy()
        upper[k - 1] = 0.0
        for d in range(0, w.shape[0], 3):
            assert F[d] == pytest.approx(lp_capability(t.B, upper, w[d])[0], abs=1e-7)
        assert np.all(F > 0.05), k  # every direction keeps a load held after losing tug k
        assert positively_spans(np.delete(t.B, k - 1, axis=1))  # and every wrench direction too
        worst[k] = float(F.min())
    assert np.allclose(fleet.single_loss(t.B, t.f_max, w), np.vstack(list(cap.single_loss.values())))
    lost = bundled.load(LOSS)['faults.tug_lost']
    assert worst[lost] == pytest.approx(min(worst.values()), abs=1e-12)  # the fault loses the worst tug
    # the search's record: tolerant at six, not below; its fleet is this scenario's
    data = json.loads((ROOT / 'docs' / 'data' / 'fleet.json').read_text())
    assert data['minimum_found'] == 6 and data['lower_bound'] == 6
    assert {r['tugs']: r['tolerant'] for r in data['counts']} == {4: False, 5: False, 6: True}
    six = next(r for r in data['counts'] if r['tugs'] == 6)
    assert six['worst_n'] == pytest.approx(min(worst.values()), abs=1e-6)  # the scenario's angles: 1e-5 deg
    assert sorted((round(f['x_m'], 6), round(f['y_m'], 6)) for f in six['fleet']) == sorted(
        (round(x, 6), round(y, 6)) for x, y in zip(t.contact_x, t.contact_y, strict=True))


@pytest.mark.slow
def test_fleet_search_command_writes_into_its_out_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """`capability --fleet-search --out DIR`: fleet.json (a small search here, the loss runs left
    out), the scenario's fleet LP in it, its plot and the printed report. Each count's search is
    a task on the sweep layer: its row is the search done alone (and the task's own wall time),
    and the same command again takes every row from DIR/sweep.sqlite and writes the same file."""
    import functools

    from tugdp_analysis import capability as tool
    from tugdp_analysis import capability_lp, fleet_search, sweep
    monkeypatch.setattr(fleet_search, 'FLEET_SEARCH', {'counts': [4, 6], 'spacing_m': 0.2, 'starts': 2, 'seed': 0})
    monkeypatch.setattr(fleet_search, 'fleet_result', functools.partial(fleet_search.fleet_result, run_loss=False))
    assert tool.main(['--fleet-search', '--out', str(tmp_path), '--jobs', '2']) == 0
    assert f'fleet search: 2 tasks run, 0 from {tmp_path / sweep.STORE_NAME}' in capsys.readouterr().err
    text = (tmp_path / 'fleet.json').read_text()
    data = json.loads(text)
    assert data['scenario'] == fleet_search.FLEET_SCENARIO and [r['tugs'] for r in data['counts']] == [4, 6]
    assert not data['counts'][0]['tolerant'] and data['runs'] is None
    sc = bundled.load(fleet_search.FLEET_SCENARIO)
    alone = fleet_search.count_search(6, 0.2, 0.5, sc['capability.load_point_m'], 2, 0)
    assert {k: v for k, v in data['counts'][1].items() if k != 'wall_s'} == sweep.to_json(alone)
    assert list(data['counts'][1]) == ['tugs', 'covered', 'cases', 'worst_n', 'tolerant', 'evaluations', 'wall_s',
                                       'fleet']
    assert data['lp'] == capability_lp.lp_result(sc)
    assert (tmp_path / 'capability.png').stat().st_size > 20_000
    assert (tmp_path / 'report.txt').read_text().startswith(f'fleet search on the {HULL_LENGTH_M:g} m hull')
    assert tool.main(['--fleet-search', '--out', str(tmp_path)]) == 0
    assert f'fleet search: 0 tasks run, 2 from {tmp_path / sweep.STORE_NAME}' in capsys.readouterr().err
    assert (tmp_path / 'fleet.json').read_text() == text  # each count's wall_s is its task's, kept in the store


@pytest.mark.slow
def test_per_tug_lists_need_one_length(tmp_path: Path) -> None:
    base = (ROOT / 'src/tugdp_sim/scenarios/fleet-tolerant.yaml').as_posix() + (
        '\nmeta:\n  name: {value: bad, source: ours, reason: "test"}\n'
        '  description: {value: "a bad tug list", source: ours, reason: "test"}')
    f = tmp_path / 'bad.yaml'
    f.write_text(f'extends: {base}\noverrides:\n'
                 '  tugs.lag_s: {value: [1.0, 1.0, 1.0, 1.0], source: ours, reason: "four lags for six tugs"}\n')
    with pytest.raises(scenario.ScenarioError, match=r'tugs\.lag_s has 4 values but tugs\.contact_x_m lists 6'):
        bundled.load(str(f))
    f.write_text(f'extends: {base}\noverrides:\n'
                 '  tugs.f_max_n: {value: [], source: ours, reason: "none"}\n')
    with pytest.raises(scenario.ScenarioError, match=r'tugs\.f_max_n.*one per tug'):
        bundled.load(str(f))
    f.write_text(f'extends: {base}\noverrides:\n'
                 '  faults.tug_lost: {value: 7, source: ours, reason: "no such tug"}\n')
    with pytest.raises(scenario.ScenarioError, match=r'faults\.tug_lost = 7: there are only 6 tugs'):
        bundled.load(str(f))


def test_losing_the_worst_tug_still_berths_and_the_consequence_holds_until_then(shared_runs: dict) -> None:
    from tugdp_sim import metrics
    run = shared_runs[(LOSS, None, False)]
    four = shared_runs[('tug-loss', None, False)]
    sc, s = run.scenario, run.series
    m = metrics.compute(s, sc)
    assert m['final_position_error_m'] <= 0.02 and m['final_heading_error_deg'] <= 0.2, m
    assert s['f'].shape[1] == s['force_delivered'].shape[1] == s['consequence_loss_margin'].shape[1] == 6
    for key in ('thrust_rate_rms_n_per_s', 'delivered_mean_thrust_n', 'thrust_impulse_ns'):  # per tug
        assert len(m[key]) == 6, key
    lost, t0 = int(sc['faults.tug_lost']), float(sc['faults.tug_lost_s'])
    after = s['t'] >= t0
    assert np.all(s['f'][after, lost - 1] == 0.0) and not np.any(s['available'][after, lost - 1])
    assert np.all(s['force_delivered'][1:][after[:-1], lost - 1] == 0.0)
    assert np.all(s['f'] <= 0.5 + 1e-9) and not np.any(s['saturated_high'])
    # Intact, this fleet's consequence analysis says OK at every step; the four-tug fleet warns
    # at almost every step of the same window (a single loss would lose position).
    level, level4 = s['consequence_level'], four.series['consequence_level']
    intact = s['t'] < t0
    assert np.all(level[intact] == 0) and np.all(s['consequence_margin'][intact] > 0.0)
    intact4 = four.series['t'] < float(four.scenario['faults.tug_lost_s'])
    assert np.mean(level4[intact4] == 1) > 0.95
    # after the loss five tugs are left: the fleet as it is always holds the load (never ERROR)
    assert not np.any(level == 2) and np.all(s['consequence_intact_margin'][after] > 0.0)


@pytest.mark.system
def test_node_run_of_six_tugs_losing_one_equals_the_in_process_loop(tmp_path: Path) -> None:
    """Six tugs end to end through the node system (messages, allocation, plant, observer,
    consequence, recorder, summary): the loss moved to 10 s of a 30 s run; the bag's per-tug
    series have six entries and equal the in-process loop's."""
    from tugdp_analysis import bagseries
    from tugdp_sim import closed_loop
    f = tmp_path / 'loss-early.yaml'
    f.write_text(f'extends: {(ROOT / "src/tugdp_sim/scenarios" / LOSS).with_suffix(".yaml").as_posix()}\n'
                 'meta:\n  name: {value: loss-early, source: ours, reason: "test"}\n'
                 '  description: {value: "the loss at 10 s of 30", source: ours, reason: "test"}\n'
                 'overrides:\n'
                 '  faults.tug_lost_s: {value: 10.0, source: ours, reason: "test: lost early"}\n'
                 '  run.duration_s: {value: 30.0, source: ours, reason: "test: short"}\n')
    out = tmp_path / 'run'
    p = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', str(f), '--out', str(out),
                        '--no-plots'], cwd=ROOT, text=True, capture_output=True, timeout=400)
    assert p.returncode == 0, p.stderr[-3000:]
    s, _ = bagseries.read_series(out / 'bag')
    ref = closed_loop.simulate(bundled.load(str(f))).series
    for name in ('f', 'available', 'force_delivered', 'saturated_high', 'consequence_loss_margin', 'eta'):
        assert s[name].shape == ref[name].shape, name
        assert np.allclose(s[name], ref[name], atol=1e-9, equal_nan=True), name
    assert s['f'].shape[1] == 6 and np.all(s['f'][s['t'] >= 10.0, 0] == 0.0)
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['faults']['tug_loss']['tug'] == 1
    assert math.isclose(summary['faults']['tug_loss']['thrust_of_lost_tug_while_lost_n'] or 0.0, 0.0)
