"""The SMC's linearised loop (tugdp_control.margins): its gains equal the law's own response to
a small error (eq. 28, tugdp_control.smc), its crossover the closed form's, its delay margin
the delay at which the closed loop has a pole on the imaginary axis."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_control import build as control
from tugdp_control.margins import loop, loop_gains, margins
from tugdp_sim import bundled


@pytest.mark.parametrize('name', ['paper', 'dp-tuned'])
def test_the_gains_are_the_laws_response_to_a_small_error(name: str) -> None:
    sc = bundled.load(name)
    smc = control.smc(sc)
    M, D = np.array(sc['ship.M']), np.array(sc['ship.D'])
    z = np.zeros(3)
    base = smc.control(z, z, z, z, z, z).tau_c
    for i in range(3):
        g = loop_gains(M[i, i], D[i, i], sc['smc.Lambda'][i], sc['smc.G'][i], sc['smc.K'][i], sc['smc.delta'][i])
        d = np.zeros(3)
        d[i] = 1e-6  # inside the boundary layer
        kp = -(smc.control(d, z, z, z, z, z).tau_c - base)[i] / 1e-6
        kd = -(smc.control(z, d, z, z, z, z).tau_c - base)[i] / 1e-6
        assert (kp, kd) == pytest.approx((g.kp, g.kd), rel=1e-6), (name, i)


def test_the_crossover_and_margins_without_lag_or_delay_are_the_closed_forms() -> None:
    M, D = 41.7, 6.7
    g = loop_gains(M, D, 0.05, 0.05, 0.001, 0.01)
    m = margins(M, D, g)
    # |K_d j w + K_p| = |j w (M j w + D)|: M^2 w^4 + (D^2 - K_d^2) w^2 - K_p^2 = 0
    a, b, c = M * M, D * D - g.kd ** 2, -g.kp ** 2
    w2 = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    assert m.crossover_rad_s == pytest.approx(math.sqrt(w2), rel=1e-9)
    phase = np.angle(loop(m.crossover_rad_s, M, D, g))
    assert m.phase_margin_deg == pytest.approx(180.0 + math.degrees(phase), abs=1e-9)


@pytest.mark.parametrize('lag_s', [0.0, 1.0])
def test_at_the_delay_margin_the_loop_reaches_minus_one(lag_s: float) -> None:
    M, D = 25.7, 17.4
    g = loop_gains(M, D, 0.05, 0.05, 0.001, 0.01)
    m = margins(M, D, g, lag_s=lag_s, delay_s=0.2)
    assert m.phase_margin_deg > 0.0
    at_limit = margins(M, D, g, lag_s=lag_s, delay_s=0.2 + m.delay_margin_s)
    assert at_limit.phase_margin_deg == pytest.approx(0.0, abs=1e-6)
    assert abs(1.0 + loop(at_limit.crossover_rad_s, M, D, g, lag_s, 0.2 + m.delay_margin_s)) < 1e-6
    # a delay leaves the crossover where it is and costs omega_c * delay of phase
    assert at_limit.crossover_rad_s == pytest.approx(m.crossover_rad_s, rel=1e-9)


def test_bad_gains_name_the_culprit() -> None:
    with pytest.raises(ValueError, match='Lambda'):
        loop_gains(1.0, 1.0, 0.0, 0.1, 0.0, 0.01)
