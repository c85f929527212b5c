"""Ship plus disturbances, Kim & Jang (2012) eq. (1)-(3), (8), (9), with the errata fixed.

    M nu_dot + D nu = tau + R^T(psi) b,   eta_dot = R(psi) nu              (1)
    b_dot = -T^-1 b + Psi n                                                (8)
    xi_dot = [[0, I], [-Omega0^2, -2 Z Omega0]] xi + [0; Sigma] w,  eta_w = xi[3:6]   (9)
    y = eta + eta_w                                                        (output)

State x = [eta (3), nu (3), b (3), xi (6)]: eta NED (m, m, rad; heading unwrapped), nu body
FRD, b NED (N, N, N m). Each control period h is split into `substeps` steps of dt = h /
substeps; in each, the white noises n and w are drawn once from N(0, 1/dt) and held, and the
whole state is integrated by RK4. The noise then adds variance Psi^2 dt per step, the
Euler-Maruyama scaling, while the deterministic part keeps RK4's accuracy.
No rclpy here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_observer.kinematics import Mat, R, Vec, as_matrix, as_vector, positive_definite, rk4, ssa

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
    substeps: int = 10
    rng_bias: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    rng_wave: np.random.Generator = field(default_factory=lambda: np.random.default_rng(1))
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
        self._w2 = self.omega_0 ** 2
        self._2zw = 2.0 * self.zeta_w * self.omega_0

    def reset(self, eta: Vec, nu: Vec, b: Vec) -> None:
        self.state = np.zeros(N_STATE)
        self.state[0:3] = as_vector(eta, 3, 'ship.start')
        self.state[3:6] = as_vector(nu, 3, 'ship.nu0')
        self.state[6:9] = as_vector(b, 3, 'bias.b0')

    def f(self, x: Vec, tau: Vec, n_b: Vec, n_w: Vec) -> Vec:
        """State derivative with held wrench tau (body) and held noise samples."""
        eta, nu, b, xi = x[0:3], x[3:6], x[6:9], x[9:15]
        Rp = R(eta[2])
        dx = np.empty(N_STATE)
        dx[0:3] = Rp @ nu
        dx[3:6] = self._Minv @ (tau + Rp.T @ b - self.D @ nu)
        dx[6:9] = -self._Tinv * b + self.Psi * n_b
        dx[9:12] = xi[3:6]
        dx[12:15] = -self._w2 * xi[0:3] - self._2zw * xi[3:6] + self.sigma_w * n_w
        return dx

    def step(self, tau: Vec, h: float) -> Vec:
        """Advance by one control period h (s) with the delivered wrench tau held."""
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'plant step: h must be a finite positive time (s), got {h}')
        tau = as_vector(tau, 3, 'plant tau (delivered wrench)')
        dt = h / self.substeps
        scale = 1.0 / math.sqrt(dt)
        x = self.state
        for _ in range(self.substeps):
            n_b = self.rng_bias.standard_normal(3) * scale
            n_w = self.rng_wave.standard_normal(3) * scale
            x = rk4(lambda z: self.f(z, tau, n_b, n_w), x, dt)  # noqa: B023 (called at once)
        self.state = x
        return x.copy()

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
        return output(self.state[0:3], self.state[12:15])


def output(eta: Vec, eta_w: Vec) -> Vec:
    """Noise-free y = eta + eta_w (NED; eta with its unwrapped heading), heading wrapped by ssa."""
    y = np.asarray(eta, dtype=float) + np.asarray(eta_w, dtype=float)
    y[2] = ssa(y[2])
    return y
