"""Tug geometry validation, attainable set, and the OSQP allocator against lsq_linear."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog, lsq_linear

from tugdp_allocation import allocator as alloc_mod
from tugdp_allocation.allocator import Allocator
from tugdp_core.tugs import TugConfig, attainable_extremes, max_along

d = math.radians
PAPER = dict(contact_x=[-0.7, -0.7, 0.7, 0.7], contact_y=[-0.2, 0.2, -0.2, 0.2],
             push_angle=[d(45), d(-45), d(135), d(-135)], f_max=[0.5] * 4)


def tugs(**change) -> TugConfig:
    kw = {k: np.array(v, dtype=float) for k, v in {**PAPER, **change}.items()}
    return TugConfig(**kw)


def test_B_columns_follow_eq_6() -> None:
    t = tugs()
    for i in range(4):
        a, lx, ly = PAPER['push_angle'][i], PAPER['contact_x'][i], PAPER['contact_y'][i]
        assert np.allclose(t.B[:, i], [math.cos(a), math.sin(a), -ly * math.cos(a) + lx * math.sin(a)])


@pytest.mark.parametrize('change, message', [
    (dict(f_max=[0.5, 0.5, 0.5]), 'one entry per tug'),
    (dict(f_max=[0.5, 0.0, 0.5, 0.5]), 'f_max'),
    (dict(push_angle=[d(45), d(45), d(135), d(-135)]), 'tug 2.*out of the hull'),
    (dict(contact_x=[-0.7, -0.7, 0.0, 0.7], contact_y=[-0.2, 0.2, 0.0, 0.2]), 'tug 3.*centre'),
    (dict(push_angle=[d(90), d(-90), d(90), d(-90)], contact_x=[-0.7, -0.7, 0.7, 0.7]), 'rank'),
    (dict(push_angle=[d(30), d(-30), d(60), d(-60)]), 'positively span'),
    (dict(contact_x=[[-0.7, -0.7, 0.7, 0.7]]), 'contact_x'),
    (dict(push_angle=[d(45), math.nan, d(135), d(-135)]), 'push_angle'),
])
def test_bad_geometry_is_named(change: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tugs(**change)


def _lp_max(t: TugConfig, c: np.ndarray, A_eq: np.ndarray, b_eq: np.ndarray) -> float:
    res = linprog(-c, A_eq=A_eq, b_eq=b_eq, bounds=list(zip(np.zeros(t.n), t.f_max, strict=True)), method='highs')
    assert res.status == 0
    return -res.fun


def test_attainable_extremes_match_linprog() -> None:
    t = tugs()
    ext = attainable_extremes(t)
    B = t.B
    for j in range(3):
        others = [i for i in range(3) if i != j]
        assert math.isclose(ext.positive[j], _lp_max(t, B[j], B[others], np.zeros(2)), abs_tol=1e-9)
        assert math.isclose(ext.negative[j], -_lp_max(t, -B[j], B[others], np.zeros(2)), abs_tol=1e-9)
    assert np.allclose(ext.positive, [math.sqrt(0.5), math.sqrt(0.5), 0.5 * math.sqrt(0.5)])


def test_max_along_matches_linprog() -> None:
    t = tugs()
    rng = np.random.default_rng(3)
    for _ in range(20):
        c = rng.normal(size=3)
        # variables (f, U): max U s.t. B f - U c = 0
        A_eq = np.hstack([t.B, -c[:, None]])
        res = linprog(np.r_[np.zeros(4), -1.0], A_eq=A_eq, b_eq=np.zeros(3),
                      bounds=[*zip(np.zeros(4), t.f_max, strict=True), (0, None)], method='highs')
        assert math.isclose(max_along(t, c), -res.fun, rel_tol=1e-7, abs_tol=1e-12)


def _reference(a: Allocator, tau: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, float]:
    Wh = np.linalg.cholesky(a.W).T
    A = np.vstack([Wh @ a.B, math.sqrt(a.eps) * np.eye(a.tugs.n)])
    b = np.concatenate([Wh @ tau, math.sqrt(a.eps) * np.full(a.tugs.n, a.preload)])
    free = upper > 0
    res = lsq_linear(A[:, free], b, bounds=(np.zeros(free.sum()), upper[free]), tol=1e-14, method='bvls')
    f = np.zeros(a.tugs.n)
    f[free] = res.x
    return f, a.cost(f, tau)


@pytest.mark.slow
def test_allocator_matches_bounded_least_squares_on_1000_demands() -> None:
    t = tugs()
    a = Allocator(t)
    rng = np.random.default_rng(42)
    n_sat = 0
    for k in range(1000):
        tau = rng.normal(size=3) * rng.choice([0.1, 0.4, 1.5])
        avail = np.ones(4, dtype=bool)
        if k % 4 == 0:
            avail[rng.integers(4)] = False
        res = a.allocate(tau, np.where(avail, t.f_max, 0.0))
        upper = np.where(avail, t.f_max, 0.0)
        assert res.status == alloc_mod.Status.SOLVED, res.status_text
        assert np.all(res.f >= 0.0) and np.all(res.f <= upper)  # exactly, no tolerance
        assert np.all(res.f[~avail] == 0.0)
        _, ref_cost = _reference(a, tau, upper)
        got = a.cost(res.f, tau)
        assert got <= ref_cost * (1 + 1e-4) + 1e-12, (k, got, ref_cost)
        assert np.allclose(res.tau_achieved, t.B @ res.f) and np.allclose(res.residual, tau - t.B @ res.f)
        n_sat += bool(res.saturated_high.any())
    assert 100 < n_sat < 900  # the sample really covers both saturated and free demands


def test_nan_demand_gives_safe_zero_output() -> None:
    a = Allocator(tugs())
    res = a.allocate(np.array([math.nan, 0.1, 0.0]))
    assert res.status == alloc_mod.Status.INVALID_INPUT_SAFE_OUTPUT
    assert np.all(res.f == 0.0) and np.all(np.isfinite(res.tau_achieved)) and np.all(np.isfinite(res.residual))


@pytest.mark.parametrize('path', ['compiled', 'public'])
def test_solver_failure_gives_safe_zero_output(path: str) -> None:
    a = Allocator(tugs(), max_iter=1)  # OSQP really stops short of a solution
    if path == 'public':
        a._ext = None  # the osqp wrapper's public update()/solve() path
    res = a.allocate(np.array([0.1, 0.1, 0.0]))
    assert res.status == alloc_mod.Status.FAILED_SAFE_OUTPUT and np.all(res.f == 0.0)
    assert 'maximum iterations' in res.status_text


@pytest.mark.parametrize('available', [None, np.array([True, False, True, True])])
def test_compiled_and_public_solver_paths_agree(available) -> None:
    rng = np.random.default_rng(5)
    fast, public = Allocator(tugs()), Allocator(tugs())
    public._ext = None
    f_max = None if available is None else np.where(available, tugs().f_max, 0.0)
    for _ in range(50):
        tau = rng.normal(0.0, 0.3, 3)
        a, b = fast.allocate(tau, f_max), public.allocate(tau, f_max)
        assert a.status == b.status == alloc_mod.Status.SOLVED
        assert np.allclose(a.f, b.f, rtol=0.0, atol=1e-8)


def test_preload_is_the_optimum_of_its_qp() -> None:
    """With a preferred thrust p, the allocation is the bounded least-squares optimum of
    |W^1/2 (B f - tau)|^2 + eps |f - p|^2 (lsq_linear, independently), and a demand the tugs
    can meet with every tug above 0 keeps every tug pushing."""
    t = tugs()
    a = Allocator(t, eps=1e-2, preload=0.05)
    rng = np.random.default_rng(7)
    for _ in range(200):
        tau = rng.normal(size=3) * 0.05
        res = a.allocate(tau)
        _, ref_cost = _reference(a, tau, t.f_max)
        assert a.cost(res.f, tau) <= ref_cost * (1 + 1e-6) + 1e-12
    small = a.allocate(np.array([0.01, 0.0, 0.0]))
    assert np.all(small.f > 0.02), small.f  # no tug leaves the hull for a small demand
    with pytest.raises(ValueError, match='preload'):
        Allocator(t, preload=0.6)


@pytest.mark.slow
def test_vertex_enumeration_is_the_one_at_a_time_enumeration_to_the_last_bit() -> None:
    """The batched vertex enumeration of the capability LPs returns what testing each vertex
    alone in combinations order returns (the first best, bit for bit), and the LP optimum."""
    import itertools

    from tugdp_core import tugs as tugs_mod

    def one_at_a_time(c: np.ndarray, G: np.ndarray, h: np.ndarray) -> tuple[float, np.ndarray]:
        best, arg = -math.inf, np.zeros(c.size)
        for rows in itertools.combinations(range(G.shape[0]), c.size):
            A = G[list(rows)]
            if abs(np.linalg.det(A)) < 1e-12:
                continue
            x = np.linalg.solve(A, h[list(rows)])
            if np.all(G @ x <= h + 1e-9) and c @ x > best:
                best, arg = float(c @ x), x
        return best, arg

    rng = np.random.default_rng(7)
    for _ in range(150):
        d = int(rng.integers(1, 5))
        G = np.vstack([rng.normal(size=(int(rng.integers(d, 11)), d)), np.eye(d), -np.eye(d)])  # bounded
        h = np.concatenate([rng.uniform(0.1, 2.0, size=G.shape[0] - 2 * d), np.full(2 * d, 3.0)])
        c = rng.normal(size=d)
        got, want = tugs_mod._lp_max_by_vertices(c, G, h), one_at_a_time(c, G, h)
        assert got[0] == want[0] and np.array_equal(got[1], want[1])
        lp = linprog(-c, A_ub=G, b_ub=h, bounds=[(None, None)] * d, method='highs')
        assert lp.status == 0 and abs(-lp.fun - got[0]) < 1e-7 * max(1.0, abs(got[0]))


def _saturating_demands(n: int, seed: int) -> list[np.ndarray]:
    """Demands beyond what the tugs can push (every one needs the QP, none the closed form)."""
    rng = np.random.default_rng(seed)
    return [rng.normal(0.0, 1.5, 3) for _ in range(n)]


def test_an_interrupted_solve_passes_sigint_on_and_is_solved_again() -> None:
    """OSQP's status OSQP_SIGINT (its own handler caught a Ctrl-C mid-solve): the allocator
    raises SIGINT again for the process's handler and returns the solve of the same QP."""
    import signal
    a, reference = Allocator(tugs()), Allocator(tugs())
    tau = np.array([1.0, -0.8, 0.3])
    once = iter([(None, int(alloc_mod.osqp.SolverStatus.OSQP_SIGINT), 'interrupted', 3)])
    real = a._solve_once
    a._solve_once = lambda: next(once, None) or real()  # type: ignore[method-assign]
    heard: list[int] = []
    old = signal.signal(signal.SIGINT, lambda signum, _frame: heard.append(signum))
    try:
        got = a.allocate(tau)
    finally:
        signal.signal(signal.SIGINT, old)
    want = reference.allocate(tau)
    assert heard == [signal.SIGINT]
    assert got.status == want.status == alloc_mod.Status.SOLVED and np.array_equal(got.f, want.f)


SENDER = """import os, random, select, sys, time
pid, fd, n = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
rng, lost = random.Random(5), 0
for _ in range(n):
    time.sleep(rng.uniform(0.0005, 0.002))
    os.kill(pid, 2)
    if select.select([fd], [], [], 2.0)[0]:
        os.read(fd, 1)
    else:
        lost += 1
print(lost)
"""


@pytest.mark.slow  # 1000 signals, one at a time: some 3 s
def test_every_sigint_sent_while_allocating_reaches_the_handler() -> None:
    """SIGINTs from another process, each sent once Python's handler heard the last (2 s
    without: lost), while this one allocates demands that all need OSQP: none is lost, also
    those OSQP's handler caught after its last iteration (the solve ends normally, only its
    flag knows; without reading it about 1.5 % were lost here). Such late catches are
    counted: if none happened, nothing was tested."""
    import os
    import signal
    import subprocess
    import sys
    n = 1000
    a = Allocator(tugs())
    flag, real = a._interrupted, a._solve_once
    assert flag is not None, 'this osqp build exports no osqp_is_interrupted'
    last: list[int] = [0]
    late: list[int] = []

    def solve_once():  # type: ignore[no-untyped-def]
        out = real()
        last[0] = out[1]
        return out

    def watched() -> int:
        caught = flag()
        if caught and last[0] != alloc_mod.osqp.SolverStatus.OSQP_SIGINT:
            late.append(caught)
        return caught
    a._solve_once = solve_once  # type: ignore[method-assign]
    a._interrupted = watched
    heard: list[int] = []
    ack_r, ack_w = os.pipe()

    def handler(signum: int, _frame: object) -> None:
        heard.append(signum)
        os.write(ack_w, b'x')
    old = signal.signal(signal.SIGINT, handler)
    sender = subprocess.Popen([sys.executable, '-c', SENDER, str(os.getpid()), str(ack_r), str(n)],
                              pass_fds=(ack_r,), stdout=subprocess.PIPE, text=True)
    try:
        demands = _saturating_demands(500, 12)
        i = 0
        while sender.poll() is None:
            a.allocate(demands[i % len(demands)])
            i += 1
        lost = int(sender.communicate(timeout=10)[0])
    finally:
        if sender.poll() is None:
            sender.kill()
        signal.signal(signal.SIGINT, old)
        os.close(ack_r)
        os.close(ack_w)
    assert lost == 0 and len(heard) == n, f'{lost} of {n} SIGINTs lost'
    assert late, 'no SIGINT landed after a solve\'s last iteration: the flag was not tested'


def test_sigint_during_real_solves_reaches_the_handler_and_no_step_fails() -> None:
    """SIGINT from another process every 0.5 ms while this one allocates: OSQP's handler
    catches the ones that land mid-solve; each of those still reaches Python's handler, and
    every allocation is the uninterrupted one (to the solver's tolerance)."""
    import os
    import signal
    import subprocess
    import sys
    import time
    demands = _saturating_demands(4000, 11)
    a, reference = Allocator(tugs()), Allocator(tugs())
    want = [reference.allocate(t) for t in demands]
    events: list[str] = []
    real = a._solve_once

    def solve_once():  # type: ignore[no-untyped-def]
        out = real()
        events.append('osqp_sigint' if out[1] == alloc_mod.osqp.SolverStatus.OSQP_SIGINT else 'solve')
        return out
    a._solve_once = solve_once  # type: ignore[method-assign]
    old = signal.signal(signal.SIGINT, lambda _signum, _frame: events.append('handler'))
    sender = subprocess.Popen([sys.executable, '-c', 'import os, sys, time\nwhile True:\n'
                               '    os.kill(int(sys.argv[1]), 2)\n    time.sleep(0.0005)', str(os.getpid())])
    try:
        end = time.monotonic() + 30.0
        while 'handler' not in events and time.monotonic() < end:  # the sender is running
            time.sleep(0.01)
        got = []
        for t in demands:
            got.append(a.allocate(t))
            if len(got) == len(demands) and 'osqp_sigint' not in events and time.monotonic() < end:
                demands.append(t)  # until one landed mid-solve (the last demand again)
                want.append(want[-1])
    finally:
        sender.kill()
        sender.wait()
        signal.signal(signal.SIGINT, old)
    caught = [i for i, e in enumerate(events) if e == 'osqp_sigint']
    assert caught, 'no SIGINT landed inside a solve within 30 s: nothing was tested'
    assert all(events[i + 1] == 'handler' for i in caught), 'a SIGINT OSQP caught was lost'
    for g, w in zip(got, want, strict=True):
        assert g.status == w.status == alloc_mod.Status.SOLVED
        assert np.allclose(g.f, w.f, rtol=0.0, atol=1e-7)
