# A closed interval [lo, hi] of one configuration parameter, lo <= hi.
# Units: rad for the object orientation and revolute joints, m for prismatic joints.
# Orientation intervals are not wrapped: values may exceed 2 pi (compare modulo 2 pi).
float64 lo
float64 hi
