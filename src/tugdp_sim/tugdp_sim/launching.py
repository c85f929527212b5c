"""A run's files from its scenario: every node's parameters (ROS 2 YAML keyed by node name),
scenario.yaml (every value, stored in the bag) and the recorder's settings. One code path
for `scripts/tugdp run`, replay and the installed launch file (tugdp_bringup).

It holds the graph's node classes (NODE_CLASSES, by row of tugdp_core.graph.NODES, as
objects: nothing is resolved from a string): a node's parameters are the scenario keys its
stage and configs declare, and the composed layout hosts those classes. tugdp_sim sits
above every node package, so these imports are allowed.

Files of a run in its output directory: scenario.yaml, params.yaml, bag/ (the recorder's).
"""
from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from tugdp_allocation.allocator_node import AllocatorNode
from tugdp_allocation.consequence_node import ConsequenceNode
from tugdp_control.guidance_node import GuidanceNode
from tugdp_control.smc_node import SmcNode
from tugdp_core import graph, scenario
from tugdp_core.scenario import Scenario
from tugdp_core.spec import SPEC
from tugdp_observer.observer_node import ObserverNode
from tugdp_ros.node import TugdpNode
from tugdp_sim import bundled
from tugdp_sim.plant_node import PlantNode
from tugdp_sim.recorder_node import RecorderNode
from tugdp_sim.sensors_node import SensorsNode
from tugdp_tug import build as tug_build
from tugdp_tug.tug_node import TugNode

MODE = 'nodes'  # the bag's tugdp.mode for a run of the node system


# Each row of the graph by its node class, in the graph's order.
NODE_CLASSES: dict[str, type[TugdpNode]] = {
    'plant': PlantNode, 'sensors': SensorsNode, 'observer': ObserverNode, 'guidance': GuidanceNode, 'smc': SmcNode,
    'allocator': AllocatorNode, 'tug': TugNode, 'consequence': ConsequenceNode, 'recorder': RecorderNode,
}


def node_class(name: str) -> type[TugdpNode]:
    """The TugdpNode class of graph node `name` (tug_i: the fleet row's); KeyError naming it
    if it is none of the graph's."""
    try:
        return NODE_CLASSES[graph.TUG if graph.tug_of(name) else name]
    except KeyError:
        raise KeyError(f'graph node {name!r}: not a node of the graph ({", ".join(NODE_CLASSES)})') from None


def node_names(sc: Scenario) -> tuple[str, ...]:
    """Every node of a run of `sc` by graph name, in start order (a tug_i per tug)."""
    return graph.start_order(tug_build.count(sc))


def scenario_keys(name: str) -> tuple[str, ...]:
    """The scenario keys graph node `name` declares (its class's, TugdpNode.scenario_keys)."""
    return node_class(name).scenario_keys()


def load(name_or_file: str, seed: int | None = None, duration_s: float | None = None) -> Scenario:
    """A bundled scenario by name (or a YAML file), with the seed and duration if given;
    scenario.ScenarioError names what is wrong."""
    sc = bundled.load(name_or_file)
    changes: dict[str, Any] = {}
    if duration_s is not None:
        changes['run__duration_s'] = float(duration_s)
    if seed is not None:
        changes['run__seed'] = int(seed)
    if changes:
        sc = sc.with_values(**changes)
        scenario.validate_cross(sc)
    return sc


def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in flat.items():
        d = out
        *parents, leaf = key.split('.')
        for p in parents:
            d = d.setdefault(p, {})
        d[leaf] = value
    return out


def parameters(sc: Scenario, seed: int, extra: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The parameters file of every node (ROS 2 YAML keyed by node name)."""
    values = {k: sc[k] for k in SPEC}
    values['run.seed'] = int(seed)
    out: dict[str, Any] = {}
    for name in node_names(sc):
        params = {k: SPEC[k].to_param(values[k]) for k in scenario_keys(name)}
        if graph.tug_of(name):
            params['tug'] = graph.tug_of(name)
        params.update(extra.get(name, {}))
        params['use_sim_time'] = graph.row(name).sim_time
        out[graph.params_key(name)] = {'ros__parameters': _nest(params)}
    return out


def custom_data(sc: Scenario, seed: int, mode: str = MODE) -> dict[str, str]:
    """The bag's metadata.yaml custom_data."""
    return {'tugdp.scenario': sc.name, 'tugdp.seed': str(seed), 'tugdp.mode': mode}


def run_options(sc: Scenario, seed: int, bag_dir: Path, scenario_file: Path, deadline_s: float = 2.0,
                real_time_factor: float = 0.0, progress_period_s: float = 0.5) -> dict[str, dict[str, Any]]:
    """The nodes' own options of a run: the plant's pacing and deadline, the recorder's bag."""
    recorded = graph.reads(graph.RECORDER, tug_build.count(sc))
    return {
        graph.TIME_AUTHORITY: {'command_deadline_s': float(deadline_s), 'real_time_factor': float(real_time_factor),
                               'progress_period_s': float(progress_period_s)},
        graph.RECORDER: {'output': str(bag_dir), 'topics': list(recorded),
                         'types': [graph.type_of(t) for t in recorded],
                         'expected_nodes': list(node_names(sc)),
                         'custom_data': [f'{k}={v}' for k, v in custom_data(sc, seed).items()],
                         'attachments': [str(scenario_file)]},
    }


def write_scenario(path: Path, sc: Scenario, seed: int) -> None:
    path.write_text(f'# Every value of this run (scenario {sc.name}, seed {seed})\n' + scenario.dump(sc))


def write_parameters(path: Path, params: dict[str, Any]) -> None:
    path.write_text('# Parameters of every tugdp node for this run: ros2 run <pkg> <exe> --ros-args --params-file '
                    f'{path.name}\n' + yaml.safe_dump(params, sort_keys=False, width=120))


def prepare(out: Path, sc: Scenario, deadline_s: float = 2.0, real_time_factor: float = 0.0,
            progress_period_s: float = 0.5) -> Path:
    """Write out/scenario.yaml and out/params.yaml of a run recording to out/bag; the params
    file's path. ValueError if out/bag exists (a bag is never overwritten)."""
    out = Path(out)
    if (out / 'bag').exists():
        raise ValueError(f'{out / "bag"} exists; choose a new output directory')
    out.mkdir(parents=True, exist_ok=True)
    seed = int(sc['run.seed'])
    write_scenario(out / 'scenario.yaml', sc, seed)
    params_file = out / 'params.yaml'
    write_parameters(params_file, parameters(sc, seed, run_options(
        sc, seed, out / 'bag', out / 'scenario.yaml', deadline_s, real_time_factor, progress_period_s)))
    return params_file


def default_out() -> Path:
    """runs/<UTC time>, as `scripts/tugdp run` names a run."""
    return Path('runs') / datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')


def from_arguments(scenario_name: str, seed: str = '', duration: str = '', out: str = '',
                   real_time_factor: str = '0') -> Path:
    """The launch file's arguments (strings; '' = the scenario's seed and duration, out
    runs/<UTC time>) to a prepared run; its params file. ValueError (a ScenarioError too)
    names the argument that is wrong."""
    def number(name: str, text: str, kind: type[float] | type[int]) -> Any:
        try:
            return kind(text)
        except ValueError:
            raise ValueError(f'launch argument {name}: {text!r} is not {"an integer" if kind is int else "a number"}'
                             ) from None
    rtf = number('real_time_factor', real_time_factor, float)
    if not rtf >= 0.0:
        raise ValueError(f'launch argument real_time_factor: {real_time_factor} must be >= 0')
    sc = load(scenario_name, number('seed', seed, int) if seed else None,
              number('duration', duration, float) if duration else None)
    if str(sc['faults.kill_node']) in node_names(sc):  # played by scripts/tugdp run's launcher, not by ros2 launch
        raise ValueError(f'launch argument scenario: faults.kill_node = {sc["faults.kill_node"]} kills a node '
                         'process, which only `scripts/tugdp run` does; this launch file would run without the fault')
    return prepare(Path(out) if out else default_out(), sc, real_time_factor=rtf)
