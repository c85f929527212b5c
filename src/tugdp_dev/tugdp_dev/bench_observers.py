"""`scripts/tugdp bench --observers-only`: what an observer step costs in process, the Kalman
filter against the passive observer, each with and without the adaptive wave peak estimate.

Every observer takes the same inputs: the measurements and the delivered wrench of one
in-process run of the scenario (its first `steps` control periods), replayed into a fresh
observer per repetition. The four are timed in turn, `repeats` rounds, and each one's best
round is kept, so that the machine's drift touches them alike; the ratios are of those bests,
measured in the same run.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

from tugdp_core import scenario
from tugdp_observer.build import observer
from tugdp_sim import closed_loop

KINDS = {'passive': ('passive', False), 'passive adaptive': ('passive', True), 'kalman': ('kalman', False),
         'kalman adaptive': ('kalman', True)}


def measure(sc: scenario.Scenario, steps: int = 3000, repeats: int = 5) -> dict[str, Any]:
    h = float(sc['run.control_period_s'])
    run = closed_loop.simulate(sc, duration_s=steps * h,
                               record=('y', 'position_valid', 'heading_valid', 'tau_delivered'))
    s = run.series
    inputs = [(s['y'][k], bool(s['position_valid'][k]), bool(s['heading_valid'][k]), s['tau_delivered'][k])
              for k in range(1, steps + 1)]
    best = dict.fromkeys(KINDS, float('inf'))
    for _ in range(repeats):
        for name, (kind, adapt) in KINDS.items():
            obs = observer(sc.with_values(observer__kind=kind, observer__adapt_omega=adapt))
            obs.reset(np.nan_to_num(s['y'][0]))
            t0 = time.perf_counter()
            for y, pv, hv, tau in inputs:
                obs.step(np.nan_to_num(y), pv, hv, tau, h)
            best[name] = min(best[name], (time.perf_counter() - t0) / steps)
    us = {k: 1e6 * v for k, v in best.items()}
    return {'steps': steps, 'repeats': repeats, 'step_us': us,
            'kalman_over_passive': us['kalman'] / us['passive'],
            'kalman_over_passive_adaptive': us['kalman adaptive'] / us['passive adaptive']}


def line(r: dict[str, Any]) -> str:
    us = r['step_us']
    return (f"observer step: passive {us['passive']:.0f} us, kalman {us['kalman']:.0f} us "
            f"({r['kalman_over_passive']:.2f}x); adaptive: passive {us['passive adaptive']:.0f} us, kalman "
            f"{us['kalman adaptive']:.0f} us ({r['kalman_over_passive_adaptive']:.2f}x)")
