"""An extended Kalman filter for DP with a wave model (beyond the paper): the Kalman filter
most DP systems run, beside the passive observer, on the same states, measurements and
inputs (Fossen 2021, ch. 13; Fossen & Perez 2009 for the DP wave filter):

    xi_dot  = Omega xi + E_w w_w              (second-order wave model per DOF, eq. 9)
    eta_dot = R(psi) nu                       (NED)
    b_dot   = -T^-1 b + E_b w_b               (bias, eq. 8, NED)
    M nu_dot = -D nu + R^T(psi) b + tau       (body FRD; tau = B f, the delivered wrench)
    y = eta + Gamma xi + v,  Gamma = [0 I]    (GNSS north, east; gyro heading)

with x = [xi (6), eta (3), b (3), nu (3)], w_w and w_b white of intensities sigma^2 and Psi^2
(the plant's stated wave and bias intensities) and v of covariance diag(sigma_gnss^2,
sigma_gnss^2, sigma_gyro^2) (the sensors' stated noise).

Linearised about the estimate (an EKF): R(psi) is the only nonlinearity, and the estimated
heading is the filter's best heading at every step, also between gyro samples and in an
outage; a linear time-varying KF on the measured heading would need a heading sample every
step and would rotate by the wave-induced yaw and the gyro's noise. Over each control period
h the mean is integrated by RK4 (`substeps`, tau held, as the passive observer does) and the
covariance by the exact discretisation of the Jacobian at the period's start (Van Loan 1978:
Phi = e^(A h), Q_d = int_0^h e^(A s) G Q_c G' e^(A' s) ds). The measurement of t_k then
updates the fresh components (the sensors' validity flags) in Joseph form.

The GNSS outlier gate is on the normalised position innovation: a fix whose squared
Mahalanobis distance exceeds the chi-square quantile of 2 degrees of freedom at
`gate_confidence` is rejected (unless `gate_reacquire` in a row were), as the passive
observer's gate in metres does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Mat, R, Vec, all_finite, as_matrix, as_vector, positive_definite, rk4, ssa, van_loan
from tugdp_core.vessel import bias_dynamics, wave_matrix
from tugdp_observer.passive_observer import Estimate

N_STATE = 15  # [xi (6), eta (3), b (3), nu (3)], as the passive observer's
H = np.hstack([np.zeros((3, 3)), np.eye(3), np.eye(3), np.zeros((3, 6))])  # y = eta + eta_w
RANDOM_WALK_START_S = 1000.0  # a random-walk bias (T = inf) starts at its spread after this long (s)


def dR(psi: float) -> Mat:
    """dR/dpsi of eq. (2)'s rotation (1/rad)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]])


@dataclass(frozen=True)
class KalmanNoise:
    """The filter's noise model, each from what the scenario states (q_scale, r_scale: 1
    uses them as stated)."""

    sigma_w: Vec  # wave white-noise gain per DOF (m/s, m/s, rad/s): waves.sigma
    Psi: Vec  # bias white-noise intensity (N/sqrt(s), N/sqrt(s), N m/sqrt(s)): bias.Psi
    sigma_gnss: float  # GNSS noise std per axis (m): sensors.gnss_sigma_m
    sigma_gyro: float  # gyro heading noise std (rad): sensors.gyro_sigma_deg
    q_scale: float = 1.0  # scales Q_c
    r_scale: float = 1.0  # scales R

    def __post_init__(self) -> None:
        for name in ('sigma_w', 'Psi'):
            v = as_vector(getattr(self, name), 3, f'kalman {name}')
            if np.any(v < 0.0):
                raise ValueError(f'kalman {name}: every entry must be >= 0, got {v.tolist()}')
            object.__setattr__(self, name, v)
        for name in ('sigma_gnss', 'sigma_gyro', 'q_scale', 'r_scale'):
            x = float(getattr(self, name))
            if not (math.isfinite(x) and x > 0.0):
                raise ValueError(f'kalman {name}: must be finite and > 0, got {x}')

    @property
    def R(self) -> Mat:
        """Measurement noise covariance (m^2, m^2, rad^2)."""
        return self.r_scale * np.diag([self.sigma_gnss ** 2, self.sigma_gnss ** 2, self.sigma_gyro ** 2])

    def GQGt(self) -> Mat:
        """G Q_c G' of the continuous model: wave noise into eta_w's rates, bias noise into b."""
        q = np.zeros(N_STATE)
        q[3:6] = self.sigma_w ** 2
        q[9:12] = self.Psi ** 2
        return np.diag(self.q_scale * q)


@dataclass
class KalmanObserver:
    """The EKF above with fixed M, D, wave model (omega_0, zeta), bias time constants T and
    noise; `state` is [xi_hat, eta_hat, b_hat, nu_hat], `P` its covariance. The interface is
    the passive observer's (reset, step, estimate and the gate's counters)."""

    M: Mat
    D: Mat
    omega_0: Vec  # the wave peak frequency the filter assumes per DOF (rad/s)
    zeta: Vec  # its wave-model damping (-)
    T: Vec  # bias time constants (s); inf: random walk
    noise: KalmanNoise
    substeps: int = 4
    gate_confidence: float = 0.9999  # the position fix gate's chi-square confidence (-)
    gate_reacquire: int = 5
    state: Vec = field(default_factory=lambda: np.zeros(N_STATE))

    def __post_init__(self) -> None:
        self.M = positive_definite(as_matrix(self.M, (3, 3), 'observer.M'), 'observer.M')
        self.D = positive_definite(as_matrix(self.D, (3, 3), 'observer.D'), 'observer.D')
        self.omega_0 = as_vector(self.omega_0, 3, 'observer.omega_0')
        self.zeta = as_vector(self.zeta, 3, 'observer.zeta')
        self.T = as_vector(self.T, 3, 'observer.T_s')
        if np.any(self.omega_0 <= 0.0) or np.any(self.zeta <= 0.0) or np.any(self.T <= 0.0):
            raise ValueError('observer.omega_0, zeta, T_s: every entry must be > 0')
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f'observer.substeps: must be an integer >= 1, got {self.substeps}')
        if not 0.0 < self.gate_confidence < 1.0 or int(self.gate_reacquire) != self.gate_reacquire \
                or self.gate_reacquire < 1:
            raise ValueError(f'observer gate: 0 < gate_confidence < 1 and gate_reacquire >= 1 needed, got '
                             f'{self.gate_confidence}, {self.gate_reacquire}')
        # the chi-square quantile of 2 degrees of freedom in closed form: -2 ln(1 - p)
        self.gate_nis = -2.0 * math.log1p(-self.gate_confidence)  # a fix's squared Mahalanobis distance
        self._Minv: Mat = np.linalg.inv(self.M).astype(np.float64, copy=False)
        self._Omega = wave_matrix(self.omega_0, self.zeta)
        self._Tinv = np.diag(1.0 / self.T)
        self._GQGt = self.noise.GQGt()
        self._R = self.noise.R
        self.state = as_vector(self.state, N_STATE, 'observer.state').copy()
        self.P = self.initial_covariance()
        self._reset_counters()

    def _reset_counters(self) -> None:
        self.innovation = np.zeros(3)  # y - y_hat (prior) where a fresh sample was used
        self.nis = math.nan  # normalised innovation squared of the last update (nan: none)
        self.nis_dof = 0  # its degrees of freedom (the components used)
        self.position_rejected = False
        self.rejected = 0
        self._in_a_row = 0
        self.since_fix_s = 0.0

    def initial_covariance(self) -> Mat:
        """At the first measurement y_0 = eta + eta_w + v, taken as eta_hat with the wave,
        bias and velocity estimates zero: the wave state and bias at their stationary spread
        in the filter's own model, the pose's error -(eta_w + v) (so correlated with the wave
        state's), the velocity at the spread the bias drives through the damping (|b| / D)."""
        w = self.omega_0
        sw2 = self.noise.sigma_w ** 2 / (4.0 * self.zeta * w)  # var eta_w: sigma^2 / (4 zeta omega)
        T = np.where(np.isfinite(self.T), self.T, RANDOM_WALK_START_S)
        var_b = self.noise.Psi ** 2 * T / 2.0
        var_nu = var_b / np.diag(self.D) ** 2
        P = np.diag(np.concatenate([sw2 / w ** 2, sw2, sw2 + np.diag(self.noise.R), var_b, var_nu]))
        P[3:6, 6:9] = P[6:9, 3:6] = -np.diag(sw2)  # e_eta = -(eta_w + v), e_eta_w = eta_w
        return P

    def reset(self, eta_hat: Vec) -> None:
        """Start at a pose (m, m, rad) with zero wave, bias and velocity estimates."""
        self.state = np.zeros(N_STATE)
        self.state[6:9] = as_vector(eta_hat, 3, 'observer initial eta_hat')
        self.P = self.initial_covariance()
        self._reset_counters()

    def f(self, x: Vec, tau: Vec) -> Vec:
        """The model's x_dot without noise, tau (body FRD) held."""
        Rp = R(float(x[8]))
        dx = np.empty(N_STATE)
        dx[0:6] = self._Omega @ x[0:6]
        dx[6:9] = Rp @ x[12:15]
        dx[9:12] = bias_dynamics(x[9:12], self.T)
        dx[12:15] = self._Minv @ (-self.D @ x[12:15] + Rp.T @ x[9:12] + tau)
        return dx

    def jacobian(self, x: Vec) -> Mat:
        """A = df/dx at x: the model's matrix, with R(psi)'s derivative on the heading column."""
        psi, b, nu = float(x[8]), x[9:12], x[12:15]
        Rp, dRp = R(psi), dR(psi)
        A = np.zeros((N_STATE, N_STATE))
        A[0:6, 0:6] = self._Omega
        A[6:9, 12:15] = Rp
        A[6:9, 8] = dRp @ nu
        A[9:12, 9:12] = -self._Tinv
        A[12:15, 12:15] = -self._Minv @ self.D
        A[12:15, 9:12] = self._Minv @ Rp.T
        A[12:15, 8] = self._Minv @ (dRp.T @ b)
        return A

    def discretised(self, h: float) -> tuple[Mat, Mat]:
        """Phi and Q_d of the Jacobian at the estimate over h (s): the covariance's map."""
        return van_loan(self.jacobian(self.state), self._GQGt, h)

    def predict(self, tau: Vec, h: float) -> None:
        """From t_k-1 to t_k = t_k-1 + h (s) with tau held."""
        Phi, Qd = self.discretised(h)
        x, dt = self.state, h / self.substeps
        for _ in range(self.substeps):
            x = rk4(lambda z: self.f(z, tau), x, dt)
        self.state = x
        P = Phi @ self.P @ Phi.T + Qd
        self.P = 0.5 * (P + P.T)

    def update(self, y: Vec, mask: Vec) -> None:
        """The fresh components of y (mask 1) at t_k; the position gated on its NIS."""
        x, P = self.state, self.P
        nu = y - H @ x
        nu[2] = ssa(nu[2])
        used = [i for i in range(3) if mask[i]]
        self.position_rejected = False
        if mask[0]:
            S = H[0:2] @ P @ H[0:2].T + self._R[0:2, 0:2]
            d2 = float(nu[0:2] @ np.linalg.solve(S, nu[0:2]))
            if d2 > self.gate_nis and self._in_a_row < self.gate_reacquire:
                used = [i for i in used if i >= 2]
                self.position_rejected = True
                self.rejected += 1
                self._in_a_row += 1
            else:
                self._in_a_row = 0
        self.innovation = np.where([i in used for i in range(3)], nu, 0.0)
        self.nis, self.nis_dof = math.nan, len(used)
        if not used:
            return
        Hj, vj, Rj = H[used], nu[used], self._R[np.ix_(used, used)]
        S = Hj @ P @ Hj.T + Rj
        K = np.linalg.solve(S, Hj @ P).T  # P H' S^-1 (S, P symmetric)
        self.nis = float(vj @ np.linalg.solve(S, vj))
        self.state = x + K @ vj
        IKH = np.eye(N_STATE) - K @ Hj
        P = IKH @ P @ IKH.T + K @ Rj @ K.T
        self.P = 0.5 * (P + P.T)

    def step(self, y: Vec, position_valid: bool, heading_valid: bool, tau: Vec, h: float) -> Vec:
        """Advance by h (s) with the delivered wrench tau (body) held, then take the
        measurement of the step's end where it is fresh. Returns the new state (a copy)."""
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'observer step: h must be a finite positive time (s), got {h}')
        tau = as_vector(tau, 3, 'observer tau (delivered wrench)')
        mask = np.array([position_valid, position_valid, heading_valid], dtype=float)
        y = np.where(mask > 0.0, np.asarray(y, dtype=float), 0.0)
        if not all_finite(y):
            raise ValueError(f'observer step: measurement y must be finite where valid, got {y.tolist()}')
        self.predict(tau, h)
        self.update(y, mask)
        fix = position_valid and not self.position_rejected
        self.since_fix_s = 0.0 if fix else self.since_fix_s + h
        return self.state.copy()

    def estimate(self) -> Estimate:
        """What the observer publishes: heading of eta_hat wrapped by ssa."""
        x = self.state
        eta = x[6:9].copy()
        eta[2] = ssa(eta[2])
        return Estimate(eta_hat=eta, nu_hat=x[12:15].copy(), b_hat=x[9:12].copy(), xi_hat=x[0:6].copy())

    def covariance(self) -> Vec:
        """The diagonal of P over [xi, eta, b, nu] (their units squared)."""
        return np.diag(self.P).copy()
