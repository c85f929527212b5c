"""`scripts/tugdp observers [--seeds N] [--matched-seeds N] [--render-only | --tune | --front]`:
the observer comparison of docs/observers.md.

On dp-tuned's controller (its SMC gains fixed), on seeds from 1001 (never used for tuning):
the passive observer and the Kalman filter, each with and without the adaptive wave peak
estimate, in every sea of SEAS, beside the oracle (the same SMC on the true state). Each run is
a task of a resumable sweep (tugdp_analysis.sweep; runs/observers/sweep.sqlite). Writes the
per-seed rows to docs/data/observers.json and renders docs/observers.md and its figures from
that file alone (--render-only: no runs), so the docs test can check that docs and data agree.
--tune runs the observers' tuning (tugdp_dev.observer_tuning), --front what dp-tuned's
final-error targets cost (tugdp_dev.heading_front), each into its own data file.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import sweep
from tugdp_core import scenario
from tugdp_dev import checkout, heading_front, observer_tuning, tune
from tugdp_dev.montecarlo import CRITERIA, wilson
from tugdp_dev.observer_task import BAND, COLUMNS, FIRST_SEED, SEAS, VARIANTS, cell_scenario, dp_tuned_variant, one
from tugdp_sim import bundled

ROOT = checkout.ROOT
TUNING = ROOT / 'docs' / 'data' / 'observer_tuning.json'
FRONT = ROOT / 'docs' / 'data' / 'observer_front.json'


def tasks(seeds: int, matched_seeds: int) -> list[sweep.Task]:
    """Every cell's runs, seed by seed across the cells, so that a sweep stopped half-way leaves
    every cell with about as many seeds (the matched sea's observers and dp-tuned's own
    observer go on to matched_seeds)."""
    sizes: dict[tuple[str, str], int] = {}
    ours = dp_tuned_variant()
    for sea in SEAS:
        for variant in VARIANTS:
            # the adaptive estimate in the matched sea: the baseline of the mismatched ones
            big = sea == 'matched' and (not variant.endswith('adaptive') or variant == ours)
            sizes[sea, variant] = matched_seeds if big else seeds
    out = []
    for i in range(max(sizes.values())):
        for (sea, variant), n in sizes.items():
            if i < n:
                seed = FIRST_SEED + i
                out.append(sweep.Task(f'{sea}|{variant}|{seed}', (sea, variant, seed), f'{sea} {variant} seed {seed}'))
    return out


def gather(results: dict[str, Any], kept_figures: dict[str, Any] | None = None) -> dict[str, Any]:
    """docs/data/observers.json: per cell its rows as columns, the figure's data apart
    (kept_figures: a cell's figure carried over with its rows, where the runs hold fewer seeds'
    figures than it was drawn from)."""
    cells: dict[str, dict[str, Any]] = {}
    figures: dict[str, list[Any]] = {}
    for key in sorted(results, key=lambda k: (k.split('|')[0], k.split('|')[1], int(k.split('|')[2]))):
        sea, variant, _ = key.split('|')
        r = results[key]
        cell = cells.setdefault(f'{sea}|{variant}', {'sea': sea, 'variant': variant, 'rows': []})
        cell['rows'].append([r[c] for c in COLUMNS])
        if 'figure' in r:
            figures.setdefault(f'{sea}|{variant}', []).append(r['figure'])
    for cell in cells.values():  # each cell's seeds from FIRST_SEED without a gap (a sweep stopped mid-way)
        seeds = [r[0] for r in cell['rows']]
        n = next((i for i, s in enumerate(seeds) if s != FIRST_SEED + i), len(seeds))
        cell['rows'] = cell['rows'][:n]
    drawn = {k: mean_figure(v) for k, v in figures.items()}
    for k, fig in (kept_figures or {}).items():
        if k in cells and fig['seeds'] > drawn.get(k, {'seeds': 0})['seeds']:
            drawn[k] = fig
    return {'columns': list(COLUMNS), 'band': list(BAND), 'first_seed': FIRST_SEED, 'base': base(),
            'variant': dp_tuned_variant(), 'cells': cells, 'figures': dict(sorted(drawn.items()))}


def _row(result: Any) -> list[Any]:
    """A task's result as the data file holds its row (through JSON, as the store keeps it)."""
    row: list[Any] = json.loads(json.dumps(sweep.to_json([result[c] for c in COLUMNS]), allow_nan=False))
    return row


def carried(prior: dict[str, Any] | None, witnessed: dict[str, Any]) -> tuple[dict[str, Any], str]:
    """The committed data's runs as task results, cell by cell, where they are what this code
    computes: a cell's first seed, run again (`witnessed`: key -> result), must give its committed
    row to the bit, and the data must be of dp-tuned as it is. A sweep's store does not outlive
    its machine; this lets the comparison grow across machines from the data it committed, and a
    change to one observer rerun only its cells. Returns the results (key -> result, without
    figures) and why cells were not carried, if any were not."""
    if prior is None:
        return {}, ''
    if prior.get('columns') != list(COLUMNS) or prior.get('base') != base() \
            or prior.get('variant') != dp_tuned_variant() or prior.get('first_seed') != FIRST_SEED:
        return {}, 'it is of other columns, seeds or dp-tuned knobs'
    out: dict[str, Any] = {}
    why: list[str] = []
    for cell_key, cell in prior['cells'].items():
        if not cell['rows']:
            continue
        witness = f'{cell_key}|{FIRST_SEED}'
        if witness not in witnessed:
            why.append(f'{witness} was not run again')
        elif _row(witnessed[witness]) != cell['rows'][0]:
            why.append(f'{witness} runs to another row with this code')
        else:
            for row in cell['rows']:
                out[f'{cell_key}|{row[0]}'] = dict(zip(COLUMNS, row, strict=True))
    return out, '; '.join(why)


BASE_KEYS = ('smc.Lambda', 'smc.G', 'allocation.preload_n', 'observer.K4', 'observer.K3', 'observer.zeta_n',
             'observer.q_scale', 'observer.q_bias_scale', 'observer.r_scale')


def base() -> dict[str, Any]:
    """What the runs share of dp-tuned: its SMC, preload and each observer's own knobs."""
    sc = bundled.load('dp-tuned')
    return {k: sc[k] for k in BASE_KEYS}


def mean_figure(figs: list[dict[str, Any]]) -> dict[str, Any]:
    """The spectra averaged over seeds; the bias track of the first seed."""
    out = {'omega': figs[0]['omega'], 'seeds': len(figs)}
    for k in ('psd_north', 'psd_heading'):
        out[k] = np.mean([f[k] for f in figs], axis=0).tolist()
    out.update({k: figs[0][k] for k in ('t', 'b', 'b_hat')})
    return out


# ---- the document -------------------------------------------------------------------------

def stats(cell: dict[str, Any], columns: list[str]) -> dict[str, Any]:
    """Medians, the estimate's 95th percentile and each criterion's rate with its interval."""
    rows = [dict(zip(columns, r, strict=True)) for r in cell['rows']]
    n = len(rows)
    out: dict[str, Any] = {'n': n}
    for c in columns[1:]:
        if c.startswith('criterion_'):
            continue
        vals = [r[c] for r in rows if r[c] is not None]
        if c.startswith('omega_ratio'):  # per DOF: the error |omega_hat / peak - 1| of every DOF and seed
            err = np.abs(np.array(vals, dtype=float) - 1.0) if vals else np.zeros(0)
            out[c] = (float(np.median(err)), float(np.percentile(err, 95)),
                      float(np.median(np.array(vals) - 1.0))) if err.size else None
            continue
        out[c] = float(np.median(vals)) if vals else None
    for i in range(len(CRITERIA)):
        k = sum(1 for r in rows if r[f'criterion_{i}'])
        out[f'criterion_{i}'] = (k, wilson(k, n))
    k_all = sum(1 for r in rows if all(r[f'criterion_{i}'] for i in range(len(CRITERIA))))
    out['all'] = (k_all, wilson(k_all, n))
    return out


def _f(x: float | None, fmt: str) -> str:
    return '—' if x is None else format(x, fmt)


def _mm(x: float | None) -> float | None:
    return None if x is None else 1000.0 * x


def _rate(kw: tuple[int, tuple[float, float]], n: int) -> str:
    k, (lo, hi) = kw
    return f'{100.0 * k / n:.1f} % ({100.0 * lo:.1f}–{100.0 * hi:.1f})'


def table(data: dict[str, Any], sea: str) -> str:
    cols = data['columns']
    lines = ['| observer | seeds | LF position error RMS (mm) | heading error RMS (deg) | bias RMS error ratio | '
             'wave-band share, position / heading | largest tug thrust-rate RMS (N/s) | its HF share | final position '
             'error (mm) | final heading error (deg) | wave peak error at 300 s: median / 95th pct (signed median) |',
             '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |']
    crit = ['| observer | ' + ' | '.join(name for name, _ in CRITERIA) + ' | all four |',
            '| --- |' + ' ---: |' * (len(CRITERIA) + 1)]
    for variant in VARIANTS:
        cell = data['cells'].get(f'{sea}|{variant}')
        if cell is None:
            continue
        s = stats(cell, cols)
        adaptive = variant.endswith('adaptive')
        o = s['omega_ratio_at_300s']
        omega = f'{o[0]:.1%} / {o[1]:.1%} ({o[2]:+.1%})' if adaptive and o else '—'
        lines.append(
            f"| {variant} | {s['n']} | {_f(_mm(s['observer_rms_position_error_m']), '.2f')} | "
            f"{_f(s['observer_rms_heading_error_deg'], '.3f')} | {_f(s['bias_rms_error_rel'], '.2f')} | "
            f"{_f(s['wave_share_position'], '.2f')} / {_f(s['wave_share_heading'], '.2f')} | "
            f"{s['thrust_rate_max_n_per_s']:.4f} | {s['thrust_hf_share_max']:.2f} | "
            f"{1000.0 * s['final_position_error_m']:.2f} | {s['final_heading_error_deg']:.3f} | {omega} |")
        crit.append(f'| {variant} | ' + ' | '.join(_rate(s[f'criterion_{i}'], s['n']) for i in range(len(CRITERIA)))
                    + f" | {_rate(s['all'], s['n'])} |")
    return '\n'.join(lines) + '\n\nCriteria met, with the 95 % Wilson interval:\n\n' + '\n'.join(crit) + '\n'


SEA_TEXT = {
    'matched': "dp-tuned's sea: the second-order wave model of eq. (9) at 0.8976 rad/s, the observers' own",
    'sea-slow': 'a second-order sea at 0.6 rad/s in every DOF (its RMS kept), the observers told 0.8976 rad/s',
    'sea-fast': 'a second-order sea at 1.2 rad/s in every DOF (its RMS kept), the observers told 0.8976 rad/s',
    'sea-jonswap': 'a JONSWAP sea (Hs 0.12 m, Tp 7 s, gamma 3.3) as 200 seeded components per DOF',
    'model-mismatch': "the observers' M 20 % below the ship's and D 20 % above",
    'gnss-outage': "gnss-outage's fault on dp-tuned: no GNSS position from 800 s to 860 s",
    'gnss-outliers': "gnss-outliers' fault on dp-tuned: GNSS fixes thrown off by 1 m at random",
}


def render(data: dict[str, Any], figures_dir: Path, tuning: dict[str, Any] | None = None,
           front: dict[str, Any] | None = None) -> str:
    """docs/observers.md from the data alone (the comparison's, the tuning's and the front's)."""
    lo, hi = data['band']
    b = data['base']
    knobs = (f"SMC Lambda = G = {b['smc.Lambda']}, preload {b['allocation.preload_n']:g} N; passive K4 = "
             f"{b['observer.K4']}, K3 = {b['observer.K3']}, zeta_n = {b['observer.zeta_n']}; Kalman q_scale "
             f"{b['observer.q_scale']:g}, q_bias_scale {b['observer.q_bias_scale']:g}, "
             f"r_scale {b['observer.r_scale']:g}")
    parts = [HEAD.format(first=data['first_seed'], lo=lo, hi=hi, knobs=knobs), findings(data)]
    if front is not None:
        parts.append(heading_front.render(front))
    if tuning is not None:
        parts.append(tuning_text(tuning))
    for sea in SEAS:
        if not any(k.startswith(f'{sea}|') for k in data['cells']):
            continue
        parts.append(f'## {sea}\n\n{SEA_TEXT[sea]}.\n\n' + table(data, sea))
    draw(data, figures_dir)
    parts.append(FIGURES)
    return '\n'.join(parts)


def _ratio(a: float | None, b: float | None) -> str:
    return '—' if a is None or b is None else f'{a / b:.2f}'


def findings(data: dict[str, Any]) -> str:
    """The headline numbers, from the data: what each observer asks of the tugs against the
    oracle, in each sea, and what the adaptive estimate changes."""
    cols = data['columns']

    def med(sea: str, variant: str, col: str) -> float | None:
        cell = data['cells'].get(f'{sea}|{variant}')
        return None if cell is None else stats(cell, cols)[col]

    n = {k: len(c['rows']) for k, c in data['cells'].items()}
    lines = ['## Findings', '',
             f"Seeds per cell: {min(n.values())} to {max(n.values())} (the comparison's design: 1000 per observer "
             'in the matched sea, 200 per cell elsewhere; `scripts/tugdp observers` resumes its sweep towards it, '
             'carrying over a cell\'s committed runs when its first seed runs again to its committed row).',
             '', '| sea | oracle (N/s) | passive / oracle | kalman / oracle | passive adaptive / passive | '
             'kalman adaptive / kalman |', '| --- | ---: | ---: | ---: | ---: | ---: |']
    for sea in SEAS:
        rate = {v: med(sea, v, 'thrust_rate_max_n_per_s') for v in VARIANTS}
        if rate['oracle'] is None or rate['passive'] is None or rate['kalman'] is None:
            continue
        cells = (_ratio(rate['passive'], rate['oracle']), _ratio(rate['kalman'], rate['oracle']),
                 _ratio(rate['passive adaptive'], rate['passive']), _ratio(rate['kalman adaptive'], rate['kalman']))
        lines.append(f"| {sea} | {rate['oracle']:.4f} | " + ' | '.join(cells) + ' |')
    lines += ['', 'The largest tug thrust-rate RMS in station keeping (median over seeds): what the estimate costs '
              'the tugs, as multiples of the oracle\'s, and what the adaptive estimate changes.', '']
    return '\n'.join(lines) + targets(data)


TARGET_RATE_N_PER_S = observer_tuning.THRUST_RATE_TARGET  # N/s, and at most 2x the oracle's
TARGET_FINAL = observer_tuning.FINAL_TARGET  # median final position (m) and heading (deg) error
TARGET_ALL = observer_tuning.ALL_TARGET  # all four criteria on at least this many seeds of this many
TARGET_MISMATCH_RATIO = 1.5  # adaptive, mismatched sea, against the same observer in the matched sea
TARGET_OMEGA = 0.05  # the wave peak estimate's median error at 300 s
MISMATCHED = ('sea-slow', 'sea-fast', 'sea-jonswap', 'model-mismatch')


def _mark(ok: bool) -> str:
    return 'met' if ok else '**missed**'


def targets(data: dict[str, Any]) -> str:
    """dp-tuned's observer against the comparison's targets, each with its verdict from the data."""
    cols, ours = data['columns'], data['variant']
    cell, oracle = data['cells'].get(f'matched|{ours}'), data['cells'].get('matched|oracle')
    if cell is None or oracle is None:
        return ''
    s, o = stats(cell, cols), stats(oracle, cols)
    n, (k, (lo, hi)) = s['n'], s['all']
    rate, floor = s['thrust_rate_max_n_per_s'], o['thrust_rate_max_n_per_s']
    pos, hdg = s['final_position_error_m'], s['final_heading_error_deg']
    need = TARGET_ALL[0] / TARGET_ALL[1]
    lines = ['### Targets', '', f"`dp-tuned`'s observer ({ours}) in the matched sea over {n} seeds, and the adaptive "
             'estimate in the mismatched seas:', '',
             '| target | measured | verdict |', '| --- | --- | --- |',
             f'| largest tug thrust-rate RMS <= {TARGET_RATE_N_PER_S} N/s and <= 2x the oracle\'s (median) | '
             f'{rate:.4f} N/s, {rate / floor:.2f}x the oracle\'s {floor:.4f} | '
             f'{_mark(rate <= TARGET_RATE_N_PER_S and rate <= 2.0 * floor)} |',
             f'| final error <= {1000 * TARGET_FINAL[0]:g} mm and {TARGET_FINAL[1]:g} deg (median) | '
             f'{1000 * pos:.2f} mm, {hdg:.3f} deg | {_mark(pos <= TARGET_FINAL[0] and hdg <= TARGET_FINAL[1])} |',
             f'| all four criteria on >= {TARGET_ALL[0]} of {TARGET_ALL[1]} seeds | {k} of {n} '
             f'({100 * k / n:.1f} %, Wilson 95 % {100 * lo:.1f}–{100 * hi:.1f} %) | '
             + (_mark(lo >= need) if n >= TARGET_ALL[1] else f'{_mark(k / n >= need)} in rate; '
                f'{n} of {TARGET_ALL[1]} seeds run') + ' |']
    for variant in ('passive adaptive', 'kalman adaptive'):
        base = data['cells'].get(f'matched|{variant}')
        if base is None:
            continue
        b = stats(base, cols)['thrust_rate_max_n_per_s']
        ratios, omegas = [], []
        for sea in MISMATCHED:
            c = data['cells'].get(f'{sea}|{variant}')
            if c is None:
                continue
            st = stats(c, cols)
            ratios.append((sea, st['thrust_rate_max_n_per_s'] / b))
            if st['omega_ratio_at_300s'] is not None:
                omegas.append((sea, st['omega_ratio_at_300s']))
        if ratios:
            worst = max(ratios, key=lambda r: r[1])
            lines.append(f'| {variant}: thrust rate in a mismatched sea within {TARGET_MISMATCH_RATIO}x the matched '
                         f"sea's | at most {worst[1]:.2f}x ({worst[0]}) | {_mark(worst[1] <= TARGET_MISMATCH_RATIO)} |")
        if omegas:
            worst_o = max(omegas, key=lambda r: r[1][0])
            p95 = max(o[1][1] for o in omegas)
            lines.append(f'| {variant}: wave peak estimate within {TARGET_OMEGA:.0%} by 300 s (median) | at most '
                         f'{worst_o[1][0]:.1%} ({worst_o[0]}); 95th percentile at most {p95:.1%} | '
                         f'{_mark(worst_o[1][0] <= TARGET_OMEGA)} |')
    return '\n'.join(lines) + '\n'


TUNING_TEXT = """## Tuning

Each observer's own knobs got the same Optuna study (`scripts/tugdp observers --tune`, the kind
of `scripts/tugdp tune`): {trials} trials each ({stated}, then {sampled} from a TPE sampler in
seeded batches of {batch}), 1500 s runs of `dp-tuned` on the tuning seed {seed} with its preload,
its SMC as the gain study of docs/reproduction.md left it (Lambda = G = {base_smc} 1/s) and the
adaptive wave peak estimate on. Objectives: the RMS position error
against the reference and the largest tug thrust-rate RMS in station keeping. Constraints (the
targets' medians): {constraints}. The chosen point: the least error on the front at most {rate:g}
N/s (the target 0.0025 N/s less 20 % for unseen seeds), else the quietest point of the front.
`r_scale` is not searched: scaling Q and R together leaves the Kalman gain unchanged.

| observer | knob | search space | as stated | chosen |
| --- | --- | --- | ---: | ---: |
{rows}

| observer | trials (feasible) | front | chosen trial | its error (mm) | its thrust rate (N/s) | as stated: \
error (mm), rate (N/s) |
| --- | ---: | ---: | ---: | ---: | ---: | ---: |
{results}

Then the SMC's yaw loop (Lambda = G in yaw; surge and sway stay at {bw:g} 1/s) with the chosen
Kalman filter on the same seed: the stiffest whose thrust rate is at most {rate:g} N/s within
the constraints is dp-tuned's ({yaw:g} 1/s; it was 0.5). The observers above were tuned with
yaw at 0.5, as the gain study of docs/reproduction.md left it.

| yaw Lambda = G (1/s) | thrust rate (N/s) | oracle's (N/s) | final position (mm) | final heading (deg) | \
within the constraints |
| ---: | ---: | ---: | ---: | ---: | --- |
{yaw_rows}
"""


def tuning_text(tuning: dict[str, Any]) -> str:
    rows, results = [], []
    any_st = next(iter(tuning['studies'].values()))
    for observer, st in tuning['studies'].items():
        for k, (lo, hi, log) in st['space'].items():
            rows.append(f"| {observer} | `{k}` | {lo:g} to {hi:g}{', log' if log else ''} | {st['stated'][k]:g} | "
                        f"{st['params'][k]:.3g} |")
        by = {t['number']: t for t in st['trials']}
        c, first = by[st['chosen']], by[0]
        results.append(f"| {observer} | {len(st['trials'])} ({sum(t['feasible'] for t in st['trials'])}) | "
                       f"{len(st['front'])} | {st['chosen']} | {1000.0 * c['values'][0]:.2f} | {c['values'][1]:.4f} | "
                       f"{1000.0 * first['values'][0]:.2f}, {first['values'][1]:.4f} |")
    cons = ', '.join(f'{metric} <= {bound:g}' for metric, bound in tuning['constraints'].values())
    cfg = any_st['config']
    ys = tuning['yaw_scan']
    yaw_rows = [f"| {r['yaw']:g} | {r['values'][1]:.4f} | {r['oracle_values'][1]:.4f} | "
                f"{1000.0 * r['final_position_error_m']:.2f} | {r['final_heading_error_deg']:.3f} | "
                f"{'yes' if r['feasible'] else 'no'} |" for r in ys['grid']]
    base_smc = ', '.join(f'{x:g}' for x in tuning['base']['smc__Lambda'])
    return TUNING_TEXT.format(base_smc=base_smc, bw=ys['changes']['smc__Lambda'][0], yaw=ys['chosen'],
                              yaw_rows='\n'.join(yaw_rows), trials=1 + cfg['trials'],
                              stated='the knobs as stated first', sampled=cfg['trials'], batch=cfg['batch'],
                              seed=tuning['tuning_seed'], constraints=cons, rate=tuning['choice_rate_n_per_s'],
                              rows='\n'.join(rows), results='\n'.join(results))


def draw(data: dict[str, Any], out: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    lo, hi = data['band']
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for col, sea in enumerate(('matched', 'sea-jonswap')):
        for variant in ('passive', 'kalman'):
            f = data['figures'].get(f'{sea}|{variant}')
            if f is None:
                continue
            axes[0][col].loglog(f['omega'], f['psd_north'], label=f"{variant} ({f['seeds']} seeds)")
            axes[1][col].loglog(f['omega'], f['psd_heading'], label=variant)
        peak = 0.8976
        for row in (0, 1):
            axes[row][col].axvspan(lo * peak, hi * peak, color='0.9', label='wave band' if row == 0 else None)
            axes[row][col].grid(alpha=0.3, which='both')
        axes[0][col].set_title(sea)
        axes[0][col].set_ylabel('north error PSD (m² s/rad)')
        axes[1][col].set_ylabel('heading error PSD (rad² s/rad)')
        axes[1][col].set_xlabel('ω (rad/s)')
        axes[0][col].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'observers_spectra.png', dpi=100)
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for variant in ('passive', 'kalman'):
        f = data['figures'].get(f'matched|{variant}')
        if f is None:
            continue
        b, bh = np.array(f['b']), np.array(f['b_hat'])
        for i, name in enumerate(('north (N)', 'east (N)', 'yaw (N m)')):
            if variant == 'passive':
                axes[i].plot(f['t'], b[:, i], 'k', label='bias b (truth)')
            axes[i].plot(f['t'], bh[:, i], label=f'b_hat, {variant}')
            axes[i].set_ylabel(name)
            axes[i].grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel('t (s)')
    fig.suptitle(f"bias tracking in the matched sea, seed {data['first_seed']}")
    fig.tight_layout()
    fig.savefig(out / 'observers_bias.png', dpi=100)
    plt.close(fig)


HEAD = """# Observers compared

<!-- generated by `scripts/tugdp observers` from docs/data/observers.json: do not edit -->

The paper's passive observer (Fossen and Strand 1999) beside an extended Kalman filter with the
same wave and bias models (`observer.kind: kalman`), each with and without the adaptive
estimate of the wave peak frequency (`observer.adapt_omega`), and the oracle: the same SMC on
the true state, the floor of what any estimate can give. Every run is `dp-tuned`'s berthing
with its SMC gains and each observer's knobs as they are ({knobs}; the Tuning section says how
they were chosen), on seeds from {first} on (never used for tuning).

- **Estimate errors**, from the end of the transient: the LF position error RMS (north and east),
  the heading error RMS, the bias estimate's RMS error over the bias's RMS.
- **Wave-band share**: the share of the estimate error's variance at frequencies from {lo} to {hi}
  times the sea's peak frequency: how much wave motion leaks into the LF estimate.
- **Tugs**: the largest tug thrust-rate RMS in station keeping and that tug's share of variance
  above the HF band (`analysis.hf_band_rad_s`).
- **Wave peak error at 300 s**: |omega_hat / omega_peak - 1| over every DOF and seed: its median,
  95th percentile and the median of the signed error (its bias).
- Every figure is a median over the seeds; the criteria are the berthing's four (those of
  `scripts/tugdp montecarlo`: final position and heading, the tugs' bounds, the observer's
  error against the measurement's) with the 95 % Wilson interval of their rate.
"""

FIGURES = """## Figures

![Spectra of the estimate errors](figures/observers_spectra.png)

The north and heading estimate errors' spectra (Welch, averaged over seeds) in the matched and
the JONSWAP seas, the wave band shaded.

![Bias tracking](figures/observers_bias.png)

The bias and each observer's estimate of it in the matched sea on one seed.
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp observers', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seeds', type=int, default=200, help='seeds per cell of the mismatched seas (default 200)')
    ap.add_argument('--matched-seeds', type=int, default=1000, help='seeds per observer in the matched sea')
    ap.add_argument('--sea', action='append', choices=list(SEAS), help='only these seas (repeatable)')
    ap.add_argument('--data', type=Path, default=ROOT / 'docs' / 'data' / 'observers.json')
    ap.add_argument('--doc', type=Path, default=ROOT / 'docs' / 'observers.md')
    ap.add_argument('--store', type=Path, default=Path('runs') / 'observers' / sweep.STORE_NAME)
    ap.add_argument('--workers', type=int, help='local worker processes (default: one per core)')
    ap.add_argument('--render-only', action='store_true', help='render the docs from the data, no runs')
    ap.add_argument('--collect', action='store_true',
                    help='write the data from the runs the store holds (a sweep stopped half-way), no runs')
    ap.add_argument('--tune', action='store_true',
                    help='run the observers\' tuning studies (tugdp_dev.observer_tuning) into '
                         'docs/data/observer_tuning.json instead of the comparison')
    ap.add_argument('--trials', type=int, default=observer_tuning.STUDY['trials'],
                    help=f'--tune: sampled trials per observer (default {observer_tuning.STUDY["trials"]})')
    ap.add_argument('--front', action='store_true',
                    help='run what the final-error targets cost (tugdp_dev.heading_front) into '
                         'docs/data/observer_front.json instead of the comparison')
    ap.add_argument('--fresh', action='store_true', help='forget the stored runs (and studies), start over')
    a = ap.parse_args(argv)
    if a.front:
        try:
            found_front = heading_front.study(a.store.parent / 'front' / sweep.STORE_NAME, a.workers, a.fresh)
        except sweep.SweepError as exc:
            print(f'tugdp observers: {exc}', file=sys.stderr)
            return 2
        FRONT.write_text(json.dumps(found_front, indent=1, allow_nan=False) + '\n')
        a.render_only = True
    if a.tune:
        try:
            found = observer_tuning.study(a.store.parent / 'tuning', a.trials, a.fresh, a.workers)
        except (tune.TuneError, sweep.SweepError) as exc:
            print(f'tugdp observers: {exc}', file=sys.stderr)
            return 2
        TUNING.write_text(json.dumps(found, indent=1, allow_nan=False) + '\n')
        for observer, st in found['studies'].items():
            print(f"tugdp observers: {observer}: trial {st['chosen']} {st['params']}", file=sys.stderr)
        return 0
    if not a.render_only:
        todo = [t for t in tasks(a.seeds, a.matched_seeds) if not a.sea or t.args[0] in a.sea]
        inputs = sweep.fingerprint([scenario.dump(cell_scenario(sea, v)) for sea in SEAS for v in VARIANTS], COLUMNS)
        held = sweep.with_code(inputs, one)  # the code as the sweep starts (its result, whatever is edited meanwhile)
        prior = json.loads(a.data.read_text()) if a.data.exists() and not a.fresh else None
        # the committed runs carried over: first every cell's first seed again, to check them
        cells = prior['cells'] if prior is not None else {}
        witnesses = [t for t in todo if t.args[2] == FIRST_SEED and f'{t.args[0]}|{t.args[1]}' in cells]
        outcome = sweep.run('observers', one, witnesses if not a.collect else [], a.store, inputs,
                            workers=a.workers, fresh=a.fresh and not a.collect)
        kept, why = carried(prior, sweep.Store(a.store, 'observers', held).done())
        if why:
            print(f'tugdp observers: {a.data}\'s cells not carried over: {why}', file=sys.stderr)
        if kept:
            print(f'tugdp observers: {len(kept)} runs carried over from {a.data}', file=sys.stderr)
        if not outcome.failed:
            outcome = sweep.run('observers', one, [t for t in todo if t.key not in kept] if not a.collect else [],
                                a.store, inputs, workers=a.workers)
        if outcome.failed:
            print(f'tugdp observers: {len(outcome.failed)} runs failed: {sorted(outcome.failed)[:5]}', file=sys.stderr)
            return 1
        # every result the store holds (also other seas' than --sea's), for the data file
        done = {**kept, **sweep.Store(a.store, 'observers', held).done()}
        a.data.parent.mkdir(parents=True, exist_ok=True)
        carried_cells = {k.rsplit('|', 1)[0] for k in kept}
        figures = {k: f for k, f in prior['figures'].items() if k in carried_cells} if prior is not None else None
        a.data.write_text(json.dumps(gather(done, figures), allow_nan=False) + '\n')
    data = json.loads(a.data.read_text())
    tuning = json.loads(TUNING.read_text()) if TUNING.exists() else None
    front = json.loads(FRONT.read_text()) if FRONT.exists() else None
    a.doc.write_text(render(data, a.doc.parent / 'figures', tuning, front))
    print(f'tugdp observers: {a.doc} from {a.data} ({sum(len(c["rows"]) for c in data["cells"].values())} runs)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
