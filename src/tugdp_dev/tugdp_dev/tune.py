"""`scripts/tugdp tune [--out DIR] [--trials N] [--storage URL] [--address A]`: the gain study behind `dp-tuned`.

Every run a 1500 s in-process run of `dp-tuned` with other values on the tuning seed, each a
task of the sweep layer (tugdp_analysis.sweep: every core, or a Dask cluster with --address),
with the paper's passive observer as told the sea (GAIN_BASE: the study that chose dp-tuned's
surge/sway loop and preload; its observer and yaw loop are tuned since in docs/observers.md):
- the study: a multi-objective Optuna study over the SMC's surge/sway and yaw bandwidths
  (Lambda = G), the observer's injection gains (K4, K3 = 0.1 K4) and the allocation preload.
  Objectives: the RMS position error against the reference from t0 and the largest tug
  thrust-rate RMS in station keeping; constraints: the final position and heading criteria
  and no step with a tug at f_max. Its first trials are the grid's 30 points (surge/sway
  bandwidth x K4 scale x preload, as the study began before the search), so its front is
  never worse than the grid's and what the search adds shows; the others are asked in
  batches of a fixed size from a TPE sampler seeded per batch, so the study is the same on
  any number of workers and after a resume; the study lives in Optuna's RDB storage (a SQLite
  file by default, --storage takes any SQLAlchemy URL, e.g. a PostgreSQL server), each
  trial's run in the sweep store: a study killed half-way and started again asks nothing it
  asked before and redoes no finished run;
- the check: the front's chosen point, `dp-tuned` and `paper`, each beside the same run with
  the SMC fed the truth (the oracle), on seeds the tuning never saw.
Writes tuning.json and the Pareto figure (station-keeping error against thrust rate: the
grid's points, the study's trials and front) to docs/data and docs/figures (or --out), which
docs/reproduction.md renders.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import itertools
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tugdp_analysis import sweep
from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_core import scenario
from tugdp_dev import checkout
from tugdp_sim import bundled

if TYPE_CHECKING:  # for annotations only: Optuna is imported where it is used (it takes seconds)
    import optuna

ROOT = checkout.ROOT
TUNED = 'dp-tuned'
TUNING_SEED = 41
VALIDATION_SEEDS = (7, 8)
BANDWIDTHS = (0.02, 0.05, 0.1, 0.2, 0.5)  # surge/sway Lambda = G (1/s)
K4_SCALES = (0.25, 1.0, 2.0)  # of paper.yaml's K4 = (8, 16, 2); K3 = 0.1 K4
PRELOADS = (0.0, 0.05)  # allocation.preload_n (N)
K4_PAPER = (8.0, 16.0, 2.0)
KEYS = ('final_position_error_m', 'final_heading_error_deg', 'station_keeping_rms_tracking_error_m',
        'max_tug_thrust_n', 'tug_saturation_fraction', 'thrust_rate_rms_n_per_s', 'thrust_hf_share',
        'mean_thrust_n', 'delivered_thrust_rate_rms_n_per_s', 'delivered_thrust_hf_share', 'thrust_impulse_ns',
        'observer_rms_position_error_m', 'measurement_rms_position_error_m', 'bias_rms_error_rel')

# The search space: name -> (low, high, log scale). Lambda = G in every DOF (a critically damped
# error loop, as dp-tuned); K3 = 0.1 K4 keeps the passivity ordering 1/T < K3/K4 < omega_0.
SPACE: dict[str, tuple[float, float, bool]] = {
    'bandwidth': (0.02, 0.5, True),  # surge/sway Lambda = G (1/s), the grid's range
    'yaw_bandwidth': (0.1, 1.0, True),  # yaw Lambda = G (1/s); the grid keeps 0.5
    'k4_scale': (0.25, 4.0, True),  # of the paper's K4
    'preload_n': (0.0, 0.1, False),  # allocation.preload_n (N), up to 20 % of f_max
}
# The study: trials in all, asked `batch` at a time (the sampler sees every result of the
# batches before), the first `startup` drawn at random; `seed` the sampler's base seed.
STUDY: dict[str, int] = {'trials': 64, 'batch': 8, 'startup': 16, 'seed': 0}
OBJECTIVES = ('station_keeping_rms_tracking_error_m', 'max_thrust_rate_rms_n_per_s')  # both minimised
# Constraints, feasible at <= 0: metric - bound (tug_saturation_fraction: share of steps with a tug at f_max)
CONSTRAINTS: dict[str, tuple[str, float]] = {
    'final_position': ('final_position_error_m', POSITION_CRITERION_M),
    'final_heading': ('final_heading_error_deg', HEADING_CRITERION_DEG),
    'saturation': ('tug_saturation_fraction', 0.0),
}
# The gain study's observer: the paper's passive one as told the sea (its K4, K3 the trials'),
# with which dp-tuned's SMC and preload were chosen; dp-tuned's observer and yaw loop have since
# been tuned with the observers compared (tugdp_dev.observer_tuning, docs/observers.md)
GAIN_BASE: dict[str, Any] = {'observer__kind': 'passive', 'observer__adapt_omega': False,
                             'observer__zeta_n': [3.0, 3.0, 3.0]}
GAIN_K4_SCALE = 1.0  # the K4 scale of dp-tuned's point of the grid
THRUST_RATE_TARGET = 0.02  # N/s per tug, dp-tuned's target (docs/reproduction.md)
# The chosen point: on the front, the least RMS error whose largest thrust-rate RMS keeps a
# factor 2 under the target (unseen seeds and a real tug's lag leave room for it)
CHOICE_RATE = 0.5 * THRUST_RATE_TARGET


class TuneError(Exception):
    """A study that cannot start or go on; the message names the culprit (option, storage)."""


def grid_points() -> list[dict[str, float]]:
    """The grid's points of the search space."""
    # the heading loop keeps dp-tuned's 0.5 /s unless the grid goes above
    return [{'bandwidth': bw, 'yaw_bandwidth': max(bw, 0.5), 'k4_scale': k4, 'preload_n': p}
            for bw, k4, p in itertools.product(BANDWIDTHS, K4_SCALES, PRELOADS)]


def changes_of(params: dict[str, float]) -> dict[str, Any]:
    """A point of the search space as scenario changes of dp-tuned."""
    bw, yaw, k4 = params['bandwidth'], params['yaw_bandwidth'], params['k4_scale']
    return {'smc__Lambda': [bw, bw, yaw], 'smc__G': [bw, bw, yaw],
            'observer__K4': [k4 * g for g in K4_PAPER], 'observer__K3': [0.1 * k4 * g for g in K4_PAPER],
            'allocation__preload_n': params['preload_n']}


def run_one(name: str, changes: dict[str, Any], seed: int, oracle: bool) -> dict[str, Any]:
    """The sweep's task: a 1500 s in-process run of bundled `name` with `changes`, its metrics."""
    from tugdp_sim import closed_loop, metrics
    sc = bundled.load(name)
    if changes:
        sc = sc.with_values(**changes)
    run = closed_loop.simulate(sc, seed=seed, oracle=oracle, record=metrics.READS)
    m = metrics.compute(run.series, run.scenario)
    return {'scenario': name, 'changes': changes, 'seed': seed, 'oracle': oracle, **{k: m[k] for k in KEYS}}


def task() -> Callable[[str, dict[str, Any], int, bool], dict[str, Any]]:
    """run_one by its module's name, also when this file runs as __main__ (python -m): a
    cluster's scheduler and workers unpickle it, and their __main__ is another."""
    fn: Callable[[str, dict[str, Any], int, bool], dict[str, Any]] = importlib.import_module('tugdp_dev.tune').run_one
    return fn


def objectives(r: dict[str, Any]) -> list[float | None]:
    """The two objectives of a run's metrics (None where the run has no station-keeping window)."""
    rms, rates = r['station_keeping_rms_tracking_error_m'], r['thrust_rate_rms_n_per_s']
    worst = None if rates is None or any(x is None for x in rates) else float(max(rates))
    return [None if rms is None else float(rms), worst]


@dataclass(frozen=True)
class Spec:
    """What a study of dp-tuned searches: its name (in the Optuna storage and the sweep store),
    the space (name -> (low, high, log scale)), how a point becomes scenario changes, the
    constraints (name -> (metric, bound), feasible at metric - bound <= 0) and the choice rate
    (the chosen point: the least RMS error on the front whose largest thrust-rate RMS is at most
    this, N/s)."""

    name: str
    space: dict[str, tuple[float, float, bool]]
    changes: Callable[[dict[str, float]], dict[str, Any]]
    constraints: dict[str, tuple[str, float]]
    choice_rate: float

    @property
    def sweep_name(self) -> str:
        return 'tuning study' if self.name == TUNED else f'tuning study {self.name}'


GAINS = Spec(TUNED, SPACE, changes_of, CONSTRAINTS, CHOICE_RATE)  # the SMC's, the passive gains, the preload


def constraints(r: dict[str, Any], spec: Spec = GAINS) -> dict[str, float]:
    """Each constraint's value for a run's metrics: metric - bound, feasible at <= 0."""
    return {name: float(r[key]) - bound for name, (key, bound) in spec.constraints.items()}


def dominates(a: Sequence[float], b: Sequence[float]) -> bool:
    return all(x <= y for x, y in zip(a, b, strict=True)) and any(x < y for x, y in zip(a, b, strict=True))


def front(trials: list[dict[str, Any]]) -> list[int]:
    """Numbers of the feasible trials no other feasible trial dominates, by the first objective."""
    ok = [t for t in trials if t['feasible']]
    keep = [t for t in ok if not any(dominates(o['values'], t['values']) for o in ok)]
    return [t['number'] for t in sorted(keep, key=lambda t: t['values'][0])]


def choose(trials: list[dict[str, Any]], numbers: list[int], rate: float = CHOICE_RATE) -> int | None:
    """The chosen point of the front (the least error at most `rate` N/s), or None when no front
    point is that quiet."""
    by = {t['number']: t for t in trials}
    quiet = [n for n in numbers if by[n]['values'][1] <= rate]
    return min(quiet, key=lambda n: by[n]['values'][0]) if quiet else None


def distributions(spec: Spec = GAINS) -> dict[str, optuna.distributions.BaseDistribution]:
    import optuna
    return {k: optuna.distributions.FloatDistribution(lo, hi, log=log) for k, (lo, hi, log) in spec.space.items()}


def study_fingerprint(config: dict[str, int], extra: dict[str, Any], seeded: Sequence[dict[str, float]],
                      spec: Spec = GAINS) -> str:
    """What decides the study's trials: the space, the study settings, the points it starts
    from, the tuned scenario and seed."""
    parts: tuple[Any, ...] = (spec.space, config, OBJECTIVES, spec.constraints, scenario.dump(bundled.load(TUNED)),
                              TUNING_SEED, extra, list(seeded))
    if spec.name != TUNED:  # what a point changes (dp-tuned's own study: as before)
        parts += (spec.name, [spec.changes(p) for p in seeded])
    return sweep.fingerprint(*parts)


def open_study(storage: str, config: dict[str, int], fresh: bool, extra: dict[str, Any],
               seeded: Sequence[dict[str, float]] = (), spec: Spec = GAINS) -> optuna.Study:
    """The study `spec.name` in `storage`, created (its first trials the `seeded` points,
    queued) or loaded; one of other inputs is refused."""
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    fp = study_fingerprint(config, extra, seeded, spec)
    try:
        if fresh:
            with contextlib.suppress(KeyError):  # nothing to forget
                optuna.delete_study(study_name=spec.name, storage=storage)
        st = optuna.create_study(storage=storage, study_name=spec.name, directions=['minimize', 'minimize'],
                                 load_if_exists=True)
    except (ImportError, ValueError) as exc:  # a bad URL, or a server database's driver missing
        raise TuneError(f'--storage {storage}: {exc}') from None
    except Exception as exc:  # SQLAlchemy's errors (cannot connect, cannot create the file)
        raise TuneError(f'--storage {storage}: {type(exc).__name__}: {exc}') from None
    held = st.user_attrs.get('fingerprint')
    if held is None:
        if st.get_trials(deepcopy=False):
            raise TuneError(f'--storage {storage}: study {spec.name!r} holds trials of an unknown origin; start over '
                            'with --fresh')
        for point in seeded:
            st.enqueue_trial(point)
        st.set_user_attr('fingerprint', fp)  # last: a study without it was not set up completely
        st.set_user_attr('config', config)
    elif held != fp:
        raise TuneError(f'--storage {storage}: study {spec.name!r} was made with other inputs (search space, study '
                        'settings or the dp-tuned scenario); give another storage, or start over with --fresh')
    return st


def search(storage: str, store: Path, session: tuple[Any, str], config: dict[str, int] | None = None,
           fresh: bool = False, extra: dict[str, Any] | None = None,
           seeded: Sequence[dict[str, float]] = (), spec: Spec = GAINS) -> dict[str, Any]:
    """Run (or resume) the Optuna study: the `seeded` points first (one batch), then
    config['trials'] asked from the sampler. Every trial as a dict of its params, changes, values,
    constraints, feasibility and metrics, the front and the chosen point. extra: scenario changes
    every trial's run also gets (none for the study itself)."""
    import optuna
    from optuna.trial import TrialState
    cfg = dict(STUDY if config is None else config)
    more = dict(extra or {})
    st = open_study(storage, cfg, fresh, more, seeded, spec)
    fp = study_fingerprint(cfg, more, seeded, spec)
    total = len(seeded) + cfg['trials']
    dist = distributions(spec)
    t0 = time.monotonic()
    clear = fresh  # the store's runs of this study forgotten once, with the study
    while True:
        trials = st.get_trials(deepcopy=False)
        pending = [t for t in trials if t.state == TrialState.RUNNING]  # asked before an interruption
        queued = sum(1 for t in trials if t.state == TrialState.WAITING)
        asked = len(trials) - queued
        if not pending:
            if asked >= total:
                break
            # a sampler per batch, seeded by the batch's index: the same asks from the same history
            st.sampler = optuna.samplers.TPESampler(seed=cfg['seed'] + asked // cfg['batch'],
                                                    n_startup_trials=cfg['startup'], multivariate=True,
                                                    constant_liar=True)
            for _ in range(queued or min(cfg['batch'], total - asked)):  # the queued points together
                st.ask(dist)
            pending = [t for t in st.get_trials(deepcopy=False) if t.state == TrialState.RUNNING]
        tasks = [sweep.Task(key=f'trial-{t.number}', args=(TUNED, {**spec.changes(t.params), **more}, TUNING_SEED,
                                                           False), label=f'trial {t.number}') for t in pending]
        out = sweep.run(spec.sweep_name, task(), tasks, store, fp, fresh=clear, session=session)
        clear = False
        for t in sorted(pending, key=lambda t: t.number):
            r = out.results.get(f'trial-{t.number}')
            if r is None:  # failed twice: reported by the layer; the study goes on without it
                st.tell(t.number, state=TrialState.FAIL)
                continue
            values = objectives(r)
            finite = [v for v in values if v is not None and math.isfinite(v)]
            if len(finite) < len(values):  # e.g. no station-keeping window
                print(f'tugdp tune: trial {t.number}: objectives {values} are not numbers; told as failed',
                      file=sys.stderr, flush=True)
                st.tell(t.number, state=TrialState.FAIL)
                continue
            trial = optuna.trial.Trial(st, t._trial_id)  # the asked trial, from the storage
            for name, value in constraints(r, spec).items():
                trial.set_constraint(name, value)
            st.tell(trial, finite)
    rows: list[dict[str, Any]] = []
    held = sweep.Store(store, spec.sweep_name, sweep.with_code(fp, task()))
    try:
        done = held.done()
    finally:
        held.close()
    for t in st.get_trials(deepcopy=False):
        if t.state != TrialState.COMPLETE:
            continue
        r = done[f'trial-{t.number}']
        c = constraints(r, spec)
        rows.append({'number': t.number, 'params': dict(t.params), 'values': list(t.values), 'constraints': c,
                     'feasible': all(v <= 0.0 for v in c.values()), **r})
    numbers = front(rows)
    optuna_front = sorted(t.number for t in st.best_trials)
    if sorted(numbers) != optuna_front:
        raise TuneError(f'the Pareto front computed here {sorted(numbers)} differs from Optuna\'s {optuna_front}')
    return {'space': {k: list(v) for k, v in spec.space.items()}, 'config': cfg, 'objectives': list(OBJECTIVES),
            'constraints': {k: list(v) for k, v in spec.constraints.items()}, 'choice_rate_n_per_s': spec.choice_rate,
            'trials': rows, 'front': numbers, 'chosen': choose(rows, numbers, spec.choice_rate),
            'failed': sum(1 for t in st.get_trials(deepcopy=False) if t.state == TrialState.FAIL),
            'wall_s': time.monotonic() - t0}


def study(out: Path, storage: str | None = None, address: str | None = None, workers: int | None = None,
          config: dict[str, int] | None = None, fresh: bool = False) -> dict[str, Any]:
    """tuning.json: the grid, the Optuna study, and the check on unseen seeds. The sweep store and
    (by default) the study's SQLite storage go to `out`."""
    out.mkdir(parents=True, exist_ok=True)
    store = out / sweep.STORE_NAME
    url = storage or f'sqlite:///{(out / "tuning.sqlite").resolve()}'
    points = grid_points()
    with sweep.engine(address, workers) as session:
        found = search(url, store, session, config, fresh, extra=GAIN_BASE, seeded=points)  # the grid first
        chosen = next((t for t in found['trials'] if t['number'] == found['chosen']), None)
        checks = [(name, {}) for name in ('paper', TUNED)] + ([('chosen', {**chosen['changes'], **GAIN_BASE})]
                                                              if chosen else [])
        check_tasks = [sweep.Task(key=f'{what}-{seed}-{"oracle" if oracle else "estimate"}',
                                  args=(TUNED if what == 'chosen' else what, ch, seed, oracle))
                       for what, ch in checks for seed in VALIDATION_SEEDS for oracle in (False, True)]
        checked = sweep.run('tuning check', task(), check_tasks, store,
                            sweep.fingerprint(checks, VALIDATION_SEEDS), fresh=fresh, session=session)
    gridded = [t for t in found['trials'] if t['number'] < len(points)]
    missing = [f'grid point {i}' for i in sorted(set(range(len(points))) - {t['number'] for t in gridded})]
    missing += [t.key for t in check_tasks if t.key not in checked.results]
    if missing:
        raise TuneError(f'runs failed (see the errors above): {", ".join(missing)}')
    compare = [checked.results[t.key] for t in check_tasks if not t.key.startswith('chosen')]
    tuned = bundled.load(TUNED)
    return {'tuning_seed': TUNING_SEED, 'validation_seeds': list(VALIDATION_SEEDS), 'bandwidths': list(BANDWIDTHS),
            'k4_scales': list(K4_SCALES), 'preloads': list(PRELOADS),
            'chosen': {'bandwidth': tuned['smc.Lambda'][0], 'k4_scale': GAIN_K4_SCALE,
                       'preload_n': tuned['allocation.preload_n']},
            'sweep': gridded, 'compare': compare,
            'study': {**found, 'seeded': len(points),
                      'compare': [checked.results[t.key] for t in check_tasks if t.key.startswith('chosen')],
                      'engine': session[1]}}


def pareto(data: dict[str, Any], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 6.5))
    st = data.get('study')
    if st:  # the study underneath: its sampled trials, infeasible ones crossed, and its front as a staircase
        sampled = [t for t in st['trials'] if t['number'] >= st['seeded']]
        ok = [t for t in sampled if t['feasible']]
        bad = [t for t in sampled if not t['feasible']]
        ax.scatter([t['values'][1] for t in ok], [t['values'][0] for t in ok], s=14, color='tab:green', alpha=0.5,
                   label=f'study trial, feasible ({len(ok)})')
        ax.scatter([t['values'][1] for t in bad], [t['values'][0] for t in bad], s=14, marker='x',
                   color='tab:orange', alpha=0.6, label=f'study trial, outside a constraint ({len(bad)})')
        by = {t['number']: t for t in st['trials']}
        pts = sorted((by[n]['values'][1], by[n]['values'][0]) for n in st['front'])
        if pts:
            ax.step([p[0] for p in pts], [p[1] for p in pts], where='post', color='tab:green', lw=1.5,
                    label=f'study front ({len(pts)} points)')
        if st['chosen'] is not None:
            c = by[st['chosen']]
            ax.scatter([c['values'][1]], [c['values'][0]], marker='*', s=260, color='tab:green', edgecolors='k',
                       zorder=5, label='study: chosen')
    markers = {0.25: 'v', 1.0: 'o', 2.0: '^'}
    for p, color in zip(data['preloads'], ('tab:gray', 'tab:blue'), strict=True):
        for k4, mk in markers.items():
            rows = [r for r in data['sweep'] if r['changes']['allocation__preload_n'] == p
                    and abs(r['changes']['observer__K4'][0] / K4_PAPER[0] - k4) < 1e-9]
            ax.scatter([max(r['thrust_rate_rms_n_per_s']) for r in rows],
                       [r['station_keeping_rms_tracking_error_m'] for r in rows], marker=mk, color=color,
                       label=f'grid: preload {p:g} N, K4 x{k4:g}')
            for r in rows:
                ax.annotate(f"{r['changes']['smc__Lambda'][0]:g}", (max(r['thrust_rate_rms_n_per_s']),
                            r['station_keeping_rms_tracking_error_m']), fontsize=7, xytext=(3, 3),
                            textcoords='offset points')
    c = data['chosen']
    for r in data['sweep']:
        ch = r['changes']
        if (ch['smc__Lambda'][0] == c['bandwidth'] and ch['allocation__preload_n'] == c['preload_n']
                and abs(ch['observer__K4'][0] / K4_PAPER[0] - c['k4_scale']) < 1e-9):
            ax.scatter([max(r['thrust_rate_rms_n_per_s'])], [r['station_keeping_rms_tracking_error_m']], s=200,
                       facecolors='none', edgecolors='tab:red', lw=2, label='dp-tuned')
    ax.axvline(THRUST_RATE_TARGET, color='tab:red', ls='--', lw=0.8, label=f'target {THRUST_RATE_TARGET:g} N/s')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('largest tug thrust-rate RMS in station keeping (N/s)')
    ax.set_ylabel('RMS position error against the reference from t0 (m)')
    ax.set_title(f'Gains of dp-tuned (seed {data["tuning_seed"]}): grid (labels: surge/sway Lambda = G, 1/s) '
                 'and the Optuna study', fontsize=10)
    ax.grid(alpha=0.3, which='both')
    ax.legend(fontsize=7, loc='best')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def positive(text: str) -> int:
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f'must be >= 1, got {n}')
    return n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp tune', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', type=Path, help='write tuning.json and pareto.png here (default: docs/data, docs/figures)')
    ap.add_argument('--work', type=Path, default=Path('runs') / 'tuning',
                    help=f'the sweep store ({sweep.STORE_NAME}) and the default study storage (tuning.sqlite) '
                         '(default: runs/tuning)')
    ap.add_argument('--storage', help='the study\'s Optuna RDB storage URL (default: sqlite:///WORK/tuning.sqlite)')
    ap.add_argument('--trials', type=positive, default=STUDY['trials'],
                    help=f'study trials (default {STUDY["trials"]})')
    ap.add_argument('--batch', type=positive, default=STUDY['batch'],
                    help=f'trials asked together (default {STUDY["batch"]}; part of what decides the study)')
    ap.add_argument('--address', help='a running Dask scheduler (tcp://HOST:8786); default: a local cluster')
    ap.add_argument('--workers', type=positive, help='local worker processes (default: one per core)')
    ap.add_argument('--fresh', action='store_true', help='forget the stored runs and study, start over')
    a = ap.parse_args(argv)
    config = {**STUDY, 'trials': a.trials, 'batch': a.batch}
    data_dir = a.out or ROOT / 'docs' / 'data'
    fig_dir = a.out or ROOT / 'docs' / 'figures'
    for d in (data_dir, fig_dir):  # before the runs: an output that cannot be written is said at once
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            print(f'tugdp tune: --out {d}: {exc.strerror or exc}', file=sys.stderr)
            return 2
    try:
        data = study(a.work, a.storage, a.address, a.workers, config, a.fresh)
    except (TuneError, sweep.SweepError) as exc:
        print(f'tugdp tune: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:  # --work cannot be made or written
        print(f'tugdp tune: --work {a.work}: {exc.strerror or exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'tugdp tune: interrupted; the finished runs and the study are in {a.work}: the same command resumes',
              file=sys.stderr)
        return 130
    (data_dir / 'tuning.json').write_text(json.dumps(data, indent=2) + '\n')
    pareto(data, fig_dir / 'pareto.png')
    st = data['study']
    chosen = 'none quiet enough' if st['chosen'] is None else f'trial {st["chosen"]}'
    print(f'tugdp tune: {len(st["trials"])} trials ({sum(t["feasible"] for t in st["trials"])} feasible), '
          f'front of {len(st["front"])}, chosen {chosen}; wrote {data_dir / "tuning.json"} and '
          f'{fig_dir / "pareto.png"}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
