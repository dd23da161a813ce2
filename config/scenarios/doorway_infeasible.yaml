# Infeasible, with a connected workspace: two rooms joined by a doorway 0.6 m
# wide through a 2 m thick wall, off the rooms' centre line. The object (0.3 m
# wide) fits through it, but the robots' 1.2 x 1.2 m bases (pallet movers, wrists
# turning by +-0.5 rad) do not in any orientation, so the configuration space of
# the whole system is disconnected. The goal also asks for a quarter turn. The
# planner must prove it (status infeasible).
name: doorway_infeasible
workspace:
  boundary:
  - [0, 0]
  - [15, 0]
  - [15, 10]
  - [0, 10]
  obstacles:
  - - [6.5, 0]
    - [8.5, 0]
    - [8.5, 6.7]
    - [6.5, 6.7]
  - - [6.5, 7.3]
    - [8.5, 7.3]
    - [8.5, 10]
    - [6.5, 10]
object:
  shape:
  - [-0.6, -0.15]
  - [0.6, -0.15]
  - [0.6, 0.15]
  - [-0.6, 0.15]
  mass: 1.0
  inertia: 1.0
robots:
- grasp: [0.6, 0.0, 3.14159265]
  base:
    shape:
    - [-0.6, -0.6]
    - [0.6, -0.6]
    - [0.6, 0.6]
    - [-0.6, 0.6]
    mass: 80.0
    inertia: 8.0
  arm:
    mount: [0.6, 0.0, 0.0]
    links:
    - length: 0.05
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
      mass: 0.5
      inertia: 0.001
    - length: 0.35
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
      mass: 1.0
      inertia: 0.01
    joints:
    - type: revolute
      limits: &id001 [-0.5, 0.5]
- grasp: [-0.6, 0.0, 0.0]
  base:
    shape:
    - [-0.6, -0.6]
    - [0.6, -0.6]
    - [0.6, 0.6]
    - [-0.6, 0.6]
    mass: 80.0
    inertia: 8.0
  arm:
    mount: [0.6, 0.0, 0.0]
    links:
    - length: 0.05
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
      mass: 0.5
      inertia: 0.001
    - length: 0.35
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
      mass: 1.0
      inertia: 0.01
    joints:
    - type: revolute
      limits: *id001
start:
  object: [3.25, 4.0, 0.0]
  joints:
  - [0.0]
  - [0.0]
goal:
  object: [11.75, 4.0, 1.5707963]
