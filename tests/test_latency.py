"""End-to-end latency from the nodes' traces (tugdp_analysis.latency): a GNSS sample followed
by its stamp from the sensors' publish to each tug's receipt of the command, against a
hand-made trace."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from tugdp_analysis import latency

H_NS = 100_000_000


def _write(folder: Path, node: str, rows: list[list]) -> None:
    (folder / f'{node}.trace.json').write_text(json.dumps(rows))


def test_a_gnss_sample_is_followed_to_each_tug_by_its_stamp(tmp_path: Path) -> None:
    ms = 1_000_000
    # the sensors publish every step; the GNSS samples at every other one (divider 2)
    _write(tmp_path, 'sensors', [[k * H_NS + 1 * ms, 'publish', '/sensors/measurement', k * H_NS] for k in range(6)])
    _write(tmp_path, 'allocator', [[k * H_NS + 5 * ms, 'publish', '/tugs/command', k * H_NS] for k in range(6)])
    _write(tmp_path, 'plant', [[k * H_NS + 6 * ms, 'received', '/tugs/command', k * H_NS] for k in range(6)]
           + [[0, 'received', '/system/ready', -1]])
    _write(tmp_path, 'tug_1', [[k * H_NS + (8 + k) * ms, 'received', '/tugs/command', k * H_NS] for k in range(6)])
    _write(tmp_path, 'tug_2', [[k * H_NS + 9 * ms, 'received', '/tugs/command', k * H_NS] for k in range(5)])
    s = latency.summary(tmp_path, 0.1, 2, 'measurement', 2)
    g = s['gnss_to_command']
    # steps 0, 2, 4: tug_1 after 7, 9, 11 ms; tug_2 after 8 ms each
    assert g['n'] == 6 and g['max'] == pytest.approx(11.0) and g['p50'] == pytest.approx(8.0)
    assert sum(g['counts']) == 6
    c = s['command_to_plant']
    assert c['n'] == 6 and c['p50'] == pytest.approx(1.0) and c['p99'] == pytest.approx(1.0)


def test_no_trace_is_named(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match=r'no \*\.trace\.json'):
        latency.summary(tmp_path, 0.1, 2, 'measurement', 4)
