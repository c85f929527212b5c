"""sweep: many independent in-process runs, on every core or on a cluster, resumable.

The one layer under the project's many-run jobs (Monte Carlo, the gain study, the capability
validation, the fleet search). A task is a module-level function and its arguments (the
in-process loop and what it is judged by); its result, a JSON value, is identical to the same
call made alone: nothing of the sweep reaches it.

Engine: Dask distributed. With no address a LocalCluster of one single-threaded worker
process per core, every port on 127.0.0.1, started and stopped by the sweep; with
`address` (tcp://HOST:8786) the scheduler of a running cluster (`dask scheduler`, then
`dask worker tcp://HOST:8786` on each machine, in this project's environment). Dask rather
than Ray: pure Python, a few MB, a scheduler and workers that are plain processes on one TCP
port each (so a worker in a network namespace of its own joins by address), and a per-task
overhead far below our tasks' seconds; Ray's object store, raylet and GCS would cost more
start-up and memory than a 2-core laptop's sweep gains.

Store: every finished task is written, as it finishes, to a SQLite file (a transaction per
task), keyed by the sweep's name and the task's key. A sweep started again with the same
store skips what is there, so a sweep killed half-way redoes no finished task; a store that
holds a sweep of the same name made with other inputs (its fingerprint: the scenario values
and options that decide the results, and a digest of the code, code_version) is refused,
naming the file: no result of another version of the loop is served as this one's. A failing task is retried
once, then reported with its label and error in the store's failures, and the sweep goes on;
a later start tries it again. A task that raises is retried by Dask's `retries`; one whose
worker process dies (a segfault, the OOM killer) by the scheduler's `allowed-failures`, set
to the same one retry (SCHEDULER_CONFIG). The sweep hands the engine no more tasks than it
has worker threads, the next as one finishes, so the only task on a dying worker is the one
that ran there: none queued behind it is blamed.

Progress: one line on stderr with the tasks done, the rate and the time left.
"""
from __future__ import annotations

import json
import logging
import math
import os
import signal
import sqlite3
import sys
import threading
import time
import traceback
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

STORE_NAME = 'sweep.sqlite'  # the default store, beside a sweep's outputs
RETRIES = 1  # a failing task is run once more before it is reported
# A local cluster's workers without what costs a task holding the GIL: the statistical
# profiler's samples every 10 ms (nothing reads them: no dashboard), the event loop's tick every
# 20 ms and the memory monitor's every 100 ms, each a GIL hand-over from the task's thread
# (measured by `scripts/tugdp bench --sweep-only`: 5-10 % of a 1500 s paper task). A cluster's workers
# take the same as DASK_* environment variables.
WORKER_CONFIG: dict[str, Any] = {'distributed.worker.profile.enabled': False, 'distributed.admin.tick.interval': '1s',
                                 'distributed.worker.memory.monitor-interval': '1s'}
# The scheduler's: a task whose worker dies is retried once, as one that raises is (Dask's
# default, 3, ran it on four workers; every task then on that worker counts as a suspect).
SCHEDULER_CONFIG: dict[str, Any] = {'distributed.scheduler.allowed-failures': RETRIES}
ENGINE_CONFIG = WORKER_CONFIG | SCHEDULER_CONFIG  # a local cluster's, or DASK_* variables of a cluster's processes

SCHEMA = """
CREATE TABLE IF NOT EXISTS sweeps (name TEXT PRIMARY KEY, fingerprint TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS results (name TEXT NOT NULL, key TEXT NOT NULL, result TEXT NOT NULL,
    wall_s REAL NOT NULL, run_id TEXT NOT NULL, PRIMARY KEY (name, key));
CREATE TABLE IF NOT EXISTS failures (name TEXT NOT NULL, key TEXT NOT NULL, label TEXT NOT NULL,
    error TEXT NOT NULL, run_id TEXT NOT NULL, PRIMARY KEY (name, key));
CREATE TABLE IF NOT EXISTS runs (run_id TEXT PRIMARY KEY, name TEXT NOT NULL, started REAL NOT NULL,
    engine TEXT NOT NULL, tasks INTEGER NOT NULL, resumed INTEGER NOT NULL);
"""


class SweepError(Exception):
    """A sweep that cannot start or go on (its store, its engine); the message names the culprit."""


@dataclass(frozen=True)
class Task:
    key: str  # unique within its sweep: the store's key
    args: tuple[Any, ...]  # the task function's arguments (picklable)
    label: str = ''  # how a failure names it (e.g. 'seed 17'); default the key

    @property
    def name(self) -> str:
        return self.label or self.key


@dataclass
class Outcome:
    results: dict[str, Any]  # key -> result of every finished task (this start's and the store's)
    failed: dict[str, str]  # key -> the error of a task that failed twice in this start
    ran: int  # tasks computed in this start
    resumed: int  # tasks taken from the store
    wall_s: float  # this start's wall time (s)
    engine: str  # 'local: N workers' or the cluster's address
    task_wall_s: dict[str, float] = field(default_factory=dict)  # key -> the task's own wall time (s)


def to_json(value: Any) -> Any:
    """A result as plain JSON types; NumPy scalars and arrays become floats, ints, bools, lists
    (exactly: a float64 is a Python float). Anything else is an error naming its type."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    tolist = getattr(value, 'tolist', None)  # a NumPy scalar or array
    if callable(tolist):
        return to_json(tolist())
    raise TypeError(f'a sweep result must be JSON data, got {type(value).__name__}')


class Store:
    """The results of one sweep in a SQLite file, written task by task."""

    def __init__(self, path: Path, name: str, fingerprint: str, fresh: bool = False) -> None:
        self.path, self.name = path, name
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self.db = sqlite3.connect(path, timeout=30.0)
            self.db.execute('PRAGMA journal_mode=WAL')
            self.db.executescript(SCHEMA)
        except (OSError, sqlite3.Error) as exc:
            raise SweepError(f'results store {path}: {exc}') from None
        row = self.db.execute('SELECT fingerprint FROM sweeps WHERE name = ?', (name,)).fetchone()
        if row is not None and fresh:
            self.clear()
            row = None
        if row is None:
            with self.db:
                self.db.execute('INSERT INTO sweeps VALUES (?, ?, ?)', (name, fingerprint, time.time()))
        elif row[0] != fingerprint:
            raise SweepError(f'results store {path}: it holds sweep {name!r} of other inputs (another scenario, '
                             'seed set or options, or another version of the code); give another output folder, '
                             'or start over with --fresh')

    def clear(self) -> None:
        with self.db:
            for table in ('sweeps', 'results', 'failures', 'runs'):
                self.db.execute(f'DELETE FROM {table} WHERE name = ?', (self.name,))

    def done(self) -> dict[str, Any]:
        """key -> result of every finished task."""
        rows = self.db.execute('SELECT key, result FROM results WHERE name = ?', (self.name,))
        return {key: json.loads(text) for key, text in rows}

    def wall(self) -> dict[str, float]:
        return dict(self.db.execute('SELECT key, wall_s FROM results WHERE name = ?', (self.name,)).fetchall())

    def start(self, run_id: str, engine: str, tasks: int, resumed: int) -> None:
        with self.db:
            self.db.execute('INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?)',
                            (run_id, self.name, time.time(), engine, tasks, resumed))

    def put(self, key: str, result: Any, wall_s: float, run_id: str) -> None:
        text = json.dumps(to_json(result))
        with self.db:
            self.db.execute('INSERT OR REPLACE INTO results VALUES (?, ?, ?, ?, ?)',
                            (self.name, key, text, wall_s, run_id))
            self.db.execute('DELETE FROM failures WHERE name = ? AND key = ?', (self.name, key))

    def fail(self, key: str, label: str, error: str, run_id: str) -> None:
        with self.db:
            self.db.execute('INSERT OR REPLACE INTO failures VALUES (?, ?, ?, ?, ?)',
                            (self.name, key, label, error, run_id))

    def close(self) -> None:
        self.db.close()


class Progress:
    """One line on stderr: done / total, the rate of this start and the time left."""

    def __init__(self, name: str, total: int, resumed: int, enabled: bool = True) -> None:
        self.name, self.total, self.resumed = name, total, resumed
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.t0 = time.monotonic()
        self.shown_at = -math.inf
        self.ran = self.failed = 0

    def line(self) -> str:
        done = self.resumed + self.ran + self.failed
        width = 30
        bar = '#' * (width * done // max(self.total, 1))
        elapsed = time.monotonic() - self.t0
        rate = (self.ran + self.failed) / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else math.inf
        eta = f'{duration(left)} left' if math.isfinite(left) else 'time left unknown'
        text = (f'{self.name}: [{bar:<{width}}] {done}/{self.total}'
                + (f' ({self.resumed} from the store)' if self.resumed else '') + f', {rate:.2f} tasks/s, {eta}')
        return text + (f', {self.failed} failed' if self.failed else '')

    def update(self, ok: bool) -> None:
        if ok:
            self.ran += 1
        else:
            self.failed += 1
        self.show()

    def show(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        last = self.resumed + self.ran + self.failed == self.total
        if self.tty:
            print('\r' + self.line(), end='\n' if last else '', file=sys.stderr, flush=True)
        elif force or last or now - self.shown_at >= 10.0:  # a log file: a line every 10 s
            self.shown_at = now
            print(self.line(), file=sys.stderr, flush=True)


def duration(s: float) -> str:
    if s < 60.0:
        return f'{s:.0f} s'
    if s < 3600.0:
        return f'{int(s // 60)} min {int(s % 60):02d} s'
    return f'{int(s // 3600)} h {int(s % 3600 // 60):02d} min'


def _timed(fn: Callable[..., Any], *args: Any) -> tuple[Any, float]:
    """The task on a worker: its result (as JSON data) and its own wall time (s)."""
    t0 = time.perf_counter()
    result = to_json(fn(*args))
    return result, time.perf_counter() - t0


@contextmanager
def engine(address: str | None = None, workers: int | None = None) -> Iterator[tuple[Any, str]]:
    """(a Dask client, what it is): the cluster at `address`, or a local one of `workers`
    single-threaded processes (default: one per core) on 127.0.0.1."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover (the lock file installs it)
        raise SweepError(f'the sweep engine needs dask.distributed ({exc}); run scripts/tugdp setup') from None
    if address:
        try:
            client = Client(address, timeout='20s')
        except (OSError, TimeoutError) as exc:
            raise SweepError(f'--address {address}: no Dask scheduler answers ({exc})') from None
        try:
            n = len(client.scheduler_info().get('workers', {}))
            have = client.run_on_scheduler(_scheduler_settings)
            want = _scheduler_settings_of(SCHEDULER_CONFIG)
            if have != want:
                print(f'sweep: warning: the scheduler at {address} has {have}, not {want}: a task whose worker '
                      'dies is not retried exactly once (start it with the DASK_* variables of docs/sweeps.md)',
                      file=sys.stderr, flush=True)
            yield client, f'cluster {address} ({n} workers)'
        finally:
            client.close()
        return
    import dask
    n = max(1, workers or os.cpu_count() or 1)
    # the scheduler's HTTP routes (health, metrics; no Bokeh dashboard is installed) on a free port;
    # each worker's nanny takes the config as it is made
    with dask.config.set(ENGINE_CONFIG):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host='127.0.0.1',
                               dashboard_address='127.0.0.1:0', silence_logs=logging.ERROR)
    client = Client(cluster)
    try:
        yield client, f'local ({n} worker process{"es" if n > 1 else ""})'
    finally:
        client.close()
        cluster.close()


def _scheduler_settings(dask_scheduler: Any) -> dict[str, float]:
    """What SCHEDULER_CONFIG sets, as a running scheduler has it (run on the scheduler)."""
    return {'allowed-failures': float(dask_scheduler.allowed_failures)}


def _scheduler_settings_of(config: dict[str, Any]) -> dict[str, float]:
    return {k.rsplit('.', 1)[1]: float(v) for k, v in config.items()}


@contextmanager
def _session(session: tuple[Any, str] | None, address: str | None,
             workers: int | None) -> Iterator[tuple[Any, str]]:
    """The engine given (left open), or one opened and closed here."""
    if session is not None:
        yield session
        return
    with engine(address, workers) as opened:
        yield opened


def error_text(exc: BaseException) -> str:
    """The exception and the innermost frame of the task that raised it."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f' (at {Path(frames[-1].filename).name}:{frames[-1].lineno})' if frames else ''
    return f'{type(exc).__name__}: {exc}{where}'


def run(name: str, fn: Callable[..., Any], tasks: Sequence[Task], store_path: Path, fingerprint: str,
        address: str | None = None, workers: int | None = None, fresh: bool = False,
        progress: bool = True, session: tuple[Any, str] | None = None) -> Outcome:
    """Run every task of `tasks` not in the store, `fn(*task.args)` each, on the engine;
    write each result as it comes. KeyboardInterrupt stops it (what finished is kept).
    session: an engine already open (what `engine()` yields), for a job of several sweeps
    (the tuning's batches); otherwise one is opened from address/workers for this sweep."""
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise SweepError(f'sweep {name}: two tasks share a key')
    store = Store(store_path, name, with_code(fingerprint, fn), fresh)
    t0 = time.monotonic()
    terminated = _interrupt_on_sigterm()
    try:
        stored = store.done()
        results = {k: stored[k] for k in keys if k in stored}
        todo = [t for t in tasks if t.key not in results]
        bar = Progress(name, len(tasks), len(results), progress)
        failed: dict[str, str] = {}
        what = 'nothing to run'
        run_id = uuid.uuid4().hex
        if todo:
            from dask.distributed import as_completed
            with _session(session, address, workers) as (client, what):
                store.start(run_id, what, len(todo), len(results))
                bar.show(force=True)
                waiting = list(reversed(todo))  # popped from the end: in order
                futures: dict[Any, Task] = {}
                flow = as_completed()

                def hand_out() -> None:  # no more in flight than the engine's threads now
                    threads = max(1, sum(client.nthreads().values()))
                    while waiting and len(futures) < threads:
                        t = waiting.pop()
                        fut = client.submit(_timed, fn, *t.args, key=f'{name}-{t.key}-{run_id}', retries=RETRIES,
                                            pure=False)
                        futures[fut] = t
                        flow.add(fut)
                hand_out()
                for fut in flow:
                    task = futures.pop(fut)
                    if fut.status == 'error':
                        exc = fut.exception()
                        failed[task.key] = error_text(exc) if exc is not None else 'unknown error'
                        store.fail(task.key, task.name, failed[task.key], run_id)
                        print(f'{name}: {task.name} failed twice: {failed[task.key]}', file=sys.stderr, flush=True)
                        bar.update(False)
                    else:
                        result, wall_s = fut.result()
                        store.put(task.key, result, wall_s, run_id)
                        results[task.key] = result
                        bar.update(True)
                    fut.release()
                    # only now the next task: handed out before the result was fetched, it could
                    # kill the worker still holding that result, and the finished task be blamed
                    hand_out()
        walls = store.wall()
        return Outcome(results={k: results[k] for k in keys if k in results}, failed=failed,
                       ran=len(todo) - len(failed), resumed=bar.resumed, wall_s=time.monotonic() - t0, engine=what,
                       task_wall_s={k: walls[k] for k in keys if k in walls})
    finally:
        store.close()
        if terminated is not None:
            signal.signal(signal.SIGTERM, terminated)


def complete(outcome: Outcome, what: str, tasks: Sequence[Task], store: Path) -> dict[str, Any]:
    """Every task's result (key -> result) for a job that needs them all, or SweepError naming
    each task that failed twice with its error (nothing returned as if complete)."""
    if outcome.failed:
        names = {t.key: t.name for t in tasks}
        raise SweepError(f'{what}: {len(outcome.failed)} of {len(tasks)} tasks failed twice: '
                         + '; '.join(f'{names[key]}: {err}' for key, err in outcome.failed.items())
                         + f'; the finished ones are in {store}: the same command tries the failed ones again')
    return outcome.results


def _interrupt_on_sigterm() -> Any:
    """SIGTERM raises KeyboardInterrupt while a sweep runs (in the main thread), so that the
    local cluster is stopped and nothing is left behind; the handler it replaced, or None."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def stop(_signum: int, _frame: Any) -> None:
        raise KeyboardInterrupt('SIGTERM')
    return signal.signal(signal.SIGTERM, stop)


# The packages whose code decides a task's result (the in-process loop and what judges it)
CODE_PACKAGES = ('tugdp_core', 'tugdp_observer', 'tugdp_control', 'tugdp_allocation', 'tugdp_tug', 'tugdp_sim',
                 'tugdp_analysis')


def code_version(fn: Callable[..., Any]) -> str:
    """A digest of the code behind a task: every module of CODE_PACKAGES where this process
    finds them, and the file of the task function itself."""
    import hashlib
    import importlib.util
    import inspect
    files: list[Path] = []
    for pkg in CODE_PACKAGES:
        spec = importlib.util.find_spec(pkg)
        for folder in (spec.submodule_search_locations or []) if spec is not None else []:
            files += sorted(Path(folder).glob('*.py'))
    source = inspect.getsourcefile(fn)
    if source is not None:
        files.append(Path(source))
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.name.encode() + b'\0' + f.read_bytes() + b'\0')
    return digest.hexdigest()[:16]


def fingerprint(*parts: Any) -> str:
    """A stable digest of what decides a sweep's results (JSON-able parts)."""
    import hashlib
    return hashlib.sha256(json.dumps(to_json(list(parts)), sort_keys=True).encode()).hexdigest()[:16]


def with_code(inputs: str, fn: Callable[..., Any]) -> str:
    """The store's fingerprint: the caller's of the inputs, and the code's (code_version)."""
    return fingerprint(inputs, code_version(fn))
