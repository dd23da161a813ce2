"""Locating the package's installed files (config, scenarios) through the
ament index, as ``ros2 run`` and ``ros2 launch`` would."""
from __future__ import annotations

from pathlib import Path

PACKAGE = 'coop_transport'


def share_dir() -> Path:
    """``share/coop_transport`` of the installed package."""
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory(PACKAGE))


def resolve_scenario(value: str) -> Path:
    """A scenario path, or the bare name of a shipped scenario (``warehouse``
    means ``share/coop_transport/config/scenarios/warehouse.yaml``)."""
    path = Path(value).expanduser()
    if path.exists() or '/' in value or value.endswith(('.yaml', '.yml')):
        return path
    shipped = share_dir() / 'config' / 'scenarios' / f'{value}.yaml'
    return shipped if shipped.exists() else path
