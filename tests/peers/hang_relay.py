"""The launcher's progress relay (tugdp_ros.relay) whose node's close hangs holding the GIL,
as Fast DDS's self-deadlocked participant makes rclpy's destroy_node do. It says LISTENING on
stderr once its node exists. tests/test_relay.py checks that its teardown guard ends it.

    python hang_relay.py
"""
from __future__ import annotations

import sys
from typing import Any

from tugdp_ros import relay

made = relay.ProgressListener.__init__


def init(self: Any, *args: Any, **kwargs: Any) -> None:
    made(self, *args, **kwargs)
    print('LISTENING', file=sys.stderr, flush=True)


def close(self: Any) -> None:
    while True:  # holds the GIL between switch intervals: no Python timer could end this
        pass


relay.ProgressListener.__init__ = init  # type: ignore[method-assign]
relay.ProgressListener.close = close  # type: ignore[method-assign]
sys.exit(relay.relay())
