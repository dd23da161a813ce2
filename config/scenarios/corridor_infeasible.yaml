# Infeasible, with a connected workspace: two halls joined by a 4 m long,
# 0.6 m wide corridor. The object (0.3 m wide) passes it lengthwise; the robots
# (1.4 m pallet-mover bases on telescopic, prismatic arms) cannot enter it, so
# no configuration of the team connects the halls. The planner must prove it
# (status infeasible).
name: corridor_infeasible
workspace:
  boundary:
  - [0, 0]
  - [18, 0]
  - [18, 7]
  - [0, 7]
  obstacles:
  - - [7, 0]
    - [11, 0]
    - [11, 3.2]
    - [7, 3.2]
  - - [7, 3.8]
    - [11, 3.8]
    - [11, 7]
    - [7, 7]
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
    - [-0.7, -0.7]
    - [0.7, -0.7]
    - [0.7, 0.7]
    - [-0.7, 0.7]
    mass: 80.0
    inertia: 8.0
  arm:
    mount: [0.7, 0.0, 0.0]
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
    - type: prismatic
      limits: &id001 [0.0, 0.15]
- grasp: [-0.6, 0.0, 0.0]
  base:
    shape:
    - [-0.7, -0.7]
    - [0.7, -0.7]
    - [0.7, 0.7]
    - [-0.7, 0.7]
    mass: 80.0
    inertia: 8.0
  arm:
    mount: [0.7, 0.0, 0.0]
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
    - type: prismatic
      limits: *id001
start:
  object: [3.5, 3.5, 0.0]
  joints:
  - [0.05]
  - [0.05]
goal:
  object: [14.5, 3.5, 0.0]
