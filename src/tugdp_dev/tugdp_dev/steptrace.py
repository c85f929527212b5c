"""Where a lockstep step's wall time goes: the median timeline of one step across the nodes.

Run the system with TUGDP_TRACE_DIR=DIR (scripts/tugdp bench does): every node times each
publish and receive on the monotonic clock (shared by all processes) and writes
DIR/<node>.trace.json at exit. Step k starts when the plant publishes ship/state k; every
other event of step k is placed against that start, and the medians over the steps are the
timeline (first 10 % of the steps skipped as warm-up).

    python -m tugdp_dev.steptrace DIR
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any, TypedDict

START = ('plant', 'publish', '/ship/state')
IGNORED = ('/system/ready', '/system/exit', '/system/outcome', '/system/fleet')  # the control plane: not per step


class Event(TypedDict):
    """One event of the median step: when (us after the step's start), which node, what, on which topic."""
    t_us: float
    node: str
    event: str
    topic: str


def timeline(trace_dir: Path) -> dict[str, Any]:
    """{'step_us': median step, 'events': [{'t_us', 'node', 'event', 'topic'}, ...] sorted by t}."""
    files = sorted(trace_dir.glob('*.trace.json'))
    if not files:
        raise FileNotFoundError(f'{trace_dir}: no *.trace.json (run with TUGDP_TRACE_DIR={trace_dir})')
    events: dict[tuple[str, str, str], list[int]] = defaultdict(list)
    for f in files:
        node = f.name[:-len('.trace.json')]
        for t_ns, event, topic, *_ in json.loads(f.read_text()):  # (and the message's stamp)
            if topic not in IGNORED:
                events[(node, event, topic)].append(int(t_ns))
    starts = events.get(START)
    if not starts or len(starts) < 20:
        raise ValueError(f'{trace_dir}: too few steps traced ({len(starts or [])}) to place a timeline')
    first = len(starts) // 10
    last = len(starts) - 1  # the last step may be cut short at the end
    rows: list[Event] = []
    for (node, event, topic), ts in events.items():
        if len(ts) < last:
            continue  # not once per step (a receive of a topic not every step sends)
        rows.append({'t_us': statistics.median((ts[k] - starts[k]) * 1e-3 for k in range(first, last)),
                     'node': node, 'event': event, 'topic': topic})
    rows.sort(key=lambda r: r['t_us'])
    step = statistics.median((starts[k + 1] - starts[k]) * 1e-3 for k in range(first, last))
    return {'step_us': step, 'events': rows}


def table(tl: dict[str, Any]) -> str:
    lines = [f'median step {tl["step_us"]:.0f} us; events from the plant publishing ship/state:']
    lines += [f'  {r["t_us"]:7.0f} us  {r["node"]:<10} {r["event"]:<10} {r["topic"]}' for r in tl['events']]
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('dir', type=Path)
    args = ap.parse_args(argv)
    try:
        print(table(timeline(args.dir)))
    except (OSError, ValueError) as exc:
        print(f'tugdp steptrace: {exc}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
