"""Scenario files: every value of a run, each with its source and its reason.

A scenario is YAML with sections of leaves, each leaf
    key: {value: ..., source: paper | errata | ours, reason: one line}
A file may instead start from another with `extends: NAME` and change leaves under
`overrides:` ("section.key": leaf). Loading checks every leaf against SPEC and names the
file and key of anything unknown, missing or out of range. No rclpy here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

SOURCES = ('paper', 'errata', 'ours')


class ScenarioError(ValueError):
    """A scenario file is unreadable or has a bad, unknown or missing key."""


def _num(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and not math.isnan(float(x))


def _vec(n: int, lo: float = -math.inf, lo_open: bool = False, allow_inf: bool = False) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if not isinstance(v, list) or len(v) != n or not all(_num(e) for e in v):
            return f'expected a list of {n} numbers'
        for e in v:
            e = float(e)
            if not allow_inf and not math.isfinite(e):
                return 'values must be finite'
            if e < lo or (lo_open and e == lo):
                return f'values must be {">" if lo_open else ">="} {lo}'
        return None
    return check


def _scalar(lo: float = -math.inf, lo_open: bool = False, integer: bool = False) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if integer and (not isinstance(v, int) or isinstance(v, bool)):
            return 'expected an integer'
        if not _num(v) or not math.isfinite(float(v)):
            return 'expected a finite number'
        if v < lo or (lo_open and v == lo):
            return f'must be {">" if lo_open else ">="} {lo}'
        return None
    return check


def _matrix3(v: Any) -> str | None:
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(r, list) and len(r) == 3 and all(_num(e) for e in r) for r in v)):
        return 'expected a 3x3 matrix (list of 3 rows of 3 numbers)'
    m = np.array(v, dtype=float)
    if not np.allclose(m, m.T) or np.min(np.linalg.eigvalsh(m)) <= 0:
        return 'must be symmetric positive definite'
    return None


def _bool(v: Any) -> str | None:
    return None if isinstance(v, bool) else 'expected true or false'


def _text(v: Any) -> str | None:
    return None if isinstance(v, str) and v.strip() else 'expected a non-empty string'


def _tug_list(lo: float = -math.inf, lo_open: bool = False) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if not isinstance(v, list) or len(v) != 4 or not all(_num(e) for e in v):
            return 'expected a list of 4 numbers, one per tug'
        if any(e < lo or (lo_open and e == lo) for e in v):
            return f'values must be {">" if lo_open else ">="} {lo}'
        return None
    return check


POS = dict(lo=0.0, lo_open=True)

SPEC: dict[str, Callable[[Any], str | None]] = {
    'meta.name': _text,
    'meta.description': _text,
    'run.seed': _scalar(0, integer=True),
    'run.duration_s': _scalar(**POS),
    'run.control_period_s': _scalar(**POS),
    'run.plant_substeps': _scalar(1, integer=True),
    'run.observer_substeps': _scalar(1, integer=True),
    'run.guidance_substeps': _scalar(1, integer=True),
    'run.transient_s': _scalar(0.0),
    'ship.M': _matrix3,
    'ship.D': _matrix3,
    'ship.start_xy_m': _vec(2),
    'ship.start_psi_deg': _scalar(),
    'ship.target_xy_m': _vec(2),
    'ship.target_psi_deg': _scalar(),
    'bias.T_s': _vec(3, **POS, allow_inf=True),
    'bias.Psi': _vec(3, 0.0),
    'bias.b0': _vec(3),
    'waves.omega_0': _vec(3, **POS),
    'waves.zeta': _vec(3, **POS),
    'waves.sigma': _vec(3, 0.0),
    'sensors.gnss_rate_hz': _scalar(**POS),
    'sensors.gnss_sigma_m': _scalar(0.0),
    'sensors.gyro_rate_hz': _scalar(**POS),
    'sensors.gyro_sigma_deg': _scalar(0.0),
    'tugs.contact_x_m': _tug_list(),
    'tugs.contact_y_m': _tug_list(),
    'tugs.push_angle_deg': _tug_list(),
    'tugs.f_max_n': _tug_list(**POS),
    'allocation.W': _vec(3, **POS),
    'allocation.eps': _scalar(**POS),
    'observer.omega_0': _vec(3, **POS),
    'observer.zeta': _vec(3, **POS),
    'observer.zeta_n': _vec(3, **POS),
    'observer.omega_c': _vec(3, **POS),
    'observer.T_s': _vec(3, **POS, allow_inf=True),
    'observer.K3': _vec(3, **POS),
    'observer.K4': _vec(3, **POS),
    'observer.gamma': _scalar(**POS),
    'guidance.omega_n': _vec(3, **POS),
    'guidance.zeta': _vec(3, **POS),
    'guidance.thrust_aware': _bool,
    'guidance.speed_share': _scalar(**POS),
    'guidance.accel_share': _scalar(**POS),
    'smc.Lambda': _vec(3, **POS),
    'smc.G': _vec(3, **POS),
    'smc.K': _vec(3, **POS),
    'smc.delta': _vec(3, **POS),
    'smc.bias_feedforward': _bool,
}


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
    problem = SPEC[key](value)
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
    data = _read(path)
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
        steps = sc['run.duration_s'] / sc['run.control_period_s']
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(f'run.duration_s {sc["run.duration_s"]} is not a whole number of control periods')
    except ValueError as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f'{sc.path}: {exc}') from None
