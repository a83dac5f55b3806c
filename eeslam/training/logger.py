"""The one training logger: ``train_log.csv`` (a row per episode; ``steps_to_target`` is the
episode step at which completeness first reached ``eval_done_threshold``, empty when it did
not), ``eval_log.csv`` (a row per
validation world and evaluation), TensorBoard (``charts/``, ``losses/``, ``eval/``) and a tqdm
bar whose postfix shows the windowed return, collision rate and completeness.

Episodes cut at a checkpoint boundary (``termination == "cut"``) are logged but left out of the
windows: they are partial episodes, not outcomes.
"""

from __future__ import annotations

import csv
import math
from collections import deque
from pathlib import Path
from typing import Any

from tqdm import tqdm

from eeslam.errors import EeslamInputError

LOG_FIELDS = ("episode", "global_step", "env", "return", "length", "termination", "collided",
              "completeness", "steps_to_target", "collision_rate_window",
              "collision_rate_cum", "completeness_window", "wall_s")
EVAL_FIELDS = ("global_step", "world", "completeness", "time_to_target_s", "collided",
               "stall_s", "steps", "termination", "score")


def _truncate(path: Path, fields: tuple[str, ...], keep: int) -> list[dict[str, str]]:
    """Keep the header and the first ``keep`` rows of ``path`` (rewritten); returns them."""
    rows: list[dict[str, str]] = []
    if path.is_file():
        try:
            with path.open(newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))[:keep]
        except (UnicodeDecodeError, csv.Error) as exc:
            raise EeslamInputError(path, "file", "not a readable CSV log ("
                                   f"{' '.join(str(exc).split())[:120]}); remove the run "
                                   "folder to start afresh") from None
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    return rows


class RunLogger:
    """Writers of one run folder; ``n_rows`` / ``n_eval_rows`` are what a checkpoint records."""

    def __init__(self, out_dir: Path, window: int, keep_rows: int, keep_eval_rows: int,
                 total: int, initial: int, progress: bool, purge_step: int | None) -> None:
        self.csv_path, self.eval_path = out_dir / "train_log.csv", out_dir / "eval_log.csv"
        rows = _truncate(self.csv_path, LOG_FIELDS, keep_rows)
        self.n_eval_rows = len(_truncate(self.eval_path, EVAL_FIELDS, keep_eval_rows))
        self.n_rows = len(rows)
        done = [r for r in rows if r["termination"] != "cut"]
        self.n_done = len(done)
        self.n_coll = sum(int(r["collided"]) for r in done)
        self.coll: deque[float] = deque((float(r["collided"]) for r in done), maxlen=window)
        self.comp: deque[float] = deque((float(r["completeness"]) for r in done), maxlen=window)
        self.ret: deque[float] = deque((float(r["return"]) for r in done), maxlen=window)
        from torch.utils.tensorboard import SummaryWriter

        self.tb = SummaryWriter(str(out_dir / "tb"), purge_step=purge_step)
        self.bar = tqdm(total=total, initial=initial, disable=not progress, unit="step",
                        dynamic_ncols=True, mininterval=2.0)

    def episode(self, global_step: int, env: int, ret: float, length: int, termination: str,
                collided: bool, completeness: float, wall_s: float,
                steps_to_target: int = -1) -> None:
        """Append one episode's row (and its TensorBoard points)."""
        if termination != "cut":
            self.n_done += 1
            self.n_coll += int(collided)
            self.coll.append(float(collided))
            self.comp.append(completeness)
            self.ret.append(ret)
        row = {
            "episode": self.n_rows, "global_step": global_step, "env": env,
            "return": round(ret, 6), "length": length, "termination": termination,
            "collided": int(collided), "completeness": round(completeness, 6),
            "steps_to_target": steps_to_target if steps_to_target >= 0 else "",
            "collision_rate_window": round(_mean(self.coll), 6),
            "collision_rate_cum": round(self.n_coll / max(self.n_done, 1), 6),
            "completeness_window": round(_mean(self.comp), 6), "wall_s": round(wall_s, 3),
        }
        with self.csv_path.open("a", newline="") as f:
            csv.DictWriter(f, fieldnames=LOG_FIELDS).writerow(row)
        self.n_rows += 1
        if termination == "cut":
            return
        for key in ("return", "length", "completeness", "collision_rate_window"):
            self.tb.add_scalar(f"charts/{key}", float(row[key]), global_step)  # type: ignore[arg-type]
        self.bar.set_postfix(ret=f"{_mean(self.ret):.1f}", coll=f"{_mean(self.coll):.2f}",
                             comp=f"{_mean(self.comp):.2f}", refresh=False)

    def scalars(self, values: dict[str, float], global_step: int) -> None:
        for key, val in values.items():
            self.tb.add_scalar(key, val, global_step)

    def evaluation(self, rows: list[dict[str, Any]], global_step: int) -> None:
        """Append the rows of one validation pass (the last is the ``ALL`` aggregate)."""
        with self.eval_path.open("a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
            for r in rows:
                w.writerow({"global_step": global_step, **r})
        self.n_eval_rows += len(rows)
        agg = rows[-1]
        for key in ("completeness", "collided", "stall_s", "score"):
            self.tb.add_scalar(f"eval/{key}", float(agg[key]), global_step)

    def close(self) -> None:
        self.bar.close()
        self.tb.close()


def _mean(values: deque[float]) -> float:
    return sum(values) / len(values) if values else math.nan
