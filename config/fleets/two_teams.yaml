# Two teams in the open room (open_room.yaml's workspace and team), each
# carrying its own object across the room the other way: north from west to
# east along y = 6, south from east to west along y = 3.2, above the pillar.
# A fleet scenario (docs/scenario-format.md, "Fleets"): ./transport check
# validates it; the nodes take one team's scenario.
name: two_teams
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
teams:
- name: north
  object: &id001
    shape:
    - [-0.6, -0.15]
    - [0.6, -0.15]
    - [0.6, 0.15]
    - [-0.6, 0.15]
    mass: 1.0
    inertia: 1.0
  robots: &id002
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
    object: [2.5, 6.0, 0.0]
    joints: &id003
    - [0.0]
    - [0.0]
  goal:
    object: [7.5, 6.0, 0.0]
- name: south
  object: *id001
  robots: *id002
  start:
    object: [7.5, 3.2, 3.14159265]
    joints: *id003
  goal:
    object: [2.5, 3.2, 3.14159265]
