"""observer: Fossen & Strand's passive observer on the GNSS/gyro measurements.

Step k uses the measurement y_k and the wrench the tugs delivered over [t_k-1, t_k]
(tugs/status tau_delivered stamped t_k: what the tugs did, not what was asked of them),
whichever arrives last; it publishes observer/state stamped t_k. It never sees the truth.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from tugdp_core import graph
from tugdp_observer import build
from tugdp_observer.convert import state_msg
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode

NAME = 'observer'


class ObserverNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.observer,)

    def __init__(self) -> None:
        super().__init__()
        self.h = float(self.values['run.control_period_s'])
        self.observer = build.observer(self.values)
        self.pub = self.pubs[graph.OBSERVER_STATE]
        self.join(self.run, in_order=True)  # it integrates over [t_k-1, t_k]: no step may be skipped

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        m = msgs[graph.MEASUREMENT]
        if k == 0:
            self.observer.reset(np.array(m.y, dtype=float))
        else:  # the wrench the tugs delivered over [t_k-1, t_k] (N, N, N m), body FRD
            self.observer.step(np.array(m.y, dtype=float), m.position_valid, m.heading_valid,
                               np.array(msgs[graph.TUG_STATUS].tau_delivered, dtype=float), self.h)
        obs = self.observer
        self.send(self.pub, state_msg(graph.stamp_ns(k, self.h_ns), obs.estimate(), obs.innovation,
                                      k > 0 and (m.position_valid or m.heading_valid), obs.position_rejected,
                                      obs.rejected, obs.since_fix_s))


def main() -> int:
    return run_node(ObserverNode)
