"""The JONSWAP sea of seeded components against its spectrum and the plant that carries it."""
from __future__ import annotations

import numpy as np
import pytest

from tugdp_core import scenario
from tugdp_sim import build, bundled
from tugdp_sim.waves import BAND, JonswapMotion, jonswap


def motion(seed: int = 5, n: int = 200) -> JonswapMotion:
    return JonswapMotion(0.12, 7.0, 3.3, n, np.array([1.0, 1.0, 0.1745]), np.random.default_rng(seed))


def test_the_spectrum_holds_the_significant_height() -> None:
    """m0 = Hs^2 / 16 to the accuracy of the normalising factor 1 - 0.287 ln(gamma) (DNV: about
    1 % for gamma from 1 to 7)."""
    w = np.linspace(0.05, 40.0, 400000)
    for gamma in (1.0, 3.3, 5.0):
        m0 = np.trapezoid(jonswap(w, 0.12, 7.0, gamma), w)
        assert m0 == pytest.approx(0.12 ** 2 / 16.0, rel=0.02), gamma


def test_the_components_carry_the_band_s_variance_and_the_motion_has_it() -> None:
    """Each DOF's amplitudes hold the spectrum's variance over the band (sum a^2 / 2), and the
    motion's time average over a long record is that variance times the RAO squared."""
    m = motion()
    wp = m.peak_rad_s
    w = np.linspace(BAND[0] * wp, BAND[1] * wp, 200001)
    band_var = np.trapezoid(jonswap(w, 0.12, 7.0, 3.3), w)
    rao = np.array([1.0, 1.0, 0.1745])
    np.testing.assert_allclose((m.amplitude ** 2).sum(axis=1) / 2.0, rao ** 2 * band_var, rtol=0.02)
    t = np.arange(0.0, 20000.0, 0.5)
    eta_w = np.array([m.xi(tk)[3:6] for tk in t])
    np.testing.assert_allclose(eta_w.var(axis=0), (m.amplitude ** 2).sum(axis=1) / 2.0, rtol=0.05)


def test_its_first_state_is_the_integral_of_the_motion() -> None:
    """xi_1' = eta_w, the layout of eq. (9)'s wave state (central differences)."""
    m = motion()
    for t in (3.0, 123.4, 1000.0):
        d = (m.xi(t + 1e-4)[0:3] - m.xi(t - 1e-4)[0:3]) / 2e-4
        np.testing.assert_allclose(d, m.xi(t)[3:6], rtol=1e-6, atol=1e-9)


def test_no_common_period_and_each_seed_its_own_sea() -> None:
    a, b = motion(1), motion(2)
    assert not np.array_equal(a.omega, b.omega) and not np.array_equal(a.phase, b.phase)
    assert np.array_equal(motion(1).xi(50.0), a.xi(50.0))
    spacing = np.diff(np.sort(a.omega[0]))
    assert spacing.min() > 0.0 and np.unique(np.round(spacing, 12)).size > 100  # not a grid


def test_the_plant_of_sea_jonswap_moves_with_it() -> None:
    sc = bundled.load('sea-jonswap')
    p = build.plant_of(build.PlantConfig.from_values(sc), seed=3)
    assert p.sea is not None
    again = build.plant_of(build.PlantConfig.from_values(sc), seed=3)
    for _ in range(50):
        x = p.step(np.zeros(3), 0.1)
        assert np.array_equal(x, again.step(np.zeros(3), 0.1))
    np.testing.assert_allclose(x[9:15], p.sea.xi(5.0), rtol=0.0, atol=1e-15)
    with pytest.raises(ValueError, match=r'waves\.spectrum'):
        scenario.check_values(sc.with_values(waves__spectrum='pierson'))
