"""summary.json from a bag alone: scenario, seed and mode from its metadata, the metrics from
its messages, wall time and missed deadlines from the plant's final diagnostics."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from tugdp_sim import build, metrics
from tugdp_tools import bagseries


def from_bag(bag_dir: Path) -> dict[str, Any]:
    series, info = bagseries.read_series(bag_dir)
    sc = info['scenario']
    _, custom = bagseries.read_scenario(bag_dir)
    diag = info['diagnostics']
    m = metrics.compute(series, build.target(sc), float(sc['run.transient_s']))
    wall = float(diag['wall_time_s']) if 'wall_time_s' in diag else None
    return {
        'scenario': custom.get('tugdp.scenario', sc.name),
        'seed': int(custom.get('tugdp.seed', sc['run.seed'])),
        'mode': custom.get('tugdp.mode', 'nodes'),
        'sim_duration_s': m.pop('sim_duration_s'),
        'wall_time_s': wall,
        'real_time_factor': None if not wall else float(series['t'][-1]) / wall,
        'steps': m.pop('steps'),
        'missed_deadlines': int(diag.get('missed_deadlines', 0)),
        **m,
        'bag': str(Path(bag_dir)),
        'message_counts': dict(sorted(info['counts'].items())),
    }
