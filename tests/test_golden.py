"""The golden bag: recorded by the project's node system; regenerate it with `scripts/tugdp golden`
when behaviour changes on purpose."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).parent / 'data' / 'golden'
# The control plane, not data: the golden bag's (from before its types: String words, DiagnosticArray
# statuses) and today's
CONTROL_PLANE = ('/system/ready', '/diagnostics', '/system/exit', '/system/outcome', '/system/fleet')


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
    from tugdp_dev.golden import GOLDEN as SPEC
    from tugdp_sim import bag, closed_loop
    sc, custom = bagseries.read_scenario(GOLDEN / 'bag')
    assert (custom['tugdp.seed'], sc['run.duration_s']) == (str(SPEC['seed']), SPEC['duration_s'])
    f = tmp_path / 'scenario.yaml'
    f.write_bytes(bag.attachment(GOLDEN / 'bag', bagseries.SCENARIO_ATTACHMENT))
    run = closed_loop.simulate(sc, seed=SPEC['seed'], keep=True)
    bagseries.write_inprocess(run, tmp_path / 'now', f, 1.0)
    old: dict[str, dict[int, object]] = {}
    new: dict[str, dict[int, object]] = {}
    decode = bagseries.Decoder()  # the golden bag may predate today's message definitions
    added: dict[str, set[str]] = {}  # fields added since the golden bag was recorded: not in it, not compared
    for src, dst in ((GOLDEN / 'bag', old), (tmp_path / 'now', new)):
        for m in bag.read(src):
            if m.topic not in CONTROL_PLANE:
                dst.setdefault(m.topic, {})[m.log_time_ns] = decode(m)
                if src == GOLDEN / 'bag':
                    added.setdefault(m.topic, set()).update(decode.added(m))
    assert added['/observer/state'] >= {'covariance', 'omega_hat'}  # the golden bag predates them
    # the recorded data topics (dp/consequence the 10th), and the scene's if the stored scenario has one
    # and each tug's report (a bag from before the tugs were nodes has none)
    scenes = scene_core.from_values(sc).count()
    reports = sum(1 for t in old if graph.base_topic(t.lstrip('/')) in graph.FLEET_TOPICS)
    assert reports in (0, len(sc['tugs.contact_x_m']))
    assert set(old) == set(new) and len(old) == 10 + reports + (len(graph.AT_SCENE_RATE) if scenes else 0)
    for topic in old:
        n, worst, problems = compare(old[topic], new[topic], added[topic])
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


# TugCommand as it was before any number of tugs was allowed: fixed arrays of 4, no `available`
OLD_TUG_COMMAND = """std_msgs/Header header
float64[4] force
float64[4] push_angle
float64[4] contact_x
float64[4] contact_y
"""
HEADER = 'builtin_interfaces/Time stamp\nstring frame_id\n'
TIME = 'int32 sec\nuint32 nanosec\n'


def test_a_message_of_an_older_definition_is_decoded_with_the_one_its_bag_stores() -> None:
    """A bag stores each type's definition (MCAP schema, ros2msg): a message recorded under an
    older one is decoded with it and copied into today's class; a field added since keeps its
    default. Today's definition is decoded directly."""
    from rclpy.serialization import serialize_message
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from tugdp_analysis.bagseries import Decoder
    from tugdp_msgs.msg import TugCommand
    from tugdp_sim import bag
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(TIME, 'builtin_interfaces/msg/Time')
                   | get_types_from_msg(HEADER, 'std_msgs/msg/Header')
                   | get_types_from_msg(OLD_TUG_COMMAND, 'tugdp_msgs/msg/TugCommand'))
    Old, Header, Time = (store.types[n] for n in ('tugdp_msgs/msg/TugCommand', 'std_msgs/msg/Header',
                                                   'builtin_interfaces/msg/Time'))
    force = np.array([0.1, 0.2, 0.3, 0.4])
    old = Old(header=Header(stamp=Time(sec=12, nanosec=300_000_000), frame_id='base_link_frd'), force=force,
              push_angle=np.array([1.5, -1.5, 1.5, -1.5]), contact_x=np.array([0.5, 0.5, -0.5, -0.5]),
              contact_y=np.array([0.2, -0.2, 0.2, -0.2]))
    schema = (OLD_TUG_COMMAND + f'\n{bag.SEPARATOR}\nMSG: std_msgs/Header\n' + HEADER
              + f'\n{bag.SEPARATOR}\nMSG: builtin_interfaces/Time\n' + TIME)
    decode = Decoder()
    m = decode(bag.Message('/tugs/command', 'tugdp_msgs/msg/TugCommand', 12_300_000_000,
                           bytes(store.serialize_cdr(old, 'tugdp_msgs/msg/TugCommand')), schema))
    assert isinstance(m, TugCommand) and list(m.force) == force.tolist() and list(m.contact_y) == [0.2, -0.2, 0.2, -0.2]
    assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (12, 300_000_000, 'base_link_frd')
    assert list(m.available) == []  # not in the recorded definition: today's default
    now = TugCommand(force=[0.5] * 6, available=[True] * 6)
    again = decode(bag.Message('/tugs/command', 'tugdp_msgs/msg/TugCommand', 0, serialize_message(now),
                               bag.message_definition('tugdp_msgs/msg/TugCommand')))
    assert list(again.force) == [0.5] * 6 and list(again.available) == [True] * 6
