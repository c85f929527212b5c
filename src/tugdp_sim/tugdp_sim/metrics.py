"""Run metrics from time series (in-process run or a recorded bag)."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from tugdp_core import build as core
from tugdp_core.maths import ssa, ssa_array
from tugdp_core.spec import Values

Series = dict[str, np.ndarray]
# The signals compute() reads (with t): a run that only needs its metrics records these
# (tugdp_sim.closed_loop.simulate(record=READS)), a sweep's task among them.
READS = ('eta', 'eta_d', 'eta_hat', 'y', 'position_valid', 'b_hat', 'b', 'f', 'saturated_high', 'force_delivered')
VARIANCE_FLOOR = 1e-20  # a force variance below this (N^2) is rounding, not motion


def _rms(x: np.ndarray) -> float | None:
    """Root mean square, or None when the window is empty (run shorter than the transient)."""
    return float(math.sqrt(np.mean(x ** 2))) if x.size else None


def rate_rms(f: np.ndarray, h: float) -> np.ndarray:
    """RMS of the rate of change (diff / h) of each column of f, sampled every h (s)."""
    rms: np.ndarray = np.sqrt(np.mean((np.diff(f, axis=0) / h) ** 2, axis=0))
    return rms


def _power(x: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frequencies (rad/s), weighted periodogram and its total per column of x sampled every h
    (s), mean removed (Parseval: the one-sided bins weighted 2, the Nyquist bin of an even
    length 1; total = n^2 variance)."""
    x = x - x.mean(axis=0)
    n = x.shape[0]
    P = np.abs(np.fft.rfft(x, axis=0)) ** 2
    w = 2.0 * np.pi * np.fft.rfftfreq(n, h)
    weight = np.full(w.size, 2.0)
    weight[0] = 0.0  # the mean, removed
    if n % 2 == 0:
        weight[-1] = 1.0
    WP = weight[:, None] * P
    return w, WP, WP.sum(axis=0)


def hf_share(f: np.ndarray, h: float, band_rad_s: float) -> np.ndarray:
    """Share of each column's variance at frequencies above band_rad_s (rad/s), from its
    periodogram. A column without variance (std below 1e-10 N: rounding of a constant) has no
    high-frequency content: 0."""
    n = f.shape[0]
    w, WP, total = _power(f, h)
    high = (WP * (w > band_rad_s)[:, None]).sum(axis=0)
    share: np.ndarray = np.divide(high, total, out=np.zeros_like(total), where=total > n * n * VARIANCE_FLOOR)
    return share


def band_share(x: np.ndarray, h: float, lo_rad_s: float, hi_rad_s: float) -> float:
    """Share of the variance of x (its columns pooled) at frequencies in [lo, hi] (rad/s): how
    much of an estimate error is wave motion let through, with the band around the sea's peak."""
    w, WP, total = _power(x, h)
    inside = (WP * ((w >= lo_rad_s) & (w <= hi_rad_s))[:, None]).sum()
    return float(inside / total.sum()) if total.sum() > 0.0 else 0.0


def thrust_quality(f: np.ndarray, h: float, band_rad_s: float, prefix: str = '') -> dict[str, list[float] | None]:
    """Per tug: RMS rate of change (N/s), share of the variance above the band, mean (N)."""
    if f.shape[0] < 2:
        return {f'{prefix}{k}': None for k in ('thrust_rate_rms_n_per_s', 'thrust_hf_share', 'mean_thrust_n')}
    return {f'{prefix}thrust_rate_rms_n_per_s': rate_rms(f, h).tolist(),
            f'{prefix}thrust_hf_share': hf_share(f, h, band_rad_s).tolist(),
            f'{prefix}mean_thrust_n': f.mean(axis=0).tolist()}


def compute(series: Series, v: Values) -> dict[str, Any]:
    """The run's metrics; v: its scenario values (target, windows, band)."""
    target = core.target(v)
    transient_s = float(v['run.transient_s'])
    t, eta, eta_d = series['t'], series['eta'], series['eta_d']
    h = float(v['run.control_period_s'])
    track = np.hypot(eta[:, 0] - eta_d[:, 0], eta[:, 1] - eta_d[:, 1])
    after = t >= transient_s
    obs_err = np.hypot(series['eta_hat'][after, 0] - eta[after, 0], series['eta_hat'][after, 1] - eta[after, 1])
    meas = after & series['position_valid']
    meas_err = np.hypot(series['y'][meas, 0] - eta[meas, 0], series['y'][meas, 1] - eta[meas, 1])
    head_err = ssa_array(series['eta_hat'][after, 2] - eta[after, 2])
    b_err = np.linalg.norm(series['b_hat'][after] - series['b'][after], axis=1)
    b_rms = _rms(np.linalg.norm(series['b'][after], axis=1))
    f = series['f']
    # Station keeping: the commanded force of steps t_k >= t0; the delivered one of the periods
    # [t_k, t_k+1] with t_k >= t0 (tugs/status of step k+1 carries the mean over that period).
    sk = t >= float(v['analysis.station_keeping_from_s'])
    band = float(v['analysis.hf_band_rad_s'])
    delivered = series['force_delivered'][1:]  # period k = [t_k, t_k+1], k = 0 .. N-1
    return {
        'sim_duration_s': float(t[-1]),
        'steps': int(t.size) - 1,  # control periods integrated
        'final_position_error_m': float(math.hypot(eta[-1, 0] - target[0], eta[-1, 1] - target[1])),
        'final_heading_error_deg': float(abs(math.degrees(ssa(float(eta[-1, 2] - target[2]))))),
        'max_tracking_error_m': float(track.max()),
        'rms_tracking_error_m': _rms(track),
        'min_tug_thrust_n': float(f.min()),
        'max_tug_thrust_n': float(f.max()),
        'tug_saturation_fraction': float(np.mean(np.any(series['saturated_high'], axis=1))),
        'observer_rms_position_error_m': _rms(obs_err),
        'measurement_rms_position_error_m': _rms(meas_err),
        'observer_rms_heading_error_deg': None if not head_err.size else math.degrees(_rms(head_err) or 0.0),
        'bias_rms_error_rel': None if not b_rms else float((_rms(b_err) or 0.0) / b_rms),
        'station_keeping_rms_tracking_error_m': _rms(track[sk]),  # against the reference, from t0
        **thrust_quality(f[sk], h, band),
        **thrust_quality(delivered[sk[:-1]], h, band, prefix='delivered_'),
        'thrust_impulse_ns': (delivered.sum(axis=0) * h).tolist(),
    }
