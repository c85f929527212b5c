"""The in-process lockstep on stages of its own: the graph's order each step, inputs of the
step (the plant's of the step before), a fleet topic gathered over the tugs that published
it, faults of the run plan played on stages, and wiring mistakes named when it is built."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import pytest

from tugdp_core import graph
from tugdp_core.stage import Stage, StageConfig, Stamped, Tick
from tugdp_sim import scheduler

LOG: list[tuple[str, int, dict[str, Any]]] = []  # (stage, step, {topic: (value, stamp)})


def probe(name: str, inputs: tuple[str, ...], outputs: tuple[str, ...], previous: frozenset[str] = frozenset(),
          stops: bool = False) -> type[Stage[Any]]:
    """A stage that logs what it got and publishes (its name, k) on each output."""
    def step(self: Stage[Any], tick: Tick, ins: Mapping[str, Stamped[Any]]) -> tuple[Any, ...]:
        LOG.append((self.NAME if not getattr(self, 'tug', 0) else f'tug_{self.tug}', tick.k,
                    {t: (ins[t].value, ins[t].stamp_ns) for t in inputs if t in ins}))
        return tuple((name, tick.k) for _ in outputs)

    def init(self: Stage[Any], config: StageConfig, seed: int = 0, tug: int = 0) -> None:
        Stage.__init__(self, config, seed)
        self.tug = tug
    attrs: dict[str, Any] = {'NAME': name, 'INPUTS': dict.fromkeys(inputs, object),
                             'OUTPUTS': dict.fromkeys(outputs, object), 'PREVIOUS': previous,
                             'STOPS_BEFORE_LAST': stops, 'step': step, '__init__': init}
    return type(f'{name}Probe', (Stage,), attrs)


STAGES: dict[str, type[Stage[Any]]] = {
    'plant': probe('plant', (graph.TUG_REPORT,), (graph.SHIP_STATE,), frozenset({graph.TUG_REPORT})),
    'sensors': probe('sensors', (graph.SHIP_STATE,), (graph.MEASUREMENT,)),
    'allocator': probe('allocator', (graph.MEASUREMENT,), (graph.TUG_COMMAND,)),
    'tug': probe('tug', (graph.TUG_COMMAND,), (graph.TUG_REPORT,), stops=True),
}
VALUES = {'run.control_period_s': 0.1, 'run.duration_s': 0.3, 'tugs.contact_x_m': [1.0, -1.0], 'run.seed': 1,
          'faults.kill_node': 'none', 'faults.kill_s': 0.0, 'faults.restart_s': 0.0}
H = 100_000_000


def run(values: dict[str, Any], stages: dict[str, type[Stage[Any]]] = STAGES,
        wanted: frozenset[str] = frozenset()) -> list[tuple[str, int, dict]]:
    LOG.clear()
    loop = scheduler.build(values, stages, 1, wanted)
    for k in range(loop.n + 1):
        loop.step(k)
    return list(LOG)


def test_each_step_runs_the_stages_in_order_on_the_inputs_of_the_step() -> None:
    log = run(VALUES)
    order = [(name, k) for name, k, _ in log]
    assert order == [(n, k) for k in range(4) for n in ('plant', 'sensors', 'allocator', 'tug_1', 'tug_2')
                     if not (k == 3 and n.startswith('tug'))]  # a tug reports steps 0 .. N-1
    got = {(name, k): ins for name, k, ins in log}
    assert got[('sensors', 2)] == {graph.SHIP_STATE: (('plant', 2), 2 * H)}
    assert got[('tug_2', 1)] == {graph.TUG_COMMAND: (('allocator', 1), H)}
    assert got[('plant', 0)] == {}  # the step before step 0 has no reports
    assert got[('plant', 2)] == {graph.TUG_REPORT: ({1: ('tug', 1), 2: ('tug', 1)}, H)}  # step 1's, both tugs


def test_a_killed_tug_runs_no_step_from_the_kill_and_a_fresh_one_from_its_restart() -> None:
    log = run({**VALUES, 'run.duration_s': 0.6, 'faults.kill_node': 'tug_2', 'faults.kill_s': 0.2,
               'faults.restart_s': 0.4})
    assert [k for name, k, _ in log if name == 'tug_2'] == [0, 1, 4, 5]
    got = {(name, k): ins for name, k, ins in log}
    assert got[('plant', 3)][graph.TUG_REPORT][0] == {1: ('tug', 2)}  # tug 2 made no report of step 2
    assert got[('plant', 5)][graph.TUG_REPORT][0] == {1: ('tug', 4), 2: ('tug', 4)}


def test_wiring_mistakes_are_named_when_the_lockstep_is_built() -> None:
    orphan = {**STAGES, 'sensors': probe('sensors', ('nowhere',), (graph.MEASUREMENT,))}
    with pytest.raises(ValueError, match='sensors reads nowhere, which no stage of the run writes'):
        scheduler.build(VALUES, orphan, 1, set())
    late = {**STAGES, 'sensors': probe('sensors', (graph.TUG_COMMAND,), (graph.MEASUREMENT,))}
    with pytest.raises(ValueError, match='sensors reads tugs/command of its step, but the stage that writes it '
                                         'runs after it'):
        scheduler.build(VALUES, late, 1, set())


class Short(Stage[StageConfig]):
    NAME = 'sensors'
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: object}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: object}

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Any, ...]:
        return ()


def test_a_stage_returning_fewer_outputs_than_it_declares_is_named() -> None:
    with pytest.raises(ValueError, match='sensors returned 0 outputs, its stage declares 1'):
        run(VALUES, {**STAGES, 'sensors': Short})


class _Every2(Stage[StageConfig]):
    """A sensor at half the loop's rate: it publishes at even steps only (None at the others)."""

    NAME = 'sensors'
    INPUTS: ClassVar[Mapping[str, type]] = {graph.SHIP_STATE: object}
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.GNSS_FIX: object}
    SPARSE = frozenset(OUTPUTS)
    skip: ClassVar[int] = -1  # a step it fails to publish at

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Any]:
        return (('fix', tick.k) if tick.k % 2 == 0 and tick.k != self.skip else None,)


class _AtItsRate(Stage[StageConfig]):
    """Takes the sensor's message at the steps it comes (even ones), the clock at every step."""

    NAME = 'navsat'
    INPUTS: ClassVar[Mapping[str, type]] = {graph.CLOCK: object, graph.GNSS_FIX: object}
    SAMPLED = frozenset({graph.GNSS_FIX})
    OUTPUTS: ClassVar[Mapping[str, type]] = {graph.MEASUREMENT: object}

    def samples(self, topic: str, k: int) -> bool:
        return k % 2 == 0

    def step(self, tick: Tick, inputs: Mapping[str, Stamped[Any]]) -> tuple[Any]:
        fix = inputs.get(graph.GNSS_FIX)
        LOG.append(('navsat', tick.k, {graph.GNSS_FIX: None if fix is None else (fix.value, fix.stamp_ns)}))
        return (tick.k,)


def test_an_input_at_its_own_rate_comes_only_at_its_steps_and_one_missing_there_is_named() -> None:
    stages = {'plant': STAGES['plant'], 'sensors': _Every2, 'navsat': _AtItsRate}
    want = frozenset({graph.MEASUREMENT})
    log = [(k, ins) for name, k, ins in run({**VALUES, 'run.duration_s': 0.5}, stages, want) if name == 'navsat']
    assert log == [(k, {graph.GNSS_FIX: (('fix', k), k * H) if k % 2 == 0 else None}) for k in range(6)]
    _Every2.skip = 2
    try:
        with pytest.raises(ValueError, match=f'navsat expects {graph.GNSS_FIX} at step 2, which no stage published'):
            run({**VALUES, 'run.duration_s': 0.5}, stages, want)
    finally:
        _Every2.skip = -1
    with pytest.raises(ValueError, match='reads sensors/fix at its rate, which no stage before it writes'):
        run(VALUES, {'plant': STAGES['plant'], 'navsat': _AtItsRate, 'sensors': _Every2}, want)
