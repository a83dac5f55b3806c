"""Episode videos (frames from the env's renderer) and the completeness bands of the figures."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import imageio.v2 as imageio
import numpy as np
import pytest

import eeslam  # noqa: F401
from eeslam.report.curves import RunTrace, band, read_trace
from eeslam.report.stats import mean_ci95
from eeslam.video import FrameCollector, write_video


def test_frames_of_a_rendered_episode_become_an_mp4_and_a_gif(tmp_path: Path) -> None:
    env = gymnasium.make("eeslam/ActiveSlam-Env1-Oracle-v0").unwrapped
    env.reset(seed=0)
    frames = FrameCollector(env, every_steps=3)
    for _ in range(9):
        env.step(np.array([1.0, 0.2], dtype=np.float32))
        frames.capture()
    assert len(frames.frames) == 3
    mp4 = write_video(frames.frames, tmp_path / "episode.mp4", fps=5)
    assert mp4.suffix == ".mp4" and imageio.get_reader(mp4).count_frames() == 3
    gif = write_video(frames.frames, tmp_path / "episode.gif", fps=5)
    assert len(imageio.mimread(gif)) == 3
    assert not list(tmp_path.glob(".*part*"))
    with pytest.raises(ValueError):
        write_video([], tmp_path / "none.mp4")


def _trace(t: list[float], m: list[float]) -> RunTrace:
    return RunTrace(np.array(t), np.array(t) * 0.1, np.array(m))


def test_band_holds_the_last_value_and_is_the_t_interval_of_the_seeds() -> None:
    a = _trace([0.0, 1.0, 2.0], [0.1, 0.5, 0.6])
    b = _trace([0.0, 1.0, 2.0, 3.0, 4.0], [0.2, 0.4, 0.7, 0.8, 0.9])
    c = _trace([0.0, 4.0], [0.0, 0.8])
    res = band([a, b, c], "t_s")
    assert res.n_runs == 3 and res.x[-1] == pytest.approx(4.0)
    i = int(np.argmin(np.abs(res.x - 4.0)))
    m, h = mean_ci95([0.6, 0.9, 0.8])  # a held at its last value 0.6 after t = 2 s
    assert res.mean[i] == pytest.approx(m)
    assert res.hi[i] == pytest.approx(min(m + h, 1.0))
    assert res.lo[i] == pytest.approx(m - h)
    single = band([a], "path_m")
    assert single.x[-1] == pytest.approx(0.2) and np.array_equal(single.lo, single.mean)


def test_read_trace_accumulates_the_true_path(tmp_path: Path) -> None:
    csv = tmp_path / "steps.csv"
    csv.write_text("t_s,x_true_m,y_true_m,completeness\n0.2,0,0,0.1\n0.4,3,4,0.2\n"
                   "0.6,3,5,0.3\n", encoding="utf-8")
    tr = read_trace(csv)
    assert tr.path_m.tolist() == [0.0, 5.0, 6.0]
    csv.write_text("t_s,completeness\n0.2,0.1\n", encoding="utf-8")
    with pytest.raises(Exception, match="x_true_m"):
        read_trace(csv)
