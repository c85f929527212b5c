"""The dependency rule, read from the sources: tugdp_core at the root (no rclpy, no other
tugdp package); tugdp_ros on the core only; observer, control and allocation siblings on the
core (their node and convert modules also on tugdp_ros and the messages), never on each other;
tugdp_sim on all of them. Every package.xml declares what its package imports."""
from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT

SRC = ROOT / 'src'
PACKAGES = ('tugdp_core', 'tugdp_ros', 'tugdp_observer', 'tugdp_control', 'tugdp_allocation', 'tugdp_sim')
SIBLINGS = ('tugdp_observer', 'tugdp_control', 'tugdp_allocation')
ROS = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'geometry_msgs', 'diagnostic_msgs',
       'rosgraph_msgs', 'nav_msgs', 'visualization_msgs', 'tugdp_msgs'}
# Import name -> the package.xml key that provides it (rosdep keys for the Python libraries).
PROVIDED_BY = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'scipy': 'python3-scipy', 'osqp': 'python3-osqp-pip',
               'mcap': 'python3-mcap-pip'}


def imports(path: Path) -> set[str]:
    """Top-level names a module imports, anywhere in it (local imports too)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name.split('.')[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split('.')[0])
    return out


def modules(pkg: str) -> list[Path]:
    return sorted((SRC / pkg / pkg).glob('*.py'))


def is_ros_glue(path: Path) -> bool:
    """A node module, a package's message conversions, or the composed process hosting the
    nodes (tugdp_sim.composed): the only places a sibling meets ROS."""
    return path.stem.endswith('_node') or path.stem in ('convert', 'composed')


def allowed(pkg: str, path: Path) -> set[str]:
    """tugdp packages and ROS packages the module may import."""
    if pkg == 'tugdp_core':
        return {'tugdp_core'}
    if pkg == 'tugdp_ros':
        return {'tugdp_core', 'tugdp_ros'} | ROS
    if pkg in SIBLINGS:
        return {'tugdp_core', pkg} | ({'tugdp_ros'} | ROS if is_ros_glue(path) else set())
    if pkg == 'tugdp_sim':
        base = {'tugdp_core', *SIBLINGS, 'tugdp_sim'}
        return base | ({'tugdp_ros'} | ROS if is_ros_glue(path) or path.stem == 'bag' else set())
    raise AssertionError(pkg)


def graph_violations() -> list[str]:
    bad = []
    for pkg in PACKAGES:
        for path in modules(pkg):
            ours = {m for m in imports(path) if m.startswith('tugdp_') or m in ROS}
            for m in sorted(ours - allowed(pkg, path)):
                bad.append(f'{path.relative_to(ROOT)} imports {m}')
    return bad


def test_every_package_is_checked() -> None:
    found = {p.parent.name for p in SRC.glob('*/package.xml')} - {'tugdp_msgs'}
    assert found == set(PACKAGES)


def test_import_graph_follows_the_dependency_rule() -> None:
    assert graph_violations() == []


def test_the_rule_catches_a_forbidden_edge(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The check is live: a sibling importing another sibling, and the core importing rclpy, fail."""
    fake = tmp_path / 'src'
    for pkg, text in (('tugdp_control', 'from tugdp_allocation import allocator\n'),
                      ('tugdp_core', 'import rclpy\n')):
        (fake / pkg / pkg).mkdir(parents=True)
        (fake / pkg / pkg / 'bad.py').write_text(text)
    for pkg in PACKAGES:
        (fake / pkg / pkg).mkdir(parents=True, exist_ok=True)
    monkeypatch.setattr(sys.modules[__name__], 'SRC', fake)
    monkeypatch.setattr(sys.modules[__name__], 'ROOT', tmp_path)
    assert graph_violations() == ['src/tugdp_core/tugdp_core/bad.py imports rclpy',
                                  'src/tugdp_control/tugdp_control/bad.py imports tugdp_allocation']


@pytest.mark.parametrize('pkg', PACKAGES)
def test_package_xml_declares_every_import(pkg: str) -> None:
    declared = {e.text for e in ET.parse(SRC / pkg / 'package.xml').getroot()
                if e.tag in ('depend', 'exec_depend')}
    needed: set[str] = set()
    for path in modules(pkg):
        for m in imports(path):
            if m in sys.stdlib_module_names or m == pkg or m == '__future__':
                continue
            needed.add(PROVIDED_BY.get(m, m))
    for path in sorted((SRC / pkg / 'launch').glob('*.launch.py')):  # run by `ros2 launch` (ros2launch)
        needed |= {'ros2launch'} | {PROVIDED_BY.get(m, m) for m in imports(path)
                                    if m not in sys.stdlib_module_names and m != pkg}
    assert needed - declared == set(), f'{pkg}/package.xml misses {sorted(needed - declared)}'
    assert declared - needed == set(), f'{pkg}/package.xml declares what it never imports: {sorted(declared - needed)}'
