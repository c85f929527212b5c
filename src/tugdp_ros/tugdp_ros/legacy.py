"""The control plane of bags recorded before it was typed, read into today's messages; kept
apart, for that alone (tugdp_ros.control writes today's). Then, system/ready carried
std_msgs/String words and the run's outcome, each node's exit counts and the fleet events were
diagnostic_msgs/DiagnosticArray statuses on /diagnostics:

    <node>                                 a node ready
    tug_i join <nonce>                     a tug asks to join
    plant grants tug_i <nonce> from <k>    the plant sums its reports from step k
    plant lost tug_i                       the plant counts it lost
    tugdp_launcher@<k> [tug_i]             the launcher played the fault of gate k
    status tugdp/plant (hardware_id simulation): steps, steps_expected, missed_deadlines,
        stale_commands, wall_time_s, lost_tugs (a comma list)
    status tugdp/fleet (hardware_id fleet): tug (tug_i), event, detected_by; message
    status tugdp/<node> (hardware_id tugdp): `received <topic>`, `rejected <topic>` counts
"""
from __future__ import annotations

from typing import Any

from tugdp_core.graph import LAUNCHER, tug_of
from tugdp_msgs.msg import FleetEvent, Handshake, NodeExit, RunOutcome
from tugdp_ros import control

READY = '/system/ready'  # the old topics (std_msgs/String, diagnostic_msgs/DiagnosticArray)
DIAGNOSTICS = '/diagnostics'
_NS_PER_S = 1_000_000_000


def handshake(word: str) -> Handshake:
    """An old word on system/ready; ValueError naming it if it is none of the five."""
    f = word.split()
    if len(f) == 1 and not f[0].startswith(f'{LAUNCHER}@'):
        return control.ready(f[0])
    if len(f) == 3 and f[1] == 'join' and tug_of(f[0]):
        return control.join(f[0], f[2])
    if len(f) == 6 and f[:2] == ['plant', 'grants'] and f[4] == 'from' and f[5].isdigit():
        return control.grant(f[2], f[3], int(f[5]))
    if len(f) == 3 and f[:2] == ['plant', 'lost'] and tug_of(f[2]):
        return control.lost(f[2])
    gate = f[0].removeprefix(f'{LAUNCHER}@') if f else ''
    if f and gate != f[0] and gate.isdigit() and len(f) <= 2:
        return control.release(int(gate), f[1] if len(f) == 2 else '')
    raise ValueError(f'{READY}: not a word of the old handshake: {word!r}')


def diagnostics(msg: Any) -> list[RunOutcome | FleetEvent | NodeExit]:
    """The control-plane messages an old /diagnostics DiagnosticArray held (others: none)."""
    t_ns = msg.header.stamp.sec * _NS_PER_S + msg.header.stamp.nanosec
    out: list[RunOutcome | FleetEvent | NodeExit] = []
    for st in msg.status:
        values = {kv.key: kv.value for kv in st.values}
        if st.name == 'tugdp/fleet' and st.hardware_id == 'fleet':
            out.append(control.fleet_event(t_ns, tug_of(values['tug']), values['event'], values['detected_by'],
                                           st.message))
        elif st.name == 'tugdp/plant' and st.hardware_id == 'simulation':
            lost = tuple(x for x in values.get('lost_tugs', '').split(',') if x)
            out.append(control.outcome(t_ns, int(values['steps']), int(values['steps_expected']),
                                       int(values['missed_deadlines']), int(values['stale_commands']),
                                       float(values['wall_time_s']), lost))
        elif st.hardware_id == 'tugdp' and st.name.startswith('tugdp/'):
            counts: dict[str, dict[str, int]] = {'received': {}, 'rejected': {}}
            for key, value in values.items():
                what, _, topic = key.partition(' ')
                if what in counts:
                    counts[what][topic] = int(value)
            out.append(control.node_exit(t_ns, st.name.removeprefix('tugdp/'), counts['received'],
                                         counts['rejected']))
    return out
