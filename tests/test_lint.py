"""Hygiene inside the suite: ruff over the whole tree, mypy --strict over every module of src/
that imports no rclpy, directly or through another tugdp module (the rule sets and that list
are in pyproject.toml; a test keeps the list equal to what the sources import)."""
from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from conftest import ROOT


def run(*cmd: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', *cmd], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_ruff_is_clean() -> None:
    p = run('ruff', 'check', '--no-cache', 'src', 'scripts', 'scripts/tugdp', 'tests')
    assert p.returncode == 0, p.stdout + p.stderr


ROS = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'geometry_msgs', 'diagnostic_msgs',
       'rosgraph_msgs', 'nav_msgs', 'visualization_msgs', 'tugdp_msgs', 'ament_index_python', 'launch', 'launch_ros'}


def without_rclpy() -> list[str]:
    """Every module of src/ (no __init__) that imports nothing of ROS, nor a tugdp module that does."""
    deps: dict[str, tuple[Path, set[str]]] = {}
    for path in sorted((ROOT / 'src').glob('tugdp_*/tugdp_*/*.py')):
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found |= {node.module} | {f'{node.module}.{a.name}' for a in node.names}
        deps[f'{path.parent.name}.{path.stem}'] = (path, found)

    def uses_ros(name: str, seen: tuple[str, ...] = ()) -> bool:
        return any(d.split('.')[0] in ROS or (d in deps and d not in seen and uses_ros(d, (*seen, name)))
                   for d in deps[name][1])
    return sorted(str(p.relative_to(ROOT)) for name, (p, _) in deps.items()
                  if not name.endswith('__init__') and not uses_ros(name))


def test_mypy_covers_every_module_without_rclpy() -> None:
    config = tomllib.loads((ROOT / 'pyproject.toml').read_text())['tool']['mypy']
    assert sorted(config['files']) == without_rclpy()
    assert 'src/tugdp_sim/tugdp_sim/closed_loop.py' in config['files']  # the check is live


@pytest.mark.slow
def test_mypy_strict_is_clean() -> None:
    p = run('mypy', '--no-incremental', '--cache-dir=/dev/null')
    assert p.returncode == 0, p.stdout + p.stderr
