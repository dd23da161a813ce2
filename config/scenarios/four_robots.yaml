# Four robots hold a 1 x 1 m square object at the middle of each side and carry
# it around a shelf block in a 12 x 10 m hall, turning it by 0.5 rad. Used by
# the simulator benchmark (bench/sim_speed.py) and as a 4-robot planning case.
name: four_robots
workspace:
  boundary:
  - [0, 0]
  - [12, 0]
  - [12, 10]
  - [0, 10]
  obstacles:
  - - [5.0, 3.5]
    - [7.0, 3.5]
    - [7.0, 6.5]
    - [5.0, 6.5]
object:
  shape:
  - [-0.5, -0.5]
  - [0.5, -0.5]
  - [0.5, 0.5]
  - [-0.5, 0.5]
  mass: 4.0
  inertia: 0.7
robots:
- arm:
    joints:
    - limits: [-1.8, 1.8]
      type: revolute
    links:
    - inertia: 0.001
      length: 0.05
      mass: 0.5
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
    - inertia: 0.01
      length: 0.35
      mass: 1.0
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
    mount: [0.2, 0.0, 0.0]
  base:
    inertia: 0.6
    mass: 20.0
    shape:
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
  grasp: [0.5, 0.0, 3.141593]
- arm:
    joints:
    - limits: [-1.8, 1.8]
      type: revolute
    links:
    - inertia: 0.001
      length: 0.05
      mass: 0.5
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
    - inertia: 0.01
      length: 0.35
      mass: 1.0
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
    mount: [0.2, 0.0, 0.0]
  base:
    inertia: 0.6
    mass: 20.0
    shape:
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
  grasp: [0.0, 0.5, -1.570796]
- arm:
    joints:
    - limits: [-1.8, 1.8]
      type: revolute
    links:
    - inertia: 0.001
      length: 0.05
      mass: 0.5
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
    - inertia: 0.01
      length: 0.35
      mass: 1.0
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
    mount: [0.2, 0.0, 0.0]
  base:
    inertia: 0.6
    mass: 20.0
    shape:
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
  grasp: [-0.5, 0.0, 0.0]
- arm:
    joints:
    - limits: [-1.8, 1.8]
      type: revolute
    links:
    - inertia: 0.001
      length: 0.05
      mass: 0.5
      shape:
      - [0, -0.05]
      - [0.05, -0.05]
      - [0.05, 0.05]
      - [0, 0.05]
    - inertia: 0.01
      length: 0.35
      mass: 1.0
      shape:
      - [0, -0.04]
      - [0.35, -0.04]
      - [0.35, 0.04]
      - [0, 0.04]
    mount: [0.2, 0.0, 0.0]
  base:
    inertia: 0.6
    mass: 20.0
    shape:
    - [-0.2, -0.2]
    - [0.2, -0.2]
    - [0.2, 0.2]
    - [-0.2, 0.2]
  grasp: [-0.0, -0.5, 1.570796]
start:
  object: [2.5, 2.5, 0.0]
  joints:
  - &id001 [0.0]
  - *id001
  - *id001
  - *id001
goal:
  object: [9.5, 7.5, 0.5]
