"""Figures of recorded runs, laid out like the paper's Figs. 7–11.

* :func:`plot_run` — one run's final SLAM map with its ground-truth path (the run folder's
  ``map_trajectory.png``);
* :func:`figure_maps` — Fig. 8: final maps, one row per environment, one column per method;
* :func:`figure_trajectories` — Figs. 9–11: per environment, the paths (blue, as in the paper;
  the exploitation phase of a two-phase method in orange) over each method's map;
* :func:`figure_evo` — per environment, ground truth vs. SLAM estimate drawn with evo's plotting;
* :func:`figure_collision_rate` — Fig. 7: collision rate over training episodes from the shipped
  training logs (``results/checkpoints/<agent>/train_log.csv``).

Everything reads run folders (:mod:`eeslam.recording`) only; nothing here runs an episode.
``python -m eeslam.figures RESULTS_DIR --out DIR`` writes all of them and a ``figures.json``
manifest naming every figure made and every one that could not be (with the reason).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.metrics.tum import read_tum
from eeslam.recording import atomic_write_json, is_finished, read_map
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


def draw_map_and_path(ax: Any, grid: OccupancyGrid, traj_true: np.ndarray,
                      phases: Sequence[str] | None = None, traj_est: np.ndarray | None = None,
                      ) -> None:
    """Draw a map and a path on a matplotlib axis (metres, world frame)."""
    ax.imshow(map_image(grid), cmap="gray", vmin=0, vmax=255, origin="lower",
              extent=_extent(grid), interpolation="nearest")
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
        ax.plot(traj_true[0, 1], traj_true[0, 2], "o", color="tab:green", ms=4, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _save(fig: Any, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.part.png")
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    os.replace(tmp, path)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def plot_run(path: Path, final_map: OccupancyGrid, traj_true: np.ndarray,
             traj_est: np.ndarray | None = None, world: World | None = None, title: str = "",
             phases: Sequence[str] | None = None) -> Path:
    """A run's map and path as a PNG (like one panel of the paper's Figs. 8–11)."""
    import matplotlib.pyplot as plt

    del world  # the map carries its own geometry
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_map_and_path(ax, final_map, np.asarray(traj_true), phases, traj_est)
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=7)
    return _save(fig, Path(path))


# ----------------------------------------------------------------------------- reading runs
def _phases_of(run_dir: Path, n: int) -> tuple[str, ...]:
    steps = run_dir / "steps.csv"
    if not steps.is_file():
        return ("explore",) * n
    lines = steps.read_text(encoding="utf-8").splitlines()[1:]
    out = tuple(line.rsplit(",", 1)[-1] for line in lines)
    if len(out) == n - 1 and out:  # the trajectory has the start pose prepended
        out = (out[0], *out)
    return out if len(out) == n else ("explore",) * n


def collect_runs(results_dir: Path) -> list[RunView]:
    """Every finished run under ``results_dir`` (``<env>/<method>/seed=<k>/``)."""
    views: list[RunView] = []
    for metrics_path in sorted(Path(results_dir).rglob("metrics.json")):
        run_dir = metrics_path.parent
        if not is_finished(run_dir) or not (run_dir / "map.yaml").is_file():
            continue
        run = json.loads(metrics_path.read_text(encoding="utf-8")).get("run", {})
        true = read_tum(run_dir / "traj_true.tum")
        views.append(RunView(
            env=str(run.get("env", run_dir.parent.parent.name)),
            method=str(run.get("method", run_dir.parent.name)),
            seed=int(run.get("seed", 0)),
            run_dir=run_dir,
            final_map=read_map(run_dir / "map.yaml"),
            traj_true=true,
            traj_est=read_tum(run_dir / "traj_est.tum"),
            phases=_phases_of(run_dir, len(true)),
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
def figure_maps(runs: Sequence[RunView], out_dir: Path) -> Path:
    """Fig. 8: the final SLAM maps, rows = environments, columns = methods (lowest seed)."""
    import matplotlib.pyplot as plt

    pick = _first_seed(runs)
    envs, methods = sorted({r.env for r in runs}), _methods(runs)
    fig, axes = plt.subplots(len(envs), len(methods), squeeze=False,
                             figsize=(3.2 * len(methods), 3.2 * len(envs)))
    for i, env in enumerate(envs):
        for j, method in enumerate(methods):
            ax = axes[i][j]
            view = pick.get((env, method))
            if view is None:
                ax.text(0.5, 0.5, "no run", ha="center", va="center", transform=ax.transAxes)
                ax.set_axis_off()
                continue
            ax.imshow(map_image(view.final_map), cmap="gray", vmin=0, vmax=255, origin="lower",
                      extent=_extent(view.final_map), interpolation="nearest")
            ax.set_title(f"{env} — {method} (seed {view.seed})", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle("Final SLAM maps (cf. paper Fig. 8)")
    return _save(fig, out_dir / "fig8_maps.png")


def figure_trajectories(runs: Sequence[RunView], out_dir: Path) -> list[Path]:
    """Figs. 9–11: per environment, each method's path over its map (lowest seed)."""
    import matplotlib.pyplot as plt

    pick = _first_seed(runs)
    methods = _methods(runs)
    paths = []
    for env in sorted({r.env for r in runs}):
        fig, axes = plt.subplots(1, len(methods), squeeze=False,
                                 figsize=(3.6 * len(methods), 3.8))
        for j, method in enumerate(methods):
            ax = axes[0][j]
            view = pick.get((env, method))
            if view is None:
                ax.text(0.5, 0.5, "no run", ha="center", va="center", transform=ax.transAxes)
                ax.set_axis_off()
                continue
            draw_map_and_path(ax, view.final_map, view.traj_true, view.phases)
            ax.set_title(f"{method}", fontsize=10)
            ax.legend(loc="upper right", fontsize=6)
        fig.suptitle(f"{env}: robot paths (blue; exploitation orange), cf. paper Figs. 9–11")
        paths.append(_save(fig, out_dir / f"fig_traj_{env}.png"))
    return paths


def figure_evo(runs: Sequence[RunView], out_dir: Path) -> list[Path]:
    """Per environment, ground truth vs. SLAM estimate, drawn by ``evo.tools.plot``."""
    import matplotlib.pyplot as plt
    from evo.tools import plot as evo_plot

    from eeslam.metrics.trajectory import to_evo

    pick = _first_seed(runs)
    methods = _methods(runs)
    paths = []
    for env in sorted({r.env for r in runs}):
        fig = plt.figure(figsize=(3.8 * len(methods), 3.8))
        for j, method in enumerate(methods):
            ax = fig.add_subplot(1, len(methods), j + 1)
            view = pick.get((env, method))
            if view is None or len(view.traj_true) < 2 or len(view.traj_est) < 2:
                ax.set_axis_off()
                continue
            evo_plot.traj(ax, evo_plot.PlotMode.xy, to_evo(view.traj_true, "ground truth"),
                          style="--", color="gray", label="ground truth")
            evo_plot.traj(ax, evo_plot.PlotMode.xy, to_evo(view.traj_est, "SLAM"),
                          color="tab:red", label="SLAM estimate")
            ax.set_title(method, fontsize=10)
            ax.set_aspect("equal")
            ax.legend(fontsize=6)
        fig.suptitle(f"{env}: trajectories, ground truth vs. SLAM estimate (evo)")
        paths.append(_save(fig, out_dir / f"fig_evo_{env}.png"))
    import matplotlib

    matplotlib.rcdefaults()  # evo's import sets a seaborn style globally; later figures keep ours
    return paths


def collision_rate_curve(log_csv: Path, window: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """``(episode, collision rate)`` of a training log: the share of collisions over the last
    ``window`` episodes (the paper's N_c / T_E on a moving window), from its per-episode
    ``collided`` column, so that both methods' curves are computed alike; a log without one
    falls back to its own ``collision_rate*`` column."""
    import pandas as pd

    from eeslam.errors import EeslamInputError

    df = pd.read_csv(log_csv)
    x = df["episode"].to_numpy(dtype=float) if "episode" in df else np.arange(1.0, len(df) + 1)
    for col in ("collided", "collision", "crashed"):
        if col in df:
            hits = df[col].astype(str).str.lower().isin(("true", "1", "1.0")).astype(float)
            return x, hits.rolling(window, min_periods=1).mean().to_numpy(dtype=float)
    rate_cols = [c for c in df.columns if str(c).startswith("collision_rate")]
    if rate_cols:
        return x, df[rate_cols[0]].to_numpy(dtype=float)
    raise EeslamInputError(log_csv, "columns", "no collided or collision_rate* column")


def figure_collision_rate(logs: dict[str, Path], out_dir: Path) -> Path | None:
    """Fig. 7: collision rate over training episodes (100-episode window and cumulative) above
    completeness per episode, one line per available log — drawn by the training harness's
    :func:`eeslam.training.curves.plot_fig7`, so the shipped curves and the report's agree."""
    from eeslam.training.curves import plot_fig7

    present = {k: p for k, p in logs.items() if p.is_file()}
    if not present:
        return None
    return plot_fig7(present, out_dir / "fig7_collision_rate.png")


def default_training_logs(checkpoints_dir: Path) -> dict[str, Path]:
    """The shipped training logs of the two learned methods."""
    return {"Ours": checkpoints_dir / "ddpg_bee" / "train_log.csv",
            "DDS": checkpoints_dir / "d3qn_dopt" / "train_log.csv"}


def make_figures(results_dir: Path, out_dir: Path, checkpoints_dir: Path) -> dict[str, Any]:
    """Write every figure; return (and write as ``figures.json``) a manifest
    ``{"figures": {name: [paths]}, "missing": {name: reason}}``."""
    made: dict[str, list[str]] = {}
    missing: dict[str, str] = {}
    runs = collect_runs(results_dir)
    if not runs:
        for name in ("fig8_maps", "fig9_11_trajectories", "evo_trajectories"):
            missing[name] = f"no finished runs under {results_dir}"
    else:
        for name, fn in (("fig8_maps", figure_maps), ("fig9_11_trajectories",
                          figure_trajectories), ("evo_trajectories", figure_evo)):
            try:
                result = fn(runs, out_dir)
                paths = result if isinstance(result, list) else [result]
                made[name] = [str(p) for p in paths]
            except Exception as exc:
                log.exception("figure %s failed", name)
                missing[name] = f"{type(exc).__name__}: {exc}"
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
    manifest = {"figures": made, "missing": missing}
    atomic_write_json(out_dir / "figures.json", manifest)
    return manifest


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m eeslam.figures RESULTS_DIR [--out DIR] [--checkpoints DIR]``."""
    parser = argparse.ArgumentParser(prog="python -m eeslam.figures")
    parser.add_argument("results_dir", type=Path)
    parser.add_argument("--out", type=Path, default=Path("paper_tables"))
    parser.add_argument("--checkpoints", type=Path, default=Path("results/checkpoints"))
    args = parser.parse_args(argv)
    manifest = make_figures(args.results_dir, args.out, args.checkpoints)
    for name, paths in manifest["figures"].items():
        print(f"{name}: {', '.join(paths)}")
    for name, reason in manifest["missing"].items():
        print(f"{name}: NOT MADE — {reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
