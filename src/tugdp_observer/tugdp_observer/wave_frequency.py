"""An adaptive estimate of the wave peak (encounter) frequency per DOF, for both observers
(beyond the paper, which assumes omega_0 known).

It is a gradient frequency estimator of the family Belleter, Galeazzi and Fossen (2015) verified
for the wave encounter frequency (after Aranovskiy et al. 2007): the signal is low-passed by a
third-order filter, whose states are the filtered signal and its first two derivatives, and
omega^2 is fitted on the linear regression of a sinusoid, x_ddot = -omega^2 x. The equations
implemented, per DOF:

    d = y - eta_hat                     the measured motion less the LF estimate (heading by ssa)
    s = HP^4(d),  HP: u = d - m, m_dot = a omega_hat (d - m)   four first-order high-passes at
                                        a omega_hat: what the LF estimate has not caught up with
                                        (its error, mostly below 0.2 rad/s) is not wave motion
    (D + lambda)^3 x = lambda^3 s,  lambda = c omega_hat   (a triple pole: x, x_dot, x_ddot its states)
    e = x_ddot + theta_hat x            the regression's residual
    p_dot = (x^2 - p) / T_p             the signal's power, so that the rate is amplitude-free
    theta_hat_dot = -gamma x e / p,     omega_hat = sqrt(theta_hat), projected into [lo, hi]

E[x e] = (theta_hat - theta*) p with theta* = E[x_dot^2] / E[x^2], so theta_hat follows theta*
at the rate gamma (1/s). theta* is the second spectral moment's frequency of the filtered
signal: a sinusoid's frequency exactly, through any filter; for a spread spectrum the filters'
corners weight it (the high-passes and a JONSWAP spectrum's omega^-5 tail pull it higher, the
low-pass lower). With c = 1 and a = 0.4 the fixed point lies 0.8 % above the peak of a
second-order wave response (zeta 0.1, at any peak) and 5.7 % above a JONSWAP sea's (gamma 3.3);
in closed loop the LF estimate's own wave-band content pulls both down by 2 to 4 %
(docs/observers.md). Four high-passes, not two: the passive observer's LF error, at about
0.2 rad/s, is of the wave motion's size in a 0.6 rad/s sea, and through two it dragged the
estimate down to its lower bound.
x_ddot is a state of the filter, not computed from the held sample: the sample's hold delays
every state alike, so the regression holds at the sample instants. The estimate is of the
motion's spectrum, so it is the encounter frequency, and the same for either observer (it uses
only y and the LF estimate). docs/observers.md gives what it reaches in each sea.

Discretisation: over a step h the sample is held; the low-pass takes its exact step (w = x - s
obeys (D + lambda)^3 w = 0: w = e^(-lambda t) (c0 + c1 t + c2 t^2)), the high-passes and p
their exact first-order steps, theta one Euler step (gamma h is of the order 1e-3). A DOF whose
sample is older than `hold_s` (an outage, a gated fix) is frozen; when samples return, its
filter restarts at the sample and the estimate stays frozen for T_p while the power settles,
as at the start.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tugdp_core.maths import Vec, as_vector, ssa

HIGHPASSES = 4  # first-order high-passes in cascade: two left the passive observer's LF error biasing omega_hat


@dataclass
class WaveFrequencyEstimator:
    omega_0: Vec  # the start, the scenario's observer.omega_0 per DOF (rad/s)
    rate_per_s: float  # gamma (1/s)
    filter_ratio: float  # c = lambda / omega_hat (-)
    highpass_ratio: float  # a: the high-passes' corner over omega_hat (-)
    power_s: float  # T_p (s)
    bounds: tuple[float, float]  # the projection of omega_hat (rad/s)
    hold_s: float = 1.0  # a DOF's sample older than this freezes it (s)
    gate_m: float = math.inf  # a position sample farther than this from the LF estimate is not wave motion (m)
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
        if not self.gate_m > 0.0:  # math.inf: no gate
            raise ValueError(f'wave frequency estimator: gate_m must be > 0, got {self.gate_m}')
        self.bounds = (lo, hi)
        self.reset()

    def reset(self) -> None:
        """Back to omega_0, nothing measured yet."""
        self.omega = self.omega_0.copy()
        self._theta = [float(w) ** 2 for w in self.omega_0]
        self._z = [[0.0, 0.0, 0.0] for _ in range(3)]  # the low-pass [x, x_dot, x_ddot] per DOF
        self._m = [[0.0] * HIGHPASSES for _ in range(3)]  # the high-passes' states per DOF
        self._p = [0.0, 0.0, 0.0]
        self._y = [0.0, 0.0, 0.0]  # the last fresh sample per DOF
        self._age = [math.inf] * 3  # time since it (s)
        self._settle = [self.power_s] * 3  # time left before theta adapts (s)

    def step(self, y: Vec, fresh: Vec, eta_hat: Vec, h: float) -> Vec:
        """Advance by h (s): y the measurement (NED, heading in rad), fresh 1 where its
        component is a new sample, eta_hat the LF estimate. Every fresh sample is used but a
        position farther than gate_m from eta_hat (an outlier), which is held over as missing:
        the estimator does not take the observer's own gate, whose rejections follow its wave
        model (a Kalman filter's gate, told the wrong sea, rejects good fixes). Returns omega_hat."""
        lo2, hi2 = self.bounds[0] ** 2, self.bounds[1] ** 2
        a_p = -math.expm1(-h / self.power_s)
        # a position outlier is held over, as a missing sample
        outlier = bool(fresh[0]) and math.hypot(y[0] - eta_hat[0], y[1] - eta_hat[1]) > self.gate_m
        for i in range(3):
            if fresh[i] and not (outlier and i < 2):
                restart = self._age[i] > self.hold_s
                self._y[i], self._age[i] = float(y[i]), 0.0
                if restart:  # the first sample, or the first after an outage: the filters start at rest on it
                    self._m[i] = [self._d(i, eta_hat)] + [0.0] * (HIGHPASSES - 1)
                    self._z[i] = [0.0, 0.0, 0.0]
                    self._p[i], self._settle[i] = 0.0, self.power_s
            else:
                self._age[i] += h
            if self._age[i] > self.hold_s:
                continue
            wh = math.sqrt(self._theta[i])
            a_h = -math.expm1(-self.highpass_ratio * wh * h)
            m = self._m[i]
            s = self._d(i, eta_hat)
            for j in range(len(m)):
                m[j] += a_h * (s - m[j])
                s -= m[j]
            lam = self.filter_ratio * wh
            x, acc = self._low_pass(i, s, lam, h)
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

    def _low_pass(self, i: int, s: float, lam: float, h: float) -> tuple[float, float]:
        """DOF i's third-order low-pass over h with s held, exactly; returns x and x_ddot."""
        x, v, a = self._z[i]
        c0 = x - s  # w = x - s, w(t) = e^(-lam t) (c0 + c1 t + c2 t^2)
        c1 = v + lam * c0
        c2 = 0.5 * (a - lam * lam * c0 + 2.0 * lam * c1)
        g = math.exp(-lam * h)
        p = c0 + c1 * h + c2 * h * h
        dp = c1 + 2.0 * c2 * h
        self._z[i] = [s + g * p, g * (dp - lam * p), g * (lam * lam * p - 2.0 * lam * dp + 2.0 * c2)]
        return self._z[i][0], self._z[i][2]

    def _d(self, i: int, eta_hat: Vec) -> float:
        d = self._y[i] - float(eta_hat[i])
        return ssa(d) if i == 2 else d
