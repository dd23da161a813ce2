"""Which nodes make up the running system, with which parameters.

The one source of truth shared by ``launch/transport.launch.py`` and the
``./transport`` command line, so that the two cannot drift apart."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class NodeSpec:
    """One node: the executable of coop_transport, its node name and
    namespace, and its parameters (besides ``use_sim_time``)."""

    executable: str
    name: str
    namespace: str = ''
    parameters: dict[str, Any] = field(default_factory=dict)


def system_nodes(scenario_path: str, n_robots: int) -> list[NodeSpec]:
    """The planner, the simulator and one robot per scenario robot."""
    nodes = [NodeSpec('planner', 'planner', '', {'scenario': scenario_path}),
             NodeSpec('sim', 'sim', '', {'scenario': scenario_path})]
    nodes += [NodeSpec('robot', 'robot', f'robot_{k}', {'scenario': scenario_path,
                                                        'robot_id': k})
              for k in range(n_robots)]
    return nodes
