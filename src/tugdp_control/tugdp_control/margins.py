"""The SMC's loop per DOF, linearised: its small-signal gains and its margins against the tugs'
lag and a delay. No rclpy.

At the reference (eta_tilde = 0, heading fixed, r = 0) and inside the boundary layer
(|s| < delta, sat(s/delta) = s/delta), eq. (28) in one DOF with x the error and M, D its
diagonal entries is

    tau = -K_p x - K_d x_dot,   K_p = M Lambda G',   K_d = M (Lambda + G') - D,   G' = G + K/delta,

(D s + D eta_r_dot = D x_dot: the model's damping is compensated, so K_d is negative where the
bandwidths are low against D/M) and the plant M x_ddot + D x_dot = tau closes to
x_ddot + (Lambda + G') x_dot + Lambda G' x = 0: poles at Lambda and G'. Cut at the tugs'
delivered force, with a first-order tug lag T and a pure delay tau_d (sensing, computing, the
radio link) in the loop,

    L(s) = (K_d s + K_p) e^(-s tau_d) / ((M s^2 + D s) (T s + 1)),

whose gain crossover omega_c gives the phase margin PM = 180 deg + arg L(j omega_c) and the
delay margin PM / omega_c (the extra delay that brings the loop to its stability limit).
"""
from __future__ import annotations

import math
from typing import NamedTuple


class LoopGains(NamedTuple):
    kp: float  # N/m (N m/rad in yaw)
    kd: float  # N s/m (N m s/rad)
    g_eff: float  # G' = G + K/delta (1/s)


class Margins(NamedTuple):
    crossover_rad_s: float  # gain crossover omega_c (rad/s)
    phase_margin_deg: float  # 180 + arg L(j omega_c) (deg)
    delay_margin_s: float  # PM / omega_c (s): the further delay the loop tolerates


def loop_gains(M: float, D: float, Lambda: float, G: float, K: float, delta: float) -> LoopGains:
    """K_p, K_d of the module's docstring, and G'."""
    if min(M, Lambda, G, delta) <= 0.0 or D < 0.0 or K < 0.0:
        raise ValueError(f'loop gains: M, Lambda, G, delta must be > 0 and D, K >= 0, got M={M}, D={D}, '
                         f'Lambda={Lambda}, G={G}, K={K}, delta={delta}')
    g_eff = G + K / delta
    return LoopGains(M * Lambda * g_eff, M * (Lambda + g_eff) - D, g_eff)


def loop(omega: float, M: float, D: float, gains: LoopGains, lag_s: float = 0.0, delay_s: float = 0.0) -> complex:
    """L(j omega) of the module's docstring."""
    s = 1j * omega
    return complex((gains.kd * s + gains.kp) * complex(math.cos(-omega * delay_s), math.sin(-omega * delay_s))
                   / ((M * s * s + D * s) * (lag_s * s + 1.0)))


def margins(M: float, D: float, gains: LoopGains, lag_s: float = 0.0, delay_s: float = 0.0) -> Margins:
    """The gain crossover (|L| = 1, found by bisection on log omega: |L| falls through 1 once
    for these loops, from infinity at omega -> 0), the phase margin (of the unwrapped phase)
    and the delay margin."""
    def mag(w: float) -> float:
        return abs(loop(w, M, D, gains, lag_s, delay_s))
    lo, hi = 1e-6, 1e3
    if not mag(lo) > 1.0 > mag(hi):
        raise ValueError(f'margins: |L| does not cross 1 between {lo} and {hi} rad/s')
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if mag(mid) > 1.0 else (lo, mid)
        if hi / lo < 1.0 + 1e-13:
            break
    w = math.sqrt(lo * hi)
    # arg L(j w) unwrapped, term by term (K_p > 0: the numerator's angle lies in (-90, 90) deg)
    phase = (math.atan2(gains.kd * w, gains.kp) - math.pi / 2.0 - math.atan2(M * w, D) - math.atan(lag_s * w)
             - w * delay_s)
    pm = math.pi + phase
    return Margins(w, math.degrees(pm), pm / w)
