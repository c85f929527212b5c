"""Passive nonlinear observer of Fossen & Strand (1999), Kim & Jang (2012) eq. (10).

    xi_hat_dot  = Omega xi_hat + K1 y_tilde                       (wave filter, 6 states)
    eta_hat_dot = R(y_psi) nu_hat + K2 y_tilde                    (NED)
    b_hat_dot   = -T^-1 b_hat + (1/gamma) K3 y_tilde              (NED)
    M nu_hat_dot = -D nu_hat + R^T(y_psi) b_hat + tau + (1/gamma) R^T(y_psi) K4 y_tilde
    y_hat = eta_hat + Gamma xi_hat,  Gamma = [0 I],  y_tilde = y - y_hat (heading by ssa)

Discretisation: over each sample period h the measurement y_k and the delivered wrench tau
(= B f, body FRD, not the controller's demand) are held (zero-order hold) and the
continuous equations are integrated by RK4 in `substeps` steps. A component without a
fresh measurement injects nothing (its y_tilde is 0); R() then uses the estimated heading.

With a heading measurement, R(y_psi) is constant over the period, and eq. (10) is linear:
x_dot = A x + c. RK4 on it is then the matrix polynomial x+ = P x + dt S c, with Z = A dt,
P = I + Z + Z^2/2 + Z^3/6 + Z^4/24 and S = I + Z/2 + Z^2/6 + Z^3/24: the same numbers as
stepping RK4 stage by stage (to rounding), at a tenth of the cost. Without a heading
measurement R follows the estimate and the stages are evaluated one by one, on
`observer_dynamics`, the readable eq. (10).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Mat, R, Vec, all_finite, as_matrix, as_vector, positive_definite, rk4, ssa
from tugdp_core.scenario import observer_gain_problem
from tugdp_core.vessel import bias_dynamics, wave_matrix
from tugdp_observer.wave_frequency import WaveFrequencyEstimator

N_STATE = 15  # [xi_hat (6), eta_hat (3), b_hat (3), nu_hat (3)]


@dataclass(frozen=True)
class ObserverGains:
    """Gains from the wave and notch-filter design (Fossen & Strand 1999; Fossen's MSS exPassiveObs)."""

    omega_0: Vec  # dominating wave frequency per DOF (rad/s)
    zeta: Vec  # relative damping of the wave model (-)
    zeta_n: Vec  # notch damping, zeta_n > zeta (-)
    omega_c: Vec  # filter cut-off, omega_c > omega_0 (rad/s)
    T: Vec  # bias time constants (s); math.inf = random-walk bias model
    K3: Vec  # bias injection (N/m, N/m, N m/rad)
    K4: Vec  # velocity injection (N/m, N/m, N m/rad)
    gamma: float = 1.0  # scalar of eq. (10) (-)

    def __post_init__(self) -> None:
        for name in ('omega_0', 'zeta', 'zeta_n', 'omega_c', 'T', 'K3', 'K4'):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape == ():
                v = np.full(3, float(v))
            if v.shape != (3,) or np.any(np.isnan(v)):
                raise ValueError(f'observer.{name}: expected 3 numbers, got {v.tolist()}')
            if np.any(v <= 0.0):
                raise ValueError(f'observer.{name}: every entry must be > 0, got {v.tolist()}')
            object.__setattr__(self, name, v)
        for name in ('omega_0', 'zeta', 'zeta_n', 'omega_c', 'K3', 'K4'):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f'observer.{name}: must be finite')
        if not (math.isfinite(self.gamma) and self.gamma > 0.0):
            raise ValueError(f'observer.gamma: must be > 0, got {self.gamma}')
        problem = observer_gain_problem(self.omega_0, self.zeta, self.zeta_n, self.omega_c, self.T, self.K3, self.K4)
        if problem:
            raise ValueError(problem)

    @property
    def K1(self) -> Mat:
        """Wave-filter injection (6x3): notch at omega_0, cut-off omega_c."""
        return wave_injection(self.omega_0, self.omega_c, self.zeta_n - self.zeta)

    def at(self, omega: Vec) -> tuple[Mat, Mat, Mat, Vec]:
        """Omega, K1, K2 and K3 for a wave peak estimate omega (rad/s), by the rule of the
        adaptive estimate: the cut-off and the bias injection keep their ratios to the peak,
        omega_c = omega (omega_c / omega_0) and K3 = K3 omega / omega_0 as designed, so the
        notch stays centred with the cut-off above it, and the bias loop's corner K3/K4 stays
        the same fraction below the notch (kept fixed, it would come to lie near a low sea's
        peak, where the LF estimate's error then grows and drags the estimate further down);
        zeta, zeta_n and K4 are kept. 1/T < K3/K4 holds over the estimate's bounds if it does at
        the lower one, checked when the observer is built."""
        if np.array_equal(omega, self.omega_0):  # as designed, to the bit
            return self.Omega, self.K1, self.K2, self.K3
        r = omega / self.omega_0
        omega_c = self.omega_c * r
        return wave_matrix(omega, self.zeta), wave_injection(omega, omega_c, self.zeta_n - self.zeta), \
            np.diag(omega_c), self.K3 * r

    @property
    def K2(self) -> Mat:
        return np.diag(self.omega_c)

    @property
    def Omega(self) -> Mat:
        """Wave model matrix of eq. (9), the plant's own (Omega22 = -diag(2 zeta omega_0))."""
        return wave_matrix(self.omega_0, self.zeta)


def wave_injection(omega_0: Vec, omega_c: Vec, dz: Vec) -> Mat:
    """K1 of the notch design: notch at omega_0 of damping zeta + dz, cut-off omega_c (6x3)."""
    return np.vstack([np.diag(-2.0 * dz * omega_c / omega_0), np.diag(2.0 * omega_0 * dz)])


def observer_dynamics(x: Vec, y: Vec, mask: Vec, tau: Vec, M_inv: Mat, D: Mat, Omega: Mat, K1: Mat, K2: Mat,
                      T: Vec, K3g: Mat, K4g: Mat) -> Vec:
    """Eq. (10): x_dot for x = [xi_hat, eta_hat, b_hat, nu_hat], measurement y (NED, used where
    mask is 1) and delivered wrench tau (body FRD); T the bias time constants (s) of the
    bias model eq. (8), K3g = K3/gamma, K4g = K4/gamma."""
    xi, eta, b, nu = x[0:6], x[6:9], x[9:12], x[12:15]
    y_hat = eta + xi[3:6]
    y_tilde = y - y_hat
    y_tilde[2] = ssa(y_tilde[2])
    y_tilde *= mask
    Ry = R(y[2] if mask[2] else y_hat[2])
    dx = np.empty(N_STATE)
    dx[0:6] = Omega @ xi + K1 @ y_tilde
    dx[6:9] = Ry @ nu + K2 @ y_tilde
    dx[9:12] = bias_dynamics(b, T) + K3g @ y_tilde
    dx[12:15] = M_inv @ (-D @ nu + Ry.T @ b + tau + Ry.T @ (K4g @ y_tilde))
    return dx


@dataclass
class PassiveObserver:
    """Eq. (10) with fixed M, D and gains; `state` is [xi_hat, eta_hat, b_hat, nu_hat].

    Beyond the paper: an innovation gate. A position fix farther than gate_m from y_hat is
    rejected (the step propagates without it), unless gate_reacquire fixes in a row were.
    With `adapt` (an estimator of the wave peak frequency) the wave model and the gains that
    depend on it follow its estimate (ObserverGains.at), updated at the start of every step.
    """

    M: Mat
    D: Mat
    gains: ObserverGains
    substeps: int = 4
    gate_m: float = math.inf  # (m)
    gate_reacquire: int = 5
    linear_form: bool = True  # False: RK4 stage by stage always (the check of the linear form)
    adapt: WaveFrequencyEstimator | None = None
    state: Vec = field(default_factory=lambda: np.zeros(N_STATE))

    def __post_init__(self) -> None:
        self.M = positive_definite(as_matrix(self.M, (3, 3), 'observer.M'), 'observer.M')
        self.D = positive_definite(as_matrix(self.D, (3, 3), 'observer.D'), 'observer.D')
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f'observer.substeps: must be an integer >= 1, got {self.substeps}')
        self.state = as_vector(self.state, N_STATE, 'observer.state').copy()
        self._Minv: Mat = np.linalg.inv(self.M).astype(np.float64, copy=False)  # (typed: inv gives floating)
        self._Tinv = np.diag(1.0 / self.gains.T)
        self._K4g = np.diag(self.gains.K4 / self.gains.gamma)
        # Linear form (heading measured): the R-free part of A, and the injection gains [K1; K2; K3/gamma].
        A0 = np.zeros((N_STATE, N_STATE))
        A0[9:12, 9:12] = -self._Tinv
        A0[12:15, 12:15] = -self._Minv @ self.D
        self._A0 = A0
        self._K123 = np.zeros((12, 3))  # and _K3g: set by _set_wave
        self.omega_hat: Vec = np.full(3, math.nan)  # the wave peak frequency the model holds (rad/s)
        self._set_wave(self.gains.omega_0)
        if self.adapt is not None:
            lo = np.full(3, self.adapt.bounds[0])
            g = self.gains
            problem = observer_gain_problem(lo, g.zeta, g.zeta_n, lo * g.omega_c / g.omega_0, g.T,
                                            lo * g.K3 / g.omega_0, g.K4)
            if problem:
                raise ValueError(f'observer.adapt_omega_bounds: at its lower bound {lo[0]} rad/s {problem}')
        self._k4g = np.diag(self._K4g).copy()
        self._I = np.eye(N_STATE)
        if not self.gate_m > 0.0 or int(self.gate_reacquire) != self.gate_reacquire or self.gate_reacquire < 1:
            raise ValueError(f'observer gate: gate_m > 0 and gate_reacquire >= 1 needed, got {self.gate_m}, '
                             f'{self.gate_reacquire}')
        self._reset_counters()

    def _set_wave(self, omega: Vec) -> None:
        """The wave model and the gains for a peak omega (rad/s), by ObserverGains.at's rule,
        written into the linear form's matrices."""
        omega = np.array(omega, dtype=float)
        if np.array_equal(omega, self.omega_hat):
            return
        self.omega_hat = omega
        self._A0[0:6, 0:6], self._K123[0:6], self._K123[6:9], K3 = self.gains.at(omega)
        self._K3g = np.diag(K3 / self.gains.gamma)
        self._K123[9:12] = self._K3g
        self._Omega, self._K1, self._K2 = self._A0[0:6, 0:6], self._K123[0:6], self._K123[6:9]

    def _reset_counters(self) -> None:
        self.innovation = np.zeros(3)  # y - y_hat at the start of the last step (0 without a fresh sample)
        self.position_rejected = False  # the last step's fix was gated out
        self.rejected = 0  # fixes gated out so far
        self._in_a_row = 0
        self.since_fix_s = 0.0  # time since the last position fix used (s)

    def reset(self, eta_hat: Vec) -> None:
        """Start at a pose (m, m, rad) with zero wave, bias and velocity estimates."""
        self.state = np.zeros(N_STATE)
        self.state[6:9] = as_vector(eta_hat, 3, 'observer initial eta_hat')
        self._reset_counters()
        if self.adapt is not None:
            self.adapt.reset()
            self._set_wave(self.adapt.omega)

    def _f(self, x: Vec, y: Vec, mask: Vec, tau: Vec) -> Vec:
        return observer_dynamics(x, y, mask, tau, self._Minv, self.D, self._Omega, self._K1, self._K2, self.gains.T,
                                 self._K3g, self._K4g)

    def _rk4_linear(self, x: Vec, y: Vec, mask: Vec, tau: Vec, dt: float) -> Vec:
        """`substeps` RK4 steps of eq. (10) in its linear form (heading measured, held).

        y_tilde = mask (y' - H x), H x = eta_hat + eta_w_hat, y' = y with its heading moved by a
        whole turn onto the branch ssa picks at the start (the innovation stays far from
        +-pi over one period: the caller checks |innovation_psi| < pi/2).
        """
        Ry = R(y[2])
        MRt = self._Minv @ Ry.T
        y_branch = y.copy()
        y_branch[2] = x[8] + x[5] + ssa(y[2] - x[8] - x[5])
        K = np.empty((N_STATE, 3))  # injection of y_tilde into x_dot
        K[0:12] = self._K123
        K[12:15] = MRt * self._k4g
        K *= mask
        A = self._A0.copy()
        A[6:9, 12:15] = Ry
        A[12:15, 9:12] = MRt
        A[:, 3:6] -= K
        A[:, 6:9] -= K
        c = K @ y_branch
        c[12:15] += self._Minv @ tau
        Z = A * dt
        Z2 = Z @ Z
        Z3 = Z2 @ Z
        S = self._I + Z / 2.0 + Z2 / 6.0 + Z3 / 24.0
        P = self._I + Z @ S  # I + Z + Z^2/2 + Z^3/6 + Z^4/24
        q = dt * (S @ c)
        for _ in range(self.substeps):
            x = P @ x + q
        return x

    def step(self, y: Vec, position_valid: bool, heading_valid: bool, tau: Vec, h: float) -> Vec:
        """Advance by h (s) with measurement y held and delivered wrench tau (body) held.

        Returns the new state (a copy). Entries of y without a fresh sample are ignored.
        """
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'observer step: h must be a finite positive time (s), got {h}')
        tau = as_vector(tau, 3, 'observer tau (delivered wrench)')
        x = self.state
        self.position_rejected = False
        if (position_valid and math.hypot(y[0] - x[6] - x[3], y[1] - x[7] - x[4]) > self.gate_m
                and self._in_a_row < self.gate_reacquire):
            position_valid, self.position_rejected = False, True
            self.rejected += 1
            self._in_a_row += 1
        if position_valid:
            self._in_a_row = 0
        mask = np.array([position_valid, position_valid, heading_valid], dtype=float)
        y = np.where(mask > 0.0, np.asarray(y, dtype=float), 0.0)
        if not all_finite(y):
            raise ValueError(f'observer step: measurement y must be finite where valid, got {y.tolist()}')
        dt = h / self.substeps
        innovation = y - (x[6:9] + x[3:6])
        innovation[2] = ssa(innovation[2])
        self.innovation = innovation * mask
        if self.adapt is not None:
            self._set_wave(self.adapt.step(y, mask, x[6:9], h))
        if self.linear_form and mask[2] and abs(innovation[2]) < 0.5 * math.pi:
            x = self._rk4_linear(x, y, mask, tau, dt)
        else:
            for _ in range(self.substeps):
                x = rk4(lambda z: self._f(z, y, mask, tau), x, dt)
        self.state = x
        self.since_fix_s = 0.0 if position_valid else self.since_fix_s + h
        return x.copy()

    def estimate(self) -> Estimate:
        """What the observer publishes: heading of eta_hat wrapped by ssa."""
        x = self.state
        eta = x[6:9].copy()
        eta[2] = ssa(eta[2])
        return Estimate(eta_hat=eta, nu_hat=x[12:15].copy(), b_hat=x[9:12].copy(),
                        xi_hat=x[0:6].copy())


@dataclass(frozen=True)
class Estimate:
    """Observer output: eta_hat (m, m, rad; NED), nu_hat (body), b_hat (NED), xi_hat."""

    eta_hat: Vec
    nu_hat: Vec
    b_hat: Vec
    xi_hat: Vec

    @property
    def eta_w_hat(self) -> Vec:
        return self.xi_hat[3:6]
