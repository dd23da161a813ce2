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
    if not (path.exists() or '/' in value or value.endswith(('.yaml', '.yml'))):
        scenarios = share_dir() / 'config' / 'scenarios'
        shipped = scenarios / f'{value}.yaml'
        if not shipped.exists():
            from transport_common.scenario import ScenarioError
            names = ', '.join(sorted(p.stem for p in scenarios.glob('*.yaml')))
            raise ScenarioError(value, '', f'cannot read file: no such file, nor a shipped '
                                           f'scenario of that name (shipped: {names})')
        path = shipped
    try:
        path.resolve()   # a loop of symbolic links: one line, as for any unreadable file
    except (OSError, RuntimeError):
        from transport_common.scenario import ScenarioError
        raise ScenarioError(value, '', 'cannot read file: a loop of symbolic links') from None
    return path
