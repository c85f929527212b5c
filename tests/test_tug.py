"""The tug core (tugdp_tug): its loss policy and its radio link against closed forms."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tugdp_tug import build
from tugdp_tug.link import Link, LinkParams
from tugdp_tug.tug import HOLDING, OFF, PUSHING, RAMPING, Tug, TugParams

H = 0.1


def tug(lag: float = 0.0, rate: float = math.inf, hold: float = 1.0, lost: tuple[float, float] = (0.0, 0.0)) -> Tug:
    return Tug(TugParams(tug=1, contact_x=-0.7, contact_y=-0.2, push_angle=math.radians(45.0), f_max=0.5,
                         lag_s=lag, rate_n_per_s=rate, hold_s=hold, contact_lost_s=lost), H)


@pytest.mark.parametrize('hold', [0.0, 0.3, 1.0, 2.5])
def test_a_missing_command_is_held_for_hold_s_then_ramped_down_at_the_rate_limit(hold: float) -> None:
    r, u = 1.0, 0.4
    t = tug(rate=r, hold=hold)
    for k in range(5):
        assert t.step(k, u).state == PUSHING
    f0 = t.f
    assert f0 == pytest.approx(0.4)  # at 1 N/s from 0 it reaches 0.4 N within the 5 periods
    reports = [t.step(5 + j, None) for j in range(200)]
    held = [r_ for r_ in reports if r_.state == HOLDING]
    assert len(held) == round(hold / H)  # exactly hold_s of holding
    assert all(x.force == pytest.approx(f0) and x.available for x in held)
    ramp = [x for x in reports if x.state == RAMPING]
    # at r from f0 to 0: f0 / r seconds, the last period partly
    assert len(ramp) == math.ceil(f0 / (r * H) - 1e-9)
    assert all(not x.available and x.f_max == 0.0 for x in ramp)
    first = ramp[0]
    assert first.force == pytest.approx(f0 - r * H / 2.0)  # mean over a period of linear descent
    rest = reports[len(held) + len(ramp):]
    assert rest and all(x.state == OFF and x.force == 0.0 for x in rest)
    back = t.step(205, 0.2)  # a command comes: it follows again
    assert back.state == PUSHING and back.available and back.received


def test_an_ideal_tug_drops_at_once_after_its_hold_and_a_contact_fault_is_off_whatever_comes() -> None:
    t = tug(hold=0.2)
    assert t.step(0, 0.3).force == 0.3
    assert [t.step(k, None).state for k in (1, 2, 3)] == [HOLDING, HOLDING, OFF]
    c = tug(lost=(1.0, 2.0))
    states = [c.step(k, 0.3) for k in range(25)]
    assert [s.state for s in states[10:20]] == [OFF] * 10 and all(s.force == 0.0 for s in states[10:20])
    assert not states[9].available and states[19].available and states[20].state == PUSHING


def test_a_tug_with_dynamics_follows_its_closed_form_while_pushing() -> None:
    from tugdp_tug.tug import respond_one
    t = tug(lag=1.0, rate=0.1)
    f = 0.0
    for k in range(30):
        f_end, mean = respond_one(f, 0.35, 1.0, 0.1, H)
        assert t.step(k, 0.35).force == mean
        f = f_end


def gilbert(p: float, r: float, n: int, seed: int) -> Link:
    rng = np.random.default_rng(seed)
    return Link(LinkParams(p_good_bad=p, p_bad_good=r, loss_s=(0.0, 1e9)), H, n, rng)


@pytest.mark.parametrize('p, r', [(0.3 / 0.7 * 0.1, 0.1), (0.02, 0.5), (0.05, 0.05)])
def test_the_seeded_losses_have_the_models_stationary_rate_and_mean_burst_length(p: float, r: float) -> None:
    n = 200_000
    link = gilbert(p, r, n, 7)
    lost = link.lost
    rate = LinkParams(p_good_bad=p, p_bad_good=r).loss_rate
    assert rate == pytest.approx(p / (p + r))
    # the chain's samples are correlated: the standard error of the mean grows by (1 + rho)/(1 - rho), rho = 1 - p - r
    rho = 1.0 - p - r
    se = math.sqrt(rate * (1 - rate) / n * (1 + rho) / (1 - rho))
    assert abs(lost.mean() - rate) < 5 * se
    edges = np.diff(np.concatenate([[0], lost.astype(int), [0]]))
    bursts = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    assert bursts.mean() == pytest.approx(1.0 / r, rel=5 / math.sqrt(bursts.size) * 1.5)  # geometric, sd ~ mean


def test_latency_windows_and_outages_deliver_what_they_should() -> None:
    link = Link(LinkParams(latency_steps=3, outage_s=(1.0, 1.5)), H, 40, np.random.default_rng(0))
    got = []
    for k in range(41):
        link.send(k, float(k))
        got.append(link.receive(k))
    assert got[:3] == [None] * 3 and got[3] == 0.0 and got[20] == 17.0
    assert [got[k + 3] for k in range(10, 15)] == [None] * 5 and got[15 + 3] == 15.0  # sent in the outage: lost
    quiet = Link(LinkParams(p_good_bad=0.5, p_bad_good=0.5, loss_s=(1.0, 2.0)), H, 100, np.random.default_rng(1))
    assert not quiet.lost[:10].any() and not quiet.lost[20:].any() and quiet.lost[10:20].any()


def test_links_are_seeded_per_tug_and_the_same_seed_loses_the_same_commands() -> None:
    from tugdp_sim import build as sim_build
    from tugdp_sim import bundled
    sc = bundled.load('tug-link-loss')
    i = next(i for i in range(1, build.count(sc) + 1) if build.link_params(sc, i).p_good_bad > 0)
    a, b = build.link(sc, i), build.link(sc, i)
    assert np.array_equal(a.lost, b.lost) and a.lost.any()
    assert not np.array_equal(a.lost, build.link(sc, i, seed=1).lost)
    assert build.LINK_STREAM not in sim_build.STREAMS.values()


@pytest.mark.parametrize('key, value', [('links.p_good_bad', [1.5]), ('links.latency_steps', [0.5]),
                                        ('tugs.hold_s', [1.0, 1.0])])
def test_bad_link_and_hold_values_are_named(key: str, value: list[float]) -> None:
    from tugdp_core.scenario import ScenarioError
    from tugdp_sim import bundled, closed_loop
    sc = bundled.load('paper')
    with pytest.raises((ValueError, ScenarioError), match=key.split('.')[1]):
        changed = sc.with_values(**{key.replace('.', '__'): value})
        from tugdp_core import scenario
        scenario.validate_cross(changed)
        closed_loop.simulate(changed, duration_s=1.0)


@pytest.mark.slow
@pytest.mark.parametrize('name', ['fleet-tolerant-link-loss', 'fleet-tolerant-silent', 'fleet-tolerant-restart'])
def test_the_six_tug_fleet_berths_through_each_tug_fault(name: str) -> None:
    """In-process, the whole 1500 s run: within 0.02 m and 0.2 deg of B, no tug at f_max, and
    the summary says what the fault did to the faulty tug (tug 1) and to no other."""
    from tugdp_analysis import summary
    from tugdp_core import build as core_build
    from tugdp_core.maths import ssa
    from tugdp_sim import bundled, closed_loop
    sc = bundled.load(name)
    s = closed_loop.simulate(sc).series
    b = core_build.target(sc)
    assert math.hypot(*(s['eta'][-1, :2] - b[:2])) < 0.02
    assert abs(math.degrees(ssa(float(s['eta'][-1, 2] - b[2])))) < 0.2
    assert s['f'].max() < 0.5 - 1e-6
    links = summary.tug_links(s, float(sc['run.control_period_s']))
    assert [x['tug'] for x in links if x['commands_lost']] == [1]
    first = links[0]
    if name.endswith('link-loss'):
        assert first['holding_s'] > 0 and first['lost_from_s'] is None
        lost = ~s['command_received'][1:, 0]
        window = (s['t'][:-1] >= 600.0) & (s['t'][:-1] < 800.0)
        assert not lost[~window].any()
        assert abs(lost[window].mean() - 0.3) < 0.15  # 200 s of a chain whose bursts last 2 s: about 100 bursts
    else:
        assert first['lost_from_s'] == pytest.approx(700.0)
        assert first['back_from_s'] == (pytest.approx(900.0) if name.endswith('restart') else None)
