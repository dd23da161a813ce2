"""Declaring a node's parameters from the schema in ``config/parameters.yaml``."""
from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.node import Node

from transport_common.parameters import ParameterError, ParamSpec, node_schema

_ROS_TYPES = {'string': ParameterType.PARAMETER_STRING,
              'double': ParameterType.PARAMETER_DOUBLE,
              'integer': ParameterType.PARAMETER_INTEGER,
              'bool': ParameterType.PARAMETER_BOOL}


def _descriptor(spec: ParamSpec) -> ParameterDescriptor:
    desc = ParameterDescriptor(name=spec.name, type=_ROS_TYPES[spec.type],
                               description=spec.description, read_only=True)
    if spec.range is not None and spec.type == 'double':
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.range[0]), to_value=float(spec.range[1]), step=0.0)]
    elif spec.range is not None and spec.type == 'integer':
        desc.integer_range = [IntegerRange(
            from_value=int(spec.range[0]), to_value=int(spec.range[1]), step=1)]
    if spec.choices:
        desc.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    return desc


def _schema(schema_node: str) -> tuple[ParamSpec, ...]:
    return tuple(node_schema(schema_node).values())


def checked_override(schema_node: str, name: str) -> Any:
    """The checked value of parameter ``name`` of ``schema_node`` as given on
    the command line or in a params file (or its default), read before the
    real node exists (e.g. to choose its namespace). Raises ParameterError.
    Uses a short-lived probe node without services."""
    spec = next(s for s in _schema(schema_node) if s.name == name)
    probe = Node('_param_probe', start_parameter_services=False, enable_rosout=False)
    try:
        param = probe._parameter_overrides.get(name)  # noqa: SLF001
    finally:
        probe.destroy_node()
    return spec.check(spec.default if param is None else param.value)


FIXED_AT_START = ("use_sim_time (the node's clock, which every stamp it compares "
                  'and the lock-step simulation depend on) is read once at start: '
                  'restart the node with -p use_sim_time:=true|false')


def refuse_use_sim_time(params) -> SetParametersResult:
    """The parameters callback that refuses ``use_sim_time`` at run time
    (every parameter of the schema is read-only already; rclpy declares this
    one writable, and switching the clock of a running node stalls the
    system: the robot drops /clock and brakes on states "1797902700709.4 ms
    old", the lock-step simulator waits for ever)."""
    if any(p.name == 'use_sim_time' for p in params):
        return SetParametersResult(successful=False, reason=FIXED_AT_START)
    return SetParametersResult(successful=True)


def declare_parameters(node: Node, schema_node: str) -> dict[str, Any]:
    """Declare every parameter of ``schema_node`` on ``node`` and return the
    checked values; ``use_sim_time`` is refused at run time from then on
    (refuse_use_sim_time). Raises ParameterError (one line) for a refused value."""
    node.add_on_set_parameters_callback(refuse_use_sim_time)
    specs = _schema(schema_node)
    values = {}
    for spec in specs:
        try:
            param = node.declare_parameter(spec.name, spec.default, _descriptor(spec))
        except Exception as exc:  # out of the descriptor's range, or of the wrong type
            override = node._parameter_overrides.get(spec.name)  # noqa: SLF001 (for the message)
            if override is not None:
                spec.check(override.value)  # raises the clear, one-line error
            raise ParameterError(f'parameter {spec.name}: {exc}') from None
        values[spec.name] = spec.check(param.value)
    return values
