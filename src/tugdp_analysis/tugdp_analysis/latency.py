"""End-to-end latency of a run from its nodes' traces (TUGDP_TRACE_DIR: every publish and
receive on the steady clock, which every process on the machine shares, with the message's
stamp). A GNSS sample is followed through the chain by its stamp: every stage stamps what it
computes with the stamp of the step it computed it from, so the tug command stamped t_k is the
one computed from the measurement of t_k. Pure Python; wall-clock data, so it is never in the
bag: scripts/tugdp run --clock wall writes the traces to logs/trace and this summary into
summary.json (`latency_ms`).

    gnss_to_command: from the sensors' publishing of a GNSS sample (sensors/measurement at a
        step the GNSS samples at; sensors/fix with NavSatFix drivers) to each tug's receipt of
        the tug command stamped the same, in ms.
    command_to_plant: from the allocator's publishing of a command to the plant's receipt of it.

And from the nodes' reports (`inputs`, summary.json `timing`): each input's age when used,
what was stale, the watchdogs, the command's age at the plant.
"""
from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

from tugdp_core import graph
from tugdp_core.realtime import Histogram


def events(trace_dir: Path) -> dict[tuple[str, str, str], dict[int, int]]:
    """(node, event, topic) -> {stamp (ns): the first time it happened (ns, steady clock)}."""
    files = sorted(trace_dir.glob('*.trace.json'))
    if not files:
        raise FileNotFoundError(f'{trace_dir}: no *.trace.json (the nodes ran without TUGDP_TRACE_DIR)')
    out: dict[tuple[str, str, str], dict[int, int]] = defaultdict(dict)
    for f in files:
        node = f.name[:-len('.trace.json')]
        for row in json.loads(f.read_text()):
            if len(row) < 4 or row[3] < 0:
                continue  # a trace without stamps, or a message without one
            t_ns, event, topic, stamp = row[:4]
            out[(node, event, topic)].setdefault(int(stamp), int(t_ns))
    return out


def summary(trace_dir: Path, h_s: float, gnss_divider: int, sensors_output: str, tugs: int) -> dict[str, Any]:
    """The run's latency histograms (tugdp_core.realtime.Histogram summaries, ms)."""
    ev = events(trace_dir)
    h_ns = graph.period_ns(h_s)
    if sensors_output == 'navsatfix':
        source = ev.get(('drivers', 'publish', '/' + graph.GNSS_FIX), {})
    else:
        source = {s: t for s, t in ev.get(('sensors', 'publish', '/' + graph.MEASUREMENT), {}).items()
                  if (s // h_ns) % gnss_divider == 0}
    to_tugs = Histogram()
    for i in range(1, tugs + 1):
        got = ev.get((f'tug_{i}', 'received', '/' + graph.TUG_COMMAND), {})
        for stamp, t in source.items():
            if stamp in got:
                to_tugs.add((got[stamp] - t) * 1e-6)
    sent = ev.get(('allocator', 'publish', '/' + graph.TUG_COMMAND), {})
    at_plant = ev.get((graph.TIME_AUTHORITY, 'received', '/' + graph.TUG_COMMAND), {})
    to_plant = Histogram([(at_plant[s] - t) * 1e-6 for s, t in sent.items() if s in at_plant])
    return {'gnss_to_command': to_tugs.summary(), 'command_to_plant': to_plant.summary()}


def inputs(logs: Path) -> dict[str, Any]:
    """What the nodes' reports (logs/<node>.json) say of timing off the lockstep: each input's
    age when a stage used it (wall ms: n, p50, p99, max; and in steps), the stale ones, each
    watchdog's episodes and longest silence, and the command's age at the plant."""
    out: dict[str, Any] = {'input_age_ms': {}, 'input_age_steps': {}, 'stale_inputs': {}, 'watchdogs': {},
                           'watchdogs_fired': 0}
    for f in sorted(logs.glob('*.json')):
        try:
            report = json.loads(f.read_text())
        except (OSError, ValueError):
            continue  # not a node's report (launcher.json is one too), or cut
        if not isinstance(report, dict) or 'node' not in report:
            continue
        node = str(report['node'])
        got = report.get('inputs')
        if got:
            out['input_age_ms'][node] = {t: {k: s[k] for k in ('n', 'p50', 'p99', 'max')}
                                         for t, s in got['age_ms'].items()}
            out['input_age_steps'][node] = got['age_steps']
            stale = {t: n for t, n in got['stale'].items() if n}
            if stale:
                out['stale_inputs'][node] = stale
        dogs = report.get('watchdogs')
        if dogs:
            out['watchdogs'][node] = dogs
            out['watchdogs_fired'] += sum(int(d['fired']) for d in dogs.values())
        if node == graph.TIME_AUTHORITY and 'command_age_ms' in report:
            out['command_age_at_plant_ms'] = report['command_age_ms']  # a histogram summary, bins and all
            out['late_periods'] = len(report.get('late_periods', ()))
    return out
