"""Scenario files: every value of a run, each with its source and its reason.

A scenario is YAML with sections of leaves, each leaf
    key: {value: ..., source: paper | errata | ours, reason: one line}
A file may instead start from another with `extends: NAME` and change leaves under
`overrides:` ("section.key": leaf). Loading checks every leaf against SPEC and names the
file and key of anything unknown, missing or out of range. No rclpy here.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from tugdp_common.spec import SPEC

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

    def with_values(self, **changes: Any) -> 'Scenario':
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


def scenario_dir() -> Path:
    """Bundled scenarios: the installed share/tugdp_sim/scenarios, else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory
        installed = Path(get_package_share_directory('tugdp_sim')) / 'scenarios'
        if installed.is_dir():
            return installed
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parent.parent / 'scenarios'


def resolve(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise ScenarioError(f'{p}: no such scenario file')
        return p
    p = scenario_dir() / f'{name_or_path}.yaml'
    if not p.is_file():
        known = sorted(f.stem for f in scenario_dir().glob('*.yaml'))
        raise ScenarioError(f'unknown scenario {name_or_path!r}; bundled: {", ".join(known)}')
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


def load(name_or_path: str, _seen: tuple[Path, ...] = ()) -> Scenario:
    """Load and validate a scenario by bundled name (`paper`) or by file path."""
    path = resolve(name_or_path)
    if path.resolve() in _seen:
        raise ScenarioError(f'{path}: `extends` loops back to itself')
    return _from_data(path, _read(path), _seen)


def load_text(text: str, path: Path) -> Scenario:
    """Validate a complete scenario held in memory (one stored in a bag); `path` names it."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: cannot read scenario: {exc}') from None
    if not isinstance(data, dict) or 'extends' in data:
        raise ScenarioError(f'{path}: a stored scenario is a complete mapping of sections')
    return _from_data(path, data, ())


def dump(sc: Scenario) -> str:
    """The complete scenario as YAML (no `extends`): what a run stores beside its results."""
    return yaml.safe_dump(sc.to_yaml_dict(), sort_keys=False, width=120)


def _from_data(path: Path, data: dict[str, Any], _seen: tuple[Path, ...]) -> Scenario:
    leaves: dict[str, Leaf] = {}
    if 'extends' in data:
        unknown = set(data) - {'extends', 'overrides', 'meta'}
        if unknown:
            raise ScenarioError(f'{path}: with extends, only overrides and meta are allowed, got {sorted(unknown)}')
        base = load(str(path.parent / f'{data["extends"]}.yaml') if not str(data['extends']).endswith('.yaml')
                    else data['extends'], _seen + (path.resolve(),))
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
    missing = sorted(set(SPEC) - set(leaves))
    if missing:
        raise ScenarioError(f'{path}: missing keys {", ".join(missing)}')
    sc = Scenario(name=str(leaves['meta.name'].value), path=path, leaves={k: leaves[k] for k in SPEC})
    validate_cross(sc)
    return sc


def validate_cross(sc: Scenario) -> None:
    """Checks that need several keys: build every core once and let it complain."""
    from tugdp_sim import build
    try:
        build.tugs(sc)
        build.allocator(sc)
        build.observer(sc)
        build.guidance(sc)
        build.smc(sc)
        build.plant(sc, 0)
        build.sensors(sc, 0)
        from tugdp_sim import faults
        faults.check(sc, build.tugs(sc).n)
        steps = sc['run.duration_s'] / sc['run.control_period_s']
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(f'run.duration_s {sc["run.duration_s"]} is not a whole number of control periods')
    except ValueError as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f'{sc.path}: {exc}') from None
