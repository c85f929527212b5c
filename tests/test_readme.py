"""README.md's "by hand" block runs as written: the parameters file from tugdp_sim.launching,
every node started alone as `ros2 run` starts it, all ending by themselves with a complete bag.

ros2cli is not installable here, so `ros2 run PKG EXE ARGS` is a shell function doing what
ros2run does: execute <prefix>/lib/PKG/EXE ARGS for the first prefix of AMENT_PREFIX_PATH that
has it."""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

from tugdp_core import graph
from tugdp_sim import bag

ROOT = Path(__file__).resolve().parent.parent
ROS2_RUN = r'''
ros2() {
    [ "$1" = run ] || { echo "ros2 $1: only 'ros2 run' stands in here" >&2; return 2; }
    local pkg=$2 exe=$3 d
    shift 3
    for d in ${AMENT_PREFIX_PATH//:/ }; do
        if [ -x "$d/lib/$pkg/$exe" ]; then "$d/lib/$pkg/$exe" "$@"; return; fi
    done
    echo "ros2 run: no executable $exe in package $pkg" >&2
    return 1
}
'''


def by_hand_block() -> str:
    """The README's code block that starts the nodes one by one."""
    blocks = re.findall(r'^```\n(.*?)^```', (ROOT / 'README.md').read_text(), re.M | re.S)
    found = [b for b in blocks if 'ros2 run tugdp_sim plant' in b]
    assert len(found) == 1, 'README.md: expected one block starting the nodes by hand'
    return found[0]


def test_the_by_hand_block_starts_every_node_of_the_graph() -> None:
    block = by_hand_block()
    started = re.findall(r'^(?:for i in 1 2 3 4; do )?ros2 run (\w+) (\w+) \$P', block, re.M)
    assert sorted(started) == sorted((graph.NODES[n].package, graph.NODES[n].executable) for n in graph.nodes())
    assert 'for i in 1 2 3 4; do ros2 run tugdp_tug tug $P -r __ns:=/tug_$i & done' in block  # paper's four tugs


@pytest.mark.system
def test_the_by_hand_block_runs_as_written(tmp_path: Path) -> None:
    script = tmp_path / 'by_hand.sh'
    script.write_text('set -e\n' + ROS2_RUN + by_hand_block())
    r = subprocess.run(['bash', str(script)], cwd=tmp_path, env=dict(os.environ), capture_output=True, text=True,
                       timeout=180)
    assert r.returncode == 0, r.stderr[-3000:]
    messages = list(bag.read(tmp_path / 'runs' / 'demo' / 'bag'))
    clock = [m for m in messages if m.topic == '/clock']
    assert len(clock) == round(10.0 / 0.1) + 1  # duration='10' in the block: every step recorded
    from rclpy.serialization import deserialize_message

    from tugdp_msgs.msg import NodeExit
    names = {deserialize_message(m.data, NodeExit).node for m in messages if m.topic == '/system/exit'}
    assert names == set(graph.start_order(4))  # each node's exit counts
    assert sum(m.topic == '/system/outcome' for m in messages) == 1  # the plant's outcome
