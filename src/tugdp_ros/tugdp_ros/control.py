"""The control plane's messages (tugdp_msgs; docs/interfaces.md): a node's readiness, a tug's
request to join, the plant's grant and loss, the launcher's release of a gate (Handshake on
system/ready); each node's exit counts (NodeExit on system/exit); the plant's outcome
(RunOutcome on system/outcome) and its fleet events (FleetEvent on system/fleet). Typed fields
only: nothing here is a word to be parsed. Bags recorded before these types: tugdp_ros.legacy."""
from __future__ import annotations

from collections.abc import Mapping

from tugdp_msgs.msg import FleetEvent, Handshake, NodeExit, RunOutcome
from tugdp_ros.convert import header

EVENTS = {'lost': FleetEvent.LOST, 'rejoined': FleetEvent.REJOINED}  # FleetEvent.event by name
DETECTED_BY = {'deadline': FleetEvent.DEADLINE, 'liveliness': FleetEvent.LIVELINESS,
               'handshake': FleetEvent.HANDSHAKE}  # FleetEvent.detected_by by name


def ready(node: str) -> Handshake:
    return Handshake(kind=Handshake.READY, node=node)


def join(tug: str, nonce: str) -> Handshake:
    return Handshake(kind=Handshake.JOIN, node=tug, nonce=nonce)


def grant(tug: str, nonce: str, k: int) -> Handshake:
    return Handshake(kind=Handshake.GRANT, node=tug, nonce=nonce, k=k)


def lost(tug: str) -> Handshake:
    return Handshake(kind=Handshake.LOST, node=tug)


def release(k: int, tug: str = '') -> Handshake:
    return Handshake(kind=Handshake.RELEASE, node=tug, k=k)


def node_exit(t_ns: int, node: str, received: Mapping[str, int], rejected: Mapping[str, int]) -> NodeExit:
    """A node's exit counts by topic (every topic it received or rejected on, sorted)."""
    names = sorted(set(received) | set(rejected))
    return NodeExit(header=header(t_ns, ''), node=node, topics=names,
                    received=[int(received.get(t, 0)) for t in names],
                    rejected=[int(rejected.get(t, 0)) for t in names])


def outcome(t_ns: int, steps: int, expected: int, missed: int, stale: int, wall_s: float,
            lost_tugs: tuple[str, ...] = ()) -> RunOutcome:
    """The run's outcome, published once at the end: recorded, so a bag tells its own story."""
    return RunOutcome(header=header(t_ns, ''), steps=steps, steps_expected=expected, missed_deadlines=missed,
                      stale_commands=stale, wall_time_s=wall_s, lost_tugs=list(lost_tugs))


def fleet_event(t_ns: int, tug: int, event: str, detected_by: str, text: str) -> FleetEvent:
    """Tug `tug` counted lost from step k, or back from it, stamped t_k: how it was seen
    (`deadline`, `liveliness`, `handshake`: DETECTED_BY)."""
    return FleetEvent(header=header(t_ns, ''), tug=tug, event=EVENTS[event], detected_by=DETECTED_BY[detected_by],
                      text=text)


_EVENT_NAMES = {v: k for k, v in EVENTS.items()}
_DETECTED_BY_NAMES = {v: k for k, v in DETECTED_BY.items()}


def event_name(msg: FleetEvent) -> tuple[str, str]:
    """A FleetEvent's event and detected_by by name ('?' for a value this version does not know)."""
    return _EVENT_NAMES.get(msg.event, '?'), _DETECTED_BY_NAMES.get(msg.detected_by, '?')
