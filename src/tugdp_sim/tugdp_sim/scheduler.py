"""The lockstep in one process: the graph's stages run in the graph's order, every step.
No rclpy, no DDS.

Each step k (t_k = k h) every stage runs once with the inputs of step k (a Mapping holding at
least its declared inputs: a stage reads nothing else, as a node gets nothing else; those it takes
from the step before, `Stage.PREVIOUS`, of step k-1; those it takes the latest of,
`Stage.LATEST`, as they stand), and its outputs, stamped t_k, are what the later stages of
the step read. The plant runs first: it integrates [t_k-1, t_k] with the tugs' reports of
step k-1, the tugs run last. A stage of a fleet row (the tug) runs once per tug, tug i
publishing its fleet topics as tug_i/<topic>; a stage reading a fleet topic gets {i: value}
of the tugs that published it at the step it reads.

Faults of the run plan that the node system plays on processes are played here on stages:
a tug whose process faults.kill_node kills runs no step from the kill's (the plant counts it
lost), and with faults.restart_s a fresh stage of it runs from that step (the plant counts
it again). A stage whose outputs nothing reads and nothing records is not run (the
consequence check in a sweep's task).
"""
from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.spec import Values
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_core.values import Clock
from tugdp_sim.fleet_status import killed_tug


@dataclass
class Slot:
    """One stage instance of the run: its graph name and the board keys it reads and writes."""

    name: str  # graph name (tug_i for a tug)
    stage: Stage[Any]
    now: tuple[tuple[str, str], ...]  # (topic, board key) read as it stands (checked once: see `build`)
    previous: tuple[tuple[str, str], ...]  # the same, of the step before: none at step 0
    latest: tuple[tuple[str, str], ...]  # the same, as it stands if any has come
    sampled: tuple[tuple[str, str], ...]  # the same, of its step, at the steps the stage says it comes
    fleet: tuple[tuple[str, bool, tuple[tuple[int, str], ...]], ...]  # (topic, of the step before, (tug, key))
    outputs: tuple[str, ...]  # board keys, in OUTPUTS order
    stops_before_last: bool
    runs: bool = True  # False while its process is dead (a fault of the run plan)


_new = tuple.__new__  # a Stamped without NamedTuple's Python-level __new__ (every output of every step)


@dataclass
class Lockstep:
    """The stages of a run, stepped in order on one board of the latest stamped values."""

    slots: list[Slot]
    h: float  # control period (s)
    h_ns: int
    n: int  # the last step N
    # step -> (slot, the stage it runs from then, or None: it runs no more), before the step
    faults: Mapping[int, tuple[str, Callable[[], Stage[Any] | None]]] = field(default_factory=dict)
    board: dict[str, Stamped[Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.plan()

    def plan(self) -> None:
        """Each slot as the step loop reads it (kept flat: the loop runs ~10 slots a step)."""
        # A slot that reads only inputs of its step under their own names is handed the board
        # itself (a Mapping holding them, stamped t_k, as the build checked): no dict a step.
        self._plan = [(s.stage.step, None if self._direct(s) else s.now, s.previous, s.latest, s.sampled, s.fleet,
                       s.outputs, len(s.outputs), s.stops_before_last, s) for s in self.slots]

    @staticmethod
    def _direct(s: Slot) -> bool:
        return not (s.previous or s.latest or s.sampled or s.fleet) and all(t == at for t, at in s.now)

    def replace(self, name: str, stage: Stage[Any] | None) -> None:
        """Slot `name` runs `stage` from now on (None: it runs no more, as a dead process)."""
        for slot in self.slots:
            if slot.name == name:
                slot.runs = stage is not None
                slot.stage = stage if stage is not None else slot.stage
        self.plan()

    def step(self, k: int) -> None:
        """Run every stage once for step k (after the run plan's fault of step k, if any)."""
        if k in self.faults:
            name, make = self.faults[k]
            self.replace(name, make())
        t_ns = k * self.h_ns
        tick = Tick(k, t_ns, self.h if k else 0.0)
        board = self.board
        board[graph.CLOCK] = _new(Stamped, (Clock(t_ns), t_ns))
        last = k >= self.n
        for run, now, previous, latest, sampled, fleet, outputs, n_out, stops, slot in self._plan:
            if (stops and last) or not slot.runs:
                continue
            inputs = board if now is None else {topic: board[at] for topic, at in now}
            if previous and k:
                for topic, at in previous:
                    inputs[topic] = board[at]
            if latest:
                for topic, at in latest:
                    if at in board:
                        inputs[topic] = board[at]
            if sampled:
                self._sampled(k, t_ns, slot, sampled, inputs)
            if fleet:
                self._gather(k, t_ns, fleet, inputs)
            outs = run(tick, inputs)
            if len(outs) != n_out:
                raise ValueError(f'lockstep: {slot.name} returned {len(outs)} outputs, its stage declares {n_out}')
            for at, value in zip(outputs, outs):  # noqa: B905 (lengths checked above)
                if value is not None:  # None: not published at this step (a sensor at its own rate)
                    board[at] = _new(Stamped, (value, t_ns))

    def _sampled(self, k: int, t_ns: int, slot: Slot, sampled: tuple[tuple[str, str], ...],
                 inputs: dict[str, Stamped[Any]]) -> None:
        """Each input at its own rate, at the steps it comes (the stage says which): of this step."""
        for topic, at in sampled:
            inputs.pop(topic, None)
            if slot.stage.samples(topic, k):
                s = self.board.get(at)
                if s is None or s.stamp_ns != t_ns:
                    raise ValueError(f'lockstep: {slot.name} expects {at} at step {k}, which no stage published')
                inputs[topic] = s

    def _gather(self, k: int, t_ns: int, fleet: tuple[tuple[str, bool, tuple[tuple[int, str], ...]], ...],
                inputs: dict[str, Stamped[Any]]) -> None:
        """{tug i: value} of each fleet input, of the tugs that published it at the step it reads."""
        board = self.board
        for topic, previous, keys in fleet:
            if previous and not k:
                continue
            stamp = t_ns - self.h_ns if previous else t_ns
            got = {}
            for i, at in keys:
                s = board.get(at)
                if s is not None and s.stamp_ns == stamp:
                    got[i] = s.value
            inputs[topic] = _new(Stamped, (got, stamp))


def build(v: Values, stages: Mapping[str, type[Stage[Any]]], seed: int, wanted: Collection[str],
          remap: Mapping[tuple[str, str], str] | None = None,
          extra: Sequence[tuple[int, Stage[Any]]] = ()) -> Lockstep:
    """The lockstep of `stages` (graph name -> stage class, in the graph's order; the fleet
    row `tug` stands for every tug) on scenario values `v` and `seed`, keeping the stages
    whose outputs another reads or `wanted` names. `remap`: (stage name, input topic) -> the
    board key it reads instead; `extra`: (position, stage) added to the order (the oracle)."""
    h = float(v['run.control_period_s'])
    n_tugs = len(v['tugs.contact_x_m'])
    kinds: list[tuple[str, Stage[Any]]] = []
    for name, cls in stages.items():
        if name == graph.TUG:
            kinds += [(t, cls.from_values(v, seed, tug=graph.tug_of(t))) for t in graph.fleet_names(n_tugs)]
        else:
            kinds.append((name, cls.from_values(v, seed)))
    for position, stage in extra:
        kinds.insert(position, (stage.NAME, stage))
    remap = dict(remap or {})

    def outputs(name: str, stage: Stage[Any]) -> tuple[str, ...]:
        i = graph.tug_of(name)
        return tuple(graph.fleet_topic(t, i) if i and t in graph.FLEET_TOPICS else t for t in stage.OUTPUTS)

    slots: list[Slot] = []
    made: dict[str, int] = {graph.CLOCK: -1}  # board key -> position of the stage that writes it (the clock: first)
    every: set[str] = {graph.CLOCK}  # keys written at every step
    for pos, (name, stage) in enumerate(kinds):
        for t in outputs(name, stage):
            made[t] = pos
            if not stage.STOPS_BEFORE_LAST and t not in stage.SPARSE:
                every.add(t)
    read = {remap.get((s.NAME, t), t) for _, s in kinds for t in s.INPUTS}
    read |= {graph.fleet_topic(t, i) for t in graph.FLEET_TOPICS if t in read for i in range(1, n_tugs + 1)}
    for pos, (name, stage) in enumerate(kinds):
        outs = outputs(name, stage)
        if not (set(outs) & (read | set(wanted))):
            continue
        now: list[tuple[str, str]] = []
        previous: list[tuple[str, str]] = []
        latest: list[tuple[str, str]] = []
        sampled: list[tuple[str, str]] = []
        fleet: list[tuple[str, bool, tuple[tuple[int, str], ...]]] = []
        for t in stage.INPUTS:
            at, before = remap.get((stage.NAME, t), t), t in stage.PREVIOUS
            if t in graph.FLEET_TOPICS:
                fleet.append((t, before, tuple((i, graph.fleet_topic(t, i)) for i in range(1, n_tugs + 1))))
                continue
            # Read without a stamp check each step, so checked here: written at every step,
            # by a stage before it (after it, for an input of the step before), or kept latest.
            if t in stage.LATEST:
                latest.append((t, at))
                continue
            if t in stage.SAMPLED:  # of its step, at its own steps: written by a stage before it
                if made.get(at, pos) >= pos:
                    raise ValueError(f'lockstep: {name} reads {at} at its rate, which no stage before it writes')
                sampled.append((t, at))
                continue
            if at not in made or at not in every:
                raise ValueError(f'lockstep: {name} reads {at}, which no stage of the run writes at every step')
            if (made[at] < pos) == before:
                raise ValueError(f'lockstep: {name} reads {at} of {"the step before" if before else "its step"}, '
                                 f'but the stage that writes it runs {"before" if before else "after"} it')
            (previous if before else now).append((t, at))
        slots.append(Slot(name, stage, tuple(now), tuple(previous), tuple(latest), tuple(sampled), tuple(fleet),
                          outs, stage.STOPS_BEFORE_LAST))
    return Lockstep(slots, h, graph.period_ns(h), core_build.steps(v), fault_plan(v, stages, seed))


def fault_plan(v: Values, stages: Mapping[str, type[Stage[Any]]],
               seed: int) -> dict[int, tuple[str, Callable[[], Stage[Any] | None]]]:
    """What the run plan does to stages before a step (step -> (slot, the stage it runs from
    then, or None)): the tug process faults.kill_node kills stops at faults.kill_s and,
    restarted (faults.restart_s), runs again as a fresh tug."""
    i, dead_from, back_at = killed_tug(v)
    if not i:
        return {}
    name = f'tug_{i}'
    return {dead_from: (name, lambda: None),
            back_at: (name, lambda: stages[graph.TUG].from_values(v, seed, tug=i))}
