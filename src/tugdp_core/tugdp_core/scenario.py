"""Scenario files: every value of a run, each with its source and its reason.

A scenario is YAML with sections of leaves, each leaf
    key: {value: ..., source: paper | errata | ours, reason: one line}
A file may instead start from another with `extends: NAME` and change leaves under
`overrides:` ("section.key": leaf). Loading checks every leaf against SPEC and names the
file and key of anything unknown, missing or out of range, then `check_values` runs every
check that needs several keys.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from tugdp_core import build, graph
from tugdp_core.spec import PER_TUG, SPEC, Values

SOURCES = ('paper', 'errata', 'ours')


class ScenarioError(ValueError):
    """A scenario file is unreadable or has a bad, unknown or missing key."""


@dataclass(frozen=True)
class Leaf:
    value: Any
    source: str
    reason: str


@dataclass(frozen=True)
class Scenario:
    name: str
    path: Path
    leaves: dict[str, Leaf]

    def __getitem__(self, key: str) -> Any:
        return self.leaves[key].value

    def with_values(self, **changes: Any) -> Scenario:
        """A copy with some values changed ('section__key'=value), each re-validated."""
        leaves = dict(self.leaves)
        for k, v in changes.items():
            key = k.replace('__', '.')
            if key not in SPEC:
                raise ScenarioError(f'{self.path}: unknown key {key!r}')
            _check(self.path, key, v)
            leaves[key] = Leaf(v, 'ours', f'changed from {self.leaves[key].value!r} for this run')
        return Scenario(self.name, self.path, leaves)

    def to_yaml_dict(self) -> dict[str, dict[str, dict[str, Any]]]:
        out: dict[str, dict[str, dict[str, Any]]] = {}
        for key, leaf in self.leaves.items():
            sec, name = key.split('.', 1)
            out.setdefault(sec, {})[name] = {'value': leaf.value, 'source': leaf.source, 'reason': leaf.reason}
        return out


def resolve(name_or_path: str, directory: Path | None = None) -> Path:
    """The file of a scenario: a path as given, or a bare name as `directory`/NAME.yaml. The
    core knows no scenario directory: its caller hands it the one it means (the bundled
    scenarios are tugdp_sim's, tugdp_sim.bundled)."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise ScenarioError(f'{p}: no such scenario file')
        return p
    if directory is None:
        raise ScenarioError(f'scenario {name_or_path!r}: not a file, and no scenario directory to look it up in')
    p = Path(directory) / f'{name_or_path}.yaml'
    if not p.is_file():
        known = sorted(f.stem for f in Path(directory).glob('*.yaml'))
        raise ScenarioError(f'unknown scenario {name_or_path!r}; in {directory}: {", ".join(known) or "none"}')
    return p


def _check(path: Path, key: str, value: Any) -> None:
    problem = SPEC[key].check(value)
    if problem:
        raise ScenarioError(f'{path}: {key} = {value!r}: {problem}')


def _leaf(path: Path, key: str, raw: Any) -> Leaf:
    if not isinstance(raw, dict) or set(raw) != {'value', 'source', 'reason'}:
        raise ScenarioError(f'{path}: {key}: each entry needs exactly value, source and reason, got {raw!r}')
    if raw['source'] not in SOURCES:
        raise ScenarioError(f'{path}: {key}: source must be one of {SOURCES}, got {raw["source"]!r}')
    if not isinstance(raw['reason'], str) or not raw['reason'].strip():
        raise ScenarioError(f'{path}: {key}: reason must be a non-empty line')
    _check(path, key, raw['value'])
    return Leaf(raw['value'], raw['source'], raw['reason'].strip())


def _read(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError(f'{path}: cannot read scenario: {exc}') from None
    if not isinstance(data, dict):
        raise ScenarioError(f'{path}: a scenario is a mapping of sections')
    return data


def load(name_or_path: str, directory: Path | None = None, _seen: tuple[Path, ...] = ()) -> Scenario:
    """Load and validate a scenario by file path, or by name in `directory` (`paper`: the
    bundled ones are in tugdp_sim.bundled.directory()). `extends: NAME` is looked up beside
    the file that says it, else in `directory` (a file of the user's may extend a bundled one)."""
    path = resolve(name_or_path, directory)
    if path.resolve() in _seen:
        raise ScenarioError(f'{path}: `extends` loops back to itself')
    return _from_data(path, _read(path), _seen, directory=directory)


def load_text(text: str, path: Path) -> Scenario:
    """Validate a complete scenario held in memory (one stored in a bag); `path` names it.

    A key added after the bag was recorded, and so missing from it, takes its `legacy` value
    (what runs did before the key existed), marked as such in the leaf's reason."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: cannot read scenario: {exc}') from None
    if not isinstance(data, dict) or 'extends' in data:
        raise ScenarioError(f'{path}: a stored scenario is a complete mapping of sections')
    return _from_data(path, data, (), legacy=True)


def dump(sc: Scenario) -> str:
    """The complete scenario as YAML (no `extends`): what a run stores beside its results."""
    return yaml.safe_dump(sc.to_yaml_dict(), sort_keys=False, width=120)


def _from_data(path: Path, data: dict[str, Any], _seen: tuple[Path, ...], legacy: bool = False,
               directory: Path | None = None) -> Scenario:
    leaves: dict[str, Leaf] = {}
    if 'extends' in data:
        unknown = set(data) - {'extends', 'overrides', 'meta'}
        if unknown:
            raise ScenarioError(f'{path}: with extends, only overrides and meta are allowed, got {sorted(unknown)}')
        name = str(data['extends'])
        beside = path.parent / (name if name.endswith('.yaml') else f'{name}.yaml')
        base = load(str(beside) if beside.is_file() or directory is None else name, directory,
                    _seen=(*_seen, path.resolve()))
        leaves = dict(base.leaves)
        for sec_key in ('meta.name', 'meta.description'):
            leaves.pop(sec_key)
        overrides = dict(data.get('overrides') or {})
        for name, raw in (data.get('meta') or {}).items():
            overrides[f'meta.{name}'] = raw
        for key, raw in overrides.items():
            if key not in SPEC:
                raise ScenarioError(f'{path}: unknown key {key!r} in overrides')
            leaves[key] = _leaf(path, key, raw)
    else:
        for sec, body in data.items():
            if not isinstance(body, dict):
                raise ScenarioError(f'{path}: section {sec!r} must be a mapping')
            for name, raw in body.items():
                key = f'{sec}.{name}'
                if key not in SPEC:
                    raise ScenarioError(f'{path}: unknown key {key!r}')
                leaves[key] = _leaf(path, key, raw)
    if legacy:
        for key in set(SPEC) - set(leaves):
            if SPEC[key].legacy is not None:
                leaves[key] = Leaf(SPEC[key].legacy, 'ours', 'not in this stored scenario (recorded before the key '
                                                             'existed): the value that reproduces runs of then')
    missing = sorted(set(SPEC) - set(leaves))
    if missing:
        raise ScenarioError(f'{path}: missing keys {", ".join(missing)}')
    sc = Scenario(name=str(leaves['meta.name'].value), path=path, leaves={k: leaves[k] for k in SPEC})
    validate_cross(sc)
    return sc


def observer_gain_problem(omega_0: np.ndarray, zeta: np.ndarray, zeta_n: np.ndarray, omega_c: np.ndarray,
                          T: np.ndarray, K3: np.ndarray, K4: np.ndarray) -> str | None:
    """What breaks the passive observer's design rules (Fossen & Strand 1999), or None:
    notch zeta_n > zeta, cut-off omega_c > omega_0, and 1/T < K3/K4 < omega_0 per DOF."""
    if np.any(zeta_n <= zeta):
        return f'observer.zeta_n must exceed zeta (notch), got zeta_n={zeta_n.tolist()}, zeta={zeta.tolist()}'
    if np.any(omega_c <= omega_0):
        return f'observer.omega_c must exceed omega_0, got omega_c={omega_c.tolist()}, omega_0={omega_0.tolist()}'
    ratio = K3 / K4
    if np.any(ratio >= omega_0) or np.any(ratio <= 1.0 / T):
        return ('observer: gains break 1/T < K3/K4 < omega_0 (Fossen & Strand 1999): '
                f'1/T={(1.0 / T).tolist()}, K3/K4={ratio.tolist()}, omega_0={omega_0.tolist()}')
    return None


def capacity_share_problem(speed_share: float, accel_share: float) -> str | None:
    """What is wrong with the thrust-aware reference's shares of the tugs' capacity, or None."""
    if not (speed_share > 0.0 and accel_share > 0.0 and speed_share + accel_share < 1.0):
        return (f'guidance capacity shares: need speed_share > 0, accel_share > 0 and a sum < 1, '
                f'got {speed_share} and {accel_share}')
    return None


def check_values(v: Values) -> None:
    """Every check that needs several scenario keys (each key alone is checked by SPEC);
    ValueError naming the keys."""
    h = float(v['run.control_period_s'])
    graph.period_ns(h)
    steps = float(v['run.duration_s']) / h
    if abs(steps - round(steps)) > 1e-9:
        raise ValueError(f'run.duration_s {v["run.duration_s"]} is not a whole number of control periods')
    per_tug = [k for k, key in SPEC.items() if key.kind == 'vec' and key.n == PER_TUG]
    n_tugs = len(v['tugs.contact_x_m'])  # N: the tug list sets the count, every per-tug key follows it
    for k in per_tug:
        if len(v[k]) != n_tugs and not (SPEC[k].broadcast and len(v[k]) == 1):
            raise ValueError(f'{k} has {len(v[k])} values but tugs.contact_x_m lists {n_tugs} tugs: '
                             'every per-tug list needs one value per tug' +
                             (' (or one for all)' if SPEC[k].broadcast else ''))
    build.tugs(v)  # contact points on the hull, pushing inwards, B positively spanning
    problem = observer_gain_problem(*(np.array(v[f'observer.{k}'], dtype=float)
                                      for k in ('omega_0', 'zeta', 'zeta_n', 'omega_c', 'T_s', 'K3', 'K4')))
    if problem:
        raise ValueError(problem)
    if v['guidance.thrust_aware']:
        problem = capacity_share_problem(float(v['guidance.speed_share']), float(v['guidance.accel_share']))
        if problem:
            raise ValueError(problem)
    build.rate_divider(float(v['sensors.gnss_rate_hz']), h, 'sensors.gnss_rate_hz')
    build.rate_divider(float(v['sensors.gyro_rate_hz']), h, 'sensors.gyro_rate_hz')
    if float(v['scene.rate_hz']) > 0.0:
        build.rate_divider(float(v['scene.rate_hz']), h, 'scene.rate_hz')
    build.Recording.from_values(v).flush_steps()
    kill = str(v['faults.kill_node'])
    if kill != 'none' and kill not in graph.NODES and not 1 <= graph.tug_of(kill) <= n_tugs:
        raise ValueError(f"faults.kill_node = {kill!r}: not a node of the graph ({', '.join(graph.NODES)}), a tug "
                         f"(tug_1 .. tug_{n_tugs}) or 'none'")
    restart = float(v['faults.restart_s'])
    if restart and (kill == 'none' or restart <= float(v['faults.kill_s'])):
        raise ValueError(f'faults.restart_s = {restart:g}: a restart needs a killed node (faults.kill_node) and a '
                         f'time after faults.kill_s = {v["faults.kill_s"]}')
    if restart and not graph.tug_of(kill):
        raise ValueError(f'faults.restart_s: {kill} cannot be restarted (only a tug rejoins: its loss does not end '
                         'the run)')
    graph.nodes(str(v['sensors.output']))  # names sensors.output if it is none of the graph's
    build.Clocking.from_values(v)  # names run.clock if it is neither clock
    pause = str(v['faults.pause_node'])
    if pause != 'none' and (pause == graph.TIME_AUTHORITY or (pause not in graph.NODES
                                                               and not 1 <= graph.tug_of(pause) <= n_tugs)):
        raise ValueError(f"faults.pause_node = {pause!r}: not a node of the graph but the plant "
                         f"({', '.join(n for n in graph.NODES if n != graph.TIME_AUTHORITY)}), a tug "
                         f"(tug_1 .. tug_{n_tugs}) or 'none'")
    lost = int(v['faults.tug_lost'])
    if lost > n_tugs:
        raise ValueError(f'faults.tug_lost = {lost}: there are only {n_tugs} tugs (0 = none)')
    if lost and float(v['faults.tug_back_s']) < float(v['faults.tug_lost_s']):
        raise ValueError(f'faults.tug_back_s = {v["faults.tug_back_s"]} is before faults.tug_lost_s = '
                         f'{v["faults.tug_lost_s"]}')
    p = float(v['faults.gnss_outlier_probability'])
    if p > 1.0:
        raise ValueError(f'faults.gnss_outlier_probability = {p}: must be <= 1')
    if str(v['observer.kind']) not in OBSERVER_KINDS:
        raise ValueError(f"observer.kind = {v['observer.kind']!r}: not one of {', '.join(OBSERVER_KINDS)}")
    if str(v['waves.spectrum']) not in WAVE_SPECTRA:
        raise ValueError(f"waves.spectrum = {v['waves.spectrum']!r}: not one of {', '.join(WAVE_SPECTRA)}")
    lo, hi = (float(b) for b in v['observer.adapt_omega_bounds'])
    if not lo < hi or any(not lo <= float(w) <= hi for w in v['observer.omega_0']):
        raise ValueError(f"observer.adapt_omega_bounds = {[lo, hi]}: need lo < hi around observer.omega_0 "
                         f"{list(v['observer.omega_0'])}")
    if not float(v['observer.gate_confidence']) < 1.0:
        raise ValueError(f"observer.gate_confidence = {v['observer.gate_confidence']}: must be < 1")


OBSERVER_KINDS = ('passive', 'kalman')  # observer.kind: tugdp_observer.build.observer_of
WAVE_SPECTRA = ('second_order', 'jonswap')  # waves.spectrum: tugdp_sim.build.plant_of


def validate_cross(sc: Scenario) -> None:
    """`check_values` on a scenario, a failure named by its file."""
    try:
        check_values(sc)
    except ValueError as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f'{sc.path}: {exc}') from None
