# Two teams crossing at a junction of two 8 m aisles (open_room's team),
# each the length of one aisle: east from the west end to the east end,
# north from the south end to the north end. Their ways meet at the
# junction's centre, so one team waits for the other (transport_fleet/traffic.py).
# A fleet scenario (docs/scenario-format.md, "Fleets").
name: crossing
workspace:
  boundary:
  - [0, 0]
  - [20, 0]
  - [20, 20]
  - [0, 20]
  obstacles:
  - - [0, 0]
    - [6, 0]
    - [6, 6]
    - [0, 6]
  - - [14, 0]
    - [20, 0]
    - [20, 6]
    - [14, 6]
  - - [0, 14]
    - [6, 14]
    - [6, 20]
    - [0, 20]
  - - [14, 14]
    - [20, 14]
    - [20, 20]
    - [14, 20]
teams:
- name: east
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
    object: [2.5, 10.0, 0.0]
    joints:
    - [0.0]
    - [0.0]
  goal:
    object: [17.5, 10.0, 0.0]
- name: north
  object: *id001
  robots: *id002
  start:
    object: [10.0, 2.5, 1.5707963268]
    joints:
    - [0.0]
    - [0.0]
  goal:
    object: [10.0, 17.5, 1.5707963268]
