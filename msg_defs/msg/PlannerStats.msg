# Statistics of one planner run.
float64 seconds            # wall time of the search, s
uint32 iterations          # CONNECTCONFIGS loop iterations (Algorithm 1)
uint32 slices              # leaf compound slices in the final cover
uint32 cells               # cells in the plan (0 unless found)
float64 unclassified_volume  # fraction (0..1) of the joint-space volume still neither proved free nor excluded
