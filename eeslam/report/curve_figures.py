"""Completeness against time and against path length: one panel per environment, one line per
method (mean over seeds) with its 95 % band (:mod:`eeslam.report.curves`), in the figures' style.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from eeslam.report.curves import AXES, band, read_trace
from eeslam.report.style import method_colour, save_figure, use_style


def figure_completeness(runs: Sequence[Any], out_dir: Path, methods: Sequence[str],
                        axis: str = "t_s") -> Path:
    """``fig_completeness_<axis>.png`` (+ PDF) of ``runs`` (:class:`eeslam.figures.RunView`)."""
    import matplotlib.pyplot as plt

    use_style()
    envs = sorted({r.env for r in runs})
    fig, axes = plt.subplots(1, len(envs), squeeze=False, layout="constrained",
                             figsize=(3.4 * len(envs), 3.0), sharey=True)
    for ax, env in zip(axes[0], envs):
        for method in methods:
            sel = [r for r in runs if r.env == env and r.method == method
                   and (r.run_dir / "steps.csv").is_file()]
            if not sel:
                continue
            b = band([read_trace(r.run_dir / "steps.csv") for r in sel], axis)
            colour = method_colour(method)
            line, = ax.plot(b.x, 100 * b.mean, color=colour, label=f"{method} (n={b.n_runs})")
            if b.n_runs > 1:
                ax.fill_between(b.x, 100 * b.lo, 100 * b.hi, color=line.get_color(), alpha=0.2,
                                lw=0)
        ax.set_title(env)
        ax.set_xlabel(AXES[axis])
        ax.set_ylim(0, 100)
        ax.legend(loc="lower right")
    axes[0][0].set_ylabel("completeness (%)")
    what = "time" if axis == "t_s" else "path length"
    fig.suptitle(f"Map completeness against {what}: mean over seeds, 95 % t-band")
    return save_figure(fig, out_dir / f"fig_completeness_{axis}.png")[0]
