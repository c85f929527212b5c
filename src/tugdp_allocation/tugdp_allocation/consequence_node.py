"""consequence: can the tugs hold the present load intact and after any single tug loss?

On observer/state stamped t_k (the bias estimate b_hat, NED, and heading psi_hat) with
tugs/status of t_k (which tugs push, each one's limit), it publishes dp/consequence stamped
t_k: a DiagnosticArray, OK, WARN (naming the tugs whose loss would lose position) or ERROR
(the fleet as it is cannot hold the load), with the margins (tugdp_allocation.consequence).
Nothing waits for it: it is off the lockstep's chain; the recorder records it. It is done
once it has published its last step (k = N), so the end of the run need not cut it short.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from tugdp_allocation import consequence
from tugdp_allocation.convert import consequence_msg
from tugdp_core import build as core
from tugdp_core import graph
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode

NAME = 'consequence'


class ConsequenceNode(TugdpNode):
    NAME = NAME
    BUILDERS = (consequence.from_values, core.steps)

    def __init__(self) -> None:
        super().__init__()
        self.check = consequence.from_values(self.values)
        self.last_k = core.steps(self.values)  # N: the run's last step
        self.pub = self.pubs[graph.CONSEQUENCE]
        self.join(self.run, tugs=self.check.tugs)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        """Check step k's load with step k's tugs."""
        est, status = msgs[graph.OBSERVER_STATE], msgs[graph.TUG_STATUS]
        r = self.check.check(np.array(est.b_hat, dtype=float), float(est.eta_hat[2]),
                             np.array(status.available, dtype=bool), np.array(status.f_max, dtype=float))
        self.send(self.pub, consequence_msg(graph.stamp_ns(k, self.h_ns), r))
        if k >= self.last_k:
            self.done = True


def main() -> int:
    return run_node(ConsequenceNode)
