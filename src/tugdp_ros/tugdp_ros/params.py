"""Scenario keys as read-only ROS parameters: declared from tugdp_core.spec (description,
range) without defaults, read back, checked. A node's keys are what its builders read
(tugdp_ros.node.TugdpNode.scenario_keys)."""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from tugdp_core.spec import PER_TUG, SPEC, Key

_ROS_TYPE = {'float': Parameter.Type.DOUBLE, 'int': Parameter.Type.INTEGER, 'bool': Parameter.Type.BOOL,
             'str': Parameter.Type.STRING, 'vec': Parameter.Type.DOUBLE_ARRAY, 'mat3': Parameter.Type.DOUBLE_ARRAY}

# Every node steps on the control period.
BASE_KEYS = ('run.control_period_s',)


class ParameterError(ValueError):
    """A parameter is missing, of the wrong type or out of range; the message names it."""


def descriptor(key: str, spec: Key) -> ParameterDescriptor:
    d = ParameterDescriptor(name=key, type=_ROS_TYPE[spec.kind].value, description=spec.description,
                            read_only=True)
    if spec.kind == 'float' and math.isfinite(spec.lo):
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.lo), to_value=math.inf)]
    if spec.kind == 'int' and math.isfinite(spec.lo):
        d.integer_range = [IntegerRange(from_value=int(spec.lo), to_value=2 ** 63 - 1)]
    if spec.kind in ('vec', 'mat3'):
        n = ('one per tug' if spec.n == PER_TUG else str(spec.n)) if spec.kind == 'vec' else '9'
        d.additional_constraints = f'{n} values' + (f', each {spec.bound()}' if math.isfinite(spec.lo) else '')
    return d


def declare_values(node: Node, keys: Sequence[str]) -> dict[str, Any]:
    """Declare each scenario key as a read-only parameter without default; return the values.

    Raises ParameterError naming every unset parameter, or the first mistyped or invalid one.
    """
    values: dict[str, Any] = {}
    unset: list[str] = []
    for key in dict.fromkeys(keys):
        spec = SPEC[key]
        try:
            node.declare_parameter(key, _ROS_TYPE[spec.kind], descriptor(key, spec))
            raw = node.get_parameter(key).value
        except ParameterUninitializedException:
            unset.append(key)
            continue
        except ParameterException as exc:
            raise ParameterError(f'parameter {key!r} ({spec.description}): {exc}') from None
        value = spec.from_param(list(raw) if isinstance(raw, (list, tuple)) or hasattr(raw, 'tolist') else raw)
        problem = spec.check(value)
        if problem:
            raise ParameterError(f'parameter {key!r} = {value!r}: {problem}')
        values[key] = value
    if unset:
        raise ParameterError('parameters not set: ' + ', '.join(repr(k) for k in unset) +
                             ' (pass --ros-args --params-file FILE; every `scripts/tugdp run` writes one as '
                             '<out>/params.yaml)')
    return values


def declare_option(node: Node, name: str, default: Any, description: str, lo: float | None = None) -> Any:
    """A node's own read-only parameter (not a scenario key), with an optional lower bound."""
    d = ParameterDescriptor(description=description, read_only=True)
    if lo is not None:
        d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=math.inf)]
    return node.declare_parameter(name, default, d).value
