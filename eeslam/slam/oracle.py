"""Ground-truth-pose mapping: the ``oracle`` SLAM backend.

Reads :attr:`SlamInput.pose_true` and inserts each scan at that pose with the log-odds model of
:mod:`eeslam.slam.mapping`; the pose estimate is the true pose and its covariance a small fixed
diagonal. It isolates exploration from localisation error (and is what the env uses by default).
It also keeps an incremental count of known cells inside a mask, so the env can read grid
completeness without scanning the whole map every step (:class:`SupportsKnownCount`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from eeslam.slam.base import SlamInput
from eeslam.slam.mapping import LogOddsConfig, insert_scan_inplace
from eeslam.slam.scan_information import scan_information_covariance
from eeslam.types import GridSpec, OccupancyGrid, Pose2D, Scan


@runtime_checkable
class SupportsKnownCount(Protocol):
    """Optional backend capability: an incremental count of known cells inside a mask."""

    def set_count_mask(self, mask: np.ndarray) -> None:
        """Count known cells inside the bool ``(ny, nx)`` ``mask`` from now on."""
        ...

    @property
    def known_count(self) -> int:
        """Number of known (free or occupied) cells inside the mask."""
        ...


class OracleSlam:
    """Log-odds mapping from ground-truth poses.

    Parameters
    ----------
    mapping
        Inverse sensor model and ROS thresholds (defaults of :class:`LogOddsConfig`).
    pose_std_m, yaw_std_rad
        Standard deviations reported by :attr:`covariance` (the pose itself is exact) with
        ``covariance_model="fixed"``.
    covariance_model
        ``"fixed"`` (the diagonal above) or ``"scan_information"``: the covariance the last scan
        alone gives the pose (:func:`~eeslam.slam.scan_information.scan_information_covariance`,
        with ``scan_range_std_m``), so a D-optimality reward varies with the robot's place.
    """

    name = "oracle"

    def __init__(
        self,
        mapping: LogOddsConfig | None = None,
        pose_std_m: float = 0.01,
        yaw_std_rad: float = 0.01,
        covariance_model: str = "fixed",
        scan_range_std_m: float = 0.01,
    ) -> None:
        if covariance_model not in ("fixed", "scan_information"):
            raise ValueError(f"covariance_model must be 'fixed' or 'scan_information', got "
                             f"{covariance_model!r}")
        self.covariance_model = covariance_model
        self.scan_range_std_m = float(scan_range_std_m)
        self._last_scan: Scan | None = None
        self.mapping = mapping if mapping is not None else LogOddsConfig()
        self._cov = np.diag([pose_std_m**2, pose_std_m**2, yaw_std_rad**2]).astype(np.float64)
        self._spec = GridSpec(0.05, 0.0, 0.0, 1, 1)
        self._logodds, self._ros, self._stamp = self.mapping.new_maps(self._spec)
        self._mask: np.ndarray | None = None
        self._count_mask = np.ones((1, 1), dtype=np.bool_)
        self._known = 0
        self._scan_id = 0
        self._pose = Pose2D(0.0, 0.0, 0.0)
        self._traj: list[tuple[float, float, float, float]] = []
        self._occ: OccupancyGrid | None = None

    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self._spec = spec
        self._logodds, self._ros, self._stamp = self.mapping.new_maps(spec)
        if self._mask is not None and self._mask.shape != spec.shape:
            self._mask = None
        self._count_mask = (self._mask if self._mask is not None
                            else np.ones(spec.shape, dtype=np.bool_))
        self._known = 0
        self._scan_id = 0
        self._pose = initial_pose
        self._traj = []
        self._occ = None

    def set_count_mask(self, mask: np.ndarray) -> None:
        """Count known cells inside ``mask`` (bool ``spec.shape``); recounts the current map."""
        self._mask = np.ascontiguousarray(mask, dtype=np.bool_)
        if self._mask.shape == self._spec.shape:
            self._count_mask = self._mask
            known = self._ros != -1
            self._known = int(np.count_nonzero(known & self._mask))

    @property
    def known_count(self) -> int:
        return self._known

    def update(self, inp: SlamInput) -> None:
        if inp.pose_true is None:
            raise ValueError("OracleSlam needs SlamInput.pose_true")
        self._pose = inp.pose_true
        self._scan_id += 1
        self._known += insert_scan_inplace(
            self._logodds, self._ros, self._stamp, self._scan_id, self._count_mask, self._spec,
            self._pose, inp.scan, self.mapping)
        self._last_scan = inp.scan
        self._traj.append((float(inp.t_s), self._pose.x_m, self._pose.y_m, self._pose.yaw_rad))
        self._occ = None

    @property
    def pose(self) -> Pose2D:
        return self._pose

    @property
    def covariance(self) -> np.ndarray:
        if self.covariance_model == "scan_information" and self._last_scan is not None:
            sc = self._last_scan
            return scan_information_covariance(sc.ranges_m, sc.angles_rad, sc.range_max_m,
                                               self.scan_range_std_m)
        return self._cov.copy()

    @property
    def logodds(self) -> np.ndarray:
        """The log-odds map ``(ny, nx)`` (a read-only view)."""
        v = self._logodds.view()
        v.flags.writeable = False
        return v

    def occupancy(self) -> OccupancyGrid:
        if self._occ is None:  # a copy, so earlier maps never change under their holder
            self._occ = OccupancyGrid(data=self._ros.copy(), spec=self._spec)
        return self._occ

    def trajectory(self) -> np.ndarray:
        if not self._traj:
            return np.zeros((0, 4), dtype=np.float64)
        return np.asarray(self._traj, dtype=np.float64)
