"""An adaptive estimate of the wave peak (encounter) frequency per DOF, for both observers
(beyond the paper, which assumes omega_0 known).

It is a gradient frequency estimator of the family Belleter, Galeazzi and Fossen (2015) verified
for the wave encounter frequency (after Aranovskiy et al. 2007): the signal is low-passed so
that its second derivative is known without differentiating it, and omega^2 is fitted on the
linear regression of a sinusoid, x_ddot = -omega^2 x. The equations implemented, per DOF:

    d = y - eta_hat                     the measured motion less the LF estimate (heading by ssa)
    s = HP(HP(d)),  HP: u = d - m, m_dot = a omega_hat (d - m)   two first-order high-passes at
                                        a omega_hat: what the LF estimate has not caught up with
                                        (its error, mostly below 0.2 rad/s) is not wave motion
    x_ddot = lambda^2 (s - x) - 2 lambda x_dot,  lambda = c omega_hat   (critically damped low-pass)
    e = x_ddot + theta_hat x            the regression's residual
    p_dot = (x^2 - p) / T_p             the signal's power, so that the rate is amplitude-free
    theta_hat_dot = -gamma x e / p,     omega_hat = sqrt(theta_hat), projected into [lo, hi]

E[x e] = (theta_hat - theta*) p with theta* = E[x_dot^2] / E[x^2], so theta_hat follows theta*
at the rate gamma (1/s). theta* is the second spectral moment's frequency of the filtered
signal: for the plant's own second-order wave response and c = 1 it is the peak exactly (without
the high-passes); the high-passes pull it a little lower, a JONSWAP spectrum's omega^-5 tail a
few percent higher. The estimate is of the motion's spectrum, so it is the encounter frequency,
and the same for either observer (it uses only y and the LF estimate). docs/observers.md gives
what it reaches in each sea.

Discretisation: over a step h the sample is held; the low-pass takes its exact step
(z+ = e^(A h) (z - [s, 0]) + [s, 0], a double pole at -lambda), the high-passes and p their
exact first-order steps, theta one Euler step (gamma h is of the order 1e-3). A DOF whose sample is older than
`hold_s` (an outage, a gated fix) is frozen; when samples return, its filter restarts at the
sample and the estimate stays frozen for T_p while the power settles, as at the start.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Vec, as_vector, ssa


@dataclass
class WaveFrequencyEstimator:
    omega_0: Vec  # the start, the scenario's observer.omega_0 per DOF (rad/s)
    rate_per_s: float  # gamma (1/s)
    filter_ratio: float  # c = lambda / omega_hat (-)
    highpass_ratio: float  # a: the high-passes' corner over omega_hat (-)
    power_s: float  # T_p (s)
    bounds: tuple[float, float]  # the projection of omega_hat (rad/s)
    hold_s: float = 1.0  # a DOF's sample older than this freezes it (s)
    omega: Vec = field(init=False)

    def __post_init__(self) -> None:
        self.omega_0 = as_vector(self.omega_0, 3, 'observer.omega_0').copy()
        lo, hi = (float(b) for b in self.bounds)
        if not (0.0 < lo < hi and math.isfinite(hi)):
            raise ValueError(f'observer.adapt_omega_bounds: need 0 < lo < hi, got {list(self.bounds)}')
        if np.any(self.omega_0 < lo) or np.any(self.omega_0 > hi):
            raise ValueError(f'observer.omega_0 {self.omega_0.tolist()} lies outside observer.adapt_omega_bounds '
                             f'[{lo}, {hi}]')
        for name in ('rate_per_s', 'filter_ratio', 'highpass_ratio', 'power_s', 'hold_s'):
            x = float(getattr(self, name))
            if not (math.isfinite(x) and x > 0.0):
                raise ValueError(f'wave frequency estimator: {name} must be finite and > 0, got {x}')
        self.bounds = (lo, hi)
        self.reset()

    def reset(self) -> None:
        """Back to omega_0, nothing measured yet."""
        self.omega = self.omega_0.copy()
        self._theta = [float(w) ** 2 for w in self.omega_0]
        self._z = [[0.0, 0.0] for _ in range(3)]  # the low-pass [x, x_dot] per DOF
        self._m = [[0.0, 0.0] for _ in range(3)]  # the two high-passes' states per DOF
        self._p = [0.0, 0.0, 0.0]
        self._y = [0.0, 0.0, 0.0]  # the last fresh sample per DOF
        self._age = [math.inf] * 3  # time since it (s)
        self._settle = [self.power_s] * 3  # time left before theta adapts (s)

    def step(self, y: Vec, fresh: Vec, eta_hat: Vec, h: float) -> Vec:
        """Advance by h (s): y the measurement (NED, heading in rad), fresh 1 where its
        component is a new sample the observer used, eta_hat the LF estimate. Returns omega_hat."""
        lo2, hi2 = self.bounds[0] ** 2, self.bounds[1] ** 2
        a_p = -math.expm1(-h / self.power_s)
        for i in range(3):
            if fresh[i]:
                restart = self._age[i] > self.hold_s
                self._y[i], self._age[i] = float(y[i]), 0.0
                if restart:  # the first sample, or the first after an outage: the filters start at rest on it
                    self._m[i] = [self._d(i, eta_hat), 0.0]
                    self._z[i] = [0.0, 0.0]
                    self._p[i], self._settle[i] = 0.0, self.power_s
            else:
                self._age[i] += h
            if self._age[i] > self.hold_s:
                continue
            wh = math.sqrt(self._theta[i])
            a_h = -math.expm1(-self.highpass_ratio * wh * h)
            m = self._m[i]
            u = self._d(i, eta_hat)
            m[0] += a_h * (u - m[0])
            u -= m[0]
            m[1] += a_h * (u - m[1])
            s = u - m[1]
            lam = self.filter_ratio * wh
            x, v = self._z[i][0] - s, self._z[i][1]
            g = math.exp(-lam * h)  # e^(A h) of x_ddot = -lam^2 x - 2 lam x_dot
            x, v = g * ((1.0 + lam * h) * x + h * v), g * (-lam * lam * h * x + (1.0 - lam * h) * v)
            x += s
            self._z[i] = [x, v]
            acc = lam * lam * (s - x) - 2.0 * lam * v
            self._p[i] += a_p * (x * x - self._p[i])
            if self._settle[i] > 0.0:
                self._settle[i] -= h
                continue
            e = acc + self._theta[i] * x
            if self._p[i] > 0.0:
                th = self._theta[i] - self.rate_per_s * h * x * e / self._p[i]
                self._theta[i] = min(max(th, lo2), hi2)
            self.omega[i] = math.sqrt(self._theta[i])
        return self.omega.copy()

    def _d(self, i: int, eta_hat: Vec) -> float:
        d = self._y[i] - float(eta_hat[i])
        return ssa(d) if i == 2 else d
