"""The in-process closed loop: determinism and the closed-loop criteria of the cores issue."""
from __future__ import annotations

import subprocess
import sys

import numpy as np

from tugdp_sim import bundled, closed_loop, metrics


def test_same_seed_same_run_other_seed_other_run() -> None:
    sc = bundled.load('paper')
    a = closed_loop.simulate(sc, seed=7, duration_s=30.0).series
    b = closed_loop.simulate(sc, seed=7, duration_s=30.0).series
    c = closed_loop.simulate(sc, seed=8, duration_s=30.0).series
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert not np.array_equal(a['eta'], c['eta'])


def _checks(run: closed_loop.Run) -> dict:
    s = run.series
    for k, v in s.items():
        if v.dtype != object:  # status_text holds strings
            assert not np.any(np.isnan(v.astype(float))), k
    f_max = np.array(run.scenario['tugs.f_max_n'])
    assert np.all(s['f'] >= 0.0) and np.all(s['f'] <= f_max)
    return metrics.compute(s, run.scenario)


def test_paper_scenario_berths_within_criteria(paper_runs) -> None:
    for run in paper_runs:
        m = _checks(run)
        assert m['sim_duration_s'] == 1500.0
        assert m['final_position_error_m'] <= 0.02, (run.seed, m)
        assert m['final_heading_error_deg'] <= 0.2, (run.seed, m)
        print(f"paper seed {run.seed}: max tracking error {m['max_tracking_error_m']:.3f} m, "
              f"saturated {100 * m['tug_saturation_fraction']:.1f} % of steps")


def test_feasible_scenario_never_saturates_and_tracks(feasible_runs, paper_runs) -> None:
    for run, paper in zip(feasible_runs, paper_runs, strict=True):
        m = _checks(run)
        assert not run.series['saturated_high'].any(), run.seed
        assert m['max_tracking_error_m'] <= 0.05, (run.seed, m)
        off = metrics.compute(paper.series, paper.scenario.with_values(run__transient_s=200.0))['max_tracking_error_m']
        print(f"seed {run.seed}: max tracking error, feasibility off {off:.3f} m, on {m['max_tracking_error_m']:.4f} m")


def test_cores_import_no_rclpy() -> None:
    code = ('import sys\n'
            'import tugdp_sim.closed_loop, tugdp_sim.metrics, tugdp_sim.build\n'
            'import tugdp_observer.passive_observer, tugdp_control.smc, tugdp_control.guidance\n'
            'import tugdp_allocation.allocator, tugdp_core.build, tugdp_core.scenario, tugdp_core.graph\n'
            'assert not [m for m in sys.modules if m.startswith("rclpy")], "rclpy imported"\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=60)
