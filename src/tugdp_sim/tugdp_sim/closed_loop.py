"""The whole chain in one process, in the order the node system uses. No rclpy, no DDS.

Step k at t_k = k h (k = 0 .. N):
 1. sensors sample y_k from the plant's output eta_k + eta_w,k;
 2. the observer: at k = 0 it starts at y_0; after, it integrates [t_k-1, t_k] with y_k
    held and the wrench the tugs delivered over that period (tugs/status of t_k);
 3. guidance gives (eta_d, eta_d_dot, eta_d_ddot)(t_k), then steps to t_k+1;
 4. the SMC computes tau_c,k from the estimate and the reference;
 5. the allocator turns tau_c,k into f_k within the tug limits of t_k (tugs/status),
    delivering B f_k; the consequence check takes the estimate's bias as the load with
    the same limits (it feeds nothing back);
 6. each tug's radio link delivers (or loses, or delays) its share of f_k, each tug answers
    what came through its dynamics and loss policy (tugdp_tug), and the plant integrates
    [t_k, t_k+1] with the wrench of the mean forces they report (not after the last step). A
    tug whose process is killed (faults.kill_node = tug_i) reports nothing from the kill's
    step and is counted lost; restarted (faults.restart_s) it rejoins fresh at that step.
With `oracle`, the SMC gets the true low-frequency state and bias in place of the observer's
estimate: the floor every tuning is measured against (the observer still runs and is
recorded, the truth reaches nothing else).
This is the reference the node system reproduces exactly. The scene for RViz/Foxglove
(tugdp_core.scene) feeds nothing back: it is drawn from these series when the run is written
as a bag (tugdp_analysis.bagseries.write_inprocess), from the same messages the recorder draws it from.
"""
from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

from tugdp_allocation import build as allocation
from tugdp_allocation import consequence
from tugdp_control import build as control
from tugdp_core.keys import keys_of
from tugdp_core.maths import ssa
from tugdp_core.scenario import Scenario
from tugdp_observer import build as observation
from tugdp_sim import build
from tugdp_sim.fleet_status import local_fleet
from tugdp_sim.signals import DTYPES, SIGNALS

Series = dict[str, np.ndarray]


@dataclass(frozen=True)
class Run:
    scenario: Scenario
    seed: int
    series: Series  # every signal, first axis = control step k = 0 .. N
    oracle: bool = False  # the SMC was fed the truth (tugdp_sim.closed_loop.simulate)


# What the consequence analysis records: it feeds nothing back, so a run that records none
# of it (a sweep's task, which needs the metrics only) skips it.
CONSEQUENCE = frozenset({'consequence_level', 'consequence_margin', 'consequence_intact_margin',
                         'consequence_loss_margin', 'consequence_load'})
TUG_RECORD = frozenset({'tug_state', 'command_received', 'lost'})
_REFERENCES: dict[tuple[Any, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}  # the last few, by inputs


def reference(sc: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eta_d, eta_d_dot, eta_d_ddot) at t_0 .. t_N, rows by step: the guidance alone, which
    reads nothing of the loop (the same for every seed). Computed once per set of its inputs
    in a process (a sweep's worker reuses it), the same floats as stepping it in the loop."""
    key = (*(repr(sc[k]) for k in keys_of(control.guidance)), build.steps(sc), float(sc['run.control_period_s']))
    if key not in _REFERENCES:
        h, n = float(sc['run.control_period_s']), build.steps(sc)
        guidance = control.guidance(sc)
        rows: list[list[np.ndarray]] = [[], [], []]
        for _ in range(n + 1):
            for row, x in zip(rows, guidance.output(), strict=True):
                row.append(x)
            guidance.step(h)
        if len(_REFERENCES) >= 4:
            _REFERENCES.pop(next(iter(_REFERENCES)))
        arrays = (np.array(rows[0]), np.array(rows[1]), np.array(rows[2]))
        for a in arrays:
            a.flags.writeable = False  # shared by every run of the process: a write would be a bug
        _REFERENCES[key] = arrays
    return _REFERENCES[key]


def simulate(sc: Scenario, seed: int | None = None, duration_s: float | None = None,
             progress: Callable[[int, int], None] | None = None, oracle: bool = False,
             record: Collection[str] | None = None) -> Run:
    """The run of `sc` on `seed` (default the scenario's). `record`: the signals to keep
    (default every one of tugdp_sim.signals; a sweep keeps what its metrics read)."""
    seed = int(sc['run.seed'] if seed is None else seed)
    if duration_s is not None:
        sc = sc.with_values(run__duration_s=float(duration_s))
    want = frozenset(SIGNALS if record is None else record)
    if want - set(SIGNALS):
        raise ValueError(f'closed loop: no signal {sorted(want - set(SIGNALS))} (tugdp_sim.signals)')
    h = float(sc['run.control_period_s'])
    n = build.steps(sc)
    plant = build.plant(sc, seed)
    sensors = build.sensors(sc, seed)
    observer = observation.observer(sc)
    ref_eta, ref_eta_dot, ref_eta_ddot = reference(sc)
    smc = control.smc(sc)
    alloc = allocation.allocator(sc)
    reach = allocation.Reach(alloc.tugs)
    check = consequence.from_values(sc) if want & CONSEQUENCE else None
    tugs = local_fleet(sc, seed)
    fleet = tugs.status

    rec: dict[str, list[Any]] = defaultdict(list)  # every signal, one entry per step, stacked at the end
    f_delivered = np.zeros(fleet.n)  # mean force each tug delivered over [t_k-1, t_k] (N)
    tau_delivered = np.zeros(3)  # its wrench B f (N, N, N m), body FRD
    for k in range(n + 1):
        truth = (('eta', plant.eta), ('nu', plant.nu), ('b', plant.b), ('xi', plant.xi), ('eta_w', plant.eta_w))
        meas = sensors.sample(k, plant.output())
        if k == 0:
            observer.reset(meas.y)
        else:
            observer.step(meas.y, meas.position_valid, meas.heading_valid, tau_delivered, h)
        est = observer.estimate()
        eta_d, eta_d_dot, eta_d_ddot = ref_eta[k], ref_eta_dot[k], ref_eta_ddot[k]
        if oracle:  # the true low-frequency pose (heading wrapped, as estimates are), velocity and bias
            eta = plant.eta
            eta[2] = ssa(float(eta[2]))
            ctrl = smc.control(eta, plant.nu, eta_d, eta_d_dot, eta_d_ddot, plant.b)
        else:
            ctrl = smc.control(est.eta_hat, est.nu_hat, eta_d, eta_d_dot, eta_d_ddot, est.b_hat)
        available, f_max = fleet.available.copy(), fleet.f_max.copy()
        tug_record = ((('tug_state', fleet.state.copy()), ('command_received', fleet.received.copy()),
                       ('lost', fleet.lost.copy())) if want & TUG_RECORD else ())
        unreachable = reach(available) if 'unreachable' in want else None
        res = alloc.allocate(ctrl.tau_c, f_max)
        cq = check.check(est.b_hat, float(est.eta_hat[2]), available, f_max) if check is not None else None
        delivered = (('force_delivered', f_delivered), ('tau_delivered', tau_delivered))  # over [t_k-1, t_k]
        if k < n:
            f_delivered = tugs.step(k, res.f)  # over [t_k, t_k+1]
            tau_delivered = fleet.tau
            plant.step(tau_delivered, h)
        for name, value in (
                *truth, *delivered, ('y', meas.y), ('position_valid', meas.position_valid),
                ('heading_valid', meas.heading_valid),
                ('eta_hat', est.eta_hat), ('nu_hat', est.nu_hat), ('b_hat', est.b_hat), ('xi_hat', est.xi_hat),
                ('eta_d', eta_d), ('eta_d_dot', eta_d_dot), ('eta_d_ddot', eta_d_ddot),
                ('tau_c', ctrl.tau_c), ('s', ctrl.s), ('tau_achieved', res.tau_achieved), ('f', res.f),
                ('status', res.status), ('saturated_high', res.saturated_high),
                ('saturated_low', res.saturated_low), ('residual', res.residual), ('iterations', res.iterations),
                ('status_text', res.status_text), ('innovation', observer.innovation),
                ('measurement_used', k > 0 and (meas.position_valid or meas.heading_valid)),
                ('available', available), ('unreachable', unreachable), *tug_record,
                ('position_rejected', observer.position_rejected), ('rejected_total', observer.rejected),
                ('since_fix_s', observer.since_fix_s)):
            if name in want:
                rec[name].append(value)
        if cq is not None:
            for name, value in (('consequence_level', cq.level), ('consequence_margin', cq.margin),
                                ('consequence_intact_margin', cq.intact_margin),
                                ('consequence_loss_margin', cq.loss_margin), ('consequence_load', cq.load)):
                if name in want:
                    rec[name].append(value)
        if progress is not None:
            progress(k, n)
    if set(rec) != want:
        raise RuntimeError(f'closed loop records {sorted(set(rec) ^ want)} unlike tugdp_sim.signals')
    out: Series = {name: np.array(rec[name], dtype=DTYPES.get(name)) for name in SIGNALS if name in want}
    out['t'] = np.arange(n + 1) * h
    return Run(scenario=sc, seed=seed, series=out, oracle=oracle)
