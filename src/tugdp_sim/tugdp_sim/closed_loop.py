"""The whole chain in one process: the graph's stages (tugdp_sim.system.STAGES) run by the
in-process lockstep (tugdp_sim.scheduler), in the graph's order. No rclpy, no DDS.

Step k at t_k = k h (k = 0 .. N):
 1. the plant integrates [t_k-1, t_k] with the mean forces the tugs reported for step k-1
    (B f; not before step 0) and gives the truth and the fleet's status of t_k;
 2. the sensors sample y_k from the plant's output eta_k + eta_w,k;
 3. the observer: at k = 0 it starts at y_0; after, it integrates [t_k-1, t_k] with y_k
    held and the wrench the tugs delivered over that period (tugs/status of t_k);
 4. guidance gives (eta_d, eta_d_dot, eta_d_ddot)(t_k);
 5. the SMC computes tau_c,k from the estimate and the reference;
 6. the allocator turns tau_c,k into f_k within the tug limits of t_k (tugs/status);
 7. each tug's radio link delivers (or loses, or delays) its share of f_k, and each tug
    reports what came through its dynamics and loss policy over [t_k, t_k+1] (not after the
    last step). A tug whose process is killed (faults.kill_node = tug_i) reports nothing
    from the kill's step and is counted lost; restarted (faults.restart_s) it rejoins fresh;
 8. the consequence check takes the estimate's bias as the load with the limits of t_k (it
    feeds nothing back).
With `oracle`, the SMC gets the true low-frequency state and bias in place of the observer's
estimate: the floor every tuning is measured against (the observer still runs and is
recorded, the truth reaches nothing else). `stages` replaces a graph node's stage class by
a user's own (the same class runs as a node, tugdp_ros.stage_node).
This is the reference the node system reproduces exactly. The scene for RViz/Foxglove
(tugdp_core.scene) feeds nothing back: it is drawn from these series when the run is written
as a bag (tugdp_analysis.bagseries.write_inprocess), from the same messages the recorder draws it from.
"""
from __future__ import annotations

import operator
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tugdp_core import graph
from tugdp_core.scenario import Scenario
from tugdp_core.stage import Stage
from tugdp_sim import scheduler
from tugdp_sim.signals import DTYPES, SIGNALS
from tugdp_sim.stages import ORACLE, OracleStage
from tugdp_sim.system import stages_of

Series = dict[str, np.ndarray]


@dataclass(frozen=True)
class Run:
    scenario: Scenario
    seed: int
    series: Series  # every signal, first axis = control step k = 0 .. N
    oracle: bool = False  # the SMC was fed the truth (tugdp_sim.closed_loop.simulate)
    # with `keep`: every data topic's value at each step (tugdp_core.values; a tug's report, or
    # a sensor's message at its own rate, None at a step it made none), what the in-process bag
    # is written from
    values: dict[str, list[Any]] | None = None


# Where each signal comes from: the value of its topic (tugdp_core.values) and the field of
# the same name, but for these (the consequence's Result; the SMC's s, in process only).
_FIELDS = {'consequence_level': 'level', 'consequence_margin': 'margin',
           'consequence_intact_margin': 'intact_margin', 'consequence_loss_margin': 'loss_margin',
           'consequence_load': 'load'}
# The data topics every step has (the recorded ones but the clock, readiness, the exit
# diagnostics and what the recorder draws; the tugs' reports apart).
DATA = (graph.SHIP_STATE, graph.MEASUREMENT, graph.OBSERVER_STATE, graph.REFERENCE, graph.WRENCH,
        graph.TUG_COMMAND, graph.ALLOCATION_STATUS, graph.TUG_STATUS, graph.CONSEQUENCE)
SOURCES: dict[str, tuple[str, str]] = {name: (sig.topic or graph.WRENCH, _FIELDS.get(name, name))
                                       for name, sig in SIGNALS.items()}


def simulate(sc: Scenario, seed: int | None = None, duration_s: float | None = None,
             progress: Callable[[int, int], None] | None = None, oracle: bool = False,
             record: Collection[str] | None = None, stages: Mapping[str, type[Stage[Any]]] | None = None,
             keep: bool = False) -> Run:
    """The run of `sc` on `seed` (default the scenario's). `record`: the signals to keep
    (default every one of tugdp_sim.signals; a sweep keeps what its metrics read); `stages`:
    graph node -> a stage class of one's own in place of the bundled one; `keep`: keep every
    data topic's value at each step too (Run.values)."""
    seed = int(sc['run.seed'] if seed is None else seed)
    if duration_s is not None:
        sc = sc.with_values(run__duration_s=float(duration_s))
    want = frozenset(SIGNALS if record is None else record)
    if want - set(SIGNALS):
        raise ValueError(f'closed loop: no signal {sorted(want - set(SIGNALS))} (tugdp_sim.signals)')
    system = stages_of(sc)
    unknown = set(stages or ()) - set(system)
    if unknown:
        raise ValueError(f'closed loop: no graph node {sorted(unknown)} to replace (tugdp_sim.system.stages_of)')
    classes = {**system, **(stages or {})}
    topics = {SOURCES[name][0] for name in want} | (set(DATA) if keep else set())
    extra = [(1, OracleStage.from_values(sc))] if oracle else []
    loop = scheduler.build(sc, classes, seed, topics, remap={('smc', graph.OBSERVER_STATE): ORACLE} if oracle else None,
                           extra=extra)
    n, board, h_ns = loop.n, loop.board, loop.h_ns
    rows: dict[str, list[Any]] = {t: [] for t in topics}
    # what is not published every step: each tug's report, a sensor's at its own rate
    sparse = (*graph.expand(graph.FLEET_TOPICS, len(sc['tugs.contact_x_m'])),
              *dict.fromkeys(t for cls in classes.values() for t in cls.SPARSE)) if keep else ()
    rows.update({t: [] for t in sparse})
    kept = [(rows[t].append, t) for t in topics]
    for k in range(n + 1):
        loop.step(k)
        for append, t in kept:
            append(board[t][0])
        for t in sparse:  # its value of step k, if it made one
            s = board.get(t)
            rows[t].append(s.value if s is not None and s.stamp_ns == k * h_ns else None)
        if progress is not None:
            progress(k, n)
    out: Series = {}
    for name in SIGNALS:
        if name in want:
            topic, attr = SOURCES[name]
            get = operator.attrgetter(attr)
            out[name] = np.array([get(v) for v in rows[topic]], dtype=DTYPES.get(name))
    out['t'] = np.arange(n + 1) * float(sc['run.control_period_s'])
    return Run(scenario=sc, seed=seed, series=out, oracle=oracle, values=rows if keep else None)
