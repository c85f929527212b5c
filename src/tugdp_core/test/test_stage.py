"""The stage interface: a config's keys are its fields' (nested configs' too), read once from
scenario values with each field's type, and a missing key is named with the stage."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from tugdp_core import build as core
from tugdp_core.maths import Vec
from tugdp_core.stage import ConfigError, Stage, StageConfig, key


@dataclass(frozen=True)
class Inner(StageConfig):
    h: float = key('run.control_period_s')


@dataclass(frozen=True)
class Outer(StageConfig):
    inner: Inner
    ship: core.Ship
    omega: Vec = key('observer.omega_c')
    steps: int = key('run.observer_substeps')
    on: bool = key('smc.bias_feedforward')


class Probe(Stage[Outer]):
    NAME = 'observer'
    Config = Outer
    SEEDED = True


VALUES = {'run.control_period_s': 0.1, 'observer.omega_c': [1.1, 1.1, 1.2], 'run.observer_substeps': 4,
          'smc.bias_feedforward': True, 'ship.M': [[25.7, 0, 0], [0, 41.7, 0.65], [0, 0.65, 5.26]],
          'ship.D': [[17.4, 0, 0], [0, 6.7, 0.5], [0, 0.5, 1.78]], 'run.seed': 11}


def test_keys_are_the_fields_in_order_nested_configs_included_and_the_seed_of_a_seeded_stage() -> None:
    assert Outer.scenario_keys() == ('run.control_period_s', 'ship.M', 'ship.D', 'observer.omega_c',
                                     'run.observer_substeps', 'smc.bias_feedforward')
    assert Probe.scenario_keys() == (*Outer.scenario_keys(), 'run.seed')


def test_values_are_read_with_their_types_and_arrays_are_read_only() -> None:
    p = Probe.from_values(VALUES)
    c = p.config
    assert p.seed == 11 and c.inner.h == 0.1 and c.steps == 4 and c.on is True
    assert c.omega.dtype == float and c.omega.tolist() == [1.1, 1.1, 1.2] and c.ship.M.shape == (3, 3)
    with pytest.raises(ValueError):
        c.omega[0] = 2.0
    assert Probe.from_values(VALUES, seed=3).seed == 3


def test_a_missing_key_is_named_with_the_stage_and_an_unknown_one_refused() -> None:
    with pytest.raises(ConfigError, match=r"Probe: scenario key 'ship.D' is missing"):
        Probe.from_values({k: v for k, v in VALUES.items() if k != 'ship.D'})
    with pytest.raises(ConfigError, match='not a scenario key'):
        key('observer.no_such_key')


def test_a_stage_that_does_not_step_says_so() -> None:
    with pytest.raises(NotImplementedError):
        Probe.from_values(VALUES).step(None, {})  # type: ignore[arg-type]
    assert np.array_equal(Probe.from_values(VALUES).config.omega, Probe.from_values(VALUES).config.omega)
