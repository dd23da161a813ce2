"""Scenario data for tests: the shipped warehouse as a dict, and writers."""
from __future__ import annotations

import copy
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / 'config' / 'scenarios'


def warehouse_dict() -> dict:
    return yaml.safe_load((SCENARIOS / 'warehouse.yaml').read_text())


def variant(mutate) -> dict:
    """A deep copy of the warehouse scenario changed by ``mutate(data)``."""
    data = copy.deepcopy(warehouse_dict())
    mutate(data)
    return data


def write(tmp_path: Path, data, name: str = 'scenario.yaml') -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path
