"""`scripts/tugdp plot BAG [--out DIR]`: the paper's figures, from a bag alone.

  fig3_track.png      x-y track (NED, north up) with the reference, A, B and ship outlines;
                      heading against time (Fig. 3 analogue)
  fig4_waves_bias.png true and estimated wave-induced motion (x, y, psi) and bias (Fig. 4)
  fig5_thrusts.png    each tug's commanded and delivered thrust with the 0 and f_max limits (Fig. 5),
                      and beside it each one's force spectrum in station keeping with the HF band
  errors.png          tracking error and observer error against time
  latency.png         off the lockstep (summary.json's latency_ms): a GNSS sample's way to the
                      tugs, a command's to the plant and its age there, as histograms (wall ms)
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from tugdp_analysis import bagseries
from tugdp_core import build as core_build
from tugdp_core.maths import R, ssa_array
from tugdp_core.scene import hull_outline
from tugdp_sim import bag

WAVE_WINDOW_S = 60.0  # shown span of the wave-motion panels (s), after the transient


def hull(x: float, y: float, psi: float) -> np.ndarray:
    """Outline of the hull at (x north, y east, psi) as (east, north) points for a north-up plot
    (the scene's outline, tugdp_core.scene)."""
    body = np.column_stack(hull_outline())  # x fwd, y stbd
    ned = np.column_stack([body, np.zeros(len(body))]) @ R(psi)[0:3, 0:3].T  # body FRD -> NED, eq. (2)
    return np.column_stack([y + ned[:, 1], x + ned[:, 0]])


def fig_track(s: dict[str, np.ndarray], start: np.ndarray, target: np.ndarray, path: Path) -> None:
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={'width_ratios': [1.1, 1]})
    eta, eta_d, t = s['eta'], s['eta_d'], s['t']
    ax.plot(eta_d[:, 1], eta_d[:, 0], '--', color='tab:gray', label='reference $\\eta_d$')
    ax.plot(eta[:, 1], eta[:, 0], color='tab:blue', label='ship $\\eta$')
    for k in np.linspace(0, t.size - 1, 9).astype(int):
        ax.fill(*hull(*eta[k]).T, facecolor='none', edgecolor='tab:blue', alpha=0.6, lw=0.8)
    ax.plot(start[1], start[0], 'o', color='tab:green', ms=8, label='A (start)')
    ax.plot(target[1], target[0], '*', color='tab:red', ms=12, label='B (target)')
    ax.set_xlabel('y east (m)')
    ax.set_ylabel('x north (m)')
    ax.set_aspect('equal')
    ax.grid(alpha=0.3)
    ax.legend(loc='lower right')
    ax.set_title('Track in map_ned (north up), hull every 1/8 of the run')
    ax2.plot(t, np.degrees(eta[:, 2]), label='$\\psi$')
    ax2.plot(t, np.degrees(eta_d[:, 2]), '--', color='tab:gray', label='$\\psi_d$')
    ax2.set_xlabel('t (s)')
    ax2.set_ylabel('heading (deg)')
    ax2.grid(alpha=0.3)
    ax2.legend()
    ax2.set_title('Heading')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_waves_bias(s: dict[str, np.ndarray], transient_s: float, path: Path) -> None:
    t = s['t']
    win = (t >= transient_s) & (t <= transient_s + WAVE_WINDOW_S)
    fig, axes = plt.subplots(3, 2, figsize=(13, 8), sharex='col')
    names = [('x', 'm', 1.0), ('y', 'm', 1.0), ('$\\psi$', 'deg', 180 / math.pi)]
    bias_units = ['N', 'N', 'N m']
    for i, (name, unit, scale) in enumerate(names):
        a = axes[i, 0]
        a.plot(t[win], scale * s['eta_w'][win, i], label='true $\\eta_w$')
        a.plot(t[win], scale * s['xi_hat'][win, 3 + i], '--', label='estimated $\\hat\\eta_w$')
        a.set_ylabel(f'wave {name} ({unit})')
        a.grid(alpha=0.3)
        b = axes[i, 1]
        b.plot(t, s['b'][:, i], label='true $b$')
        b.plot(t, s['b_hat'][:, i], '--', label='estimated $\\hat b$')
        b.set_ylabel(f'bias {["X", "Y", "N"][i]} ({bias_units[i]})')
        b.grid(alpha=0.3)
    axes[0, 0].legend(loc='upper right')
    axes[0, 1].legend(loc='upper right')
    axes[0, 0].set_title(f'Wave-induced motion ({WAVE_WINDOW_S:.0f} s after the {transient_s:.0f} s transient)')
    axes[0, 1].set_title('Slowly varying bias (map_ned)')
    axes[2, 0].set_xlabel('t (s)')
    axes[2, 1].set_xlabel('t (s)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def psd(x: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectral density (N^2 s/rad) of a mean-removed force sampled every h (s),
    against frequency (rad/s), the zero frequency left out."""
    x = x - x.mean()
    P = np.abs(np.fft.rfft(x)) ** 2 * h / (np.pi * x.size)
    return 2.0 * np.pi * np.fft.rfftfreq(x.size, h)[1:], P[1:]


def fig_thrusts(s: dict[str, np.ndarray], f_max: np.ndarray, t0: float, band: float, path: Path) -> None:
    t, f, h = s['t'], s['f'], float(s['t'][1] - s['t'][0])
    delivered = s['force_delivered'][1:]  # mean over [t_k, t_k+1], drawn at t_k
    n = f.shape[1]
    fig, axes = plt.subplots(n, 2, figsize=(15, 2.2 * n + 1), gridspec_kw={'width_ratios': [2.2, 1]}, squeeze=False)
    sk = t[:-1] >= t0
    for i in range(n):
        a, b = axes[i, 0], axes[i, 1]
        a.plot(t, f[:, i], lw=0.6, color=f'C{i}', label=f'tug {i + 1} commanded')
        a.plot(t[:-1], delivered[:, i], lw=0.8, color='k', alpha=0.6, label='delivered')
        a.axhline(0.0, color='k', lw=0.8, ls=':')
        a.axhline(f_max[i], color='tab:red', lw=0.8, ls='--', label=f'limit {f_max[i]:g} N')
        a.set_ylim(-0.05, 1.1 * f_max.max())
        a.set_ylabel('f (N)')
        a.grid(alpha=0.3)
        a.legend(loc='upper right', fontsize=8)
        if sk.sum() > 8:
            for x, style, label in ((f[:-1][sk, i], dict(color=f'C{i}', lw=0.6), 'commanded'),
                                    (delivered[sk, i], dict(color='k', lw=0.8, alpha=0.6), 'delivered')):
                w, P = psd(x, h)
                b.loglog(w, np.maximum(P, 1e-16), label=label, **style)
            b.axvline(band, color='tab:red', ls='--', lw=0.8, label=f'HF band > {band:g} rad/s')
            b.set_ylabel('PSD (N$^2$ s/rad)')
            b.grid(alpha=0.3, which='both')
            b.legend(loc='lower left', fontsize=8)
    axes[0, 0].set_title('Tug pushing forces with the 0 and f_max limits')
    axes[0, 1].set_title(f'Force spectra in station keeping (t >= {t0:g} s)')
    axes[-1, 0].set_xlabel('t (s)')
    axes[-1, 1].set_xlabel('$\\omega$ (rad/s)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_errors(s: dict[str, np.ndarray], path: Path) -> None:
    t, eta = s['t'], s['eta']
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    axes[0, 0].plot(t, np.hypot(*(eta[:, :2] - s['eta_d'][:, :2]).T))
    axes[0, 0].set_ylabel('|p - p_d| (m)')
    axes[0, 0].set_title('Tracking error (ship vs reference)')
    axes[0, 1].plot(t, np.degrees(ssa_array(eta[:, 2] - s['eta_d'][:, 2])))
    axes[0, 1].set_ylabel('$\\psi - \\psi_d$ (deg)')
    axes[0, 1].set_title('Heading tracking error')
    pv = s['position_valid']
    axes[1, 0].plot(t[pv], np.hypot(*(s['y'][pv, :2] - eta[pv, :2]).T), '.', ms=1, color='tab:gray',
                    label='measurement |y - p|')
    axes[1, 0].plot(t, np.hypot(*(s['eta_hat'][:, :2] - eta[:, :2]).T), label='observer $|\\hat p - p|$')
    axes[1, 0].set_ylabel('position error (m)')
    axes[1, 0].set_yscale('log')
    axes[1, 0].legend(loc='upper right')
    axes[1, 0].set_title('Observer vs measurement (against the low-frequency truth)')
    axes[1, 1].plot(t, np.degrees(ssa_array(s['eta_hat'][:, 2] - eta[:, 2])))
    axes[1, 1].set_ylabel('$\\hat\\psi - \\psi$ (deg)')
    axes[1, 1].set_title('Observer heading error')
    for a in axes.flat:
        a.grid(alpha=0.3)
    axes[1, 0].set_xlabel('t (s)')
    axes[1, 1].set_xlabel('t (s)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FIGURES = ('fig3_track.png', 'fig4_waves_bias.png', 'fig5_thrusts.png', 'errors.png')
LATENCY_FIGURE = 'latency.png'  # a run off the lockstep: from summary.json's latency_ms and timing


def fig_latency(latency: dict[str, Any], timing: dict[str, Any] | None, path: Path) -> Path:
    """Off the lockstep: the histograms of a GNSS sample's way to the tugs and of a command's
    to the plant (wall ms, log-spaced bins, p50 and p99 marked), and the command's age at the
    end of each plant period, from their summaries (tugdp_core.realtime.Histogram)."""
    panels = [('gnss_to_command', latency['gnss_to_command'], 'GNSS sample published -> tug received its command'),
              ('command_to_plant', latency['command_to_plant'], 'command published -> plant received it')]
    if timing and 'command_age_at_plant_ms' in timing and 'counts' in timing['command_age_at_plant_ms']:
        panels.append(('command_age', timing['command_age_at_plant_ms'], "command's age at a plant period's end"))
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8))
    for ax, (_, h, title) in zip(np.atleast_1d(axes), panels, strict=True):
        edges = np.array([0.05, *h['bins_ms'], 2.0 * h['bins_ms'][-1]])  # the first bin from 0: drawn from 0.05 ms
        ax.stairs(np.array(h['counts'], dtype=float), edges, fill=True, alpha=0.6)
        for q, style in (('p50', '-'), ('p99', '--')):
            if h.get(q) is not None:
                ax.axvline(h[q], color='k', ls=style, lw=1, label=f"{q} {h[q]:.1f} ms")
        ax.set_xscale('log')
        ax.set_xlabel('wall time (ms)')
        ax.set_ylabel('samples')
        ax.set_title(f"{title} (n = {h['n']})", fontsize=9)
        if h['n']:
            ax.legend(loc='upper right', fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot(bag_dir: Path, out: Path) -> list[Path]:
    s, info = bagseries.read_series(bag_dir)
    sc = info['scenario']
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f for f in FIGURES]
    fig_track(s, core_build.start(sc), core_build.target(sc), paths[0])
    fig_waves_bias(s, float(sc['run.transient_s']), paths[1])
    fig_thrusts(s, np.array(sc['tugs.f_max_n'], dtype=float), float(sc['analysis.station_keeping_from_s']),
                float(sc['analysis.hf_band_rad_s']), paths[2])
    fig_errors(s, paths[3])
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='plot', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag', type=Path, help='rosbag2 folder (or .mcap) of a tugdp run')
    ap.add_argument('--out', type=Path, help='where to write the PNGs (default: BAG/../plots)')
    a = ap.parse_args(argv)
    try:
        paths = plot(a.bag, a.out or a.bag.resolve().parent / 'plots')
    except bag.BagError as exc:
        print(f'tugdp plot: {exc}', file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0


if __name__ == '__main__':
    sys.exit(main())
