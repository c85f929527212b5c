"""The adaptive wave peak estimate: its fixed point, its freezing, the gains that follow it, and
the Kalman filter's prediction against independent computations."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_core.maths import van_loan
from tugdp_observer.kalman import KalmanNoise, KalmanObserver
from tugdp_observer.passive_observer import ObserverGains, PassiveObserver
from tugdp_observer.wave_frequency import HIGHPASSES, WaveFrequencyEstimator

H = 0.1  # s
W0 = np.full(3, 0.8976)
M = np.diag([25.8, 33.8, 2.76])
D = np.diag([0.72, 0.89, 0.03]) * 10


def estimator(c: float = 1.0, a: float = 0.4, rate: float = 0.015) -> WaveFrequencyEstimator:
    return WaveFrequencyEstimator(W0, rate, c, a, 30.0, (0.3, 2.5))


def feed(est: WaveFrequencyEstimator, y: np.ndarray, every: int = 1, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    """Samples y (n x 3) into the estimator (eta_hat = 0); the estimate after each step."""
    rng = np.random.default_rng(seed)
    out = np.empty_like(y)
    for k in range(y.shape[0]):
        fresh = np.full(3, float(k % every == 0))
        out[k] = est.step(y[k] + noise * rng.standard_normal(3), fresh, np.zeros(3), H)
    return out


@pytest.mark.parametrize('w', [0.5, 0.6, 1.2, 1.6])
def test_a_sinusoid_is_found_at_its_frequency(w: float) -> None:
    """For one frequency E[x_dot^2] / E[x^2] = w^2 through any linear filter: the estimate
    converges to it from 0.8976 rad/s whatever the filter's corners."""
    t = np.arange(9000) * H
    y = 0.03 * np.cos(w * t[:, None] + np.array([0.0, 1.0, 2.0]))
    om = feed(estimator(), y)
    assert np.all(np.abs(om[-1] / w - 1.0) < 0.005), om[-1]
    assert np.all(np.abs(om[3000] / w - 1.0) < 0.02), om[3000]  # by 300 s


def fixed_point(S: np.ndarray, w: np.ndarray, c: float, a: float) -> float:
    """The estimator's fixed point for a signal of spectrum S(w), by numerical integration of the
    filtered spectrum's moments, iterated (an independent computation of what it converges to)."""
    wh = 0.8976
    for _ in range(300):
        lam, wl = c * wh, a * wh
        F = (lam ** 2 / (lam ** 2 + w ** 2)) ** 3 * (w ** 2 / (wl ** 2 + w ** 2)) ** HIGHPASSES
        wh = 0.5 * wh + 0.5 * math.sqrt(np.trapezoid(w ** 2 * F * S, w) / np.trapezoid(F * S, w))
    return wh


@pytest.mark.slow
@pytest.mark.parametrize('w0', [0.6, 1.2])
def test_on_the_plant_s_wave_process_it_settles_at_its_fixed_point(w0: float) -> None:
    """The second-order wave response of eq. (9) (zeta 0.1), sampled every 0.1 s: the estimate's
    median over 2500 s lies within 2 % of the fixed point of the filtered spectrum."""
    A = np.array([[0.0, 1.0], [-w0 ** 2, -2.0 * 0.1 * w0]])
    Phi, Q = van_loan(A, np.diag([0.0, 0.018 ** 2]), H)
    L = np.linalg.cholesky(Q)
    rng = np.random.default_rng(3)
    n = 30000
    x = np.zeros((2, 3))
    y = np.empty((n, 3))
    for k in range(n):
        x = Phi @ x + L @ rng.standard_normal((2, 3))
        y[k] = x[1]
    om = feed(estimator(), y)
    w = np.linspace(0.01, 40.0, 400000)
    S = w ** 2 / ((w0 ** 2 - w ** 2) ** 2 + (2 * 0.1 * w0 * w) ** 2)
    expected = fixed_point(S, w, 1.0, 0.4)
    assert abs(expected / w0 - 1.0) < 0.01  # the design: the fixed point near the peak (+0.8 %)
    assert np.all(np.abs(np.median(om[5000:], axis=0) / expected - 1.0) < 0.02), (np.median(om[5000:], axis=0),
                                                                                 expected)


def test_it_holds_through_an_outage_and_settles_again_after() -> None:
    t = np.arange(6000) * H
    y = 0.03 * np.cos(0.6 * t[:, None]) * np.ones(3)
    est = estimator()
    feed(est, y[:3000])
    for _ in range(3000, 3011):  # the held sample is used for hold_s (1 s), as between fixes
        est.step(np.zeros(3), np.zeros(3), np.zeros(3), H)
    before = est.omega.copy()
    for _ in range(3011, 4000):  # then nothing moves for the rest of 100 s without a sample
        est.step(np.zeros(3), np.zeros(3), np.zeros(3), H)
    assert np.array_equal(est.omega, before)
    after = [est.step(y[k], np.ones(3), np.zeros(3), H).copy() for k in range(4000, 4299)]
    assert all(np.array_equal(o, before) for o in after)  # settling for power_s (30 s) again
    assert np.all(np.abs(feed(est, y[4300:])[-1] / 0.6 - 1.0) < 0.01)


def test_bad_settings_are_named() -> None:
    with pytest.raises(ValueError, match='adapt_omega_bounds'):
        WaveFrequencyEstimator(W0, 0.015, 1.0, 0.4, 30.0, (1.0, 2.0))  # omega_0 outside
    with pytest.raises(ValueError, match='rate_per_s'):
        WaveFrequencyEstimator(W0, 0.0, 1.0, 0.4, 30.0, (0.3, 2.5))
    with pytest.raises(ValueError, match='gate_m'):
        WaveFrequencyEstimator(W0, 0.015, 1.0, 0.4, 30.0, (0.3, 2.5), gate_m=0.0)
    # K3 follows omega_hat: K3/K4 = 0.2 at omega_0 is 0.2 * 0.3 / 0.8976 = 0.067 < 1/T = 0.1 at 0.3 rad/s
    gains = ObserverGains(omega_0=W0, zeta=np.full(3, 0.1), zeta_n=np.full(3, 1.0), omega_c=np.full(3, 1.1),
                          T=np.full(3, 10.0), K3=np.full(3, 0.2), K4=np.full(3, 1.0))
    with pytest.raises(ValueError, match='adapt_omega_bounds: at its lower bound'):
        PassiveObserver(M=M, D=D, gains=gains, adapt=estimator())
    PassiveObserver(M=M, D=D, gains=gains)  # fine when the peak is known


def test_a_position_outlier_is_held_over_as_a_missing_sample() -> None:
    """A position sample farther than gate_m from eta_hat changes nothing but the heading's
    DOF: the run equals one in which that sample's position was never fresh."""
    t = np.arange(3000) * H
    y = 0.03 * np.cos(0.6 * t[:, None] + np.array([0.0, 1.0, 2.0]))
    a = WaveFrequencyEstimator(W0, 0.015, 1.0, 0.4, 30.0, (0.3, 2.5), gate_m=0.3)
    b = WaveFrequencyEstimator(W0, 0.015, 1.0, 0.4, 30.0, (0.3, 2.5), gate_m=0.3)
    outliers = set(range(500, 3000, 97))
    for k in range(3000):
        bad = y[k] + (np.array([2.0, -1.0, 0.0]) if k in outliers else 0.0)
        oa = a.step(bad, np.ones(3), np.zeros(3), H)
        ob = b.step(y[k], np.array([0.0, 0.0, 1.0]) if k in outliers else np.ones(3), np.zeros(3), H)
        assert np.array_equal(oa, ob), k
    assert np.all(np.abs(oa / 0.6 - 1.0) < 0.02), oa


def test_the_passive_gains_follow_the_estimate_by_the_rule() -> None:
    """At a peak w the wave model and gains are those of a design built at w with omega_c and
    K3 in their designed ratios to the peak (a second, independent construction); at omega_0
    they are the design's."""
    g = ObserverGains(omega_0=W0, zeta=np.full(3, 0.1), zeta_n=np.full(3, 3.0), omega_c=np.full(3, 1.1),
                      T=np.full(3, 1000.0), K3=np.array([0.8, 1.6, 0.2]), K4=np.array([8.0, 16.0, 2.0]))
    w = np.array([0.6, 0.7, 1.2])
    at_w = ObserverGains(omega_0=w, zeta=g.zeta, zeta_n=g.zeta_n, omega_c=w * 1.1 / 0.8976, T=g.T,
                         K3=g.K3 * w / 0.8976, K4=g.K4)
    Omega, K1, K2, K3 = g.at(w)
    np.testing.assert_allclose(Omega, at_w.Omega, rtol=1e-15)
    np.testing.assert_allclose(K1, at_w.K1, rtol=1e-14)
    np.testing.assert_allclose(K2, at_w.K2, rtol=1e-15)
    np.testing.assert_allclose(K3, at_w.K3, rtol=1e-15)
    obs = PassiveObserver(M=M, D=D, gains=g, adapt=estimator())
    obs._set_wave(w)
    np.testing.assert_allclose(obs._A0[0:6, 0:6], at_w.Omega, rtol=1e-15)
    np.testing.assert_allclose(obs._K123[0:12], np.vstack([at_w.K1, at_w.K2, np.diag(at_w.K3)]), rtol=1e-14)
    np.testing.assert_allclose(obs._K3g, np.diag(at_w.K3), rtol=1e-15)  # the RK4 form's too
    assert all(np.array_equal(a, b) for a, b in zip(g.at(W0.copy()), (g.Omega, g.K1, g.K2, g.K3), strict=True))


def kalman(adapt: bool = False) -> KalmanObserver:
    noise = KalmanNoise(np.array([0.018, 0.018, 0.00314]), np.array([0.000707, 0.000707, 0.000141]), 0.005,
                        math.radians(0.1))
    return KalmanObserver(M=M, D=D, omega_0=W0, zeta=np.full(3, 0.1), T=np.full(3, 1000.0), noise=noise,
                          adapt=estimator() if adapt else None)


def test_the_kalman_prediction_is_van_loan_s_of_its_jacobian_and_its_mean_the_model_s() -> None:
    """Q_d equals maths.van_loan on the full 15-state Jacobian (one exponential of the whole
    30 x 30 matrix, an independent computation); the mean after one period equals a fine RK4
    integration of the nonlinear model to the order of what the linearisation leaves out: the
    product of the heading's turn and the velocity's change over the period."""
    f = kalman()
    f.reset(np.array([1.0, 2.0, 0.7]))
    f.state[0:6] = [0.01, -0.02, 0.001, 0.02, 0.01, 0.002]
    f.state[9:15] = [0.01, -0.01, 0.002, 0.05, -0.02, 0.004]
    tau = np.array([0.1, -0.05, 0.01])
    A = f.jacobian(f.state)
    Phi_ref, Q_ref = van_loan(A, f.noise.GQGt(), H)
    Phi, Q, _ = f.discretised(H, tau)
    np.testing.assert_allclose(Phi, Phi_ref, rtol=0.0, atol=1e-13)
    np.testing.assert_allclose(Q, Q_ref, rtol=1e-9, atol=1e-20)
    x = f.state.copy()
    dt = H / 1000
    for _ in range(1000):  # RK4 of the nonlinear model
        k1 = f.f(x, tau)
        k2 = f.f(x + 0.5 * dt * k1, tau)
        k3 = f.f(x + 0.5 * dt * k2, tau)
        k4 = f.f(x + dt * k3, tau)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    x0 = f.state.copy()
    f.predict(tau, H)
    turn = abs(x0[14]) * H  # rad over the period
    dnu = float(np.linalg.norm(f.f(x0, tau)[12:14])) * H  # m/s over the period
    assert np.max(np.abs(f.state - x)) < H * turn * dnu  # 1.6e-8 m here; the wave and LF linear parts exact
    assert np.max(np.abs(f.state[[0, 1, 2, 3, 4, 5, 9, 10, 11]] - x[[0, 1, 2, 3, 4, 5, 9, 10, 11]])) < 1e-15


def test_the_kalman_filter_s_wave_model_follows_the_estimate() -> None:
    f = kalman(adapt=True)
    f.reset(np.zeros(3))
    t = np.arange(4000) * H
    rng = np.random.default_rng(1)
    for k in range(4000):
        y = 0.03 * np.cos(0.6 * t[k]) * np.ones(3) + 0.001 * rng.standard_normal(3)
        f.step(y, k % 2 == 0, True, np.zeros(3), H)
    assert np.all(np.abs(f.omega_hat / 0.6 - 1.0) < 0.03), f.omega_hat
    np.testing.assert_allclose(f._Omega[3:6, 0:3], -np.diag(f.omega_hat ** 2), rtol=1e-15)


def test_the_kalman_filter_s_estimate_takes_the_fixes_its_own_gate_rejects() -> None:
    """A Kalman filter told the wrong sea rejects good fixes on their NIS (here a gate that
    rejects all it may: 5 in a row, then one is taken); the estimate takes every fresh sample
    all the same and finds the sea (fed only the taken ones, 1.2 s apart, it would restart at
    each and never move)."""
    f = kalman(adapt=True)
    f.gate_nis = 1e-12
    f.reset(np.zeros(3))
    t = np.arange(4000) * H
    rng = np.random.default_rng(1)
    fixes = 0
    for k in range(4000):
        y = 0.03 * np.cos(0.6 * t[k]) * np.ones(3) + 0.001 * rng.standard_normal(3)
        f.step(y, k % 2 == 0, True, np.zeros(3), H)
        fixes += k % 2 == 0
    assert f.rejected > 0.8 * fixes, (f.rejected, fixes)
    assert np.all(np.abs(f.omega_hat / 0.6 - 1.0) < 0.03), f.omega_hat
