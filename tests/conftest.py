"""Shared fixtures. The suite runs inside the environment made by `scripts/tugdp test`.

Markers (pyproject.toml): `system` is set by hand on tests that start ROS processes. `slow`
keeps a test out of the quick selection, `-m "not system and not slow"` (under 30 s in all
on 2 cores): set by hand on tests that take over 30 s and on tests without ROS processes that
take over about 1 s; and here, by pytest_collection_modifyitems, on every test that uses one
of the session fixtures in SLOW_FIXTURES, directly or through another fixture (the first
such test pays for simulating every shared full-length run: one to three minutes on 2
cores). `heavy` and `viewer` tests run only when the -m expression names their marker: a -m
given on the command line replaces the default one of pyproject.toml, so without the hook
below `-m "not system and not slow"` would open the real viewer."""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'scripts'))


def pytest_configure(config: pytest.Config) -> None:
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST' or 'ROS_DOMAIN_ID' not in os.environ:
        pytest.exit('run the tests through `scripts/tugdp test` (DDS must be confined to '
                    'loopback with a domain id of its own)', returncode=2)


@pytest.fixture
def ros_env() -> dict[str, str]:
    """The environment for child processes: this run's (loopback, own domain id)."""
    return dict(os.environ)


SEEDS = (1, 2, 3)


def _simulate(job: tuple[str, int | None, bool]) -> Any:  # a Run, built in a worker process
    from tugdp_sim import bundled, closed_loop
    name, seed, oracle = job
    return closed_loop.simulate(bundled.load(name), seed=seed, oracle=oracle)


# The full 1500 s in-process runs several tests share, simulated once, on both cores.
from tugdp_dev.tune import VALIDATION_SEEDS  # noqa: E402  (scripts/ is on the path from here)

# Key: (scenario, seed or None for the scenario's own, oracle).
SHARED_RUNS = [('paper', None, False), *(('paper', s, False) for s in SEEDS),
               *(('paper-feasible', s, False) for s in SEEDS), ('tug-loss', None, False), ('gnss-outage', None, False),
               ('fleet-tolerant-loss', None, False),
               *(('dp-tuned', s, o) for s in VALIDATION_SEEDS for o in (False, True))]


# The session fixtures that simulate the shared runs (or stand on them): a test using any of
# them, even through another fixture (item.fixturenames is the closure), is marked slow.
SLOW_FIXTURES = frozenset({'shared_runs', 'paper_runs', 'feasible_runs'})
# Markers whose tests run only when asked for by name in -m.
OPT_IN = ('heavy', 'viewer')


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if SLOW_FIXTURES & set(getattr(item, 'fixturenames', ())):
            item.add_marker(pytest.mark.slow)
    named = set(re.findall(r'\w+', config.getoption('markexpr') or ''))
    left_out = [m for m in OPT_IN if m not in named]
    kept = [i for i in items if not any(i.get_closest_marker(m) for m in left_out)]
    if len(kept) < len(items):
        config.hook.pytest_deselected(items=[i for i in items if i not in kept])
        items[:] = kept


@pytest.fixture(scope='session')
def shared_runs() -> dict:
    from multiprocessing import get_context
    with get_context('fork').Pool(2) as pool:
        return dict(zip(SHARED_RUNS, pool.map(_simulate, SHARED_RUNS), strict=True))


@pytest.fixture(scope='session')
def paper_runs(shared_runs: dict) -> list:
    """The full 1500 s `paper` run for three seeds (shared by several tests)."""
    return [shared_runs[('paper', s, False)] for s in SEEDS]


@pytest.fixture(scope='session')
def feasible_runs(shared_runs: dict) -> list:
    return [shared_runs[('paper-feasible', s, False)] for s in SEEDS]
