"""The N independent control laws on the full dynamics (MuJoCo, welds),
without ROS: invariance of every cell, completed transitions, convergence,
one ready announcement per robot per transition, no need for synchronised
clocks, and a start near a cell's boundary."""
import math

import numpy as np
import pytest
from shapely.geometry import MultiPolygon, Point, box

from scenario_fixtures import SCENARIOS
from transport_common.footprint import is_free
from transport_common.plan import PlanCell
from transport_common.scenario import Configuration, load_scenario
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_robot.controller import RobotController
from transport_system import closed_loop
from transport_system.closed_loop import MeasurementFaults

DURATION = 20.0      # s of simulated time at most: the runs end at the goal
# s: the nodes' control period (100 Hz, config/parameters.yaml's
# control_period in both modes); the physics steps at 1 ms and the closed
# loop checks every one against the cell, as the simulator node does.
PERIOD = 0.01
PAPER_PERIOD = 0.001  # s: the paper's 1 kHz
SAMPLE_EVERY = 0.2   # s between the states checked against the obstacles themselves
POSITION_TOL = 0.01  # m
ANGLE_TOL = 0.01     # rad


@pytest.fixture(scope='module')
def pillar():
    scenario = load_scenario(SCENARIOS / 'pillar_room.yaml')
    plan = plan_scenario(scenario, PlannerConfig()).plan
    assert plan.status == 'found' and len(plan.cells) >= 2
    assert any(p.interiors for c in plan.cells for p in c.region.geoms)  # a hole
    return scenario, plan


@pytest.fixture(scope='module')
def nominal(pillar):
    scenario, plan = pillar
    return closed_loop.run(scenario, plan, DURATION, PERIOD, stop_at_goal=True)


def _final_errors(scenario, trace):
    x, y, th = trace.pose[-1]
    gx, gy, gt = scenario.goal_object
    return math.hypot(x - gx, y - gy), abs(math.remainder(th - gt, 2 * math.pi))


def test_invariance_transitions_and_convergence(pillar, nominal):
    scenario, plan = pillar
    trace, _, _ = nominal
    assert trace.goal_time is not None and trace.violations == []
    assert trace.cells[-1] == [len(plan.cells) - 1] * scenario.n_robots
    pos_err, ang_err = _final_errors(scenario, trace)
    assert pos_err < POSITION_TOL and ang_err < ANGLE_TOL
    # Ground truth too: every sampled configuration was free.
    every = round(SAMPLE_EVERY / PERIOD)
    for pose, joints in zip(trace.pose[::every], trace.joints[::every]):
        assert is_free(scenario, Configuration(*pose, joints=joints))


def test_exactly_one_announcement_per_robot_per_transition(pillar, nominal):
    scenario, plan = pillar
    trace, _, _ = nominal
    got = sorted((k, cell) for _, k, cell in trace.announcements)
    assert got == sorted((k, c) for k in range(scenario.n_robots)
                         for c in range(1, len(plan.cells)))


def test_clock_offsets_change_nothing(pillar, nominal):
    scenario, plan = pillar
    trace, _, _ = nominal
    shifted, _, _ = closed_loop.run(scenario, plan, DURATION, PERIOD,
                                    clock_offsets=[0.0, 1234.5678], stop_at_goal=True)
    assert shifted.violations == []
    # the same run, to the same state at the goal at the same time
    assert shifted.goal_time is not None and shifted.goal_time == trace.goal_time
    assert np.allclose(shifted.pose[-1], trace.pose[-1], atol=1e-6)
    assert [a[2] for a in shifted.announcements] == [a[2] for a in trace.announcements]


@pytest.mark.parametrize('when', ['waiting', 'executing'])
def test_a_restarted_controller_works_out_the_current_cell(pillar, nominal, when):
    """A robot's controller rebuilt mid-transport from the plan and the other's
    latest announcement only: between the announcements and the switch they
    cause, and after both switched."""
    scenario, plan = pillar
    trace, agents, _ = nominal
    last = max(t for t, k, cell in trace.announcements if cell == 1)
    # 'waiting': the first control step after the announcement, before the
    # switch it causes ready_delay after it.
    at = {'waiting': last + 0.25 * agents[0].gains.ready_delay, 'executing': last + 0.5}[when]
    restarted, _, _ = closed_loop.run(scenario, plan, DURATION, PERIOD, restart=(at, 1),
                                      stop_at_goal=True)
    assert restarted.goal_time is not None and restarted.violations == []
    assert restarted.cells[-1] == [len(plan.cells) - 1] * scenario.n_robots
    pos_err, ang_err = _final_errors(scenario, restarted)
    assert pos_err < POSITION_TOL and ang_err < ANGLE_TOL


def test_resume_cell_from_the_others_announcements(pillar):
    scenario, plan = pillar
    ctrl = RobotController(scenario, plan, 1)
    start_q = scenario.start_joints[1]
    assert ctrl.resume_cell(scenario.start_object, start_q) == (0, False)   # a fresh start
    ctrl.receive_ready(0, 1, 0.0)
    # The other is ready for cell 1; this robot's state is only in cell 0: join it there.
    assert not plan.cells[1].contains(*scenario.start_object, scenario.start_joints)
    assert ctrl.resume_cell(scenario.start_object, start_q) == (0, False)
    # In cell 1 (a point of its region, the middle of its boxes): start there
    # and announce it.
    cell = plan.cells[1]
    mid = [0.5 * (lo + hi) for lo, hi in cell.joints[1]]
    inside = cell.region.geoms[0].representative_point()
    pose = (inside.x, inside.y, 0.5 * sum(cell.theta))
    assert ctrl.resume_cell(pose, mid) == (1, True)


@pytest.mark.parametrize('period, faults', [
    (PAPER_PERIOD, MeasurementFaults(drop=0.2, seed=3)),
    (0.01, MeasurementFaults(delay=0.01, noise=0.002, seed=1)),
    # Noise at 200 Hz, which once made one robot's team brake fire at the start
    # (a too-short window) and the team diverge: no brake at all now.
    (0.005, MeasurementFaults(noise=0.002, seed=2))],
    ids=['a-fifth-of-measurements-lost', '100-Hz-control-10-ms-late-and-noisy',
         '200-Hz-control-noisy'])
def test_lost_late_or_noisy_measurements_still_complete(pillar, period, faults):
    """Each robot independently misses measurements (holding its last
    command), or controls at 100 Hz on measurements 10 ms late with 2 mm /
    2 mrad of noise (predicting them forward from its own commands): the
    transport completes inside its cells with small internal forces."""
    scenario, plan = pillar
    trace, _, _ = closed_loop.run(scenario, plan, 30.0, period, faults=faults,
                                  stop_at_goal=True)
    assert trace.goal_time is not None and trace.violations == []
    assert trace.collisions == 0 and not trace.diverged and trace.brakes == 0
    assert trace.max_internal_force < 50.0  # N; under 1 N without faults


def test_start_near_the_boundary_of_the_first_cell(pillar):
    scenario, plan = pillar
    cell = plan.cells[0]
    region = cell.region.geoms[0]
    # 5 cm inside the region's outer boundary, below the scenario's start. The
    # governor creeps while its energy margin (the clearance) is small, so this
    # run takes longer to arrive (docs/method.md, "observed behaviour").
    inner = region.buffer(-0.05).exterior
    p = inner.interpolate(inner.project(Point(scenario.start_object[0], 0.0)))
    start = Configuration(p.x, p.y, scenario.start_object[2], scenario.start_joints)
    assert cell.contains(p.x, p.y, start.theta, start.joints) and is_free(scenario, start)
    trace, _, _ = closed_loop.run(scenario, plan, 25.0, PERIOD, start=start, stop_at_goal=True)
    assert trace.goal_time is not None and trace.violations == []
    pos_err, ang_err = _final_errors(scenario, trace)
    assert pos_err < POSITION_TOL and ang_err < ANGLE_TOL


def test_warehouse_transport_completes(planned):
    """The paper's Section 6 set-up: through both tight corners, the object
    turning by about pi, every transition completed inside its cells."""
    scenario, plan = planned('warehouse')
    assert plan.status == 'found'
    # About 19 s of simulated time on today's plan; ends at the goal (at rest
    # within the tolerances the errors below are held to).
    trace, _, _ = closed_loop.run(scenario, plan, 180.0, PERIOD, stop_at_goal=True)
    assert trace.goal_time is not None and trace.violations == []
    assert trace.cells[-1] == [len(plan.cells) - 1] * scenario.n_robots
    pos_err, ang_err = _final_errors(scenario, trace)
    assert pos_err < POSITION_TOL and ang_err < ANGLE_TOL
    assert trace.max_grasp_violation < 0.01


@pytest.mark.parametrize('team_brake, middle_cap', [(True, 0.0), (False, 0.0), (True, 1.0)],
                         ids=['team-brake', 'no-team-brake', 'team-brake-middle-route'])
def test_a_stopped_teammate_makes_the_others_brake(pillar, team_brake, middle_cap):
    # Robot 1 stops for 300 ms at 3 s (its drives brake after command_timeout),
    # the object under way: with the team brake robot 0 notices and brakes
    # too, and the grasps carry little from then on; without it robot 0 drives
    # the object on against the braking teammate. Both robots then end the
    # brake on the same measured rest (docs/method.md, "Team brake"): when
    # each ended it on its own estimate, the one back from the stop resumed
    # while the other still braked, and the grasps carried up to 96 N.
    scenario, plan = pillar
    values = {'governor_middle_cap': middle_cap}
    if not team_brake:
        values['mismatch_accel'] = 0.0
    gains = closed_loop.ControlGains.from_parameters(values)
    freeze = closed_loop.Freeze(3.0, 0.3, 1)
    trace, _, _ = closed_loop.run(scenario, plan, 40.0, period=0.01, freeze=freeze,
                                  gains=gains, stop_at_goal=True)
    assert trace.goal_time is not None and not trace.violations and trace.collisions == 0
    internal = np.array(trace.internal)
    t = np.array(trace.t)[:len(internal)]
    # Noticed within 0.1 s of the drives' timeout: from then on 4.6 N on
    # today's plan and gains (3.2 N with the middle route), against 96 N
    # without the team brake. The drives brake until the stopped robot's
    # first command after the stop, as the simulator's watchdog does: when
    # the harness ended the brake at the stop's nominal end, the robot's
    # 300 ms old command acted for one more control period (43.4 N with the
    # middle route).
    noticed = internal[t >= freeze.start + closed_loop.COMMAND_TIMEOUT + 0.1]
    if team_brake:
        assert trace.brakes > 0 and noticed.max() < 25.0
    else:
        assert trace.brakes == 0 and noticed.max() > 40.0


def test_states_between_control_steps_are_checked_against_the_cell():
    # With a control period of several physics steps the closed loop checks
    # the steps between two control steps too: one that leaves the cell's
    # region (x = 1.2 m, the region ends at 1 m) is recorded with its time.
    cell = PlanCell((-0.1, 0.1), (((-0.5, 0.5),),), MultiPolygon([box(0.0, 0.0, 1.0, 1.0)]))
    states = [closed_loop._Measurement(0.001 * i, np.array([x, 0.5, 0.0]), np.zeros(3),
                                       [np.array([x, 0.5, 0.0, 0.1])], [np.zeros(4)])
              for i, x in enumerate([0.5, 0.9, 1.2, 0.8])]
    trace = closed_loop.Trace()
    closed_loop._check_between(cell, 3, states, 1, trace)
    assert [(t, k) for t, k, _, _ in trace.violations] == [(0.002, 3)]
