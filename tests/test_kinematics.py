"""Kinematics and the collision rule against hand-computed poses."""
import math

import numpy as np
import pytest

from scenario_fixtures import SCENARIOS, variant, write
from transport_common.footprint import (
    collision_pairs,
    components,
    configuration_problems,
    joined_pairs,
    placed_polygons,
)
from transport_common.kinematics import (
    base_pose,
    planar_robot_frames,
    pose_of,
    robot_frames,
    se2,
    se2_inv,
    system_frames,
)
from transport_common.scenario import Configuration, load_scenario


@pytest.fixture(scope='module')
def warehouse():
    return load_scenario(SCENARIOS / 'warehouse.yaml')


def test_se2_inverse_and_pose():
    T = se2(1.0, -2.0, 0.7)
    assert np.allclose(T @ se2_inv(T), np.eye(3))
    assert np.allclose(pose_of(T), [1.0, -2.0, 0.7])


def test_base_pose_with_straight_arm(warehouse):
    # Object vertical at (0.9, 2): robot 0 grasps at the object's +x end (yaw pi), so its
    # base centre lies 0.6 (grasp) + 0.6 (mount 0.2 + links 0.05 + 0.35) along the object
    # x axis, i.e. +y in the world, and faces back towards the object (yaw -pi/2).
    obj = (0.9, 2.0, math.pi / 2)
    p0 = base_pose(warehouse.robots[0], obj, np.array([0.0]))
    assert np.allclose(p0[:2], [0.9, 3.2])
    # grasp yaw 3.14159265
    assert math.isclose(math.remainder(p0[2] + math.pi / 2, 2 * math.pi), 0.0, abs_tol=1e-7)
    p1 = base_pose(warehouse.robots[1], obj, np.array([0.0]))
    assert np.allclose(p1, [0.9, 0.8, math.pi / 2])


@pytest.mark.parametrize('q', [-1.2, 0.0, 0.5, 1.7])
def test_base_pose_with_bent_arm(warehouse, q):
    # Robot 1 grasps at (-0.6, 0) with yaw 0; ee in base: mount(0.2) * T(0.05, 0, q) * T(0.35).
    # Hand-derived: base = (-0.6 - 0.35 - 0.25 cos q, 0.25 sin q), yaw -q (object at origin).
    p = base_pose(warehouse.robots[1], (0.0, 0.0, 0.0), np.array([q]))
    assert np.allclose(p, [-0.95 - 0.25 * math.cos(q), 0.25 * math.sin(q), -q])


def test_prismatic_joint(tmp_path):
    def mutate(d):
        d['robots'][1]['arm']['joints'][0] = {'type': 'prismatic', 'limits': [0.0, 0.3]}
    s = load_scenario(write(tmp_path, variant(mutate)))
    # T(length_1 + q, 0, 0): the base moves back by q along the grasp's x axis.
    for q in (0.0, 0.1, 0.3):
        p = base_pose(s.robots[1], (0.0, 0.0, 0.0), np.array([q]))
        assert np.allclose(p, [-0.6 - 0.6 - q, 0.0, 0.0])


def _as_matrices(r, t):
    return se2(t.real, t.imag, np.angle(r))


@pytest.mark.parametrize('prismatic', [False, True])
def test_complex_frames_equal_the_matrix_frames(tmp_path, prismatic):
    def mutate(d):
        d['robots'][1]['arm']['joints'][0] = {'type': 'prismatic', 'limits': [0.0, 0.3]}
    s = load_scenario(write(tmp_path, variant(mutate))) if prismatic else \
        load_scenario(SCENARIOS / 'three_robots.yaml')
    rng = np.random.default_rng(4)
    pose = rng.uniform([-3, -3, -4], [3, 3, 4], (50, 3))
    T_obj = se2(pose[:, 0], pose[:, 1], pose[:, 2])
    for robot in s.robots:
        q = rng.uniform(-1.0, 1.0, (50, robot.n_joints)) * (0.3 if prismatic else 1.0)
        q = np.abs(q) if prismatic else q
        want = robot_frames(robot, T_obj, q)
        base, links = planar_robot_frames(robot, np.exp(1j * pose[:, 2]),
                                          pose[:, 0] + 1j * pose[:, 1], q)
        assert np.allclose(_as_matrices(*base), want.base, atol=1e-12)
        assert len(links) == len(want.links)
        for got, expected in zip(links, want.links):
            assert np.allclose(_as_matrices(*got), expected, atol=1e-12)


def test_end_effector_meets_grasp_for_random_configurations(warehouse):
    rng = np.random.default_rng(1)
    poses = rng.uniform([-5, -5, -4], [5, 5, 4], size=(50, 3))
    joints = [rng.uniform(-1.8, 1.8, size=(50, 1)) for _ in warehouse.robots]
    frames = system_frames(warehouse, poses, joints)
    for robot, rf in zip(warehouse.robots, frames.robots):
        assert np.allclose(rf.ee, frames.object @ se2(*robot.grasp))
        # The chain closes: base * arm * ee offset equals the grasp frame.
        last = rf.links[-1] @ se2(robot.arm.links[-1].length, 0, 0)
        assert np.allclose(last, rf.ee)


def test_link_poses_are_placed_along_the_chain(warehouse):
    c = Configuration(0.0, 0.0, 0.0, ((0.0,), (0.0,)))
    polys = placed_polygons(warehouse, c)
    # Robot 0 at q=0: base centre at (1.2, 0) facing -x; link 1 from x=1.0 to 0.95,
    # link 2 from 0.95 to 0.6 (the grasp point on the object's end).
    assert np.allclose(polys['robot_0/base'].bounds, [1.0, -0.2, 1.4, 0.2])
    assert np.allclose(polys['robot_0/link_1'].bounds, [0.95, -0.05, 1.0, 0.05])
    assert np.allclose(polys['robot_0/link_2'].bounds, [0.6, -0.04, 0.95, 0.04])
    assert np.allclose(polys['object'].bounds, [-0.6, -0.15, 0.6, 0.15])


def test_joined_pairs_follow_the_format(warehouse):
    names = {c.name for c in components(warehouse)}
    assert len(names) == 1 + 2 * 3
    joined = joined_pairs(warehouse)
    assert frozenset(('object', 'robot_0/link_2')) in joined
    assert frozenset(('robot_0/link_1', 'robot_0/link_2')) in joined
    assert frozenset(('robot_0/link_1', 'robot_0/base')) in joined
    assert frozenset(('object', 'robot_0/link_1')) not in joined
    assert frozenset(('robot_0/base', 'robot_0/link_2')) not in joined
    assert len(collision_pairs(warehouse)) == 21 - len(joined)


def test_collision_rule(warehouse):
    free = Configuration(0.9, 2.0, 1.57, ((0.0,), (0.0,)))
    assert configuration_problems(warehouse, free) == []
    # Touching a wall counts: the object's bottom end exactly on the kerb at y = 0.3
    # would need care; instead move the system until a base overlaps the left wall.
    near_wall = Configuration(0.15, 5.0, 1.57, ((0.0,), (0.0,)))
    assert any('boundary' in p for p in configuration_problems(warehouse, near_wall))
    # Arm folded back onto its own base: link 2 (not joined to the base) overlaps it.
    folded = Configuration(0.9, 4.0, 1.57, ((1.8,), (0.0,)))
    probs = configuration_problems(warehouse, folded)
    assert 'robot_0/base overlaps robot_0/link_2' in probs or \
        'robot_0/link_2 overlaps robot_0/base' in probs, probs


def test_touching_an_obstacle_is_a_collision(tmp_path):
    # An object 1.0 x 0.5 m, horizontal: at x = 1.3 its right edge is exactly on the
    # central shelf's left face x = 1.8 (1.3 + 0.5 is exact in floating point): a
    # contact, which the format counts as a collision; 5 cm to the left it is free.
    from transport_common.footprint import object_pose_problems
    shape = [[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]]
    s = load_scenario(write(tmp_path, variant(lambda d: d['object'].update(shape=shape))))
    assert object_pose_problems(s, (1.3, 5.0, 0.0)) == ['object meets workspace.obstacles[0]']
    assert object_pose_problems(s, (1.25, 5.0, 0.0)) == []
