# A robot's announcement that its own states (object position and orientation,
# its joints) are in the goal sets of the transition from cell cell_index - 1 to
# cell cell_index. Published once per robot per transition on /ready
# (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per publisher). Idempotent: duplicates are harmless.
uint32 plan_id                      # the plan (CellPlan.plan_id) whose cells cell_index counts
uint32 robot_id                     # index of the robot in the scenario (robot_<id>)
uint32 cell_index                   # index (0-based) of the cell the robot is ready to enter
builtin_interfaces/Time stamp       # when the condition was met (the robot's clock; sim time under use_sim_time)

# Authenticator (docs/robustness.md, "Authentication"): empty when the system runs without a key.
uint64 auth_stamp                   # sender's wall clock when signed, ns since the epoch; grows with every message of a sender
uint8[] auth                        # HMAC-SHA256 of the serialised message with auth empty, per-run key
