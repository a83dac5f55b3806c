"""Options of the Cartographer-style graph SLAM, one frozen record per component.

As Cartographer's ``Create…Options`` (``TRAJECTORY_BUILDER_2D`` / ``POSE_GRAPH`` in its lua
files), every component of :class:`eeslam.slam.graph.GraphSlam` reads one record; the records'
defaults are the single source of defaults, ``conf/slam/graph.yaml`` mirrors them section by
section (a unit test asserts the two are equal) and :func:`options_from_mapping` turns a nested
mapping (the YAML node, a test's overrides) into :class:`GraphSlamOptions`, naming the field of
any unknown key. Units are in the names; angles in degrees where the name says so.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from eeslam.slam.options import nested_from_mapping, nested_to_dict, nested_with_overrides


@dataclass(frozen=True)
class RangeOptions:
    """What of a scan is used (``TRAJECTORY_BUILDER_2D.max_range`` / ``missing_data_ray_length``
    / ``voxel_filter_size``)."""

    max_range_m: float = 30.0  #: beams beyond are treated as "no return"
    missing_ray_length_m: float = 5.0  #: free space cleared along no-return beams
    voxel_filter_m: float = 0.05  #: local matching points: one per voxel


@dataclass(frozen=True)
class SubmapOptions:
    """Submaps (``TRAJECTORY_BUILDER_2D.submaps``): cell size, scans per finished submap, the
    probability-grid range inserter's hit/miss probabilities and clamps."""

    resolution_m: float = 0.05
    scans_per_submap: int = 20  #: two active submaps overlap by half
    hit_probability: float = 0.7  #: Cartographer 0.55/0.49 (see docs/ASSUMPTIONS.md)
    miss_probability: float = 0.45  #: issue #19 third pass (docs/ASSUMPTIONS.md)
    min_probability: float = 0.12
    max_probability: float = 0.97


@dataclass(frozen=True)
class RealTimeCsmOptions:
    """Real-time correlative scan matching (``real_time_correlative_scan_matcher``), with the
    search window scaled to the odometry motion since the last scan: ``linear = base +
    linear_window_per_m · d`` and ``angular = base + angular_window_per_rad · |Δθ| +
    angular_window_deg_per_m · d``, each clipped to its maximum (odometry error grows with the
    motion; a fixed window is too small for sparse scans and needlessly large for dense ones).
    """

    use_online_correlative_scan_matching: bool = True  #: False: refinement only
    linear_search_window_m: float = 0.15  #: at rest (Cartographer: 0.1)
    angular_search_window_deg: float = 10.0  #: at rest (Cartographer: 20)
    linear_window_per_m: float = 0.2  #: added per metre of odometry travel
    angular_window_per_rad: float = 0.2  #: added per radian of odometry rotation
    angular_window_deg_per_m: float = 5.0  #: added per metre of travel (heading drift)
    max_linear_search_window_m: float = 0.6
    max_angular_search_window_deg: float = 30.0
    levels: int = 3  #: branch-and-bound depth of the local search
    translation_delta_cost_weight: float = 0.1  #: Cartographer's prior (tie-breaker)
    rotation_delta_cost_weight: float = 0.1
    unknown_probability: float = 0.12  #: never-observed cells in the search (= p_min)
    # Rotation prior scaled to the increment (issue #19 sixth pass, docs/ASSUMPTIONS.md): the
    # odometry's expected heading error over an increment of d m and |Δθ| rad, GMapping-style
    # sigma = per_rad |Δθ| + per_m d (at least min_..._deg; the slopes are Intel's, measured
    # against its corrected poses); the rotation delta cost weight becomes
    # max(rotation_delta_cost_weight, 1 / (scale · sigma)). scale 0: Cartographer's fixed weight.
    rotation_sigma_per_rad: float = 0.05
    rotation_sigma_per_m: float = 0.075
    min_rotation_sigma_deg: float = 0.25
    rotation_sigma_scale: float = 10.0
    # Karto's smeared correlation grid (issue #19 eighth pass, docs/ASSUMPTIONS.md): occupied
    # cells spread by a Gaussian of smear_deviation_m + smear_deviation_per_m · d (at most
    # max_smear_deviation_m) before the search, so sparse scans see a basin instead of one-cell
    # walls; at 5 Hz (d ≤ 0.044 m) it is nil. 0 / 0: Cartographer's grid.
    smear_deviation_m: float = 0.0
    smear_deviation_per_m: float = 0.08
    max_smear_deviation_m: float = 0.2


@dataclass(frozen=True)
class RefinementOptions:
    """Ceres-style least-squares refinement (``ceres_scan_matcher``, Eq. 13): occupied-space,
    translation and rotation weights. The odometry prior's weights hold for scans
    ``prior_reference_period_s`` apart and ``prior_reference_distance_m`` of travel; odometry
    error accumulates like a random walk (variance ∝ elapsed time, or ∝ distance travelled),
    so for a gap ``dt`` / travel ``d`` they are scaled by
    ``1 / sqrt(max(1, dt / ref_t, d / ref_d))`` (a reference of 0 leaves that term out)."""

    occupied_space_weight: float = 1.0
    translation_weight: float = 10.0
    rotation_weight: float = 40.0
    iterations: int = 15
    prior_reference_period_s: float = 0.1  #: Cartographer's weights are for ~10 Hz scans
    prior_reference_distance_m: float = 0.0
    unknown_probability: float = 0.5  #: never-observed cells in the refinement
    #: the translation prior's centre turns with half the heading correction of the real-time
    #: match (an increment's heading error accrues along its path, so its translation points
    #: half of it off); 0: at the odometry prediction (Cartographer)
    arc_correction_fraction: float = 0.5


@dataclass(frozen=True)
class DivergenceOptions:
    """The local matcher's divergence check: a refinement that leaves the search window by more
    than ``max_refinement_exit_cells`` (translation) or ``max_refinement_exit_deg`` (rotation)
    falls back to the correlative match; a correlative match scoring below ``min_score`` falls
    back to the odometry prediction (both counted as diverged)."""

    max_refinement_exit_cells: float = 2.0
    max_refinement_exit_deg: float = 1.0
    min_score: float = 0.0  #: 0: never reject a correlative match


@dataclass(frozen=True)
class MotionFilterOptions:
    """Cartographer's ``MotionFilter``: a scan within all three of the last node only updates
    the tracked pose (distance and angle 0: off)."""

    max_time_s: float = 5.0
    max_distance_m: float = 0.2
    max_angle_deg: float = 1.0


@dataclass(frozen=True)
class LoopSearchOptions:
    """Local loop-closure search (``POSE_GRAPH.constraint_builder``) against finished submaps."""

    every_n_nodes: int = 1  #: nodes that are loop-closure candidates
    sampling_ratio: float = 0.3  #: per submap (Cartographer's ``sampling_ratio``)
    max_searches_per_node: int = 3  #: ours: at most this many submaps, oldest first (0: all)
    max_distance_m: float = 10.0  #: search submaps within min(this, fraction × sensor range)
    max_distance_range_fraction: float = 0.5
    linear_search_window_m: float = 3.0  #: Cartographer 7 m; see docs/ASSUMPTIONS.md
    angular_search_window_deg: float = 15.0  #: Cartographer 30°; see docs/ASSUMPTIONS.md
    window_sigmas: float = 4.0  #: > 0: window = this many pose σ, clipped to [min, max]
    #: (0: the fixed maximum, Cartographer's; 4: issue #19 eighth pass, docs/ASSUMPTIONS.md)
    min_linear_window_m: float = 0.3
    min_angular_window_deg: float = 5.0
    min_score: float = 0.6
    min_node_gap: int = 0  #: skip submaps whose last node is this recent (0: search all)
    min_overlap: float = 0.0  #: > 0: search only if this fraction of points is in known cells
    levels: int = 7  #: branch-and-bound depth (precomputed once per finished submap)
    shrink_to_fit: bool = False  #: Cartographer's ``ShrinkToFit`` (docs/ASSUMPTIONS.md)
    voxel_filter_m: float = 0.1  #: loop-closure points (the finer set if this leaves < 100)
    max_point_range_m: float = 5.0  #: > 0: loop points farther from the robot are dropped
    #: (the angular step, hence the rotation count, scales with the farthest point)
    refine_unknown_probability: float = 0.12  #: never-observed cells in the refinement
    retry_after_m: float = 1.0  #: > 0: after a failed search, skip that submap until the
    #: node estimate has moved this far or the graph was solved (it cannot succeed sooner)


@dataclass(frozen=True)
class GlobalSearchOptions:
    """Cartographer's global constraint search (``MatchFullSubmap``); ratio 0: off."""

    sampling_ratio: float = 0.0
    after_n_seconds: float = 10.0
    min_score: float = 0.6


@dataclass(frozen=True)
class SolverOptions:
    """Pose-graph optimisation (GTSAM LM) and its constraints' noise."""

    optimise_every_n_nodes: int = 90  #: ``POSE_GRAPH.optimize_every_n_nodes``
    min_nodes_between_solves: int = 0  #: > 0: also solve this many nodes after a loop closure
    local_sigmas: tuple[float, float, float] = (0.02, 0.02, 0.01)  #: m, m, rad
    loop_sigmas: tuple[float, float, float] = (0.01, 0.01, 0.005)  #: stiffer than local
    robust_loss: str = "cauchy"  #: issue #19 sixth pass (docs/ASSUMPTIONS.md)
    robust_k: float = 5.0


@dataclass(frozen=True)
class OutputOptions:
    """ROS occupancy output: ``p > occupied`` → 100, ``p < free`` → 0, else −1."""

    occupied_threshold: float = 0.55
    free_threshold: float = 0.45


@dataclass(frozen=True)
class GraphSlamOptions:
    """Every setting of :class:`eeslam.slam.graph.GraphSlam`, one record per component."""

    range: RangeOptions = field(default_factory=RangeOptions)
    submaps: SubmapOptions = field(default_factory=SubmapOptions)
    real_time_csm: RealTimeCsmOptions = field(default_factory=RealTimeCsmOptions)
    refinement: RefinementOptions = field(default_factory=RefinementOptions)
    divergence: DivergenceOptions = field(default_factory=DivergenceOptions)
    motion_filter: MotionFilterOptions = field(default_factory=MotionFilterOptions)
    loop_search: LoopSearchOptions = field(default_factory=LoopSearchOptions)
    global_search: GlobalSearchOptions = field(default_factory=GlobalSearchOptions)
    solver: SolverOptions = field(default_factory=SolverOptions)
    output: OutputOptions = field(default_factory=OutputOptions)


def options_from_mapping(data: Mapping[str, Any] | None, where: str = "slam"
                         ) -> GraphSlamOptions:
    """Nested mapping (section → key → value) to :class:`GraphSlamOptions`; missing keys take
    the records' defaults, unknown ones raise :class:`~eeslam.errors.EeslamInputError`
    naming the field."""
    return nested_from_mapping(GraphSlamOptions, data, where)


def options_to_dict(opts: GraphSlamOptions) -> dict[str, dict[str, Any]]:
    """The nested plain-dict form (tuples as lists), as the YAML holds it."""
    return nested_to_dict(opts)


def with_overrides(opts: GraphSlamOptions, dotted: Mapping[str, Any]) -> GraphSlamOptions:
    """A copy with ``{"section.key": value}`` overrides applied (validated as the YAML)."""
    return nested_with_overrides(opts, dotted)


__all__ = [
    "DivergenceOptions", "GlobalSearchOptions", "GraphSlamOptions", "LoopSearchOptions",
    "MotionFilterOptions", "OutputOptions", "RangeOptions", "RealTimeCsmOptions",
    "RefinementOptions", "SolverOptions", "SubmapOptions", "options_from_mapping",
    "options_to_dict", "with_overrides",
]
