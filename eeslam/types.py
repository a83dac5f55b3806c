"""Frozen records that cross stage boundaries.

Frames and conventions
----------------------
* Poses are ``(x_m, y_m, yaw_rad)`` in the world (map) frame, yaw counter-clockwise from +x.
* Grids are ``(ny, nx)`` arrays, row index = y (row 0 at the *bottom*, i.e. at ``origin_y_m``),
  column index = x. On disk (ROS map_server PGM) row 0 is the top, so writers flip; see
  :mod:`eeslam.geometry` for the only conversion functions.
* Occupancy values follow ROS ``nav_msgs/OccupancyGrid``: -1 unknown, 0 free, 100 occupied.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

UNKNOWN = -1
FREE = 0
OCCUPIED = 100


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in metres and radians (world frame unless the name says otherwise)."""

    x_m: float
    y_m: float
    yaw_rad: float

    def as_array(self) -> np.ndarray:
        """Return ``[x_m, y_m, yaw_rad]`` as float64, shape (3,)."""
        return np.array([self.x_m, self.y_m, self.yaw_rad], dtype=np.float64)

    @staticmethod
    def from_array(a: np.ndarray) -> Pose2D:
        """Build from an array-like ``[x_m, y_m, yaw_rad]``."""
        return Pose2D(float(a[0]), float(a[1]), float(a[2]))


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a 2-D grid: ``shape = (ny, nx)``, cell ``(0, 0)`` has its lower-left corner at
    ``(origin_x_m, origin_y_m)``; cells are square with side ``resolution_m``."""

    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    nx: int
    ny: int

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return (self.ny, self.nx)

    @property
    def width_m(self) -> float:
        return self.nx * self.resolution_m

    @property
    def height_m(self) -> float:
        return self.ny * self.resolution_m


@dataclass(frozen=True)
class Scan:
    """One 2-D laser scan, as a ROS ``sensor_msgs/LaserScan`` would carry it.

    ``ranges_m`` has shape (n_beams,), float64; beams with no return are ``+inf``.
    Beam ``i`` points at ``angle_min_rad + i * angle_increment_rad`` in the sensor frame.
    ``too_close`` (optional bool ``(n_beams,)``) marks the ``+inf`` beams whose return was
    nearer than ``range_min_m`` (REP 117's ``-inf``): blocked, not open. ``None``: unknown.
    """

    ranges_m: np.ndarray
    angle_min_rad: float
    angle_increment_rad: float
    range_min_m: float
    range_max_m: float
    stamp_s: float = 0.0
    too_close: np.ndarray | None = None

    @property
    def angles_rad(self) -> np.ndarray:
        """Beam angles in the sensor frame, shape (n_beams,)."""
        n = self.ranges_m.shape[0]
        return self.angle_min_rad + self.angle_increment_rad * np.arange(n, dtype=np.float64)


@dataclass(frozen=True)
class OccupancyGrid:
    """An occupancy grid in ROS convention (int8 values -1/0/100), shape ``spec.shape``."""

    data: np.ndarray
    spec: GridSpec

    def __post_init__(self) -> None:
        if self.data.shape != self.spec.shape:
            raise ValueError(f"grid data shape {self.data.shape} != spec shape {self.spec.shape}")


@dataclass(frozen=True)
class StepRecord:
    """What the rollout loop records at every control step."""

    t_s: float
    pose_true: Pose2D
    pose_est: Pose2D
    action: tuple[float, float]
    reward: float
    completeness: float
    collided: bool
    phase: str = "explore"


@dataclass(frozen=True)
class EpisodeRecord:
    """A finished episode: the step records, the final map and why it stopped."""

    steps: tuple[StepRecord, ...]
    final_map: OccupancyGrid
    termination: str
    info: dict[str, object] = field(default_factory=dict)
