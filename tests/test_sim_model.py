"""The MuJoCo model generated from the scenario: kinematics, dynamics against
Pinocchio (the controller's model), weld drift, determinism, contacts."""
import math

import mujoco
import numpy as np
import pytest

from scenario_fixtures import SCENARIOS
from transport_common.dynamics import robot_dynamics
from transport_common.footprint import component_transforms, components
from transport_common.kinematics import (
    pose_of,
    quaternion_xyzw_to_yaw,
    se2,
    yaw_to_quaternion_xyzw,
)
from transport_common.scenario import Configuration, load_scenario
from transport_sim.physics import CommandBuffer, SafetyMonitor, Simulation

NAMES = ['warehouse', 'three_robots', 'corridor_infeasible']  # revolute, 3 robots, prismatic


@pytest.fixture(scope='module', params=NAMES)
def sim(request):
    return Simulation(load_scenario(SCENARIOS / f'{request.param}.yaml'))


def _random_config(s, rng):
    joints = tuple(tuple(rng.uniform(*j.limits) for j in r.arm.joints) for r in s.robots)
    return Configuration(rng.uniform(2, 5), rng.uniform(2, 5), rng.uniform(-math.pi, math.pi),
                         joints)


def test_body_poses_equal_the_scenario_kinematics(sim):
    s = sim.scenario
    rng = np.random.default_rng(2)
    for _ in range(10):
        config = _random_config(s, rng)
        sim.reset(config)
        expected = component_transforms(s, config.object_pose, config.joints)
        for comp, T in zip(components(s), expected):
            body = sim.model.body(comp.name).id
            x, y, yaw = pose_of(T)
            assert np.allclose(sim.data.xpos[body][:2], [x, y], atol=1e-9), comp.name
            w, _, _, z = sim.data.xquat[body]
            assert math.isclose(math.remainder(2 * math.atan2(z, w) - yaw, 2 * math.pi), 0.0,
                                abs_tol=1e-9), comp.name
        assert sim.grasp_violation() < 1e-9  # the welds are satisfied at every reset


def test_mass_matrix_and_bias_match_pinocchio(sim):
    s = sim.scenario
    rng = np.random.default_rng(4)
    M = np.zeros((sim.model.nv, sim.model.nv))
    for k, robot in enumerate(s.robots):
        dyn = robot_dynamics(robot)
        qi, vi = sim._robot_q[k], sim._robot_v[k]
        for _ in range(5):
            sim.reset(_random_config(s, rng))
            z = sim.data.qpos[qi].copy()
            sim.data.qvel[:] = rng.normal(size=sim.model.nv)
            mujoco.mj_forward(sim.model, sim.data)
            mujoco.mj_fullM(sim.model, sim.data, M)
            assert np.allclose(M[np.ix_(vi, vi)], dyn.mass_matrix(z), atol=1e-10)
            assert np.allclose(sim.data.qfrc_bias[vi], dyn.bias(z, sim.data.qvel[vi]), atol=1e-10)
            ee = dyn.ee_pose(z)
            assert np.allclose(sim.data.site_xpos[sim._ee_site[k]][:2], ee[:2], atol=1e-10)


# Measured peaks: 0.9 mm (efforts of 5 N std) to 1.7 mm (10 N), at joint-limit and wall
# impacts; between impacts the welds hold to well under a millimetre.
WELD_BOUND = 2.5e-3  # m


def test_welds_hold_under_random_efforts(sim):
    s = sim.scenario
    sim.reset(Configuration(*s.start_object, joints=s.start_joints))
    rng = np.random.default_rng(9)
    worst = 0.0
    for i in range(10000):  # 10 s
        if i % 50 == 0:
            efforts = [rng.normal(0.0, 10.0, 3 + r.n_joints) for r in s.robots]
        sim.step(efforts)
        worst = max(worst, sim.grasp_violation())
    assert worst < WELD_BOUND, worst
    assert np.all(np.isfinite(sim.data.qpos))


def test_same_efforts_same_trajectory():
    s = load_scenario(SCENARIOS / 'warehouse.yaml')
    runs = []
    for _ in range(2):
        sim = Simulation(s)
        rng = np.random.default_rng(1)
        traj = []
        for _ in range(500):
            sim.step([rng.normal(0, 5, 4) for _ in s.robots])
            traj.append(sim.data.qpos.copy())
        runs.append(np.array(traj))
    assert np.array_equal(runs[0], runs[1])


def test_pushing_the_team_into_a_wall_is_reported():
    s = load_scenario(SCENARIOS / 'warehouse.yaml')
    sim = Simulation(s)
    monitor = SafetyMonitor()
    seen = []
    for _ in range(3000):
        sim.step([np.array([-40.0, 0, 0, 0]), np.array([-40.0, 0, 0, 0])])
        seen += monitor.update(sim.contacts())
        if monitor.count:
            break
    assert monitor.count >= 1
    assert any('wall' in (c.body1, c.body2) for c in seen)
    assert all(c.distance <= 0.0 for c in seen)


def test_safety_monitor_counts_each_onset_once():
    from transport_sim.physics import ContactReport
    a = ContactReport('robot_0/base', 'wall', -0.001, (0.0, 0.0, 0.0))
    b = ContactReport('object', 'obstacle_1', -0.002, (0.0, 0.0, 0.0))
    monitor = SafetyMonitor()
    for contacts, total in [([a], 1), ([a], 1), ([a, b], 2), ([b], 2), ([], 2), ([a], 3)]:
        monitor.update(contacts)
        assert monitor.count == total


def test_a_stale_command_is_reported_and_the_drives_brake():
    buf = CommandBuffer([4, 4], timeout=0.1)
    assert buf.effort(0, now=0.0) is None  # none yet
    assert buf.put(0, np.ones(4), stamp=0.0, now=1.0)
    assert np.array_equal(buf.effort(0, now=1.05), np.ones(4))
    assert buf.effort(0, now=1.2) is None   # stale
    assert buf.stale(1.2) == [0, 1]
    assert not buf.put(1, np.array([1.0, np.nan, 0, 0]), stamp=0.0, now=1.0)
    assert not buf.put(1, np.ones(3), stamp=0.0, now=1.0)
    assert not buf.answered(0.0) and buf.missing(0.0) == [1]
    # With a delay a command takes effect at its instant (stamp + delay), a
    # late one at once; a second answer to a stamp (a stop) replaces the first.
    timed = CommandBuffer([1], timeout=1.0, delay=0.01)
    timed.put(0, [1.0], stamp=0.0, now=0.0)
    assert timed.effort(0, now=0.0, t=0.0) == [1.0]       # the first: nothing was in force
    timed.put(0, [2.0], stamp=0.01, now=0.005)
    assert timed.effort(0, now=0.01, t=0.01) == [1.0]     # held until t = 0.02
    assert timed.effort(0, now=0.02, t=0.02) == [2.0]
    timed.put(0, [3.0], stamp=0.02, now=0.021)
    timed.put(0, [4.0], stamp=0.02, now=0.022)            # a stop for the same state
    assert timed.effort(0, now=0.03, t=0.03) == [4.0]
    timed.put(0, [5.0], stamp=0.02, now=0.031)            # its instant is past: at once
    assert timed.effort(0, now=0.031, t=0.03) == [5.0]
    timed.put(0, [6.0], stamp=0.05, now=0.07)             # late: at once
    assert timed.effort(0, now=0.07, t=0.07) == [6.0]
    # The drives' brake opposes each joint's motion and brings the team to rest.
    sim = Simulation(load_scenario(SCENARIOS / 'open_room.yaml'))
    sim.step([np.array([40.0, 0.0, 0.0, 0.0])] * 2, 200)
    moving = sim.robot_state(0).velocity
    assert moving[0] > 0.1
    brake = sim.drive_brake(0, 10.0)
    assert brake[0] < 0.0 and np.all(brake * moving <= 0.0)
    for _ in range(1000):   # 1 s, the brake updated every 1 ms
        sim.step([sim.drive_brake(k, 10.0) for k in range(2)], 1)
    assert np.abs(sim.robot_state(0).velocity).max() < 0.01 * abs(moving[0])


def test_quaternion_conversion_is_xyzw_and_round_trips():
    x, y, z, w = yaw_to_quaternion_xyzw(math.pi / 2)
    assert (x, y) == (0.0, 0.0) and math.isclose(z, math.sqrt(0.5)) and math.isclose(w, z)
    for yaw in (-3.0, -1.2, 0.0, 0.4, 2.9):
        assert math.isclose(quaternion_xyzw_to_yaw(*yaw_to_quaternion_xyzw(yaw)), yaw,
                            abs_tol=1e-12)
    # MuJoCo's w-x-y-z body quaternion of the same yaw, read the same way.
    sim = Simulation(load_scenario(SCENARIOS / 'open_room.yaml'))
    w, x, y, z = sim.data.xquat[sim.model.body('object').id]
    assert math.isclose(quaternion_xyzw_to_yaw(x, y, z, w), sim.object_state().pose[2],
                        abs_tol=1e-12)


def test_a_restored_snapshot_continues_exactly():
    """What the sim node's checkpoint relies on: restoring a snapshot into a
    fresh simulation and stepping gives bit-identical states."""
    s = load_scenario(SCENARIOS / 'open_room.yaml')
    rng = np.random.default_rng(4)
    efforts = [[rng.normal(0, 5, 4) for _ in range(2)] for _ in range(60)]
    a = Simulation(s)
    for u in efforts[:30]:
        a.step(u, 1)
    saved = a.snapshot()
    for u in efforts[30:]:
        a.step(u, 1)
    b = Simulation(s)
    b.restore(saved)
    assert b.time == pytest.approx(0.03)
    for u in efforts[30:]:
        b.step(u, 1)
    assert b.time == a.time
    assert np.array_equal(b.object_state().pose, a.object_state().pose)
    assert np.array_equal(b.robot_state(1).velocity, a.robot_state(1).velocity)
    with pytest.raises(ValueError, match='this model needs'):
        b.restore(saved[:-1])


def test_a_sample_is_the_state_its_diagnostics_describe(sim):
    """Simulation.sample, what the node publishes and records: the object's
    and robots' state, and the grasp diagnostics, against their definitions
    (the residual by the scenario's kinematics, each wrench as the weld's
    generalized force J^T f on the object's dofs) under random efforts."""
    s = sim.scenario
    sim.reset(Configuration(*s.start_object, joints=s.start_joints))
    rng = np.random.default_rng(4)
    m, d = sim.model, sim.data
    obj_v = [m.joint(f'object/{a}').dofadr[0] for a in ('x', 'y', 'yaw')]
    for _ in range(20):
        sim.step([rng.normal(0.0, 20.0, 3 + r.n_joints) for r in s.robots], 25)
        sample = sim.sample()
        assert sample.time == sim.time
        assert np.array_equal(sample.object.pose, sim.object_state().pose)
        residual = 0.0
        for k, robot in enumerate(s.robots):
            assert np.array_equal(sample.robots[k].position, sim.robot_state(k).position)
            want = pose_of(se2(*sample.object.pose) @ se2(*robot.grasp))
            have = d.site_xpos[m.site(f'robot_{k}/ee').id][:2]
            residual = max(residual, float(np.linalg.norm(have - want[:2])))
            weld = m.equality(f'robot_{k}/grasp').id
            rows = [i for i in range(d.nefc)
                    if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
                    and d.efc_id[i] == weld]
            J = d.efc_J[:d.nefc * m.nv].reshape(d.nefc, m.nv)[rows][:, obj_v]
            np.testing.assert_allclose(sample.wrenches[k], J.T @ d.efc_force[rows], atol=1e-9)
        assert sample.grasp_violation == pytest.approx(residual, abs=1e-12)
        assert 0.0 < sample.grasp_violation < WELD_BOUND



def test_the_command_buffer_tells_robots_that_never_sent_a_command():
    from transport_sim.physics import CommandBuffer
    buf = CommandBuffer([3, 3], timeout=0.1)
    assert buf.never_sent() == [0, 1]
    buf.put(1, np.zeros(3), stamp=0.0, now=0.0)
    assert buf.never_sent() == [0] and buf.missing(0.01) == [0, 1]
