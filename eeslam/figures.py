"""Figures of recorded runs, laid out like the paper's Figs. 7–11.

* :func:`plot_run` — one run's final SLAM map with its ground-truth path (the run folder's
  ``map_trajectory.png``);
* :func:`figure_maps` — Fig. 8: final maps, one row per environment, one column per method;
* :func:`figure_trajectories` — Figs. 9–11: per environment, the paths (blue, as in the paper;
  the exploitation phase of a two-phase method in orange) over each method's map;
* :func:`figure_evo` — per environment, ground truth vs. SLAM estimate drawn with evo's plotting;
* :func:`figure_collision_rate` — Fig. 7: collision rate over training episodes from the shipped
  training logs (``eeslam/checkpoints/<agent>/train_log.csv``, package data);
* :func:`eeslam.report.curve_figures.figure_completeness` — completeness against time and path
  length per method and environment, 95 % bands over seeds (from ``steps.csv``).

Every figure uses one style (:mod:`eeslam.report.style`, ``eeslam.mplstyle``), is written as PNG
and PDF, draws maps in metres on equal axes with a free / occupied / unknown key, and marks each
path's start (circle), end (square) and collisions (cross).

Everything reads run folders (:mod:`eeslam.recording`) only; nothing here runs an episode.
``python -m eeslam.figures RESULTS_DIR --out DIR`` writes all of them and a ``figures.json``
manifest naming every figure made and every one that could not be (with the reason).
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError
from eeslam.metrics.tum import read_tum
from eeslam.paths import CHECKPOINTS_DIR
from eeslam.recording import atomic_write_json, is_finished, read_map, read_metrics
from eeslam.report.style import map_key_handles, save_figure, use_style
from eeslam.types import OccupancyGrid
from eeslam.world.base import World

os.environ.setdefault("MPLBACKEND", "Agg")
log = logging.getLogger(__name__)

METHOD_ORDER = ("MC", "FD", "DDS", "Ours")
PHASE_COLOURS = {"explore": "tab:blue", "exploit": "tab:orange"}


@dataclass(frozen=True)
class RunView:
    """What the figures need of one finished run folder."""

    env: str
    method: str
    seed: int
    run_dir: Path
    final_map: OccupancyGrid
    traj_true: np.ndarray
    traj_est: np.ndarray
    phases: tuple[str, ...]
    collisions_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


def map_image(grid: OccupancyGrid) -> np.ndarray:
    """Grey levels of a ROS grid as map_server draws it (free 254, occupied 0, unknown 205),
    uint8 ``(ny, nx)``, row 0 at the bottom (draw with ``origin="lower"``)."""
    img = np.full(grid.data.shape, 205, dtype=np.uint8)
    img[grid.data == 0] = 254
    img[grid.data == 100] = 0
    return img


def _extent(grid: OccupancyGrid) -> tuple[float, float, float, float]:
    s = grid.spec
    return (s.origin_x_m, s.origin_x_m + s.width_m, s.origin_y_m, s.origin_y_m + s.height_m)


def draw_map(ax: Any, grid: OccupancyGrid) -> None:
    """A map in metres (world frame) on equal axes."""
    ax.imshow(map_image(grid), cmap="gray", vmin=0, vmax=255, origin="lower",
              extent=_extent(grid), interpolation="nearest")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_map_and_path(ax: Any, grid: OccupancyGrid, traj_true: np.ndarray,
                      phases: Sequence[str] | None = None, traj_est: np.ndarray | None = None,
                      collisions_xy: np.ndarray | None = None) -> None:
    """Draw a map and a path on a matplotlib axis (metres, world frame) with start (circle),
    end (square) and collision (cross) markers."""
    draw_map(ax, grid)
    if traj_est is not None and len(traj_est):
        ax.plot(traj_est[:, 1], traj_est[:, 2], color="tab:red", lw=0.6, alpha=0.7,
                label="SLAM estimate")
    if len(traj_true):
        labels = np.asarray(phases if phases is not None else ["explore"] * len(traj_true))
        for phase, colour in PHASE_COLOURS.items():
            sel = labels == phase
            if sel.any():
                xy = np.where(sel[:, None], traj_true[:, 1:3], np.nan)
                ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.0, label=f"path ({phase})")
        ax.plot(traj_true[0, 1], traj_true[0, 2], "o", color="tab:green", ms=5, mec="k",
                mew=0.5, label="start", zorder=5)
        ax.plot(traj_true[-1, 1], traj_true[-1, 2], "s", color="tab:purple", ms=5, mec="k",
                mew=0.5, label="end", zorder=5)
    if collisions_xy is not None and len(collisions_xy):
        ax.plot(collisions_xy[:, 0], collisions_xy[:, 1], "x", color="crimson", ms=7, mew=1.5,
                label="collision", zorder=6)


def _aspect(grid: OccupancyGrid) -> float:
    """Height over width of a map, clipped to [0.3, 3] (a figure's height follows it)."""
    spec = grid.spec
    return float(np.clip(spec.height_m / max(spec.width_m, 1e-9), 0.3, 3.0))


def _legend_below(fig: Any, axes: Any, with_map_key: bool = True) -> None:
    """One legend for the figure, below the panels (never over a map)."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if with_map_key:
        for h in map_key_handles():
            handles.append(h)
            labels.append(h.get_label())
    if handles:   # as many columns as the figure's width holds (~1.3 in an entry)
        ncol = max(1, min(len(handles), int(fig.get_figwidth() / 1.3)))
        fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=ncol)


def _save(fig: Any, path: Path) -> Path:
    """Write ``path`` (PNG) and its PDF twin; return the PNG path."""
    return save_figure(fig, Path(path))[0]


def plot_run(path: Path, final_map: OccupancyGrid, traj_true: np.ndarray,
             traj_est: np.ndarray | None = None, world: World | None = None, title: str = "",
             phases: Sequence[str] | None = None,
             collisions_xy: np.ndarray | None = None) -> Path:
    """A run's map and path as PNG + PDF (like one panel of the paper's Figs. 8–11)."""
    import matplotlib.pyplot as plt

    del world  # the map carries its own geometry
    use_style()
    fig, ax = plt.subplots(figsize=(5.5, 5.5 * _aspect(final_map) + 0.6), layout="constrained")
    draw_map_and_path(ax, final_map, np.asarray(traj_true), phases, traj_est, collisions_xy)
    ax.set_title(title)
    _legend_below(fig, ax)
    return _save(fig, Path(path))


# ----------------------------------------------------------------------------- reading runs
def _steps_of(run_dir: Path, n: int) -> tuple[tuple[str, ...], np.ndarray]:
    """Phases (one per trajectory pose) and collision points ``(k, 2)`` of ``steps.csv``."""
    steps = run_dir / "steps.csv"
    none = np.zeros((0, 2))
    if not steps.is_file():
        return ("explore",) * n, none
    import pandas as pd

    df = pd.read_csv(steps)
    out = tuple(str(p) for p in df["phase"]) if "phase" in df else ()
    if len(out) == n - 1 and out:  # the trajectory has the start pose prepended
        out = (out[0], *out)
    hits = none
    if {"collided", "x_true_m", "y_true_m"} <= set(df.columns):
        sel = df["collided"].astype(int).to_numpy() == 1
        hits = df.loc[sel, ["x_true_m", "y_true_m"]].to_numpy(dtype=float)
    return (out if len(out) == n else ("explore",) * n), hits


def collect_runs(results_dir: Path) -> list[RunView]:
    """Every finished run under ``results_dir`` (``<env>/<method>/seed=<k>/``)."""
    views: list[RunView] = []
    for metrics_path in sorted(Path(results_dir).rglob("metrics.json")):
        run_dir = metrics_path.parent
        if not is_finished(run_dir) or not (run_dir / "map.yaml").is_file():
            continue
        run = read_metrics(run_dir).get("run") or {}  # EeslamInputError naming a bad file
        true = read_tum(run_dir / "traj_true.tum")
        phases, hits = _steps_of(run_dir, len(true))
        views.append(RunView(
            env=str(run.get("env", run_dir.parent.parent.name)),
            method=str(run.get("method", run_dir.parent.name)),
            seed=int(run.get("seed", 0)),
            run_dir=run_dir,
            final_map=read_map(run_dir / "map.yaml"),
            traj_true=true,
            traj_est=read_tum(run_dir / "traj_est.tum"),
            phases=phases,
            collisions_xy=hits,
        ))
    return views


def _first_seed(runs: Sequence[RunView]) -> dict[tuple[str, str], RunView]:
    pick: dict[tuple[str, str], RunView] = {}
    for v in sorted(runs, key=lambda r: r.seed):
        pick.setdefault((v.env, v.method), v)
    return pick


def _methods(runs: Sequence[RunView]) -> list[str]:
    found = {r.method for r in runs}
    return [m for m in METHOD_ORDER if m in found] + sorted(found - set(METHOD_ORDER))


# ----------------------------------------------------------------------------- figures
def _panel_size(runs: Sequence[RunView], width_in: float) -> tuple[float, float]:
    """Panel ``(width, height)`` in inches following the maps' aspect (no empty bands)."""
    return width_in, width_in * max((_aspect(v.final_map) for v in runs), default=1.0)


def _no_run(ax: Any) -> None:
    ax.text(0.5, 0.5, "no run", ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()


def figure_maps(runs: Sequence[RunView], out_dir: Path) -> Path:
    """Fig. 8: the final SLAM maps, rows = environments, columns = methods (lowest seed), each
    environment's panels on one scale in metres, with the map key below."""
    import matplotlib.pyplot as plt

    use_style()
    pick = _first_seed(runs)
    envs, methods = sorted({r.env for r in runs}), _methods(runs)
    w, h = _panel_size(runs, 2.6)
    fig, axes = plt.subplots(len(envs), len(methods), squeeze=False, layout="constrained",
                             figsize=(w * len(methods), h * len(envs) + 0.5))
    for i, env in enumerate(envs):
        first = None
        for j, method in enumerate(methods):
            ax = axes[i][j]
            view = pick.get((env, method))
            if view is None:
                _no_run(ax)
                continue
            draw_map(ax, view.final_map)
            if first is None:
                first = ax
            else:
                ax.sharex(first)
                ax.sharey(first)
            ax.set_title(f"{method} (seed {view.seed})" if i == 0 else f"seed {view.seed}")
            if j:
                ax.set_ylabel("")
            if i < len(envs) - 1:
                ax.set_xlabel("")
        axes[i][0].annotate(env, xy=(-0.35, 0.5), xycoords="axes fraction", rotation=90,
                            ha="center", va="center", fontweight="bold")
    _legend_below(fig, axes)
    fig.suptitle("Final SLAM maps (cf. paper Fig. 8)")
    return _save(fig, out_dir / "fig8_maps.png")


def figure_trajectories(runs: Sequence[RunView], out_dir: Path) -> list[Path]:
    """Figs. 9–11: per environment, each method's path over its map (lowest seed), one scale."""
    import matplotlib.pyplot as plt

    use_style()
    pick = _first_seed(runs)
    methods = _methods(runs)
    paths = []
    for env in sorted({r.env for r in runs}):
        w, h = _panel_size([r for r in runs if r.env == env], 3.0)
        fig, axes = plt.subplots(1, len(methods), squeeze=False, layout="constrained",
                                 figsize=(w * len(methods), h + 0.9), sharex=True, sharey=True)
        for j, method in enumerate(methods):
            ax = axes[0][j]
            view = pick.get((env, method))
            if view is None:
                _no_run(ax)
                continue
            draw_map_and_path(ax, view.final_map, view.traj_true, view.phases,
                              collisions_xy=view.collisions_xy)
            ax.set_title(method)
            if j:
                ax.set_ylabel("")
        _legend_below(fig, axes)
        fig.suptitle(f"{env}: robot paths (exploitation orange), cf. paper Figs. 9–11")
        paths.append(_save(fig, out_dir / f"fig_traj_{env}.png"))
    return paths


def figure_evo(runs: Sequence[RunView], out_dir: Path) -> list[Path]:
    """Per environment, ground truth vs. SLAM estimate (the trajectories evo's APE compares),
    in the figures' style, one scale in metres."""
    import matplotlib.pyplot as plt

    use_style()
    pick = _first_seed(runs)
    methods = _methods(runs)
    paths = []
    for env in sorted({r.env for r in runs}):
        fig, axes = plt.subplots(1, len(methods), squeeze=False, layout="constrained",
                                 figsize=(3.0 * len(methods), 3.6), sharex=True, sharey=True)
        for j, method in enumerate(methods):
            ax = axes[0][j]
            view = pick.get((env, method))
            if view is None or len(view.traj_true) < 2 or len(view.traj_est) < 2:
                _no_run(ax)
                continue
            ax.plot(view.traj_true[:, 1], view.traj_true[:, 2], "--", color="0.4",
                    label="ground truth")
            ax.plot(view.traj_est[:, 1], view.traj_est[:, 2], color="tab:red", lw=0.9,
                    label="SLAM estimate")
            ax.plot(view.traj_true[0, 1], view.traj_true[0, 2], "o", color="tab:green", ms=5,
                    mec="k", mew=0.5, label="start")
            ax.set_aspect("equal", adjustable="box")
            ax.set_title(method)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)" if j == 0 else "")
        _legend_below(fig, axes, with_map_key=False)
        fig.suptitle(f"{env}: trajectories, ground truth vs. SLAM estimate")
        paths.append(_save(fig, out_dir / f"fig_evo_{env}.png"))
    return paths


def figure_collision_rate(logs: dict[str, Path], out_dir: Path) -> Path | None:
    """Fig. 7: collision rate over training episodes (100-episode window and cumulative) above
    completeness per episode, one line per available log — drawn by the training harness's
    :func:`eeslam.training.curves.plot_fig7`, so the shipped curves and the report's agree."""
    from eeslam.training.curves import plot_fig7

    present = {k: p for k, p in logs.items() if p.is_file()}
    if not present:
        return None
    use_style()
    return plot_fig7(present, out_dir / "fig7_collision_rate.png", save=_save)


def default_training_logs(checkpoints_dir: Path) -> dict[str, Path]:
    """The shipped training logs of the two learned methods."""
    return {"Ours": checkpoints_dir / "ddpg_bee" / "train_log.csv",
            "DDS": checkpoints_dir / "d3qn_dopt" / "train_log.csv"}


def _run_figures(runs: list[RunView], out_dir: Path, made: dict[str, list[str]],
                 missing: dict[str, str]) -> None:
    from eeslam.report.curve_figures import figure_completeness

    methods = _methods(runs)
    jobs: list[tuple[str, Any]] = [
        ("fig8_maps", figure_maps), ("fig9_11_trajectories", figure_trajectories),
        ("evo_trajectories", figure_evo),
        ("completeness_vs_time", lambda r, o: figure_completeness(r, o, methods, "t_s")),
        ("completeness_vs_path", lambda r, o: figure_completeness(r, o, methods, "path_m"))]
    for name, fn in jobs:
        try:
            result = fn(runs, out_dir)
            paths = result if isinstance(result, list) else [result]
            made[name] = [str(p) for p in paths]
        except Exception as exc:
            log.exception("figure %s failed", name)
            missing[name] = f"{type(exc).__name__}: {exc}"


def _videos(videos_dir: Path, out_dir: Path) -> list[str]:
    """The episode videos recorded in run folders (``eeslam-run video=true``) below
    ``videos_dir``, copied to ``out_dir/episode_<env>_<method>_seed<k>.<ext>``."""
    import shutil

    out = []
    for ext in ("mp4", "gif"):
        for src in sorted(Path(videos_dir).rglob(f"episode.{ext}")):
            run = src.parent
            name = f"episode_{run.parents[2].name}_{run.parents[1].name}_{run.name}"
            dst = out_dir / (name.replace("=", "") + f".{ext}")
            tmp = dst.with_name(f".{dst.stem}.part.{ext}")
            out_dir.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, tmp)
            os.replace(tmp, dst)
            out.append(str(dst))
    return out


def make_figures(results_dir: Path, out_dir: Path, checkpoints_dir: Path,
                 videos_dir: Path | None = None) -> dict[str, Any]:
    """Write every figure (PNG and PDF); return (and write as ``figures.json``) a manifest
    ``{"figures": {name: [png paths]}, "pdf": {name: [pdf paths]}, "videos": [paths],
    "missing": {name: reason}}``."""
    made: dict[str, list[str]] = {}
    missing: dict[str, str] = {}
    runs = collect_runs(results_dir)
    if not runs:
        for name in ("fig8_maps", "fig9_11_trajectories", "evo_trajectories",
                     "completeness_vs_time", "completeness_vs_path"):
            missing[name] = f"no finished runs under {results_dir}"
    else:
        _run_figures(runs, out_dir, made, missing)
    logs = default_training_logs(checkpoints_dir)
    try:
        fig7 = figure_collision_rate(logs, out_dir)
        if fig7 is None:
            names = ", ".join(map(str, logs.values()))
            missing["fig7_collision_rate"] = f"no training log: {names}"
        else:
            made["fig7_collision_rate"] = [str(fig7)]
            absent = [k for k, p in logs.items() if not p.is_file()]
            if absent:
                missing["fig7_collision_rate_partial"] = f"no training log for {absent}"
    except Exception as exc:
        missing["fig7_collision_rate"] = f"{type(exc).__name__}: {exc}"
    pdf = {k: [str(Path(p).with_suffix(".pdf")) for p in v
               if Path(p).with_suffix(".pdf").is_file()] for k, v in made.items()}
    videos_dir = Path(results_dir if videos_dir is None else videos_dir)
    videos = _videos(videos_dir, out_dir) if videos_dir.is_dir() else []
    if not videos:
        missing["episode_video"] = f"no episode.mp4/gif under {videos_dir} (eeslam-run video=true)"
    manifest = {"figures": made, "pdf": pdf, "videos": videos, "missing": missing}
    atomic_write_json(out_dir / "figures.json", manifest)
    return manifest


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m eeslam.figures RESULTS_DIR [--out DIR] [--checkpoints DIR]``."""
    parser = OneLineParser(prog="python -m eeslam.figures")
    parser.add_argument("results_dir", type=Path)
    parser.add_argument("--out", type=Path, default=Path("paper_tables"))
    parser.add_argument("--checkpoints", type=Path, default=CHECKPOINTS_DIR,
                        help="folder of <agent>/train_log.csv (default: the shipped ones)")
    parser.add_argument("--videos", type=Path, default=None,
                        help="folder searched for episode.mp4/gif (default: RESULTS_DIR)")
    args = parser.parse_args(argv)
    try:
        manifest = make_figures(args.results_dir, args.out, args.checkpoints, args.videos)
    except EeslamInputError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    for name, paths in manifest["figures"].items():
        print(f"{name}: {', '.join(paths)}")
    for path in manifest["videos"]:
        print(f"episode_video: {path}")
    for name, reason in manifest["missing"].items():
        print(f"{name}: NOT MADE — {reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
