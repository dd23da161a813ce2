"""The node parameter schema (``config/parameters.yaml``): one source of truth
for every node's parameters, their defaults, ranges and descriptions."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import yaml

TYPES = {'string': str, 'double': float, 'integer': int, 'bool': bool}


class ParameterError(ValueError):
    """A parameter value that the schema refuses; the message is one line."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: ``type`` is string | double | integer | bool;
    ``range`` is inclusive [lo, hi] for numbers; ``choices`` for strings."""

    name: str
    type: str
    default: Any
    description: str
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    required: bool = False

    def check(self, value: Any) -> Any:
        """Return ``value`` converted to the parameter's type, or raise ParameterError."""
        kind = TYPES[self.type]
        if self.type == 'double' and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
            raise ParameterError(f'parameter {self.name}: expected {self.type}, got {value!r}')
        number = cast(float, value)   # for the numeric checks below (their types only)
        if self.type == 'double' and not math.isfinite(number):
            raise ParameterError(f'parameter {self.name}: must be finite, got {value!r}')
        if self.range is not None and not self.range[0] <= number <= self.range[1]:
            raise ParameterError(f'parameter {self.name}: {value!r} is outside the range '
                                 f'[{self.range[0]}, {self.range[1]}]')
        if self.choices is not None and value not in self.choices:
            raise ParameterError(f'parameter {self.name}: {value!r} is not one of '
                                 + ', '.join(self.choices))
        if self.required and value in ('', None):
            raise ParameterError(f'parameter {self.name} is required ({self.description})')
        return value


def load_schema(path: str | Path, node: str) -> tuple[ParamSpec, ...]:
    """The parameter specs of ``node`` from the schema file at ``path``."""
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    specs = []
    for name, entry in data[node].items():
        rng = entry.get('range')
        choices = entry.get('choices')
        specs.append(ParamSpec(name=name, type=entry['type'], default=entry['default'],
                               description=entry['description'],
                               range=tuple(rng) if rng is not None else None,
                               choices=tuple(choices) if choices is not None else None,
                               required=bool(entry.get('required', False))))
    return tuple(specs)


def defaults(specs: tuple[ParamSpec, ...]) -> dict[str, Any]:
    return {s.name: s.default for s in specs}


def node_schema(node: str) -> dict[str, ParamSpec]:
    """The installed schema of ``node`` (planner, robot, sim), name -> spec."""
    from transport_common.resources import share_dir
    return {s.name: s for s in load_schema(share_dir() / 'config' / 'parameters.yaml', node)}


def node_defaults(node: str) -> dict[str, Any]:
    """``node``'s parameter defaults, name -> value: config/parameters.yaml is
    their one source (the nodes, the CLIs, closed_loop.py and the benchmarks)."""
    return {name: spec.default for name, spec in node_schema(node).items()}
