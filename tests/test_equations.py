"""One readable function per equation, and every fast float path equal to it."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tugdp_control.guidance import ReferenceLimits, ReferenceModel, reference_accel
from tugdp_control.smc import SlidingModeController, smc_law
from tugdp_core import graph, scenario, vessel
from tugdp_core.maths import R, rk4
from tugdp_core.spec import SPEC
from tugdp_core.tugs import configuration_matrix
from tugdp_observer.passive_observer import ObserverGains
from tugdp_sim import bundled
from tugdp_sim.plant import Plant, ship_rk4

M = np.array([[25.70, 0.0, 0.0], [0.0, 41.70, 0.65], [0.0, 0.65, 5.26]])
D = np.array([[17.40, 0.0, 0.0], [0.0, 6.70, 0.50], [0.0, 0.50, 1.78]])


def test_ship_dynamics_is_eq_1_to_3() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        eta, nu, tau, b = (rng.normal(size=3) for _ in range(4))
        eta_dot, nu_dot = vessel.ship_dynamics(eta, nu, tau, b, M, D)
        assert np.allclose(eta_dot, R(eta[2]) @ nu, rtol=0, atol=1e-15)
        assert np.allclose(M @ nu_dot + D @ nu, tau + R(eta[2]).T @ b, rtol=0, atol=1e-13)


def test_plant_float_rk4_equals_rk4_of_ship_dynamics() -> None:
    p = Plant(M=M, D=D, T_b=np.full(3, math.inf), Psi=np.zeros(3), omega_0=np.ones(3), zeta_w=np.full(3, 0.1),
              sigma_w=np.zeros(3))
    rng = np.random.default_rng(1)
    for _ in range(200):
        s, b0, b1, tau = rng.normal(size=6), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        s[2] = rng.uniform(-7.0, 7.0)
        fast = np.array(p._ship_rk4(s.tolist(), b0.tolist(), b1.tolist(), tau.tolist(), 0.1))
        assert np.allclose(fast, ship_rk4(s, b0, b1, tau, M, D, 0.1), rtol=1e-13, atol=1e-14)


def test_bias_model_is_eq_8_and_wave_matrix_eq_9() -> None:
    assert np.allclose(vessel.bias_dynamics(np.array([1.0, -2.0, 3.0]), np.array([10.0, 20.0, math.inf])),
                       [-0.1, 0.1, 0.0])
    w0, z = np.array([0.9, 0.8, 1.1]), np.array([0.1, 0.2, 0.05])
    Omega = vessel.wave_matrix(w0, z)
    for i in range(3):  # x1' = x2, x2' = -w0^2 x1 - 2 z w0 x2 per DOF
        assert np.array_equal(vessel.wave_dof(Omega, i), [[0.0, 1.0], [-w0[i] ** 2, -2.0 * z[i] * w0[i]]])
    gains = ObserverGains(omega_0=w0, zeta=z, zeta_n=np.ones(3), omega_c=1.2 * w0, T=np.full(3, 1000.0),
                          K3=np.full(3, 0.01), K4=np.full(3, 0.1))
    assert np.array_equal(gains.Omega, Omega)  # plant and observer share one builder


def test_configuration_matrix_is_eq_6() -> None:
    lx, ly, a = np.array([1.0, -0.8]), np.array([-0.2, 0.3]), np.radians([60.0, -120.0])
    B = configuration_matrix(lx, ly, a)
    for i in range(2):  # a force f along (cos a, sin a) at (lx, ly): moment lx f_y - ly f_x
        f = np.array([math.cos(a[i]), math.sin(a[i])])
        assert np.allclose(B[:, i], [f[0], f[1], lx[i] * f[1] - ly[i] * f[0]], rtol=0, atol=1e-15)


@pytest.mark.parametrize('feedforward', [False, True])
def test_smc_float_path_equals_matrix_form(feedforward: bool) -> None:
    Lambda, G, K, delta = np.array([0.1, 1.0, 1.0]), np.ones(3), np.full(3, 1e-3), np.full(3, 0.01)
    smc = SlidingModeController(M, D, Lambda, G, K, delta, bias_feedforward=feedforward)
    rng = np.random.default_rng(2)
    for _ in range(300):
        eta, nu, eta_d, eta_d_dot, eta_d_ddot, b_hat = (rng.normal(size=3) for _ in range(6))
        eta[2], eta_d[2] = rng.uniform(-math.pi, math.pi, 2)
        fast = smc.control(eta, nu, eta_d, eta_d_dot, eta_d_ddot, b_hat)
        ref = smc_law(eta, nu, eta_d, eta_d_dot, eta_d_ddot, M, D, np.diag(Lambda), np.diag(G), np.diag(K), delta,
                      b_hat if feedforward else None)
        for a, b in ((fast.tau_c, ref.tau_c), (fast.s, ref.s), (fast.eta_tilde, ref.eta_tilde)):
            assert np.allclose(a, b, rtol=1e-12, atol=1e-14)


@pytest.mark.slow
def test_reference_float_path_equals_rk4_of_eq_29() -> None:
    limits = ReferenceLimits(speed=0.02, accel=0.001, yaw_rate=0.005, yaw_accel=2e-4)
    for lim in (ReferenceLimits(), limits):
        wn, z = np.array([0.01, 0.015, 0.01]), np.ones(3)
        model = ReferenceModel(omega_n=wn, zeta=z, limits=lim, substeps=2)
        model.reset(np.array([0.0, 0.0, math.radians(30)]), np.array([10.0, 10.0, 0.0]))
        x = np.concatenate([model.eta_d, model.eta_d_dot])
        r = model.target.copy()

        def f(s: np.ndarray, r: np.ndarray = r, wn: np.ndarray = wn, z: np.ndarray = z,
              lim: ReferenceLimits = lim) -> np.ndarray:
            return np.concatenate([s[3:6], reference_accel(s[0:3], s[3:6], r, wn, z, lim)])
        for _ in range(3000):
            assert np.allclose(model.accel(model.eta_d, model.eta_d_dot), f(x)[3:6], rtol=1e-12, atol=1e-16)
            model.step(0.1)
            for _ in range(2):
                x = rk4(f, x, 0.05)
            assert np.allclose(np.concatenate([model.eta_d, model.eta_d_dot]), x, rtol=1e-11, atol=1e-13)


class Tracking(dict[str, Any]):
    """Scenario values restricted to some keys, recording every key read (KeyError for any other)."""

    def __init__(self, sc: scenario.Scenario, keys: tuple[str, ...]) -> None:
        super().__init__({k: sc[k] for k in keys})
        self.read: set[str] = set()

    def __getitem__(self, key: str) -> Any:
        self.read.add(key)
        return super().__getitem__(key)


@pytest.mark.parametrize('name', list(graph.NODES))
@pytest.mark.parametrize('scenario_name', ['paper', 'paper-feasible', 'tug-loss'])
def test_a_node_builds_from_the_keys_it_declares_and_reads_them_all(name: str, scenario_name: str) -> None:
    """A node's parameters are what its stage and configs declare (tugdp_core.stage): built
    from those values alone, they read every one (no parameter is dead) and need no other
    (a key read but not declared is a KeyError here, a missing parameter on a node)."""
    from tugdp_ros.params import BASE_KEYS
    from tugdp_sim.launching import node_class
    cls = node_class(name)
    keys = cls.scenario_keys()
    assert cls.CONFIGS and set(keys) <= set(SPEC)
    v = Tracking(bundled.load(scenario_name), keys)
    for c in cls.CONFIGS:
        c.from_values(v, **({'tug': 1} if c.NAME == graph.TUG else {})) if hasattr(c, 'NAME') else c.from_values(v)
    base = set(BASE_KEYS) | ({'run.duration_s'} if name in graph.WORKERS else set())
    assert set(keys) - base <= v.read, set(keys) - base - v.read


def test_a_missing_key_is_named_with_the_stage() -> None:
    from tugdp_core.stage import ConfigError
    from tugdp_observer.stages import ObserverStage
    sc = bundled.load('paper')
    values = {k: sc[k] for k in ObserverStage.scenario_keys() if k != 'observer.K4'}
    with pytest.raises(ConfigError, match=r"ObserverStage: scenario key 'observer.K4' is missing"):
        ObserverStage.from_values(values)
