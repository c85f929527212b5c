"""The golden bag: recorded by the project's node system; regenerate it with `scripts/tugdp golden`
when behaviour changes on purpose."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / 'data' / 'golden'


def test_golden_summary_is_reproduced_from_its_bag() -> None:
    from tugdp_analysis import summary
    stored = json.loads((GOLDEN / 'summary.json').read_text())
    again = summary.from_bag(GOLDEN / 'bag')
    assert stored['mode'] == 'nodes'
    # where the bag is and the state of its file are not the run's
    assert {k: v for k, v in again.items() if k not in ('bag', 'bag_state')} == \
        {k: v for k, v in stored.items() if k not in ('bag', 'bag_state')}
    assert again['bag_state']['partial'] is False and again['bag_state']['last_step'] == again['steps']


@pytest.mark.slow
def test_todays_code_reproduces_the_golden_run(tmp_path: Path) -> None:
    """Regression guard: the in-process loop of today's code gives the golden messages."""
    from tugdp_analysis import bagseries
    from tugdp_analysis.replay import compare
    from tugdp_core import graph
    from tugdp_core import scene as scene_core
    from tugdp_sim import bag, closed_loop
    from tugdp_tools.golden import GOLDEN as SPEC
    sc, custom = bagseries.read_scenario(GOLDEN / 'bag')
    assert (custom['tugdp.seed'], sc['run.duration_s']) == (str(SPEC['seed']), SPEC['duration_s'])
    f = tmp_path / 'scenario.yaml'
    f.write_bytes(bag.attachment(GOLDEN / 'bag', bagseries.SCENARIO_ATTACHMENT))
    run = closed_loop.simulate(sc, seed=SPEC['seed'])
    bagseries.write_inprocess(run, tmp_path / 'now', f, 1.0)
    old: dict[str, dict[int, object]] = {}
    new: dict[str, dict[int, object]] = {}
    decode = bagseries.Decoder()  # the golden bag may predate today's message definitions
    for src, dst in ((GOLDEN / 'bag', old), (tmp_path / 'now', new)):
        for m in bag.read(src):
            if m.topic not in ('/system/ready', '/diagnostics'):
                dst.setdefault(m.topic, {})[m.log_time_ns] = decode(m)
    # the recorded data topics (dp/consequence the 10th), and the scene's if the stored scenario has one
    # and each tug's report (a bag from before the tugs were nodes has none)
    scenes = scene_core.from_values(sc).count()
    reports = sum(1 for t in old if graph.base_topic(t.lstrip('/')) in graph.FLEET_TOPICS)
    assert reports in (0, len(sc['tugs.contact_x_m']))
    assert set(old) == set(new) and len(old) == 10 + reports + (len(graph.AT_SCENE_RATE) if scenes else 0)
    for topic in old:
        n, worst, problems = compare(old[topic], new[topic])
        steps = round(SPEC['duration_s'] / 0.1)
        report = graph.base_topic(topic.lstrip('/')) in graph.FLEET_TOPICS  # steps 0..N-1
        assert n == (scenes if topic.lstrip('/') in graph.AT_SCENE_RATE else steps if report else steps + 1)
        assert worst <= 1e-9 and not problems, (topic, worst, problems[:3])


@pytest.mark.system
@pytest.mark.parametrize('node', ['observer'])
def test_golden_replays_into_a_fresh_node(node: str) -> None:
    import os
    import subprocess
    import sys
    r = subprocess.run([sys.executable, '-m', 'tugdp_analysis.replay', str(GOLDEN / 'bag'), '--node', node],
                       env=dict(os.environ), capture_output=True, text=True, timeout=120,
                       cwd=Path(__file__).resolve().parent.parent)
    assert r.returncode == 0 and 'equal' in r.stdout, r.stdout + r.stderr
