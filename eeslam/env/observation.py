"""The observation of :class:`~eeslam.env.active_slam_env.ActiveSlamEnv` (paper Eq. 20).

``s_t = (o_t, a_{t-1}, m_t)``: a dict of float32 arrays

* ``"scan"`` ``(n_scan,)``: every ``n_beams // n_scan``-th beam (180 of the LDS-01's 360) divided
  by ``range_max``; no return → 1.0; values in [0, 1]. A return nearer than the lidar's
  minimum range (the sensor reports ``+inf``) reads 1.0 too, or 0.0 with
  ``ObsConfig.too_close = "blocked"`` (blocked, not open).
* ``"prev_action"`` ``(2,)``: the normalised action executed last (zeros after reset).
* ``"map"`` ``(1, C, C)``: a robot-centred, heading-aligned crop of the SLAM map at
  ``map_crop_resolution_m``; free 0, occupied 1, unknown (and outside the map) 0.5. Element
  ``[0, i, j]`` samples (nearest cell) the point at robot-frame coordinates
  ``x_fwd = (i + 0.5 - C/2) * res``, ``y_left = (j + 0.5 - C/2) * res`` of the pose estimate.
  ``ObsConfig.map_crop_cells = 0``: no ``"map"`` at all (a scan-only state such as D3QN's; the
  crop, which nothing would read, is not computed).
  With ``ObsConfig.map_channels`` set, ``(L, C, C)`` binary layers instead (free, occupied,
  unknown, frontier, visited; :mod:`eeslam.env.map_layers`), outside the map 0.
* ``"global_map"`` ``(L + 1, g, g)`` (``global_cells > 0``): the whole map's layers max-pooled
  plus the robot's block; ``"extras"`` (``extras``): completeness and phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from gymnasium import spaces
from numba import njit

from eeslam.types import GridSpec, OccupancyGrid, Pose2D

if TYPE_CHECKING:
    from eeslam.env.map_layers import LayerBits


@dataclass(frozen=True)
class ObsConfig:
    """Observation layout: scan decimation and the map crop (cells and metres per cell)."""

    n_scan: int = 180
    map_crop_cells: int = 64
    """side of the ``"map"`` crop (cells); 0: no ``"map"`` in the observation"""
    map_crop_resolution_m: float = 0.1
    unknown_value: float = 0.5
    too_close: str = "open"
    """a beam nearer than the lidar's minimum range reads ``"open"`` (1, as the sensor's
    ``+inf``: what the shipped DDPG policy was trained on) or ``"blocked"`` (0)"""
    map_channels: tuple[str, ...] = ()
    """``()``: the single-channel map (unknown 0.5); else ``"map"`` holds these layers of
    :data:`eeslam.env.map_layers.LAYERS` (binary, max over each crop cell)"""
    global_cells: int = 0
    """``> 0``: ``"global_map"`` ``(len(map_channels) + 1, g, g)``, the whole map max-pooled,
    plus the robot's block (needs ``map_channels``)"""
    extras: tuple[str, ...] = ()
    """scalars in ``"extras"``: ``"completeness"`` (0–1) and ``"phase"`` (0 explore, 1 once
    completeness reached ``phase_threshold``)"""
    phase_threshold: float = 0.95

    def __post_init__(self) -> None:
        from eeslam.env.map_layers import LAYERS

        object.__setattr__(self, "map_channels", tuple(str(c) for c in self.map_channels))
        object.__setattr__(self, "extras", tuple(str(c) for c in self.extras))
        if self.n_scan < 1 or self.map_crop_cells < 0 or not self.map_crop_resolution_m > 0:
            raise ValueError("ObsConfig: n_scan and map_crop_resolution_m > 0, "
                             "map_crop_cells >= 0")
        if self.map_crop_cells == 0 and (self.map_channels or self.global_cells):
            raise ValueError("ObsConfig: map_channels and global_cells need map_crop_cells > 0")
        if self.too_close not in ("open", "blocked"):
            raise ValueError(f"ObsConfig: too_close must be 'open' or 'blocked', got "
                             f"{self.too_close!r}")
        bad = [c for c in self.map_channels if c not in LAYERS]
        if bad or len(set(self.map_channels)) != len(self.map_channels):
            raise ValueError(f"ObsConfig: map_channels must be distinct names of {LAYERS}, got "
                             f"{list(self.map_channels)}")
        if self.global_cells < 0 or (self.global_cells and not self.map_channels):
            raise ValueError("ObsConfig: global_cells must be >= 0 and needs map_channels")
        bad = [e for e in self.extras if e not in ("completeness", "phase")]
        if bad:
            raise ValueError(f"ObsConfig: extras must be 'completeness' / 'phase', got {bad}")


def observation_space(cfg: ObsConfig) -> spaces.Dict:
    """The float32 ``gymnasium.spaces.Dict`` matching :func:`build_observation`."""
    c = cfg.map_crop_cells
    out: dict[str, spaces.Space] = {  # type: ignore[type-arg]
        "scan": spaces.Box(0.0, 1.0, shape=(cfg.n_scan,), dtype=np.float32),
        "prev_action": spaces.Box(np.array([0.0, -1.0], dtype=np.float32),
                                  np.array([1.0, 1.0], dtype=np.float32), dtype=np.float32),
    }
    if c:
        out["map"] = spaces.Box(0.0, 1.0, shape=(max(len(cfg.map_channels), 1), c, c),
                                dtype=np.float32)
    if cfg.global_cells:
        g = cfg.global_cells
        out["global_map"] = spaces.Box(0.0, 1.0, shape=(len(cfg.map_channels) + 1, g, g),
                                       dtype=np.float32)
    if cfg.extras:
        out["extras"] = spaces.Box(0.0, 1.0, shape=(len(cfg.extras),), dtype=np.float32)
    return spaces.Dict(out)


def scan_observation(ranges_m: np.ndarray, range_max_m: float, n_scan: int,
                     blocked: np.ndarray | None = None) -> np.ndarray:
    """Decimated, normalised scan ``(n_scan,)`` float32 (no return → 1; a beam of the optional
    bool mask ``blocked`` → 0)."""
    stride = max(ranges_m.shape[0] // n_scan, 1)
    if blocked is not None and blocked.any():
        ranges_m = np.where(blocked, 0.0, ranges_m)
    r = np.minimum(ranges_m[::stride][:n_scan] * (1.0 / range_max_m), 1.0)  # inf -> 1
    if r.shape[0] == n_scan:
        return r.astype(np.float32)
    out = np.ones(n_scan, dtype=np.float32)
    out[: r.shape[0]] = r
    return out


@njit(cache=True)
def _crop(data, origin_x, origin_y, res, x, y, yaw, cells, crop_res, unknown):  # type: ignore[no-untyped-def]
    ny, nx = data.shape
    out = np.empty((1, cells, cells), dtype=np.float32)
    k = crop_res / res  # crop cell side in map cells
    c = math.cos(yaw) * k
    s = math.sin(yaw) * k
    half = cells / 2.0
    gx = (x - origin_x) / res
    gy = (y - origin_y) / res
    for i in range(cells):
        fx = i + 0.5 - half
        f0 = 0.5 - half
        px = gx + c * fx - s * f0  # map-cell coordinates of crop cell (i, 0)
        py = gy + s * fx + c * f0
        for j in range(cells):
            v = unknown
            if px >= 0.0 and py >= 0.0:
                col = int(px)
                row = int(py)
                if col < nx and row < ny:
                    d = data[row, col]
                    if d == 0:
                        v = 0.0
                    elif d == 100:
                        v = 1.0
            out[0, i, j] = v
            px -= s  # step along the robot's +y (left)
            py += c
    return out


def map_crop(
    data: np.ndarray, spec: GridSpec, pose: Pose2D, cells: int, crop_res_m: float,
    unknown_value: float = 0.5,
) -> np.ndarray:
    """Robot-centred, heading-aligned crop ``(1, cells, cells)`` float32 of a ROS grid ``data``."""
    return _crop(  # type: ignore[no-any-return]
        np.ascontiguousarray(data, dtype=np.int8), float(spec.origin_x_m), float(spec.origin_y_m),
        float(spec.resolution_m), float(pose.x_m), float(pose.y_m), float(pose.yaw_rad),
        int(cells), float(crop_res_m), np.float32(unknown_value))


def build_observation(
    ranges_m: np.ndarray,
    range_max_m: float,
    prev_action: np.ndarray,
    occupancy: OccupancyGrid | None,
    pose_est: Pose2D,
    cfg: ObsConfig,
    too_close: np.ndarray | None = None,
    visited: np.ndarray | None = None,
    completeness: float = 0.0,
    phase: float = 0.0,
    layers: LayerBits | None = None,
) -> dict[str, np.ndarray]:
    """Assemble the observation dict (see module docstring); ``too_close`` is the scan's mask
    of beams nearer than the minimum range (used when ``cfg.too_close == "blocked"``),
    ``visited`` the bool grid of the path so far (the ``"visited"`` layer), ``completeness`` and
    ``phase`` the ``"extras"``; ``layers`` the caller's incremental layer grid (the env's; the
    same observation as without it, computed from the cells that changed). ``occupancy`` may be
    ``None`` when ``cfg.map_crop_cells == 0`` (no map is read)."""
    from eeslam.env.map_layers import crop_layers, global_view, layer_bits

    blocked = too_close if cfg.too_close == "blocked" else None
    out = {
        "scan": scan_observation(ranges_m, range_max_m, cfg.n_scan, blocked),
        "prev_action": np.asarray(prev_action, dtype=np.float32).reshape(2).copy(),
    }
    if cfg.map_crop_cells == 0:                 # a scan-only state: no map to crop
        pass
    elif occupancy is None:
        raise ValueError("build_observation: the map crop needs the occupancy grid")
    elif not cfg.map_channels:
        out["map"] = map_crop(occupancy.data, occupancy.spec, pose_est, cfg.map_crop_cells,
                              cfg.map_crop_resolution_m, cfg.unknown_value)
    else:
        seen = visited if visited is not None else np.zeros(occupancy.data.shape, dtype=bool)
        bits = layers.update(occupancy.data, seen) if layers is not None else layer_bits(
            occupancy.data, seen)
        out["map"] = crop_layers(bits, cfg.map_channels, occupancy.spec, pose_est,
                                 cfg.map_crop_cells, cfg.map_crop_resolution_m)
        if cfg.global_cells:
            out["global_map"] = global_view(bits, cfg.map_channels, occupancy.spec, pose_est,
                                            cfg.global_cells)
    if cfg.extras:
        vals = {"completeness": completeness, "phase": phase}
        out["extras"] = np.array([vals[e] for e in cfg.extras], dtype=np.float32)
    return out
