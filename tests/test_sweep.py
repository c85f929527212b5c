"""The sweep layer (tugdp_analysis.sweep on Dask distributed) and the Monte Carlo on it: the
Wilson interval against its definition, results equal to the same runs done alone, a sweep
killed half-way resumed without redoing a finished task, a failing task retried once and
reported while the sweep goes on, a store of other inputs refused."""
from __future__ import annotations

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import waits
from conftest import ROOT

from tugdp_analysis import sweep
from tugdp_dev import montecarlo


def score_bounds(k: int, n: int, z: float) -> tuple[float, float]:
    """The Wilson interval from its definition, by bisection: the p0 in [0, 1] at which k/n is
    exactly z standard errors sqrt(p0 (1 - p0) / n) from p0, below and above k/n."""
    p = k / n

    def gap(p0: float) -> float:  # > 0 outside the interval
        return abs(p - p0) - z * math.sqrt(p0 * (1 - p0) / n)

    def root(lo: float, hi: float) -> float:  # gap(lo) and gap(hi) of opposite signs
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (gap(mid) > 0) == (gap(lo) > 0):
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)
    low = 0.0 if k == 0 else root(0.0, p)
    high = 1.0 if k == n else root(p, 1.0)
    return low, high


@pytest.mark.parametrize(('k', 'n'), [(0, 10), (10, 10), (1, 20), (15, 20), (19, 20), (970, 1000), (500, 1000),
                                      (1, 1), (3, 7)])
def test_wilson_interval_is_the_score_interval(k: int, n: int) -> None:
    lo, hi = montecarlo.wilson(k, n)
    ref = score_bounds(k, n, montecarlo.Z95)
    assert lo == pytest.approx(ref[0], abs=1e-12) and hi == pytest.approx(ref[1], abs=1e-12)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_wilson_interval_at_the_ends() -> None:
    # k = 0: the upper bound is z^2 / (n + z^2) (0.2775 for n = 10); k = n: the lower one n / (n + z^2)
    z2 = montecarlo.Z95 ** 2
    assert montecarlo.wilson(0, 10) == (pytest.approx(0.0, abs=1e-15), pytest.approx(z2 / (10 + z2), abs=1e-15))
    assert montecarlo.wilson(10, 10) == (pytest.approx(10 / (10 + z2), abs=1e-15), pytest.approx(1.0, abs=1e-15))
    assert montecarlo.wilson(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)
    with pytest.raises(ValueError, match='k = 3 successes of n = 2'):
        montecarlo.wilson(3, 2)


def short(tmp_path: Path, seconds: float) -> Path:
    """paper, shortened to `seconds` of sim time, as a scenario file."""
    from tugdp_core import scenario
    from tugdp_sim import bundled
    f = tmp_path / f'paper-{seconds:g}s.yaml'
    f.write_text(scenario.dump(bundled.load('paper').with_values(run__duration_s=seconds)))
    return f


@pytest.mark.slow  # a few seconds: real worker processes
def test_sweep_results_equal_the_runs_done_alone(tmp_path: Path) -> None:
    """Four seeds on a local cluster of two worker processes: each result is bit for bit the
    metrics of the same run done alone, in this process."""
    from tugdp_core import scenario
    from tugdp_sim import bundled
    f = short(tmp_path, 60.0)
    sc = bundled.load(str(f))
    text = scenario.dump(sc)
    tasks = [sweep.Task(str(s), (text, sc.name, s), f'seed {s}') for s in (1, 2, 3, 4)]
    out = sweep.run('mc', montecarlo.one, tasks, tmp_path / 'store.sqlite', sweep.fingerprint(text), workers=2,
                    progress=False)
    assert out.ran == 4 and not out.failed and out.engine.startswith('local (2 worker processes')
    from tugdp_sim import closed_loop, metrics
    for s in (1, 2, 3, 4):  # alone: the scenario loaded from its file, every signal recorded
        alone = bundled.load(str(f))
        m = metrics.compute(closed_loop.simulate(alone, seed=s).series, alone)
        assert out.results[str(s)] == sweep.to_json({'seed': s, **m}), s
    assert out.results['1'] != out.results['2']  # the seed reaches the run


@pytest.mark.slow  # a few seconds: real worker processes
def test_a_killed_sweep_resumes_without_redoing_a_finished_task(tmp_path: Path) -> None:
    """The Monte Carlo command, killed with SIGKILL (itself, its scheduler and workers: its
    process group) once some seeds are in the store, then started again: the second start
    runs exactly the seeds the store lacks, and every seed is computed once."""
    f = short(tmp_path, 250.0)  # past run.transient_s (200 s): every criterion is judged
    out = tmp_path / 'mc'
    store = out / sweep.STORE_NAME
    cmd = [sys.executable, '-m', 'tugdp_dev.montecarlo', '--scenario', str(f), '--seeds', '12', '--workers', '2',
           '--out', str(out)]

    def finished() -> int:
        if not store.is_file():
            return 0
        with sqlite3.connect(store) as db:
            try:
                return int(db.execute('SELECT COUNT(*) FROM results').fetchone()[0])
            except sqlite3.OperationalError:  # the tables are being made
                return 0
    shm = Path('/dev/shm')
    named = set(shm.glob('sem.mp-*'))
    first = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
    try:
        waits.until(lambda: finished() >= 3, 'three seeds in the store', timeout_s=120, proc=first)
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
        # the workers' named semaphores: their resource tracker, which unlinks them, died with
        # the group (as in a power cut, which empties /dev/shm too); left here they pile up
        for leaked in set(shm.glob('sem.mp-*')) - named:
            leaked.unlink(missing_ok=True)
    kept = finished()
    assert 3 <= kept < 12
    second = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert second.returncode == 0, second.stderr[-2000:]
    with sqlite3.connect(store) as db:
        runs = db.execute('SELECT run_id, tasks, resumed FROM runs ORDER BY started').fetchall()
        by_run = dict(db.execute('SELECT run_id, COUNT(*) FROM results GROUP BY run_id').fetchall())
        keys = [k for (k,) in db.execute('SELECT key FROM results')]
    assert len(runs) == 2
    (first_id, first_tasks, first_resumed), (second_id, second_tasks, second_resumed) = runs
    assert (first_tasks, first_resumed) == (12, 0)
    assert (second_tasks, second_resumed) == (12 - kept, kept)  # it ran only what the store lacked
    assert by_run == {first_id: kept, second_id: 12 - kept}
    assert sorted(keys, key=int) == [str(s) for s in range(1, 13)]
    mc = json.loads((out / 'montecarlo.json').read_text())
    assert [r['seed'] for r in mc['runs']] == list(range(1, 13))
    assert mc['sweep']['ran'] == 12 - kept and mc['sweep']['resumed'] == kept
    assert f'{12 - kept} seeds run, {kept} from {store}' in second.stderr


def flaky(marks: str, key: str) -> dict[str, str]:
    """A task for the retry test: 'ok' succeeds, 'once' fails on its first attempt only,
    'never' always fails; each attempt leaves a line in the file `marks`."""
    with open(marks, 'a') as fh:
        fh.write(key + '\n')
    attempts = Path(marks).read_text().split().count(key)
    if key == 'never' or (key == 'once' and attempts == 1):
        raise RuntimeError(f'task {key} fails (attempt {attempts})')
    return {'key': key, 'attempts': attempts}


@pytest.mark.slow  # a few seconds: real worker processes
def test_a_failing_task_is_retried_once_then_reported_and_the_sweep_goes_on(tmp_path: Path) -> None:
    marks = tmp_path / 'attempts.txt'
    tasks = [sweep.Task(k, (str(marks), k), f'task {k}') for k in ('once', 'never', 'ok')]
    out = sweep.run('retry', flaky, tasks, tmp_path / 'store.sqlite', 'f', workers=1, progress=False)
    attempts = marks.read_text().split()
    assert attempts.count('once') == 2 and attempts.count('never') == 2 and attempts.count('ok') == 1
    assert out.results == {'once': {'key': 'once', 'attempts': 2}, 'ok': {'key': 'ok', 'attempts': 1}}
    assert list(out.failed) == ['never'] and 'RuntimeError: task never fails (attempt 2)' in out.failed['never']
    with sqlite3.connect(tmp_path / 'store.sqlite') as db:
        assert db.execute('SELECT key, label FROM failures').fetchall() == [('never', 'task never')]
    # started again, only the failed task runs (and fails twice more)
    again = sweep.run('retry', flaky, tasks, tmp_path / 'store.sqlite', 'f', workers=1, progress=False)
    assert again.resumed == 2 and list(again.failed) == ['never']
    assert marks.read_text().split().count('never') == 4 and marks.read_text().split().count('ok') == 1


def dying(marks: str, key: str) -> dict[str, str]:
    """A task for the worker-death test: 'dies' ends its worker process (as a segfault or the
    OOM killer would) on its first attempt only, 'always' on every attempt."""
    with open(marks, 'a') as fh:
        fh.write(key + '\n')
    attempts = Path(marks).read_text().split().count(key)
    if key == 'always' or (key == 'dies' and attempts == 1):
        os._exit(1)
    return {'key': key, 'attempts': attempts}


@pytest.mark.slow  # a few seconds: worker processes killed and started again
def test_a_task_whose_worker_dies_is_retried_once_and_no_other_task_is_blamed(tmp_path: Path) -> None:
    marks = tmp_path / 'attempts.txt'
    tasks = [sweep.Task(k, (str(marks), k), f'task {k}') for k in ('dies', 'always', 'a', 'b', 'c')]
    out = sweep.run('deaths', dying, tasks, tmp_path / 'store.sqlite', 'f', workers=1, progress=False)
    attempts = marks.read_text().split()
    assert attempts.count('dies') == 2 and attempts.count('always') == 2, (attempts, out.failed)
    assert out.results == {'dies': {'key': 'dies', 'attempts': 2}, 'a': {'key': 'a', 'attempts': 1},
                           'b': {'key': 'b', 'attempts': 1}, 'c': {'key': 'c', 'attempts': 1}}
    assert list(out.failed) == ['always'] and out.failed['always'].startswith('KilledWorker'), out.failed


def test_a_store_of_other_inputs_is_refused(tmp_path: Path) -> None:
    path = tmp_path / 'store.sqlite'
    sweep.Store(path, 'mc paper', 'aaaa').close()
    with pytest.raises(sweep.SweepError, match=f'results store {path}: it holds sweep .mc paper. of other inputs'):
        sweep.Store(path, 'mc paper', 'bbbb')
    sweep.Store(path, 'mc paper', 'bbbb', fresh=True).close()  # --fresh starts over


def test_a_store_of_another_version_of_the_code_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The store's fingerprint holds a digest of the code (the project's packages and the task's
    own file): results of another version of the loop are never served as this one's."""
    import importlib
    task = tmp_path / 'task_v.py'
    task.write_text('def f(x):\n    return x\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    fn = importlib.import_module('task_v').f
    before = sweep.code_version(fn)
    assert sweep.code_version(flaky) not in (before, '')
    task.write_text('def f(x):\n    return 2 * x\n')
    assert sweep.code_version(fn) != before
    path = tmp_path / 'store.sqlite'
    sweep.Store(path, 'mc', sweep.with_code('inputs', flaky)).close()
    monkeypatch.setattr(sweep, 'code_version', lambda _fn: 'another')
    with pytest.raises(sweep.SweepError, match='another version of the code'):
        sweep.run('mc', flaky, [sweep.Task('a', ('x', 'ok'))], path, 'inputs', workers=1, progress=False)


def test_the_montecarlo_report_has_rates_intervals_and_reruns() -> None:
    rows = [{'seed': s, 'final_position_error_m': 0.001 * s, 'final_heading_error_deg': 0.01,
             'max_tracking_error_m': 1.0, 'min_tug_thrust_n': 0.0, 'max_tug_thrust_n': 0.4,
             'observer_rms_position_error_m': 0.001, 'measurement_rms_position_error_m': 0.1,
             'observer_rms_heading_error_deg': 0.05} for s in range(1, 31)]  # seeds 21..30 end > 0.02 m away
    mc = montecarlo.summarise('paper', rows, [{'seed': 31, 'error': 'RuntimeError: x'}])
    position = mc['criteria'][0]
    assert mc['seeds'] == 31  # the failed seed 31 counts as one that meets no criterion
    assert position['met'] == 20 and position['seeds'] == 31
    assert position['wilson95'] == list(montecarlo.wilson(20, 31))
    assert mc['criteria'][-1]['criterion'] == montecarlo.ALL and mc['criteria'][-1]['met'] == 20
    assert [w['seed'] for w in mc['worst']] == [30, 29, 28, 27, 26]
    assert mc['worst'][0]['rerun'] == 'scripts/tugdp run --scenario paper --seed 30 --out runs/paper-seed-30'
    md = montecarlo.report(mc)
    assert 'Success over 31 seeds' in md and '| final position error <= 0.02 m | 20 of 31 | 64.5 % |' in md
    assert '`scripts/tugdp run --scenario paper --seed 30 --out runs/paper-seed-30`' in md
    assert 'Tasks that failed twice (counted above as seeds that meet no criterion): seed 31: RuntimeError: x' in md


def test_a_run_recording_what_the_metrics_read_has_the_same_metrics(tmp_path: Path) -> None:
    """A sweep's task records metrics.READS only (no consequence analysis, no scene inputs):
    the same signals, bit for bit, and the same metrics as the full run."""
    from tugdp_sim import bundled, closed_loop, metrics
    sc = bundled.load(str(short(tmp_path, 60.0)))
    full = closed_loop.simulate(sc, seed=5)
    part = closed_loop.simulate(sc, seed=5, record=metrics.READS)
    assert set(part.series) == {'t', *metrics.READS}
    for name, values in part.series.items():
        assert np.array_equal(values, full.series[name]), name
    assert metrics.compute(part.series, sc) == metrics.compute(full.series, sc)
    with pytest.raises(ValueError, match=r"no signal \['speed'\]"):
        closed_loop.simulate(sc, record=('eta', 'speed'))


@pytest.mark.slow  # a few seconds: real worker processes
def test_sigterm_stops_a_sweep_keeping_what_finished_and_leaving_no_process(tmp_path: Path) -> None:
    """SIGTERM (a scheduler or a user stopping the job): exit 130 with one line, the finished
    seeds kept in the store, and no worker process of the local cluster left behind. While it
    ran, every port of the local cluster listened on loopback only."""
    import psutil
    f = short(tmp_path, 250.0)
    out = tmp_path / 'mc'
    store = out / sweep.STORE_NAME
    proc = subprocess.Popen([sys.executable, '-m', 'tugdp_dev.montecarlo', '--scenario', str(f), '--seeds', '40',
                             '--workers', '2', '--out', str(out)], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)

    def finished() -> int:
        try:
            with sqlite3.connect(store) as db:
                return int(db.execute('SELECT COUNT(*) FROM results').fetchone()[0])
        except sqlite3.Error:
            return 0
    waits.until(lambda: store.is_file() and finished() >= 2, 'two seeds in the store', timeout_s=120, proc=proc)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2  # the local cluster's worker processes
    listening = [c.laddr.ip for p in (psutil.Process(proc.pid), *children)
                 for c in p.net_connections(kind='inet') if c.status == psutil.CONN_LISTEN]
    assert listening and set(listening) == {'127.0.0.1'}  # scheduler, workers, nannies: loopback only
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert 'interrupted; the finished seeds are in' in err and 'the same command resumes' in err
    assert finished() >= 2
    _, alive = psutil.wait_procs(children, timeout=20)
    assert not alive, [p.cmdline() for p in alive]
