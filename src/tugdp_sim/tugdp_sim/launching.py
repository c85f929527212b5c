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

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from tugdp_allocation.allocator_node import AllocatorNode
from tugdp_allocation.consequence_node import ConsequenceNode
from tugdp_control.guidance_node import GuidanceNode
from tugdp_control.smc_node import SmcNode
from tugdp_core import build as core_build
from tugdp_core import graph, scenario
from tugdp_core.scenario import Scenario
from tugdp_core.spec import SPEC
from tugdp_observer.navsat_node import NavsatNode
from tugdp_observer.observer_node import ObserverNode
from tugdp_ros.faults import ProcessFault, faults_of
from tugdp_ros.node import TugdpNode
from tugdp_sim import bundled, fleet_status
from tugdp_sim.drivers_node import DriversNode
from tugdp_sim.plant_node import PlantNode
from tugdp_sim.recorder_node import RecorderNode
from tugdp_sim.sensors_node import SensorsNode
from tugdp_tug import build as tug_build
from tugdp_tug.tug_node import TugNode

MODE = 'nodes'  # the bag's tugdp.mode for a run of the node system


# Each row of the graph by its node class, in the graph's order.
NODE_CLASSES: dict[str, type[TugdpNode]] = {
    'plant': PlantNode, 'sensors': SensorsNode, 'drivers': DriversNode, 'navsat': NavsatNode, 'observer': ObserverNode,
    'guidance': GuidanceNode, 'smc': SmcNode,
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
    """Every node of a run of `sc` by graph name, in start order (a tug_i per tug; its
    sensors' rows those of its sensors.output)."""
    return graph.start_order(tug_build.count(sc), sc['sensors.output'])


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


def write_scenario(path: Path, sc: Scenario, seed: int) -> None:
    path.write_text(f'# Every value of this run (scenario {sc.name}, seed {seed})\n' + scenario.dump(sc))


def write_parameters(path: Path, params: dict[str, Any]) -> None:
    path.write_text('# Parameters of every tugdp node for this run: ros2 run <pkg> <exe> --ros-args --params-file '
                    f'{path.name}\n' + yaml.safe_dump(params, sort_keys=False, width=120))


LAYOUTS = ('processes', 'composed', 'hosts')  # hosts: scripts/tugdp run's network namespaces (tugdp_dev.hosts)


@dataclass(frozen=True)
class RunPlan:
    """One run of the node system, built once and carried out alike by the launcher
    (tugdp_ros.launcher.run_nodes, run_composed) and by the launch file (tugdp_bringup): the
    scenario (its seed and duration in it), where the run writes, the layout, the nodes in
    start order, the commands that replace some, the process faults, every node's parameters
    and what each node is expected to send back (a report, exit counts)."""

    scenario: Scenario
    out: Path
    layout: str = 'processes'
    replace: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # node -> the command started instead
    deadline_s: float = 2.0  # the plant's wall-clock wait for each tug command (s)
    real_time_factor: float = 0.0  # the plant's pacing (0: lockstep, as fast as it goes)
    progress_period_s: float = 0.5  # the plant's progress on system/progress every so many wall seconds
    clock_actions: bool = False  # the layout acts at sim times (hosts: link cuts), so the launcher hears /clock

    def __post_init__(self) -> None:
        if self.layout not in LAYOUTS:
            raise ValueError(f'layout {self.layout!r}: not one of {", ".join(LAYOUTS)}')
        unknown = sorted(set(self.replace) - set(graph.workers(tug_build.count(self.scenario),
                                                                self.scenario['sensors.output'])))
        if unknown:
            raise ValueError(f'replace: {", ".join(unknown)} not a replaceable node of this run')
        if not (self.deadline_s > 0 and self.real_time_factor >= 0):
            raise ValueError('deadline_s must be > 0 and real_time_factor >= 0')

    @property
    def seed(self) -> int:
        return int(self.scenario['run.seed'])

    @property
    def period_s(self) -> float:
        """h: the control period (s)."""
        return float(self.scenario['run.control_period_s'])

    @property
    def steps(self) -> int:
        """N: the plant's last step."""
        return core_build.steps(self.scenario)

    @property
    def nodes(self) -> tuple[str, ...]:
        """Every node of the run by graph name, in start order."""
        return node_names(self.scenario)

    @property
    def bundled(self) -> tuple[str, ...]:
        """The nodes the run starts from its own executables (a report and exit counts expected)."""
        return tuple(n for n in self.nodes if n not in self.replace)

    @property
    def faults(self) -> tuple[ProcessFault, ...]:
        return faults_of(self.scenario)

    @property
    def gated(self) -> bool:
        """The launcher takes part: sim time waits until it hears /clock, to play its faults in time."""
        return bool(self.faults) or self.clock_actions

    @property
    def bag_dir(self) -> Path:
        return self.out / 'bag'

    @property
    def scenario_file(self) -> Path:
        return self.out / 'scenario.yaml'

    @property
    def params_file(self) -> Path:
        return self.out / 'params.yaml'

    def options(self) -> dict[str, dict[str, Any]]:
        """The nodes' own options: the plant's deadline, pacing, the nodes it waits for and its
        fault gates; the recorder's bag, topics and the nodes whose exit ends the recording; off
        the lockstep every other node's real-time factor (its watchdogs' limits in wall time)."""
        recorded = graph.recorded(tug_build.count(self.scenario), self.scenario['sensors.output'])
        ready = [n for n in self.bundled if n != graph.TIME_AUTHORITY] + ([graph.LAUNCHER] if self.gated else [])
        plant: dict[str, Any] = {'command_deadline_s': float(self.deadline_s),
                                 'real_time_factor': float(self.real_time_factor),
                                 'progress_period_s': float(self.progress_period_s), 'ready_nodes': ready}
        if self.gated:
            plant['fault_gates'] = list(fleet_status.gates(self.scenario)) or [-1]  # a tug's: on its step
        options: dict[str, dict[str, Any]] = {}
        if self.scenario['run.clock'] == 'wall':  # every node's watchdogs: limits in wall time; their reports recorded
            options = {n: {'real_time_factor': float(self.real_time_factor)} for n in node_names(self.scenario)
                       if n not in (graph.TIME_AUTHORITY, graph.RECORDER)}
            recorded = (*recorded, *graph.WALL_PUBLISHES)
        return {
            **options,
            graph.TIME_AUTHORITY: plant,
            graph.RECORDER: {'output': str(self.bag_dir), 'topics': list(recorded),
                             'types': [graph.type_of(t) for t in recorded], 'expected_nodes': list(self.bundled),
                             'custom_data': [f'{k}={v}' for k, v in custom_data(self.scenario, self.seed).items()],
                             'attachments': [str(self.scenario_file)]},
        }

    def parameters(self) -> dict[str, Any]:
        return parameters(self.scenario, self.seed, self.options())

    def write(self) -> Path:
        """Write out/scenario.yaml and out/params.yaml; the params file. ValueError if out/bag
        exists (a bag is never overwritten), OSError if out cannot be written."""
        if self.bag_dir.exists():
            raise ValueError(f'{self.bag_dir} exists; choose a new output directory')
        self.out.mkdir(parents=True, exist_ok=True)
        write_scenario(self.scenario_file, self.scenario, self.seed)
        write_parameters(self.params_file, self.parameters())
        return self.params_file


def default_out() -> Path:
    """runs/<UTC time>, as `scripts/tugdp run` names a run."""
    return Path('runs') / datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')


def from_arguments(scenario_name: str, seed: str = '', duration: str = '', out: str = '',
                   real_time_factor: str = '', layout: str = 'processes', clock: str = '') -> RunPlan:
    """The launch file's arguments (strings; '' = the scenario's seed, duration and run.clock,
    out runs/<UTC time>, the real-time factor 0 in the lockstep and 1 in wall time) to a run
    plan, written. ValueError (a ScenarioError too) names the argument that is wrong."""
    def number(name: str, text: str, kind: type[float] | type[int]) -> Any:
        try:
            return kind(text)
        except ValueError:
            raise ValueError(f'launch argument {name}: {text!r} is not {"an integer" if kind is int else "a number"}'
                             ) from None
    sc = load(scenario_name, number('seed', seed, int) if seed else None,
              number('duration', duration, float) if duration else None)
    if clock:
        if clock not in core_build.CLOCKS:
            raise ValueError(f'launch argument clock: {clock!r} is not one of {", ".join(core_build.CLOCKS)}')
        sc = sc.with_values(run__clock=clock)
    wall = sc['run.clock'] == 'wall'
    rtf = number('real_time_factor', real_time_factor, float) if real_time_factor else (1.0 if wall else 0.0)
    if not rtf >= 0.0 or (wall and rtf == 0.0):
        raise ValueError(f'launch argument real_time_factor: {real_time_factor} must be >= 0 (> 0 with clock wall)')
    if layout not in LAYOUTS[:2]:
        raise ValueError(f'launch argument layout: {layout!r} is not one of {", ".join(LAYOUTS[:2])}')
    plan = RunPlan(sc, Path(out) if out else default_out(), layout, real_time_factor=rtf)
    if plan.faults:  # played by scripts/tugdp run's launcher, not by ros2 launch
        raise ValueError(f'launch argument scenario: faults.kill_node = {sc["faults.kill_node"]} kills a node '
                         'process, which only `scripts/tugdp run` does; this launch file would run without the fault')
    plan.write()
    return plan
