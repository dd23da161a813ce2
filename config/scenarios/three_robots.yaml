# Three robots carry a triangular object (side 1.04 m), each grasping the middle
# of one side, around a shelf block in the middle of a 9 x 7 m room, turning the
# object by 2 rad on the way. The configuration space is 6-D (x, y, theta and
# one joint per robot).
name: three_robots
workspace:
  boundary:
  - [0, 0]
  - [9, 0]
  - [9, 7]
  - [0, 7]
  obstacles:
  - - [3.8, 2.6]
    - [5.2, 2.6]
    - [5.2, 4.4]
    - [3.8, 4.4]
object:
  shape:
  - [0.6, 0.0]
  - [-0.3, 0.5196]
  - [-0.3, -0.5196]
  mass: 1.5
  inertia: 0.5
robots:
- grasp: [0.15, 0.2598, -2.094395]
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
- grasp: [-0.3, 0.0, 0.0]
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
- grasp: [0.15, -0.2598, 2.094395]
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
  object: [1.8, 1.8, 0.0]
  joints:
  - [0.0]
  - [0.0]
  - [0.0]
goal:
  object: [7.0, 5.2, 2.0]
