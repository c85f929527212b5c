"""`scripts/tugdp bench --sweep-only`: how fast the sweep layer (tugdp_analysis.sweep) runs its
tasks, each figure beside a baseline measured in the same run.

- task: the sweep's task alone (tugdp_dev.montecarlo.one: the metrics-only 1500 s paper run,
  then its metrics), the best of a few in one process, in x real time; and where its step
  goes: one run with perf_counter around every step of each stage (the stage classes'
  `step`, wrapped for the run; nothing else changes, the result is the same), in ms a step
  and share of that run;
- workers: the same seeds on the sweep layer with 1 and with 2 local workers (a fresh store
  each time) and on a plain ProcessPoolExecutor (spawn, as Dask's workers) of as many
  processes: tasks per second, the parallel efficiency on 2 workers (rate(2) / (2 rate(1)))
  and the engine's overhead per task over the pool as a share of the median task; the start-
  up of the local cluster (and of the pool) timed apart, a fixed cost, counted in and out;
  every result bit for bit equal between the three;
- cluster: a two-node Dask cluster formed on this machine: a head (the scheduler, and the
  Monte Carlo's client, `tugdp_dev.montecarlo --address`) and a worker (`dask worker
  --nworkers 1 --nthreads 1`), each in a network namespace of its own (tugdp_dev.hosts,
  ros=False, switch=False: one veth pair on a private /24 that only the two see); the Monte
  Carlo of paper over 40 seeds on it, its per-seed results (from the stores) bit for bit
  those of the same seeds run locally, and the wall times and rates of both.

Writes docs/data/sweep_bench.json with --doc and renders its block of docs/sweeps.md
(`<!-- bench:sweep -->`) from it; --doc --render-only renders only. --quick: fewer seeds.
"""
from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import platform
import re
import sqlite3
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

from tugdp_analysis import sweep
from tugdp_core import build as core_build
from tugdp_core import scenario
from tugdp_dev import bench_doc, benchrun, checkout, hosts, montecarlo

ROOT = checkout.ROOT
DATA = ROOT / 'docs' / 'data' / 'sweep_bench.json'
DOC = ROOT / 'docs' / 'sweeps.md'
TASK_TARGET = 600.0  # x real time, the 1500 s paper metrics task
EFFICIENCY_TARGET = 0.85  # rate(2) / (2 rate(1))
OVERHEAD_TARGET = 0.05  # the engine's time per task over a plain pool's, of the median task
PORT = 8786  # the scheduler's, on the head's namespace address
CLUSTER_SEEDS = 40

# ---- 1. the task, and where its step goes ------------------------------------------------------

# Each stage: its step (tugdp_sim.system.STAGES, as the in-process lockstep runs it); the
# rest of a run is the scheduler's own Python ('loop': the board, the inputs, the recorded
# rows, the final arrays).
STAGES = {
    'sensors': 'GNSS and gyro samples (SensorsStage.step)',
    'observer': 'the passive observer (ObserverStage.step)',
    'guidance': "the reference's rows (GuidanceStage.step: computed once a process, then looked up)",
    'smc': 'the sliding-mode controller (SmcStage.step)',
    'allocator': 'the allocation QP (AllocatorStage.step)',
    'tugs': 'the tugs on their radio links (TugStage.step)',
    'plant': "the ship, its waves and bias, and the fleet's status (PlantStage.step)",
    'construction': "building the run's stages from the scenario (scheduler.build)",
    'metrics': 'metrics.compute on the recorded signals',
    'loop': "the scheduler's own Python: the board, the inputs, the recorded rows, the final arrays",
}


P = ParamSpec('P')
R = TypeVar('R')


class Timers:
    """Seconds and calls of each stage: `wrap(fn, stage)` is fn with perf_counter around each
    call (a call inside another timed one counts once, in the outer)."""

    def __init__(self, stages: Iterable[str]) -> None:
        self.s = dict.fromkeys(stages, 0.0)
        self.calls = dict.fromkeys(self.s, 0)
        self.busy = False

    def wrap(self, fn: Callable[P, R], stage: str) -> Callable[P, R]:
        def call(*args: P.args, **kwargs: P.kwargs) -> R:
            if self.busy:
                return fn(*args, **kwargs)
            self.busy = True
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.s[stage] += time.perf_counter() - t0
                self.calls[stage] += 1
                self.busy = False
        return call


def timer_cost(n: int = 200_000) -> tuple[float, float]:
    """What a timed call adds (s), from n calls of a no-op: inside its timed interval (what a
    stage's seconds overstate), and in all (what the run's wall time does)."""
    def noop() -> None:
        return None
    timers = Timers(('x',))
    wrapped = timers.wrap(noop, 'x')
    t0 = time.perf_counter()
    for _ in range(n):
        noop()
    raw = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(n):
        wrapped()
    total = time.perf_counter() - t0
    return max(0.0, (timers.s['x'] - raw) / n), max(0.0, (total - raw) / n)


@contextlib.contextmanager
def stage_timers() -> Iterator[Timers]:
    """The seconds and calls of each stage (STAGES, but 'loop') while the context is open: each
    stage class's `step`, the scheduler's build and the metrics are wrapped. Everything is
    restored on leaving."""
    from tugdp_allocation.stages import AllocatorStage
    from tugdp_control.stages import GuidanceStage, SmcStage
    from tugdp_observer.stages import ObserverStage
    from tugdp_sim import metrics, scheduler
    from tugdp_sim.stages import PlantStage, SensorsStage
    from tugdp_tug.stages import TugStage
    timers = Timers(tuple(s for s in STAGES if s != 'loop'))
    timed = timers.wrap
    patches: list[tuple[object, str, object]] = [  # (class or module, attribute, its timed value)
        (cls, 'step', timed(cls.step, stage)) for cls, stage in (
            (SensorsStage, 'sensors'), (ObserverStage, 'observer'), (GuidanceStage, 'guidance'), (SmcStage, 'smc'),
            (AllocatorStage, 'allocator'), (TugStage, 'tugs'), (PlantStage, 'plant'))]
    patches += [(scheduler, 'build', timed(scheduler.build, 'construction')),
                (metrics, 'compute', timed(metrics.compute, 'metrics'))]
    saved = [(owner, name, owner.__dict__[name]) for owner, name, _ in patches]
    try:
        for owner, name, value in patches:
            setattr(owner, name, value)
        yield timers
    finally:
        for owner, name, value in saved:
            setattr(owner, name, value)


def staged(text: str, name: str, seed: int, cost: tuple[float, float] = (0.0, 0.0)) -> dict[str, Any]:
    """One task (montecarlo.one) with its stages timed: its result, wall time, and seconds and
    calls a stage; `cost` (timer_cost) taken out of each stage and of the loop, the timers'
    whole cost apart ('timers_s')."""
    inside, total = cost
    with stage_timers() as timers:
        t0 = time.perf_counter()
        result = montecarlo.one(text, name, seed)
        wall = time.perf_counter() - t0
    calls = sum(timers.calls.values())
    s = {k: v - inside * timers.calls[k] for k, v in timers.s.items()}
    s['loop'] = wall - sum(timers.s.values()) - (total - inside) * calls
    return {'result': result, 'wall_s': wall, 's': s, 'calls': dict(timers.calls), 'timers_s': total * calls}


def _text(result: dict[str, Any] | None) -> str:
    """A result as the store writes it: equal texts are bit-for-bit equal results."""
    return json.dumps(sweep.to_json(result), sort_keys=True)


def task(text: str, name: str, seed: int, repeats: int, staged_runs: int) -> dict[str, Any]:
    """The task's wall time, best of `repeats` (after a first, cold one: the guidance reference
    is computed once a process), and where the step of the quickest of `staged_runs` timed
    runs goes."""
    from tugdp_control import stages
    sc = montecarlo._scenario(text, name)
    steps, duration = core_build.steps(sc), float(sc['run.duration_s'])
    cost = timer_cost()
    stages._ROWS.clear()  # cold: as a fresh worker's first task
    cold = staged(text, name, seed, cost)
    walls, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = montecarlo.one(text, name, seed)
        walls.append(time.perf_counter() - t0)
    warm = min((staged(text, name, seed, cost) for _ in range(staged_runs)), key=lambda r: float(r['wall_s']))
    if not _text(result) == _text(cold['result']) == _text(warm['result']):
        raise benchrun.BenchError('the task timed stage by stage gave another result than untimed')
    wall = min(walls)
    net = sum(warm['s'].values())  # the staged run's wall without its timers
    by_stage = {s: {'s': v, 'calls': warm['calls'].get(s), 'ms_per_step': 1e3 * v / steps, 'share': v / net}
                for s, v in warm['s'].items()}
    return {'seed': seed, 'steps': steps, 'duration_s': duration, 'runs_s': walls, 'wall_s': wall,
            'median_s': statistics.median(walls), 'us_per_step': 1e6 * wall / steps,
            'real_time_factor': duration / wall, 'target': TASK_TARGET,
            'cold_wall_s': cold['wall_s'], 'cold_guidance_s': cold['s']['guidance'],
            'staged_wall_s': warm['wall_s'], 'staged_over_untimed': warm['wall_s'] / wall,
            'timer_us': {'inside': 1e6 * cost[0], 'total': 1e6 * cost[1]}, 'timers_s': warm['timers_s'],
            'staged_net_s': net, 'stages': by_stage}


# ---- 2. tasks per second on the sweep layer and on a plain pool ---------------------------------

def tasks_of(text: str, name: str, seeds: int) -> list[sweep.Task]:
    return [sweep.Task(str(s), (text, name, s), f'seed {s}') for s in range(1, seeds + 1)]


def on_sweep(tasks: list[sweep.Task], workers: int, store: Path) -> dict[str, Any]:
    """The tasks on a local cluster of `workers` (opened and timed apart: its start-up), fresh store."""
    t0 = time.perf_counter()
    with sweep.engine(workers=workers) as session:
        up = time.perf_counter()
        out = sweep.run('bench sweep', montecarlo.one, tasks, store, sweep.fingerprint('bench', len(tasks)),
                        session=session, fresh=True, progress=False)
        done = time.perf_counter()
    if out.failed or out.ran != len(tasks):
        raise benchrun.BenchError(f'sweep on {workers} workers: {len(out.failed)} tasks failed: {out.failed}')
    return {'startup_s': up - t0, 'wall_s': done - up, 'stop_s': time.perf_counter() - done,
            'task_wall_s': [out.task_wall_s[t.key] for t in tasks], 'results': {k: _text(v) for k, v in
                                                                                 out.results.items()}}


def on_pool(tasks: list[sweep.Task], workers: int) -> dict[str, Any]:
    """The same tasks on a ProcessPoolExecutor of `workers` spawned processes: its start-up
    (until every process has answered) apart, then the tasks."""
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context('spawn')) as pool:
        pids: set[int] = set()
        while len(pids) < workers:  # each submit starts a process while none is idle
            pids |= {f.result() for f in [pool.submit(os.getpid) for _ in range(workers)]}
        up = time.perf_counter()
        futures = [pool.submit(montecarlo.one, *t.args) for t in tasks]
        results = {t.key: _text(f.result()) for t, f in zip(tasks, futures, strict=True)}
        done = time.perf_counter()
    return {'startup_s': up - t0, 'wall_s': done - up, 'stop_s': time.perf_counter() - done, 'results': results}


def workers_bench(text: str, name: str, seeds: int, rounds: int, work: Path,
                  counts: tuple[int, ...] = (1, 2)) -> dict[str, Any]:
    """Sweep and pool on each worker count, `rounds` times (the best of each: load from
    elsewhere only adds time), in turn ABBA so neither always goes first."""
    tasks = tasks_of(text, name, seeds)
    runs: dict[tuple[str, int], list[dict[str, Any]]] = {(e, n): [] for n in counts for e in ('sweep', 'pool')}
    for i in range(rounds):
        order = list(runs) if i % 2 == 0 else list(runs)[::-1]
        for engine, n in order:
            print(f'tugdp bench: sweep: {seeds} tasks on {engine} of {n} ...', file=sys.stderr, flush=True)
            r = (on_sweep(tasks, n, work / f'store-{n}-{i}.sqlite') if engine == 'sweep' else on_pool(tasks, n))
            runs[engine, n].append(r)
    reference = runs['sweep', counts[0]][0]['results']
    identical = all(r['results'] == reference for rs in runs.values() for r in rs)
    if not identical:
        raise benchrun.BenchError('the sweep layer and the pool gave different results for the same tasks')
    rows = []
    for (engine, n), rs in runs.items():
        best = min(rs, key=lambda r: float(r['wall_s']))
        rows.append({'engine': engine, 'workers': n, 'wall_s': best['wall_s'], 'startup_s': best['startup_s'],
                     'stop_s': best['stop_s'], 'runs_wall_s': [r['wall_s'] for r in rs],
                     'runs_startup_s': [r['startup_s'] for r in rs], 'tasks_per_s': seeds / best['wall_s'],
                     'tasks_per_s_with_startup': seeds / (best['wall_s'] + best['startup_s']),
                     **({'task_wall_s_median': statistics.median(best['task_wall_s'])} if engine == 'sweep' else {})})
    row = {(r['engine'], r['workers']): r for r in rows}
    out: dict[str, Any] = {'seeds': seeds, 'rounds': rounds, 'rows': rows, 'identical': identical,
                           'efficiency_target': EFFICIENCY_TARGET, 'overhead_target': OVERHEAD_TARGET}
    if len(counts) == 2:
        a, b = counts
        for engine in ('sweep', 'pool'):
            ra, rb = row[engine, a], row[engine, b]
            out[f'{engine}_efficiency'] = rb['tasks_per_s'] / (b / a * ra['tasks_per_s'])
            out[f'{engine}_efficiency_with_startup'] = (rb['tasks_per_s_with_startup']
                                                        / (b / a * ra['tasks_per_s_with_startup']))
    out['overhead'] = {}
    for n in counts:
        s, p = row['sweep', n], row['pool', n]
        per = (s['wall_s'] - p['wall_s']) / seeds
        with_up = (s['wall_s'] + s['startup_s'] - p['wall_s'] - p['startup_s']) / seeds
        out['overhead'][str(n)] = {'per_task_s': per, 'share': per / s['task_wall_s_median'],
                                   'with_startup_per_task_s': with_up,
                                   'with_startup_share': with_up / s['task_wall_s_median']}
    return out


# ---- 3. a two-node cluster in network namespaces ------------------------------------------------

@dataclass
class Cluster:
    hosts: hosts.Hosts
    address: str  # the scheduler's, tcp://HEAD:PORT
    worker: str  # the worker's address as the scheduler registered it
    pids: list[int]  # the scheduler's and the worker's (its nanny's) processes
    namespaces_s: float  # making the namespaces and their link
    up_s: float  # from there to the worker registered with the scheduler
    logs: Path
    listening: dict[str, list[str]] = field(default_factory=dict)


def _wait_for(log: Path, text: str, procs: list[subprocess.Popen[bytes]], timeout_s: float) -> str:
    """The first line of `log` holding `text`; BenchError if a process ends or time runs out."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        for line in log.read_text(errors='replace').splitlines() if log.exists() else []:
            if text in line:
                return line
        if any(p.poll() is not None for p in procs):
            raise benchrun.BenchError(f'cluster: a process ended before {text!r} (see {log.parent})')
        time.sleep(0.05)
    raise benchrun.BenchError(f'cluster: no {text!r} in {log} within {timeout_s:g} s')


def dask_environ(config: dict[str, Any]) -> dict[str, str]:
    """Dask config as the DASK_* environment variables a process started apart reads."""
    return {'DASK_' + k.upper().replace('.', '__').replace('-', '_'): str(v) for k, v in config.items()}


def listening(h: hosts.Hosts, host: str) -> list[str]:
    """The TCP sockets listening in `host`'s namespace (address:port)."""
    out = subprocess.run([*h.exec_prefix(host), 'ss', '-ltnH'], capture_output=True, text=True).stdout
    return sorted(line.split()[3] for line in out.splitlines() if line.strip())


@contextlib.contextmanager
def two_node_cluster(work: Path, port: int = PORT) -> Iterator[Cluster]:
    """A Dask scheduler on host `head` and a worker (one process, one thread) on host
    `worker`, each a network namespace, one veth pair between them; the context ends them and
    deletes the namespaces (also on an exception, SIGINT or SIGTERM: tugdp_dev.hosts)."""
    logs = work / 'logs'
    logs.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with hosts.Hosts(work, hosts={'head': (), 'worker': ()}, ros=False, switch=False) as h:
        made = time.perf_counter()
        head, worker = h.addresses['head'], h.addresses['worker']
        address = f'tcp://{head}:{port}'
        dask = [sys.executable, '-m', 'dask']
        procs: list[subprocess.Popen[bytes]] = []

        def start(where: str, cmd: list[str], log: Path) -> None:
            # the project's environment (its venv's python, PYTHONPATH), the workers' config as a local cluster's
            env = benchrun.child_env(**dask_environ(sweep.ENGINE_CONFIG))
            with log.open('wb') as err:  # the child holds its own descriptor
                procs.append(subprocess.Popen([*h.exec_prefix(where), *cmd], cwd=ROOT, env=env,
                                              stdin=subprocess.DEVNULL, stdout=err, stderr=subprocess.STDOUT))
        try:
            start('head', [*dask, 'scheduler', '--host', head, '--port', str(port),
                           '--dashboard-address', f'{head}:0'], logs / 'scheduler.log')
            _wait_for(logs / 'scheduler.log', 'Scheduler at:', procs, 60.0)
            start('worker', [*dask, 'worker', address, '--nworkers', '1', '--nthreads', '1', '--host', worker,
                             '--dashboard-address', f'{worker}:0', '--local-directory', str(work / 'worker'),
                             '--death-timeout', '60'], logs / 'worker.log')
            line = _wait_for(logs / 'scheduler.log', 'Register worker addr:', procs, 120.0)
            registered = re.search(r'Register worker addr: (\S+)', line)
            cluster = Cluster(h, address, registered[1] if registered else '', [p.pid for p in procs],
                              made - t0, time.perf_counter() - made, logs)
            cluster.listening = {host: listening(h, host) for host in h.hosts}
            yield cluster
        finally:
            for p in reversed(procs):  # the worker first, then the scheduler
                if p.poll() is None:
                    p.terminate()
                try:
                    p.wait(timeout=15.0)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def store_results(path: Path) -> dict[str, str]:
    """key -> result text of every finished task of a store (as written: equal texts, equal bits)."""
    with contextlib.closing(sqlite3.connect(path)) as db:
        return dict(db.execute('SELECT key, result FROM results').fetchall())


def montecarlo_run(prefix: list[str], scenario_arg: str, seeds: int, out: Path, *extra: str) -> dict[str, Any]:
    """`python -m tugdp_dev.montecarlo` (after `prefix`: in a namespace) to `out`: its figures."""
    cmd = [*prefix, sys.executable, '-m', 'tugdp_dev.montecarlo', '--scenario', scenario_arg, '--seeds',
           str(seeds), '--out', str(out), *extra]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=ROOT, env=benchrun.child_env(), capture_output=True, text=True,
                       timeout=600 + 60 * seeds)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise benchrun.BenchError(f'montecarlo {" ".join(extra)}: exit {p.returncode}: {p.stderr.strip()[-800:]}')
    mc = json.loads((out / 'montecarlo.json').read_text())
    s = mc['sweep']
    return {'engine': s['engine'], 'seeds': seeds, 'sweep_wall_s': s['wall_s'], 'process_wall_s': wall,
            'tasks_per_s': seeds / s['wall_s'], 'task_wall_s_median': s['task_wall_s_median'],
            'results': store_results(out / sweep.STORE_NAME), 'runs': mc['runs']}


def cluster_bench(scenario_arg: str, seeds: int, work: Path) -> dict[str, Any]:
    """The Monte Carlo of `seeds` seeds on the two-node cluster (its client on the head) and
    locally on one worker (as many as the cluster has); BenchError unless every seed's result
    is the same, bit for bit. Needs root and iproute2 ({'skipped': why} without)."""
    try:
        hosts.check_usable()
    except hosts.HostsError as exc:
        return {'skipped': str(exc).replace('--layout hosts', 'the two-node cluster')}
    print(f'tugdp bench: sweep: {seeds} seeds on a two-node cluster in network namespaces ...', file=sys.stderr,
          flush=True)
    with two_node_cluster(work / 'cluster') as c:
        pid, subnet, address, worker = c.hosts.pid, str(c.hosts.subnet), c.address, c.worker
        addresses = dict(c.hosts.addresses)
        on = montecarlo_run(c.hosts.exec_prefix('head'), scenario_arg, seeds, work / 'mc-cluster',
                            '--address', address)
        inside = [q for host in c.hosts.hosts for q in c.hosts.pids(c.hosts.ns(host))]  # the nanny's worker too
        formed: dict[str, Any] = {'namespaces_s': c.namespaces_s, 'up_s': c.up_s, 'listening': c.listening,
                  'pids': sorted({*c.pids, *inside})}
    left = [ns for ns in subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout.split()
            if (p := hosts.parse_ns_name(ns)) is not None and p[0] == pid]
    alive = [p for p in formed['pids'] if _alive(p)]
    if left or alive:
        raise benchrun.BenchError(f'cluster: left behind: namespaces {left}, processes {alive}')
    for host, socks in formed['listening'].items():
        if not socks or any(s.rsplit(':', 1)[0] != addresses[host] for s in socks):
            raise benchrun.BenchError(f'cluster: {host} listens on {socks}, not only on its address {addresses[host]}')
    traffic = json.loads((work / 'cluster' / 'hosts' / 'traffic.json').read_text())
    print(f'tugdp bench: sweep: the same {seeds} seeds locally on one worker ...', file=sys.stderr, flush=True)
    local = montecarlo_run([], scenario_arg, seeds, work / 'mc-local', '--workers', '1')
    identical = on['results'] == local['results'] and on['runs'] == local['runs'] and len(on['results']) == seeds
    if not identical:
        differ = sorted(k for k in set(on['results']) | set(local['results'])
                        if on['results'].get(k) != local['results'].get(k))
        raise benchrun.BenchError(f'cluster: seeds {differ} differ from the same seeds run locally')
    return {'seeds': seeds, 'scenario': scenario_arg, 'subnet': subnet, 'address': address, 'worker': worker,
            'addresses': addresses, **{k: v for k, v in formed.items() if k != 'pids'},
            'cluster': {k: v for k, v in on.items() if k not in ('results', 'runs')},
            'local': {k: v for k, v in local.items() if k not in ('results', 'runs')},
            'identical': identical, 'traffic': traffic, 'namespaces_left': left, 'processes_left': alive}


def _alive(pid: int) -> bool:
    """Whether `pid` is a live process (a zombie is not)."""
    try:
        return not Path(f'/proc/{pid}/stat').read_text().split(') ', 1)[1].startswith('Z')
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False


# ---- all of it ----------------------------------------------------------------------------------

def measure(sc: scenario.Scenario, scenario_arg: str, work: Path, quick: bool = False) -> dict[str, Any]:
    """Every figure of this part, on `sc` (scenario_arg: how the Monte Carlo's command names it)."""
    text = scenario.dump(sc)
    out: dict[str, Any] = {'scenario': sc.name, 'quick': quick,
                           'machine': {'cpus': os.cpu_count(), 'python': platform.python_version(),
                                       'platform': platform.platform(),
                                       'load_at_start': os.getloadavg()[0]}}  # 1-min load average
    print('tugdp bench: sweep: the task alone ...', file=sys.stderr, flush=True)
    out['task'] = task(text, sc.name, 1, repeats=2 if quick else 5, staged_runs=1 if quick else 2)
    out['workers'] = workers_bench(text, sc.name, 4 if quick else 8, 1 if quick else 3, work)
    out['cluster'] = cluster_bench(scenario_arg, 4 if quick else CLUSTER_SEEDS, work)
    return out


def line(r: dict[str, Any]) -> str:
    t, w, c = r['task'], r['workers'], r['cluster']
    o = w['overhead']
    text = (f'  sweep: the task {t["real_time_factor"]:.0f} x real time ({t["wall_s"]:.3f} s, target >= '
            f'{t["target"]:g}); {w["seeds"]} tasks: ' +
            ', '.join(f'{x["engine"]} {x["workers"]} {x["tasks_per_s"]:.3f}/s' for x in w['rows']) +
            f'; efficiency on 2 {w["sweep_efficiency"]:.3f} (pool {w["pool_efficiency"]:.3f}; target >= '
            f'{w["efficiency_target"]:g}); overhead a task ' +
            ', '.join(f'{n}: {1e3 * v["per_task_s"]:.1f} ms {100 * v["share"]:.2f} % '
                      f'(with start-up {100 * v["with_startup_share"]:.2f} %)' for n, v in o.items()) +
            f' (target <= {100 * w["overhead_target"]:g} %); results identical {w["identical"]}')
    if 'skipped' in c:
        return text + f'; cluster skipped: {c["skipped"]}'
    return text + (f'; cluster ({c["seeds"]} seeds): {c["cluster"]["tasks_per_s"]:.3f}/s in '
                   f'{c["cluster"]["sweep_wall_s"]:.1f} s, locally {c["local"]["tasks_per_s"]:.3f}/s in '
                   f'{c["local"]["sweep_wall_s"]:.1f} s, identical {c["identical"]}')


# ---- docs/sweeps.md ---------------------------------------------------------------------------

def render(r: dict[str, Any]) -> str:
    """The block of docs/sweeps.md, from a sweep bench JSON."""
    t, w, c = r['task'], r['workers'], r['cluster']
    m = r['machine']
    load = m.get('load_at_start')
    where = (f'{m["cpus"]}-core machine, its 1-min load average {load:.2f} at the start' if load is not None
             else f'{m["cpus"]}-core machine')
    lines = [f'Measured by `scripts/tugdp bench --sweep-only --doc` (`docs/data/sweep_bench.json`) on a {where} '
             f'(Python {m["python"]}); each ratio is against a baseline of the same run.', '']
    ok = t['real_time_factor'] >= t['target']
    lines += [f'**The task** (`montecarlo.one`: the metrics-only {t["duration_s"]:g} s `{r["scenario"]}` run and '
              f'its metrics, {t["steps"]} steps): {t["real_time_factor"]:.0f} x real time, {t["wall_s"]:.3f} s '
              f'({t["us_per_step"]:.1f} us a step), the best of {len(t["runs_s"])} runs in one process of '
              f'{bench_doc.listing(t["runs_s"])} s; target >= {t["target"]:g} x: {bench_doc.verdict(ok)}. '
              f'The first task in a process (timed stage by stage) took {t["cold_wall_s"]:.3f} s, '
              f'{t["cold_guidance_s"]:.3f} s of it the guidance reference (computed once a process, then shared by '
              'its tasks). Where a step goes, from a run with every stage timed ('
              f'{t["staged_wall_s"]:.3f} s, {t["staged_over_untimed"]:.2f} x the untimed best; '
              f'the timers\' own cost, {t["timer_us"]["total"]:.2f} us a call measured on a no-op, '
              f'{t["timer_us"]["inside"]:.2f} us of it inside the timed interval, taken out: {t["timers_s"]:.3f} s, '
              f'leaving {t["staged_net_s"]:.3f} s):', '',
              '| stage | what | ms a step | share |', '| --- | --- | ---: | ---: |']
    for stage, s in sorted(t['stages'].items(), key=lambda kv: -float(kv[1]['s'])):
        lines.append(f'| {stage} | {STAGES[stage]} | {s["ms_per_step"]:.4f} | {100 * s["share"]:.1f} % |')
    lines += ['', f'**Workers** ({w["seeds"]} tasks as above, seeds 1..{w["seeds"]}; the best of {w["rounds"]} '
              f'round{"s" if w["rounds"] > 1 else ""}, in turn; the sweep with a fresh store each time, its local '
              'cluster started apart; the pool '
              'a `concurrent.futures.ProcessPoolExecutor` of spawned processes, its start-up until each has '
              'answered):', '',
              '| engine | workers | start-up (s) | tasks (s) | tasks/s | tasks/s with start-up | median task (s) |',
              '| --- | ---: | ---: | ---: | ---: | ---: | ---: |']
    for x in w['rows']:
        median = f'{x["task_wall_s_median"]:.3f}' if 'task_wall_s_median' in x else ''
        lines.append(f'| {"sweep layer" if x["engine"] == "sweep" else "plain pool"} | {x["workers"]} | '
                     f'{x["startup_s"]:.2f} | {x["wall_s"]:.2f} | {x["tasks_per_s"]:.3f} | '
                     f'{x["tasks_per_s_with_startup"]:.3f} | {median} |')
    eff_ok = w['sweep_efficiency'] >= w['efficiency_target']
    pool_ok = w['pool_efficiency'] >= w['efficiency_target']
    lines += ['', f'- Parallel efficiency on 2 workers, rate(2) / (2 rate(1)): {w["sweep_efficiency"]:.3f} '
              f'({w["sweep_efficiency_with_startup"]:.3f} with the start-up); target >= {w["efficiency_target"]:g}: '
              f'{bench_doc.verdict(eff_ok)}. The plain pool\'s on the same tasks is {w["pool_efficiency"]:.3f}'
              + ('' if pool_ok else ', below the target too: two workers on this machine do not give it') + '.']
    for n, o in w['overhead'].items():
        lines.append(f'- The engine\'s overhead on {n} worker{"s" if n != "1" else ""}, (sweep - pool) / tasks: '
                     f'{1e3 * o["per_task_s"]:.1f} ms a task, {100 * o["share"]:.2f} % of the median task '
                     f'(with both start-ups {1e3 * o["with_startup_per_task_s"]:.1f} ms, '
                     f'{100 * o["with_startup_share"]:.2f} %); target <= {100 * w["overhead_target"]:g} %: '
                     f'{bench_doc.verdict(o["share"] <= w["overhead_target"])}'
                     + ('; the pool the slower one: the overhead is below what this machine\'s load resolves.'
                        if o['per_task_s'] < 0.0 else '.'))
    lines.append(f'- Every result, on the sweep layer with either count and on the pool, is the same bit for bit: '
                 f'{"yes" if w["identical"] else "no"}.')
    if 'skipped' in c:
        lines += ['', f'**A two-node cluster**: not measured ({c["skipped"]}).']
        return '\n' + '\n'.join(lines) + '\n'
    cl, lo = c['cluster'], c['local']
    tx = c['traffic'].get('worker', {})
    lines += ['', f'**A two-node cluster** on this machine: the head (the scheduler at `{c["address"]}` and the '
              'Monte Carlo\'s client, `tugdp_dev.montecarlo --address`) and the worker (`dask worker --nworkers 1 '
              f'--nthreads 1`, registered as `{c["worker"]}`), each in a network namespace of its own joined by one '
              f'veth pair on `{c["subnet"]}`, which exists only inside the two (`tugdp_dev.hosts`); every socket '
              'listening on a namespace\'s own address (' +
              '; '.join(f'{h}: {", ".join(s)}' for h, s in c['listening'].items()) + '). The namespaces took '
              f'{c["namespaces_s"]:.2f} s to make, the scheduler and the worker {c["up_s"]:.2f} s more to be up '
              f'and registered. `{c["scenario"]}` over {c["seeds"]} seeds:', '',
              '| where | engine | sweep wall (s) | tasks/s | median task (s) | command wall (s) |',
              '| --- | --- | ---: | ---: | ---: | ---: |',
              f'| cluster | {cl["engine"]} | {cl["sweep_wall_s"]:.2f} | {cl["tasks_per_s"]:.3f} | '
              f'{cl["task_wall_s_median"]:.3f} | {cl["process_wall_s"]:.2f} |',
              f'| this namespace | {lo["engine"]} | {lo["sweep_wall_s"]:.2f} | {lo["tasks_per_s"]:.3f} | '
              f'{lo["task_wall_s_median"]:.3f} | {lo["process_wall_s"]:.2f} |', '',
              f'Every seed\'s result on the cluster is the local one bit for bit (the stores\' texts and '
              f'montecarlo.json\'s rows): {"yes" if c["identical"] else "no"}. The local sweep wall includes '
              'starting its local cluster; the cluster\'s, connecting to the scheduler. The worker\'s link carried '
              f'{tx.get("tx_bytes", 0) / 1e3:.1f} kB out and {tx.get("rx_bytes", 0) / 1e3:.1f} kB in; no namespace '
              'and no process was left after.']
    return '\n' + '\n'.join(lines) + '\n'


def write_doc(r: dict[str, Any], check: bool = False) -> bool:
    """docs/sweeps.md's block rendered from `r`; written unless `check`. Whether it differed."""
    return bench_doc.rewrite(DOC, {'sweep': render(r)}, check)
