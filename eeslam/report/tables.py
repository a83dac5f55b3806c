"""Tables 3 and 4 from measured runs, in the paper's layout, beside the published values.

Rows are what the results folder holds (:mod:`eeslam.report.results`): the paper's methods
first, then any other method, in every environment found. Each cell is the mean ± half-width of
the 95 % t interval over seeds, the published value (for the paper's environments and methods)
and the difference (measured − published). A row whose runs all failed reads ``missing``; the
status column names collisions, step-limit endings and failed or unfinished runs.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eeslam.atomic import atomic_write_text
from eeslam.report.published import (
    PUBLISHED_DIR,
    Printed,
    load_table3,
    load_table4,
    table3_by_key,
    table4_by_key,
)
from eeslam.report.results import (
    PHASED_METHODS,
    ResultsSet,
    row_runs,
    row_values,
    run_summary,
    split_row,
)
from eeslam.report.stats import mean_ci95

TABLE3_COLS = (("mse", "MSE", 3), ("psnr_db", "PSNR (dB)", 1), ("ssim", "SSIM", 3))
TABLE4_COLS = (("path_length_m", "Path Length (m)", 1), ("time_s", "Time (s)", 0),
               ("completeness_pct", "Grid Completeness (%)", 1))


@dataclass(frozen=True)
class Cell:
    n: int
    mean: float
    ci95: float
    published: float | None
    decimals: int
    published_text: str | None = None

    @property
    def diff(self) -> float | None:
        if self.published is None or self.n == 0:
            return None
        if math.isinf(self.published) and math.isinf(self.mean):
            return 0.0
        return self.mean - self.published

    def text(self) -> str:
        if self.n == 0:
            return "missing"
        if math.isinf(self.mean):
            return "Inf"
        ci = "" if math.isnan(self.ci95) else f" ± {self.ci95:.{self.decimals}f}"
        return f"{self.mean:.{self.decimals}f}{ci}"

    def pub_text(self) -> str:
        if self.published is None:
            return "-"
        if self.published_text is not None:
            return self.published_text
        return "Inf" if math.isinf(self.published) else f"{self.published:g}"

    def diff_text(self) -> str:
        d = self.diff
        return "—" if d is None or math.isnan(d) else f"{d:+.{self.decimals}f}"


@dataclass(frozen=True)
class TableRow:
    scenario: str
    row: str
    n_seeds: int
    cells: dict[str, Cell]
    status: str


def _cell(values: np.ndarray | None, published: Printed | None, decimals: int) -> Cell:
    pub = None if published is None else published.value
    txt = None if published is None else published.text
    if values is None or values.size == 0:
        return Cell(0, float("nan"), float("nan"), pub, decimals, txt)
    m, h = mean_ci95(values)
    return Cell(int(values.size), m, h, pub, decimals, txt)


def _status(rs: ResultsSet, scenario: str, row: str, n: int) -> str:
    """``ok``, or what went wrong: ``2/3 collided``, ``1/3 step limit``, ``1 failed: …``."""
    method, phase = split_row(row)
    summary = run_summary(row_runs(rs, scenario, method))
    marks = []
    if summary["collided"]:
        marks.append(f"{summary['collided']}/{summary['n']} collided")
    if summary["step_limit"]:
        marks.append(f"{summary['step_limit']}/{summary['n']} step limit")
    marks += [f"not counted {folder}: {why}" for s, m, folder, why in rs.skipped
              if s == scenario and m == method]
    if n == 0 and summary["n"]:
        marks.insert(0, f"no {phase} phase in {summary['n']} run(s)" if phase else
                     f"{summary['n']} run(s), none scored (no MC run of the same env and seed?)")
    if n == 0:
        return "missing" + (f" ({'; '.join(marks)})" if marks else "")
    return "ok" if not marks else "; ".join(marks)


def table3_rows(rs: ResultsSet) -> list[str]:
    """Table 3's rows: one per method label."""
    return list(rs.methods) + sorted({m for _, m, _, _ in rs.skipped} - set(rs.methods))


def table4_rows(rs: ResultsSet) -> list[str]:
    """Table 4's rows: a phased method (the paper's Ours) gives an Explor and an Exploit row."""
    out = []
    for label in table3_rows(rs):
        if rs.base_methods.get(label, label) in PHASED_METHODS:
            out += [f"{label}/Explor", f"{label}/Exploit"]
        else:
            out.append(label)
    return out


def build_table3(rs: ResultsSet, published_dir: Path = PUBLISHED_DIR) -> list[TableRow]:
    pub = table3_by_key(load_table3(published_dir))
    out = []
    for s in rs.scenarios:
        for row in table3_rows(rs):
            p = pub.get((s, row))
            cells = {q: _cell(row_values(rs, s, row, q), None if p is None else getattr(p, q), d)
                     for q, _, d in TABLE3_COLS}
            n = max(c.n for c in cells.values())
            if not _has_anything(rs, s, row):
                continue
            out.append(TableRow(s, row, n, cells, _status(rs, s, row, n)))
    return out


def _has_anything(rs: ResultsSet, scenario: str, row: str) -> bool:
    method = split_row(row)[0]
    return bool(row_runs(rs, scenario, method)) or any(
        s == scenario and m == method for s, m, _, _ in rs.skipped)


def build_table4(rs: ResultsSet, cost_formulas: tuple[str, ...] = ("printed", "unhalved"),
                 exploit: str = "cumulative",
                 published_dir: Path = PUBLISHED_DIR) -> list[TableRow]:
    """One row per method (Explor and Exploit rows for Ours); one cost column per formula."""
    pub = table4_by_key(load_table4(published_dir))
    out = []
    for s in rs.scenarios:
        for row in table4_rows(rs):
            if not _has_anything(rs, s, row):
                continue
            p = pub.get((s, row))
            cells = {q: _cell(row_values(rs, s, row, q, exploit=exploit),
                              None if p is None else getattr(p, q), d)
                     for q, _, d in TABLE4_COLS}
            for f in cost_formulas:
                cells[f"cost[{f}]"] = _cell(
                    row_values(rs, s, row, "cost", cost_formula=f, exploit=exploit),
                    None if p is None else p.cost_j_per_m2, 1)
            n = max(c.n for c in cells.values())
            out.append(TableRow(s, row, n, cells, _status(rs, s, row, n)))
    return out


def _label(row: str) -> str:
    return row.replace("/", " ")


def to_csv(rows: list[TableRow]) -> str:
    buf = io.StringIO()
    keys = list(rows[0].cells) if rows else []
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["scenario", "method", "n_seeds", "status"]
               + [f"{k}_{x}" for k in keys for x in ("mean", "ci95", "published", "diff")])
    for r in rows:
        vals: list[object] = [r.scenario, _label(r.row), r.n_seeds, r.status]
        for k in keys:
            c = r.cells[k]
            vals += ["" if c.n == 0 else c.mean, "" if math.isnan(c.ci95) else c.ci95,
                     "-" if c.published is None else c.published,
                     "" if c.diff is None else c.diff]
        w.writerow(vals)
    return buf.getvalue()


def to_markdown(rows: list[TableRow], title: str, headers: dict[str, str], notes: str) -> str:
    keys = list(rows[0].cells) if rows else []
    head = ["Scenarios", "Methods"]
    for k in keys:
        head += [headers.get(k, k), "paper", "Δ"]
    head += ["seeds", "status"]
    lines = [f"# {title}", "", notes, "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for r in rows:
        cells: list[str] = [r.scenario, _label(r.row)]
        for k in keys:
            c = r.cells[k]
            cells += [c.text(), c.pub_text(), c.diff_text()]
        cells += [str(r.n_seeds), r.status]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _tex_escape(s: str) -> str:
    return s.replace("%", r"\%").replace("_", r"\_").replace("&", r"\&")


def to_latex(rows: list[TableRow], caption: str, headers: dict[str, str]) -> str:
    keys = list(rows[0].cells) if rows else []
    cols = "ll" + "c" * len(keys)
    lines = [r"\begin{table}[t]", r"\centering", rf"\caption{{{_tex_escape(caption)}}}",
             rf"\begin{{tabular}}{{{cols}}}", r"\hline",
             " & ".join(["Scenarios", "Methods"] + [_tex_escape(headers.get(k, k)) for k in keys])
             + r" \\", r"\hline"]
    for r in rows:
        cells = [r.scenario, _label(r.row)]
        for k in keys:
            c = r.cells[k]
            t = c.text().replace("±", r"$\pm$")
            cells.append(f"{t} ({c.pub_text()})")
        lines.append(" & ".join(_tex_escape(x) if "$" not in x else x for x in cells) + r" \\")
    lines += [r"\hline", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :mod:`eeslam.atomic`)."""
    atomic_write_text(path, text)


def write_table(out_dir: Path, stem: str, rows: list[TableRow], title: str,
                headers: dict[str, str], notes: str) -> list[Path]:
    paths = [out_dir / f"{stem}.{ext}" for ext in ("md", "csv", "tex")]
    writers: tuple[Callable[[], str], ...] = (
        lambda: to_markdown(rows, title, headers, notes),
        lambda: to_csv(rows),
        lambda: to_latex(rows, title, headers),
    )
    for p, w in zip(paths, writers):
        write_atomic(p, w())
    return paths
