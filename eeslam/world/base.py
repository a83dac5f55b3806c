"""The :class:`World` record: ground truth that the simulator and the metrics share."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from eeslam.types import GridSpec, Pose2D

#: The key of a ``conf/env`` node that is no argument of its builder: per-world values for the
#: methods run in it (``mc_view_range_m``, ``mc_target_coverage``, ``mc_return_to_start``; read by
#: :class:`baselines.mc.policy.ManualControlPolicy`). Every place that instantiates an env node
#: takes it out and attaches it to the world (:func:`with_calibration`).
CALIBRATION_KEY = "calibration"


@dataclass(frozen=True)
class World:
    """A world the robot can be put in.

    Attributes
    ----------
    name
        Short identifier (``"env1"``, ``"house_expo_room_1451"``, ...).
    spec
        Grid geometry of the ground-truth raster (default resolution 0.05 m).
    occupied
        Ground-truth obstacles, bool array of shape ``spec.shape`` (row = y, row 0 at the bottom).
    start
        Start pose of the robot in the world frame.
    area_m2
        The environment's total area used by the paper's cost ``A = completeness * area``
        (for the paper's worlds, length × width as printed in §4.1.1).
    segments_m
        Analytic wall geometry, float64 ``(K, 4)`` rows ``[x0, y0, x1, y1]`` in metres, or
        ``None`` for worlds that only exist as rasters (imported ROS maps).
    source
        Where the world came from (a file path or ``"builtin:env1"``).
    calibration
        Declared per-world values for the methods (the env node's ``calibration`` block; empty
        for a world without one). They live with the world, not in a method's settings, so one
        method is one table row across worlds.
    """

    name: str
    spec: GridSpec
    occupied: np.ndarray
    start: Pose2D
    area_m2: float
    segments_m: np.ndarray | None = None
    source: str = ""
    calibration: Mapping[str, float | bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.occupied.shape != self.spec.shape or self.occupied.dtype != np.bool_:
            raise ValueError(
                f"world {self.name}: occupied must be bool of shape {self.spec.shape}, "
                f"got {self.occupied.dtype} {self.occupied.shape}"
            )


def with_calibration(world: World, block: Mapping[str, Any] | None) -> World:
    """``world`` carrying the ``calibration`` block of the env node it was built from."""
    if not block:
        return world
    return replace(world, calibration={
        str(k): v if isinstance(v, bool) else float(v) for k, v in dict(block).items()})
