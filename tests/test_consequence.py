"""Consequence analysis: the per-step check against an independent
LP (scipy's linprog, HiGHS) over a sweep of constant loads inside and outside the
post-failure capability, the level's change at the boundary, agreement with
tugdp_core.capability, its per-step cost, the message round trip and the in-process loop's
record."""
from __future__ import annotations

import math

import numpy as np
import pytest
from independent import lp_capability

from tugdp_allocation import consequence
from tugdp_allocation.consequence import ERROR, OK, WARN, Consequence
from tugdp_core.capability import capability, load_directions
from tugdp_core.maths import R
from tugdp_core.tugs import TugConfig
from tugdp_sim import bundled

NEAR = 1e-6  # loads this close (relative) to a case's boundary are left out of the level comparison



def lp_cases(B: np.ndarray, upper: np.ndarray, tau_env: np.ndarray) -> tuple[float, dict[int, float]]:
    """s intact and with each available tug lost (0-based index -> s), by linprog."""
    losses = {}
    for i in np.flatnonzero(upper > 0.0):
        u = upper.copy()
        u[i] = 0.0
        losses[int(i)] = lp_capability(B, u, tau_env)[0]
    return lp_capability(B, upper, tau_env)[0], losses


def lp_level(intact: float, losses: dict[int, float]) -> int:
    return ERROR if intact < 1.0 else WARN if any(s < 1.0 for s in losses.values()) else OK


def paper_tugs() -> TugConfig:
    from tugdp_core import build as core_build
    return core_build.tugs(bundled.load('paper'))


def eight_tugs() -> TugConfig:
    """The paper's quarter tugs plus two at midship and one at bow and stern: a fleet whose
    post-failure capability has an interior (four tugs that positively span R^3 have none)."""
    return TugConfig(contact_x=np.array([-0.7, -0.7, 0.7, 0.7, 0.0, 0.0, 1.0, -1.0]),
                     contact_y=np.array([-0.2, 0.2, -0.2, 0.2, -0.2, 0.2, 0.0, 0.0]),
                     push_angle=np.radians([45.0, -45.0, 135.0, -135.0, 90.0, -90.0, 180.0, 0.0]),
                     f_max=np.array([0.5, 0.5, 0.5, 0.5, 0.3, 0.3, 0.4, 0.4]))


def sweep_loads(tugs: TugConfig, upper: np.ndarray, directions: int,
                seed: int) -> list[tuple[np.ndarray, float, dict[int, float]]]:
    """Constant loads (body FRD) per random direction at factors of its worst post-failure and
    its intact capability (linprog), so both sides of both boundaries are covered; each with its
    linprog scales, intact and per loss. The LP is homogeneous (s(m d) = s(d) / m for m > 0), so
    one linprog per direction and case gives the scales of every load along it."""
    rng = np.random.default_rng(seed)
    loads = []
    for _ in range(directions):
        d = rng.normal(size=3) * np.array([1.0, 1.0, 0.5])
        d /= np.linalg.norm(d)
        intact, losses = lp_cases(tugs.B, upper, d)
        worst = min(losses.values()) if losses else intact
        # loads of zero capability's directions: fractions of the intact one (or fixed, N)
        lower = (0.5 * worst, 0.97 * worst, 1.03 * worst) if worst > 0.0 else (0.25 * intact, 0.5 * intact,
                                                                                0.75 * intact)
        upper_ = (0.97 * intact, 1.03 * intact, 2.0 * intact) if intact > 0.0 else (0.1, 0.3, 1.0)
        loads.extend((m * d, intact / m, {i: s / m for i, s in losses.items()})
                     for m in (*lower, *upper_) if m > 0.0)
    return loads


@pytest.mark.slow
@pytest.mark.parametrize('fleet, lost', [('eight', ()), ('eight', (4,)), ('paper', ()), ('paper', (2,))])
def test_sweep_of_constant_loads_against_linprog(fleet: str, lost: tuple[int, ...]) -> None:
    """At least 200 constant loads per fleet: no load outside the post-failure capability is
    OK, none inside is WARN (nor ERROR), ERROR exactly when the fleet as it is cannot hold;
    the margins are linprog's. A tug already lost stays lost (the intact case is the fleet)."""
    tugs = eight_tugs() if fleet == 'eight' else paper_tugs()
    upper = tugs.f_max.copy()
    upper[list(lost)] = 0.0
    available = upper > 0.0
    check = Consequence(tugs)
    loads = sweep_loads(tugs, upper, 60, seed=17 + len(lost))
    assert len(loads) >= 200
    seen = {OK: 0, WARN: 0, ERROR: 0}
    compared = 0
    for k, (tau, intact, losses) in enumerate(loads):
        if k % 25 == 0:  # the homogeneity the sweep relies on, checked against linprog itself
            direct = lp_cases(tugs.B, upper, tau)
            assert direct[0] == pytest.approx(intact, rel=1e-7, abs=1e-9)
            assert all(direct[1][i] == pytest.approx(s, rel=1e-7, abs=1e-9) for i, s in losses.items())
        r = check.check_body(tau, upper)
        assert r.intact_margin == pytest.approx(intact - 1.0, abs=1e-7)
        for i in range(tugs.n):
            if available[i]:
                assert r.loss_margin[i] == pytest.approx(losses[i] - 1.0, abs=1e-7)
            else:
                assert math.isnan(r.loss_margin[i])
        assert r.margin == pytest.approx(min([intact, *losses.values()]) - 1.0, abs=1e-7)
        if all(abs(s - 1.0) > NEAR for s in [intact, *losses.values()]):
            expected = lp_level(intact, losses)
            assert r.level == expected, (tau, intact, losses, r)
            inside = all(s >= 1.0 for s in losses.values()) and intact >= 1.0
            assert (r.level == OK) == inside
            if r.level == WARN:  # it names every tug whose loss would lose position
                assert set(r.critical) == {i + 1 for i, s in losses.items() if s < 1.0}
            seen[r.level] += 1
            compared += 1
    assert compared >= 200
    assert seen[WARN] > 0 and seen[ERROR] > 0
    if fleet == 'eight':
        assert seen[OK] > 0  # the sweep has loads inside the post-failure capability
    else:  # four tugs that positively span R^3: after any loss only a cone is held, never all of it
        assert seen[OK] == 0


@pytest.mark.slow
def test_level_changes_within_one_step_of_the_boundary() -> None:
    """A load ramped step by step through the post-failure and then the intact boundary: the
    level changes at the first step beyond each boundary (linprog's), one step at most late."""
    tugs = eight_tugs()
    check = Consequence(tugs)
    rng = np.random.default_rng(3)
    for _ in range(10):
        d = rng.normal(size=3) * np.array([1.0, 1.0, 0.5])
        d /= np.linalg.norm(d)
        intact, losses = lp_cases(tugs.B, tugs.f_max, d)
        worst = min(losses.values())
        step = intact / 400.0  # N per step of the ramp
        k = np.arange(801)
        levels = np.array([check.check_body(j * step * d, tugs.f_max).level for j in k])
        warn_k = int(np.argmax(levels >= WARN))
        error_k = int(np.argmax(levels >= ERROR))
        expect_warn = int(np.argmax(k * step > worst))
        expect_error = int(np.argmax(k * step > intact))
        assert abs(warn_k - expect_warn) <= 1 and abs(error_k - expect_error) <= 1
        assert np.all(np.diff(levels) >= 0)  # a growing load never improves the level


def test_agrees_with_capability_and_rotates_the_ned_bias() -> None:
    """The scale of a unit load w(theta) is capability.py's F_max per direction, intact and per
    lost tug; check() takes b_hat in NED and rotates it to body FRD with psi_hat."""
    tugs = paper_tugs()
    cap = capability(tugs, np.array([0.3, -0.05]), step_deg=5.0)
    check = Consequence(tugs)
    for j, w in enumerate(load_directions(cap.directions, cap.load_point)):
        s = check.scales(w, tugs.f_max)
        assert s[0] == pytest.approx(cap.intact[j], rel=1e-12, abs=1e-12)
        for i in range(tugs.n):
            assert s[1 + i] == pytest.approx(cap.single_loss[i + 1][j], rel=1e-12, abs=1e-12)
    b, psi = np.array([0.2, -0.1, 0.03]), 0.7
    a = check.check(b, psi, np.ones(4, dtype=bool), tugs.f_max)
    e = check.check_body(R(psi).T @ b, tugs.f_max)
    assert a.level == e.level and a.margin == e.margin and np.array_equal(a.load, e.load)
    lost = check.check(b, psi, np.array([True, False, True, True]), tugs.f_max)  # the status's mask wins
    assert math.isnan(lost.loss_margin[1])
    zero = check.check_body(np.zeros(3), tugs.f_max)
    assert zero.level == OK and zero.margin == math.inf


def test_facets_are_computed_once_per_availability_pattern(monkeypatch: pytest.MonkeyPatch) -> None:
    """The facets (the costly part) are computed once per availability and limit pattern, not
    per step: 2000 steps over two patterns compute them for two patterns only (what a step
    costs in time is a benchmark figure, the consequence process's CPU per step)."""
    calls: list[int] = []
    real = consequence.facet_normals
    monkeypatch.setattr(consequence, 'facet_normals', lambda B: calls.append(B.shape[1]) or real(B))
    tugs = paper_tugs()
    check = Consequence(tugs)
    rng = np.random.default_rng(0)
    loads = rng.normal(size=(2000, 3)) * 0.1
    masks = [np.ones(4, dtype=bool), np.array([True, True, False, True])]
    for j, b in enumerate(loads):
        check.check(b, 0.1 * j, masks[j % 2], tugs.f_max)
    # intact and each single loss: 1 + 4 facet sets for four tugs, 1 + 3 for three
    assert sorted(calls) == sorted([4] + [3] * 4 + [3] + [2] * 3)


def test_message_round_trip() -> None:
    """dp/consequence carries the level, the text naming the critical tugs and every margin exactly."""
    from tugdp_ros import codecs
    tugs = paper_tugs()
    r = Consequence(tugs).check(np.array([0.1, 0.05, 0.01]), 0.3, np.ones(4, dtype=bool), tugs.f_max)
    msg = codecs.consequence_msg(1_500_000_000, r)
    st = msg.status[0]
    assert st.level == bytes([r.level]) and msg.header.frame_id == 'base_link_frd'
    if r.level == WARN:
        assert all(str(i) in st.message for i in r.critical)
    back = codecs.consequence_of(msg)
    assert back.level == r.level and back.margin == r.margin and back.intact_margin == r.intact_margin
    assert back.loss_margin.tolist() == r.loss_margin.tolist()
    assert back.load.tolist() == r.load.tolist()
    assert codecs.consequence_msg(1_500_000_000, back) == msg


def test_in_process_loop_records_the_check() -> None:
    """The in-process loop records the check of each step's estimate with that step's tugs."""
    from tugdp_sim import closed_loop
    sc = bundled.load('paper')
    run = closed_loop.simulate(sc, duration_s=5.0)
    s = run.series
    check = consequence.from_values(sc)
    for k in range(s['t'].size):
        r = check.check(s['b_hat'][k], float(s['eta_hat'][k][2]), s['available'][k],
                        np.where(s['available'][k], check.tugs.f_max, 0.0))
        assert s['consequence_level'][k] == r.level
        assert s['consequence_margin'][k] == r.margin or (math.isinf(r.margin)
                                                          and math.isinf(s['consequence_margin'][k]))
