"""The whole chain in one process, in the order the node system uses. No rclpy, no DDS.

Step k at t_k = k h (k = 0 .. N):
 1. sensors sample y_k from the plant's output eta_k + eta_w,k;
 2. the observer: at k = 0 it starts at y_0; after, it integrates [t_k-1, t_k] with y_k
    held and the wrench the tugs delivered over that period, B f_k-1;
 3. guidance gives (eta_d, eta_d_dot, eta_d_ddot)(t_k), then steps to t_k+1;
 4. the SMC computes tau_c,k from the estimate and the reference;
 5. the allocator turns tau_c,k into f_k for the tugs available at t_k, delivering B f_k;
 6. the plant integrates [t_k, t_k+1] with B f_k held (not after the last step).
This is the reference the node system reproduces exactly.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tugdp_sim import build, faults
from tugdp_sim.scenario import Scenario

Series = dict[str, np.ndarray]


@dataclass(frozen=True)
class Run:
    scenario: Scenario
    seed: int
    series: Series  # every signal, first axis = control step k = 0 .. N


def simulate(sc: Scenario, seed: int | None = None, duration_s: float | None = None,
             progress: Callable[[int, int], None] | None = None) -> Run:
    seed = int(sc['run.seed'] if seed is None else seed)
    if duration_s is not None:
        sc = sc.with_values(run__duration_s=float(duration_s))
    h = float(sc['run.control_period_s'])
    n = build.steps(sc)
    plant = build.plant(sc, seed)
    sensors = build.sensors(sc, seed)
    observer = build.observer(sc)
    guidance = build.guidance(sc)
    smc = build.smc(sc)
    alloc = build.allocator(sc)
    reach = build.Reach(alloc.tugs)
    ntug = alloc.tugs.n

    names3 = ('eta', 'nu', 'b', 'eta_w', 'y', 'eta_hat', 'nu_hat', 'b_hat', 'eta_d', 'eta_d_dot',
              'eta_d_ddot', 'tau_c', 'tau_achieved', 's')
    out: Series = {k: np.zeros((n + 1, 3)) for k in names3}
    out.update({'t': np.arange(n + 1) * h, 'xi': np.zeros((n + 1, 6)), 'xi_hat': np.zeros((n + 1, 6)),
                'f': np.zeros((n + 1, ntug)), 'status': np.zeros(n + 1, dtype=int),
                'saturated_high': np.zeros((n + 1, ntug), dtype=bool),
                'saturated_low': np.zeros((n + 1, ntug), dtype=bool), 'residual': np.zeros((n + 1, 3)),
                'iterations': np.zeros(n + 1, dtype=int), 'status_text': np.zeros(n + 1, dtype=object),
                'innovation': np.zeros((n + 1, 3)), 'measurement_used': np.zeros(n + 1, dtype=bool),
                'available': np.zeros((n + 1, ntug), dtype=bool), 'unreachable': np.zeros((n + 1, 6), dtype=bool),
                'position_rejected': np.zeros(n + 1, dtype=bool), 'rejected_total': np.zeros(n + 1, dtype=int),
                'since_fix_s': np.zeros(n + 1),
                'position_valid': np.zeros(n + 1, dtype=bool), 'heading_valid': np.zeros(n + 1, dtype=bool)})
    tau_delivered = np.zeros(3)
    for k in range(n + 1):
        out['eta'][k], out['nu'][k], out['b'][k], out['xi'][k] = plant.eta, plant.nu, plant.b, plant.xi
        out['eta_w'][k] = plant.eta_w
        meas = sensors.sample(k, plant.output())
        if k == 0:
            observer.reset(meas.y)
        else:
            observer.step(meas.y, meas.position_valid, meas.heading_valid, tau_delivered, h)
        est = observer.estimate()
        eta_d, eta_d_dot, eta_d_ddot = guidance.output()
        guidance.step(h)
        ctrl = smc.control(est.eta_hat, est.nu_hat, eta_d, eta_d_dot, eta_d_ddot, est.b_hat)
        available = faults.tugs_available(sc, k * h, ntug)
        res = alloc.allocate(ctrl.tau_c, available)
        tau_delivered = res.tau_achieved
        if k < n:
            plant.step(tau_delivered, h)
        out['y'][k], out['position_valid'][k], out['heading_valid'][k] = meas.y, meas.position_valid, meas.heading_valid
        out['eta_hat'][k], out['nu_hat'][k], out['b_hat'][k], out['xi_hat'][k] = (
            est.eta_hat, est.nu_hat, est.b_hat, est.xi_hat)
        out['eta_d'][k], out['eta_d_dot'][k], out['eta_d_ddot'][k] = eta_d, eta_d_dot, eta_d_ddot
        out['tau_c'][k], out['s'][k] = ctrl.tau_c, ctrl.s
        out['tau_achieved'][k], out['f'][k], out['status'][k] = res.tau_achieved, res.f, res.status
        out['saturated_high'][k], out['saturated_low'][k] = res.saturated_high, res.saturated_low
        out['residual'][k], out['iterations'][k], out['status_text'][k] = res.residual, res.iterations, res.status_text
        out['innovation'][k] = observer.innovation
        out['measurement_used'][k] = k > 0 and (meas.position_valid or meas.heading_valid)
        out['available'][k], out['unreachable'][k] = available, reach(available)
        out['position_rejected'][k], out['rejected_total'][k] = observer.position_rejected, observer.rejected
        out['since_fix_s'][k] = observer.since_fix_s
        if progress is not None:
            progress(k, n)
    return Run(scenario=sc, seed=seed, series=out)
