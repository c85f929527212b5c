"""Capability plot: the core LP against scipy's linprog, the structural result of four
pushing-only tugs, the tool's outputs (into --out, never into the repository), and the doc
against its time-domain data."""
from __future__ import annotations

import inspect
import json
import math
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import ROOT
from independent import lp_capability

from tugdp_analysis import sweep
from tugdp_core import build as core_build
from tugdp_core.capability import capability, load_directions, max_load
from tugdp_core.maths import R
from tugdp_core.tugs import TugConfig, positively_spans
from tugdp_sim import bundled

BUNDLED = bundled.names()



def random_tug_sets(count: int, n: int, seed: int) -> list[TugConfig]:
    """Pushing tugs on the sides of a 2 m x 0.4 m hull, inward angles, f_max 0.2..1 N; only the
    sets TugConfig accepts (rank 3, positively spanning)."""
    rng = np.random.default_rng(seed)
    out: list[TugConfig] = []
    while len(out) < count:
        side = rng.choice([-1.0, 1.0], n)
        x = rng.uniform(-1.0, 1.0, n)
        a = -side * rng.uniform(0.15, math.pi - 0.15, n)  # port side (y < 0) pushes towards +y
        try:
            out.append(TugConfig(contact_x=x, contact_y=0.2 * side, push_angle=a, f_max=rng.uniform(0.2, 1.0, n)))
        except ValueError:
            continue
    return out


def cases(t: TugConfig) -> list[np.ndarray]:
    """Upper bounds: intact, then each single tug lost."""
    out = [t.f_max.copy()]
    for i in range(t.n):
        u = t.f_max.copy()
        u[i] = 0.0
        out.append(u)
    return out


@pytest.mark.slow
@pytest.mark.parametrize('tug_set', ['paper', 'random'])
def test_lp_equals_linprog_in_every_direction_intact_and_after_each_loss(tug_set: str) -> None:
    sets = [core_build.tugs(bundled.load('paper'))] if tug_set == 'paper' else (
        random_tug_sets(3, 4, seed=17) + random_tug_sets(2, 5, seed=18))
    # the paper's set in every 5 deg direction from two load points; the random sets (five of them,
    # each with every loss) in 15 deg steps from one: about 700 linprogs instead of 4000
    step, points = (5.0, ([0.2, 0.0], [-0.35, 0.1])) if tug_set == 'paper' else (15.0, ([-0.35, 0.1],))
    theta = np.radians(np.arange(0.0, 360.0, step))
    for t in sets:
        for point in points:
            w = load_directions(theta, np.array(point))
            for upper in cases(t):
                F, at_max = max_load(t.B, upper, w)
                for k in range(theta.size):
                    ref, f = lp_capability(t.B, upper, w[k])
                    assert F[k] == pytest.approx(ref, abs=1e-7), (point, upper, k)
                    # every tug the core reports at its limit is at it in linprog's optimum too
                    assert np.all(f[at_max[k]] >= upper[at_max[k]] - 1e-6), (upper, k, f, at_max[k])


def test_rank_deficient_tug_sets_equal_linprog() -> None:
    """Tugs whose columns span a plane or a line (no yaw authority, all parallel) or nothing."""
    rng = np.random.default_rng(3)
    w = load_directions(np.radians(np.arange(0.0, 360.0, 15.0)), np.array([0.2, 0.05]))
    w = np.vstack([w, [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]])
    planar = np.array([[1.0, -1.0, 0.5, 0.0], [0.0, 0.5, -1.0, 1.0], [0.0, 0.0, 0.0, 0.0]])
    line = np.outer([1.0, 0.0, 0.2], [1.0, 2.0, -1.0])
    for B in (planar, line, np.zeros((3, 2))):
        upper = rng.uniform(0.2, 1.0, B.shape[1])
        F, _ = max_load(B, upper, w)
        for k in range(w.shape[0]):
            assert F[k] == pytest.approx(lp_capability(B, upper, w[k])[0], abs=1e-7), (B.tolist(), k)


def test_load_model_is_a_force_coming_from_the_direction_acting_at_the_load_point() -> None:
    xp, yp = 0.3, -0.1
    w = load_directions(np.radians([0.0, 90.0, 180.0, 270.0, 30.0]), np.array([xp, yp]))
    assert np.allclose(w[0, :2], [-1.0, 0.0]) and np.allclose(w[1, :2], [0.0, -1.0])  # from ahead / starboard
    assert np.allclose(w[2, :2], [1.0, 0.0]) and np.allclose(w[3, :2], [0.0, 1.0])
    for row in w:  # N = z-component of r x F (FRD, z down): x F_y - y F_x
        assert row[2] == pytest.approx(float(np.cross([xp, yp, 0.0], [row[0], row[1], 0.0])[2]))
        assert math.hypot(row[0], row[1]) == pytest.approx(1.0)


def test_four_pushing_tugs_hold_every_direction_and_no_single_loss_does() -> None:
    """Four is the fewest vectors that positively span R^3: intact every direction has capability,
    after any loss the three left span a pointed cone, which meets the plane of load wrenches
    in a sector under 180 deg, so more than half the directions have none."""
    for t in [core_build.tugs(bundled.load('paper')), *random_tug_sets(6, 4, seed=5)]:
        cap = capability(t, np.array([0.2, 0.0]))
        assert np.all(cap.intact > 1e-6)
        for k, F in cap.single_loss.items():
            others = [i for i in range(t.n) if i != k - 1]
            assert not positively_spans(t.B[:, others])
            positive = F > 1e-9
            assert positive.sum() <= 36, (k, positive.sum())  # an open arc < 180 deg holds at most 36 of 72
            # one arc: at most two changes between zero and positive around the circle
            assert np.count_nonzero(positive != np.roll(positive, 1)) <= 2
        assert np.array_equal(cap.worst_single_loss, np.min(np.vstack(list(cap.single_loss.values())), axis=0))


def test_a_fifth_tug_lets_a_loss_keep_every_direction() -> None:
    """The contrast: with a fifth tug, a loss that leaves a positively spanning set (here losing the
    fifth, and any other such) keeps capability in every direction."""
    t = TugConfig(contact_x=np.array([-0.7, -0.7, 0.7, 0.7, 0.0]), contact_y=np.array([-0.2, 0.2, -0.2, 0.2, 0.2]),
                  push_angle=np.radians([45.0, -45.0, 135.0, -135.0, -90.0]), f_max=np.full(5, 0.5))
    cap = capability(t, np.array([0.2, 0.0]))
    survivors = [k for k in cap.single_loss if positively_spans(np.delete(t.B, k - 1, axis=1))]
    assert 5 in survivors
    for k in survivors:
        assert np.all(cap.single_loss[k] > 1e-6), k


def test_bad_input_names_the_culprit() -> None:
    t = core_build.tugs(bundled.load('paper'))
    with pytest.raises(ValueError, match=r'capability\.load_point_m'):
        capability(t, np.array([0.2, 0.0, 1.0]))
    with pytest.raises(ValueError, match='step'):
        capability(t, np.array([0.2, 0.0]), step_deg=7.0)
    with pytest.raises(ValueError, match='upper bounds'):
        max_load(t.B, np.array([0.5, -0.1, 0.5, 0.5]), np.array([[1.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match=r'capability\.load_point_m'):
        bundled.load('paper').with_values(capability__load_point_m=[0.2])


@pytest.mark.slow
def test_capability_command_on_every_bundled_scenario(tmp_path: Path) -> None:
    from tugdp_analysis import capability as tool
    tugdp = (ROOT / 'scripts' / 'tugdp').read_text()
    assert "'capability': 'tugdp_analysis.capability'" in tugdp
    assert "'capability-doc': 'tugdp_dev.capability_doc'" in tugdp
    for name in BUNDLED:
        out = tmp_path / name
        assert tool.main(['--scenario', name, '--out', str(out)]) == 0
        data = json.loads((out / 'capability.json').read_text())
        sc = bundled.load(name)
        t = core_build.tugs(sc)
        assert data['directions_deg'] == [5.0 * k for k in range(72)]
        assert set(data['single_loss_n']) == {str(k) for k in range(1, t.n + 1)}
        assert data['load_model']['point_m'] == sc['capability.load_point_m'] and 'FROM' in data['direction_convention']
        losses = np.array([data['single_loss_n'][str(k)] for k in range(1, t.n + 1)])
        assert np.allclose(data['worst_single_loss_n'], losses.min(axis=0))
        w = load_directions(np.radians(data['directions_deg']), np.array(sc['capability.load_point_m']))
        for k in (0, 9, 18, 40):
            assert data['intact_n'][k] == pytest.approx(lp_capability(t.B, t.f_max, w[k])[0], abs=1e-7)
        assert (out / 'capability.png').stat().st_size > 20_000
        assert (out / 'report.txt').read_text().startswith(f'capability of {sc.name} (72 directions')


@pytest.mark.slow
def test_the_installed_tool_writes_only_under_its_out_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Installed, the tool has no repository: it never looks for docs/ next to its own file, and
    its outputs go to --out (default runs/capability under the current directory). --validate
    adds its JSON and the plot's points (the validation itself replaced by the committed data)."""
    from tugdp_analysis import capability as tool
    from tugdp_analysis import capability_lp, capability_validation, fleet_search
    for module in (tool, capability_lp, capability_validation, fleet_search):
        assert '__file__' not in inspect.getsource(module), module.__name__
    monkeypatch.chdir(tmp_path)
    assert tool.main([]) == 0
    assert sorted(p.name for p in (tmp_path / 'runs' / 'capability').iterdir()) == [
        'capability.json', 'capability.png', 'report.txt']
    committed = json.loads((ROOT / 'docs' / 'data' / 'capability_validation.json').read_text())
    given: dict[str, Any] = {}

    def validate(sc: Any, lp: Any, jobs: int, store: Path, address: str | None = None,
                 fresh: bool = False) -> dict[str, Any]:
        given.update(jobs=jobs, store=store, address=address, fresh=fresh)
        return committed
    monkeypatch.setattr(capability_validation, 'validate', validate)
    assert tool.main(['--validate', '--out', 'v', '--jobs', '1', '--fresh']) == 0
    assert given == {'jobs': 1, 'store': Path('v') / sweep.STORE_NAME, 'address': None, 'fresh': True}
    assert json.loads((tmp_path / 'v' / 'capability_validation.json').read_text()) == committed
    lp = json.loads((tmp_path / 'v' / 'capability.json').read_text())
    assert lp['scenario'] == 'paper-feasible' and lp == capability_lp.lp_result(bundled.load('paper-feasible'))
    assert '  45 deg: LP 0.500 N, held matched' in (tmp_path / 'v' / 'report.txt').read_text()
    assert (tmp_path / 'v' / 'capability.png').stat().st_size > 20_000


@pytest.mark.slow
def test_hold_scenario_puts_the_body_load_into_a_constant_ned_bias() -> None:
    from tugdp_analysis import capability_validation as tool
    from tugdp_sim import closed_loop
    sc = bundled.load('paper-feasible').with_values(ship__target_psi_deg=30.0)
    held = tool.hold_scenario(sc, 60.0, 0.3, math.inf, lost_tug=2)
    w = load_directions(np.radians([60.0]), np.array(sc['capability.load_point_m']))[0]
    b0 = np.array(held['bias.b0'])
    assert np.allclose(R(math.radians(30.0)).T @ b0, 0.3 * w)  # the plant applies R^T(psi) b (eq. 1)
    assert held['ship.start_xy_m'] == held['ship.target_xy_m'] and held['ship.start_psi_deg'] == 30.0
    assert held['faults.tug_lost'] == 2 and held['faults.tug_lost_s'] == 0.0 and held['observer.T_s'] == [math.inf] * 3
    s = closed_loop.simulate(held, duration_s=20.0).series
    assert np.all(s['b'] == b0)  # constant: T = inf, Psi = 0
    assert np.all(s['f'][:, 1] == 0.0)  # the lost tug never pushes


@pytest.mark.slow
def test_time_domain_holds_below_the_lp_and_not_above() -> None:
    """One direction live (45 deg, where one tug works alone at f_max): 0.95 of the LP is held,
    1.05 of it is not."""
    from tugdp_analysis.capability_lp import lp_result
    from tugdp_analysis.capability_validation import hold_run
    sc = bundled.load('paper-feasible')
    lp = lp_result(sc)
    c = lp['intact_n'][lp['directions_deg'].index(45.0)]
    assert hold_run(sc, 45.0, 0.95 * c, math.inf)['held']
    assert not hold_run(sc, 45.0, 1.05 * c, math.inf)['held']


def short_protocol(monkeypatch: pytest.MonkeyPatch, degrees: tuple[int, ...]) -> None:
    """The validation's protocol with 60 s runs and a coarse bisection, in `degrees` only (the
    protocol travels in each job, so the sweep's worker processes run it too)."""
    from tugdp_analysis import capability_validation as cv
    monkeypatch.setattr(cv, 'VALIDATION', {**cv.VALIDATION, 'duration_s': 60.0, 'settle_s': 40.0, 'resolution': 0.1})
    monkeypatch.setattr(cv, 'VALIDATE_DEG', degrees)


@pytest.mark.slow
def test_validation_on_the_sweep_layer_equals_bisect_alone_and_resumes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """A reduced validation (45 deg, both observer variants, tug 2 lost; 60 s runs) on two
    worker processes: every job's result is bisect's on the same job in this process, the
    document assembled from them is the one validate returns, and a second call with the same
    store runs nothing and returns the same."""
    from tugdp_analysis import capability_validation as cv
    from tugdp_analysis.capability_lp import lp_result
    short_protocol(monkeypatch, (45,))
    sc = bundled.load('paper-feasible')
    full = lp_result(sc)
    lp = {**full, 'single_loss_n': {'2': full['single_loss_n']['2']}}
    store = tmp_path / sweep.STORE_NAME
    v = cv.validate(sc, lp, 2, store)
    assert f'capability validation: 5 jobs run, 0 from {store} (local (2 worker processes' in capsys.readouterr().err
    work, losses = cv.plan(sc, lp)
    assert [key for key, _, _ in work] == ['intact-45-matched', 'intact-45-configured', 'loss-2-matched',
                                           'loss-2-zero_load', 'loss-2-zero_direction']
    alone = {key: sweep.to_json(cv.bisect(job)) for key, _, job in work}
    assert v['directions'][0]['matched'] == alone['intact-45-matched']  # floats bit for bit
    assert v['single_loss'][0]['zero_load'] == alone['loss-2-zero_load']['runs'][0]
    assert v == cv.assemble(sc, lp, work, losses, alone, v['wall_s'], 2)
    assert v['protocol']['duration_s'] == 60.0 and v['runs'] == sum(len(r['runs']) for r in alone.values())
    again = cv.validate(sc, lp, 2, store)
    assert f'capability validation: 0 jobs run, 5 from {store} (nothing to run)' in capsys.readouterr().err
    assert {**again, 'wall_s': None} == {**v, 'wall_s': None}


@pytest.mark.slow
def test_a_validation_job_failing_twice_fails_the_command_naming_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """`capability --validate` whose 45 deg jobs raise (an LP value of NaN): exit 1, the message
    names both jobs and their direction, no capability_validation.json; the jobs that finished
    (the lost tugs') are in the store for the next start."""
    from tugdp_analysis import capability as tool
    from tugdp_analysis import capability_lp
    short_protocol(monkeypatch, (45,))

    def nan_at_45(sc: Any) -> dict[str, Any]:
        lp = capability_lp.lp_result(sc)
        lp['intact_n'][lp['directions_deg'].index(45.0)] = math.nan
        return lp
    monkeypatch.setattr(tool, 'lp_result', nan_at_45)
    assert tool.main(['--validate', '--out', str(tmp_path), '--jobs', '2']) == 1
    err = capsys.readouterr().err
    assert 'intact-45-matched (direction 45 deg, matched observer): ValueError: capability: load must be' in err
    assert 'intact-45-configured (direction 45 deg, configured observer)' in err
    assert not (tmp_path / 'capability_validation.json').exists()
    with sqlite3.connect(tmp_path / sweep.STORE_NAME) as db:
        done = {k for (k,) in db.execute('SELECT key FROM results')}
        failed = {k for (k,) in db.execute('SELECT key FROM failures')}
    assert failed == {'intact-45-matched', 'intact-45-configured'}
    assert {'loss-1-matched', 'loss-2-zero_load'} <= done and not done & failed


def test_doc_is_rendered_from_its_data_and_meets_the_target() -> None:
    from tugdp_dev import capability_doc as tool
    lp = json.loads(tool.LP_DATA.read_text())
    v = json.loads(tool.VALIDATION_DATA.read_text())
    assert tool.DOC.read_text() == tool.render(lp, v)  # render also checks the LP against the scenario now
    assert tool.FIGURE.stat().st_size > 20_000 and 'figures/capability.png' in tool.DOC.read_text()
    assert len(v['directions']) >= 8
    for r in v['directions']:
        held = r['matched']['held_n']
        assert held is not None and abs(held / r['lp_n'] - 1.0) <= 0.10, r['direction_deg']
        assert r['lp_n'] == lp['intact_n'][lp['directions_deg'].index(r['direction_deg'])]
    for r in v['single_loss']:  # after a loss: held near the LP mid-arc, nothing held with no load at all
        assert abs(r['matched']['held_n'] / r['lp_n'] - 1.0) <= 0.10, r['tug']
        assert not r['zero_direction']['held'] and r['zero_direction_lp_n'] == 0.0
    # data from another CPU may differ from a fresh LP in the last bit; stale data differs by more
    lp['intact_n'][0] = math.nextafter(lp['intact_n'][0], math.inf)
    assert tool.render(lp, v) == tool.DOC.read_text()
    lp['intact_n'][0] *= 1.0 + 1e-6
    with pytest.raises(ValueError, match=r'intact_n differs .* rerun scripts/tugdp capability-doc --validate'):
        tool.render(lp, v)
