"""summary.json from a bag alone: scenario, seed and mode from its metadata, the metrics from
its messages, wall time and missed deadlines from the plant's outcome, rejected messages
from every node's exit counts, and the measured effect of the scenario's faults.

    ros2 run tugdp_analysis summary BAG [--out DIR] [--no-plots]

writes DIR/summary.json (DIR: the bag's parent, the run's folder), the figures (DIR/plots)
and the animation (DIR/berthing.mp4) unless --no-plots, and prints the closing table: what
`scripts/tugdp run` and the launch file (tugdp_bringup) do at the end of every run.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import bagseries
from tugdp_core import build as core_build
from tugdp_sim import bag, metrics
from tugdp_sim.bag import BagError
from tugdp_tug.tug import HOLDING, OFF, PUSHING, RAMPING

DIRECTIONS = ('+X', '-X', '+Y', '-Y', '+N', '-N')


def from_bag(bag_dir: Path) -> dict[str, Any]:
    series, info = bagseries.read_series(bag_dir)
    sc, custom = info['scenario'], info['custom_data']
    outcome = info['outcome']
    m = metrics.compute(series, sc)
    wall = float(outcome.wall_time_s) if outcome is not None else None
    rejected = {node: {t: int(r) for t, r in zip(e.topics, e.rejected, strict=True) if r}
                for node, e in info['exits'].items()}
    return {
        'scenario': custom.get('tugdp.scenario', sc.name),
        'seed': int(custom.get('tugdp.seed', sc['run.seed'])),
        'mode': custom.get('tugdp.mode', 'nodes'),
        'sim_duration_s': m.pop('sim_duration_s'),
        'wall_time_s': wall,
        'real_time_factor': None if not wall else float(series['t'][-1]) / wall,
        'steps': m.pop('steps'),
        'missed_deadlines': int(outcome.missed_deadlines) if outcome is not None else 0,
        **m,
        'rejected_messages': {n: r for n, r in sorted(rejected.items()) if r},
        'faults': fault_effects(series, sc, info['fleet_events']),
        'consequence': consequence(series),
        'bag': str(Path(bag_dir)),
        'bag_state': bag_state(bag_dir, series, custom),
        'message_counts': dict(sorted(info['counts'].items())),
    }


def bag_state(bag_dir: Path, series: dict[str, np.ndarray], custom: dict[str, str]) -> dict[str, Any]:
    """Whether the bag was finished (a recorder that crashed or ran out of disk leaves its
    complete chunks only), and the last step of the plant's state it holds (the series has
    one row per step from 0)."""
    cond = bag.condition(bag_dir)
    t = series['t']
    return {'partial': not cond.finished, 'metadata_state': custom.get(bag.BAG_STATE, ''),
            'last_step': int(t.size - 1), 'last_t_s': float(t[-1]), 'unreadable_bytes': cond.lost_bytes,
            'cut': cond.cut}


def _max(x: np.ndarray) -> float | None:
    return float(x.max()) if x.size else None


def consequence(s: dict[str, np.ndarray]) -> dict[str, Any]:
    """dp/consequence over the run: seconds at each level (a step counts one period), the
    first time at WARN or worse (s) and the smallest margin seen (finite; None if none)."""
    level, margin = s['consequence_level'], s['consequence_margin']
    h = float(s['t'][1] - s['t'][0]) if s['t'].size > 1 else 0.0
    bad = np.flatnonzero(level >= 1)
    finite = margin[np.isfinite(margin)]
    return {'seconds': {name: float(np.sum(level == lv)) * h for lv, name in enumerate(('OK', 'WARN', 'ERROR'))},
            'first_warn_s': float(s['t'][bad[0]]) if bad.size else None,
            'worst_margin': float(finite.min()) if finite.size else None}


def fault_effects(s: dict[str, np.ndarray], sc: Any, fleet_events: list[dict[str, Any]] | None = None
                  ) -> dict[str, Any]:
    """What each fault of the scenario did, measured against the truth; `fleet_events`: each
    tug the plant counted lost or back, and how it saw it (the bag's system/fleet)."""
    t, eta = s['t'], s['eta']
    target = core_build.target(sc)
    to_b = np.hypot(eta[:, 0] - target[0], eta[:, 1] - target[1])
    obs = np.hypot(s['eta_hat'][:, 0] - eta[:, 0], s['eta_hat'][:, 1] - eta[:, 1])
    out: dict[str, Any] = {}
    if int(sc['faults.tug_lost']):
        t0, t1 = float(sc['faults.tug_lost_s']), float(sc['faults.tug_back_s'])
        during, after = (t >= t0) & (t < t1), t >= t1
        lost = ~s['available'].all(axis=1)
        out['tug_loss'] = {
            'tug': int(sc['faults.tug_lost']), 'lost_s': t0, 'back_s': t1,
            'steps_without_it': int(lost.sum()),
            'thrust_of_lost_tug_while_lost_n': _max(s['f'][lost, int(sc['faults.tug_lost']) - 1]),
            'unreachable_directions_while_lost': [
                d for d, u in zip(DIRECTIONS, np.any(np.asarray(s['unreachable'][lost], dtype=bool), axis=0).tolist(),
                                  strict=True) if u],
            'max_distance_to_b_100s_before_m': _max(to_b[(t >= t0 - 100.0) & (t < t0)]),
            'max_distance_to_b_during_m': _max(to_b[during]),
            'max_distance_to_b_after_m': _max(to_b[after]),
        }
    links = tug_links(s, float(sc['run.control_period_s']))
    for link in links:  # how the plant saw it go (none in-process: the fault is scheduled there)
        seen = [e for e in fleet_events or () if e['tug'] == f'tug_{link["tug"]}' and e['event'] == 'lost']
        link['lost_detected_by'] = seen[0]['detected_by'] if seen else (
            'scheduled (in-process)' if link['lost_from_s'] is not None else None)
    if links:
        out['tug_links'] = links
    if fleet_events:
        out['fleet_events'] = fleet_events
    start, end = (float(x) for x in sc['faults.gnss_outage_s'])
    if end > start:
        during, after = (t >= start) & (t < end), (t >= end) & (t < end + 60.0)
        before = (t >= start - 60.0) & (t < start)
        out['gnss_outage'] = {
            'start_s': start, 'end_s': end,
            'observer_max_error_before_m': _max(obs[before]),
            'observer_max_error_during_m': _max(obs[during]),
            'observer_error_at_end_m': float(obs[during][-1]) if during.any() else None,
            'observer_max_error_60s_after_m': _max(obs[after]),
            'max_time_without_fix_s': _max(s['since_fix_s'][during | after]),
            'max_distance_to_b_during_m': _max(to_b[during]),
        }
    p = float(sc['faults.gnss_outlier_probability'])
    if p > 0:
        y_true = eta[:, 0:2] + s['eta_w'][:, 0:2]
        off = np.hypot(*(s['y'][:, 0:2] - y_true).T)
        fix = s['position_valid']
        outlier = fix & (off > 0.5 * float(sc['faults.gnss_outlier_size_m']))
        out['gnss_outliers'] = {
            'probability': p, 'size_m': float(sc['faults.gnss_outlier_size_m']),
            'fixes': int(fix.sum()), 'outliers_injected': int(outlier.sum()),
            'rejected_by_gate': int(s['position_rejected'].sum()),
            'outliers_rejected': int((outlier & s['position_rejected']).sum()),
            'good_fixes_rejected': int((~outlier & s['position_rejected']).sum()),
        }
    return out


def tug_links(s: dict[str, np.ndarray], h: float) -> list[dict[str, Any]]:
    """Per tug, what its radio link and its loss policy did (none if every command came and no
    tug was lost, or the bag predates the tugs' states): the commands that did not reach it
    (its link lost them, or it was counted lost), time holding, ramping and off, when it was
    counted lost and back, and the thrust error, delivered minus commanded over each period
    (N): its RMS over the run, and its impulse (N s) while it was not pushing."""
    state, received, lost = s['tug_state'][1:], s['command_received'][1:], s['lost'][1:]  # about [t_k-1, t_k]
    if state.size == 0 or np.any(state < 0) or (received.all() and not lost.any()):
        return []
    error = s['force_delivered'][1:] - s['f'][:-1]
    t = s['t'][1:] - h  # the start of each period
    out = []
    for i in range(state.shape[1]):
        gone = np.flatnonzero(lost[:, i])
        back = np.flatnonzero(~lost[gone[0]:, i]) if gone.size else np.array([], dtype=int)
        off_duty = state[:, i] != PUSHING
        out.append({
            'tug': i + 1, 'commands_lost': int((~received[:, i]).sum()),
            'holding_s': float((state[:, i] == HOLDING).sum() * h),
            'ramping_s': float((state[:, i] == RAMPING).sum() * h),
            'off_s': float((state[:, i] == OFF).sum() * h),
            'lost_from_s': float(t[gone[0]]) if gone.size else None,
            'back_from_s': float(t[gone[0] + back[0]]) if back.size else None,
            'thrust_error_rms_n': float(np.sqrt(np.mean(error[:, i] ** 2))),
            'thrust_error_impulse_not_pushing_ns': float(np.abs(error[off_duty, i]).sum() * h),
            # what the allocator's capability analysis found unreachable while it was lost
            'unreachable_while_lost': [d for d, u in zip(DIRECTIONS, s['unreachable'][1:][lost[:, i]].any(axis=0),
                                                         strict=True) if u] if gone.size else [],
        })
    return out


# The closed-loop criteria on the final errors: the closing table's, and the Monte Carlo's first two.
POSITION_CRITERION_M = 0.02
HEADING_CRITERION_DEG = 0.2


def table(result: dict[str, Any], out: Path, bag_dir: Path, n_figures: int, video: Path | None = None,
          layout: str = '') -> str:
    """The run at a glance: final errors against the criteria, thrust, real time, files.
    Every number is summary.json's (which holds the rest)."""
    def verdict(value: float, limit: float) -> str:
        return 'pass' if value <= limit else 'FAIL'

    def largest(key: str, unit: str, scale: float = 1.0, digits: int = 3) -> tuple[str, str]:
        """The largest tug's value and which tug; '-' when the run is too short to have one."""
        values = [None if v is None else float(v) for v in result.get(key) or ()]
        known = [(v, i) for i, v in enumerate(values) if v is not None]
        if not known:
            return '-', 'run too short'
        v, i = max(known)
        return f'{scale * v:.{digits}f} {unit}', f'tug {i + 1}'

    pos, hdg = float(result['final_position_error_m']), float(result['final_heading_error_deg'])
    rtf = result.get('real_time_factor')
    wall = result.get('wall_time_s')
    rows = [
        ('final position error', f'{pos:.4f} m', f'<= {POSITION_CRITERION_M} m', verdict(pos, POSITION_CRITERION_M)),
        ('final heading error', f'{hdg:.3f} deg', f'<= {HEADING_CRITERION_DEG} deg',
         verdict(hdg, HEADING_CRITERION_DEG)),
        ('max tug thrust', f'{float(result["max_tug_thrust_n"]):.3f} N',
         f'a tug at its limit in {100 * float(result["tug_saturation_fraction"]):.1f}% of the steps', ''),
        ('thrust rate RMS, largest', *largest('thrust_rate_rms_n_per_s', 'N/s'), ''),
        ('thrust HF share, largest', *largest('thrust_hf_share', '%', 100.0, 1), ''),
        ('real-time factor', '-' if rtf is None else f'x{float(rtf):.1f}',
         '' if wall is None else f'{float(wall):.1f} s wall for {float(result["sim_duration_s"]):g} s sim', ''),
        ('missed deadlines', str(result['missed_deadlines']), '', ''),
    ]
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    head = f'tugdp run: {result["scenario"]}, seed {result["seed"]}, {result["mode"]}'
    lines = [head + (f' ({layout})' if layout else '')]
    lines += [f'  {a:<{w[0]}}  {b:>{w[1]}}  {c:<{w[2]}}  {d}'.rstrip() for a, b, c, d in rows]
    lines += [f'  files: {out / "summary.json"} (every metric), {bag_dir}, '
              + (f'{n_figures} figures in {out / "plots"}' if n_figures else 'no figures')
              + (f', the animation {video}' if video else '')]
    return '\n'.join(lines)


def write(out: Path, result: dict[str, Any]) -> Path:
    """`out`/summary.json, whole or not at all: written beside it and renamed, so a disk that
    fills leaves no empty or cut summary (OSError, the partial file removed)."""
    path, part = out / 'summary.json', out / 'summary.json.tmp'
    try:
        part.write_text(json.dumps(result, indent=2) + '\n')
        os.replace(part, path)
    except OSError:
        part.unlink(missing_ok=True)
        raise
    return path


def write_failed(bag_dir: Path, out: Path, error: str) -> str:
    """After a failed run: summary.json of what the bag holds (marked failed, and partial if
    the recorder could not finish it), and the end of the FAILED line that says so (for
    `scripts/tugdp run` and the launch file alike)."""
    try:
        cond = bag.condition(bag_dir)
    except BagError:
        return ''  # no bag at all: nothing recorded
    end = f't = {cond.t_end_ns * 1e-9:.1f} s' if cond.t_end_ns is not None else 'its start'
    note = '' if cond.finished else (f'; the bag was not finished: its complete part ends at {end} '
                                     f'(`scripts/tugdp recover {bag_dir}` makes it whole)')
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # the reader's own warning: said in this line
            result = from_bag(bag_dir)
        result['failed'] = error
        write(out, result)
    except (BagError, OSError, ValueError, KeyError, IndexError):
        return note + '; no summary.json (too little in the bag, or no room for it)'
    return note + f'; {out / "summary.json"} says what the bag holds'


def latency_of(bag_dir: Path, trace: Path) -> dict[str, Any]:
    """The run's end-to-end latencies (tugdp_analysis.latency) from its nodes' traces, with
    the sensors' rates and the fleet of the bag's scenario."""
    from tugdp_analysis import latency
    sc, _ = bagseries.read_scenario(bag_dir)
    h = float(sc['run.control_period_s'])
    return latency.summary(trace, h, core_build.rate_divider(float(sc['sensors.gnss_rate_hz']), h,
                                                            'sensors.gnss_rate_hz'),
                           str(sc['sensors.output']), len(sc['tugs.contact_x_m']))


def finish(bag_dir: Path, out: Path, plots: bool = True, layout: str = '', prog: str = 'summary') -> dict[str, Any]:
    """The end of a run: summary.json, the figures and the animation (if `plots`) in `out`,
    the closing table on stdout; warnings on stderr. BagError if the bag cannot be read."""
    result = from_bag(bag_dir)
    trace = out / 'logs' / 'trace'
    if trace.is_dir():  # the nodes' traces (a wall-clock run): wall-clock data, never in the bag
        result['latency_ms'] = latency_of(bag_dir, trace)
        from tugdp_analysis import latency
        result['timing'] = latency.inputs(out / 'logs')  # the nodes' reports: input ages, watchdogs
    out.mkdir(parents=True, exist_ok=True)
    write(out, result)
    if result['missed_deadlines']:
        print(f'{prog}: WARNING: {result["missed_deadlines"]} missed deadlines (the plant held the last tug '
              'command); this run is not the lockstep reference', file=sys.stderr)
    figures: list[Path] = []
    video = None
    if plots:
        from tugdp_analysis import animate, plot  # matplotlib: only when drawing
        figures = plot.plot(bag_dir, out / 'plots')
        if 'latency_ms' in result:  # off the lockstep: its timing as a figure too
            figures.append(plot.fig_latency(result['latency_ms'], result.get('timing'),
                                            out / 'plots' / plot.LATENCY_FIGURE))
        try:
            video = animate.animate(bag_dir, out / 'berthing.mp4')
        except (BagError, animate.AnimateError) as exc:
            print(f'{prog}: WARNING: no animation: {exc}', file=sys.stderr)
    print(table(result, out, bag_dir, len(figures), video, layout=layout), flush=True)
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='summary', description=__doc__.split('\n\n')[0])
    ap.add_argument('bag', type=Path, help='a run\'s bag folder (or its .mcap file)')
    ap.add_argument('--out', type=Path, help='where summary.json, plots/ and berthing.mp4 go (default: the folder '
                                             'holding the bag)')
    ap.add_argument('--no-plots', action='store_true', help='summary.json and the table only')
    ap.add_argument('--layout', default='', help='the layout to name in the table (processes, composed)')
    ap.add_argument('--failed', metavar='CAUSE', help='the run failed (CAUSE): summary.json of what the bag holds, '
                                                     'marked failed (and partial if the bag was not finished), '
                                                     'no figures, one line; exit 1')
    args = ap.parse_args(argv)
    bag_dir = args.bag if args.bag.is_dir() or args.bag.suffix != '.mcap' else args.bag.parent
    if args.failed is not None:
        note = write_failed(bag_dir, args.out or bag_dir.resolve().parent, args.failed)
        print(f'summary: FAILED: {args.failed}{note}', file=sys.stderr, flush=True)
        return 1
    try:
        finish(bag_dir, args.out or bag_dir.resolve().parent, plots=not args.no_plots, layout=args.layout)
    except BagError as exc:
        print(f'summary: {exc}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
