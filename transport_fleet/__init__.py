"""Several teams on one floor: what keeps them apart (issue: fleets)."""
