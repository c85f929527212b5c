"""The Kalman filter tested as the field tests one: on a plant whose model matches the
filter's (the paper's scenario: the observer's wave model, bias time constants, M and D are
the plant's), the normalised estimation error squared (NEES, against the truth) and the
normalised innovation squared (NIS), averaged over Monte Carlo runs, lie inside their
two-sided chi-square 95 % bounds on at least 95 % of the steps; and at a fixed heading, with
the sensors' rates as they are (GNSS every second step, the gyro every step), its covariance
converges to the solution of the discrete Riccati equation of that periodic system lifted
over the sensors' common period (scipy's, an independent computation)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are
from scipy.stats import chi2

from tugdp_core.maths import ssa
from tugdp_core.vessel import output
from tugdp_observer.build import ObserverConfig, observer_of
from tugdp_observer.kalman import N_STATE, H, KalmanObserver
from tugdp_sim import bundled
from tugdp_sim.build import PlantConfig, SensorsConfig, plant_of, sensors_of

RUNS, STEPS, H_S = 40, 600, 0.1  # Monte Carlo runs, steps of 0.1 s each (60 s)


def matched() -> dict:
    sc = bundled.load('paper').with_values(observer__kind='kalman')
    for a, b in (('observer.omega_0', 'waves.omega_0'), ('observer.zeta', 'waves.zeta'), ('observer.T_s', 'bias.T_s')):
        assert list(sc[a]) == list(sc[b]), (a, b)  # the filter's model is the plant's
    return sc


def truth(p: object) -> np.ndarray:
    """The plant's state in the filter's order [xi, eta, b, nu]."""
    return np.concatenate([p.xi, p.eta, p.b, p.nu])  # type: ignore[attr-defined]


def one_run(sc: dict, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """NEES and NIS (nan where no update) per step, and each step's NIS degrees of freedom.
    The truth starts drawn from the filter's prior: the bias and wave state at their
    stationary spread, the velocity at the filter's initial spread (tau = 0: the ship drifts
    under the bias)."""
    plant = plant_of(PlantConfig.from_values(sc), seed)
    sensors = sensors_of(SensorsConfig.from_values(sc), seed)
    kf = observer_of(ObserverConfig.from_values(sc))
    assert isinstance(kf, KalmanObserver)
    P0 = kf.initial_covariance()
    draw = np.random.default_rng([seed, 7])  # the truth's prior draw: a stream of the test's own
    plant.state[6:9] = draw.normal(size=3) * np.sqrt(np.diag(P0)[9:12])  # b
    plant.state[9:15] = draw.normal(size=6) * np.sqrt(np.diag(P0)[0:6])  # xi (stationary: uncorrelated)
    plant.state[3:6] = draw.normal(size=3) * np.sqrt(np.diag(P0)[12:15])  # nu
    m = sensors.sample(0, output(plant.eta, plant.eta_w))
    kf.reset(m.y)
    nees, nis, dof = np.full(STEPS, np.nan), np.full(STEPS, np.nan), np.zeros(STEPS, dtype=int)
    for k in range(1, STEPS + 1):
        plant.step(np.zeros(3), H_S)
        m = sensors.sample(k, output(plant.eta, plant.eta_w))
        kf.step(m.y, m.position_valid, m.heading_valid, np.zeros(3), H_S)
        e = truth(plant) - kf.state
        e[8] = ssa(e[8])
        nees[k - 1] = e @ np.linalg.solve(kf.P, e)
        nis[k - 1], dof[k - 1] = kf.nis, kf.nis_dof
    return nees, nis, dof


@pytest.mark.slow
def test_nees_and_nis_lie_inside_their_chi_square_bounds_on_a_matched_plant() -> None:
    sc = matched()
    runs = [one_run(sc, 5000 + r) for r in range(RUNS)]
    nees = np.mean([r[0] for r in runs], axis=0)
    nis = np.mean([r[1] for r in runs], axis=0)
    dof = runs[0][2]
    assert all(np.array_equal(r[2], dof) for r in runs)  # the sensors' rates: the same steps update
    lo, hi = chi2.ppf([0.025, 0.975], RUNS * N_STATE) / RUNS
    inside = (nees >= lo) & (nees <= hi)
    assert inside.mean() >= 0.95, (inside.mean(), nees.min(), nees.max(), lo, hi)
    lo_k, hi_k = chi2.ppf(0.025, RUNS * dof) / RUNS, chi2.ppf(0.975, RUNS * dof) / RUNS
    inside = (nis >= lo_k) & (nis <= hi_k)
    assert dof.min() >= 1 and inside.mean() >= 0.95, (inside.mean(), nis.min(), nis.max())
    # both rates: every second step has the fix and the heading (3), the others the heading (1)
    assert set(dof.tolist()) == {1, 3}


@pytest.mark.slow
def test_the_covariance_at_a_fixed_heading_is_the_lifted_periodic_riccati_solution() -> None:
    """GNSS at 5 Hz, gyro at 10 Hz, control at 10 Hz: the period is two steps. The prior
    covariance at the start of each period, with the measurement matrix C = [H; H_psi Phi]
    of both steps and the correlated noise of the lifted system, is the DARE's solution
    (relative tolerance 1e-6 on every entry above 1e-12 of the largest)."""
    sc = matched()
    kf = observer_of(ObserverConfig.from_values(sc))
    assert isinstance(kf, KalmanObserver)
    psi = 0.4  # rad: the heading held (zero velocity and bias estimates: the Jacobian is constant)
    kf.reset(np.array([0.0, 0.0, psi]))
    Phi, Q, _ = kf.discretised(H_S)
    R3 = kf.noise.R
    H1, R1 = H[2:3], R3[2:3, 2:3]
    F = Phi @ Phi
    C = np.vstack([H, H1 @ Phi])
    QL = Phi @ Q @ Phi.T + Q
    RL = np.zeros((4, 4))
    RL[0:3, 0:3], RL[3:, 3:] = R3, H1 @ Q @ H1.T + R1
    S = np.zeros((N_STATE, 4))
    S[:, 3:] = Phi @ Q @ H1.T
    want = solve_discrete_are(F.T, C.T, QL, RL, s=S)
    y = H @ kf.state  # innovations zero: the estimate, and so the Jacobian, stay where they are
    for k in range(4000):
        if k % 2 == 0:
            prior = kf.P.copy()
        kf.update(y.copy(), np.array([1.0, 1.0, 1.0]) if k % 2 == 0 else np.array([0.0, 0.0, 1.0]))
        kf.predict(np.zeros(3), H_S)
    assert np.allclose(kf.state, np.r_[np.zeros(8), psi, np.zeros(6)], atol=1e-12)
    scale = np.abs(want).max()
    big = np.abs(want) > 1e-12 * scale
    np.testing.assert_allclose(prior[big], want[big], rtol=1e-6)
    assert np.abs(prior - want).max() <= 1e-9 * scale
