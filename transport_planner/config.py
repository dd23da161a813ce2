"""The planner's parameters (transport_planner/decomposition.py and the
modules it is made of read them; the node and ./transport plan pass theirs in)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PlannerConfig:
    """Planner parameters (units: s, m, rad). The first ten are the planner
    node's parameters: the node and ./transport plan pass theirs in (from
    config/parameters.yaml, whose defaults these equal: a test compares
    them), so this module needs no installed environment. The rest are the
    search's internal constants. ``time_limit`` 0 means none: the work limits
    decide, the same everywhere."""

    time_limit: float = 0.0
    max_iterations: int = 10000
    max_slices: int = 15000
    safety_margin: float = 0.03
    slice_overlap: float = 0.05
    min_slice_fraction: float = 0.002
    min_region_width: float = 0.15
    witness_attempts: int = 8            # witness searches at most (0: the paper's search alone)
    witness_room: float = 0.0            # share of a waypoint's clearance its cell keeps (0: none)
    orientation_splits: int = 16         # cells split in orientation at most (0: none)
    initial_theta_levels: int = 3        # theta pre-split into 2**levels slices
    depth_weight: float = 0.5            # graph-search penalty per bisection level
    distance_weight: float = 0.2         # graph-search cost per metre between cells
    min_cell_area: float = 1e-4          # m^2; smaller under cells are not used
    min_region_overlap: float = 1e-4     # m^2; under cells must share this much area
