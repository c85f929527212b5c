"""A tugdp node whose exit hangs: finish() never returns. tests/test_nodes.py checks that the
teardown watchdog of tugdp_common.node.main dumps the stacks and ends the process anyway."""
from __future__ import annotations

import sys
import time
from typing import Any

from tugdp_common import node as rt


class HangingNode(rt.TugdpNode):
    NAME = 'hanging'
    TEARDOWN_S = 1.0

    def __init__(self) -> None:
        super().__init__(self.NAME)
        print('SPINNING', flush=True)

    def finish(self, executor: Any, diagnostics_sent: bool = False) -> None:
        while True:
            time.sleep(0.1)


if __name__ == '__main__':
    sys.exit(rt.main(HangingNode))
