"""The multi-objective tuning (tugdp_dev.tune) on the sweep layer: each trial's constraints as
Optuna stores them equal to metric - bound of the same run done alone, the front the feasible
non-dominated trials (and Optuna's own best trials), and a study interrupted mid-batch on two
workers resumed to the same trials as one never interrupted on one, without redoing a finished run.

Short studies (6 trials of 400 s runs, station keeping judged from 200 s), so the heading bound
is the test's own: the runs have not berthed by 400 s."""
from __future__ import annotations

import dataclasses
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from tugdp_analysis import sweep
from tugdp_dev import tune

pytestmark = pytest.mark.slow

CONFIG = {'trials': 4, 'batch': 3, 'startup': 2, 'seed': 0}  # after the two seeded points: 6 in all
SEEDED = tune.grid_points()[13:15]  # two grid points, queued as the first trials
SHORT = {'run__duration_s': 400.0, 'analysis__station_keeping_from_s': 200.0}
# 400 s in, the heading is still about 2.8-2.95 deg off: a bound there splits the trials
BOUNDS = {'final_position': ('final_position_error_m', 6.0), 'final_heading': ('final_heading_error_deg', 2.87),
          'saturation': ('tug_saturation_fraction', 0.0)}


def study(where: Path, session: tuple[Any, str], fresh: bool = True, spec: tune.Spec = tune.GAINS) -> dict[str, Any]:
    where.mkdir(parents=True, exist_ok=True)
    return tune.search(f'sqlite:///{where / "study.sqlite"}', where / sweep.STORE_NAME, session, CONFIG,
                       fresh=fresh, extra=SHORT, seeded=SEEDED, spec=spec)


@pytest.fixture(scope='module')
def session() -> Any:
    with sweep.engine(workers=2) as s:
        yield s


def test_constraints_are_stored_per_trial_and_the_front_is_feasible_and_non_dominated(
        tmp_path: Path, session: Any) -> None:
    import optuna
    found = study(tmp_path, session, spec=dataclasses.replace(tune.GAINS, constraints=BOUNDS))
    trials = found['trials']
    assert len(trials) == len(SEEDED) + CONFIG['trials'] and found['failed'] == 0
    assert [t['params'] for t in trials[:len(SEEDED)]] == SEEDED  # the queued points come first
    feasible = [t for t in trials if t['feasible']]
    assert feasible and len(feasible) < len(trials), \
        f'the test bounds no longer split the trials: headings {[t["final_heading_error_deg"] for t in trials]}'
    stored = {t.number: t for t in optuna.load_study(study_name=tune.TUNED,
                                                     storage=f'sqlite:///{tmp_path / "study.sqlite"}').trials}
    for t in trials:
        expect = {name: t[key] - bound for name, (key, bound) in BOUNDS.items()}
        got = {k.split(':', 1)[1]: v for k, v in stored[t['number']].system_attrs.items()
               if k.startswith('constraints:')}
        assert got == expect, f'trial {t["number"]}'
        assert t['feasible'] == all(v <= 0.0 for v in expect.values())
        assert stored[t['number']].values == [t['station_keeping_rms_tracking_error_m'],
                                              max(t['thrust_rate_rms_n_per_s'])]
    # one trial's run done alone gives the same metrics
    first = trials[0]
    alone = tune.run_one(tune.TUNED, {**tune.changes_of(first['params']), **SHORT}, tune.TUNING_SEED, False)
    assert {k: first[k] for k in alone} == alone
    # the front: feasible, none dominated by a feasible trial, every feasible trial off it dominated
    on = set(found['front'])
    assert on and on <= {t['number'] for t in feasible}
    for t in feasible:
        beaten = any(tune.dominates(o['values'], t['values']) for o in feasible)
        assert beaten == (t['number'] not in on), f'trial {t["number"]}'
    rows = {t['number']: t for t in trials}
    quiet = [n for n in found['front'] if rows[n]['values'][1] <= tune.CHOICE_RATE]
    assert found['chosen'] == (min(quiet, key=lambda n: rows[n]['values'][0]) if quiet else None)


def test_an_interrupted_study_resumes_to_the_trials_of_one_never_interrupted_without_redoing_a_run(
        tmp_path: Path, session: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    with sweep.engine(workers=1) as one:  # never interrupted, on one worker instead of two
        whole = study(tmp_path / 'whole', one)
    real_run = sweep.run
    outcomes: list[sweep.Outcome] = []

    def cut(name: str, fn: Any, tasks: Any, *args: Any, **kw: Any) -> sweep.Outcome:
        if len(outcomes) == 1:  # the first sampled batch: one run finishes, then the study is interrupted
            real_run(name, fn, tasks[:1], *args, **kw)
            raise KeyboardInterrupt
        outcomes.append(real_run(name, fn, tasks, *args, **kw))
        return outcomes[-1]
    monkeypatch.setattr(tune.sweep, 'run', cut)
    with pytest.raises(KeyboardInterrupt):
        study(tmp_path / 'cut', session)

    def count(name: str, fn: Any, tasks: Any, *args: Any, **kw: Any) -> sweep.Outcome:
        outcomes.append(real_run(name, fn, tasks, *args, **kw))
        return outcomes[-1]
    monkeypatch.setattr(tune.sweep, 'run', count)
    resumed = study(tmp_path / 'cut', session, fresh=False)
    # the batch asked before the interruption is finished first: its run that had finished taken from the store
    assert (outcomes[1].resumed, outcomes[1].ran) == (1, CONFIG['batch'] - 1)
    assert len(outcomes) == 3 and (outcomes[2].resumed, outcomes[2].ran) == (0, 1)  # then the last trial
    key = ('number', 'params', 'values', 'constraints', 'feasible')
    assert [{k: t[k] for k in key} for t in resumed['trials']] == [{k: t[k] for k in key} for t in whole['trials']]
    assert (resumed['front'], resumed['chosen']) == (whole['front'], whole['chosen'])
    # started again, the finished study asks nothing and runs nothing
    again = study(tmp_path / 'cut', session, fresh=False)
    assert len(outcomes) == 3 and [t['values'] for t in again['trials']] == [t['values'] for t in whole['trials']]
    with sqlite3.connect(tmp_path / 'cut' / 'study.sqlite') as db:
        assert db.execute('SELECT COUNT(*) FROM trials').fetchone()[0] == len(SEEDED) + CONFIG['trials']


def test_a_storage_of_other_inputs_is_refused(tmp_path: Path) -> None:
    url = f'sqlite:///{tmp_path / "study.sqlite"}'
    tune.open_study(url, CONFIG, fresh=False, extra=SHORT)
    with pytest.raises(tune.TuneError, match=r'--storage .*study.sqlite: study .dp-tuned. was made with other inputs'):
        tune.open_study(url, {**CONFIG, 'trials': 7}, fresh=False, extra=SHORT)
    tune.open_study(url, {**CONFIG, 'trials': 7}, fresh=True, extra=SHORT)  # --fresh starts over
