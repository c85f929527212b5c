"""Sliding mode controller of Kim & Jang (2012) eq. (13)-(28), with the errata fixed.

    eta_tilde = eta - eta_d (heading by ssa),   s = eta_tilde_dot + Lambda eta_tilde   (13)
    eta_r_dot = eta_d_dot - Lambda eta_tilde,   eta_r_ddot = eta_d_ddot - Lambda eta_tilde_dot
    M* = R M R^T,  D* = R (D - M S(r)) R^T                                                (16)
    tau_c = R^T { D* s + M* eta_r_ddot + D* eta_r_dot - M* (G s + K sat(s / delta)) }     (28)

("D* s", not the printed "D* s_dot", as eq. (19) has it.) With the exact model this gives
s_dot = -G s - K sat(s/delta), hence V = 1/2 s's decreasing as in eq. (26). The inputs are the
observer's estimates (eta_hat, nu_hat). Optional, ours (off in the paper): subtract the
observer's bias estimate, tau* -> tau* - b_hat, to cancel the slowly varying load.
No rclpy here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tugdp_observer.kinematics import Mat, R, S, Vec, as_matrix, as_vector, positive_definite, ssa


@dataclass(frozen=True)
class SmcOutput:
    tau_c: Vec  # commanded wrench [X (N), Y (N), N (N m)], body FRD
    s: Vec  # sliding variable [m/s, m/s, rad/s], NED
    eta_tilde: Vec  # tracking error [m, m, rad], NED


class SlidingModeController:
    def __init__(self, M: Mat, D: Mat, Lambda: Vec, G: Vec, K: Vec, delta: Vec,
                 bias_feedforward: bool = False) -> None:
        self.M = positive_definite(as_matrix(M, (3, 3), 'smc.M'), 'smc.M')
        self.D = positive_definite(as_matrix(D, (3, 3), 'smc.D'), 'smc.D')
        gains = {}
        for name, value in (('Lambda', Lambda), ('G', G), ('K', K), ('delta', delta)):
            v = as_vector(np.diag(value) if np.ndim(value) == 2 else value, 3, f'smc.{name}')
            if np.any(v <= 0.0):
                raise ValueError(f'smc.{name}: diagonal entries must be > 0, got {v.tolist()}')
            gains[name] = v
        self.Lambda, self.G, self.K, self.delta = (np.diag(gains['Lambda']), np.diag(gains['G']),
                                                   np.diag(gains['K']), gains['delta'])
        self.bias_feedforward = bool(bias_feedforward)
        self._lambda, self._g, self._k = gains['Lambda'], gains['G'], gains['K']  # the diagonals

    def control(self, eta: Vec, nu: Vec, eta_d: Vec, eta_d_dot: Vec, eta_d_ddot: Vec,
                b_hat: Vec | None = None) -> SmcOutput:
        """Wrench tau_c (body) from the pose/velocity estimate and the reference (NED)."""
        psi, r = float(eta[2]), float(nu[2])
        Rp = R(psi)
        eta_dot = Rp @ nu
        eta_tilde = eta - eta_d
        eta_tilde[2] = ssa(eta_tilde[2])
        eta_tilde_dot = eta_dot - eta_d_dot
        lam = self._lambda
        s = eta_tilde_dot + lam * eta_tilde
        eta_r_dot = eta_d_dot - lam * eta_tilde
        eta_r_ddot = eta_d_ddot - lam * eta_tilde_dot
        sat = np.clip(s / self.delta, -1.0, 1.0)
        # Eq. (28) with M* = R M R', D* = R (D - M S(r)) R' multiplied out:
        # tau_c = R' tau* = (D - M S(r)) R' (s + eta_r_dot) + M R' (eta_r_ddot - G s - K sat)
        Rt = Rp.T
        tau_c = ((self.D - self.M @ S(r)) @ (Rt @ (s + eta_r_dot))
                 + self.M @ (Rt @ (eta_r_ddot - self._g * s - self._k * sat)))
        if self.bias_feedforward:
            if b_hat is None:
                raise ValueError('smc: bias_feedforward is on but no bias estimate b_hat was given')
            tau_c = tau_c - Rt @ b_hat  # tau* -> tau* - b_hat
        return SmcOutput(tau_c=tau_c, s=s, eta_tilde=eta_tilde)
