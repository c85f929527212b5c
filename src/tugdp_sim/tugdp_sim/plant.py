"""The simulated ship plus disturbances: eq. (1)-(3), (8), (9) of tugdp_core.vessel, stepped.

State x = [eta (3), nu (3), b (3), xi (6)]: eta NED (m, m, rad; heading unwrapped), nu body
FRD, b NED (N, N, N m). Each control period h is split into `substeps` steps of dt = h /
substeps. In each:
 - the disturbances, linear and driven by white noise, take their exact discrete step
   (Van Loan): b+ = exp(-dt/T) b + N(0, Psi^2 T/2 (1 - exp(-2 dt/T))), xi+ = Phi xi + N(0, Q),
   Phi = e^(A dt), Q = int_0^dt e^(A s) G G' e^(A' s) ds, per DOF. Their statistics are
   exact at any step size (no Euler-Maruyama bias, no noise held over a step);
 - the ship, eq. (1), takes one RK4 step with tau held and b linear between its two ends.
   It is smooth (time constants M/D of 1.5 to 6 s), so RK4 at 0.1 s is accurate to 1e-8.
With a `sea` (tugdp_sim.waves: a JONSWAP sea as a sum of components) the wave state is that
sea's motion at the substep's end instead, and the wave model of eq. (9) is not used.
The ship's RK4 has a float path (`_ship_rk4`, 15 us a step against 60 us for numpy) that a
test holds equal to `ship_rk4`, the RK4 of `vessel.ship_dynamics`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core import vessel
from tugdp_core.maths import Mat, Vec, as_matrix, as_vector, chol2, positive_definite, rk4, van_loan
from tugdp_sim.waves import JonswapMotion

N_STATE = 15


@dataclass
class Plant:
    M: Mat  # inertia incl. added mass (kg, kg, kg m^2)
    D: Mat  # linear damping (kg/s, kg/s, kg m^2/s)
    T_b: Vec  # bias time constants (s); math.inf = random walk
    Psi: Vec  # bias noise amplitude (N s^-1/2, N s^-1/2, N m s^-1/2)
    omega_0: Vec  # wave peak frequency (rad/s)
    zeta_w: Vec  # wave relative damping (-)
    sigma_w: Vec  # wave intensity (m s^-1/2 ...)
    substeps: int = 1
    rng_bias: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    rng_wave: np.random.Generator = field(default_factory=lambda: np.random.default_rng(1))
    sea: JonswapMotion | None = None  # a sea of components in place of eq. (9)
    state: Vec = field(default_factory=lambda: np.zeros(N_STATE))

    def __post_init__(self) -> None:
        self.M = positive_definite(as_matrix(self.M, (3, 3), 'ship.M'), 'ship.M')
        self.D = positive_definite(as_matrix(self.D, (3, 3), 'ship.D'), 'ship.D')
        T = np.asarray(self.T_b, dtype=float)
        if T.shape != (3,) or np.any(np.isnan(T)) or np.any(T <= 0.0):
            raise ValueError(f'bias.T: expected 3 time constants > 0 s (inf allowed), got {T.tolist()}')
        self.T_b = T
        for name in ('Psi', 'sigma_w'):
            v = as_vector(getattr(self, name), 3, name)
            if np.any(v < 0.0):
                raise ValueError(f'{name}: must be >= 0, got {v.tolist()}')
            setattr(self, name, v)
        for name in ('omega_0', 'zeta_w'):
            v = as_vector(getattr(self, name), 3, f'waves.{name}')
            if np.any(v <= 0.0):
                raise ValueError(f'waves.{name}: must be > 0, got {v.tolist()}')
            setattr(self, name, v)
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f'plant substeps: must be an integer >= 1, got {self.substeps}')
        self.state = as_vector(self.state, N_STATE, 'plant state').copy()
        self._Minv = np.linalg.inv(self.M)
        self._Tinv = 1.0 / self.T_b
        self._Omega = vessel.wave_matrix(self.omega_0, self.zeta_w)
        self._Minv_rows = tuple(tuple(row) for row in self._Minv.tolist())
        self._D_rows = tuple(tuple(row) for row in self.D.tolist())
        self._dt = math.nan  # the step the disturbance maps below are for
        self.t_s = 0.0  # time since reset (s): the sea of components is a function of it

    def reset(self, eta: Vec, nu: Vec, b: Vec) -> None:
        self.state = np.zeros(N_STATE)
        self.state[0:3] = as_vector(eta, 3, 'ship.start')
        self.state[3:6] = as_vector(nu, 3, 'ship.nu0')
        self.state[6:9] = as_vector(b, 3, 'bias.b0')
        self.t_s = 0.0
        if self.sea is not None:
            self.state[9:15] = self.sea.xi(0.0)

    def _discretise(self, dt: float) -> None:
        """Exact one-step maps of the disturbances for step dt (s), cached per dt."""
        a_b = np.exp(-dt * self._Tinv)
        finite = np.isfinite(self.T_b)
        var_b = np.full(3, dt)  # random walk (T = inf): Psi^2 dt
        var_b[finite] = -np.expm1(-2.0 * dt / self.T_b[finite]) * 0.5 * self.T_b[finite]
        var_b *= self.Psi ** 2
        Phi = np.zeros((6, 6))
        L = np.zeros((6, 6))
        for i in range(3):  # xi_i = [x1, x2 = eta_w,i]: x1' = x2, x2' = -w^2 x1 - 2 z w x2 + sigma n
            A = vessel.wave_dof(self._Omega, i)
            GGt = np.array([[0.0, 0.0], [0.0, self.sigma_w[i] ** 2]])
            Phi_i, Q_i = van_loan(A, GGt, dt)
            ix = [i, i + 3]
            Phi[np.ix_(ix, ix)] = Phi_i
            L[np.ix_(ix, ix)] = chol2(Q_i)
        self._dt, self._a_b, self._s_b, self._Phi, self._L = dt, a_b, np.sqrt(var_b), Phi, L

    def step(self, tau: Vec, h: float) -> Vec:
        """Advance by one control period h (s) with the delivered wrench tau (body) held."""
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'plant step: h must be a finite positive time (s), got {h}')
        tau = as_vector(tau, 3, 'plant tau (delivered wrench)')
        dt = h / self.substeps
        if dt != self._dt:
            self._discretise(dt)
        x = self.state.copy()
        for j in range(self.substeps):
            b0 = x[6:9].copy()
            x[6:9] = self._a_b * b0 + self._s_b * self.rng_bias.standard_normal(3)
            if self.sea is None:
                x[9:15] = self._Phi @ x[9:15] + self._L @ self.rng_wave.standard_normal(6)
            else:
                x[9:15] = self.sea.xi(self.t_s + (j + 1) * dt)
            x[0:6] = self._ship_rk4(x[0:6].tolist(), b0.tolist(), x[6:9].tolist(), tau.tolist(), dt)
        self.state = x
        self.t_s += h
        return x.copy()

    def _ship_rk4(self, s: list[float], b0: list[float], b1: list[float], tau: list[float],
                  dt: float) -> list[float]:
        """One RK4 step of eq. (1) for [x, y, psi, u, v, r] with tau held and b(t) linear from b0 to b1."""
        (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = self._Minv_rows
        (d00, d01, d02), (d10, d11, d12), (d20, d21, d22) = self._D_rows
        X, Y, N = tau

        def f(psi: float, u: float, v: float, r: float, c: float) -> tuple[float, ...]:
            bx, by, bn = (b0[0] + c * (b1[0] - b0[0]), b0[1] + c * (b1[1] - b0[1]), b0[2] + c * (b1[2] - b0[2]))
            cp, sp = math.cos(psi), math.sin(psi)
            g0 = X + cp * bx + sp * by - (d00 * u + d01 * v + d02 * r)  # tau + R' b - D nu (body)
            g1 = Y - sp * bx + cp * by - (d10 * u + d11 * v + d12 * r)
            g2 = N + bn - (d20 * u + d21 * v + d22 * r)
            return (cp * u - sp * v, sp * u + cp * v, r,
                    m00 * g0 + m01 * g1 + m02 * g2, m10 * g0 + m11 * g1 + m12 * g2, m20 * g0 + m21 * g1 + m22 * g2)

        h2 = 0.5 * dt
        k1 = f(s[2], s[3], s[4], s[5], 0.0)
        k2 = f(s[2] + h2 * k1[2], s[3] + h2 * k1[3], s[4] + h2 * k1[4], s[5] + h2 * k1[5], 0.5)
        k3 = f(s[2] + h2 * k2[2], s[3] + h2 * k2[3], s[4] + h2 * k2[4], s[5] + h2 * k2[5], 0.5)
        k4 = f(s[2] + dt * k3[2], s[3] + dt * k3[3], s[4] + dt * k3[4], s[5] + dt * k3[5], 1.0)
        w = dt / 6.0
        return [s[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(6)]

    @property
    def eta(self) -> Vec:
        return self.state[0:3].copy()

    @property
    def nu(self) -> Vec:
        return self.state[3:6].copy()

    @property
    def b(self) -> Vec:
        return self.state[6:9].copy()

    @property
    def xi(self) -> Vec:
        return self.state[9:15].copy()

    @property
    def eta_w(self) -> Vec:
        return self.state[12:15].copy()

    def output(self) -> Vec:
        """Noise-free y = eta + eta_w, heading wrapped by ssa."""
        return vessel.output(self.state[0:3], self.state[12:15])



def ship_rk4(s: Vec, b0: Vec, b1: Vec, tau: Vec, M: Mat, D: Mat, dt: float) -> Vec:
    """One RK4 step of eq. (1)-(3) for s = [eta, nu] over dt (s), tau held and the bias linear
    from b0 to b1 over the step: the readable form of Plant._ship_rk4."""
    def f(z: Vec) -> Vec:  # z = [eta, nu, c], c the elapsed share of the step
        eta_dot, nu_dot = vessel.ship_dynamics(z[0:3], z[3:6], tau, b0 + z[6] * (b1 - b0), M, D)
        return np.concatenate([eta_dot, nu_dot, [1.0 / dt]])

    return rk4(f, np.concatenate([np.asarray(s, dtype=float), [0.0]]), dt)[0:6]

