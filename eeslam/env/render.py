"""Rendering of :class:`~eeslam.env.active_slam_env.ActiveSlamEnv`: one RGB frame of the SLAM map,
the robot and its scan (``render_mode="rgb_array"``, also the frames of an episode video).

The frame is drawn with OpenCV on the SLAM map's own grid, upscaled to ``min_side_px``: free
cells white, occupied black, unknown grey (map_server's 254 / 0 / 205), the ground-truth path
(blue), the scan end points (red; beams with no return are not drawn), the ground-truth robot
(green disc of the robot's radius with a heading tick) and the SLAM estimate (orange tick). North
is up (row 0 of the image is the map's top row), 1 px = ``resolution_m / scale`` m. A legend
strip below the map names the colours and prints time and completeness.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from eeslam.types import OccupancyGrid, Pose2D, Scan

#: BGR-free RGB colours of the frame's elements.
FREE_RGB = (254, 254, 254)
OCCUPIED_RGB = (0, 0, 0)
UNKNOWN_RGB = (205, 205, 205)
PATH_RGB = (31, 119, 180)
SCAN_RGB = (214, 39, 40)
ROBOT_RGB = (44, 160, 44)
ESTIMATE_RGB = (255, 127, 14)
LEGEND_PX = 22


@dataclass(frozen=True)
class FrameInput:
    """What one frame shows (world frame, metres)."""

    occupancy: OccupancyGrid
    pose_true: Pose2D
    pose_est: Pose2D
    scan: Scan
    path_xy_m: np.ndarray
    robot_radius_m: float
    t_s: float
    completeness: float


def map_rgb(grid: OccupancyGrid) -> np.ndarray:
    """``(ny, nx, 3)`` uint8 RGB of a ROS grid, row 0 = the map's *top* row (image order)."""
    img = np.empty((*grid.data.shape, 3), dtype=np.uint8)
    img[:] = UNKNOWN_RGB
    img[grid.data == 0] = FREE_RGB
    img[grid.data == 100] = OCCUPIED_RGB
    return np.ascontiguousarray(img[::-1])


def _scale(grid: OccupancyGrid, min_side_px: int) -> int:
    return max(1, int(np.ceil(min_side_px / max(min(grid.data.shape), 1))))


def _to_px(xy_m: np.ndarray, grid: OccupancyGrid, scale: int) -> np.ndarray:
    """World metres ``(n, 2)`` -> integer pixel ``(col, row)`` of the upscaled image."""
    s = grid.spec
    col = (xy_m[:, 0] - s.origin_x_m) / s.resolution_m * scale
    row = (s.ny - (xy_m[:, 1] - s.origin_y_m) / s.resolution_m) * scale
    return np.stack([col, row], axis=1).round().astype(np.int32)


def scan_endpoints_m(scan: Scan, pose: Pose2D) -> np.ndarray:
    """``(n_valid, 2)`` world-frame end points of the beams that returned (sensor at the base)."""
    r = np.asarray(scan.ranges_m, dtype=np.float64)
    ang = scan.angle_min_rad + scan.angle_increment_rad * np.arange(r.shape[0]) + pose.yaw_rad
    ok = np.isfinite(r)
    return np.stack([pose.x_m + r[ok] * np.cos(ang[ok]), pose.y_m + r[ok] * np.sin(ang[ok])], 1)


def _tick(img: np.ndarray, pose: Pose2D, length_m: float, grid: OccupancyGrid, scale: int,
          rgb: tuple[int, int, int], thickness: int) -> None:
    tip = np.array([[pose.x_m, pose.y_m],
                    [pose.x_m + length_m * np.cos(pose.yaw_rad),
                     pose.y_m + length_m * np.sin(pose.yaw_rad)]])
    a, b = _to_px(tip, grid, scale)
    cv2.line(img, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), rgb, thickness, cv2.LINE_AA)


def _legend(width: int, frame: FrameInput) -> np.ndarray:
    strip = np.full((LEGEND_PX, width, 3), 255, dtype=np.uint8)
    items = [("free", FREE_RGB), ("occupied", OCCUPIED_RGB), ("unknown", UNKNOWN_RGB),
             ("path", PATH_RGB), ("scan", SCAN_RGB), ("robot", ROBOT_RGB),
             ("SLAM", ESTIMATE_RGB)]
    x = 4
    for name, rgb in items:
        cv2.rectangle(strip, (x, 6), (x + 10, 16), rgb, -1)
        cv2.rectangle(strip, (x, 6), (x + 10, 16), (90, 90, 90), 1)
        cv2.putText(strip, name, (x + 13, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 1,
                    cv2.LINE_AA)
        x += 16 + 7 * len(name)
    text = f"t={frame.t_s:.1f}s M={100 * frame.completeness:.1f}%"
    cv2.putText(strip, text, (max(x + 4, width - 7 * len(text)), 16), cv2.FONT_HERSHEY_SIMPLEX,
                0.35, (0, 0, 0), 1, cv2.LINE_AA)
    return strip


def render_frame(frame: FrameInput, min_side_px: int = 480) -> np.ndarray:
    """One RGB frame ``(H, W, 3)`` uint8 of ``frame`` (H and W even, for video encoders)."""
    grid = frame.occupancy
    scale = _scale(grid, min_side_px)
    img = cv2.resize(map_rgb(grid), None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    if len(frame.path_xy_m) >= 2:
        pts = _to_px(np.asarray(frame.path_xy_m, dtype=np.float64), grid, scale)
        cv2.polylines(img, [pts.reshape(-1, 1, 2)], False, PATH_RGB, 1, cv2.LINE_AA)
    for c, r in _to_px(scan_endpoints_m(frame.scan, frame.pose_true), grid, scale):
        cv2.circle(img, (int(c), int(r)), max(1, scale // 3), SCAN_RGB, -1)
    centre = _to_px(np.array([[frame.pose_true.x_m, frame.pose_true.y_m]]), grid, scale)[0]
    radius_px = max(2, int(round(frame.robot_radius_m / grid.spec.resolution_m * scale)))
    cv2.circle(img, (int(centre[0]), int(centre[1])), radius_px, ROBOT_RGB, -1, cv2.LINE_AA)
    _tick(img, frame.pose_true, 2.0 * frame.robot_radius_m, grid, scale, (0, 80, 0), 2)
    _tick(img, frame.pose_est, 2.5 * frame.robot_radius_m, grid, scale, ESTIMATE_RGB, 1)
    out = np.concatenate([img, _legend(img.shape[1], frame)], axis=0)
    h, w = out.shape[0] - out.shape[0] % 2, out.shape[1] - out.shape[1] % 2
    return np.ascontiguousarray(out[:h, :w])
