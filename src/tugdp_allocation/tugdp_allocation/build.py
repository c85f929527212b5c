"""The allocator and the consequence check from their typed configurations
(tugdp_core.stage), read from scenario values (keys of tugdp_core.spec)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tugdp_allocation.allocator import Allocator
from tugdp_allocation.consequence import Consequence
from tugdp_core import build as core
from tugdp_core.maths import Vec
from tugdp_core.spec import Values
from tugdp_core.stage import StageConfig, key
from tugdp_core.tugs import TugConfig, attainable_extremes


@dataclass(frozen=True)
class AllocatorConfig(StageConfig):
    """The constrained allocation QP to pushing-only tugs."""

    fleet: core.Fleet
    W: Vec = key('allocation.W')  # weights of the wrench error X, Y, N
    eps: float = key('allocation.eps')  # thrust penalty
    preload_n: float = key('allocation.preload_n')  # preferred thrust of every tug (N)


@dataclass(frozen=True)
class ConsequenceConfig(StageConfig):
    """The consequence check (intact and after each single tug loss) knows the tug set only."""

    fleet: core.Fleet


def allocator_of(c: AllocatorConfig) -> Allocator:
    return Allocator(c.fleet.tugs(), W=np.array(c.W, dtype=float), eps=c.eps, preload=c.preload_n)


def consequence_of(c: ConsequenceConfig) -> Consequence:
    return Consequence(c.fleet.tugs())


def allocator(v: Values) -> Allocator:
    return allocator_of(AllocatorConfig.from_values(v))


class Reach:
    """Directions (+X, -X, +Y, -Y, +N, -N) the available tugs cannot push in, cached per pattern."""

    def __init__(self, tugs: TugConfig) -> None:
        self.tugs = tugs
        self._cache: dict[bytes, np.ndarray] = {}  # keyed by the mask's bytes

    def __call__(self, available: np.ndarray) -> np.ndarray:
        mask = np.asarray(available, dtype=bool)
        key = mask.tobytes()
        if key not in self._cache:
            self._cache[key] = attainable_extremes(self.tugs, mask.copy()).unreachable()
        return self._cache[key]
