# The parameters of every node: one entry per parameter with its type, default,
# allowed range (or choices) and description. Each node declares exactly these
# (with a ParameterDescriptor carrying the description and range) and refuses
# out-of-range values at start with a clear message. Override them as usual:
#   ros2 run coop_transport planner --ros-args -p scenario:=warehouse -p time_limit:=30.0
# Units: SI (s, m, rad).
planner:
  scenario:
    type: string
    default: ''
    required: true
    description: Scenario YAML file, or the name of a shipped scenario (e.g. warehouse).
  time_limit:
    type: double
    default: 0.0
    range: [0.0, 86400.0]
    description: Wall-time limit of the search, s; reaching it gives status limit. 0 (the default) is none, so that the answer depends only on the input, never on the machine's speed or load; the work limits max_iterations and max_slices bound the search instead.
  max_iterations:
    type: integer
    default: 10000
    range: [1, 100000000]
    description: Work limit on CONNECTCONFIGS iterations (Algorithm 1); reaching it gives status limit.
  max_slices:
    type: integer
    default: 15000
    range: [10, 100000000]
    description: Work limit on the number of leaf slices of the cover (which bounds the planner's memory, about 50 kB a slice); reaching it gives status limit.
  safety_margin:
    type: double
    default: 0.03
    range: [0.0, 1.0]
    description: Inflation of every footprint, m, so that cells keep this clearance from walls and obstacles.
  slice_overlap:
    type: double
    default: 0.05
    range: [0.0, 0.5]
    description: Widening of each slice interval on each side for the controller, rad or m (paper Table 1 uses 0.05-0.1).
  min_slice_fraction:
    type: double
    default: 0.002
    range: [0.00001, 0.5]
    description: Smallest slice width as a fraction of its parameter's domain; refinement stops there (status limit, never a false infeasible).
  min_region_width:
    type: double
    default: 0.15
    range: [0.0, 10.0]
    description: Once a plan is found, its cells whose regions are narrower than this (m, 2 area / perimeter) are refined further, within the limits, so that the controller's governor does not creep; 0 returns the first plan found (the paper's behaviour).
  witness_attempts:
    type: integer
    default: 8
    range: [0, 1000]
    description: Witness searches at most (OMPL RRT-Connect, seeded, bounded by iterations, certified by cells grown round the path; docs/method.md "Witness paths"), interleaved with the decomposition by work; 0 is the paper's search alone. Only the decomposition proves infeasibility.
  witness_room:
    type: double
    default: 0.0
    range: [0.0, 1.0]
    description: Room a witness waypoint asks of the cell that holds it, as a share of its own clearance (at most 5 cm), inside the cell's region (docs/method.md "Room in the cells"); where the way is narrow a cell then holds fewer waypoints and its region is wider, and the governor, whose speed grows with the clearance, does not creep. A cell that cannot give it is grown without it. 0 grows every cell as long as it can be (the fewest cells).
  orientation_splits:
    type: integer
    default: 16
    range: [0, 1000]
    description: Once a plan is found, up to this many of its cells are split in orientation (one half of the interval, or both in turn), where a half kept has a region at least 1.25 times wider (2 area / perimeter) than the cell's, or where the halves leave the object at least 1.25 times and 2 cm more room along its way through the cell (judged below 0.2 m); each half is certified as every cell is (docs/method.md "Orientation splits"). A long object's wide orientation interval narrows its region everywhere, and the governor, whose speed grows with the clearance, then creeps along aisles it could cross at full speed. 0 keeps the plan as found.
  frame_id:
    type: string
    default: map
    description: World frame of the plan and its markers.
  key_file:
    type: string
    default: ''
    description: File of the run's key (64 hex digits, mode 0600; ./transport run and serve make one per run). With it every plan is signed with an HMAC (docs/robustness.md, "Authentication"); empty runs unauthenticated, and the node says so.
  map_topic:
    type: string
    default: ''
    description: A latched nav_msgs/OccupancyGrid topic (e.g. /map, as map_server serves it) whose map replaces the scenario's workspace (conservative polygons, as from a map file; docs/scenario-format.md "In short, maps, kinematics and validation"); empty (the default) is the scenario's own workspace. The node waits up to map_timeout for it.
  map_timeout:
    type: double
    default: 60.0
    range: [0.1, 86400.0]
    description: Wall time to wait for the map on map_topic at start, s; without it the node stops (exit 2) rather than start on the wrong walls.
  serve:
    type: bool
    default: false
    description: Serve goals (docs/usage.md, "Goals as actions"); the action server /transport_object (transport_msgs/action/TransportObject) takes goals one after another, each planned from the system's current state and published on /plan with the next plan_id; the scenario's goal is the first. false plans the scenario once (./transport run).
  no_progress_time:
    type: double
    default: 60.0
    range: [1.0, 86400.0]
    description: Serving goals, simulated seconds with neither a transition nor the object coming 1 cm closer to its current target before the goal ends as stalled (the robots then brake and hold).
robot:
  scenario:
    type: string
    default: ''
    required: true
    description: Scenario YAML file, or the name of a shipped scenario.
  key_file:
    type: string
    default: ''
    description: File of the run's key (64 hex digits, mode 0600; ./transport run and serve make one per run). With it this robot signs its announcements and drops every /plan and /ready message without a valid authenticator, or replayed, logging once per sender (docs/robustness.md, "Authentication"); empty runs unauthenticated, and the node says so.
  robot_id:
    type: integer
    default: 0
    range: [0, 1023]
    description: Index of this robot in the scenario's robots list (node namespace robot_<id>).
  state_timeout:
    type: double
    default: 0.5
    range: [0.01, 60.0]
    description: Wall time without a new state (object odometry and own joint states) after which the robot stops (zero effort, throttled warning), s.
  max_state_age:
    type: double
    default: 0.05
    range: [0.0005, 10.0]
    description: Under use_sim_time, the oldest state acted on, s (on the node's clock, /clock); a younger one is predicted forward to now from the robot's own past commands, an older one is braked on (throttled warning). See docs/robustness.md.
  command_lead:
    type: double
    default: 0.0
    range: [0.0, 1.0]
    description: How long after the stamp of the state it answers this robot's command takes effect, s; each command is computed for that instant from the state predicted to it, so that the team's commands for one instant agree. 0 in lockstep mode (the world waits for the answers); in realtime mode the simulator's command_delay, which ./transport run and the launch file pass. See docs/robustness.md.
  governor_k_p:
    type: double
    default: 50.0
    range: [0.01, 10000.0]
    description: Position law's stiffness K_p, 1/s^2 (paper Eq. 14a, Table 2 value 50).
  governor_xi:
    type: double
    default: 5.0
    range: [0.0, 1000.0]
    description: Position law's damping xi, 1/s (paper Eq. 14a, Table 2 value 5).
  governor_k_g:
    type: double
    default: 5.0
    range: [0.0001, 10000.0]
    description: Reference governor's speed gain k_G, m/s per J/kg (paper Eq. 14b, K_p,G = 5 of Table 2; docs/method.md on the reading).
  governor_max_speed:
    type: double
    default: 1.0
    range: [0.001, 100.0]
    description: Reference governor's speed cap, m/s, beyond the paper (docs/method.md); Eq. 14b's field speed grows with the distance to the target (4 m/s across a room), a slower governor is as safe.
  governor_field_gain:
    type: double
    default: 4.0
    range: [0.001, 100.0]
    description: Gain k_v on the harmonic-map field in the reference governor's speed, 1/s, beyond the paper (1 there; docs/method.md, Governor field gain); the field's magnitude is about the distance to the target, so at 1 the governor nears each target at 1/s; any positive gain is as safe (the speed stays under k_G times the energy margin).
  governor_margin_rate:
    type: double
    default: 10.0
    range: [0.0, 1000.0]
    description: Margin bound kappa of the reference governor, 1/s, beyond the paper (docs/method.md, Governor margin bound); where the paper's speed bound k_G times the energy margin (Eq. 14b) is lower, the governor may go as fast as keeps that margin from falling faster than at this rate, so it stays non-negative; near a region's edge the paper's bound shrinks with the squared clearance even for motion along the edge, this one does not. 0 is the paper's law.
  governor_middle_cap:
    type: double
    default: 1.0
    range: [0.0, 10.0]
    description: The middle route's cap, m, beyond the paper (docs/method.md, Middle route); above 0 the governor follows, in each cell, the way to the cell's target of least cost over a grid of the region, a step ds costing ds / min(clearance, this), so the object keeps to the middle of ways up to twice this wide and this far from the edges of wider ones, unless that way is more than twice as long as the fastest (a step costing about the governor's time), then the fastest; 0 is Eq. 13's straight line in the disk (with the route round the holes).
  governor_recovery_rate:
    type: double
    default: 5.0
    range: [0.0, 1000.0]
    description: Rate at which the reference governor moves towards the object once its energy margin (paper Eq. 15) has been negative for governor_recovery_delay, 1/s, beyond the paper (docs/method.md, Governor recovery); 0 is the paper's law, under which two robots' governors, disagreeing after noise or loss, can stall the object for good in a narrow cell.
  governor_recovery_delay:
    type: double
    default: 1.0
    range: [0.0, 1000.0]
    description: How long the energy margin must have been negative before the governor's recovery acts, s; a brief dip (noise) is left to the paper's law, which holds the governor where it is, deeper in the region than an object pushed towards a wall.
  lambda_theta:
    type: double
    default: 2.0
    range: [0.01, 100.0]
    description: Contraction rate of the orientation's performance functions, 1/s (paper Eq. 17, Table 2 value 2; 4 takes a turning cell in half the time at four to eight times the internal force, docs/method.md, "Speed").
  k1_theta:
    type: double
    default: 1.0
    range: [0.001, 1000.0]
    description: Orientation PPC gain K1 (paper Eq. 19, Table 2 value 1).
  k2_theta:
    type: double
    default: 1.0
    range: [0.001, 1000.0]
    description: Orientation PPC gain K2 before the damping term (paper Eq. 18, Table 2 value 1).
  lambda_q:
    type: double
    default: 2.0
    range: [0.01, 100.0]
    description: Contraction rate of the joints' performance functions, 1/s (paper Eq. 39, Table 2 value 2).
  funnel_accel:
    type: double
    default: 3.0
    range: [0.0, 1000.0]
    description: A cell's funnels contract faster than lambda_theta / lambda_q when the move is short, up to this nominal peak acceleration (travel x rate^2), rad/s^2 or m/s^2, fixed per cell from its first state, beyond the paper (docs/method.md, Rate per cell); 0 keeps the paper's lambdas (docs/benchmarks.md, Speed, for what each costs and gives).
  max_funnel_rate:
    type: double
    default: 6.0
    range: [0.01, 100.0]
    description: The largest contraction rate funnel_accel may raise a cell's funnel to, 1/s.
  k1_q:
    type: double
    default: 1.0
    range: [0.001, 1000.0]
    description: Joint PPC gain K1 (paper Eq. 37, Table 2 value 1).
  k2_q:
    type: double
    default: 1.0
    range: [0.001, 1000.0]
    description: Joint PPC gain K2 before the damping term (paper Eq. 36, Table 2 value 1).
  damping:
    type: double
    default: 0.7
    range: [0.0, 10.0]
    description: Damping ratio zeta of the PPC loops, beyond the paper (docs/method.md, Damping); K2 = k2 + 2 zeta a(x, t) with a of Eq. 20. 0 is the paper's law, which rings at every transition and fails from 2 ms of delay.
  ppc_bandwidth:
    type: double
    default: 40.0
    range: [0.0, 100000.0]
    description: Largest natural frequency of the PPC loops, rad/s, beyond the paper (docs/method.md, Bandwidth); a weight on Eq. 18's stiffness term, fixed per cell, keeps it there (near a performance function a = 1/(x - rho) grows without bound, and a loop sampled at 100 Hz diverges above about 150 rad/s). 0 is the paper's law.
  funnel_moving_start:
    type: bool
    default: true
    description: Start each cell's PPC funnels from the state's rate as well as its place, beyond the paper (docs/method.md, Smooth funnels); the reference z1 tracks then begins at the measured rate of z1, so a cell begun in motion (ready_speed) commands no step of angular or joint acceleration; its rate is shrunk where the reference would otherwise go further towards a performance function than z1 = 2. false starts the reference at rest, and the law brakes the state's rate at the cell's first step.
  funnel_lead:
    type: double
    default: 0.0
    range: [0.0, 0.45]
    description: How far a cell's orientation and joint funnels lead the state past the middle of their ready interval (the overlap with the next cell less the ready margin) towards the next cell's goal interval, as a share of the ready interval's width (below 0.5, so the state still reaches it), beyond the paper (docs/method.md, Funnels that lead); the state reaches the interval sooner and enters the next cell deeper inside, so a chain of cells that reconfigures the team in place is passed without stopping at each. The last cell's funnels end at the goal's middle. 0 (the default) is the paper's end at the middle; 0.25 takes the warehouse 18.85 -> 17.47 s and tight_hall 26.56 -> 23.17 s in lock-step (docs/benchmarks.md, Funnels that lead) but raises the force under measurement loss, and from 0.3 a robot killed and restarted in the first cell brakes its arm out of the cell (docs/method.md, Funnels that lead); use it with ready_entry_accel.
  brake_rate:
    type: double
    default: 10.0
    range: [0.1, 1000.0]
    description: Exponential rate at which a brake drives the object's and the joints' velocities to rest, 1/s (docs/method.md, Safe stop).
  filter_position_time:
    type: double
    default: 0.05
    range: [0.0, 10.0]
    description: Time constant with which a measured position, orientation or joint position corrects the robot's own prediction of it, s, beyond the paper (docs/method.md, Noise); 0 takes every measurement as it is.
  filter_velocity_time:
    type: double
    default: 0.05
    range: [0.0, 10.0]
    description: Likewise for the measured velocities, s.
  mismatch_accel:
    type: double
    default: 2.0
    range: [0.0, 10000.0]
    description: The object's acceleration off what this robot commanded (its measured velocity change over mismatch_time against the change its own commands make), m/s^2 or rad/s^2, beyond which it brakes with the team (a teammate that stopped following the law, whose drives brake), beyond the paper (docs/method.md, Team brake); it controls again once the measured object is at rest, and a robot back from a gap in its states (over 0.1 s) first brakes the same way; 0 turns the team brake off.
  mismatch_time:
    type: double
    default: 0.05
    range: [0.001, 10.0]
    description: The window over which that acceleration mismatch is measured, s.
  ready_margin_p:
    type: double
    default: 0.02
    range: [0.0, 1.0]
    description: A robot announces ready once the object's position is inside the transition's goal set eroded by this, m.
  ready_margin_theta:
    type: double
    default: 0.01
    range: [0.0, 1.0]
    description: Likewise for the orientation's goal interval, rad.
  ready_margin_q:
    type: double
    default: 0.01
    range: [0.0, 1.0]
    description: Likewise for each joint's goal interval, rad or m.
  ready_speed:
    type: double
    default: 0.6
    range: [0.0, 10.0]
    description: A robot announces ready only below this object speed, m/s and rad/s, and only where the next cell's energy margin at that velocity is positive, so transitions happen in motion (0.6 since 2026-12-21, 0.3 before; 0.05, transitions near rest, takes the warehouse a quarter longer; docs/method.md, "Speed").
  ready_room:
    type: double
    default: 0.5
    range: [0.0, 0.9]
    description: A robot announces ready only where the object has room in the next cell, its clearance in the next cell's region, all the way to the transition point, at least this share of the point's clearance there (counted up to 0.17 m, where the governor reaches its speed cap), so the next cell's governor does not start beside an edge it would crawl along; 0 announces anywhere in the goal set (docs/method.md, "Room to switch").
  ready_entry_accel:
    type: double
    default: 0.0
    range: [0.0, 1000.0]
    description: A robot announces ready only where the next cell's funnels, started in motion, ask the orientation and each joint for at most this acceleration at once, rad/s^2 or m/s^2 (about x'^2 / e, e the state's distance to the next box's nearer edge), beyond the paper (docs/method.md, Funnels that lead); 0 (the default) leaves the switch to ready_speed alone; 3 with funnel_lead > 0, which otherwise brings the states to a switch fast near the next box's edge (23 N of internal force on three_robots).
  rest_speed:
    type: double
    default: 0.05
    range: [0.0, 10.0]
    description: The object counts as at rest below this speed, m/s and rad/s, every component (the team brake ends there, docs/method.md, "Team brake").
  final_theta_half_width:
    type: double
    default: 0.05
    range: [0.001, 3.14]
    description: Half-width of the last cell's orientation goal interval around the goal orientation, rad (docs/method.md).
  ready_delay:
    type: double
    default: 0.02
    range: [0.0, 10.0]
    description: An announcement stamped s takes effect at the first state at or after s + ready_delay on every robot, s; the robots thus switch cells at the same state whenever announcements reach them within this delay (lock-step runs are reproducible whatever the DDS timing). Must be the same on every robot.
sim:
  scenario:
    type: string
    default: ''
    required: true
    description: Scenario YAML file, or the name of a shipped scenario.
  mode:
    type: string
    default: lockstep
    choices: [lockstep, realtime]
    description: lockstep waits for every robot's command for the current state before stepping (exactly reproducible); realtime steps on the wall clock with the latest commands held, like hardware.
  control_period:
    type: double
    default: 0.0
    range: [0.0, 0.1]
    description: Simulated time between published states (and command updates), s; a multiple of the 1 ms physics step, every one of which the simulator checks for contacts and records. 0 (the default) is the mode's own, 0.01 (100 Hz) in both modes, what four Python nodes sustain in real time on two cores and twice real time in lock-step (docs/benchmarks.md, docs/robustness.md); 0.001 is the paper's 1 kHz.
  command_timeout:
    type: double
    default: 0.1
    range: [0.001, 10.0]
    description: In realtime mode, a robot whose latest command came more than this long ago (simulated time, s, so a starved simulator does not brake a robot that answered) is braked by its drives (each joint's velocity damped at drive_brake_rate), as a motor driver's command watchdog would.
  command_delay:
    type: double
    default: 0.04
    range: [0.0, 1.0]
    description: In realtime mode, a command takes effect command_delay after the stamp of the state it answers (simulated time), or at the next period once it arrives later, as a drive with a synchronous cycle applies its commands at a fixed instant; the robots compute their commands for that instant (robot parameter command_lead), so the team's commands take effect together. The default covers answers up to 40 ms late, a loaded two-core machine's worst (docs/robustness.md); 0 applies each command as soon as it arrives. Lock-step ignores it.
  effort_limit:
    type: double
    default: 1000.0
    range: [0.0, 1000000000.0]
    description: Largest effort a drive applies, N or N m per joint (a command beyond it is clipped, with a throttled warning naming the robot); 0 is none. The shipped scenarios' controllers command at most about 100 N.
  drive_brake_rate:
    type: double
    default: 10.0
    range: [0.1, 1000.0]
    description: Rate of the drives' brake on a robot without a fresh command, 1/s (effort = -rate x joint inertia x joint velocity).
  frame_id:
    type: string
    default: map
    description: World frame of the published states.
  record:
    type: string
    default: ''
    description: MCAP file to record every topic of the run to (plan, ready, states, commands, wrenches, safety, clock); empty for none.
  checkpoint:
    type: string
    default: ''
    description: File the simulator saves its complete physical state to every checkpoint_period of simulated time, and resumes from at start when it exists (a restarted simulator continues the run instead of resetting the world); empty for none.
  checkpoint_period:
    type: double
    default: 0.05
    range: [0.001, 10.0]
    description: Simulated time between checkpoints, s.
  end_after_result:
    type: bool
    default: false
    description: End the simulator (exit 0, its recording finished) at the first result, the object at rest at the goal (within 1 cm and 0.01 rad) or a plan that is not found (infeasible or limit), so that a launch for scripted use ends by itself (launch argument end_after_result); false runs until stopped.
  map_topic:
    type: string
    default: ''
    description: A latched nav_msgs/OccupancyGrid topic (e.g. /map, as map_server serves it) whose map replaces the scenario's workspace (conservative polygons, as from a map file; docs/scenario-format.md "In short, maps, kinematics and validation"); empty (the default) is the scenario's own workspace. The simulator builds its walls from it, waiting up to map_timeout.
  map_timeout:
    type: double
    default: 60.0
    range: [0.1, 86400.0]
    description: Wall time to wait for the map on map_topic at start, s; without it the node stops (exit 2) rather than start on the wrong walls.
