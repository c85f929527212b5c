"""`scripts/tugdp montecarlo [--scenario NAME] [--seeds N] [--out DIR] [--stage NODE=MODULE:CLASS]`:
N seeds of the in-process loop.

Seeds 1..N of the scenario (every noise stream changes with the seed), as a sweep
(tugdp_analysis.sweep: every core, or a Dask cluster with --address; resumable from
DIR/sweep.sqlite). Writes DIR/montecarlo.json (per-seed metrics, the distribution, per
criterion and for all together the success rate with its 95 % Wilson interval, the worst
seeds with the command that reruns each to a bag), DIR/montecarlo.md (the tables) and
DIR/montecarlo_hist.png (the distributions, the criteria drawn on them). `--stage` runs a
stage class of one's own (tugdp_core.stage) in place of a graph node's, as
`scripts/tugdp run --replace NODE=...` runs it as a node: the module must be importable by
the sweep's workers (on PYTHONPATH).
"""
from __future__ import annotations

import argparse
import functools
import importlib
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from statistics import NormalDist
from typing import Any

import numpy as np

from tugdp_analysis import sweep
from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_core import scenario
from tugdp_core.stage import Stage
from tugdp_sim import bundled

# metric key -> (label, unit); the distribution table has one row each
METRICS = {
    'final_position_error_m': ('final position error', 'm'),
    'final_heading_error_deg': ('final heading error', 'deg'),
    'max_tracking_error_m': ('max tracking error', 'm'),
    'max_tug_thrust_n': ('max tug thrust', 'N'),
    'observer_rms_position_error_m': ('observer RMS position error', 'm'),
    'observer_rms_heading_error_deg': ('observer RMS heading error', 'deg'),
}
# A seed's metrics (metrics.compute's JSON) -> whether they meet a criterion
Check = Callable[[dict[str, Any]], bool]
# the closed-loop criteria of the cores issue (tests/test_closed_loop.py, tests/test_observer.py)
CRITERIA: tuple[tuple[str, Check], ...] = (
    (f'final position error <= {POSITION_CRITERION_M} m',
     lambda r: r['final_position_error_m'] <= POSITION_CRITERION_M),
    (f'final heading error <= {HEADING_CRITERION_DEG} deg',
     lambda r: r['final_heading_error_deg'] <= HEADING_CRITERION_DEG),
    ('0 <= f_i <= 0.5 N', lambda r: r['min_tug_thrust_n'] >= 0.0 and r['max_tug_thrust_n'] <= 0.5),
    ('observer RMS <= 0.2 x measurement RMS',
     lambda r: r['observer_rms_position_error_m'] <= 0.2 * r['measurement_rms_position_error_m']),
)
ALL = 'all four together'


def meets_all(r: dict[str, Any]) -> bool:
    return all(ok(r) for _, ok in CRITERIA)


@functools.lru_cache(maxsize=4)
def _scenario(text: str, name: str) -> scenario.Scenario:
    """A worker's scenario from the sweep's dump (parsed once per worker)."""
    return scenario.load_text(text, Path(f'{name}.yaml'))


def one(text: str, name: str, seed: int, stages: dict[str, type[Stage[Any]]] | None = None) -> dict[str, Any]:
    """The sweep's task: the in-process loop of the scenario dumped as `text` on `seed`, and its
    metrics (what the same run done alone gives); `stages`: graph node -> a stage class of
    one's own in place of the bundled one."""
    from tugdp_sim import closed_loop, metrics
    sc = _scenario(text, name)
    run = closed_loop.simulate(sc, seed=seed, record=metrics.READS, stages=stages)
    return {'seed': seed, **metrics.compute(run.series, sc)}


Z95 = NormalDist().inv_cdf(0.975)  # two-sided 95 %


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a success rate k/n: the rates p0 at which the observed
    k/n lies z standard errors (sqrt(p0 (1 - p0) / n)) from p0."""
    if not 0 <= k <= n or n < 1:
        raise ValueError(f'wilson: k = {k} successes of n = {n} runs')
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # exact at the ends (k = 0: from 0; k = n: to 1), where centre -+ half cancel to rounding
    return (0.0 if k == 0 else min(centre - half, p)), (1.0 if k == n else max(centre + half, p))


def rates(rows: list[dict[str, Any]], failed: int = 0) -> list[dict[str, Any]]:
    """Per criterion and for all together: seeds that meet it, the rate and its 95 % Wilson
    interval, over the seeds judged and the `failed` seeds whose task failed twice: a run that
    could not be judged counts as one that does not meet the criterion (never an optimistic rate)."""
    out = []
    n = len(rows) + failed
    for name, ok in (*CRITERIA, (ALL, meets_all)):
        k = sum(1 for r in rows if ok(r))
        lo, hi = wilson(k, n)
        out.append({'criterion': name, 'met': k, 'seeds': n, 'rate': k / n, 'wilson95': [lo, hi]})
    return out


def worst(rows: list[dict[str, Any]], name: str, count: int = 5) -> list[dict[str, Any]]:
    """The seeds outside the most criteria first, then those whose final position or heading
    error uses the largest share of its criterion's bound; each with the command that reruns
    it across the nodes to a bag."""
    def badness(r: dict[str, Any]) -> tuple[int, float]:
        use = max(r['final_position_error_m'] / POSITION_CRITERION_M,
                  r['final_heading_error_deg'] / HEADING_CRITERION_DEG)
        return (sum(1 for _, ok in CRITERIA if not ok(r)), use)
    picked = sorted(rows, key=badness, reverse=True)[:count]
    return [{'seed': r['seed'], 'outside': [c for c, ok in CRITERIA if not ok(r)],
             **{k: r[k] for k in METRICS}, 'rerun': rerun(name, r['seed'])} for r in picked]


def rerun(name: str, seed: int) -> str:
    return f'scripts/tugdp run --scenario {name} --seed {seed} --out runs/{Path(name).stem}-seed-{seed}'


def distribution(rows: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    out = {}
    for key in METRICS:
        v = np.array([r[key] for r in rows], dtype=float)
        out[key] = {'median': float(np.median(v)), 'p95': float(np.percentile(v, 95)), 'worst': float(v.max())}
    return out


def failures(rows: list[dict[str, Any]]) -> list[str]:
    return [f'seed {r["seed"]}: not {name}' for r in rows for name, ok in CRITERIA if not ok(r)]


def table(dist: dict[str, dict[str, float]], n: int, scenario_name: str) -> str:
    lines = [f'Monte Carlo: scenario `{scenario_name}`, seeds 1..{n}, in-process loop', '',
             '| metric | median | 95th percentile | worst |', '| --- | ---: | ---: | ---: |']
    for key, (label, unit) in METRICS.items():
        d = dist[key]
        lines.append(f'| {label} ({unit}) | {d["median"]:.4g} | {d["p95"]:.4g} | {d["worst"]:.4g} |')
    return '\n'.join(lines) + '\n'


def confidence_table(mc: dict[str, Any]) -> str:
    """The success rates with their 95 % Wilson intervals."""
    lines = [f'Success over {mc["seeds"]} seeds of `{mc["scenario"]}` (95 % Wilson interval):', '',
             '| criterion | seeds meeting it | rate | 95 % interval |', '| --- | ---: | ---: | ---: |']
    for r in mc['criteria']:
        lo, hi = r['wilson95']
        lines.append(f'| {r["criterion"]} | {r["met"]} of {r["seeds"]} | {100 * r["rate"]:.1f} % | '
                     f'{100 * lo:.1f} to {100 * hi:.1f} % |')
    return '\n'.join(lines) + '\n'


WORST_INTRO = ('The worst seeds (outside the most criteria first, then by the share of its bound the final position '
               'or heading error uses), each rerun across the nodes to a bag by its command:\n\n')


def worst_table(mc: dict[str, Any]) -> str:
    lines = ['| seed | outside | final position error (m) | final heading error (deg) | rerun to a bag |',
             '| ---: | --- | ---: | ---: | --- |']
    for w in mc['worst']:
        lines.append(f'| {w["seed"]} | {"; ".join(w["outside"]) or "none"} | {w["final_position_error_m"]:.4g} | '
                     f'{w["final_heading_error_deg"]:.4g} | `{w["rerun"]}` |')
    return '\n'.join(lines) + '\n'


def report(mc: dict[str, Any]) -> str:
    """The Markdown tables and the criteria verdict of a montecarlo.json."""
    md = table(mc['distribution'], mc['seeds'], mc['scenario'])
    if not mc['failures']:
        md += '\nEvery seed meets the closed-loop criteria (' + '; '.join(n for n, _ in CRITERIA) + ').\n'
    else:
        md += '\nOutside the criteria: ' + '; '.join(mc['failures']) + '\n'
    if 'criteria' in mc:
        md += '\n' + confidence_table(mc) + '\n' + WORST_INTRO + worst_table(mc)
    if mc.get('failed_tasks'):
        md += ('\nTasks that failed twice (counted above as seeds that meet no criterion): '
               + '; '.join(f'seed {f["seed"]}: {f["error"]}' for f in mc['failed_tasks']) + '\n')
    return md


THRESHOLDS = {'final_position_error_m': POSITION_CRITERION_M, 'final_heading_error_deg': HEADING_CRITERION_DEG,
              'max_tug_thrust_n': 0.5}  # the criteria's bounds, drawn on their histograms


def histogram(rows: list[dict[str, Any]], path: Path, title: str = '') -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    bins = max(10, min(60, int(2 * len(rows) ** (1 / 3))))  # Rice's rule, within 10..60
    for a, (key, (label, unit)) in zip(axes.flat, METRICS.items(), strict=True):
        a.hist([r[key] for r in rows], bins=bins, color='tab:blue', edgecolor='white')
        if key in THRESHOLDS:
            a.axvline(THRESHOLDS[key], color='tab:red', lw=1.2, ls='--', label='criterion')
            a.legend(loc='upper left', fontsize=8)
        a.set_xlabel(f'{label} ({unit})')
        a.set_ylabel('seeds')
        a.grid(alpha=0.3)
    fig.suptitle(title or f'Monte Carlo over {len(rows)} seeds')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summarise(name: str, rows: list[dict[str, Any]], failed: list[dict[str, Any]],
              outcome: sweep.Outcome | None = None) -> dict[str, Any]:
    """montecarlo.json: per-seed metrics, distribution, criteria with confidence, the worst seeds."""
    rows = sorted(rows, key=lambda r: r['seed'])
    mc: dict[str, Any] = {'scenario': name, 'seeds': len(rows) + len(failed), 'distribution': distribution(rows),
                          'runs': rows, 'failures': failures(rows), 'criteria': rates(rows, len(failed)),
                          'worst': worst(rows, name), 'failed_tasks': failed}
    if outcome is not None:
        walls = list(outcome.task_wall_s.values())
        mc['sweep'] = {'engine': outcome.engine, 'wall_s': outcome.wall_s, 'ran': outcome.ran,
                       'resumed': outcome.resumed, 'task_wall_s_median': float(np.median(walls)) if walls else None}
    return mc


# What a compact montecarlo.json keeps of each seed: the metrics of the distribution and
# every key the criteria read (docs/data/montecarlo_confidence.json, 1000 seeds a scenario)
COLUMNS = ('seed', *METRICS, 'min_tug_thrust_n', 'measurement_rms_position_error_m')


def compact(mc: dict[str, Any]) -> dict[str, Any]:
    """A montecarlo.json with its per-seed rows as columns of COLUMNS only."""
    out = {k: v for k, v in mc.items() if k != 'runs'}
    out['columns'] = list(COLUMNS)
    out['rows'] = [[r[c] for c in COLUMNS] for r in mc['runs']]
    return out


def expand(mc: dict[str, Any]) -> list[dict[str, Any]]:
    """The per-seed rows of a compact montecarlo.json."""
    return [dict(zip(mc['columns'], row, strict=True)) for row in mc['rows']]


def markdown(mc: dict[str, Any]) -> str:
    """The confidence table, the distribution and the worst seeds of a (compact) montecarlo.json."""
    return (confidence_table(mc) + '\n' + table(mc['distribution'], mc['seeds'], mc['scenario']) + '\n' +
            WORST_INTRO + worst_table(mc))


def user_stages(values: list[str]) -> dict[str, type[Stage[Any]]]:
    """{graph node: stage class} of --stage NODE=MODULE:CLASS values; ValueError naming a bad one."""
    from tugdp_sim.system import STAGES
    out: dict[str, type[Stage[Any]]] = {}
    for value in values:
        node, _, target = value.partition('=')
        module, _, name = target.partition(':')
        if node not in STAGES or not module or not name:
            raise ValueError(f'{value!r}: expected NODE=MODULE:CLASS, NODE one of {", ".join(STAGES)}')
        try:
            cls = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f'{value!r}: {exc}') from None
        if not (isinstance(cls, type) and issubclass(cls, Stage)) or cls.NAME != STAGES[node].NAME:
            raise ValueError(f'{value!r}: not a stage class (tugdp_core.stage.Stage) with NAME {STAGES[node].NAME!r}')
        out[node] = cls
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp montecarlo', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seeds', type=int, default=20, help='number of seeds, 1..N (default 20)')
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML file (default: paper)')
    ap.add_argument('--out', type=Path, default=Path('runs') / 'montecarlo', help='output directory')
    ap.add_argument('--address', help='a running Dask scheduler (tcp://HOST:8786); default: a local cluster')
    ap.add_argument('--workers', type=int, help='local worker processes (default: one per core)')
    ap.add_argument('--store', type=Path, help=f'the results store (default: OUT/{sweep.STORE_NAME})')
    ap.add_argument('--fresh', action='store_true', help='forget what the store holds of this sweep, start over')
    ap.add_argument('--stage', action='append', default=[], metavar='NODE=MODULE:CLASS',
                    help="a stage class of one's own in place of graph node NODE's (repeatable)")
    a = ap.parse_args(argv)
    if a.seeds < 1:
        print('tugdp montecarlo: --seeds must be >= 1', file=sys.stderr)
        return 2
    if a.workers is not None and a.workers < 1:
        print('tugdp montecarlo: --workers must be >= 1', file=sys.stderr)
        return 2
    try:
        sc = bundled.load(a.scenario)
    except scenario.ScenarioError as exc:
        print(f'tugdp montecarlo: {exc}', file=sys.stderr)
        return 2
    if float(sc['run.duration_s']) <= float(sc['run.transient_s']):
        print(f'tugdp montecarlo: --scenario {a.scenario}: run.duration_s ({sc["run.duration_s"]:g} s) ends '
              f'within run.transient_s ({sc["run.transient_s"]:g} s): the observer criterion cannot be judged',
              file=sys.stderr)
        return 2
    try:
        stages = user_stages(a.stage)
    except ValueError as exc:
        print(f'tugdp montecarlo: --stage {exc}', file=sys.stderr)
        return 2
    text = scenario.dump(sc)
    store = a.store or a.out / sweep.STORE_NAME
    tasks = [sweep.Task(key=str(s), args=(text, sc.name, s, *((stages,) if stages else ())), label=f'seed {s}')
             for s in range(1, a.seeds + 1)]
    fingerprint = sweep.fingerprint(text, *(f'{n}={c.__module__}:{c.__qualname__}' for n, c in stages.items()))
    try:
        a.out.mkdir(parents=True, exist_ok=True)
        # the task by its module's name, also when this file runs as __main__ (python -m): a cluster's
        # scheduler and workers unpickle it, and their __main__ is another
        task = importlib.import_module('tugdp_dev.montecarlo').one
        outcome = sweep.run(f'montecarlo {sc.name}', task, tasks, store, fingerprint,
                            address=a.address, workers=a.workers, fresh=a.fresh)
    except sweep.SweepError as exc:
        print(f'tugdp montecarlo: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'tugdp montecarlo: --out {a.out}: {exc.strerror or exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'tugdp montecarlo: interrupted; the finished seeds are in {store}: the same command resumes',
              file=sys.stderr)
        return 130
    failed = [{'seed': int(k), 'error': e} for k, e in sorted(outcome.failed.items(), key=lambda kv: int(kv[0]))]
    mc = summarise(a.scenario, list(outcome.results.values()), failed, outcome)
    md = report(mc)
    (a.out / 'montecarlo.json').write_text(json.dumps(mc, indent=2) + '\n')
    (a.out / 'montecarlo.md').write_text(md)
    histogram(mc['runs'], a.out / 'montecarlo_hist.png', f'Monte Carlo: {a.scenario}, {len(mc["runs"])} seeds')
    print(md)
    print(f'tugdp montecarlo: wrote {a.out}/montecarlo.json, montecarlo.md, montecarlo_hist.png '
          f'({outcome.ran} seeds run, {outcome.resumed} from {store}, {len(failed)} failed; {outcome.engine})',
          file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
