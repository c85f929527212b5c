"""The dependency rule, read from the sources and checked at run time.

Layers, each on those below it only: tugdp_core at the root (no rclpy, no other tugdp
package); tugdp_ros on the core; observer, control and allocation siblings on the core (their
node modules also on tugdp_ros), never on each other; tugdp_sim
on all of them; tugdp_analysis (the installed tools) on everything below; tugdp_bringup (the
launch file) on top; tugdp_dev (the development tools of a checkout) on anything, and nothing
imports it. Beyond src/, only the development tools may import the checkout's own bootstrap
(scripts/tugdp_env, standard library only: chaos reads its domain locks).

An edge is an import statement, or a name that code resolves at run time: every importlib
use in src/, each of which must be listed in RESOLVED with what it can reach (the graph's
node classes and stages are objects, tugdp_sim.launching.NODE_CLASSES and
tugdp_sim.system.STAGES: no string names code). Each package imports only its own
LIBRARIES beyond the standard library, ROS and tugdp (the core: numpy, scipy, yaml, pymap3d). The
package graph of all edges must follow the rule and have no cycle, and so must the graph of
every module of src/ (each import read wherever it is, a function's own too: a lazy import
does not hide a cycle); a subprocess then imports every console entry point under an import
tracer and checks the imports that really happen against the same rule. Every package.xml
declares what its package imports.
"""
from __future__ import annotations

import ast
import configparser
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT

from tugdp_core import graph

SRC = ROOT / 'src'
PACKAGES = ('tugdp_core', 'tugdp_ros', 'tugdp_observer', 'tugdp_control', 'tugdp_allocation', 'tugdp_tug', 'tugdp_sim',
            'tugdp_analysis', 'tugdp_bringup', 'tugdp_dev')
SIBLINGS = ('tugdp_observer', 'tugdp_control', 'tugdp_allocation', 'tugdp_tug')
ROS = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'geometry_msgs', 'diagnostic_msgs',
       'rosgraph_msgs', 'nav_msgs', 'visualization_msgs', 'sensor_msgs', 'tugdp_msgs', 'ament_index_python',
       'rosidl_parser'}
# Import name -> the package.xml key that provides it (rosdep keys for the Python libraries).
PROVIDED_BY = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'scipy': 'python3-scipy', 'osqp': 'python3-osqp-pip',
               'mcap': 'python3-mcap-pip', 'matplotlib': 'python3-matplotlib', 'PIL': 'python3-pil',
               'jinja2': 'python3-jinja2', 'dask': 'python3-distributed', 'websockets': 'python3-websockets',
               'optuna': 'python3-optuna-pip', 'pymap3d': 'python3-pymap3d'}
# The checkout's stdlib-only bootstrap (scripts/tugdp_env): no ROS package, there wherever
# scripts/tugdp runs a development tool
CHECKOUT = {'tugdp_env'}
# What a package needs at run time without importing it: the tools decode the bag's
# tugdp_msgs types by name (tugdp_ros.convert.message_class), and an old bag's std_msgs/String
# handshake (tugdp_ros.legacy)
RUNTIME_NEEDS = {'tugdp_analysis': {'tugdp_msgs', 'std_msgs'}}
# Optional imports, only where a tool offers something extra (each guarded by its module)
# bagseries: decode a bag of another ROS distribution's type store; live: the Foxglove SDK's
# WebSocket server (pip, no rosdep key; the live view says so when it is missing)
OPTIONAL = {'rosbags', 'foxglove'}


# The libraries (beyond the standard library, ROS and tugdp) each package may import: the
# numerical cores stay light, so that they run anywhere NumPy does.
LIBRARIES = {'tugdp_core': {'numpy', 'scipy', 'yaml', 'pymap3d'}, 'tugdp_ros': {'numpy', 'yaml'},
             'tugdp_observer': {'numpy', 'scipy'}, 'tugdp_control': {'numpy', 'scipy'},
             'tugdp_allocation': {'numpy', 'scipy', 'osqp'}, 'tugdp_tug': {'numpy', 'scipy'},
             'tugdp_sim': {'numpy', 'scipy', 'yaml', 'mcap'}, 'tugdp_analysis': set(PROVIDED_BY) | OPTIONAL,
             'tugdp_bringup': set(), 'tugdp_dev': set(PROVIDED_BY) | OPTIONAL}
STDLIB = set(sys.stdlib_module_names) | {'__future__'}


def libraries(names: set[str]) -> set[str]:
    """The names that are neither the standard library, nor ROS, nor tugdp."""
    return names - STDLIB - ours(names)


def interface_packages() -> set[str]:
    return {t.split('/')[0] for t in graph.TYPES.values()}


# Every importlib use in src/: (module, function) -> the top-level packages it can reach.
# A use not listed here fails the test: a run-time edge nobody can see is how cycles hide.
RESOLVED: dict[tuple[str, str], set[str]] = {
    # 'pkg/msg/Type' -> pkg.msg: message packages only (the interface packages of the graph's
    # types and those a recorded bag names)
    ('tugdp_ros.convert', 'message_class'): interface_packages(),
    # a cluster's workers unpickle the sweep's task by its module's name (the module itself)
    ('tugdp_dev.montecarlo', 'main'): {'tugdp_dev'},
    ('tugdp_dev.tune', 'task'): {'tugdp_dev'},
    # --stage NODE=MODULE:CLASS: a stage class named on the command line (the tree's stages are
    # in the siblings and tugdp_sim; a user's own module is outside the tree)
    ('tugdp_dev.montecarlo', 'user_stages'): {*SIBLINGS, 'tugdp_sim'},
}


def imports(path: Path) -> set[str]:
    """Top-level names a module imports, anywhere in it (local imports too)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name.split('.')[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split('.')[0])
    return out


def dynamic_imports(path: Path, module: str) -> dict[tuple[str, str], int]:
    """Each call of importlib.import_module, __import__ or spec_from_file_location in a module,
    in a function (a lambda's: its enclosing function's) or at module level ('<module>'):
    (module, function) -> the line of the call."""
    found: dict[tuple[str, str], int] = {}

    def visit(node: ast.AST, where: str) -> None:
        for child in ast.iter_child_nodes(node):
            inner = child.name if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef) else where
            if isinstance(child, ast.Call):
                f = child.func
                name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ''
                if name in ('import_module', '__import__', 'spec_from_file_location'):
                    found.setdefault((module, where), child.lineno)
            visit(child, inner)
    visit(ast.parse(path.read_text(), str(path)), '<module>')
    return found


def modules(pkg: str) -> list[Path]:
    return sorted((SRC / pkg / pkg).glob('*.py'))


def launch_files(pkg: str) -> list[Path]:
    return sorted((SRC / pkg / 'launch').glob('*.launch.py'))


def is_ros_glue(path: Path) -> bool:
    """A node module, a package's message conversions, the composed process hosting the
    nodes or the module resolving their classes (tugdp_sim.launching), the bag writer, the
    bundled scenarios (found through the ament index): the only places a package below the
    tools meets ROS."""
    return path.stem.endswith('_node') or path.stem in ('convert', 'composed', 'launching', 'bag', 'bundled')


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
        return base | ({'tugdp_ros'} | ROS if is_ros_glue(path) else set())
    if pkg == 'tugdp_analysis':
        return {'tugdp_core', 'tugdp_ros', *SIBLINGS, 'tugdp_sim', 'tugdp_analysis'} | ROS
    if pkg == 'tugdp_bringup':
        return {'tugdp_core', 'tugdp_sim', 'tugdp_bringup'} | ROS | {'launch', 'launch_ros'}
    if pkg == 'tugdp_dev':
        return set(PACKAGES) | ROS | CHECKOUT
    raise AssertionError(pkg)


def ours(names: set[str]) -> set[str]:
    return {m for m in names if m.startswith('tugdp_') or m in ROS | {'launch', 'launch_ros'}}


def edges() -> dict[Path, set[str]]:
    """Every module's edges: what it imports, and what its importlib uses (RESOLVED) reach."""
    out: dict[Path, set[str]] = {}
    for pkg in PACKAGES:
        for path in modules(pkg) + launch_files(pkg):
            found = ours(imports(path))
            for use in dynamic_imports(path, f'{pkg}.{path.stem}'):
                found |= RESOLVED.get(use, {f'<unresolved {use[0]}.{use[1]}>'})
            out[path] = found
    return out


def graph_violations() -> list[str]:
    bad = []
    for path, found in edges().items():
        pkg = path.relative_to(SRC).parts[0]
        for m in sorted(found - allowed(pkg, path)):
            bad.append(f'{path.relative_to(ROOT)} imports {m}')
        for m in sorted(libraries(imports(path)) - LIBRARIES[pkg]):
            bad.append(f'{path.relative_to(ROOT)} imports the library {m}')
    return bad


def cycles(deps: dict[str, set[str]]) -> list[list[str]]:
    """Every cycle of a package graph found by depth-first search (each once, from its first node)."""
    found: list[list[str]] = []
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(n: str, path: list[str]) -> None:
        state[n] = 1
        for m in sorted(deps.get(n, ())):
            if state.get(m) == 1:
                found.append([*path[path.index(m):], m])
            elif m not in state:
                visit(m, [*path, m])
        state[n] = 2

    for n in sorted(deps):
        if n not in state:
            visit(n, [n])
    return found


def package_graph() -> dict[str, set[str]]:
    deps: dict[str, set[str]] = {pkg: set() for pkg in PACKAGES}
    for path, found in edges().items():
        pkg = path.relative_to(SRC).parts[0]
        deps[pkg] |= {m for m in found if m in PACKAGES and m != pkg}
    return deps


def test_every_package_is_checked() -> None:
    found = {p.parent.name for p in SRC.glob('*/package.xml')} - {'tugdp_msgs'}
    assert found == set(PACKAGES)


@pytest.mark.slow
def test_import_graph_follows_the_dependency_rule() -> None:
    assert graph_violations() == []


def test_every_importlib_use_is_resolved_into_edges() -> None:
    """A new importlib use must say here what it can reach, or this fails; a listed one that
    is gone fails too (the table stays true)."""
    uses: dict[tuple[str, str], int] = {}
    for pkg in PACKAGES:
        for path in modules(pkg):
            uses |= dynamic_imports(path, f'{pkg}.{path.stem}')
    assert set(uses) == set(RESOLVED), f'unresolved: {set(uses) - set(RESOLVED)}, gone: {set(RESOLVED) - set(uses)}'


def test_every_row_has_its_node_class_and_every_algorithm_its_stage_as_objects() -> None:
    """Each row of graph.NODES has its node class (launching.NODE_CLASSES, an object: no
    string is resolved to code), defined in `<package>.<executable>_node`, whose main is the
    executable (setup.py) that `ros2 run <package> <executable>` starts. Each row but the
    recorder's has its stage (system.ALL_STAGES, in the graph's order), a pure class whose inputs
    and outputs are its row's topics: what the row reads or publishes beyond them is the
    lockstep's own (the plant's /clock out and the command it waits for)."""
    import importlib

    from tugdp_core.stage import Stage
    from tugdp_sim import launching, system
    assert list(launching.NODE_CLASSES) == list(graph.NODES)
    assert list(system.ALL_STAGES) == [n for n in graph.NODES if n != graph.RECORDER]
    for output, rows in system.OUTPUTS.items():  # each sensors.output's system: its rows of the graph
        assert list(rows) == [n for n in graph.nodes(output) if n != graph.RECORDER], output
    for name, spec in graph.NODES.items():
        cls = launching.NODE_CLASSES[name]
        module = importlib.import_module(f'{spec.package}.{spec.executable}_node')
        assert getattr(module, cls.__name__) is cls and name == cls.NAME, name
        assert f"'{spec.executable} = {module.__name__}:main'" in (SRC / spec.package / 'setup.py').read_text(), name
        if name == graph.RECORDER:
            continue
        stage = system.ALL_STAGES[name]
        assert issubclass(stage, Stage) and name == stage.NAME
        assert set(stage.INPUTS) <= set(spec.reads) and set(stage.OUTPUTS) <= set(spec.publishes), name
        assert set(spec.reads) - set(stage.INPUTS) <= ({graph.TUG_COMMAND} if name == graph.TIME_AUTHORITY else set())
        assert set(spec.publishes) - set(stage.OUTPUTS) <= ({graph.CLOCK} if name == graph.TIME_AUTHORITY else set())
        assert 'rclpy' not in {m.split('.')[0] for m in imports(Path(sys.modules[stage.__module__].__file__))}


@pytest.mark.slow
def test_the_package_graph_has_no_cycle() -> None:
    assert cycles(package_graph()) == []


def module_names() -> dict[str, Path]:
    """Every module of src/'s packages by its dotted name (a package's __init__ by the package's)."""
    return {pkg if path.stem == '__init__' else f'{pkg}.{path.stem}': path for pkg in PACKAGES for path in modules(pkg)}


def module_imports(path: Path, name: str, known: set[str]) -> set[str]:
    """The modules of `known` that module `name` imports, anywhere in it (in a function too):
    `import a.b` reaches a.b; `from a import b` reaches a.b if that is a module, else a (and
    relative imports from the module's own package)."""
    package = name if path.stem == '__init__' else name.rpartition('.')[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                parts = package.split('.')
                base = '.'.join([*parts[:len(parts) - node.level + 1], *([base] if base else [])])
            out.update(f'{base}.{a.name}' if f'{base}.{a.name}' in known else base for a in node.names)
    return out & known


def module_graph() -> dict[str, set[str]]:
    names = module_names()
    return {name: module_imports(path, name, set(names)) for name, path in names.items()}


def test_the_module_graph_has_no_cycle() -> None:
    """No module of src/, the development tools' included, imports one that imports it back,
    directly or through others, wherever the imports are (at the top or in a function)."""
    deps = module_graph()
    assert {'tugdp_dev.bench', 'tugdp_dev.benchrun', 'tugdp_sim.closed_loop'} <= set(deps)
    assert 'tugdp_dev.benchrun' in deps['tugdp_dev.bench_tugs'] and 'tugdp_dev.bench_tugs' in deps['tugdp_dev.bench']
    assert cycles(deps) == []


def test_the_module_graph_sees_a_cycle_through_a_function(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The module graph is live: an import in a function is an edge, as are a dotted and a
    relative import, and a cycle through one is found."""
    fake = tmp_path / 'src'
    for pkg in PACKAGES:
        (fake / pkg / pkg).mkdir(parents=True)
    dev = fake / 'tugdp_dev' / 'tugdp_dev'
    (dev / 'whole.py').write_text('from tugdp_dev import part\n')
    (dev / 'part.py').write_text('def f():\n    from tugdp_dev import whole\n    return whole\n')
    (dev / 'other.py').write_text('from . import part\nimport tugdp_dev.whole\nfrom tugdp_core import nothing\n')
    monkeypatch.setattr(sys.modules[__name__], 'SRC', fake)
    deps = module_graph()
    assert deps['tugdp_dev.other'] == {'tugdp_dev.part', 'tugdp_dev.whole'}
    assert cycles(deps) == [['tugdp_dev.part', 'tugdp_dev.whole', 'tugdp_dev.part']]


def test_the_rule_catches_a_forbidden_edge_and_a_cycle(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The checks are live: a sibling importing another sibling, the core importing rclpy or a
    library beyond its own, a lower package importing a higher one and an importlib use nobody
    resolved (in a function, at module level, in a lambda) all fail, and a cycle is found."""
    fake = tmp_path / 'src'
    for pkg, text in (('tugdp_control', 'from tugdp_allocation import allocator\n'),
                      ('tugdp_core', 'import rclpy\nimport osqp\n'),
                      ('tugdp_ros', 'import importlib\ndef f():\n    return importlib.import_module("tugdp_sim")\n'),
                      ('tugdp_sim', 'from tugdp_analysis import summary\n'),
                      ('tugdp_observer', 'import importlib\nM = importlib.import_module("tugdp_control")\n'
                                         'g = lambda: __import__("tugdp_tug")\n')):
        (fake / pkg / pkg).mkdir(parents=True)
        (fake / pkg / pkg / 'bad.py').write_text(text)
    for pkg in PACKAGES:
        (fake / pkg / pkg).mkdir(parents=True, exist_ok=True)
    monkeypatch.setattr(sys.modules[__name__], 'SRC', fake)
    monkeypatch.setattr(sys.modules[__name__], 'ROOT', tmp_path)
    assert graph_violations() == ['src/tugdp_core/tugdp_core/bad.py imports rclpy',
                                  'src/tugdp_core/tugdp_core/bad.py imports the library osqp',
                                  'src/tugdp_ros/tugdp_ros/bad.py imports <unresolved tugdp_ros.bad.f>',
                                  'src/tugdp_observer/tugdp_observer/bad.py imports <unresolved '
                                  'tugdp_observer.bad.<module>>',
                                  'src/tugdp_control/tugdp_control/bad.py imports tugdp_allocation',
                                  'src/tugdp_sim/tugdp_sim/bad.py imports tugdp_analysis']
    assert cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c', 'a']]
    assert cycles({'a': {'b'}, 'b': set()}) == []


def entry_points() -> dict[str, str]:
    """Every console entry point of src/: 'pkg/exe' -> 'module:function', from setup.py."""
    out = {}
    for pkg in PACKAGES:
        text = (SRC / pkg / 'setup.py').read_text()
        for exe, target in re.findall(r"'([\w-]+) = ([\w.]+:\w+)'", text):
            out[f'{pkg}/{exe}'] = target
    return out


TRACER = r'''
import builtins, importlib, json, sys
seen = set()
real_import, real_import_module = builtins.__import__, importlib.import_module

def note(importer, name):
    if importer and name:
        seen.add((importer, name))

def traced(name, globals=None, locals=None, fromlist=(), level=0):
    if level == 0:
        note((globals or {}).get('__name__', ''), name)
    return real_import(name, globals, locals, fromlist, level)

def traced_module(name, package=None):
    note(sys._getframe(1).f_globals.get('__name__', ''), name)
    return real_import_module(name, package)

builtins.__import__, importlib.import_module = traced, traced_module
for target in json.loads(sys.argv[1]):
    real_import_module(target.split(':')[0])
# what a run resolves when it runs, not when it is imported: every node's keys and class
from tugdp_core import graph
from tugdp_sim import launching
for name in graph.NODES:
    launching.scenario_keys(name)
print(json.dumps(sorted(seen)))
'''


@pytest.mark.slow
def test_the_runtime_import_graph_follows_the_rule() -> None:
    """Import every entry point (and resolve every node's class, as a run does) with
    builtins.__import__ and importlib.import_module traced: each import that really happens,
    importer module to imported module, must be allowed by the same rule."""
    targets = sorted(set(entry_points().values()))
    assert len(targets) >= 16, targets  # the eight nodes, composed and the analysis tools
    r = subprocess.run([sys.executable, '-c', TRACER, json.dumps(targets)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    bad = set()
    seen = [tuple(e) for e in json.loads(r.stdout.splitlines()[-1])]
    for importer, name in seen:
        pkg, top = importer.split('.')[0], name.split('.')[0]
        if pkg not in PACKAGES or top in STDLIB:
            continue
        path = SRC / pkg / pkg / (importer.split('.')[-1] + '.py')
        if top in ours({top}) and top not in allowed(pkg, path):
            bad.add(f'{importer} imports {name}')
        elif top not in ours({top}) and top not in LIBRARIES[pkg]:
            bad.add(f'{importer} imports the library {name}')
    assert sorted(bad) == []
    assert any(i == 'tugdp_sim.launching' and n.startswith('tugdp_observer.') for i, n in seen)  # the tracer sees


@pytest.mark.parametrize('pkg', PACKAGES)
def test_package_xml_declares_every_import(pkg: str) -> None:
    declared = {e.text for e in ET.parse(SRC / pkg / 'package.xml').getroot()
                if e.tag in ('depend', 'exec_depend')}
    needed: set[str] = set(RUNTIME_NEEDS.get(pkg, ()))
    for path in modules(pkg):
        for m in imports(path):
            if m in sys.stdlib_module_names or m == pkg or m == '__future__' or m in OPTIONAL | CHECKOUT:
                continue
            needed.add(PROVIDED_BY.get(m, m))
    for path in launch_files(pkg):  # run by `ros2 launch` (ros2launch), starting the graph's nodes and the summary
        needed |= {'ros2launch', 'tugdp_analysis'} | {spec.package for spec in graph.NODES.values()}
        needed |= {PROVIDED_BY.get(m, m) for m in imports(path) if m not in sys.stdlib_module_names and m != pkg}
    needed.discard(pkg)
    assert needed - declared == set(), f'{pkg}/package.xml misses {sorted(needed - declared)}'
    assert declared - needed == set(), f'{pkg}/package.xml declares what it never imports: {sorted(declared - needed)}'


@pytest.mark.parametrize('pkg', PACKAGES)
def test_executables_install_where_ros2_run_looks(pkg: str) -> None:
    cfg = configparser.ConfigParser()
    cfg.read(SRC / pkg / 'setup.cfg')
    assert cfg['install']['install_scripts'] == f'$base/lib/{pkg}'


def test_the_control_plane_is_typed_and_no_words_travel_in_strings() -> None:
    """Readiness, the tugs' handshake, the gates, the exits, the outcome, the fleet events and
    the progress are tugdp_msgs types; no graph topic is a std_msgs/String, the
    DiagnosticArrays are dp/consequence (data: its values are numbers and tug numbers) and,
    off the lockstep, the watchdogs' /diagnostics, which no node reads (for operators and
    their tools, never a word a node acts on); and no
    module of src/ or scripts/ uses std_msgs' String, or builds KeyValue pairs but the
    consequence's codec. By type, read from the sources: whatever a topic is named."""
    control = (graph.READY, graph.EXIT, graph.OUTCOME, graph.FLEET, graph.PROGRESS)
    assert all(graph.TYPES[t].startswith('tugdp_msgs/msg/') for t in control)
    assert [t for t, x in graph.TOPICS.items() if x.type == 'std_msgs/msg/String'] == []
    diagnostics = [t for t, x in graph.TOPICS.items() if x.type == 'diagnostic_msgs/msg/DiagnosticArray']
    assert diagnostics == [graph.CONSEQUENCE, graph.DIAGNOSTICS]
    assert graph.readers(graph.DIAGNOSTICS, 4) == ()
    key_values = {SRC / 'tugdp_ros' / 'tugdp_ros' / 'codecs.py'}
    found: dict[str, set[str]] = {}
    for path in [*SRC.glob('*/*/*.py'), *(ROOT / 'scripts').rglob('*.py')]:
        if '/test/' in str(path):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names: set[str] = set()
            if isinstance(node, ast.ImportFrom) and node.module in ('std_msgs.msg', 'diagnostic_msgs.msg'):
                names = {f'{node.module}.{a.name}' for a in node.names}
            elif isinstance(node, ast.Attribute) and node.attr in ('String', 'KeyValue'):
                names = {f'?.{node.attr}'}
            bad = {n for n in names if n.endswith('.String') or (n.endswith('.KeyValue') and path not in key_values)}
            if bad:
                found.setdefault(str(path.relative_to(ROOT)), set()).update(bad)
    assert found == {}
