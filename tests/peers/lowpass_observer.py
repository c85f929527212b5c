"""A user's observer, written as a stage (tugdp_core.stage) and nothing else: a first-order
low-pass filter of the measured pose at the observer's cut-off (observer.omega_c per DOF),
with the body velocity from the filter's rate and no bias estimate. Far cruder than the
passive observer (the wave motion is only attenuated, the bias is not fed forward): it is
the proof that one stage file runs in process, in a sweep and as a node, unchanged.

As a node:  python tests/peers/lowpass_observer.py --ros-args -r __node:=observer --params-file P
In process: closed_loop.simulate(sc, stages={'observer': LowPassObserverStage})
"""
from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tugdp_core import graph
from tugdp_core.maths import R, Vec, ssa
from tugdp_core.stage import Stage, StageConfig, Stamped, Tick, key
from tugdp_core.values import Measurement, ObserverState


@dataclass(frozen=True)
class LowPassConfig(StageConfig):
    omega_c: Vec = key('observer.omega_c')  # cut-off per DOF (rad/s)


class LowPassObserverStage(Stage[LowPassConfig]):
    NAME = 'observer'
    Config = LowPassConfig
    INPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: Measurement}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.OBSERVER_STATE: ObserverState}
    SEQUENTIAL = True  # it integrates over the time since it last ran

    def __init__(self, config: LowPassConfig, seed: int = 0) -> None:
        super().__init__(config, seed)
        self.eta: Vec | None = None  # the filtered pose, NED (m, m, rad)

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[ObserverState]:
        m: Measurement = inputs[graph.MEASUREMENT].value
        rate = np.zeros(3)  # d eta / dt of the filter (NED)
        if self.eta is None:
            self.eta = m.y.copy()
        elif tick.dt_s > 0.0:
            e = m.y - self.eta
            e[2] = ssa(float(e[2]))
            gain = 1.0 - np.exp(-self.config.omega_c * tick.dt_s)
            step = gain * e * np.array([m.position_valid, m.position_valid, m.heading_valid], dtype=float)
            self.eta = self.eta + step
            self.eta[2] = ssa(float(self.eta[2]))
            rate = step / tick.dt_s
        nu = R(float(self.eta[2])).T @ rate
        return (ObserverState(self.eta.copy(), nu, np.zeros(3), np.zeros(6), np.zeros(3),
                              tick.k > 0 and (m.position_valid or m.heading_valid), False, 0, 0.0),)


if __name__ == '__main__':
    from tugdp_ros.stage_node import main_of
    sys.exit(main_of(LowPassObserverStage))
