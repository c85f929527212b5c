"""`scripts/tugdp docs [--render-only]`: regenerate docs/reproduction.md and its figures and data.

Runs, on this machine: the default `paper` run across the real nodes (its summary and
figures), the four combinations of the two options (thrust-aware reference, bias
feedforward) in-process, the Monte Carlo over seeds 1..20, and the gain study of `dp-tuned`
(tugdp_dev.tune); writes docs/data/*.json and
renders the document from them with templates/reproduction.md.j2. Every number in it is read
from that data or from the scenario (with its key and source), and every claim on the results
is a condition on the data; tests/test_docs.py recomputes some numbers and re-renders the doc.
--render-only renders the document from the committed docs/data/*.json and runs nothing.
--confidence N also recomputes the Monte Carlo with confidence (CONFIDENCE_SCENARIOS over
seeds 1..N on the sweep layer: about 45 min for 1000 seeds each on 2 cores) into
docs/data/montecarlo_confidence.json; without it that file is kept as it is.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict

import jinja2
import numpy as np

from tugdp_control import build as control_build
from tugdp_control import margins
from tugdp_core import build as core_build
from tugdp_core import graph, scenario
from tugdp_core.maths import R, ssa_array
from tugdp_core.tugs import attainable_extremes
from tugdp_dev import checkout, montecarlo, tune
from tugdp_sim import bundled, closed_loop, metrics

ROOT = checkout.ROOT
DOCS = ROOT / 'docs'
DATA = DOCS / 'data'
TEMPLATES = Path(__file__).resolve().parent / 'templates'
CONFIDENCE = DATA / 'montecarlo_confidence.json'  # the Monte Carlo with confidence (scripts/tugdp docs --confidence)
CONFIDENCE_SCENARIOS = ('paper', 'dp-tuned')
DATA_FILES = ('default_run_summary', 'montecarlo', 'options', 'feasibility', 'outside_criteria', 'tuning')
# metric key, label ({end} is the run's end time), unit: one row each of the default run's table
SUMMARY_ROWS = (
    ('final_position_error_m', 'final position error at {end} s', 'm'),
    ('final_heading_error_deg', 'final heading error at {end} s', 'deg'),
    ('max_tracking_error_m', 'max tracking error (position vs reference)', 'm'),
    ('rms_tracking_error_m', 'RMS tracking error', 'm'),
    ('min_tug_thrust_n', 'min tug thrust', 'N'),
    ('max_tug_thrust_n', 'max tug thrust', 'N'),
    ('tug_saturation_fraction', 'steps with a tug at f_max', '-'),
    ('observer_rms_position_error_m', 'observer RMS position error (after the transient)', 'm'),
    ('measurement_rms_position_error_m', 'GNSS RMS position error vs low-frequency truth', 'm'),
    ('observer_rms_heading_error_deg', 'observer RMS heading error', 'deg'),
    ('bias_rms_error_rel', 'RMS bias estimate error over RMS bias (after the transient)', '-'),
)
VARIANTS = ((False, False), (True, False), (False, True), (True, True))
VARIANT_KEYS = ('max_tracking_error_m', 'rms_tracking_error_m', 'tug_saturation_fraction',
                'final_position_error_m', 'final_heading_error_deg')
DOF = ('surge', 'sway', 'yaw')
# A DOF's SMC gains: error poles lambda and g, g_eff (rad/s), kp (N/m), kd (N s/m), the loop's
# crossover (rad/s), phase margin (deg) and delay margin (s) with the tugs' lag; see loop_gains
LoopGain = TypedDict('LoopGain', {'dof': str, 'lambda': float, 'g': float, 'g_eff': float, 'kp': float, 'kd': float,
                                  'crossover': float, 'pm_deg': float, 'delay_margin_s': float})
WORDS = ('zero', 'one', 'two', 'three', 'four', 'five', 'six', 'seven', 'eight', 'nine', 'ten')


# --- formatting, shared with reliability.py ---------------------------------------------

def fmt(v: float | None) -> str:
    return 'n/a' if v is None else f'{v:.4g}'


def mm(v: float | None) -> str:
    return 'n/a' if v is None else f'{1000 * v:.1f} mm'


def fixed(v: float | None, digits: int = 1) -> str:
    return 'n/a' if v is None else f'{v:.{digits}f}'


def words(n: int) -> str:
    return WORDS[n] if 0 <= n < len(WORDS) else str(n)


def num(x: float | str) -> str:
    """A scenario number as written: 0.1, 45, 0.015, 1e-05 (a name, as it is: tug_1)."""
    if isinstance(x, bool):
        return json.dumps(x)
    if isinstance(x, str):
        return x
    return str(x) if isinstance(x, int) else f'{x:g}'


def show(v: Any, collapse: bool = False) -> str:  # v: a scenario value (untyped YAML)
    """A scenario value: a number, a tuple (a, b, c) (one number if `collapse` and all equal), a matrix."""
    if isinstance(v, (list, tuple)):
        if v and isinstance(v[0], (list, tuple)):
            return '[' + ', '.join('[' + ', '.join(num(x) for x in row) + ']' for row in v) + ']'
        if collapse and v and all(x == v[0] for x in v):
            return num(v[0])
        return '(' + ', '.join(num(x) for x in v) + ')'
    return num(v)


def plus_minus(values: list[float], unit: str) -> str:
    """Angles as +-a where both signs occur: [45, -45, 135, -135] -> '+-45 deg and +-135 deg'."""
    parts: list[str] = []
    for x in values:
        p = f'+-{num(abs(x))} {unit}' if -x in values and x != 0 else f'{num(x)} {unit}'
        if p not in parts:
            parts.append(p)
    return parts[0] if len(parts) == 1 else ', '.join(parts[:-1]) + ' and ' + parts[-1]


@dataclass(frozen=True)
class Quote:
    """Scenario values in the docs, each with its key and source: p('sensors.gyro_sigma_deg', 'deg')
    -> '0.1 deg (`sensors.gyro_sigma_deg`, ours)'."""

    sc: scenario.Scenario

    def __getitem__(self, key: str) -> Any:
        return self.sc[key]

    def value(self, key: str, collapse: bool = False) -> str:
        return show(self.sc[key], collapse)

    def src(self, key: str) -> str:
        return f'`{key}`, {self.sc.leaves[key].source}'

    def reason(self, key: str) -> str:
        return self.sc.leaves[key].reason

    def __call__(self, key: str, unit: str = '', collapse: bool = False) -> str:
        return f'{self.value(key, collapse)}{" " + unit if unit else ""} ({self.src(key)})'

    def kv(self, key: str, unit: str = '', collapse: bool = False) -> str:
        """For use inside parentheses: '`run.transient_s` = 200 s, ours'."""
        return f'`{key}` = {self.value(key, collapse)}{" " + unit if unit else ""}, {self.sc.leaves[key].source}'


def criterion(name_start: str) -> tuple[str, Callable[[dict[str, Any]], bool]]:
    """The closed-loop criterion of montecarlo.CRITERIA whose name starts so."""
    (found,) = [c for c in montecarlo.CRITERIA if c[0].startswith(name_start)]
    return found


def failed(row: dict[str, Any], names: list[str] | None = None) -> list[str]:
    """Names of the closed-loop criteria (all, or those named) a run's metrics do not meet."""
    return [name for name, ok in montecarlo.CRITERIA if (names is None or name in names) and not ok(row)]


def arrival() -> list[str]:
    """The criteria of ending at B: final position and heading."""
    return [criterion('final position error')[0], criterion('final heading error')[0]]


def environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, trim_blocks=True, lstrip_blocks=True)
    env.filters.update(g4=fmt, mm=mm, fixed=fixed, words=words, num=num, show=show, plus_minus=plus_minus,
                       cell=lambda v: json.dumps(v).replace('|', '/'))
    env.globals.update(zip=zip, failed=failed, criteria=[name for name, _ in montecarlo.CRITERIA], arrival=arrival())
    return env


class StaleData(ValueError):
    """docs/data no longer matches the scenario it was run with: run the tool again."""


def expect(what: str, data: object, scenario_value: object) -> None:
    if np.any(np.asarray(data, dtype=float) != np.asarray(scenario_value, dtype=float)):
        raise StaleData(f'{what}: the data says {data!r}, the scenario now {scenario_value!r}; '
                        'run the tool again (not --render-only)')


# --- the runs --------------------------------------------------------------------------------

def variant(thrust_aware: bool, feedforward: bool) -> dict[str, Any]:
    sc = bundled.load('paper').with_values(guidance__thrust_aware=thrust_aware, smc__bias_feedforward=feedforward)
    run = closed_loop.simulate(sc)
    return metrics.compute(run.series, sc)


def feasibility() -> dict[str, Any]:
    """The paper's reference against the tugs: body-frame demand of the reference vs capacity."""
    sc = bundled.load('paper')
    ref = control_build.guidance(sc)
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    h, n = float(sc['run.control_period_s']), core_build.steps(sc)
    peak_speed, peak_tau = np.zeros(3), np.zeros(3)
    for _ in range(n + 1):
        eta_d, eta_d_dot, eta_d_ddot = ref.output()
        ref.step(h)
        Rt = R(eta_d[2]).T
        nu_d = Rt @ eta_d_dot
        tau = D @ nu_d + M @ (Rt @ eta_d_ddot)  # ignores the rotation term: small at 0.01 rad/s
        peak_speed = np.maximum(peak_speed, np.abs(nu_d))
        peak_tau = np.maximum(peak_tau, np.abs(tau))
    ext = attainable_extremes(core_build.tugs(sc))
    return {'peak_nu_d': peak_speed.tolist(), 'peak_tau_d': peak_tau.tolist(),
            'capacity_pos': ext.positive.tolist(), 'capacity_neg': ext.negative.tolist()}


SETTLED_S = 1000.0  # the berthing is over by then (the reference settles in about 580 s)


def explain(seed: int) -> dict[str, Any]:
    """What a seed outside the criteria did over the settled window [SETTLED_S, end], measured
    against the closed-loop criteria themselves (sample by sample)."""
    sc = bundled.load('paper')
    s = closed_loop.simulate(sc, seed=seed).series
    target = core_build.target(sc)
    w = s['t'] >= SETTLED_S
    head = np.degrees(ssa_array(s['eta'][:, 2] - target[2]))
    obs = np.degrees(ssa_array(s['eta_hat'][:, 2] - s['eta'][:, 2]))
    pos = np.hypot(s['eta'][:, 0] - target[0], s['eta'][:, 1] - target[1])
    _, heading_ok = criterion('final heading error')
    _, position_ok = criterion('final position error')
    rms = float(np.sqrt(np.mean(head[w] ** 2)))
    return {'seed': seed, 'settled_from_s': SETTLED_S, 'end_s': float(s['t'][-1]),
            'final_heading_deg': float(head[-1]),
            'settled_heading_rms_deg': rms,
            'settled_heading_max_deg': float(np.abs(head[w]).max()),
            'settled_fraction_outside_heading_criterion': float(np.mean(
                [not heading_ok({'final_heading_error_deg': abs(x)}) for x in head[w]])),
            'settled_heading_rms_within_criterion': bool(heading_ok({'final_heading_error_deg': rms})),
            'final_observer_heading_error_deg': float(obs[-1]),
            'observer_heading_rms_deg': float(np.sqrt(np.mean(obs[w] ** 2))),
            'settled_position_max_m': float(pos[w].max()),
            'settled_position_within_criterion': bool(all(position_ok({'final_position_error_m': x}) for x in pos[w]))}


# --- the document ----------------------------------------------------------------------------

def load_data(data_dir: Path = DATA) -> dict[str, Any]:
    data = {n: json.loads((data_dir / f'{n}.json').read_text()) for n in DATA_FILES}
    conf = data_dir / CONFIDENCE.name
    data['montecarlo_confidence'] = json.loads(conf.read_text()) if conf.is_file() else None
    return data


def confidence(seeds: int, work: Path, names: Sequence[str] = CONFIDENCE_SCENARIOS) -> dict[str, Any]:
    """The Monte Carlo with confidence of each of `names` over seeds 1..N (compact), its figures
    into docs/figures/montecarlo_<name>.png; the other CONFIDENCE_SCENARIOS as the file has them."""
    out = json.loads(CONFIDENCE.read_text()) if CONFIDENCE.exists() else {}
    for name in names:
        print(f'tugdp docs: Monte Carlo with confidence, {name}, {seeds} seeds ...', file=sys.stderr)
        d = work / f'confidence-{name}'
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.montecarlo', '--scenario', name, '--seeds', str(seeds),
                            '--out', str(d)], stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            raise StaleData(f'the Monte Carlo of {name} failed (exit {r.returncode}); see {d}')
        out[name] = montecarlo.compact(json.loads((d / 'montecarlo.json').read_text()))
        shutil.copy(d / 'montecarlo_hist.png', DOCS / 'figures' / f'montecarlo_{name}.png')
    return {name: out[name] for name in CONFIDENCE_SCENARIOS if name in out}


def render(data: dict[str, Any]) -> str:
    """docs/reproduction.md from the data of load_data() and the bundled scenarios."""
    sc = bundled.load('paper')
    feasible = bundled.load('paper-feasible')
    s, mc, options = data['default_run_summary'], data['montecarlo'], data['options']
    expect('default run seed', s['seed'], sc['run.seed'])
    expect('default run duration', s['sim_duration_s'], sc['run.duration_s'])
    for o in options:
        expect('option study duration', o['sim_duration_s'], sc['run.duration_s'])
    if mc['failures'] != montecarlo.failures(mc['runs']):
        raise StaleData('montecarlo.json: its failures are not those of its runs')
    outside = sorted({r['seed'] for r in mc['runs'] if failed(r)})
    if outside != [e['seed'] for e in data['outside_criteria']]:
        raise StaleData(f'outside_criteria.json explains seeds {[e["seed"] for e in data["outside_criteria"]]}, '
                        f'montecarlo.json has {outside} outside the criteria')
    end = num(s['sim_duration_s'])
    leaves = {k: leaf for k, leaf in sc.leaves.items() if not k.startswith('meta.')}
    ours: dict[str, list[str]] = {}
    for k, leaf in leaves.items():
        if leaf.source == 'ours':
            ours.setdefault(k.split('.')[0], []).append(k)
    by_flags = {(o['thrust_aware'], o['bias_feedforward']): o for o in options}
    base = by_flags[(False, False)]  # the paper's scenario, in-process
    feas = data['feasibility']
    cap_pos, cap_neg = np.array(feas['capacity_pos']), np.array(feas['capacity_neg'])
    capacity = np.minimum(cap_pos, -cap_neg)  # the smaller of the two ways, per DOF
    return environment().get_template('reproduction.md.j2').render(
        s=s, mc=mc, options=options, feas=feas, why=data['outside_criteria'],
        p=Quote(sc), pf=Quote(feasible), nodes=s['message_counts']['/' + graph.READY], end=end,  # the run's own
        summary_rows=[(k, label.format(end=end), unit) for k, label, unit in SUMMARY_ROWS],
        base_differs=[k for k in metrics_keys(base) if base[k] != s[k]],
        base_equals_nodes=all(base[k] == s[k] for k in metrics_keys(base)),
        variant_keys=VARIANT_KEYS, base=base, limited=[o for o in options if o['thrust_aware']],
        capacity_symmetric=bool(np.allclose(cap_pos, -cap_neg, rtol=1e-9, atol=0.0)),
        over=[DOF[i] for i in range(3) if feas['peak_tau_d'][i] > capacity[i]],
        mc_metrics=montecarlo.METRICS, runs_by_seed={r['seed']: r for r in mc['runs']},
        heading_criterion=criterion('final heading error')[0], position_criterion=criterion('final position error')[0],
        errata=[k for k, leaf in leaves.items() if leaf.source == 'errata'], ours=ours,
        beyond=[k for k in leaves if feasible[k] != sc[k]], leaves=leaves,
        n_tugs=core_build.tugs(sc).n, wave_window_s=wave_window_s(), **thrust_context(data['tuning']),
        confidence=confidence_context(data.get('montecarlo_confidence')))


def confidence_context(conf: dict[str, Any] | None) -> dict[str, Any] | None:
    """Per scenario of the Monte Carlo with confidence: its data and its tables as the tool prints them."""
    if conf is None:
        return None
    out = {}
    for name, mc in conf.items():
        rows = montecarlo.expand(mc)
        judged = montecarlo.rates(rows, len(mc.get('failed_tasks', [])))
        if mc['criteria'] != judged or mc['worst'] != montecarlo.worst(rows, name):
            raise StaleData(f'montecarlo_confidence.json: the rates or worst seeds of {name} are not those of its rows')
        out[name] = {**mc, 'markdown': montecarlo.markdown(mc)}
    return out


def loop_gains(sc: scenario.Scenario) -> list[LoopGain]:
    """Per DOF of the SMC, linearised at the reference inside its boundary layer
    (tugdp_control.margins): the error poles Lambda and G' = G + K/delta (rad/s), the
    small-signal gains of tau_c on a position error K_p = M_ii Lambda_i G'_i (N/m) and on a
    velocity error K_d = M_ii (Lambda_i + G'_i) - D_ii (N s/m), through which estimate noise
    reaches the tugs, and the loop's crossover, phase and delay margins with the tugs' lag."""
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    lam, g, K, delta = sc['smc.Lambda'], sc['smc.G'], sc['smc.K'], sc['smc.delta']
    lag = max(sc['tugs.lag_s'])
    out: list[LoopGain] = []
    for i in range(3):
        gains = margins.loop_gains(M[i, i], D[i, i], lam[i], g[i], K[i], delta[i])
        m = margins.margins(M[i, i], D[i, i], gains, lag_s=lag)
        out.append({'dof': DOF[i], 'lambda': lam[i], 'g': g[i], 'g_eff': gains.g_eff, 'kp': gains.kp, 'kd': gains.kd,
                    'crossover': m.crossover_rad_s, 'pm_deg': m.phase_margin_deg, 'delay_margin_s': m.delay_margin_s})
    return out


def thrust_context(tuning: dict[str, Any]) -> dict[str, Any]:
    """What the thrust-quality section needs: the bundled scenarios, their loop gains, the
    comparison rows by seed, and whether dp-tuned meets each target on every validation seed."""
    paper, tuned = bundled.load('paper'), bundled.load('dp-tuned')
    rows = {(r['scenario'], r['seed'], r['oracle']): r for r in tuning['compare']}
    checks = []
    for seed in tuning['validation_seeds']:
        m, o = rows[('dp-tuned', seed, False)], rows[('dp-tuned', seed, True)]
        checks.append({'seed': seed, 'rate': max(m['thrust_rate_rms_n_per_s']) <= 0.02,
                       'share': max(m['thrust_hf_share']) <= 0.3,
                       'impulse': sum(m['thrust_impulse_ns']) <= 1.5 * sum(o['thrust_impulse_ns']),
                       'impulse_ratio': sum(m['thrust_impulse_ns']) / sum(o['thrust_impulse_ns']),
                       'final': m['final_position_error_m'] <= 0.02 and m['final_heading_error_deg'] <= 0.2,
                       'no_f_max': m['tug_saturation_fraction'] == 0.0,
                       'observer': m['observer_rms_position_error_m'] <= 0.2 * m['measurement_rms_position_error_m']})
    c = tuning['chosen']

    def key(r: dict[str, Any]) -> tuple[float, float, float]:
        ch = r['changes']
        return ch['smc__Lambda'][0], round(ch['observer__K4'][0] / tune.K4_PAPER[0], 9), ch['allocation__preload_n']
    chosen = next(r for r in tuning['sweep'] if key(r) == (c['bandwidth'], round(c['k4_scale'], 9), c['preload_n']))
    rate = max(chosen['thrust_rate_rms_n_per_s'])
    quieter = [r for r in tuning['sweep'] if max(r['thrust_rate_rms_n_per_s']) < rate]
    no_preload = [r for r in tuning['sweep'] if r['changes']['allocation__preload_n'] == 0.0]
    return {**study_context(tuning, chosen), 'tuning': tuning, 't_rows': rows, 'chosen_row': chosen,
            'quieter': quieter,
            'quieter_bandwidths': sorted({r['changes']['smc__Lambda'][0] for r in quieter}),
            'quieter_err_min': min((r['station_keeping_rms_tracking_error_m'] for r in quieter), default=None),
            'no_preload_share_min': (min(max(r['thrust_hf_share']) for r in no_preload) if no_preload
                                     else None), 'tq': Quote(tuned), 'paper_gains': loop_gains(paper),
            'tuned_gains': loop_gains(tuned), 'tuned_checks': checks,
            'tuned_ok': all(all(v for k, v in c.items() if k not in ('seed', 'impulse_ratio')) for c in checks),
            'n_sweep': len(tuning['sweep']), 'k4_paper': tune.K4_PAPER[0]}


def study_context(tuning: dict[str, Any], tuned_row: dict[str, Any]) -> dict[str, Any]:
    """The Optuna study's part: its front's rows, its chosen point beside dp-tuned's grid point
    (tuned_row) on the tuning seed and, with their oracles, on the unseen seeds."""
    st = tuning.get('study')
    if not st:
        return {'st': None}
    by = {t['number']: t for t in st['trials']}
    front_rows = [by[n] for n in st['front']]
    feasible_grid = [t for t in st['trials'] if t['number'] < st['seeded'] and t['feasible']]
    out: dict[str, Any] = {
        'st': st, 'st_front': front_rows, 'st_feasible': sum(1 for t in st['trials'] if t['feasible']),
        'st_found': sum(1 for n in st['front'] if n >= st['seeded']),
        'st_grid_beaten': sum(1 for g in feasible_grid if any(tune.dominates(f['values'], g['values'])
                                                             for f in front_rows)),
        'st_grid_feasible': len(feasible_grid), 'st_chosen': by.get(st['chosen']) if st['chosen'] is not None else None,
        'st_rows': {(r['seed'], r['oracle']): r for r in st['compare']}, 'st_space': st['space'],
        'st_bounds': {k: v[1] for k, v in st['constraints'].items()}}
    tuned = [t for t in st['trials'] if t['number'] < st['seeded'] and t['changes'] == tuned_row['changes']]
    out['st_tuned'] = tuned[0] if tuned else None
    out['st_tuned_beaten_by'] = [t['number'] for t in front_rows if tuned and tune.dominates(t['values'],
                                                                                              tuned[0]['values'])]
    c = out['st_chosen']
    if c is not None:
        err, rate = c['values']
        t_err, t_rate = tune.objectives(tuned_row)
        assert t_err is not None and t_rate is not None, 'dp-tuned has a station-keeping window'
        out['st_vs_tuned'] = {'error_ratio': err / t_err, 'rate_ratio': rate / t_rate,
                              'dominates': tune.dominates([err, rate], [t_err, t_rate])}
    return out


def metrics_keys(row: dict[str, Any]) -> list[str]:
    """The metrics.compute keys of an option-study row (its flags aside)."""
    return [k for k in row if k not in ('thrust_aware', 'bias_feedforward')]


def wave_window_s() -> float:
    from tugdp_analysis import plot  # matplotlib: only when rendering
    return plot.WAVE_WINDOW_S


def write(data: dict[str, Any]) -> None:
    (DOCS / 'reproduction.md').write_text(render(data))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp docs', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seeds', type=int, default=20, help='Monte Carlo seeds (default 20)')
    ap.add_argument('--render-only', action='store_true',
                    help='render docs/reproduction.md from the committed docs/data/*.json; run nothing')
    ap.add_argument('--confidence', type=int, metavar='N',
                    help='also recompute the Monte Carlo with confidence over N seeds per scenario (long)')
    ap.add_argument('--confidence-scenario', action='append', choices=CONFIDENCE_SCENARIOS,
                    help='with --confidence: only this scenario (repeatable); the others kept from the file')
    ap.add_argument('--confidence-only', action='store_true',
                    help='with --confidence: only that part, then render')
    a = ap.parse_args(argv)
    if a.confidence is not None:
        if a.confidence < 1:
            ap.error('--confidence needs N >= 1 seeds')
        (DOCS / 'figures').mkdir(parents=True, exist_ok=True)
        work = Path('runs') / 'docs-confidence'  # kept: its sweep stores make an interrupted job resume
        try:
            conf = confidence(a.confidence, work, a.confidence_scenario or CONFIDENCE_SCENARIOS)
        except StaleData as exc:
            print(f'tugdp docs: {exc}', file=sys.stderr)
            return 1
        CONFIDENCE.write_text(json.dumps(conf, indent=1) + '\n')
        print(f'tugdp docs: wrote {CONFIDENCE}', file=sys.stderr)
        if a.confidence_only:
            a.render_only = True
    elif a.confidence_only:
        ap.error('--confidence-only goes with --confidence N')
    if a.render_only:
        try:
            write(load_data())
        except StaleData as exc:
            print(f'tugdp docs: {exc}', file=sys.stderr)
            return 1
        print(f'tugdp docs: rendered {DOCS / "reproduction.md"} from {DATA}', file=sys.stderr)
        return 0
    (DOCS / 'figures').mkdir(parents=True, exist_ok=True)
    DATA.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix='tugdp-docs-') as tmp:
        run_dir = Path(tmp) / 'paper'
        print('tugdp docs: the default paper run across the nodes ...', file=sys.stderr)
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--out', str(run_dir)], stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            print('tugdp docs: the default run failed; docs left as they were', file=sys.stderr)
            return 1
        summary = json.loads((run_dir / 'summary.json').read_text())
        summary['bag'] = 'bag'
        for f in (run_dir / 'plots').glob('*.png'):
            shutil.copy(f, DOCS / 'figures' / f.name)
        print(f'tugdp docs: Monte Carlo over {a.seeds} seeds ...', file=sys.stderr)
        mc_dir = Path(tmp) / 'mc'
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.montecarlo', '--seeds', str(a.seeds),
                            '--out', str(mc_dir)], stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            print('tugdp docs: the Monte Carlo failed; docs left as they were', file=sys.stderr)
            return 1
        mc = json.loads((mc_dir / 'montecarlo.json').read_text())
        shutil.copy(mc_dir / 'montecarlo_hist.png', DOCS / 'figures' / 'montecarlo_hist.png')
    print('tugdp docs: the gain study of dp-tuned (scripts/tugdp tune) ...', file=sys.stderr)
    tuning = tune.study(Path('runs') / 'tuning')  # kept: its stores make an interrupted study resume
    tune.pareto(tuning, DOCS / 'figures' / 'pareto.png')
    print('tugdp docs: the option study and the feasibility analysis ...', file=sys.stderr)
    data = {'default_run_summary': summary, 'montecarlo': mc,
            'options': [{'thrust_aware': ta, 'bias_feedforward': ff, **variant(ta, ff)} for ta, ff in VARIANTS],
            'feasibility': feasibility(),
            'outside_criteria': [explain(r['seed']) for r in mc['runs'] if failed(r)], 'tuning': tuning}
    for name in DATA_FILES:
        (DATA / f'{name}.json').write_text(json.dumps(data[name], indent=2) + '\n')
    write(load_data())  # exactly what --render-only renders
    print(f'tugdp docs: wrote {DOCS / "reproduction.md"}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
