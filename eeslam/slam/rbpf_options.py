"""Options of the GMapping-style particle filter, one frozen record per component.

As :mod:`eeslam.slam.graph_options` for the graph backend: the records' defaults are the single
source of defaults, ``conf/slam/rbpf.yaml`` mirrors them section by section (a unit test asserts
the two are equal), and :func:`rbpf_options_from_mapping` turns a nested mapping into
:class:`RbpfOptions`, naming the field of any unknown key. GMapping's own parameter names
(``slam_gmapping``) are given where a field is one of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from eeslam.slam.options import nested_from_mapping, nested_to_dict, nested_with_overrides


@dataclass(frozen=True)
class RbpfRangeOptions:
    """What of a scan is used (``maxUrange``; free space along no-return beams)."""

    max_range_m: float = 30.0  #: beams beyond are treated as "no return"
    missing_ray_length_m: float = 5.0  #: free space cleared along no-return beams
    voxel_filter_m: float = 0.1  #: points used for matching and weighting: one per voxel


@dataclass(frozen=True)
class RbpfMapOptions:
    """Per-particle log-odds maps (copy-on-write tiles) and the ROS output thresholds."""

    hit_probability: float = 0.7
    miss_probability: float = 0.4
    min_probability: float = 0.12
    max_probability: float = 0.97
    tile_cells: int = 32  #: copy-on-write map tile side (cells)
    occupied_threshold: float = 0.65  #: ROS output: p above → 100
    free_threshold: float = 0.35  #: ROS output: p below → 0


@dataclass(frozen=True)
class MotionModelOptions:
    """Odometry motion model (``srr``, ``srt``, ``str``, ``stt``): translation σ = a1·d + a2·|Δθ|,
    rotation σ = a3·d + a4·|Δθ|."""

    odom_alphas: tuple[float, float, float, float] = (0.1, 0.2, 0.1, 0.2)


@dataclass(frozen=True)
class LikelihoodOptions:
    """GMapping's ``likelihoodAndScore``: kernel half-width (``kernelSize``), score and
    likelihood σ (``sigma``), and ``obsSigmaGain`` (log-weight increments divided by it)."""

    kernel_cells: int = 1
    sigma_score_m: float = 0.05
    sigma_likelihood_m: float = 0.075
    obs_sigma_gain: float = 3.0


@dataclass(frozen=True)
class ScanMatcherOptions:
    """Hill-climbing scan matcher (``lstep``, ``astep``, ``iterations``): initial steps grow
    with the odometry travel since the last processed scan (``step_per_m``,
    ``step_deg_per_m``; 0: fixed) and are halved ``refinements`` times; a match is accepted
    when its score exceeds ``min_score_fraction`` × points (``minimumScore``, relative)."""

    step_m: float = 0.05
    step_deg: float = 3.0
    step_per_m: float = 0.0
    step_deg_per_m: float = 0.0
    refinements: int = 3  #: GMapping 5; 3 ends at 6 mm / 0.38°, about the proposal's
    #: ±1 cell / ±0.5° samples around the mode (docs/ASSUMPTIONS.md, issue #19)
    min_score_fraction: float = 0.1  #: see docs/ASSUMPTIONS.md (issue #19): 0.3 rejects
    #: correct matches of scans that overlap the map only partly (sparse logs)


@dataclass(frozen=True)
class SearchWindowOptions:
    """A correlative search that seeds the scan matcher (ours; GMapping has none): before hill
    climbing, the best particle's map is searched on a lattice (``linear_step_m``,
    ``angular_step_deg``) over a window scaled to the odometry motion since the last processed
    scan, as graph's real-time matcher (``linear = base + linear_window_per_m · d``, ``angular =
    base + angular_window_per_rad · |Δθ| + angular_window_deg_per_m · d``, each clipped to its
    maximum); every particle's motion is then the odometry composed with the correction found.
    Hill climbing alone is local: on sparse scans the odometry error leaves its basin.
    Every window term 0: off. Defaults: graph's ``real_time_csm`` values."""

    linear_window_m: float = 0.15  #: at rest
    linear_window_per_m: float = 0.2  #: added per metre of odometry travel
    angular_window_deg: float = 10.0  #: at rest
    angular_window_per_rad: float = 0.2  #: added per radian of odometry rotation
    angular_window_deg_per_m: float = 5.0  #: added per metre of travel (heading drift)
    max_linear_window_m: float = 0.6
    max_angular_window_deg: float = 30.0
    linear_step_m: float = 0.1
    angular_step_deg: float = 2.0


@dataclass(frozen=True)
class ParticleOptions:
    """``particles`` and ``resampleThreshold`` (resample when N_eff < this × N)."""

    n_particles: int = 30
    resample_threshold: float = 0.5


@dataclass(frozen=True)
class UpdateOptions:
    """GMapping's ``processScan`` throttle: a scan is processed after ``linearUpdate`` m or
    ``angularUpdate`` of odometry, or ``temporalUpdate`` s (< 0: off) since the last one."""

    linear_update_m: float = 1.0
    angular_update_deg: float = 11.46
    temporal_update_s: float = -1.0


@dataclass(frozen=True)
class RbpfOptions:
    """Every setting of :class:`eeslam.slam.rbpf.RbpfSlam`, one record per component."""

    range: RbpfRangeOptions = field(default_factory=RbpfRangeOptions)
    map: RbpfMapOptions = field(default_factory=RbpfMapOptions)
    motion_model: MotionModelOptions = field(default_factory=MotionModelOptions)
    likelihood: LikelihoodOptions = field(default_factory=LikelihoodOptions)
    scan_matcher: ScanMatcherOptions = field(default_factory=ScanMatcherOptions)
    search_window: SearchWindowOptions = field(default_factory=SearchWindowOptions)
    particles: ParticleOptions = field(default_factory=ParticleOptions)
    update: UpdateOptions = field(default_factory=UpdateOptions)


def rbpf_options_from_mapping(data: Mapping[str, Any] | None, where: str = "slam"
                              ) -> RbpfOptions:
    """Nested mapping (section → key → value) to :class:`RbpfOptions` (missing keys: the
    defaults; unknown ones raise :class:`~eeslam.errors.EeslamInputError` naming the field)."""
    return nested_from_mapping(RbpfOptions, data, where)


def rbpf_options_to_dict(opts: RbpfOptions) -> dict[str, dict[str, Any]]:
    """The nested plain-dict form (tuples as lists), as the YAML holds it."""
    return nested_to_dict(opts)


def rbpf_with_overrides(opts: RbpfOptions, dotted: Mapping[str, Any]) -> RbpfOptions:
    """A copy with ``{"section.key": value}`` overrides applied (validated as the YAML)."""
    return nested_with_overrides(opts, dotted)
