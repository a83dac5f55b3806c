"""Training curves of either agent from the one logger's CSVs: Fig. 7's collision rate per
episode (window and the paper's cumulative ``N_c / T_E``), completeness per episode (each
episode and its window mean) and, when validation ran, the validation score and completeness."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from eeslam.atomic import atomic_write_bytes  # noqa: E402


def episodes(train_csv: Path, window: int = 100) -> pd.DataFrame:
    """The finished episodes of a ``train_log.csv`` (cut ones dropped), with the window columns
    recomputed (logs of the earlier DDPG trainer lack ``completeness_window``)."""
    df = pd.read_csv(train_csv)
    if "termination" in df:
        df = df[df["termination"] != "cut"].reset_index(drop=True)
    for col in ("collided", "completeness"):
        if col not in df:
            df[col] = float("nan")
    df["collided"] = df["collided"].astype(str).str.lower().isin(("true", "1", "1.0"))
    roll = df[["collided", "completeness"]].astype(float).rolling(window, min_periods=1).mean()
    df["collision_rate_window"] = roll["collided"]
    df["completeness_window"] = roll["completeness"]
    df["collision_rate_cum"] = df["collided"].astype(float).expanding().mean()
    return df


def plot_fig7(logs: dict[str, Path], out_png: Path, window: int = 100,
              save: Callable[[Any, Path], Path] | None = None) -> Path:
    """Fig. 7 for several agents on one axis (collision rate per episode, window and
    cumulative) above their completeness per episode (window mean); returns the path.
    ``save(fig, out_png)`` writes it instead of a plain PNG (the report's PNG + PDF)."""
    import io

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.4, 5.6), dpi=110, sharex=True)
    for label, path in logs.items():
        df = episodes(path, window)
        ep = range(1, len(df) + 1)
        line = ax.plot(ep, df["collision_rate_window"], label=f"{label} (window {window})")[0]
        ax.plot(ep, df["collision_rate_cum"], "--", color=line.get_color(), lw=0.8,
                label=f"{label} cumulative N_c / T_E")
        bx.plot(ep, df["completeness_window"], color=line.get_color(), label=label)
    ax.axhline(0.2, color="grey", lw=0.8)
    ax.set(ylabel="collision rate", ylim=(0, 1.02), title="Fig. 7 (training episodes)")
    bx.set(xlabel="episode", ylabel=f"completeness (window {window})", ylim=(0, 1.02))
    ax.legend(fontsize=7)
    bx.legend(fontsize=7)
    fig.tight_layout()
    if save is not None:
        return save(fig, out_png)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(out_png, buf.getvalue())
    return out_png


def main(argv: list[str] | None = None) -> None:
    """``python -m eeslam.training.curves LABEL=train_log.csv ... --out fig7.png``."""
    import argparse

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("logs", nargs="+", help="LABEL=path/to/train_log.csv")
    ap.add_argument("--out", required=True)
    ap.add_argument("--window", type=int, default=100)
    a = ap.parse_args(argv)
    logs = {}
    for item in a.logs:
        label, _, path = item.partition("=")
        if not path or not Path(path).is_file():
            ap.exit(2, f"curves: error: {item}: expected LABEL=<existing train_log.csv>\n")
        logs[label] = Path(path)
    plot_fig7(logs, Path(a.out), a.window)


def plot_training_curves(train_csv: Path, eval_csv: Path, out_png: Path, label: str,
                         window: int = 100) -> Path:
    """Draw the curves to ``out_png`` (atomically); returns the path."""
    import io

    df = episodes(train_csv, window)
    ev = pd.read_csv(eval_csv) if eval_csv.is_file() else pd.DataFrame()
    n = 3 if len(ev) else 2
    fig, axes = plt.subplots(n, 1, figsize=(6.4, 2.6 * n), dpi=110)
    ep = range(1, len(df) + 1)
    ax = axes[0]
    ax.plot(ep, df["collision_rate_window"], label=f"{label}: window of {window}")
    ax.plot(ep, df["collision_rate_cum"], "--", label="cumulative N_c / T_E")
    ax.axhline(0.2, color="grey", lw=0.8)
    ax.set(xlabel="episode", ylabel="collision rate", ylim=(0, 1.02))
    ax.legend(fontsize=7)
    ax = axes[1]
    ax.plot(ep, df["completeness"], ".", ms=1.5, alpha=0.4, label="episode")
    ax.plot(ep, df["completeness_window"], label=f"window of {window}")
    ax.set(xlabel="episode", ylabel="completeness", ylim=(0, 1.02))
    ax.legend(fontsize=7)
    if len(ev):
        agg = ev[ev["world"] == "ALL"]
        ax = axes[2]
        ax.plot(agg["global_step"], agg["score"], "o-", label="validation score")
        ax.plot(agg["global_step"], agg["completeness"], "s--", label="validation completeness")
        ax.set(xlabel="env step", ylabel="validation", ylim=(-0.6, 1.02))
        ax.legend(fontsize=7)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(out_png, buf.getvalue())
    return out_png


if __name__ == "__main__":
    main()
