# The warehouse team of config/scenarios/warehouse.yaml in a small hall
# (hall_map.yaml beside this file), from one side of the box to the other:
# a hard case: its arms turn in place at the goal for 8.7 s (bench/maps/README.md).
# Units: m, rad, kg (REP 103).
name: tight_hall
workspace:
  map: hall_map.yaml   # relative to this file; a map_server YAML or a MovingAI .map
object:
  shape: [[-0.6, -0.15], [0.6, -0.15], [0.6, 0.15], [-0.6, 0.15]]
  mass: 1.0
  inertia: 1.0
robots:
  - grasp: [0.6, 0.0, 3.14159265]
    base:
      shape: [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]
      mass: 20.0
      inertia: 0.6
    arm:
      mount: [0.2, 0.0, 0.0]
      links:
        - length: 0.05
          shape: [[0, -0.05], [0.05, -0.05], [0.05, 0.05], [0, 0.05]]
          mass: 0.5
          inertia: 0.001
        - length: 0.35
          shape: [[0, -0.04], [0.35, -0.04], [0.35, 0.04], [0, 0.04]]
          mass: 1.0
          inertia: 0.01
      joints:
        - type: revolute
          limits: [-1.8, 1.8]
  - grasp: [-0.6, 0.0, 0.0]
    base:
      shape: [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]
      mass: 20.0
      inertia: 0.6
    arm:
      mount: [0.2, 0.0, 0.0]
      links:
        - length: 0.05
          shape: [[0, -0.05], [0.05, -0.05], [0.05, 0.05], [0, 0.05]]
          mass: 0.5
          inertia: 0.001
        - length: 0.35
          shape: [[0, -0.04], [0.35, -0.04], [0.35, 0.04], [0, 0.04]]
          mass: 1.0
          inertia: 0.01
      joints:
        - type: revolute
          limits: [-1.8, 1.8]
start:
  object: [1.6, 1.1, 0.0]
  joints: [[0.0], [0.0]]
goal:
  object: [4.8, 2.9, 0.0]
