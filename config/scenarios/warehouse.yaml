# The paper's Section 6 set-up (Vlantis et al., Robotics 11(6):148, 2022), rebuilt
# as closely as the text allows: the paper gives the start and goal poses, two robots
# with a 2-link arm and one revolute joint each, and a rectangular object, but not
# the map or the geometry. The geometry follows docs/method.md (object
# 1.2 x 0.3 m grasped at its short ends, links 0.05 m and 0.35 m, bases 0.4 x 0.4 m,
# joints within +-1.8 rad); the map is a 7 x 9.6 m warehouse with shelf blocks:
# a 1.8 m aisle on the left, a 1.8 m cross aisle at the top and a 1.7 m bay on the
# right, so the 2.8 m long team must turn two tight corners (the object turning by
# about pi) and fold its arms to do so. Units: m, rad, kg (REP 103).
name: warehouse
workspace:
  boundary: [[0, 0], [7, 0], [7, 9.6], [0, 9.6]]
  obstacles:
    - [[1.8, 0.0], [4.2, 0.0], [4.2, 6.6], [1.8, 6.6]]   # central shelf block
    - [[0.0, 8.4], [4.2, 8.4], [4.2, 9.6], [0.0, 9.6]]   # shelves along the top wall
    - [[5.9, 0.0], [7.0, 0.0], [7.0, 9.6], [5.9, 9.6]]   # shelves along the right wall
    - [[0.0, 0.0], [1.8, 0.0], [1.8, 0.3], [0.0, 0.3]]   # loading dock kerb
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
  object: [0.9, 2.0, 1.57]
  joints: [[0.0], [0.0]]
goal:
  object: [5.0, 8.0, 4.663]
