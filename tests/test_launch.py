"""The launch file and what it stands on: installed where `ros2 launch` looks, its arguments,
the installed parameters module (tugdp_sim.launching) it shares with `scripts/tugdp run`, and
every node ending by itself at the end of a run when started alone, as `ros2 run` does.

launch and launch_ros are not installable here: the launch file is parsed with ast, then run
against stand-ins with the signatures of Jazzy's launch 3.4 / launch_ros 0.26 (keyword-only
where theirs are), so a wrong keyword fails here too.
"""
from __future__ import annotations

import ast
import json
import subprocess
import sys
import time
import types
from pathlib import Path
from typing import Any

import pytest
import waits

from tugdp_core import graph, scenario
from tugdp_sim import bundled, launching

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / 'src' / 'tugdp_bringup' / 'launch' / 'berthing.launch.py'
ARGUMENTS = {'scenario', 'seed', 'duration', 'out', 'real_time_factor', 'layout', 'plots', 'live', 'clock'}


def installed_launch_file() -> Path:
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('tugdp_bringup')) / 'launch' / 'berthing.launch.py'


def test_the_launch_file_is_installed_where_ros2_launch_looks() -> None:
    f = installed_launch_file()
    assert f.is_file(), f
    assert f.read_text() == SOURCE.read_text()


def test_the_launch_file_declares_exactly_its_arguments_and_imports_only_the_launch_api() -> None:
    tree = ast.parse(SOURCE.read_text(), str(SOURCE))
    defs = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in defs
    assigned = {t.id: n.value for n in tree.body if isinstance(n, ast.Assign) for t in n.targets
                if isinstance(t, ast.Name)}
    assert set(ast.literal_eval(assigned['ARGUMENTS'])) == ARGUMENTS
    imported = {(n.module, a.name) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
    assert imported == {('launch', 'LaunchDescription'), ('launch.actions', 'DeclareLaunchArgument'),
                        ('launch.actions', 'ExecuteProcess'), ('launch.actions', 'OpaqueFunction'),
                        ('launch.actions', 'RegisterEventHandler'), ('launch.event_handlers', 'OnProcessExit'),
                        ('launch.substitutions', 'LaunchConfiguration'), ('launch_ros.actions', 'Node'),
                        ('launch_ros.substitutions', 'ExecutableInPackage'), ('tugdp_core', 'graph'),
                        ('tugdp_sim', 'launching')}


# -- stand-ins with Jazzy's signatures -------------------------------------------------------------
class LaunchDescription:
    def __init__(self, initial_entities: Any = None, *, deprecated_reason: Any = None) -> None:
        self.entities = list(initial_entities or [])


class DeclareLaunchArgument:
    def __init__(self, name: str, *, default_value: Any = None, description: Any = None, choices: Any = None,
                 **kwargs: Any) -> None:
        assert not kwargs, kwargs
        self.name, self.default_value = name, default_value


class OpaqueFunction:
    def __init__(self, *, function: Any, args: Any = None, kwargs: Any = None, **left_over_kwargs: Any) -> None:
        assert callable(function) and not left_over_kwargs
        self.function = function


class RegisterEventHandler:
    def __init__(self, event_handler: Any, **kwargs: Any) -> None:
        assert not kwargs, kwargs
        self.event_handler = event_handler


class OnProcessExit:
    def __init__(self, *, target_action: Any = None, on_exit: Any, **kwargs: Any) -> None:
        assert not kwargs, kwargs
        self.target_action, self.on_exit = target_action, on_exit


class ExecuteProcess:
    # ExecuteLocal's keywords, which ExecuteProcess passes on
    EXECUTE_LOCAL = frozenset({'shell', 'sigterm_timeout', 'sigkill_timeout', 'emulate_tty', 'output',
                               'output_format', 'cached_output', 'log_cmd', 'on_exit', 'respawn', 'respawn_delay',
                               'respawn_max_retries'})

    def __init__(self, *, cmd: Any, prefix: Any = None, name: Any = None, cwd: Any = None, env: Any = None,
                 additional_env: Any = None, **kwargs: Any) -> None:
        assert set(kwargs) <= self.EXECUTE_LOCAL, kwargs
        self.cmd, self.name = list(cmd), name


class ExecutableInPackage:
    """launch_ros.substitutions.ExecutableInPackage: the executable's path, found as launch_ros
    does (<prefix of the package>/lib/<package>/<executable>)."""

    def __init__(self, executable: Any, package: Any) -> None:
        self.executable, self.package = executable, package

    def perform(self, _context: Any) -> str:
        from ament_index_python.packages import get_package_prefix
        return str(Path(get_package_prefix(self.package)) / 'lib' / self.package / self.executable)


class LaunchConfiguration:
    def __init__(self, variable_name: Any, *, default: Any = None) -> None:
        self.variable_name = variable_name

    def perform(self, context: Any) -> str:
        return str(context.launch_configurations[self.variable_name])


class Node:
    # ExecuteProcess's and ExecuteLocal's keywords, which Node passes on
    EXECUTE_PROCESS = frozenset({'prefix', 'cwd', 'env', 'additional_env', 'shell', 'sigterm_timeout',
                                 'sigkill_timeout', 'emulate_tty', 'output', 'output_format', 'cached_output',
                                 'log_cmd', 'on_exit', 'respawn', 'respawn_delay', 'respawn_max_retries'})

    def __init__(self, *, executable: Any, package: Any = None, name: Any = None, namespace: Any = None,
                 exec_name: Any = None, parameters: Any = None, remappings: Any = None, ros_arguments: Any = None,
                 arguments: Any = None, **kwargs: Any) -> None:
        assert set(kwargs) <= self.EXECUTE_PROCESS, kwargs
        assert parameters is None or isinstance(parameters, list)
        self.package, self.executable, self.name, self.parameters = package, executable, name, parameters
        self.namespace = namespace
        self.arguments = arguments


def load_launch_file(monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    stubs = {'launch': {'LaunchDescription': LaunchDescription},
             'launch.actions': {'DeclareLaunchArgument': DeclareLaunchArgument, 'OpaqueFunction': OpaqueFunction,
                                'RegisterEventHandler': RegisterEventHandler, 'ExecuteProcess': ExecuteProcess},
             'launch.event_handlers': {'OnProcessExit': OnProcessExit},
             'launch.substitutions': {'LaunchConfiguration': LaunchConfiguration},
             'launch_ros': {}, 'launch_ros.actions': {'Node': Node},
             'launch_ros.substitutions': {'ExecutableInPackage': ExecutableInPackage}}
    for name, attrs in stubs.items():
        module = types.ModuleType(name)
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, name, module)
    module = types.ModuleType('berthing_launch')
    exec(compile(installed_launch_file().read_text(), 'berthing.launch.py', 'exec'), module.__dict__)
    return module


def launched(monkeypatch: pytest.MonkeyPatch, **values: str) -> tuple[list[Any], list[Any]]:
    """The launch description's entities, and what its OpaqueFunction returns for `values`."""
    module = load_launch_file(monkeypatch)
    desc = module.generate_launch_description()
    declared = {e.name: e.default_value for e in desc.entities if isinstance(e, DeclareLaunchArgument)}
    assert set(declared) == ARGUMENTS
    opaque = [e for e in desc.entities if isinstance(e, OpaqueFunction)]
    assert len(opaque) == 1
    context = types.SimpleNamespace(launch_configurations={**declared, **values})
    return desc.entities, opaque[0].function(context)


def test_the_launch_file_starts_every_node_of_the_graph_with_the_runs_parameters(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    out = tmp_path / 'run'
    _, actions = launched(monkeypatch, seed='3', duration='12.5', out=str(out), real_time_factor='2')
    nodes = [a for a in actions if isinstance(a, Node)]
    names = graph.start_order(4)  # paper's four tugs, each node tug in namespace /tug_i
    assert [(n.name, n.namespace, n.package, n.executable) for n in nodes] == [
        (graph.ros_node(name), graph.namespace(name), graph.row(name).package, graph.row(name).executable)
        for name in names]
    assert all(n.parameters == [str(out / 'params.yaml')] for n in nodes)
    sc = bundled.load('paper').with_values(run__seed=3, run__duration_s=12.5)
    expected = launching.RunPlan(sc, out, real_time_factor=2.0).parameters()
    import yaml
    assert yaml.safe_load((out / 'params.yaml').read_text()) == expected
    stored = scenario.load_text((out / 'scenario.yaml').read_text(), out / 'scenario.yaml')
    assert scenario.dump(stored) == scenario.dump(sc)
    # every node's exit is watched: non-zero ends the launch (an exception in its event loop)
    # naming it; the recorder's exit 0 starts the summary
    handlers = [a.event_handler for a in actions if isinstance(a, RegisterEventHandler)]
    assert [h.target_action for h in handlers] == nodes
    for h, n in zip(handlers, nodes, strict=True):
        after = h.on_exit(types.SimpleNamespace(returncode=0), None)
        if n.name == graph.RECORDER:
            (summary,) = after
            assert isinstance(summary, ExecuteProcess) and summary.name == 'summary'
            assert summary.cmd[1:] == [str(out / 'bag'), '--out', str(out), '--layout', 'processes']
            assert (summary.cmd[0].package, summary.cmd[0].executable) == ('tugdp_analysis', 'summary')
        else:
            assert after is None
    for h, n, name in zip(handlers, nodes, names, strict=True):
        if graph.tug_of(name):  # a tug that dies is the plant's to survive: the launch goes on
            assert h.on_exit(types.SimpleNamespace(returncode=-9), None) is None
            continue
        if n.name == graph.RECORDER:
            continue
        # each node's death ends the launch naming it; after the first, the others' exits while
        # the launch stops them are its consequence: nothing more is raised
        _, fresh = launched(monkeypatch, seed='3', duration='12.5', out=str(out), real_time_factor='2')
        one = next(a.event_handler for a in fresh if isinstance(a, RegisterEventHandler)
                   and a.event_handler.target_action.name == n.name)
        with pytest.raises(RuntimeError, match=f'node {n.name} exited with code -9'):
            one.on_exit(types.SimpleNamespace(returncode=-9), None)
        assert one.on_exit(types.SimpleNamespace(returncode=-14), None) is None
    first = next(h for h, n in zip(handlers, nodes, strict=True) if n.name == graph.TIME_AUTHORITY)
    with pytest.raises(RuntimeError, match=f'node {graph.TIME_AUTHORITY} exited with code -9'):
        first.on_exit(types.SimpleNamespace(returncode=-9), None)
    # after a node failed, the recorder's clean exit (it finalises the bag on SIGINT) starts no
    # process (the launch is shutting down): summary --failed runs there and then, naming the cause
    recorder = next(h for h, n in zip(handlers, nodes, strict=True) if n.name == graph.RECORDER)
    ran: list[list[str]] = []
    monkeypatch.setattr(subprocess, 'run', lambda cmd, **_kw: ran.append(cmd))
    assert recorder.on_exit(types.SimpleNamespace(returncode=0), None) is None
    (cmd,) = ran
    assert cmd[0].endswith('/lib/tugdp_analysis/summary') and cmd[1:5] == [str(out / 'bag'), '--out', str(out),
                                                                           '--failed']
    assert cmd[5:] == [f'node {graph.TIME_AUTHORITY} exited with code -9']  # the first failure: the cause
    # the recorder itself failing first: its summary too, then the launch ends naming it
    _, fresh = launched(monkeypatch, seed='3', duration='12.5', out=str(out), real_time_factor='2')
    recorder = next(a.event_handler for a in fresh if isinstance(a, RegisterEventHandler)
                    and a.event_handler.target_action.name == graph.RECORDER)
    with pytest.raises(RuntimeError, match=f'node {graph.RECORDER} exited with code -9'):
        recorder.on_exit(types.SimpleNamespace(returncode=-9), None)
    assert len(ran) == 2 and ran[1][5:] == [f'node {graph.RECORDER} exited with code -9']


def test_the_composed_layout_starts_one_process_for_the_whole_graph(monkeypatch: pytest.MonkeyPatch,
                                                                    tmp_path: Path) -> None:
    out = tmp_path / 'run'
    _, actions = launched(monkeypatch, duration='12.5', out=str(out), layout='composed')
    (node,) = [a for a in actions if isinstance(a, Node)]
    assert (node.package, node.executable, node.name) == ('tugdp_sim', 'composed', None)  # each node keeps its name
    assert node.parameters == [str(out / 'params.yaml')] and node.arguments == ['--reports', str(out / 'logs')]
    from ament_index_python.packages import get_package_prefix
    assert (Path(get_package_prefix('tugdp_sim')) / 'lib' / 'tugdp_sim' / 'composed').is_file()
    (handler,) = [a.event_handler for a in actions if isinstance(a, RegisterEventHandler)]
    (summary,) = handler.on_exit(types.SimpleNamespace(returncode=0), None)
    assert summary.cmd[-2:] == ['--layout', 'composed']
    with pytest.raises(RuntimeError, match='node composed exited with code 1'):
        handler.on_exit(types.SimpleNamespace(returncode=1), None)
    with pytest.raises(ValueError, match="launch argument layout: 'hosts'"):
        launched(monkeypatch, out=str(tmp_path / 'other'), layout='hosts')


def test_the_live_argument_starts_the_live_view_first_and_paces_the_run(monkeypatch: pytest.MonkeyPatch,
                                                                       tmp_path: Path) -> None:
    """live:=PORT starts tugdp_analysis's live node before the graph's, with the port and the
    fleet (six tugs here); the run is paced at x1 unless real_time_factor says otherwise;
    live:=0 (the default) starts none; a bad port is named."""
    import yaml
    out = tmp_path / 'run'
    _, actions = launched(monkeypatch, duration='2', out=str(out), live='8765', scenario='fleet-tolerant')
    nodes = [a for a in actions if isinstance(a, Node)]
    assert (nodes[0].package, nodes[0].executable, nodes[0].name) == ('tugdp_analysis', 'live', 'live')
    assert nodes[0].parameters == [{'port': 8765, 'tugs': 6}]
    assert [n.name for n in nodes[1:]] == [graph.ros_node(name) for name in graph.start_order(6)]
    assert not any(isinstance(a, RegisterEventHandler) and a.event_handler.target_action is nodes[0] for a in actions)
    pacing = yaml.safe_load((out / 'params.yaml').read_text())[graph.TIME_AUTHORITY]['ros__parameters']
    assert pacing['real_time_factor'] == 1.0
    _, actions = launched(monkeypatch, duration='2', out=str(tmp_path / 'unpaced'), live='8765', real_time_factor='0')
    pacing = yaml.safe_load((tmp_path / 'unpaced' / 'params.yaml').read_text())[graph.TIME_AUTHORITY]
    assert pacing['ros__parameters']['real_time_factor'] == 0.0
    _, actions = launched(monkeypatch, duration='2', out=str(tmp_path / 'off'))
    assert all(n.executable != 'live' for n in actions if isinstance(n, Node))
    with pytest.raises(ValueError, match="launch argument live: '80x'"):
        launched(monkeypatch, out=str(tmp_path / 'bad'), live='80x')


@pytest.mark.slow
def test_the_launch_files_summary_writes_summary_json_and_the_table(monkeypatch: pytest.MonkeyPatch,
                                                                     tmp_path: Path) -> None:
    """What the launch runs once the recorder has exited 0, run for real on a run's folder
    (the golden bag copied in): the installed `summary` executable of tugdp_analysis writes
    summary.json, equal to the one `scripts/tugdp run` wrote, and prints the closing table;
    plots:=false leaves out the figures."""
    import shutil
    golden = ROOT / 'tests' / 'data' / 'golden'
    out = tmp_path / 'run'
    _, actions = launched(monkeypatch, duration='1', out=str(out), plots='false')
    shutil.copytree(golden / 'bag', out / 'bag')
    recorder = next(a.event_handler for a in actions if isinstance(a, RegisterEventHandler)
                    and a.event_handler.target_action.name == graph.RECORDER)
    (summary,) = recorder.on_exit(types.SimpleNamespace(returncode=0), None)
    cmd = [c.perform(None) if isinstance(c, ExecutableInPackage) else c for c in summary.cmd]
    assert cmd[-1] == '--no-plots'
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    written = json.loads((out / 'summary.json').read_text())
    stored = json.loads((golden / 'summary.json').read_text())
    # where the bag is and the state of its file are not the run's
    assert {k: v for k, v in written.items() if k not in ('bag', 'bag_state')} == \
        {k: v for k, v in stored.items() if k not in ('bag', 'bag_state')}
    assert r.stdout.splitlines()[0] == 'tugdp run: paper, seed 20120927, nodes (processes)'
    assert r.stdout.splitlines()[-1].endswith('no figures') and not (out / 'plots').exists()
    with pytest.raises(ValueError, match="launch argument plots: 'maybe'"):
        launched(monkeypatch, out=str(tmp_path / 'other'), plots='maybe')


def test_the_launch_files_defaults_are_the_scenarios(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.chdir(tmp_path)
    launched(monkeypatch)
    (run,) = (tmp_path / 'runs').iterdir()
    params = launching.parameters(bundled.load('paper'), int(bundled.load('paper')['run.seed']), {})
    import yaml
    got = yaml.safe_load((run / 'params.yaml').read_text())
    assert got['plant']['ros__parameters']['run'] == params['plant']['ros__parameters']['run']
    assert got['plant']['ros__parameters']['real_time_factor'] == 0.0


@pytest.mark.parametrize('values,match', [({'seed': 'x'}, 'launch argument seed'),
                                          ({'duration': 'long'}, 'launch argument duration'),
                                          ({'real_time_factor': '-1'}, 'launch argument real_time_factor'),
                                          ({'layout': 'hosts'}, 'launch argument layout'),
                                          ({'clock': 'sundial'}, 'launch argument clock'),
                                          ({'clock': 'wall', 'real_time_factor': '0'},
                                           'launch argument real_time_factor'),
                                          ({'scenario': 'no_such_scenario'}, 'no_such_scenario')])
def test_a_bad_launch_argument_is_named(tmp_path: Path, values: dict[str, str], match: str) -> None:
    args = {'scenario_name': 'paper', 'out': str(tmp_path / 'run'), **values}
    if 'scenario' in args:
        args['scenario_name'] = args.pop('scenario')
    with pytest.raises(ValueError, match=match):
        launching.from_arguments(**args)


def test_the_launch_file_and_tugdp_run_write_the_same_files(monkeypatch: pytest.MonkeyPatch,
                                                            tmp_path: Path) -> None:
    """scripts/tugdp run's files (its launcher stopped before any node starts), then the
    launch file's for the same run: byte for byte the same."""
    from tugdp_dev import run
    from tugdp_ros import launcher

    def no_nodes(*_args: Any, **_kwargs: Any) -> dict[str, Any]:
        raise launcher.LaunchError('stopped by the test')

    monkeypatch.setattr(launcher, 'run_nodes', no_nodes)
    out = tmp_path / 'run'
    assert run.main(['--seed', '5', '--duration', '30', '--out', str(out), '--real-time-factor', '4']) == 1
    by_run = {f: (out / f).read_text() for f in ('params.yaml', 'scenario.yaml')}
    for f in by_run:
        (out / f).unlink()
    launching.from_arguments('paper', seed='5', duration='30', out=str(out), real_time_factor='4')
    assert {f: (out / f).read_text() for f in by_run} == by_run
    # and off the lockstep: clock:=wall is --clock wall, x1 by default in both
    for f in by_run:
        (out / f).unlink()
    assert run.main(['--seed', '5', '--duration', '30', '--out', str(out), '--clock', 'wall']) == 1
    by_run = {f: (out / f).read_text() for f in by_run}
    for f in by_run:
        (out / f).unlink()
    launching.from_arguments('paper', seed='5', duration='30', out=str(out), clock='wall')
    assert {f: (out / f).read_text() for f in by_run} == by_run
    assert 'real_time_factor: 1.0' in by_run['params.yaml'] and 'clock: wall' in by_run['params.yaml']


def test_the_end_of_run_table_reads_summary_json() -> None:
    from tugdp_analysis import summary
    result = json.loads((ROOT / 'docs' / 'data' / 'default_run_summary.json').read_text())
    result.update(final_position_error_m=0.0125, final_heading_error_deg=0.25, tug_saturation_fraction=0.5,
                  thrust_rate_rms_n_per_s=[0.1, 0.3, 0.2, 0.1], thrust_hf_share=[0.5, 0.25, 0.75, 0.125],
                  real_time_factor=30.0, wall_time_s=50.0, sim_duration_s=1500.0)
    text = summary.table(result, Path('runs/x'), Path('runs/x/bag'), 5)
    lines = {line.split('  ')[1]: line for line in text.splitlines()[1:-1]}
    pos = lines['final position error']
    assert '0.0125 m' in pos and '<= 0.02 m' in pos and pos.endswith('pass')
    assert '0.250 deg' in lines['final heading error'] and lines['final heading error'].endswith('FAIL')
    assert '50.0% of the steps' in lines['max tug thrust']
    assert '0.300 N/s' in lines['thrust rate RMS, largest'] and 'tug 2' in lines['thrust rate RMS, largest']
    assert '75.0 %' in lines['thrust HF share, largest'] and 'tug 3' in lines['thrust HF share, largest']
    assert 'x30.0' in lines['real-time factor']
    assert text.splitlines()[-1] == '  files: runs/x/summary.json (every metric), runs/x/bag, 5 figures in runs/x/plots'
    assert len(text.splitlines()) == 9  # at a glance
    short = summary.table({**result, 'thrust_rate_rms_n_per_s': None, 'thrust_hf_share': [None] * 4}, Path('r'),
                      Path('r/bag'), 0)
    assert short.count('run too short') == 2 and short.endswith('r/bag, no figures')


def work_code(code: int, report: Path) -> int:
    """A node's exit code as the launcher judges it: a teardown that hung after the node's work
    was done (its report says exit 0), ended by its watchdog, counts as 0 (tugdp_ros.lifecycle)."""
    from tugdp_ros.launcher import read_report
    from tugdp_ros.lifecycle import TEARDOWN_HUNG
    if code == TEARDOWN_HUNG and (read_report(report) or {}).get('exit_code') == 0:
        print(f'{report.stem}: rclpy teardown hung after its work, ended by its watchdog')
        return 0
    return code


def run_alone(out: Path, duration_s: float, recorder: tuple[str, ...] = ()) -> dict[str, tuple[int, float]]:
    """Every node by its installed executable with the run's params file; each one's exit code
    and wall time (s) from the plant's exit to its own."""
    from ament_index_python.packages import get_package_prefix
    params = launching.from_arguments('paper', seed='7', duration=str(duration_s), out=str(out)).params_file
    logs = out / 'logs'
    logs.mkdir()
    procs: dict[str, subprocess.Popen[bytes]] = {}
    try:
        for name in graph.start_order(4):
            spec = graph.row(name)
            exe = Path(get_package_prefix(spec.package)) / 'lib' / spec.package / spec.executable
            extra = recorder if name == graph.RECORDER else ()
            ns = ('-r', f'__ns:={graph.namespace(name)}') if graph.tug_of(name) else ()  # ros2 run tugdp_tug tug ..
            with (logs / f'{name}.log').open('wb') as log:
                procs[name] = subprocess.Popen([str(exe), '--ros-args', *ns, '--params-file', str(params), '-p',
                                                f'report_file:={logs / name}.json', *extra], stdout=log, stderr=log)
        procs['plant'].wait(timeout=120)
        t_plant = time.monotonic()
        ended = {name: (work_code(code, logs / f'{name}.json'), round(t - t_plant, 2))
                 for name, (code, t) in waits.exits(procs, 60.0).items()}
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
    return ended


@pytest.mark.system
def test_every_node_started_alone_ends_by_itself_and_the_bag_is_complete(tmp_path: Path) -> None:
    """Each node by its installed executable with the run's params file (`ros2 run pkg exe
    --ros-args --params-file params.yaml`), no launcher: all exit 0 by themselves once the
    plant has run its last step, and the bag holds every step and every node's exit."""
    from rosbags.highlevel import AnyReader
    out = tmp_path / 'run'
    ended = run_alone(out, 20.0)
    logs = out / 'logs'
    procs = graph.start_order(4)
    print('exit code and wall s after the plant exited:', ended)
    assert {n: c for n, (c, _) in ended.items()} == dict.fromkeys(procs, 0), \
        {n: (logs / f'{n}.log').read_text()[-2000:] for n in procs if ended.get(n, (1,))[0]}
    for name in procs:
        assert json.loads((logs / f'{name}.json').read_text())['exit_code'] == 0
    steps = 201
    with AnyReader([out / 'bag']) as reader:
        counts: dict[str, int] = {}
        exits = set()
        for conn, _, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == '/system/exit':
                exits.add(reader.deserialize(raw, conn.msgtype).node)
    assert counts['/ship/state'] == counts['/clock'] == counts['/tugs/command'] == steps, counts
    assert exits == set(procs) and counts['/system/exit'] == len(procs)
    assert counts['/system/outcome'] == 1
    assert all(counts[f'/tug_{i}/report'] == steps - 1 for i in range(1, 5)), counts  # steps 0..N-1


@pytest.mark.system
def test_the_recorder_ends_within_its_timeout_naming_a_node_that_never_exited(tmp_path: Path) -> None:
    out = tmp_path / 'run'
    expected = ', '.join(["'ghost'", *(f"'{n}'" for n in graph.start_order(4))])
    ended = run_alone(out, 2.0, ('-p', f'expected_nodes:=[{expected}]', '-p', 'exit_timeout_s:=1.0'))
    # its timeout runs from the outcome's arrival, and the plant exits a varying time after
    # sending it (its own acknowledgements, its teardown): the recorder ends after the plant
    assert ended[graph.RECORDER][0] == 1 and 0.0 < ended[graph.RECORDER][1] < 10.0, ended
    assert all(c == 0 for n, (c, _) in ended.items() if n != graph.RECORDER), ended
    assert 'no exit counts from ghost within 1 s' in (out / 'logs' / 'recorder.log').read_text()
    from rosbags.highlevel import AnyReader
    with AnyReader([out / 'bag']) as reader:  # finalised all the same
        assert sum(1 for _ in reader.messages()) > 0
