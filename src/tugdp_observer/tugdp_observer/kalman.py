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
step and would rotate by the wave-induced yaw and the gyro's noise.

Prediction over each control period h, tau held, exact for the model linearised at the
period's start (x_dot = f(x_k) + A (x - x_k), A the Jacobian):
 - the wave states are decoupled from the rest and linear: Phi_w = e^(Omega h) in closed form
   per DOF, Q_w = P_inf - Phi_w P_inf Phi_w' (the wave model's stationary covariance P_inf:
   var(eta_w) = sigma^2 / (4 zeta omega), var(xi_1) = var(eta_w) / omega^2), the mean Phi_w xi;
 - the LF states [eta, b, nu] take one exponential of the (2n+1)-square matrix
   [[-A, W, 0], [0, A', 0], [0, f(x_k)', 0]] h (Van Loan 1978, with a row for the mean): its
   blocks give Phi = e^(A h), Q_d = int_0^h e^(A s) W e^(A' s) ds and the mean's increment
   int_0^h e^(A s) ds f(x_k) (the exponential integrator: exact for the linear parts; its
   only error is R(psi)'s turn over the period, |r| h, of the order 1e-4 rad);
 - P+ = Phi P Phi' + Q_d with Phi = diag(Phi_w, Phi_LF).
`run.observer_substeps` is the passive observer's; this filter needs none. The measurement
of t_k then updates the fresh components (the sensors' validity flags): P+ = P - K S K'.

The GNSS outlier gate is on the normalised position innovation: a fix whose squared
Mahalanobis distance exceeds the chi-square quantile of 2 degrees of freedom at
`gate_confidence` is rejected (unless `gate_reacquire` in a row were), as the passive
observer's gate in metres does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm

from tugdp_core.maths import Mat, R, Vec, all_finite, as_matrix, as_vector, positive_definite, ssa
from tugdp_core.vessel import bias_dynamics, wave_matrix
from tugdp_observer.passive_observer import Estimate
from tugdp_observer.wave_frequency import WaveFrequencyEstimator

N_STATE = 15  # [xi (6), eta (3), b (3), nu (3)], as the passive observer's
H = np.hstack([np.zeros((3, 3)), np.eye(3), np.eye(3), np.zeros((3, 6))])  # y = eta + eta_w
RANDOM_WALK_START_S = 1000.0  # a random-walk bias (T = inf) starts at its spread after this long (s)


LF = slice(6, 15)  # [eta, b, nu]: the states the heading couples
N_LF = 9


def oscillator_maps(omega: float, zeta: float, sigma: float, h: float) -> tuple[Mat, Mat]:
    """Phi = e^(A h) and Q_d over h (s) of x1' = x2, x2' = -omega^2 x1 - 2 zeta omega x2 + sigma n
    (n unit white noise), in closed form: e^(A h) = e^(mu h) (c I + s (A - mu I)), mu = -zeta
    omega, c and s the cosine and sine (or hyperbolic) of the eigenvalues' spread; Q_d = P_inf -
    Phi P_inf Phi', P_inf = diag(v / omega^2, v), v = sigma^2 / (4 zeta omega)."""
    mu, d = -zeta * omega, omega * omega * (zeta * zeta - 1.0)  # eigenvalues mu +- sqrt(d)
    if d < 0.0:
        wd = math.sqrt(-d)
        c, s = math.cos(wd * h), math.sin(wd * h) / wd
    elif d > 0.0:
        wd = math.sqrt(d)
        c, s = math.cosh(wd * h), math.sinh(wd * h) / wd
    else:
        c, s = 1.0, h
    g = math.exp(mu * h)
    w2 = omega * omega
    p11, p12 = g * (c - s * mu), g * s  # A - mu I = [[-mu, 1], [-w2, -2 zeta omega - mu]]
    p21, p22 = -g * s * w2, g * (c + s * (-2.0 * zeta * omega - mu))
    v = sigma * sigma / (4.0 * zeta * omega)
    v1 = v / w2
    q11 = v1 - (p11 * p11 * v1 + p12 * p12 * v)
    q12 = -(p11 * p21 * v1 + p12 * p22 * v)
    q22 = v - (p21 * p21 * v1 + p22 * p22 * v)
    return np.array([[p11, p12], [p21, p22]]), np.array([[q11, q12], [q12, q22]])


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
    q_bias_scale: float = 1.0  # scales Q_c's bias block on top of q_scale

    def __post_init__(self) -> None:
        for name in ('sigma_w', 'Psi'):
            v = as_vector(getattr(self, name), 3, f'kalman {name}')
            if np.any(v < 0.0):
                raise ValueError(f'kalman {name}: every entry must be >= 0, got {v.tolist()}')
            object.__setattr__(self, name, v)
        for name in ('sigma_gnss', 'sigma_gyro', 'q_scale', 'r_scale', 'q_bias_scale'):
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
        q[9:12] = self.q_bias_scale * self.Psi ** 2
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
    gate_confidence: float = 0.9999  # the position fix gate's chi-square confidence (-)
    gate_reacquire: int = 5
    adapt: WaveFrequencyEstimator | None = None  # the wave peak estimate the wave model follows
    state: Vec = field(default_factory=lambda: np.zeros(N_STATE))

    def __post_init__(self) -> None:
        self.M = positive_definite(as_matrix(self.M, (3, 3), 'observer.M'), 'observer.M')
        self.D = positive_definite(as_matrix(self.D, (3, 3), 'observer.D'), 'observer.D')
        self.omega_0 = as_vector(self.omega_0, 3, 'observer.omega_0')
        self.zeta = as_vector(self.zeta, 3, 'observer.zeta')
        self.T = as_vector(self.T, 3, 'observer.T_s')
        if np.any(self.omega_0 <= 0.0) or np.any(self.zeta <= 0.0) or np.any(self.T <= 0.0):
            raise ValueError('observer.omega_0, zeta, T_s: every entry must be > 0')
        if not 0.0 < self.gate_confidence < 1.0 or int(self.gate_reacquire) != self.gate_reacquire \
                or self.gate_reacquire < 1:
            raise ValueError(f'observer gate: 0 < gate_confidence < 1 and gate_reacquire >= 1 needed, got '
                             f'{self.gate_confidence}, {self.gate_reacquire}')
        # the chi-square quantile of 2 degrees of freedom in closed form: -2 ln(1 - p)
        self.gate_nis = -2.0 * math.log1p(-self.gate_confidence)  # a fix's squared Mahalanobis distance
        self._Minv: Mat = np.linalg.inv(self.M).astype(np.float64, copy=False)
        self._Tinv = np.diag(1.0 / self.T)
        self._GQGt = self.noise.GQGt()
        self._R = self.noise.R
        self._W_LF = self._GQGt[LF, LF].copy()
        self._MinvD = self._Minv @ self.D
        self._A_lf = np.zeros((N_LF, N_LF))
        self._A_lf[3:6, 3:6] = -self._Tinv
        self._A_lf[6:9, 6:9] = -self._MinvD
        self._C = np.zeros((2 * N_LF + 1, 2 * N_LF + 1))  # the Van Loan matrix, filled per step
        self._Phi = np.zeros((N_STATE, N_STATE))
        self._Qd = np.zeros((N_STATE, N_STATE))
        self._wave_h = math.nan
        self.omega_hat: Vec = np.full(3, math.nan)  # the wave peak frequency the model holds (rad/s)
        self._set_wave(self.omega_0)
        self.state = as_vector(self.state, N_STATE, 'observer.state').copy()
        self.P = self.initial_covariance()
        self._reset_counters()

    def _set_wave(self, omega: Vec) -> None:
        omega = np.array(omega, dtype=float)
        if np.array_equal(omega, self.omega_hat):
            return
        self.omega_hat = omega
        self._Omega = wave_matrix(self.omega_hat, self.zeta)
        self._wave_h = math.nan  # its maps are for another omega

    def _wave_maps(self, h: float) -> None:
        """Phi_w and Q_w of the wave states over h into _Phi and _Qd (cached per h and omega)."""
        if h == self._wave_h:
            return
        for i in range(3):
            Phi, Q = oscillator_maps(float(self.omega_hat[i]), float(self.zeta[i]), float(self.noise.sigma_w[i])
                                     * math.sqrt(self.noise.q_scale), h)
            j = i + 3
            self._Phi[i, i], self._Phi[i, j], self._Phi[j, i], self._Phi[j, j] = Phi.ravel().tolist()
            self._Qd[i, i], self._Qd[i, j], self._Qd[j, i], self._Qd[j, j] = Q.ravel().tolist()
        self._wave_h = h

    def _reset_counters(self) -> None:
        self.innovation = np.zeros(3)  # y - y_hat (prior) where a fresh sample was used
        self.nis = math.nan  # normalised innovation squared of the last update (nan: none)
        self.nis_dof = 0  # its degrees of freedom (the components used)
        self.used = np.zeros(3)
        self.position_rejected = False
        self.rejected = 0
        self._in_a_row = 0
        self.since_fix_s = 0.0

    def initial_covariance(self) -> Mat:
        """At the first measurement y_0 = eta + eta_w + v, taken as eta_hat with the wave,
        bias and velocity estimates zero: the wave state and bias at their stationary spread
        in the filter's own model, the pose's error -(eta_w + v) (so correlated with the wave
        state's), the velocity at the spread the bias drives through the damping (|b| / D)."""
        w = self.omega_hat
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
        self._reset_counters()
        if self.adapt is not None:
            self.adapt.reset()
            self._set_wave(self.adapt.omega)
        self.P = self.initial_covariance()

    def f(self, x: Vec, tau: Vec) -> Vec:
        """The model's x_dot without noise, tau (body FRD) held."""
        dx = np.empty(N_STATE)
        dx[0:6] = self._Omega @ x[0:6]
        dx[LF] = self._f_lf(x, tau)
        return dx

    def _f_lf(self, x: Vec, tau: Vec) -> Vec:
        """f's LF rows [eta, b, nu]."""
        Rp = R(float(x[8]))
        dx = np.empty(N_LF)
        dx[0:3] = Rp @ x[12:15]
        dx[3:6] = bias_dynamics(x[9:12], self.T)
        dx[6:9] = self._Minv @ (Rp.T @ x[9:12] + tau) - self._MinvD @ x[12:15]
        return dx

    def jacobian(self, x: Vec) -> Mat:
        """A = df/dx at x: the model's matrix, with R(psi)'s derivative on the heading column."""
        A = np.zeros((N_STATE, N_STATE))
        A[0:6, 0:6] = self._Omega
        A[LF, LF] = self._jacobian_lf(x)
        return A

    def _jacobian_lf(self, x: Vec) -> Mat:
        """The Jacobian's LF block, over [eta, b, nu] (the wave states are decoupled from them)."""
        psi = float(x[8])
        Rp, dRp = R(psi), dR(psi)
        A = self._A_lf.copy()  # the constant part: -T^-1, -M^-1 D
        A[0:3, 6:9] = Rp
        A[0:3, 2] = dRp @ x[12:15]
        A[6:9, 3:6] = self._Minv @ Rp.T
        A[6:9, 2] = self._Minv @ (dRp.T @ x[9:12])
        return A

    def discretised(self, h: float, tau: Vec | None = None) -> tuple[Mat, Mat, Vec]:
        """Phi and Q_d of the model linearised at the estimate over h (s), and the LF mean's
        increment int_0^h e^(A s) ds f(x) with tau (body FRD) held (zero without tau)."""
        x = self.state
        self._wave_maps(h)
        A = self._jacobian_lf(x)
        fx = self._f_lf(x, np.zeros(3) if tau is None else tau)
        n, C = N_LF, self._C
        C[:n, :n], C[:n, n:2 * n], C[n:2 * n, n:2 * n], C[2 * n, n:2 * n] = -A, self._W_LF, A.T, fx
        E = expm(C * h)
        Phi_LF = E[n:2 * n, n:2 * n].T
        Q = Phi_LF @ E[:n, n:2 * n]
        self._Phi[LF, LF], self._Qd[LF, LF] = Phi_LF, 0.5 * (Q + Q.T)
        return self._Phi.copy(), self._Qd.copy(), E[2 * n, n:2 * n].copy()

    def predict(self, tau: Vec, h: float) -> None:
        """From t_k-1 to t_k = t_k-1 + h (s) with tau held."""
        Phi, Qd, d = self.discretised(h, tau)
        x = self.state.copy()
        x[0:6] = Phi[0:6, 0:6] @ x[0:6]
        x[LF] += d
        self.state = x
        P = Phi @ self.P @ Phi.T + Qd
        self.P = 0.5 * (P + P.T)

    def update(self, y: Vec, mask: Vec) -> None:
        """The fresh components of y (mask 1) at t_k; the position gated on its NIS. With K =
        P H' S^-1 the optimal gain, P+ = P - K S K' (symmetrised)."""
        x, P = self.state, self.P
        nu = y - (x[3:6] + x[6:9])  # y - H x
        nu[2] = ssa(nu[2])
        HP = P[3:6] + P[6:9]  # H P (3 x 15)
        S3 = HP[:, 3:6] + HP[:, 6:9] + self._R  # H P H' + R
        used = [i for i in range(3) if mask[i]]
        self.position_rejected = False
        if mask[0]:
            d2 = float(nu[0:2] @ np.linalg.solve(S3[0:2, 0:2], nu[0:2]))
            if d2 > self.gate_nis and self._in_a_row < self.gate_reacquire:
                used = [i for i in used if i >= 2]
                self.position_rejected = True
                self.rejected += 1
                self._in_a_row += 1
            else:
                self._in_a_row = 0
        self.used = np.array([i in used for i in range(3)], dtype=float)  # the components taken
        self.innovation = self.used * nu
        self.nis, self.nis_dof = math.nan, len(used)
        if not used:
            return
        if used == [2]:  # a heading alone: scalar
            s = float(S3[2, 2])
            K = HP[2] / s
            self.nis = float(nu[2] * nu[2] / s)
            self.state = x + K * nu[2]
            P = P - np.outer(K, HP[2])
        else:
            HPj, vj = HP[used], nu[used]
            Sj = S3[used][:, used]
            Kt = np.linalg.solve(Sj, HPj)  # K' = S^-1 H P
            self.nis = float(vj @ np.linalg.solve(Sj, vj))
            self.state = x + Kt.T @ vj
            P = P - HPj.T @ Kt  # K S K' = P H' S^-1 H P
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
        prior = self.state[6:9].copy()
        self.update(y, mask)
        if self.adapt is not None:  # every fresh sample against the prior LF pose; the next period's wave model
            self._set_wave(self.adapt.step(y, mask, prior, h))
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
