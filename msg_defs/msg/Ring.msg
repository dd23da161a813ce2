# A closed polygonal ring in the world frame (map), vertices in order, not repeated at the end.
# x[i], y[i] is vertex i, in m. Both arrays have the same length (>= 3).
float64[] x
float64[] y
