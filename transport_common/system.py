"""Which nodes make up the running system, with which parameters.

The one source of truth shared by ``launch/transport.launch.py`` and
``./transport run``, so that the two cannot drift apart: both start exactly
the nodes of :func:`system_nodes`, and ``./transport run`` passes them the
command-line ROS arguments of :meth:`NodeSpec.ros_arguments`, which are what
``launch_ros`` passes for the same ``name``, ``namespace`` and parameters.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class NodeSpec:
    """One node: the executable of coop_transport, its node name and
    namespace, its parameters, and whether it runs on the simulator clock
    (every node but the simulator, which publishes that clock)."""

    executable: str
    name: str
    namespace: str = ''
    parameters: dict[str, Any] = field(default_factory=dict)
    use_sim_time: bool = True

    @property
    def label(self) -> str:
        """``planner``, ``sim``, ``robot_0``...: for logs and messages."""
        return self.namespace or self.name

    def all_parameters(self) -> dict[str, Any]:
        return {**self.parameters, 'use_sim_time': self.use_sim_time}

    def ros_arguments(self) -> list[str]:
        """``--ros-args -r __node:=NAME [-r __ns:=/NS] -p KEY:=VALUE ...``"""
        args = ['--ros-args', '-r', f'__node:={self.name}']
        if self.namespace:
            args += ['-r', f'__ns:=/{self.namespace}']
        for key, value in self.all_parameters().items():
            args += ['-p', f'{key}:={parameter_text(value)}']
        return args


def parameter_text(value: Any) -> str:
    """A parameter value as ``-p key:=value`` reads it (YAML). A string that
    YAML would read as something else (a file name with ``: `` or `` #``,
    ``true``, ``1.5``, leading spaces) is single-quoted, as launch_ros's
    parameter file would give it."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    text = str(value)
    if isinstance(value, str):
        import yaml
        try:
            same = yaml.safe_load(text) == text
        except yaml.YAMLError:
            same = False
        if not same:
            return "'" + text.replace("'", "''") + "'"
    return text


def system_nodes(scenario_path: str, n_robots: int, mode: str = 'lockstep',
                 record: str = '', planner_parameters: dict | None = None,
                 sim_parameters: dict | None = None,
                 robot_parameters: dict | None = None, key_file: str = '') -> list[NodeSpec]:
    """The planner (with ``planner_parameters`` besides the scenario), the
    simulator (``mode``; recording to ``record`` if given; ``sim_parameters``)
    and one robot per scenario robot, in namespace ``robot_<i>`` (with
    ``robot_parameters``; in real time their ``command_lead`` is the
    simulator's ``command_delay`` unless given). With ``key_file`` the
    planner and the robots authenticate /plan and /ready with that key."""
    sim = {'scenario': scenario_path, 'mode': mode, **(sim_parameters or {})}
    robot = dict(robot_parameters or {})
    if mode == 'realtime':   # the robots compute each command for the instant it takes effect
        from transport_common.parameters import node_defaults
        robot.setdefault('command_lead',
                         sim.get('command_delay', node_defaults('sim')['command_delay']))
    if record:
        sim['record'] = record
    planner = {'scenario': scenario_path, **(planner_parameters or {})}
    if key_file:
        planner['key_file'] = robot['key_file'] = key_file
    nodes = [NodeSpec('planner', 'planner', '', planner),
             NodeSpec('sim', 'sim', '', sim, use_sim_time=False)]
    nodes += [NodeSpec('robot', 'robot', f'robot_{k}', {'scenario': scenario_path,
                                                        'robot_id': k, **robot})
              for k in range(n_robots)]
    return nodes


def check_node_parameters(specs: list[NodeSpec]) -> None:
    """Every node's parameters against config/parameters.yaml, before anything
    starts: what a node would refuse at its start (exit 2), refused here at
    once, as ParameterError naming the node (launch checks this first)."""
    from transport_common.parameters import ParameterError, node_schema
    for spec in specs:
        schema = node_schema(spec.executable)
        for key, value in spec.all_parameters().items():
            if key == 'use_sim_time':
                continue   # ROS's own
            if key not in schema:
                raise ParameterError(f'{spec.label}: unknown parameter {key!r}')
            try:
                schema[key].check(value)
            except ParameterError as exc:
                raise ParameterError(f'{spec.label}: {exc}') from None
