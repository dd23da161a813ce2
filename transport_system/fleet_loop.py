"""Several teams on one floor in one process: each team's robot agents on
its own MuJoCo model, all stepped together, and the traffic rule between
them (transport_fleet/traffic.py), without ROS.

Each team's bodies are simulated in a model of their own (the floor's walls
and obstacles in each), stepped in lock-step with the others at 1 ms; the
robots control at 10 ms as in transport_system/closed_loop.py. Teams never
push each other here: contact between teams is what the traffic rule must
prevent, so it is *detected* instead: every control step, each team's exact
footprint (the format's polygons placed at its simulated configuration)
against every other team's; closer than CONTACT_DISTANCE is a contact, and
each onset a collision, counted as the simulator's safety monitor counts
contacts with walls.

A team moves into a cell only once it holds it: its robots' announcements
for a cell reach them only then (until then they hold at rest inside the
cell they execute, where the controller's target is), and before its first
segment is granted the team's drives brake at its start.

Determinism: no clock, no randomness; the teams request in their order.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import shapely

from transport_common.fleet import Fleet, start_footprint
from transport_common.footprint import placed_polygons
from transport_common.goal import at_goal
from transport_common.plan import CellPlan
from transport_common.scenario import Configuration, Scenario
from transport_fleet.reservation import plan_areas
from transport_fleet.traffic import TeamRoute, Traffic
from transport_planner.approximation import build_virtual_robot
from transport_robot.agent import MeasuredState
from transport_robot.controller import ROBOT_PARAMETERS, ControlGains
from transport_sim.mjcf import TIMESTEP
from transport_sim.physics import SafetyMonitor, Simulation
from transport_system.closed_loop import DRIVE_BRAKE_RATE, make_agents, measure

# Teams are checked for contact every control step (10 ms), and closer than
# this (m) counts: two parts at 1 m/s each close at most 2 cm in 10 ms, so
# no contact between two checks is missed (a near miss may count).
CONTACT_DISTANCE = 0.02


@dataclass
class TeamTrace:
    """What one team did: its arrival (s, None: not at its goal), the time
    it spent waiting for a reservation (s), its ready announcements, its
    collisions with walls and obstacles, its physics steps outside the cell
    it executed (t, cell), the teams it waited for (name -> s) and where
    each wait began (t, object x, y, the team in the way), its object
    poses every control step."""

    name: str
    cells: int
    goal_time: float | None = None
    waiting: float = 0.0
    ready_messages: int = 0
    collisions: int = 0
    violations: list = field(default_factory=list)
    waited_for: dict = field(default_factory=dict)
    wait_starts: list = field(default_factory=list)   # (t, x, y, team in the way)
    pose: list = field(default_factory=list)


@dataclass
class FleetTrace:
    """The whole run: each team's trace, the collisions between teams
    (onsets, with the pair and the time) and the least distance between
    them, the reservation messages, the control steps' times."""

    teams: list[TeamTrace]
    between: list = field(default_factory=list)   # (t, team, team)
    closest: float = float('inf')   # m: the least distance between two teams' footprints
    reservation_messages: int = 0
    t: list = field(default_factory=list)

    @property
    def collisions(self) -> int:
        return len(self.between) + sum(t.collisions for t in self.teams)

    @property
    def reached_goal(self) -> bool:
        return all(t.goal_time is not None for t in self.teams)


@dataclass
class _Team:
    scenario: Scenario
    plan: CellPlan
    sim: Simulation
    agents: list
    pending: list = field(default_factory=list)   # (stamp, robot, cell) held back
    efforts: dict = field(default_factory=dict)   # robot -> its last command's efforts
    waiting: bool = False                         # its last request was refused
    monitor: SafetyMonitor = field(default_factory=SafetyMonitor)


def _footprint(team: _Team) -> shapely.Geometry:
    """The team's footprint at its simulated configuration (world frame, m)."""
    x, y, theta = team.sim.object_state().pose
    joints = tuple(tuple(team.sim.robot_state(k).position[3:])
                   for k in range(team.scenario.n_robots))
    polys = placed_polygons(team.scenario, Configuration(x, y, theta, joints))
    return shapely.union_all(list(polys.values()))


def fleet_traffic(fleet: Fleet, plans: list[CellPlan]) -> Traffic:
    """The traffic rule over the teams' found plans."""
    routes = [TeamRoute(s.name, plan_areas(build_virtual_robot(s), p), start_footprint(s))
              for s, p in zip(fleet.teams, plans)]
    return Traffic(routes)


def run_fleet(fleet: Fleet, plans: list[CellPlan], duration: float, period: float = 0.01,
              gains: ControlGains | None = None) -> FleetTrace:
    """Simulate ``duration`` s of every team of ``fleet`` executing its plan
    (``plans``, in the fleet's order, each found), until every team is at
    its goal. Each team's states are checked against the cell it executes
    at every control step."""
    gains = gains or ControlGains.from_parameters()
    age = ROBOT_PARAMETERS['max_state_age']
    teams = [_Team(s, p, Simulation(s), make_agents(s, p, gains, age))
             for s, p in zip(fleet.teams, plans)]
    traffic = fleet_traffic(fleet, plans)
    trace = FleetTrace([TeamTrace(s.name, len(p.cells)) for s, p in zip(fleet.teams, plans)])
    steps = int(round(period / TIMESTEP))
    touching: set = set()
    t = 0.0
    while t < duration - 1e-9 and not trace.reached_goal:
        for team, tt in zip(teams, trace.teams):
            _control(team, tt, traffic, t, period)
        for _ in range(steps):
            for team in teams:
                _physics_step(team, traffic)
        touching = _between_teams(teams, touching, trace)
        t = teams[0].sim.time
        trace.t.append(t)
        for team, tt in zip(teams, trace.teams):
            tt.collisions = team.monitor.count
            _check_goal(team, tt, t)
    trace.reservation_messages = traffic.messages
    return trace


def _control(team: _Team, tt: TeamTrace, traffic: Traffic, t: float, period: float) -> None:
    """One control step of one team: its reservations, then its robots."""
    name = team.scenario.name
    cells = {a.cell for a in team.agents}
    if len(cells) == 1:
        traffic.entered(name, cells.pop())
    if tt.goal_time is None:
        nxt = min(a.cell for a in team.agents) + 1 if traffic.reserved[name] >= 0 else 0
        if not traffic.holds(name, nxt) and nxt < len(team.plan.cells):
            _wait(team, tt, traffic.request(name), t, period)
        else:
            team.waiting = False
    _deliver(team, traffic)
    if traffic.reserved[name] < 0:
        return                                  # not started: its drives brake
    m = measure(team.sim, team.scenario.n_robots)
    for k, agent in enumerate(team.agents):
        answer = agent.answer(MeasuredState(m.t, m.pose, m.twist, m.z[k], m.dz[k]),
                              now=t, t=m.t)
        if answer is None:
            continue
        team.efforts[k] = answer.command.effort
        if answer.announce is not None:
            tt.ready_messages += 1
            team.pending.append((m.t, k, answer.announce))
    _deliver(team, traffic)
    tt.pose.append(m.pose)
    _check_cell(team, tt, m)


def _check_cell(team: _Team, tt: TeamTrace, m) -> None:
    """Record a state outside the cell the whole team executes."""
    cells = {a.cell for a in team.agents}
    if len(cells) != 1:
        return
    c = cells.pop()
    joints = tuple(tuple(m.z[k][3:]) for k in range(team.scenario.n_robots))
    if not team.plan.cells[c].contains(*m.pose, joints):
        tt.violations.append((m.t, c))


def _wait(team: _Team, tt: TeamTrace, other: str | None, t: float, period: float) -> None:
    """Record a refused request (``other``: the team in the way, None:
    granted): the time waited, for whom, and where each wait began."""
    if other is None:
        team.waiting = False
        return
    if not team.waiting:
        x, y, _ = team.sim.object_state().pose
        tt.wait_starts.append((t, float(x), float(y), other))
    team.waiting = True
    tt.waiting += period
    tt.waited_for[other] = tt.waited_for.get(other, 0.0) + period


def _deliver(team: _Team, traffic: Traffic) -> None:
    """Announcements for cells the team holds reach its robots; the others wait."""
    name = team.scenario.name
    keep = []
    for stamp, k, cell in team.pending:
        if traffic.holds(name, cell):
            for agent in team.agents:
                agent.receive_ready(k, cell, stamp)
        else:
            keep.append((stamp, k, cell))
    team.pending = keep


def _physics_step(team: _Team, traffic: Traffic) -> None:
    n = team.scenario.n_robots
    started = traffic.reserved[team.scenario.name] >= 0
    team.sim.step([team.efforts[k] if started and k in team.efforts
                   else team.sim.drive_brake(k, DRIVE_BRAKE_RATE) for k in range(n)], 1)
    team.monitor.update(team.sim.contacts())


def _between_teams(teams: list[_Team], touching: set, trace: FleetTrace) -> set:
    """Record the onsets of contact between teams' footprints (closer than
    CONTACT_DISTANCE); the pairs in contact now."""
    shapes = [_footprint(team) for team in teams]
    now = set()
    for j in range(len(teams)):
        for i in range(j):
            d = shapes[i].distance(shapes[j])
            trace.closest = min(trace.closest, d)
            if d < CONTACT_DISTANCE:
                now.add((i, j))
                if (i, j) not in touching:
                    trace.between.append((teams[0].sim.time, teams[i].scenario.name,
                                          teams[j].scenario.name))
    return now


def _check_goal(team: _Team, tt: TeamTrace, t: float) -> None:
    last = len(team.plan.cells) - 1
    if tt.goal_time is not None or any(a.cell != last for a in team.agents):
        return
    obj = team.sim.object_state()
    if at_goal(obj.pose, obj.twist, team.scenario.goal_object)[0]:
        tt.goal_time = t


def solo_times(fleet: Fleet, plans: list[CellPlan], duration: float) -> list[float | None]:
    """Each team's time to its goal run alone on the floor (s; None: not
    reached): what the fleet's throughput is measured against."""
    out = []
    for s, p in zip(fleet.teams, plans):
        alone = Fleet(fleet.name, fleet.source, fleet.workspace, (s,))
        out.append(run_fleet(alone, [p], duration).teams[0].goal_time)
    return out

