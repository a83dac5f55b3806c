"""Training curves of either agent from the one logger's CSVs: Fig. 7's collision rate per
episode (window and the paper's cumulative ``N_c / T_E``), completeness per episode (each
episode and its window mean) and, when validation ran, the validation score and completeness."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from eeslam.atomic import atomic_write_bytes  # noqa: E402


def plot_training_curves(train_csv: Path, eval_csv: Path, out_png: Path, label: str,
                         window: int = 100) -> Path:
    """Draw the curves to ``out_png`` (atomically); returns the path."""
    import io

    df = pd.read_csv(train_csv)
    df = df[df["termination"] != "cut"].reset_index(drop=True)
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
