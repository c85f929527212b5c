"""A tugdp node whose exit hangs, in finish() (argument `finish`, the default) or in rclpy's
teardown after its work is done (`teardown`: destroy_node spins holding the GIL, as rclpy's
did), or crashes there (`crash`: SIGSEGV in destroy_node, as rcl's node destruction did), or
ends well (`clean`: it prints a line unflushed as it finishes, and one from an atexit hook).
tests/test_nodes.py checks that the watchdogs of tugdp_ros.lifecycle dump the stacks and end
the process anyway, with exit code 1 and TEARDOWN_HUNG, how the launcher takes each, and
that an interrupted node skips the interpreter's exit but loses nothing it wrote.

    python hang_at_exit.py [finish|teardown|crash|clean] [--ros-args ...]
"""
from __future__ import annotations

import atexit
import os
import signal
import sys
import time
from typing import Any

from tugdp_ros import lifecycle
from tugdp_ros import node as rt

MODES = ('finish', 'teardown', 'crash', 'clean')
WHERE = sys.argv.pop(1) if len(sys.argv) > 1 and sys.argv[1] in MODES else 'finish'


class HangingNode(rt.TugdpNode):
    NAME = 'hanging'
    TEARDOWN_S = 1.0

    def __init__(self) -> None:
        super().__init__(self.NAME, keys=())
        print('SPINNING', flush=True)

    def finish(self, executor: Any, diagnostics_sent: bool = False) -> None:
        if WHERE in ('teardown', 'crash', 'clean'):
            super().finish(executor, diagnostics_sent)
            print('FINISHED')  # not flushed: the process must flush it before it ends
            return
        while True:  # the hang under test: only the finish watchdog ends it
            time.sleep(0.1)

    def destroy_node(self) -> None:
        if WHERE == 'crash':
            os.kill(os.getpid(), signal.SIGSEGV)  # faulthandler dumps the stack and re-raises it
        if WHERE == 'teardown':
            while True:  # holds the GIL between switch intervals: no Python timer could end this
                pass
        super().destroy_node()


if __name__ == '__main__':
    atexit.register(lambda: print('INTERPRETER EXIT', flush=True))
    sys.exit(lifecycle.main(HangingNode))
