"""Every package is in the ament index and every declared executable is where `ros2 run` looks."""
from __future__ import annotations

import ast
import os
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix, get_packages_with_prefixes
from conftest import ROOT

NODE_PACKAGES = ('tugdp_sim', 'tugdp_observer', 'tugdp_control', 'tugdp_allocation', 'tugdp_tug')
TOOL_PACKAGE = 'tugdp_analysis'
DEV_PACKAGE = 'tugdp_dev'  # the development tools of a checkout (scripts/tugdp's subcommands)
# The installed tools: a user who started the system with `ros2 launch` reads the bag with these
TOOLS = ('summary', 'series', 'plot', 'animate', 'replay', 'recover', 'topics', 'capability', 'live')


def declared_executables(pkg: str) -> list[str]:
    """console_scripts names from the package's setup.py (read, not executed)."""
    tree = ast.parse((ROOT / 'src' / pkg / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    return [ast.literal_eval(e).split('=')[0].strip() for e in value.elts]
    raise AssertionError(f'{pkg}/setup.py declares no console_scripts list')


def test_packages_are_registered_in_the_workspace() -> None:
    found = get_packages_with_prefixes()
    for pkg in (*NODE_PACKAGES, TOOL_PACKAGE, DEV_PACKAGE, 'tugdp_bringup', 'tugdp_core', 'tugdp_ros', 'tugdp_msgs'):
        assert pkg in found, f'{pkg} missing from the ament index'
        assert Path(found[pkg]).resolve().is_relative_to((ROOT / 'install').resolve())


def test_declared_executables_are_where_ros2_run_looks() -> None:
    for pkg in (*NODE_PACKAGES, TOOL_PACKAGE, DEV_PACKAGE):
        prefix = Path(get_package_prefix(pkg))
        for exe in declared_executables(pkg):
            path = prefix / 'lib' / pkg / exe
            assert path.is_file() and os.access(path, os.X_OK), f'{pkg}: {exe} not at {path}'


def test_the_dev_tools_read_their_data_beside_their_installed_modules() -> None:
    """The document templates and the viewer's page and npm manifest ship as tugdp_dev's package
    data: the installed modules read them beside themselves, each equal to its source."""
    import tugdp_dev
    from tugdp_dev import capability_doc, reproduction, viewer
    here = Path(tugdp_dev.__file__).resolve().parent
    assert here.is_relative_to((ROOT / 'install').resolve())
    assert {reproduction.TEMPLATES, capability_doc.TEMPLATES, viewer.DATA} == {here / 'templates', here / 'viewer'}
    source = ROOT / 'src' / DEV_PACKAGE / DEV_PACKAGE
    shipped = sorted([*source.glob('templates/*.j2'), *source.glob('viewer/*')])
    assert len(shipped) >= 5, shipped
    for f in shipped:
        assert (here / f.relative_to(source)).read_bytes() == f.read_bytes(), f


def test_every_node_of_the_graph_is_declared_by_its_package() -> None:
    """setup.py's console_scripts are exactly the executables tugdp_core.graph gives each package
    (and tugdp_sim's `composed`, the whole graph in one process)."""
    from tugdp_core import graph
    for pkg in NODE_PACKAGES:
        wanted = sorted([spec.executable for spec in graph.NODES.values() if spec.package == pkg]
                        + (['composed'] if pkg == 'tugdp_sim' else []))
        assert sorted(declared_executables(pkg)) == wanted, pkg
    assert {spec.package for spec in graph.NODES.values()} <= set(NODE_PACKAGES)


def test_message_types_import_with_fields() -> None:
    from tugdp_msgs.msg import AllocationStatus, Measurement, ObserverState, Reference, ShipState, TugCommand
    assert len(ObserverState().xi_hat) == 6 and len(Reference().eta_d_ddot) == 3
    # per-tug fields are unbounded: any number of tugs, one entry each
    six = TugCommand(force=[0.1] * 6, available=[True] * 6)
    assert len(six.force) == 6 and len(TugCommand().force) == 0 and len(AllocationStatus().saturated_high) == 0
    from tugdp_allocation.allocator import Status
    assert {s.name: s.value for s in Status} == {  # the core's outcomes are the message's constants
        k[len('STATUS_'):]: getattr(AllocationStatus, k) for k in dir(AllocationStatus) if k.startswith('STATUS_')}
    assert Measurement().__slots__ and len(ShipState().eta_w) == 3


@pytest.mark.slow
def test_the_analysis_tools_are_installed_and_answer_help() -> None:
    """Each tool runs from the installed workspace as `ros2 run tugdp_analysis <tool> --help`
    runs it (ros2run executes <prefix>/lib/<pkg>/<exe>), from a folder outside the checkout."""
    import subprocess
    assert sorted(declared_executables(TOOL_PACKAGE)) == sorted(TOOLS)
    prefix = Path(get_package_prefix(TOOL_PACKAGE))
    paths = os.environ.get('PYTHONPATH', '').split(os.pathsep)
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(p for p in paths if p and not p.endswith('scripts'))}
    procs = {tool: subprocess.Popen([str(prefix / 'lib' / TOOL_PACKAGE / tool), '--help'], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, cwd='/', env=env) for tool in TOOLS}
    for tool, p in procs.items():  # all at once: each start costs seconds of imports
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0 and out.startswith('usage: '), (tool, out[-500:], err[-2000:])


@pytest.mark.slow
def test_colcon_test_runs_every_package_unit_test(tmp_path: Path) -> None:
    """`colcon test` runs each package's src/<pkg>/test (a package with tests declares pytest
    in setup.py's tests_require, which colcon's pytest step requires) and `colcon test-result`
    reports every one of them: as many as pytest collects there, none failed."""
    import re
    import subprocess
    import sys
    tested = sorted(p.parent.name for p in (ROOT / 'src').glob('*/test'))
    assert {'tugdp_core', 'tugdp_sim', 'tugdp_allocation', 'tugdp_ros'} <= set(tested)
    for pkg in tested:
        assert "tests_require=['pytest']" in (ROOT / 'src' / pkg / 'setup.py').read_text(), pkg
    collected = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q',
                                *(str(ROOT / 'src' / p / 'test') for p in tested)], cwd=ROOT, capture_output=True,
                               text=True, timeout=120)
    n = int(re.search(r'(\d+)(?: tests?)? (?:collected|selected)', collected.stdout.splitlines()[-1]).group(1))
    env = dict(os.environ)
    run = subprocess.run(['colcon', 'test', '--base-paths', 'src', '--test-result-base', str(tmp_path),
                          '--packages-select', *tested, '--return-code-on-test-failure'], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    result = subprocess.run(['colcon', 'test-result', '--test-result-base', str(tmp_path), '--verbose'], cwd=ROOT,
                            env=env, capture_output=True, text=True, timeout=60)
    summary = re.search(r'Summary: (\d+) tests, (\d+) errors, (\d+) failures', result.stdout)
    assert summary and summary.groups() == (str(n), '0', '0'), result.stdout[-2000:]
    assert {p.parent.name for p in tmp_path.glob('*/pytest.xml')} == set(tested)
