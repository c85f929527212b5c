"""`scripts/tugdp tune [--out DIR]`: the gain study behind the `dp-tuned` scenario.

A sweep of the SMC's surge/sway bandwidth (Lambda = G), the observer's injection gains
(K4, K3 = 0.1 K4) and the allocation preload, each a 1500 s in-process run of `dp-tuned` with
those values on the tuning seed; then the paper run, `dp-tuned`, and both with the SMC fed
the truth (the oracle) on seeds the tuning never saw. Writes tuning.json and the Pareto
figure (station-keeping error against thrust rate) to docs/data and docs/figures (or --out),
which docs/reproduction.md renders.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from multiprocessing import Pool
from pathlib import Path
from typing import Any

from tugdp_sim import bundled, closed_loop, metrics

ROOT = Path(__file__).resolve().parents[2]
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


def grid() -> list[dict[str, Any]]:
    """The swept values, as scenario changes of dp-tuned."""
    out = []
    for bw, k4, p in itertools.product(BANDWIDTHS, K4_SCALES, PRELOADS):
        yaw = max(bw, 0.5)  # the heading loop keeps dp-tuned's 0.5 /s unless the sweep goes above
        out.append({'smc__Lambda': [bw, bw, yaw], 'smc__G': [bw, bw, yaw],
                    'observer__K4': [k4 * g for g in K4_PAPER], 'observer__K3': [0.1 * k4 * g for g in K4_PAPER],
                    'allocation__preload_n': p})
    return out


def run_one(job: tuple[str, dict[str, Any], int, bool]) -> dict[str, Any]:
    name, changes, seed, oracle = job
    sc = bundled.load(name)
    if changes:
        sc = sc.with_values(**changes)
    run = closed_loop.simulate(sc, seed=seed, oracle=oracle)
    m = metrics.compute(run.series, run.scenario)
    return {'scenario': name, 'changes': changes, 'seed': seed, 'oracle': oracle, **{k: m[k] for k in KEYS}}


def study(workers: int = 2) -> dict[str, Any]:
    jobs = [('dp-tuned', ch, TUNING_SEED, False) for ch in grid()]
    jobs += [(name, {}, seed, oracle) for name in ('paper', 'dp-tuned') for seed in VALIDATION_SEEDS
             for oracle in (False, True)]
    with Pool(workers) as pool:
        rows = pool.map(run_one, jobs)
    sweep, compare = rows[:len(grid())], rows[len(grid()):]
    tuned = bundled.load('dp-tuned')
    chosen = {'bandwidth': tuned['smc.Lambda'][0], 'k4_scale': tuned['observer.K4'][0] / K4_PAPER[0],
              'preload_n': tuned['allocation.preload_n']}
    return {'tuning_seed': TUNING_SEED, 'validation_seeds': list(VALIDATION_SEEDS), 'bandwidths': list(BANDWIDTHS),
            'k4_scales': list(K4_SCALES), 'preloads': list(PRELOADS), 'chosen': chosen, 'sweep': sweep,
            'compare': compare}


def pareto(data: dict[str, Any], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8.5, 6))
    markers = {0.25: 'v', 1.0: 'o', 2.0: '^'}
    for p, color in zip(data['preloads'], ('tab:gray', 'tab:blue'), strict=True):
        for k4, mk in markers.items():
            rows = [r for r in data['sweep'] if r['changes']['allocation__preload_n'] == p
                    and abs(r['changes']['observer__K4'][0] / K4_PAPER[0] - k4) < 1e-9]
            ax.scatter([max(r['thrust_rate_rms_n_per_s']) for r in rows],
                       [r['station_keeping_rms_tracking_error_m'] for r in rows], marker=mk, color=color,
                       label=f'preload {p:g} N, K4 x{k4:g}')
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
                       facecolors='none', edgecolors='tab:red', lw=2, label='chosen: dp-tuned')
    ax.axvline(0.02, color='tab:red', ls='--', lw=0.8, label='target 0.02 N/s')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('largest tug thrust-rate RMS in station keeping (N/s)')
    ax.set_ylabel('RMS position error against the reference from t0 (m)')
    ax.set_title(f'Gain sweep of dp-tuned (seed {data["tuning_seed"]}); labels: surge/sway Lambda = G (1/s)')
    ax.grid(alpha=0.3, which='both')
    ax.legend(fontsize=8, loc='best')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp tune', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', type=Path, help='write tuning.json and pareto.png here (default: docs/data, docs/figures)')
    a = ap.parse_args(argv)
    data = study()
    data_dir = a.out or ROOT / 'docs' / 'data'
    fig_dir = a.out or ROOT / 'docs' / 'figures'
    data_dir.mkdir(parents=True, exist_ok=True)
    fig_dir.mkdir(parents=True, exist_ok=True)
    (data_dir / 'tuning.json').write_text(json.dumps(data, indent=2) + '\n')
    pareto(data, fig_dir / 'pareto.png')
    print(f'tugdp tune: wrote {data_dir / "tuning.json"} and {fig_dir / "pareto.png"}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
