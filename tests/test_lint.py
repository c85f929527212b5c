"""Hygiene inside the suite: ruff over the whole tree, mypy --strict over every module of src/
(the rule sets and that list are in pyproject.toml; a test keeps the list equal to the tree)."""
from __future__ import annotations

import subprocess
import sys
import tomllib

import pytest
from conftest import ROOT


def run(*cmd: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', *cmd], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_ruff_is_clean() -> None:
    p = run('ruff', 'check', '--no-cache', 'src', 'scripts', 'scripts/tugdp', 'tests')
    assert p.returncode == 0, p.stdout + p.stderr


def modules() -> list[str]:
    """Every module of src/'s packages (no __init__), the node and tool modules included."""
    return sorted(str(p.relative_to(ROOT)) for p in (ROOT / 'src').glob('tugdp_*/tugdp_*/*.py')
                  if p.name != '__init__.py')


def test_mypy_covers_every_module_of_src() -> None:
    config = tomllib.loads((ROOT / 'pyproject.toml').read_text())['tool']['mypy']
    assert config['strict'] is True
    assert sorted(config['files']) == modules()
    assert 'src/tugdp_sim/tugdp_sim/plant_node.py' in config['files']  # the rclpy modules too


@pytest.mark.slow
def test_mypy_strict_is_clean() -> None:
    p = run('mypy', '--no-incremental', '--cache-dir=/dev/null')
    assert p.returncode == 0, p.stdout + p.stderr
