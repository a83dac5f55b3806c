"""The SLAM inputs of a simulated run, recorded once and replayed through any backend.

A policy that never reads the SLAM estimate — MC steers by the known map
(``localisation: known_map``) — drives the same way whatever backend runs beside it, so the
scans, odometry increments and the SLAM generator it hands the backend are the same. One run
recorded beside the cheap oracle mapper (:class:`RecordingSlam`) therefore replays exactly
through graph SLAM or the particle filter (:func:`replay`): the closed-loop run's numbers at a
fraction of its cost (Env-3 MC: ~25 CPU s against a 240 s run). The SLAM bench scores Env-3 MC
this way (issue #19), and a backend's options can be studied on a fixed input.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.types import GridSpec, Pose2D


@dataclass(frozen=True)
class RecordedRun:
    """What one episode gave its SLAM backend: the reset arguments (the generator as it was
    before the backend drew from it) and every :class:`SlamInput`, in order."""

    spec: GridSpec
    initial_pose: Pose2D
    rng: np.random.Generator
    inputs: tuple[SlamInput, ...]

    def true_trajectory(self) -> np.ndarray:
        """``(T, 4)`` ``[t_s, x_m, y_m, yaw_rad]`` of the true poses, one row per input."""
        rows = [(i.t_s, i.pose_true.x_m, i.pose_true.y_m, i.pose_true.yaw_rad)
                for i in self.inputs if i.pose_true is not None]
        return np.array(rows, dtype=np.float64).reshape(-1, 4)


class RecordingSlam:
    """A backend that hands everything to ``inner`` and keeps what it was given."""

    def __init__(self, inner: SlamBackend) -> None:
        self.inner = inner
        self._reset: tuple[GridSpec, Pose2D, np.random.Generator] | None = None
        self._inputs: list[SlamInput] = []

    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self._reset = (spec, initial_pose, copy.deepcopy(rng))
        self._inputs = []
        self.inner.reset(spec, initial_pose, rng)

    def update(self, inp: SlamInput) -> None:
        self._inputs.append(inp)
        self.inner.update(inp)

    def __getattr__(self, name: str) -> Any:  # pose, occupancy, covariance, optional hooks
        return getattr(self.inner, name)

    def recorded(self) -> RecordedRun:
        """The episode so far (after at least one ``reset``)."""
        if self._reset is None:
            raise RuntimeError("RecordingSlam.recorded before reset")
        spec, pose, rng = self._reset
        return RecordedRun(spec, pose, copy.deepcopy(rng), tuple(self._inputs))


def replay(backend: SlamBackend, run: RecordedRun, finalize: bool = False
           ) -> tuple[np.ndarray, float]:
    """Feed ``run`` to ``backend`` from a reset; return its trajectory ``(T, 4)`` and the CPU
    seconds of the updates. ``finalize`` also runs the backend's end-of-run optimisation
    (``finalize()``, where it has one), which the rollout does not."""
    backend.reset(run.spec, run.initial_pose, copy.deepcopy(run.rng))
    c0 = time.process_time()
    for inp in run.inputs:
        backend.update(inp)
    if finalize and hasattr(backend, "finalize"):
        backend.finalize()
    return np.asarray(backend.trajectory(), dtype=np.float64), time.process_time() - c0
