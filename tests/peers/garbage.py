"""Publish garbage on tugdp topics into a running system: NaN, Inf, out-of-range values,
stamps that go backwards or are off the step grid. Prints {topic: messages sent} as JSON.

Usage: garbage.py TOPIC ...   (each topic with its tugdp type; waits until both the recorder
and the topic's consumer are matched, and until they acknowledged everything)
On /tugs/command only finite garbage is sent (out-of-range forces, bad stamps), so that the
recorded tug commands stay free of NaN whatever the plant does with them.
"""
from __future__ import annotations

import json
import math
import sys
import time

import rclpy
from rclpy.duration import Duration

from tugdp_core import graph as topics
from tugdp_ros import convert, qos
from tugdp_ros.convert import message_class

H_NS = 100_000_000
FUTURE = 10_000_000 * H_NS  # a stamp on the grid far after the run


def poison(msg, value: float):
    """Put value into the first float field of msg."""
    for name, kind in msg.get_fields_and_field_types().items():
        v = getattr(msg, name)
        if kind.startswith('double[') or kind == 'double':
            if kind == 'double':
                setattr(msg, name, value)
            else:
                arr = v.copy()
                arr[0] = value
                setattr(msg, name, arr)
            return msg
        if hasattr(v, 'get_fields_and_field_types') and name != 'header':
            poison(v, value)
            return msg
    raise ValueError(f'no float field in {type(msg).__name__}')


def garbage(topic: str, cls) -> list:
    out = []
    if topic != '/tugs/command':
        out += [convert.set_stamp(poison(cls(), math.nan), FUTURE), convert.set_stamp(poison(cls(), math.inf), FUTURE)]
    out += [convert.set_stamp(cls(), 0),  # backwards: step 0 is long past
            convert.set_stamp(cls(), FUTURE + 1)]  # off the step grid
    if topic == '/tugs/command':
        bad = convert.set_stamp(cls(), FUTURE)
        bad.force = [-1.0, 0.0, 0.0, 0.0]
        out.append(bad)
    if topic == '/sensors/measurement':
        bad = convert.set_stamp(cls(), FUTURE)
        bad.y = [0.0, 0.0, 10.0]  # heading beyond pi
        out.append(bad)
    return out


def main(names: list[str]) -> int:
    rclpy.init(args=[])
    node = rclpy.create_node('tugdp_garbage')
    pubs = {}
    for t in names:
        pubs[t] = node.create_publisher(message_class(topics.TYPES[t.lstrip('/')]), t, qos.PUB)
    end = time.monotonic() + 30.0
    while any(p.get_subscription_count() < topics.reader_count(t.lstrip('/'), 4) for t, p in pubs.items()):
        if time.monotonic() > end:
            print('garbage: subscribers not matched', file=sys.stderr)
            return 3
        rclpy.spin_once(node, timeout_sec=0.05)
    sent = {}
    for t, p in pubs.items():
        msgs = garbage(t, message_class(topics.TYPES[t.lstrip('/')]))
        for m in msgs:
            p.publish(m)
        sent[t] = len(msgs)
    for p in pubs.values():
        if not p.wait_for_all_acked(Duration(seconds=10.0)):
            print('garbage: not acknowledged', file=sys.stderr)
            return 3
    print(json.dumps(sent))
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
