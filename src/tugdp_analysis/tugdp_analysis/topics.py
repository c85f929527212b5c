"""`scripts/tugdp topics list | echo TOPIC | hz TOPIC`: a running system's topics without
ros2cli (on a real Jazzy install `ros2 topic list/echo/hz` show the same graph).

It joins the domain of the `scripts/tugdp run` in progress (or `--domain N`).
  list            every topic with its type(s), from the graph
  echo TOPIC      each message as YAML-like text (--count N to stop after N)
  hz TOPIC        the topic's rate in wall-clock time over a sliding window (--duration S to stop)
"""
from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import numpy as np


def _resolve(tool: Any, topic: str, wait_s: float) -> tuple[str, str, Any]:
    """(fully qualified name, type, a QoS its publishers serve) once it has a publisher."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    name = topic if topic.startswith('/') else '/' + topic
    end = time.monotonic() + wait_s
    while True:
        infos = tool.node.get_publishers_info_by_topic(name)
        if infos:
            break
        if time.monotonic() > end:
            raise SystemExit(f'tugdp topics: no publisher of {name} within {wait_s:g} s '
                             f'(topics: {", ".join(n for n, _ in tool.node.get_topic_names_and_types())})')
        tool.spin_once(0.1)
    reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    # volatile: live messages only, not the history a transient-local writer keeps for late joiners
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.VOLATILE)
    return name, infos[0].topic_type, qos


def to_text(msg: Any, indent: str = '') -> str:
    """A message as YAML-like text, like `ros2 topic echo`."""
    lines = []
    for field in msg.get_fields_and_field_types():
        v = getattr(msg, field)
        if hasattr(v, 'get_fields_and_field_types'):
            lines.append(f'{indent}{field}:')
            lines.append(to_text(v, indent + '  '))
        elif isinstance(v, (list, tuple, np.ndarray)) and len(v) and hasattr(v[0], 'get_fields_and_field_types'):
            lines.append(f'{indent}{field}:')
            for e in v:
                body = to_text(e, indent + '  ').lstrip()
                lines.append(f'{indent}- {body}'.replace('\n', '\n  '))
        elif isinstance(v, (list, tuple, np.ndarray)):
            items = ', '.join(repr(float(e)) if isinstance(e, (float, np.floating)) else repr(e) for e in list(v))
            lines.append(f'{indent}{field}: [{items}]')
        else:
            lines.append(f'{indent}{field}: {v!r}' if isinstance(v, str) else f'{indent}{field}: {v}')
    return '\n'.join(lines)


def cmd_list(tool: Any, wait_s: float) -> int:
    """Discover for at least wait_s, then until the graph has not changed for 1 s (at most 10 s more)."""
    start = changed = time.monotonic()
    seen: set[str] = set()
    while True:
        tool.spin_for(0.1)
        now_seen = {n for n, _ in tool.node.get_topic_names_and_types()}
        now = time.monotonic()
        if now_seen != seen:
            seen, changed = now_seen, now
        if (now - start >= wait_s and now - changed >= 1.0) or now - start >= wait_s + 10.0:
            break
    for name, types in sorted(tool.node.get_topic_names_and_types()):
        if name.startswith('/rosout') or name == '/parameter_events':
            continue
        print(f'{name} [{", ".join(types)}]')
    return 0


def cmd_echo(tool: Any, topic: str, count: int, wait_s: float) -> int:
    from tugdp_ros.convert import message_class
    name, type_name, qos = _resolve(tool, topic, wait_s)
    seen = [0]

    def show(msg: Any) -> None:
        seen[0] += 1
        print(to_text(msg) + '\n---', flush=True)

    tool.node.create_subscription(message_class(type_name), name, show, qos)
    while not count or seen[0] < count:
        tool.spin_once(0.1)
    return 0


def cmd_hz(tool: Any, topic: str, window: int, duration: float, wait_s: float) -> int:
    from tugdp_ros.convert import message_class
    name, type_name, qos = _resolve(tool, topic, wait_s)
    times: list[float] = []
    tool.node.create_subscription(message_class(type_name), name, lambda _d: times.append(time.monotonic()), qos,
                             raw=True)
    start = last_print = time.monotonic()
    while not duration or time.monotonic() - start < duration:
        tool.spin_once(0.05)
        now = time.monotonic()
        if now - last_print >= 1.0 and len(times) > 1:
            last_print = now
            w = np.diff(times[-window:])
            print(f'average rate: {1.0 / w.mean():.3f} Hz\n  min: {w.min():.6f} s max: {w.max():.6f} s '
                  f'std dev: {w.std():.6f} s window: {w.size + 1}', flush=True)
    if len(times) < 2:
        print(f'tugdp topics hz: fewer than 2 messages on {name}', file=sys.stderr)
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='topics', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest='verb', required=True)
    p_list = sub.add_parser('list', help='topics and types')
    p_list.add_argument('--wait', type=float, default=2.0, help='least seconds of discovery before listing')
    p_echo = sub.add_parser('echo', help='print messages')
    p_echo.add_argument('topic')
    p_echo.add_argument('--count', type=int, default=0, help='stop after N messages (0 = never)')
    p_echo.add_argument('--wait', type=float, default=10.0, help='seconds to wait for a publisher')
    p_hz = sub.add_parser('hz', help='message rate')
    p_hz.add_argument('topic')
    p_hz.add_argument('--window', type=int, default=10000, help='messages in the averaging window')
    p_hz.add_argument('--duration', type=float, default=0.0, help='stop after S seconds (0 = never)')
    p_hz.add_argument('--wait', type=float, default=10.0, help='seconds to wait for a publisher')
    a = ap.parse_args(argv)
    from tugdp_ros.tool import ToolNode
    tool = ToolNode('tugdp_topics')
    try:
        if a.verb == 'list':
            return cmd_list(tool, a.wait)
        if a.verb == 'echo':
            return cmd_echo(tool, a.topic, a.count, a.wait)
        return cmd_hz(tool, a.topic, a.window, a.duration, a.wait)
    except KeyboardInterrupt:
        return 130
    finally:
        tool.close()


if __name__ == '__main__':
    sys.exit(main())
