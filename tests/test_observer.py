"""Passive observer: convergence, wave filtering, propagation without measurement, wrapping."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tugdp_core.maths import R
from tugdp_observer import build as observer_build
from tugdp_observer.passive_observer import ObserverGains, PassiveObserver
from tugdp_sim import bundled, closed_loop

INF = math.inf


@pytest.mark.slow
def test_converges_without_noise_or_waves_under_constant_bias() -> None:
    b0 = [0.05, -0.04, 0.01]
    sc = bundled.load('paper').with_values(
        waves__sigma=[0.0, 0.0, 0.0], sensors__gnss_sigma_m=0.0, sensors__gyro_sigma_deg=0.0,
        bias__Psi=[0.0, 0.0, 0.0], bias__T_s=[INF, INF, INF], bias__b0=b0,
        observer__T_s=[INF, INF, INF], run__duration_s=600.0)
    s = closed_loop.simulate(sc, seed=5).series
    assert np.allclose(s['b'][-1], b0, atol=0)  # the plant's bias really is constant
    pos_err = np.hypot(*(s['eta_hat'][-1, :2] - s['eta'][-1, :2]))
    assert pos_err < 1e-3, pos_err
    assert abs(s['eta_hat'][-1, 2] - s['eta'][-1, 2]) < 1e-3
    assert np.linalg.norm(s['b_hat'][-1] - s['b'][-1]) <= 0.02 * np.linalg.norm(b0)


def test_filters_waves_and_noise(paper_runs) -> None:
    for run in paper_runs:
        s = run.series
        after = s['t'] >= run.scenario['run.transient_s']
        valid = after & s['position_valid']
        obs = np.sqrt(np.mean(np.sum((s['eta_hat'][after, :2] - s['eta'][after, :2]) ** 2, axis=1)))
        meas = np.sqrt(np.mean(np.sum((s['y'][valid, :2] - s['eta'][valid, :2]) ** 2, axis=1)))
        assert obs <= 0.2 * meas, (run.seed, obs, meas)


def _observer() -> PassiveObserver:
    sc = bundled.load('paper')
    return observer_build.observer(sc)


def test_step_without_measurement_is_pure_propagation() -> None:
    obs = _observer()
    x0 = np.array([0.1, -0.2, 0.01, 0.02, -0.01, 0.003, 1.0, 2.0, 0.4, 0.01, -0.02, 0.003, 0.05, 0.01, 0.002])
    obs.state = x0.copy()
    tau = np.array([0.2, -0.1, 0.03])
    g = obs.gains
    Minv = np.linalg.inv(obs.M)

    def model(_t: float, x: np.ndarray) -> np.ndarray:  # eq. (10) with y_tilde = 0
        xi, eta, b, nu = x[0:6], x[6:9], x[9:12], x[12:15]
        psi = eta[2] + xi[5]  # no heading sample: R() uses the estimated output heading
        return np.concatenate([g.Omega @ xi, R(psi) @ nu, -b / g.T,
                               Minv @ (-obs.D @ nu + R(psi).T @ b + tau)])

    ref = solve_ivp(model, (0.0, 0.1), x0, rtol=1e-12, atol=1e-14).y[:, -1]
    got = obs.step(np.array([99.0, 99.0, 3.0]), False, False, tau, 0.1)
    assert np.allclose(got, ref, rtol=0, atol=1e-9)


def test_heading_innovation_is_wrapped() -> None:
    obs = _observer()
    obs.reset([0.0, 0.0, -math.pi + 0.01])
    x = obs.state
    dx = obs._f(x, np.array([0.0, 0.0, math.pi - 0.01]), np.ones(3), np.zeros(3))
    # y_tilde_psi = ssa(pi - 0.01 - (-pi + 0.01)) = -0.02, not 2 pi - 0.02.
    assert math.isclose(dx[8], obs.gains.K2[2, 2] * -0.02, rel_tol=1e-9)


def test_estimate_heading_is_wrapped() -> None:
    obs = _observer()
    obs.reset([0.0, 0.0, 3 * math.pi])
    assert -math.pi <= obs.estimate().eta_hat[2] < math.pi


@pytest.mark.parametrize('change, culprit', [
    (dict(omega_c=[0.5, 1.1, 1.1]), 'omega_c'),
    (dict(zeta_n=[0.05, 1.0, 1.0]), 'zeta_n'),
    (dict(K3=[1.0, 0.1, 0.01]), 'K3/K4'),
    (dict(T=[1.0, 100.0, 100.0]), '1/T'),
    (dict(K4=[1.0, -1.0, 1.0]), 'K4'),
])
def test_bad_gains_are_named(change: dict, culprit: str) -> None:
    base = dict(omega_0=[0.9] * 3, zeta=[0.1] * 3, zeta_n=[1.0] * 3, omega_c=[1.1] * 3, T=[100.0] * 3,
                K3=[0.1] * 3, K4=[1.0] * 3)
    base.update(change)
    with pytest.raises(ValueError, match=culprit.replace('/', '.')):
        ObserverGains(**{k: np.array(v) for k, v in base.items()})


@pytest.mark.slow
def test_linear_form_equals_rk4_stage_by_stage() -> None:
    """The matrix-polynomial step (heading measured) is RK4 itself, to rounding, also when
    the measured heading wraps across +-pi while the estimate does not."""
    sc = bundled.load('paper')
    fast = observer_build.observer(sc)
    staged = observer_build.observer(sc)
    staged.linear_form = False
    rng = np.random.default_rng(3)
    y0 = np.array([0.1, -0.2, 3.1])
    fast.reset(y0)
    staged.reset(y0)
    wrapped = 0
    for k in range(2000):
        y = y0 + rng.normal(0.0, 0.05, 3)
        wrapped += y[2] > math.pi
        y[2] = (y[2] + math.pi) % (2.0 * math.pi) - math.pi
        tau = rng.normal(0.0, 0.3, 3)
        a = fast.step(y, k % 2 == 0, True, tau, 0.1)
        b = staged.step(y, k % 2 == 0, True, tau, 0.1)
        assert np.max(np.abs(a - b)) < 1e-12, k
    assert wrapped > 100  # the wrap really happened
