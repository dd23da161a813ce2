"""The MuJoCo model (MJCF), generated from the scenario; nothing hand-edited.

* Walls (the region outside the boundary, within a margin) and obstacles are
  static prisms, triangulated into convex pieces (MuJoCo collides convex
  meshes).
* The object is a body free in the plane: slide x, slide y, hinge z.
* Each robot: a holonomic base (slide x, slide y, hinge z, from the world),
  link 1 rigid on the base at the mount, then each link a child of the
  previous one with a hinge (revolute) or a slide along x (prismatic) at the
  end of the previous link, exactly the format's kinematics.
* The rigid grasp: a weld between each last link and the object, at the
  grasp pose (``relpose`` = the object frame in the last link's frame).
* A motor (effort) actuator on every robot joint, base's three included.

Solver settings (why): the team and the object form closed chains of welds,
which a soft-constraint solver lets drift or ring if the welds are soft or
the step long. We use a 1 ms step with the ``implicitfast`` integrator (stable
with stiff constraints), the Newton solver, stiff welds (solref 0.002 s time
constant, critical damping; solimp 0.99-0.999) and cone ``elliptic``;
``tests/test_sim_model.py`` measures the resulting weld violation.

Collisions: system parts collide with walls and obstacles (contype bits), and
explicit contact pairs are listed for the pairs of parts that the format says
must not overlap; directly joined pairs never generate contacts.
"""
from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np
from shapely.geometry import Polygon, box

from transport_common.bodies import link_inertia, origin_inertia, spatial_inertia_diag
from transport_common.footprint import (
    WALL,
    base_name,
    collision_pairs,
    components,
    convex_pieces,
    geom_name,
    link_name,
    object_name,
    obstacle_name,
)
from transport_common.kinematics import joint_labels, se2, se2_inv
from transport_common.scenario import Scenario

TIMESTEP = 0.001                 # s
HEIGHT = 0.3                     # m, prism height of every body (geometry only)
WALL_MARGIN = 0.5                # m of wall drawn outside the boundary
WELD_SOLREF = '0.002 1'
WELD_SOLIMP = '0.99 0.999 0.0001'

def joint_names(scenario: Scenario, k: int) -> list[str]:
    """Model names of robot k's joints: ``robot_k/`` and its names on the wire
    (transport_common.kinematics.joint_labels)."""
    return [f'robot_{k}/{label}' for label in joint_labels(scenario.robots[k].n_joints)]


def _prism_vertices(pts: np.ndarray) -> str:
    rows = [f'{x:.9g} {y:.9g} {z:.9g}' for z in (-HEIGHT / 2, HEIGHT / 2) for x, y in pts]
    return '  '.join(rows)


def _fmt(*values) -> str:
    return ' '.join(f'{v:.12g}' for v in values)


def _quat_z(yaw: float) -> str:
    return _fmt(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


class _Builder:
    def __init__(self):
        self.assets: list[str] = []
        self.mesh_count = 0

    def mesh(self, pts: np.ndarray) -> str:
        name = f'mesh_{self.mesh_count}'
        self.mesh_count += 1
        self.assets.append(f'<mesh name="{name}" vertex="{_prism_vertices(pts)}"/>')
        return name

    def geoms(self, name: str, shape: np.ndarray, cls: str, rgba: str) -> list[str]:
        out = []
        for i, piece in enumerate(convex_pieces(shape)):
            out.append(f'<geom name={quoteattr(geom_name(name, i))} type="mesh" '
                       f'mesh="{self.mesh(piece)}" class="{cls}" rgba="{rgba}"/>')
        return out


def _inertial(mass: float, com, izz: float) -> str:
    d = spatial_inertia_diag(izz)
    return (f'<inertial pos="{_fmt(com[0], com[1], 0.0)}" mass="{mass:.12g}" '
            f'diaginertia="{_fmt(*d)}"/>')


def generate_mjcf(scenario: Scenario) -> str:
    """The MJCF XML of the scenario's world, object and robots."""
    b = _Builder()
    world = []
    ws = scenario.workspace
    boundary = Polygon(ws.boundary)
    minx, miny, maxx, maxy = boundary.bounds
    walls = box(minx - WALL_MARGIN, miny - WALL_MARGIN, maxx + WALL_MARGIN,
                maxy + WALL_MARGIN).difference(boundary)
    for i, piece in enumerate(convex_pieces(walls)):
        world.append(f'<geom name="{geom_name(WALL, i)}" type="mesh" mesh="{b.mesh(piece)}" '
                     'class="static" rgba=".45 .45 .5 1"/>')
    for i, obs in enumerate(ws.obstacles):
        world += b.geoms(obstacle_name(i), obs, 'static', '.6 .4 .3 1')

    # The object, free in the plane.
    obj = scenario.object
    oi = origin_inertia(obj.mass, obj.inertia)
    body = [f'<body name="{object_name()}">',
            '<joint name="object/x" type="slide" axis="1 0 0"/>',
            '<joint name="object/y" type="slide" axis="0 1 0"/>',
            '<joint name="object/yaw" type="hinge" axis="0 0 1"/>',
            _inertial(oi.mass, oi.com, oi.izz)]
    body += b.geoms(object_name(), obj.shape, 'part', '.9 .7 .1 1')
    body.append('</body>')
    world += body

    actuators, equalities = [], []
    for k, robot in enumerate(scenario.robots):
        names = joint_names(scenario, k)
        bi = origin_inertia(robot.base.mass, robot.base.inertia)
        xml = [f'<body name="{base_name(k)}">',
               f'<joint name="{names[0]}" type="slide" axis="1 0 0"/>',
               f'<joint name="{names[1]}" type="slide" axis="0 1 0"/>',
               f'<joint name="{names[2]}" type="hinge" axis="0 0 1"/>',
               _inertial(bi.mass, bi.com, bi.izz)]
        xml += b.geoms(base_name(k), robot.base.shape, 'part', '.2 .4 .8 1')
        mx, my, myaw = robot.arm.mount
        closing = 0
        for j, link in enumerate(robot.arm.links):
            if j == 0:
                xml.append(f'<body name="{link_name(k, 0)}" pos="{_fmt(mx, my, 0)}" '
                           f'quat="{_quat_z(myaw)}">')
            else:
                prev = robot.arm.links[j - 1]
                joint = robot.arm.joints[j - 1]
                kind = 'hinge" axis="0 0 1' if joint.revolute else 'slide" axis="1 0 0'
                lo, hi = joint.limits
                xml.append(f'<body name="{link_name(k, j)}" pos="{_fmt(prev.length, 0, 0)}">')
                xml.append(f'<joint name="{names[3 + j - 1]}" type="{kind}" limited="true" '
                           f'range="{_fmt(lo, hi)}"/>')
            closing += 1
            li = link_inertia(link)
            xml.append(_inertial(li.mass, li.com, li.izz))
            xml += b.geoms(link_name(k, j), link.shape, 'part', '.3 .6 .9 1')
        last = robot.arm.links[-1]
        xml.append(f'<site name="robot_{k}/ee" pos="{_fmt(last.length, 0, 0)}"/>')
        xml += ['</body>'] * closing
        xml.append('</body>')
        world += xml
        # Object frame in the last link's frame: T(len, 0, 0) * grasp^-1.
        rel = se2(last.length, 0.0, 0.0) @ se2_inv(se2(*robot.grasp))
        ryaw = math.atan2(rel[1, 0], rel[0, 0])
        equalities.append(
            f'<weld name="robot_{k}/grasp" body1="{link_name(k, len(robot.arm.links) - 1)}" '
            f'body2="{object_name()}" relpose="{_fmt(rel[0, 2], rel[1, 2], 0)} {_quat_z(ryaw)}" '
            f'solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>')
        for name in names:
            actuators.append(f'<motor name="{name}/effort" joint="{name}" gear="1"/>')

    comps = components(scenario)
    pairs = []
    piece_names = {c.name: [geom_name(c.name, i) for i in range(len(convex_pieces(c.shape)))]
                   for c in comps}
    for a, bb in collision_pairs(scenario):
        for ga in piece_names[comps[a].name]:
            for gb in piece_names[comps[bb].name]:
                pairs.append(f'<pair geom1={quoteattr(ga)} geom2={quoteattr(gb)}/>')

    return '\n'.join([
        f'<mujoco model={quoteattr(scenario.name)}>',
        '<compiler angle="radian" autolimits="true"/>',
        f'<option timestep="{TIMESTEP}" integrator="implicitfast" solver="Newton" '
        'cone="elliptic" gravity="0 0 -9.81" iterations="100" tolerance="1e-10">',
        '<flag gravity="disable"/>',
        '</option>',
        '<default>',
        '<default class="static"><geom contype="1" conaffinity="2" margin="0.001"/></default>',
        '<default class="part"><geom contype="2" conaffinity="1" margin="0.001"/></default>',
        '<joint damping="0" armature="0"/>',
        '</default>',
        '<asset>', *b.assets, '</asset>',
        '<worldbody>', *world, '</worldbody>',
        '<contact>', *pairs, '</contact>',
        '<equality>', *equalities, '</equality>',
        '<actuator>', *actuators, '</actuator>',
        '</mujoco>'])
