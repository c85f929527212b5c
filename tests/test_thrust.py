"""Thrust quality (issue: tug commands a real tug can follow): the metrics against independent
computations, the tug dynamics against their closed forms, the oracle's use of the truth, and
the dp-tuned targets on seeds the tuning never saw."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tugdp_dev.tune import VALIDATION_SEEDS
from tugdp_sim import bundled, closed_loop, metrics
from tugdp_tug.tug import respond_one

H = 0.1


def test_hf_share_equals_an_independent_fft_on_a_known_spectrum() -> None:
    t = np.arange(round(2 * math.pi / 0.05 * 4 / H)) * H  # 4 periods of the slow line: no leakage
    n = t.size - t.size % 2
    t = t[:n]
    a, b = 0.03, 0.01
    slow, fast = a * np.sin(0.05 * t), b * np.sin(2.0 * t)
    f = np.column_stack([0.1 + slow + fast, 0.2 + slow, np.full(n, 0.05)])
    share = metrics.hf_share(f, H, 0.3)
    # independent: the two-sided DFT, |omega| > band over everything but the mean
    X = np.fft.fft(f - f.mean(axis=0), axis=0)
    w = np.abs(2 * np.pi * np.fft.fftfreq(n, H))
    P = np.abs(X) ** 2
    expect = (P * (w[:, None] > 0.3)).sum(axis=0) / np.maximum(P[w > 0].sum(axis=0), 1e-300)
    assert share[0] == pytest.approx(expect[0], rel=1e-9)
    # the known spectrum: variance b^2/2 of 2 rad/s in a^2/2 + b^2/2; the line at 0.05 rad/s
    # is not exactly on the grid, so the leakage bounds the agreement
    assert share[0] == pytest.approx(b ** 2 / (a ** 2 + b ** 2), abs=0.02)
    assert share[1] < 0.02 and share[2] == 0.0  # no variance: no high-frequency content


def test_rate_rms_of_a_sine() -> None:
    t = np.arange(0, 600.0, H)
    A, w = 0.02, 0.5
    got = metrics.rate_rms(np.column_stack([A * np.sin(w * t)]), H)[0]
    assert got == pytest.approx(A * w / math.sqrt(2), rel=0.01)


def euler(f: float, u: float, T: float, r: float, h: float, n: int = 200_000) -> tuple[float, float]:
    dt, acc = h / n, 0.0
    for _ in range(n):
        rate = (u - f) / T if T > 0 else math.copysign(math.inf, u - f) if u != f else 0.0
        f += dt * max(-r, min(r, rate))
        if T == 0 and (u - f) * math.copysign(1.0, rate) < 0:  # pure rate limit: stop at u
            f = u
        acc += f * dt
    return f, acc / h


@pytest.mark.parametrize('f0, u, T, r', [(0.0, 0.4, 1.0, math.inf), (0.3, 0.0, 0.5, math.inf),
                                         (0.0, 0.5, 0.0, 0.1), (0.0, 0.02, 0.0, 0.1), (0.0, 0.5, 1.0, 0.1),
                                         (0.2, 0.21, 1.0, 0.1), (0.4, 0.05, 2.0, 0.05)])
def test_tug_response_equals_its_closed_form_and_a_fine_integration(f0: float, u: float, T: float, r: float) -> None:
    h = 0.1
    end, mean = respond_one(f0, u, T, r, h)
    if math.isinf(r):  # pure lag: e(h) = e0 exp(-h/T), mean = u - e0 T (1 - exp(-h/T)) / h
        e0 = u - f0
        assert end == pytest.approx(u - e0 * math.exp(-h / T), abs=1e-15)
        assert mean == pytest.approx(u - e0 * T * (1 - math.exp(-h / T)) / h, abs=1e-15)
    if T == 0.0 and abs(u - f0) >= r * h:  # pure rate limit, still ramping
        assert end == pytest.approx(f0 + math.copysign(r * h, u - f0), abs=1e-15)
    ref_end, ref_mean = euler(f0, u, T, r, h)
    assert end == pytest.approx(ref_end, abs=2e-6) and mean == pytest.approx(ref_mean, abs=2e-6)
    assert abs(end - f0) <= r * h * (1 + 1e-12)  # never faster than the rate limit


def test_ideal_tugs_deliver_the_command_and_a_lost_tug_nothing() -> None:
    from tugdp_core import graph
    from tugdp_core.stage import Stamped, Tick
    from tugdp_core.values import TugCommand
    from tugdp_sim.stages import PlantStage
    from tugdp_tug.stages import TugStage

    def fleet(v: Any) -> Any:
        """The tugs and the plant's view of them, stepped as the lockstep steps them."""
        tugs = [TugStage.from_values(v, tug=i) for i in (1, 2, 3, 4)]
        plant = PlantStage.from_values(v)
        h_ns = graph.period_ns(0.1)
        status = plant.step(Tick(0, 0, 0.0), {})[1]

        def step(k: int, u: np.ndarray) -> Any:
            none = np.zeros(4)  # the geometry the command carries (a tug reads only its slot)
            command = {graph.TUG_COMMAND: Stamped(TugCommand(u, status.available, none, none, none), k * h_ns)}
            reports = {t.i: t.step(Tick(k, k * h_ns, 0.1), command)[0] for t in tugs}
            return plant.step(Tick(k + 1, (k + 1) * h_ns, 0.1), {graph.TUG_REPORT: Stamped(reports, k * h_ns)})[1]
        return status, step

    sc = bundled.load('paper')
    u = np.array([0.1, 0.2, 0.3, 0.4])
    assert np.array_equal(fleet(sc)[1](0, u).force_delivered, u)
    lost = sc.with_values(faults__tug_lost=4, faults__tug_lost_s=0.0, faults__tug_back_s=100.0,
                          tugs__lag_s=[1.0] * 4, tugs__rate_limit_n_per_s=[0.1] * 4)
    status, step = fleet(lost)
    assert not status.available[3]
    for k in range(5):
        mean = step(k, u).force_delivered
    assert mean[3] == 0.0 and 0.0 < mean[0] < u[0]


@pytest.mark.slow
def test_the_oracle_feeds_the_smc_the_truth_and_only_then() -> None:
    """The wrench of every step equals the SMC's law on the estimate in a normal run and on
    the truth in an oracle run, recomputed from the recorded series; the runs differ."""
    from tugdp_control import build as control
    from tugdp_core.maths import ssa
    sc = bundled.load('dp-tuned')
    for oracle in (False, True):
        run = closed_loop.simulate(sc, duration_s=60.0, oracle=oracle)
        s, smc = run.series, control.smc(sc)
        assert run.oracle is oracle
        for k in range(0, s['t'].size, 37):
            if oracle:
                eta = s['eta'][k].copy()
                eta[2] = ssa(float(eta[2]))
                args = (eta, s['nu'][k], s['eta_d'][k], s['eta_d_dot'][k], s['eta_d_ddot'][k], s['b'][k])
            else:
                args = (s['eta_hat'][k], s['nu_hat'][k], s['eta_d'][k], s['eta_d_dot'][k], s['eta_d_ddot'][k],
                        s['b_hat'][k])
            assert np.array_equal(smc.control(*args).tau_c, s['tau_c'][k]), (oracle, k)


def _metrics(run: closed_loop.Run) -> dict[str, Any]:
    m = metrics.compute(run.series, run.scenario)
    late = run.series['t'] >= 1100.0  # after arrival: the error must stay small, no sustained oscillation
    track = np.hypot(*(run.series['eta'][late, :2] - run.series['eta_d'][late, :2]).T)
    return {**m, 'late_max_tracking_m': float(track.max())}


@pytest.fixture(scope='module')
def tuned_runs(shared_runs: dict) -> dict[tuple[int, bool], dict[str, Any]]:
    """dp-tuned on the validation seeds, with and without the oracle (simulated with the suite's
    shared runs, tests/conftest.py)."""
    return {(seed, oracle): _metrics(shared_runs[('dp-tuned', seed, oracle)]) for seed in VALIDATION_SEEDS
            for oracle in (False, True)}


@pytest.mark.parametrize('seed', VALIDATION_SEEDS)
def test_dp_tuned_meets_its_targets_on_unseen_seeds(tuned_runs: dict, seed: int) -> None:
    m, oracle = tuned_runs[(seed, False)], tuned_runs[(seed, True)]
    f_max = bundled.load('dp-tuned')['tugs.f_max_n']
    assert max(m['thrust_rate_rms_n_per_s']) <= 0.02
    assert max(m['thrust_hf_share']) <= 0.3
    assert sum(m['thrust_impulse_ns']) <= 1.5 * sum(oracle['thrust_impulse_ns'])
    assert m['final_position_error_m'] <= 0.02 and m['final_heading_error_deg'] <= 0.2
    assert m['max_tug_thrust_n'] < min(f_max) and m['tug_saturation_fraction'] == 0.0
    assert m['observer_rms_position_error_m'] <= 0.2 * m['measurement_rms_position_error_m']
    # no limit cycle with the tug dynamics: the delivered force is quiet and the ship stays put
    assert max(m['delivered_thrust_hf_share']) <= 0.3
    assert m['late_max_tracking_m'] <= 0.02
