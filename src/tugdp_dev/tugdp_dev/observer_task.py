"""The task of the observer comparison (tugdp_dev.observers): one run of a sea and an observer
on a seed, and its row. Apart from the document's code, so that the sweep's store keeps its
results while the document changes (the store is keyed by this file and the method's packages).
"""
from __future__ import annotations

import functools
from typing import Any

import numpy as np

from tugdp_core import scenario
from tugdp_core.maths import ssa_array
from tugdp_dev.montecarlo import CRITERIA
from tugdp_sim import bundled

FIRST_SEED = 1001  # the tuning never saw seeds from here on
BAND = (0.5, 2.0)  # the wave band, in multiples of the sea's peak frequency
AT_S = 300.0  # when the wave peak estimate is judged (s)
# cell -> (bundled scenario, the bundled fault scenario whose faults.* keys it takes, or '')
SEAS: dict[str, tuple[str, str]] = {
    'matched': ('dp-tuned', ''),
    'sea-slow': ('sea-slow', ''),
    'sea-fast': ('sea-fast', ''),
    'sea-jonswap': ('sea-jonswap', ''),
    'model-mismatch': ('model-mismatch', ''),
    'gnss-outage': ('dp-tuned', 'gnss-outage'),
    'gnss-outliers': ('dp-tuned', 'gnss-outliers'),
}
VARIANTS: dict[str, dict[str, Any]] = {
    'passive': {'observer__kind': 'passive', 'observer__adapt_omega': False},
    'passive adaptive': {'observer__kind': 'passive', 'observer__adapt_omega': True},
    'kalman': {'observer__kind': 'kalman', 'observer__adapt_omega': False},
    'kalman adaptive': {'observer__kind': 'kalman', 'observer__adapt_omega': True},
    'oracle': {},  # the SMC on the true state: the floor
}


def dp_tuned_variant() -> str:
    """The variant whose observer dp-tuned runs."""
    sc = bundled.load('dp-tuned')
    return next(v for v, ch in VARIANTS.items() if ch and all(sc[k.replace('__', '.')] == x for k, x in ch.items()))


OBSERVER_COLUMNS = ('observer_rms_position_error_m', 'observer_rms_heading_error_deg', 'bias_rms_error_rel',
                    'wave_share_position', 'wave_share_heading', 'omega_ratio_at_300s', 'omega_ratio_at_end')
COLUMNS = ('seed', 'final_position_error_m', 'final_heading_error_deg', 'thrust_rate_max_n_per_s',
           'thrust_hf_share_max', 'station_keeping_rms_tracking_error_m', *OBSERVER_COLUMNS,
           *(f'criterion_{i}' for i in range(len(CRITERIA))))
FIGURE_SEEDS = 10  # the spectra of the figure are the mean over the first this many seeds


@functools.lru_cache(maxsize=16)
def cell_scenario(sea: str, variant: str) -> scenario.Scenario:
    """dp-tuned's controller in the sea of `sea` with the observer of `variant`."""
    name, faults = SEAS[sea]
    sc = bundled.load(name)
    if faults:
        f = bundled.load(faults)
        sc = sc.with_values(**{k.replace('.', '__'): f[k] for k in f.leaves if k.startswith('faults.')})
    return sc.with_values(**VARIANTS[variant]) if VARIANTS[variant] else sc


def one(sea: str, variant: str, seed: int) -> dict[str, Any]:
    """The sweep's task: one run and its row (COLUMNS), with the spectra and the bias track of
    the figure for the first seeds."""
    from tugdp_sim import closed_loop, metrics
    from tugdp_sim.waves import sea_peak_rad_s
    sc = cell_scenario(sea, variant)
    oracle = variant == 'oracle'
    run = closed_loop.simulate(sc, seed=seed, record=(*metrics.READS, 'omega_hat'), oracle=oracle)
    m = metrics.compute(run.series, sc)
    s, h = run.series, float(sc['run.control_period_s'])
    row: dict[str, Any] = {
        'seed': seed,
        'final_position_error_m': m['final_position_error_m'],
        'final_heading_error_deg': m['final_heading_error_deg'],
        'thrust_rate_max_n_per_s': max(m['thrust_rate_rms_n_per_s']),
        'thrust_hf_share_max': max(m['thrust_hf_share']),
        'station_keeping_rms_tracking_error_m': m['station_keeping_rms_tracking_error_m'],
    }
    for i, (_, ok) in enumerate(CRITERIA):
        row[f'criterion_{i}'] = bool(ok(m))
    peak = sea_peak_rad_s(sc)
    after = s['t'] >= float(sc['run.transient_s'])
    e_pos = s['eta_hat'][after, 0:2] - s['eta'][after, 0:2]
    e_psi = ssa_array(s['eta_hat'][after, 2] - s['eta'][after, 2])[:, None]
    if oracle:  # the SMC never saw an estimate
        row.update(dict.fromkeys(OBSERVER_COLUMNS))
    else:
        k300 = round(AT_S / h)
        row.update({
            'observer_rms_position_error_m': m['observer_rms_position_error_m'],
            'observer_rms_heading_error_deg': m['observer_rms_heading_error_deg'],
            'bias_rms_error_rel': m['bias_rms_error_rel'],
            'wave_share_position': metrics.band_share(e_pos, h, BAND[0] * peak[0], BAND[1] * peak[0]),
            'wave_share_heading': metrics.band_share(e_psi, h, BAND[0] * peak[2], BAND[1] * peak[2]),
            'omega_ratio_at_300s': (s['omega_hat'][k300] / peak).tolist(),  # per DOF: omega_hat / the sea's peak
            'omega_ratio_at_end': (s['omega_hat'][-1] / peak).tolist(),
        })
    if seed < FIRST_SEED + FIGURE_SEEDS and not oracle:
        row['figure'] = figure_data(e_pos, e_psi, s, h)
    return row


def figure_data(e_pos: np.ndarray, e_psi: np.ndarray, s: dict[str, np.ndarray], h: float) -> dict[str, Any]:
    """Welch spectra of the north and heading estimate errors (m^2 s/rad, rad^2 s/rad) on a
    coarse grid, and the bias and its estimate every 10 s."""
    from scipy.signal import welch
    f, p_n = welch(e_pos[:, 0], fs=1.0 / h, nperseg=2048)
    _, p_psi = welch(e_psi[:, 0], fs=1.0 / h, nperseg=2048)
    keep = (f > 0.0) & (2.0 * np.pi * f <= 6.0)
    every = round(10.0 / h)
    return {'omega': (2.0 * np.pi * f[keep]).tolist(), 'psd_north': (p_n[keep] / (2.0 * np.pi)).tolist(),
            'psd_heading': (p_psi[keep] / (2.0 * np.pi)).tolist(), 't': s['t'][::every].tolist(),
            'b': s['b'][::every].tolist(), 'b_hat': s['b_hat'][::every].tolist()}
