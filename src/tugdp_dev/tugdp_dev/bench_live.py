"""`scripts/tugdp bench --live-only`: what the live view costs the lockstep when it is on.

The node system on the scenario (paper, unpaced: --real-time-factor 0, so that any cost shows
as wall time) with `--live` and a viewer subscribed to every channel (tugdp_analysis.live.watch
in a thread of the bench: what Foxglove does with every panel open), against the same run
without, in alternating pairs, best of each (on a shared machine other load only adds time);
also the live process's own CPU per step and how many messages the viewer got. Off, the live
view costs nothing: no process, no reader.

Writes docs/data/live_bench.json with --doc and renders the block `live-view` of
docs/visualisation.md from it.
"""
from __future__ import annotations

import asyncio
import json
import re
import threading
from pathlib import Path
from typing import Any

from tugdp_analysis import live
from tugdp_core import graph, scenario
from tugdp_dev import bench_doc, benchrun, checkout

ROOT = checkout.ROOT
DATA = ROOT / 'docs' / 'data' / 'live_bench.json'
DOC = ROOT / 'docs' / 'visualisation.md'
CPU = re.compile(r'cpu_s (\d+\.\d+)')


def watched(sc: scenario.Scenario, work: Path, label: str) -> dict[str, Any]:
    """One unpaced lockstep run with the live view on and a viewer taking every channel."""
    port, running, seen = live.free_port(), [True], {}

    def viewer() -> None:
        try:
            seen.update(asyncio.run(live.watch(port, lambda: running[0], connect_s=120.0)))
        except OSError as exc:
            seen['error'] = str(exc)

    thread = threading.Thread(target=viewer, daemon=True)
    thread.start()
    try:
        run = benchrun.lockstep(sc, work, label, trace=False, extra=('--live', str(port), '--real-time-factor', '0'))
    finally:
        running[0] = False
        thread.join(timeout=30.0)
    if 'error' in seen or not seen.get('got'):
        raise benchrun.BenchError(f'live run {label}: the viewer got nothing ({seen.get("error", "no messages")})')
    cpu = CPU.findall((work / label / 'logs' / 'live.log').read_text())
    if not cpu:
        raise benchrun.BenchError(f'live run {label}: the live view wrote no CPU time (see {work / label / "logs"})')
    return {**run, 'live_cpu_ms_per_step': 1e3 * float(cpu[-1]) / run['steps'],
            'viewer_messages': sum(len(m) for m in seen['got'].values()),
            'viewer_ship_states': len(seen['got'].get('/' + graph.SHIP_STATE, []))}


def measure(sc: scenario.Scenario, work: Path, sim_s: float, pairs: int) -> dict[str, Any]:
    """ms per step with the live view on (and watched) and off, `pairs` ABBA pairs of sim_s runs."""
    runs = benchrun.alternating(sc, work, sim_s, pairs, 'live', {'with': {}, 'without': {}}, runners={'with': watched})
    walls = {label: [r['ms_per_step'] for r in rs] for label, rs in runs.items()}
    return {'scenario': sc.name, 'sim_s': sim_s, 'pairs': pairs, 'steps': runs['with'][0]['steps'],
            'control_period_s': float(sc['run.control_period_s']),
            'with_ms_per_step': walls['with'], 'without_ms_per_step': walls['without'],
            'live_cpu_ms_per_step': [r['live_cpu_ms_per_step'] for r in runs['with']],
            'viewer_messages': [r['viewer_messages'] for r in runs['with']],
            'viewer_ship_states': [r['viewer_ship_states'] for r in runs['with']],
            'slowdown': min(walls['with']) / min(walls['without'])}


def line(r: dict[str, Any]) -> str:
    return (f'  live_slowdown {r["slowdown"]:.3f}: {min(r["with_ms_per_step"]):.3f} ms/step with the live view on '
            f'and a viewer taking every channel, {min(r["without_ms_per_step"]):.3f} without (best of {r["pairs"]} '
            f'unpaced runs of {r["sim_s"]:g} s each); the live process {min(r["live_cpu_ms_per_step"]):.3f} ms of CPU '
            f'a step; the viewer got {min(r["viewer_messages"])} messages a run or more')


def block(r: dict[str, Any]) -> str:
    """The `live-view` block of docs/visualisation.md."""
    return bench_doc.block(
        f'Measured by `scripts/tugdp bench --live-only --doc` ({r["scenario"]}, {r["pairs"]} alternating pairs of '
        f'unpaced {r["sim_s"]:g} s runs, best of each): {min(r["with_ms_per_step"]):.3f} ms a step with the live '
        f'view on and a viewer taking every channel, {min(r["without_ms_per_step"]):.3f} ms without, a slowdown of '
        f'{r["slowdown"]:.3f} ({bench_doc.listing(r["with_ms_per_step"])} and '
        f'{bench_doc.listing(r["without_ms_per_step"])} ms per run); the live process itself '
        f'{bench_doc.listing(r["live_cpu_ms_per_step"])} ms of CPU a step; the viewer got '
        f'{bench_doc.listing([float(n) for n in r["viewer_messages"]], ".0f")} messages, '
        f'{bench_doc.listing([float(n) for n in r["viewer_ship_states"]], ".0f")} of the {r["steps"] + 1} ship states. '
        f'Paced at x1, as `--live` runs by default, a step lasts {1e3 * r["control_period_s"]:g} ms: the live '
        f'process then takes about {100 * min(r["live_cpu_ms_per_step"]) / (1e3 * r["control_period_s"]):.0f} % '
        'of one core.')


def render(r: dict[str, Any], check: bool = False) -> bool:
    """Rewrite the block from `r` (unless `check`); whether the document differed."""
    return bench_doc.rewrite(DOC, {'live-view': block(r)}, check)


def main(sc: scenario.Scenario, work: Path, quick: bool, doc: bool, out: Path | None) -> int:
    r = measure(sc, work, 30.0 if quick else 300.0, 1 if quick else 3)
    target = DATA if doc else out
    if target is not None:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(r, indent=2) + '\n')
    if doc:
        render(r)
    print(line(r))
    return 0
