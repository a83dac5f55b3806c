"""Episode videos: the env's rendered frames (:mod:`eeslam.env.render` — SLAM map, robot, scan,
path) collected during a run and written as ``episode.mp4`` (H.264 through ``imageio-ffmpeg``'s
bundled ffmpeg) or ``episode.gif`` (``video_format=gif``; also the fallback when ffmpeg fails).

``eeslam-run video=true`` attaches a :class:`FrameCollector` to the rollout's step callback; a
frame is kept every ``video_every_steps`` control steps and played at ``video_fps`` (the default
5 steps per frame at 10 fps plays a 0.2 s control period 10× faster than real time). The file is
written under a temporary name and moved into place.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger(__name__)


class FrameCollector:
    """Keeps ``env.render_rgb()`` every ``every_steps`` calls (call it after each step)."""

    def __init__(self, env: Any, every_steps: int = 5, max_frames: int = 3000) -> None:
        if int(every_steps) < 1:
            raise ValueError("every_steps must be >= 1")
        self.env = env
        self.every_steps = int(every_steps)
        self.max_frames = int(max_frames)
        self.frames: list[np.ndarray] = []
        self._calls = 0

    def capture(self, force: bool = False) -> None:
        """Keep the current frame if it is due (or ``force``) and the cap is not reached."""
        due = self._calls % self.every_steps == 0
        self._calls += 1
        if (due or force) and len(self.frames) < self.max_frames:
            frame = self.env.render_rgb()
            if self.frames and frame.shape != self.frames[0].shape:
                return  # a map that grew changes the frame size: keep the video's size
            self.frames.append(frame)


def write_video(frames: list[np.ndarray], path: Path, fps: float = 10.0) -> Path:
    """Write ``frames`` (RGB uint8, one size) to ``path`` (``.mp4`` or ``.gif``); return the path
    written (``.gif`` beside it when MP4 encoding fails)."""
    import imageio.v2 as imageio

    if not frames:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".mp4":
        tmp = path.with_name(f".{path.stem}.part.mp4")
        try:
            with imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                    pixelformat="yuv420p", macro_block_size=2) as w:
                for f in frames:
                    w.append_data(f)  # type: ignore[attr-defined]
            os.replace(tmp, path)
            return path
        except Exception as exc:  # no usable ffmpeg: fall back to a GIF
            log.warning("MP4 encoding failed (%s); writing a GIF", exc)
            tmp.unlink(missing_ok=True)
            path = path.with_suffix(".gif")
    tmp = path.with_name(f".{path.stem}.part.gif")
    imageio.mimsave(tmp, list(frames), format="GIF", duration=1.0 / fps,  # type: ignore[arg-type]
                    loop=0)
    os.replace(tmp, path)
    return path
