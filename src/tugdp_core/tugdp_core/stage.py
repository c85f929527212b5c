"""Stages: each algorithm of the method as a pure class, apart from what runs it. No rclpy.

A stage (sensors, observer, guidance, SMC, allocator, consequence, a tug on its radio link,
the plant's dynamics) declares
  - `Config`: a frozen dataclass of the scenario keys it reads, each field bound to its key
    (`key('observer.omega_0')`) and typed; `Config.from_values` reads them from a scenario or
    a node's parameters (each checked once against tugdp_core.spec, which gives its unit,
    bound and meaning; the scenario gives its source and reason) and names the stage and the
    key of a missing one. A node declares exactly these as its ROS parameters.
  - `INPUTS` and `OUTPUTS`: the graph topics it reads and publishes (tugdp_core.graph), each
    with the type of its value (a NamedTuple of numpy arrays, tugdp_core.values).
  - `LATEST`: the inputs it takes the latest of rather than the one of its step.
  - `PREVIOUS`: the inputs it takes from the step before (the loop's one-step delay: the
    plant integrates [t_k-1, t_k] with the tugs' reports of step k-1).
  - `SAMPLED`: the inputs that come at their own rate, only at the steps `samples(topic, k)`
    says (a GNSS receiver at 5 Hz on a 10 Hz loop); step k gets one only then.
  - `SPARSE`: the outputs it publishes only at some steps (such a sensor's); None at the others.
  - `TRIGGER`: off the lockstep (run.clock: wall), the input whose every message runs it (its
    first input unless it says), with the latest of the others (tugdp_core.join.LatestJoin).
  - `PREDICTS`: off the lockstep, it can step without its trigger (the observer through a
    stale measurement: the trigger is then absent from its inputs).
It is stepped by a scheduler (tugdp_sim.scheduler in process, tugdp_ros.stage_node as a
node): `step(tick, inputs)` gets each input as `Stamped(value, stamp_ns)` and returns its
outputs in OUTPUTS order. `tick` carries the step, its stamp and the time since the stage
last ran, so a scheduler off the lockstep uses the same interface.

This is ros2_control's split (a controller is a plugin the controller manager steps with
(time, period)) and Drake's (a system declares its ports; a diagram wires and a simulator
steps it): the algorithm never knows whether it runs in a sweep, in a node or in a test.
"""
from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from typing import Any, ClassVar, Generic, NamedTuple, TypeVar

import numpy as np

from tugdp_core.spec import SPEC, Values

T = TypeVar('T')


class Stamped(NamedTuple, Generic[T]):
    """An input value with the stamp of the message it came in (ns, the graph's clock)."""

    value: T
    stamp_ns: int


class Tick(NamedTuple):
    """When a stage runs: step k, its stamp t_k (ns) and the time since it last ran (s; 0 the first time)."""

    k: int
    t_ns: int
    dt_s: float


class ConfigError(ValueError):
    """A stage's configuration is missing a key or holds a bad value."""


def key(name: str) -> Any:
    """A config field bound to scenario key `name` (tugdp_core.spec holds its unit and bound)."""
    if name not in SPEC:
        raise ConfigError(f'stage config: {name!r} is not a scenario key (tugdp_core.spec)')
    return dataclasses.field(metadata={'key': name})


def _convert(hint: Any, value: Any) -> Any:
    """A scenario value as the field's type: arrays of float, tuples of float, or as is."""
    if hint is np.ndarray or typing.get_origin(hint) is np.ndarray:
        a = np.array(value, dtype=float)
        a.flags.writeable = False
        return a
    if hint is float:
        return float(value)
    if hint is int:
        return int(value)
    if hint is bool:
        return bool(value)
    if typing.get_origin(hint) is tuple:
        return tuple(float(x) for x in value)
    return value


_FIELDS: dict[type, tuple[tuple[str, str | None, Any], ...]] = {}


def _fields(cls: type) -> tuple[tuple[str, str | None, Any], ...]:
    """A config's fields, resolved once a process: (name, its scenario key or None for a
    config of its own, its type)."""
    if cls not in _FIELDS:
        hints = typing.get_type_hints(cls)
        _FIELDS[cls] = tuple((f.name, f.metadata.get('key'), hints[f.name]) for f in dataclasses.fields(cls))
    return _FIELDS[cls]


@dataclasses.dataclass(frozen=True)
class StageConfig:
    """Base of a stage's configuration: every field a scenario key (`key`) or a config of its own."""

    @classmethod
    def scenario_keys(cls) -> tuple[str, ...]:
        """The scenario keys it reads, in declaration order."""
        keys: list[str] = []
        for _, name, hint in _fields(cls):
            keys.extend(hint.scenario_keys() if name is None else (name,))
        return tuple(dict.fromkeys(keys))

    @classmethod
    def from_values(cls, v: Values, stage: str = '') -> Any:
        """Its values read from a scenario or a node's parameters (both already checked
        against tugdp_core.spec, once, where they were read); ConfigError naming the stage and
        the key of a missing one."""
        kwargs = {}
        who = stage or cls.__qualname__
        for field, name, hint in _fields(cls):
            if name is None:  # a part of it that is a config of its own
                kwargs[field] = hint.from_values(v, who)
                continue
            try:
                raw = v[name]
            except KeyError:
                raise ConfigError(f'{who}: scenario key {name!r} is missing') from None
            kwargs[field] = _convert(hint, raw)
        return cls(**kwargs)


C = TypeVar('C', bound=StageConfig)


class Stage(Generic[C]):
    """Base of every stage: see the module's docstring."""

    NAME: ClassVar[str] = ''  # its row of tugdp_core.graph.NODES
    Config: ClassVar[type[StageConfig]] = StageConfig
    INPUTS: ClassVar[Mapping[str, type]] = {}  # graph topic -> its value type
    OUTPUTS: ClassVar[Mapping[str, type]] = {}  # graph topic -> its value type, in publish order
    LATEST: ClassVar[frozenset[str]] = frozenset()  # inputs taken as they are, not those of the step
    PREVIOUS: ClassVar[frozenset[str]] = frozenset()  # inputs of the step before (absent at step 0)
    SAMPLED: ClassVar[frozenset[str]] = frozenset()  # inputs present only at the steps `samples` gives
    SPARSE: ClassVar[frozenset[str]] = frozenset()  # outputs published only at some steps (None at the others)
    TRIGGER: ClassVar[str] = ''  # off the lockstep: the input that runs it ('': its first)
    PREDICTS: ClassVar[bool] = False  # off the lockstep: steps without its trigger when that is stale
    SEEDED: ClassVar[bool] = False  # draws noise: built with the run's seed
    SEQUENTIAL: ClassVar[bool] = False  # integrates over the time since it last ran: a node gives it every step in turn
    STOPS_BEFORE_LAST: ClassVar[bool] = False  # runs steps 0 .. N-1 only (what it does acts over [t_k, t_k+1])

    def __init__(self, config: C, seed: int = 0) -> None:
        self.config = config
        self.seed = seed

    @classmethod
    def scenario_keys(cls) -> tuple[str, ...]:
        """The scenario keys it reads: its Config's, and the run's seed if it draws noise."""
        return cls.Config.scenario_keys() + (('run.seed',) if cls.SEEDED else ())

    @classmethod
    def from_values(cls, v: Values, seed: int | None = None, **options: Any) -> Any:
        """The stage built from scenario values; `seed` default: run.seed if it draws noise;
        `options`: what a stage of a fleet row takes besides (a tug's number)."""
        config = cls.Config.from_values(v, cls.__name__)
        if seed is None:
            seed = int(v['run.seed']) if cls.SEEDED else 0
        return cls(config, int(seed), **options)

    @classmethod
    def trigger(cls) -> str:
        """The input whose messages run it off the lockstep."""
        return cls.TRIGGER or next(iter(cls.INPUTS))

    def samples(self, topic: str, k: int) -> bool:
        """Whether input `topic` of SAMPLED comes at step k (every other input comes at every step)."""
        return True

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Any, ...]:
        """Its outputs of `tick` (OUTPUTS order) from its inputs (by topic); an input it
        takes from the step before is absent at its first step, one of SAMPLED at a step
        `samples` says it does not come."""
        raise NotImplementedError
