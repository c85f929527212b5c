"""The Kalman filter's core: its Jacobian, its update and its gate, against independent
computations. No rclpy."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_observer.kalman import N_STATE, H, KalmanNoise, KalmanObserver

M = np.diag([14.8, 19.2, 5.2])
D = np.diag([3.2, 6.1, 2.5])
NOISE = KalmanNoise(np.array([0.018, 0.018, 0.00314]), np.array([0.0014, 0.0014, 0.00028]), 0.005,
                    math.radians(0.1))


def kf(**kw: object) -> KalmanObserver:
    return KalmanObserver(M=M, D=D, omega_0=np.full(3, 0.8976), zeta=np.full(3, 0.1), T=np.full(3, 100.0),
                          noise=NOISE, **kw)  # type: ignore[arg-type]


def test_the_jacobian_is_the_models_derivative() -> None:
    """A = df/dx at a state with heading, velocity and bias, against central differences."""
    f = kf()
    rng = np.random.default_rng(3)
    x = rng.normal(size=N_STATE) * 0.3
    x[8] = 0.7  # psi (rad)
    tau = np.array([0.1, -0.05, 0.02])
    A = f.jacobian(x)
    eps = 1e-6
    numeric = np.column_stack([(f.f(x + eps * e, tau) - f.f(x - eps * e, tau)) / (2 * eps) for e in np.eye(N_STATE)])
    np.testing.assert_allclose(A, numeric, rtol=0, atol=1e-8)


def test_an_update_is_the_textbook_gain_and_a_position_outlier_is_gated_then_reacquired() -> None:
    """A full update equals x + P H' (H P H' + R)^-1 nu (solved directly); a fix far outside
    its innovation's spread is rejected, the heading still used, until gate_reacquire in a row."""
    f = kf(gate_reacquire=2)
    f.reset(np.array([1.0, 2.0, 0.3]))
    x0, P0 = f.state.copy(), f.P.copy()
    y = np.array([1.004, 1.997, 0.3015])
    f.update(y.copy(), np.ones(3))
    S = H @ P0 @ H.T + NOISE.R
    want = x0 + P0 @ H.T @ np.linalg.inv(S) @ (y - H @ x0)
    np.testing.assert_allclose(f.state, want, atol=1e-12)
    assert f.nis_dof == 3 and f.nis == pytest.approx(float((y - H @ x0) @ np.linalg.solve(S, y - H @ x0)))
    assert np.all(np.linalg.eigvalsh(f.P) > 0) and np.all(np.diag(f.P) <= np.diag(P0) + 1e-18)
    far = y + np.array([0.3, 0.0, 0.0])  # 0.3 m off: tens of innovation stds
    for _ in range(2):
        before = f.state.copy()
        f.update(far.copy(), np.ones(3))
        assert f.position_rejected and f.nis_dof == 1 and f.innovation[0] == 0.0
        assert not np.array_equal(f.state, before)  # the heading was still used
    f.update(far.copy(), np.ones(3))
    assert not f.position_rejected and f.rejected == 2  # the third in a row is taken


def test_a_prediction_without_noise_keeps_the_covariance_of_the_linear_map() -> None:
    """With the noise scaled to almost nothing, P after a step is Phi P Phi' of the Jacobian's
    exponential (scipy's expm, an independent computation)."""
    from scipy.linalg import expm
    quiet = KalmanNoise(NOISE.sigma_w, NOISE.Psi, NOISE.sigma_gnss, NOISE.sigma_gyro, q_scale=1e-30)
    f = KalmanObserver(M=M, D=D, omega_0=np.full(3, 0.8976), zeta=np.full(3, 0.1), T=np.full(3, 100.0), noise=quiet)
    f.reset(np.array([0.0, 0.0, 0.5]))
    f.state[12:15] = [0.05, 0.01, 0.002]
    A = f.jacobian(f.state)
    P0 = f.P.copy()
    f.predict(np.zeros(3), 0.1)
    Phi = expm(A * 0.1)
    np.testing.assert_allclose(f.P, Phi @ P0 @ Phi.T, rtol=1e-9, atol=1e-15)


def test_bad_settings_are_named() -> None:
    with pytest.raises(ValueError, match='gate_confidence'):
        kf(gate_confidence=1.0)
    with pytest.raises(ValueError, match='kalman q_scale'):
        KalmanNoise(NOISE.sigma_w, NOISE.Psi, 0.005, 0.001, q_scale=0.0)
    with pytest.raises(ValueError, match='observer step: h'):
        kf().step(np.zeros(3), True, True, np.zeros(3), 0.0)
