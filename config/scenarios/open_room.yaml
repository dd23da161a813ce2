# A short feasible scenario: the warehouse team crosses an open room past a
# pillar against the bottom wall and turns by 1 rad. Plans in about a second;
# used by the fast tests.
name: open_room
workspace:
  boundary:
  - [0, 0]
  - [10, 0]
  - [10, 8]
  - [0, 8]
  obstacles:
  - - [4.6, 0.0]
    - [5.4, 0.0]
    - [5.4, 2.0]
    - [4.6, 2.0]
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
  object: [3.0, 4.5, 0.0]
  joints:
  - [0.0]
  - [0.0]
goal:
  object: [7.0, 4.5, 1.0]
