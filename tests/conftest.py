"""Shared fixtures. The suite runs inside the environment made by `scripts/tugdp test`.

Markers (pyproject.toml): `system` is set by hand on tests that start ROS processes. `slow`
keeps a test out of the quick selection, `-m "not system and not slow"` (under 30 s in all
on 2 cores): set by hand on tests that take over 30 s and on tests without ROS processes that
take over about 1 s; and here, by pytest_collection_modifyitems, on every test that uses one
of the session fixtures in SLOW_FIXTURES, directly or through another fixture (the first
such test pays for simulating every shared full-length run: one to three minutes on 2
cores), and on the tests named in SLOW_TESTS (modules whose marks are not set in the module)."""
from __future__ import annotations

import os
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
from tugdp_tools.tune import VALIDATION_SEEDS  # noqa: E402  (scripts/ is on the path from here)

# Key: (scenario, seed or None for the scenario's own, oracle).
SHARED_RUNS = [('paper', None, False), *(('paper', s, False) for s in SEEDS),
               *(('paper-feasible', s, False) for s in SEEDS), ('tug-loss', None, False), ('gnss-outage', None, False),
               ('fleet-tolerant-loss', None, False),
               *(('dp-tuned', s, o) for s in VALIDATION_SEEDS for o in (False, True))]


# The session fixtures that simulate the shared runs (or stand on them): a test using any of
# them, even through another fixture (item.fixturenames is the closure), is marked slow.
SLOW_FIXTURES = frozenset({'shared_runs', 'paper_runs', 'feasible_runs'})
# Slow tests of modules whose marks are set here, not in the module (their owners may move
# them there): module file name -> test function names (every parametrization of each). A
# name its module no longer has is a warning, so a rename shows instead of silently joining
# the quick selection.
SLOW_TESTS = {
    'test_capability.py': ('test_lp_equals_linprog_in_every_direction_intact_and_after_each_loss',
                           'test_capability_command_on_every_bundled_scenario',
                           'test_the_installed_tool_writes_only_under_its_out_dir',
                           'test_hold_scenario_puts_the_body_load_into_a_constant_ned_bias',
                           'test_time_domain_holds_below_the_lp_and_not_above'),
    'test_bench.py': ('test_bench_quick_measures_every_key', 'test_the_bench_measures_the_scenes_slowdown'),
    'test_fleet.py': ('test_single_loss_lp_equals_linprog_on_hull_fleets',
                      'test_no_five_tugs_survive_every_single_loss_on_any_geometry',
                      'test_the_bundled_fleet_is_six_tugs_on_the_outline_and_survives_every_loss_by_linprog',
                      'test_fleet_search_command_writes_into_its_out_dir',
                      'test_per_tug_lists_need_one_length'),
}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    modules: dict[str, tuple[Any, tuple[str, ...]]] = {}
    for item in items:
        module = getattr(item, 'module', None)
        name = getattr(getattr(item, 'function', None), '__name__', '')
        listed = SLOW_TESTS.get(item.path.name, ())
        if module is not None and listed:
            modules[module.__name__] = (module, listed)
        if SLOW_FIXTURES & set(getattr(item, 'fixturenames', ())) or name in listed:
            item.add_marker(pytest.mark.slow)
    for module, listed in modules.values():
        for name in listed:
            if not hasattr(module, name):
                config.issue_config_time_warning(pytest.PytestConfigWarning(
                    f'tests/conftest.py SLOW_TESTS names {name}, which {module.__name__} no longer has'), stacklevel=2)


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
