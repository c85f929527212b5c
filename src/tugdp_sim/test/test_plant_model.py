"""Plant: kinematics, steady state, RK4 accuracy, bias and wave statistics."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy import signal

from tugdp_core.maths import R, S, expm, ssa
from tugdp_sim.plant import Plant, chol2, van_loan

M = np.array([[25.70, 0.0, 0.0], [0.0, 41.70, 0.65], [0.0, 0.65, 5.26]])
D = np.array([[17.40, 0.0, 0.0], [0.0, 6.70, 0.50], [0.0, 0.50, 1.78]])
INF3 = np.full(3, math.inf)


def calm_plant(substeps: int = 10) -> Plant:
    return Plant(M=M, D=D, T_b=INF3, Psi=np.zeros(3), omega_0=np.ones(3), zeta_w=np.full(3, 0.1),
                 sigma_w=np.zeros(3), substeps=substeps)


def test_rotation_is_orthonormal_and_skew_derivative() -> None:
    for psi in np.linspace(-7.0, 7.0, 57):
        Rp = R(psi)
        assert np.allclose(Rp @ Rp.T, np.eye(3), atol=1e-15)
        assert math.isclose(np.linalg.det(Rp), 1.0, abs_tol=1e-15)
        h, r = 1e-6, 0.3
        dR = (R(psi + r * h) - R(psi - r * h)) / (2 * h)  # d/dt R(psi(t)), psi_dot = r
        assert np.allclose(dR, Rp @ S(r), atol=1e-8)


def test_ssa_wraps_to_half_open_interval() -> None:
    for a in (-10.0, -math.pi, 0.0, 3.0, math.pi, 10.0):
        w = ssa(a)
        assert -math.pi <= w < math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12)
        assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-12)


@pytest.mark.slow
def test_constant_tau_gives_nu_equal_D_inverse_tau() -> None:
    p = calm_plant()
    p.reset([0.0, 0.0, 0.5], np.zeros(3), np.zeros(3))
    tau = np.array([0.3, -0.1, 0.02])
    for _ in range(3000):  # 300 s, > 10 slowest time constants M/D
        p.step(tau, 0.1)
    assert np.allclose(p.nu, np.linalg.solve(D, tau), rtol=0, atol=1e-9)


@pytest.mark.slow
def test_rk4_matches_fine_step_reference_with_fourth_order() -> None:
    def run(substeps: int) -> np.ndarray:
        p = calm_plant(substeps)
        p.reset([0.0, 0.0, 0.3], [0.05, 0.02, 0.01], np.array([0.1, -0.05, 0.01]))
        for k in range(100):  # 10 s with a varying wrench
            p.step(np.array([0.4 * math.sin(0.3 * k), 0.2, 0.05 * math.cos(0.2 * k)]), 0.1)
        return p.state
    ref = run(400)
    e1 = np.linalg.norm(run(1) - ref)
    e2 = np.linalg.norm(run(2) - ref)
    assert np.linalg.norm(run(10) - ref) < 1e-9
    assert 10.0 < e1 / e2 < 22.0  # halving the step cuts the error ~16x: fourth order


@pytest.mark.slow
def test_bias_variance_and_wave_spectral_peak() -> None:
    T, Psi, omega_0, zeta, sigma = 1.0, np.array([0.2, 0.1, 0.05]), 2.0, 0.1, np.array([0.3, 0.2, 0.1])
    p = Plant(M=M, D=D, T_b=np.full(3, T), Psi=Psi, omega_0=np.full(3, omega_0), zeta_w=np.full(3, zeta),
              sigma_w=sigma, substeps=2, rng_bias=np.random.default_rng(11), rng_wave=np.random.default_rng(12))
    h, n = 0.1, 40000
    b = np.empty((n, 3))
    eta_w = np.empty((n, 3))
    tau = np.zeros(3)
    for k in range(n):
        p.step(tau, h)
        b[k], eta_w[k] = p.b, p.eta_w
    skip = 200  # 20 s = 20 T of start-up
    var = b[skip:].var(axis=0)
    assert np.all(np.abs(var / (Psi ** 2 * T / 2.0) - 1.0) < 0.10), var / (Psi ** 2 * T / 2.0)
    # Stationary variance of eta_w = xi_2: sigma^2 / (4 zeta omega_0).
    var_w = eta_w[skip:].var(axis=0)
    assert np.all(np.abs(var_w / (sigma ** 2 / (4 * zeta * omega_0)) - 1.0) < 0.15)
    for i in range(3):
        f, pxx = signal.welch(eta_w[skip:, i], fs=1.0 / h, nperseg=4096)
        peak = 2.0 * math.pi * f[np.argmax(pxx)]
        assert abs(peak / omega_0 - 1.0) < 0.10, (i, peak)


def test_expm_matches_scipy() -> None:
    rng = np.random.default_rng(2)
    for scale in (0.01, 1.0, 30.0):
        A = rng.normal(0.0, scale, (6, 6))
        ref = scipy.linalg.expm(A)
        assert np.max(np.abs(expm(A) - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_wave_discretisation_is_exact() -> None:
    """Van Loan's Q equals the Lyapunov identity Q = P - Phi P Phi' of the stationary
    covariance P (A P + P A' + G G' = 0), an independent computation, at any step."""
    w, z, sigma = 0.9, 0.1, 0.3
    A = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
    GGt = np.array([[0.0, 0.0], [0.0, sigma ** 2]])
    P = scipy.linalg.solve_continuous_lyapunov(A, -GGt)
    for dt in (0.01, 0.1, 2.0):
        Phi, Q = van_loan(A, GGt, dt)
        assert np.allclose(Phi, scipy.linalg.expm(A * dt), rtol=0.0, atol=1e-13)
        assert np.allclose(Q, P - Phi @ P @ Phi.T, rtol=1e-9, atol=1e-15)
        L = chol2(Q)
        assert np.allclose(L @ L.T, Q, rtol=1e-12, atol=1e-18)
    assert np.all(chol2(np.zeros((2, 2))) == 0.0)  # no noise: an exact zero factor


@pytest.mark.slow
def test_bias_statistics_are_exact_at_a_coarse_step() -> None:
    """One step of h = T: the exact map keeps the stationary variance Psi^2 T / 2 (an
    Euler-Maruyama step would give Psi^2 T / (2 - h/T) = twice that)."""
    T, Psi = 1.0, np.array([0.2, 0.1, 0.05])
    p = Plant(M=M, D=D, T_b=np.full(3, T), Psi=Psi, omega_0=np.ones(3), zeta_w=np.full(3, 0.1),
              sigma_w=np.zeros(3), substeps=1, rng_bias=np.random.default_rng(4))
    b = np.empty((20000, 3))
    for k in range(len(b)):
        p.step(np.zeros(3), T)
        b[k] = p.b
    assert np.all(np.abs(b[20:].var(axis=0) / (Psi ** 2 * T / 2.0) - 1.0) < 0.05)
