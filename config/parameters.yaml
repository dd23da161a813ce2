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
  frame_id:
    type: string
    default: map
    description: World frame of the plan and its markers.
robot:
  scenario:
    type: string
    default: ''
    required: true
    description: Scenario YAML file, or the name of a shipped scenario.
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
    default: 0.002
    range: [0.0005, 10.0]
    description: Under use_sim_time, a state older than this on the node's clock (/clock) is not acted on (zero effort, throttled warning), s; the control laws diverge from about 2 ms of measurement delay (docs/robustness.md).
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
    default: 0.001
    range: [0.001, 0.1]
    description: Simulated time between published states (and command updates), s; a multiple of the 1 ms physics step. The robots' prescribed-performance laws need 1 kHz.
  command_timeout:
    type: double
    default: 0.1
    range: [0.001, 10.0]
    description: In realtime mode, a command older than this (wall time, s) is treated as zero effort.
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
