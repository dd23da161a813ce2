# One cell of the plan: the under-approximation of a compound slice's free
# configurations. Every object position in `region`, combined with every object
# orientation in `theta` and every joint value in `joints`, is a free configuration.

# Object orientation interval, rad, world frame, not wrapped (may exceed 2 pi).
Interval theta

# Joint intervals, robot-major: robot 0's joints 1..N_A-1, then robot 1's, ...
# CellPlan.joint_counts says how many belong to each robot. rad or m per joint type.
Interval[] joints

# Set of object (centre of mass) positions, world frame, m: the union of these
# polygons (a MULTIPOLYGON in the JSON plan).
PolygonWithHoles[] region
