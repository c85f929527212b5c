"""The tug core (tugdp_tug): its loss policy and its radio link against closed forms."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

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


# -- the tugs as nodes: one process each, faults played by the launcher ---------------------

ROOT = Path(__file__).resolve().parent.parent


def short(tmp_path: Path, base: str, duration_s: float, **overrides: Any) -> Path:
    """A scenario file of ours extending bundled `base`, shorter, its faults moved early."""
    lines = [f'extends: {base}', 'meta:', f'  name: {{value: short-{base}, source: ours, reason: "a test"}}',
             '  description: {value: "a short run of it", source: ours, reason: "a test"}', 'overrides:',
             f'  run.duration_s: {{value: {duration_s}, source: ours, reason: "short"}}']
    lines += [f'  {k.replace("__", ".")}: {{value: {v}, source: ours, reason: "early"}}' for k, v in overrides.items()]
    f = tmp_path / f'short-{base}.yaml'
    f.write_text('\n'.join(lines) + '\n')
    return f


def run_both(tmp_path: Path, scenario_file: Path) -> tuple[Path, Path]:
    """The scenario across nodes (processes) and in-process; both run folders."""
    nodes, inproc = tmp_path / 'nodes', tmp_path / 'inproc'
    for out, extra in ((nodes, []), (inproc, ['--in-process'])):
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', str(scenario_file), '--no-plots',
                            '--out', str(out), *extra], cwd=ROOT, env=dict(os.environ), text=True, capture_output=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr[-3000:]
    return nodes, inproc


def equal_series(a: Path, b: Path) -> list[str]:
    """Every signal of the two bags equal to the last bit (the names of those that differ)."""
    from tugdp_analysis import bagseries
    sa, sb = bagseries.read_series(a / 'bag')[0], bagseries.read_series(b / 'bag')[0]
    assert set(sa) == set(sb)
    return [k for k in sa if not np.array_equal(sa[k], sb[k], equal_nan=sa[k].dtype.kind == 'f')]


def fleet_events(run: Path) -> list[dict[str, Any]]:
    return json.loads((run / 'summary.json').read_text())['faults'].get('fleet_events', [])


@pytest.mark.system
def test_a_killed_tug_process_is_counted_lost_at_its_step_and_a_restarted_one_rejoins(tmp_path: Path) -> None:
    """fleet-tolerant-restart, shortened: the launcher kills tug_1's process at the step of
    10 s and starts it again at 20 s; the plant counts it lost from step 100 (by liveliness or
    the step deadline), grants its new process from step 200, and the run equals the
    in-process one to the last bit (the fault is on a step; the tugs' cores are the same)."""
    f = short(tmp_path, 'fleet-tolerant-restart', 30.0, faults__kill_s=10.0, faults__restart_s=20.0)
    nodes, inproc = run_both(tmp_path, f)
    assert equal_series(nodes, inproc) == []
    events = fleet_events(nodes)
    assert [(e['tug'], e['event'], round(e['t_s'], 6)) for e in events] == [('tug_1', 'lost', 10.0),
                                                                            ('tug_1', 'rejoined', 20.0)]
    assert events[0]['detected_by'] in ('liveliness', 'deadline') and events[1]['detected_by'] == 'handshake'
    launched = json.loads((nodes / 'logs' / 'launcher.json').read_text())
    assert [k['node'] for k in launched['kills']] == ['tug_1'] and launched['kills'][0]['clock_ns'] == 100 * 10**8
    assert [r['node'] for r in launched['restarts']] == ['tug_1']
    plant = json.loads((nodes / 'logs' / 'plant.json').read_text())
    lost = plant['fleet_events'][0]
    # counted lost after the kill (how soon: the bench's figure, counted_lost_max_s)
    assert lost['step'] == 100 and lost['epoch_s'] > launched['kills'][0]['sent_wall']
    link = json.loads((nodes / 'summary.json').read_text())['faults']['tug_links'][0]
    assert link['lost_from_s'] == pytest.approx(10.0) and link['back_from_s'] == pytest.approx(20.0)
    assert link['lost_detected_by'] == events[0]['detected_by']


@pytest.mark.system
def test_a_silent_tug_is_survived_and_the_radio_link_is_the_same_across_nodes(tmp_path: Path) -> None:
    """tug-silent on the paper's four tugs, shortened, with tug 2's link losing commands in
    bursts meanwhile: tug_1's process killed at 10 s is never back, the recorder ends without
    its exit counts, the run exits 0, and every signal equals the in-process run's."""
    f = short(tmp_path, 'tug-silent', 25.0, faults__kill_s=10.0, links__p_good_bad='[0.0, 0.2, 0.0, 0.0]',
              links__p_bad_good='[1.0, 0.3, 1.0, 1.0]', links__loss_from_s='[5.0]', links__loss_until_s='[20.0]')
    nodes, inproc = run_both(tmp_path, f)
    assert equal_series(nodes, inproc) == []
    assert [(e['tug'], e['event']) for e in fleet_events(nodes)] == [('tug_1', 'lost')]
    from tugdp_analysis import bagseries
    s = bagseries.read_series(nodes / 'bag')[0]
    assert s['lost'][101:, 0].all() and not s['lost'][:101].any() and not s['available'][101:, 0].any()
    assert 20 < (~s['command_received'][:, 1]).sum() < 120  # tug 2's link lost commands in bursts
    recorder = json.loads((nodes / 'logs' / 'recorder.json').read_text())
    assert recorder['exit_code'] == 0 and not (nodes / 'logs' / 'tug_1.json').exists()
