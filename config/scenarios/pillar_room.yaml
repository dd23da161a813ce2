# A room with a free-standing pillar in the middle: the planner's cells have
# the pillar as a hole in their regions, which the harmonic maps collapse to a
# point. The team crosses the room diagonally past the pillar and turns by
# 1.2 rad. Used by the controller's closed-loop tests.
name: pillar_room
workspace:
  boundary:
  - [0, 0]
  - [11, 0]
  - [11, 9]
  - [0, 9]
  obstacles:
  - - [5.0, 4.0]
    - [6.0, 4.0]
    - [6.0, 5.0]
    - [5.0, 5.0]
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
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
    mass: 20.0
    inertia: 0.6
  arm:
    mount: [0.2, 0.0, 0.0]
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
      limits: [-1.8, 1.8]
- grasp: [-0.6, 0.0, 0.0]
  base:
    shape:
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
    mass: 20.0
    inertia: 0.6
  arm:
    mount: [0.2, 0.0, 0.0]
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
      limits: [-1.8, 1.8]
start:
  object: [2.5, 2.5, 0.0]
  joints:
  - [0.0]
  - [0.0]
goal:
  object: [8.5, 6.5, 1.2]
