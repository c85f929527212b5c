"""`scripts/tugdp observers --tune [--trials N]`: each observer's own knobs tuned with the same
number of Optuna trials on the tuning seed, dp-tuned's SMC and preload fixed.

Two studies of tugdp_dev.tune's kind (multi-objective: the RMS position error against the
reference and the largest tug thrust-rate RMS in station keeping; a TPE sampler asked in seeded
batches; resumable), one per observer, each with the adaptive wave peak estimate on (what a ship
that is not told its sea runs) and its first trial the knobs as the scenario states them:
- passive: the velocity injection K4 (a scale of the paper's), K3/K4 (the bias loop's corner)
  and the notch damping zeta_n;
- kalman: q_scale (all of Q) and q_bias_scale (the bias block on top of it). R is not searched:
  scaling Q and R together leaves the gain unchanged, so r_scale would only move the gate.
Then the SMC's yaw loop (Lambda = G in yaw; surge and sway stay) is scanned on the same seed
with the chosen Kalman filter, the observer the comparison favours, and the oracle: the stiffest
yaw loop whose thrust rate keeps under the choice rate within the constraints is dp-tuned's.
Constraints are the targets' medians (final position within 5 mm, heading within 0.05 deg) and no
tug at f_max. The chosen point: the least error on the front whose thrust rate keeps a margin of
20 % under the target 0.0025 N/s (unseen seeds), else the quietest front point, its knobs
rounded to 3 significant digits (as dp-tuned states them). Writes
docs/data/observer_tuning.json, which docs/observers.md renders and dp-tuned's values must equal.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from tugdp_analysis import sweep
from tugdp_dev import tune

# the comparison's targets for dp-tuned's observer
THRUST_RATE_TARGET = 0.0025  # N/s: the largest tug thrust-rate RMS (median), and at most 2x the oracle's
FINAL_TARGET = (0.005, 0.05)  # median final position (m) and heading (deg) error
ALL_TARGET = (995, 1000)  # all four criteria on at least this many seeds of this many
CHOICE_RATE = 0.8 * THRUST_RATE_TARGET
CONSTRAINTS: dict[str, tuple[str, float]] = {
    'final_position': ('final_position_error_m', FINAL_TARGET[0]),
    'final_heading': ('final_heading_error_deg', FINAL_TARGET[1]),
    'saturation': ('tug_saturation_fraction', 0.0),
}
STUDY: dict[str, int] = {'trials': 40, 'batch': 8, 'startup': 12, 'seed': 0}
ADAPT = {'observer__adapt_omega': True}
# the SMC the observers are tuned on: dp-tuned's as the gain study (tugdp_dev.tune) chose it,
# before its yaw loop was retuned here
BASE: dict[str, Any] = {'smc__Lambda': [0.05, 0.05, 0.5], 'smc__G': [0.05, 0.05, 0.5]}


def passive_changes(p: dict[str, float]) -> dict[str, Any]:
    k4 = [p['k4_scale'] * g for g in tune.K4_PAPER]
    return {'observer__kind': 'passive', **ADAPT, 'observer__K4': k4,
            'observer__K3': [p['k3_ratio'] * g for g in k4], 'observer__zeta_n': [p['zeta_n']] * 3}


def kalman_changes(p: dict[str, float]) -> dict[str, Any]:
    return {'observer__kind': 'kalman', **ADAPT, 'observer__q_scale': p['q_scale'],
            'observer__q_bias_scale': p['q_bias_scale']}


SPECS: dict[str, tuple[tune.Spec, dict[str, float]]] = {  # observer -> (its study, the point as stated)
    'passive': (tune.Spec('observer-passive', {
        'k4_scale': (0.1, 4.0, True),  # of the paper's K4 = (8, 16, 2)
        'k3_ratio': (0.02, 0.25, True),  # K3/K4 at omega_0 (1/s): above 1/T = 0.001 (adapting, K3 follows omega_hat)
        'zeta_n': (1.0, 5.0, False),  # the notch's damping in every DOF
    }, passive_changes, CONSTRAINTS, CHOICE_RATE), {'k4_scale': 1.0, 'k3_ratio': 0.1, 'zeta_n': 3.0}),
    'kalman': (tune.Spec('observer-kalman', {
        'q_scale': (0.01, 10.0, True),  # of Q from bias.Psi and waves.sigma
        'q_bias_scale': (0.01, 100.0, True),  # of Q's bias block, on top of q_scale
    }, kalman_changes, CONSTRAINTS, CHOICE_RATE), {'q_scale': 1.0, 'q_bias_scale': 1.0}),
}


def chosen(found: dict[str, Any]) -> dict[str, Any]:
    """The chosen trial: the study's (CHOICE_RATE), else the quietest point of the front."""
    by: dict[int, dict[str, Any]] = {t['number']: t for t in found['trials']}
    if found['chosen'] is not None:
        return by[found['chosen']]
    if not found['front']:
        raise tune.TuneError(f'no feasible trial among {len(by)}: nothing to choose')
    return by[min(found['front'], key=lambda n: by[n]['values'][1])]


YAW_GRID = (0.2, 0.25, 0.3, 0.35, 0.4, 0.5)  # yaw Lambda = G (1/s); 0.5 is dp-tuned's before
SCANNED = 'kalman'  # the observer the yaw loop is retuned with


def yaw_changes(yaw: float) -> dict[str, Any]:
    bw = BASE['smc__Lambda'][0]
    return {'smc__Lambda': [bw, bw, yaw], 'smc__G': [bw, bw, yaw]}


def yaw_scan(work: Path, session: tuple[Any, str], observer: dict[str, Any], fresh: bool) -> dict[str, Any]:
    """Each yaw bandwidth of YAW_GRID with the chosen observer and with the oracle on the tuning
    seed, and the chosen one."""
    tasks = [sweep.Task(f'{yaw}-{"oracle" if oracle else "estimate"}',
                        (tune.TUNED, {**observer, **yaw_changes(yaw)}, tune.TUNING_SEED, oracle))
             for yaw in YAW_GRID for oracle in (False, True)]
    done = sweep.run('yaw scan', tune.task(), tasks, work / sweep.STORE_NAME,
                     sweep.fingerprint(observer, YAW_GRID, tune.TUNING_SEED), fresh=fresh, session=session).results
    rows = []
    for yaw in YAW_GRID:
        r, o = done[f'{yaw}-estimate'], done[f'{yaw}-oracle']
        c = tune.constraints(r, tune.Spec('yaw', {}, dict, CONSTRAINTS, CHOICE_RATE))
        rows.append({'yaw': yaw, 'values': tune.objectives(r), 'oracle_values': tune.objectives(o),
                     'feasible': all(v <= 0.0 for v in c.values()),
                     'final_position_error_m': r['final_position_error_m'],
                     'final_heading_error_deg': r['final_heading_error_deg']})
    ok = [r['yaw'] for r in rows if r['feasible'] and r['values'][1] <= CHOICE_RATE]
    if not ok:
        raise tune.TuneError(f'no yaw bandwidth of {YAW_GRID} keeps under {CHOICE_RATE} N/s within the constraints')
    return {'grid': rows, 'chosen': max(ok), 'changes': yaw_changes(max(ok))}


def study(work: Path, trials: int, fresh: bool = False, workers: int | None = None) -> dict[str, Any]:
    """Both studies (the same trials each), what each chose, and the yaw scan."""
    work.mkdir(parents=True, exist_ok=True)
    config = {**STUDY, 'trials': trials}
    out: dict[str, Any] = {'tuning_seed': tune.TUNING_SEED, 'choice_rate_n_per_s': CHOICE_RATE, 'base': BASE,
                           'constraints': {k: list(v) for k, v in CONSTRAINTS.items()}, 'studies': {}}
    with sweep.engine(None, workers) as session:
        for observer, (spec, stated) in SPECS.items():
            found = tune.search(f'sqlite:///{(work / "tuning.sqlite").resolve()}', work / sweep.STORE_NAME, session,
                                config, fresh, extra=BASE, seeded=[stated], spec=spec)
            pick = chosen(found)
            params = {k: float(f'{v:.3g}') for k, v in pick['params'].items()}  # as the scenario states them
            keep = ('number', 'params', 'values', 'constraints', 'feasible', 'final_position_error_m',
                    'final_heading_error_deg', 'observer_rms_position_error_m', 'bias_rms_error_rel')
            out['studies'][observer] = {
                'space': found['space'], 'config': found['config'], 'stated': stated, 'front': found['front'],
                'failed': found['failed'], 'trials': [{k: t[k] for k in keep} for t in found['trials']],
                'chosen': pick['number'], 'params': params, 'changes': spec.changes(params)}
        out['yaw_scan'] = yaw_scan(work, session, out['studies'][SCANNED]['changes'], fresh)
    return out

