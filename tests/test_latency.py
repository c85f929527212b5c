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


def test_the_nodes_reports_give_input_ages_stale_inputs_watchdogs_and_the_plants_command_age(tmp_path: Path) -> None:
    from tugdp_core.realtime import Histogram
    ages = Histogram([1.0, 2.0, 30.0]).summary()
    (tmp_path / 'observer.json').write_text(json.dumps({
        'node': 'observer', 'inputs': {'age_ms': {'tugs/status': ages}, 'age_steps': {'tugs/status': {'0': 2, '1': 1}},
                                       'stale': {'tugs/status': 2}},
        'watchdogs': {'sensors/measurement': {'limit_ms': 60.0, 'fired': 1, 'worst_ms': 140.0}}}))
    (tmp_path / 'smc.json').write_text(json.dumps({
        'node': 'smc', 'inputs': {'age_ms': {}, 'age_steps': {}, 'stale': {'guidance/reference': 0}},
        'watchdogs': {'observer/state': {'limit_ms': 60.0, 'fired': 2, 'worst_ms': 90.0}}}))
    (tmp_path / 'plant.json').write_text(json.dumps({'node': 'plant', 'command_age_ms': ages, 'late_periods': [3, 9]}))
    (tmp_path / 'launcher.json').write_text(json.dumps({'kills': []}))  # not a node's report
    (tmp_path / 'cut.json').write_text('{"node": ')  # a report cut short: left out
    t = latency.inputs(tmp_path)
    assert t['input_age_ms'] == {'observer': {'tugs/status': {k: ages[k] for k in ('n', 'p50', 'p99', 'max')}},
                                 'smc': {}}
    assert t['stale_inputs'] == {'observer': {'tugs/status': 2}} and t['watchdogs_fired'] == 3
    assert t['command_age_at_plant_ms'] == ages and t['late_periods'] == 2


@pytest.mark.slow  # matplotlib
def test_the_latency_figure_draws_each_histogram(tmp_path: Path) -> None:
    from tugdp_analysis import plot
    from tugdp_core.realtime import Histogram
    h = Histogram([5.0, 7.5, 9.0, 40.0]).summary()
    path = plot.fig_latency({'gnss_to_command': h, 'command_to_plant': Histogram().summary()},
                            {'command_age_at_plant_ms': h}, tmp_path / 'latency.png')
    assert path.stat().st_size > 10_000
