"""Reference model (eq. 29) and the sliding mode controller (eq. 13-28)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_control import build as control_build
from tugdp_control.guidance import ReferenceLimits, ReferenceModel
from tugdp_control.smc import SlidingModeController
from tugdp_core import build as core_build
from tugdp_core.tugs import max_along
from tugdp_sim import bundled
from tugdp_sim.plant import Plant


@pytest.mark.slow
def test_unlimited_reference_is_eq_29_closed_form() -> None:
    wn = np.array([0.01, 0.015, 0.01])
    ref = ReferenceModel(omega_n=wn, zeta=np.ones(3))
    x0, r = np.array([0.0, 0.0, math.radians(30)]), np.array([10.0, 10.0, 0.0])
    ref.reset(x0, r)
    h = 0.1
    for k in range(6000):
        t = k * h
        eta_d, eta_d_dot, _ = ref.output()
        exact = r + (x0 - r) * (1 + wn * t) * np.exp(-wn * t)  # critically damped step response
        exact_dot = (x0 - r) * (-wn ** 2 * t) * np.exp(-wn * t)
        assert np.allclose(eta_d, exact, atol=1e-9) and np.allclose(eta_d_dot, exact_dot, atol=1e-11)
        ref.step(h)


def test_heading_takes_the_short_way_round() -> None:
    ref = ReferenceModel(omega_n=np.full(3, 0.05), zeta=np.ones(3))
    ref.reset([0.0, 0.0, math.radians(170)], [0.0, 0.0, math.radians(-170)])
    for _ in range(3000):
        ref.step(0.1)
    assert math.isclose(ref.output()[0][2], math.radians(-170), abs_tol=1e-3)
    assert ref.eta_d[2] > math.radians(170)  # unwrapped state went up through 180 deg, 20 deg of turn


def test_limited_reference_respects_limits() -> None:
    lim = ReferenceLimits(speed=0.02, accel=0.001, yaw_rate=0.01, yaw_accel=0.0005)
    ref = ReferenceModel(omega_n=np.array([0.01, 0.015, 0.01]), zeta=np.ones(3), limits=lim)
    ref.reset([0.0, 0.0, 0.5], [10.0, 10.0, 0.0])
    for _ in range(15000):
        _, v, a = ref.output()
        assert math.hypot(v[0], v[1]) <= lim.speed + 1e-12 and abs(v[2]) <= lim.yaw_rate + 1e-12
        assert math.hypot(a[0], a[1]) <= lim.accel + 1e-12 and abs(a[2]) <= lim.yaw_accel + 1e-12
        ref.step(0.1)
    assert np.allclose(ref.eta_d, [10.0, 10.0, 0.0], atol=0.02)


@pytest.mark.slow
def test_thrust_aware_limits_fit_inside_the_attainable_set() -> None:
    sc = bundled.load('paper-feasible')
    lim = control_build.reference_limits(sc)
    t, D = core_build.tugs(sc), np.array(sc['ship.D'])
    share = sc['guidance.speed_share']
    for th in np.linspace(0, 2 * math.pi, 97):
        d = np.array([math.cos(th), math.sin(th)])
        # the damping wrench at the speed limit uses at most `share` of that direction's capacity
        assert lim.speed * 1.0 <= share * max_along(t, D[:, 0:2] @ d) + 1e-12
    assert lim.speed < 0.03 and lim.accel < 0.002


def test_V_decreases_as_eq_26_with_exact_model() -> None:
    sc = bundled.load('paper')
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    G, K, delta = np.ones(3), np.full(3, 1e-3), np.full(3, 0.01)
    smc = SlidingModeController(M, D, Lambda=[0.1, 1.0, 1.0], G=G, K=K, delta=delta)
    plant = Plant(M=M, D=D, T_b=np.full(3, math.inf), Psi=np.zeros(3), omega_0=np.ones(3),
                  zeta_w=np.full(3, 0.1), sigma_w=np.zeros(3), substeps=4)
    plant.reset([1.0, -1.0, math.radians(40)], [0.02, 0.0, 0.0], np.zeros(3))
    ref = ReferenceModel(omega_n=np.array([0.01, 0.015, 0.01]), zeta=np.ones(3))
    ref.reset([0.0, 0.0, math.radians(30)], [10.0, 10.0, 0.0])
    h = 0.005
    prev = None
    V0 = None
    for k in range(1000):  # 5 s, no tug limits: tau_c is applied as computed
        eta_d, eta_d_dot, eta_d_ddot = ref.output()
        out = smc.control(plant.eta, plant.nu, eta_d, eta_d_dot, eta_d_ddot)
        s = out.s
        V = 0.5 * s @ s
        V_dot = -s @ (G * s) - s @ (K * np.clip(s / delta, -1, 1))  # eq. (26)
        V0 = V if V0 is None else V0
        if prev is not None:
            V_prev, V_dot_prev = prev
            assert V_prev > V, k
            predicted = 0.5 * h * (V_dot + V_dot_prev)  # trapezoid of eq. (26)
            assert abs((V - V_prev) - predicted) <= 0.02 * abs(predicted) + 1e-15, k
        prev = (V, V_dot)
        plant.step(out.tau_c, h)
        ref.step(h)
    # V_dot <= -2 min(G) V: at least exponential decay at rate 2 over the 5 s.
    assert V0 * math.exp(-2.0 * 1000 * h) * 1.05 >= V


def test_bias_feedforward_needs_and_uses_b_hat() -> None:
    sc = bundled.load('paper')
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    args = ([0.0, 0.0, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.3], np.zeros(3), np.zeros(3))
    plain = SlidingModeController(M, D, [0.1, 1, 1], [1, 1, 1], [1e-3] * 3, [0.01] * 3)
    ff = SlidingModeController(M, D, [0.1, 1, 1], [1, 1, 1], [1e-3] * 3, [0.01] * 3, bias_feedforward=True)
    with pytest.raises(ValueError, match='b_hat'):
        ff.control(*(np.array(a, dtype=float) for a in args))
    b = np.array([0.1, -0.05, 0.01])
    t0 = plain.control(*(np.array(a, dtype=float) for a in args)).tau_c
    t1 = ff.control(*(np.array(a, dtype=float) for a in args), b_hat=b).tau_c
    from tugdp_core.maths import R
    assert np.allclose(t1 - t0, -R(0.3).T @ b)  # cancels the load R^T b the bias puts on the ship
