# The cell plan, published once per goal by the planner on /plan
# (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1: late subscribers still receive it).

uint8 STATUS_FOUND=0       # a sequence of under-approximation cells connects start and goal
uint8 STATUS_INFEASIBLE=1  # proved: no path of over-approximation cells exists
uint8 STATUS_LIMIT=2       # a time, iteration or minimum-slice limit was reached before either proof

uint32 plan_id             # 0: the run's one plan; each goal served (TransportObject) after it: one more.
                           # A robot replaces its plan only by one with a higher plan_id that starts
                           # where it is (docs/usage.md, "Goals as actions")
std_msgs/Header header     # stamp: time of publication; frame_id: world frame of all positions ("map")
uint8 status
string scenario            # scenario name, as in the scenario file
string reason              # human-readable explanation (why infeasible or limited; empty when found)

uint32[] joint_counts      # per robot, its number of joints N_A - 1 (splits Cell.joints)
geometry_msgs/Pose2D start # object start pose: x, y in m, theta in rad, world frame
float64[] start_joints     # start joint values, robot-major like Cell.joints, rad or m
geometry_msgs/Pose2D goal  # object goal pose: x, y in m, theta in rad, world frame

Cell[] cells               # cells in the order to traverse; empty unless status == STATUS_FOUND
PlannerStats stats

# Authenticator (docs/robustness.md, "Authentication"): empty when the system runs without a key.
uint64 auth_stamp          # planner's wall clock when signed, ns since the epoch; grows with every plan
uint8[] auth               # HMAC-SHA256 of the serialised message with auth empty, per-run key
