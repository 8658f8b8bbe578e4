"""The Markdown, LaTeX and CSV renderings of the tables that `acokit.experiments.metrics`
computes: numbers formatted per column, the best of each column in bold.
"""

from __future__ import annotations

import math
import re
from typing import Any

import pandas as pd

from acokit.errors import ConfigError
from acokit.experiments.metrics import (
    ALPHA,
    BETTER,
    DIFF,
    METRICS,
    P_COLUMNS,
    PAIRED_DATA,
    PAIRED_P,
    PAIRED_SHOWN,
    PAPER_COLUMNS,
    PAPER_P,
    REP_BETTER,
    REP_COLUMNS,
    budget_caption,
    is_reference,
)

FORMATS = ("markdown", "latex", "csv")


_SCIENTIFIC = re.compile(r"-?\d+\.\d+e[-+]\d+")


def _fmt(value: float, col: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if col in P_COLUMNS:
        return f"{value:.1e}" if 0 < value < 1e-3 else f"{value:.3f}"
    if abs(value) < 1e-9:  # float noise (e.g. the std of equal lengths)
        value = 0.0
    if col == "SuccessRate(%)":
        return f"{value:.0f}" if float(value).is_integer() else f"{value:.1f}"
    if col == "runs":
        return str(int(value))
    if col in ("PathImprove(%)", "Gap(%)"):
        return f"{value:.2f}".replace("-0.00", "0.00")
    a = abs(value)
    if a != 0 and a < 1e-3:
        return f"{value:.3e}"
    return f"{value:.3f}"


def _diff_text(table: pd.DataFrame, i: int) -> str:
    d, lo, hi = (table.at[i, c] for c in ("median diff", "CI low", "CI high"))
    if math.isnan(d):
        return "-"
    return f"{d:+.3f} [{lo:+.3f}, {hi:+.3f}]".replace("-0.000", "+0.000")


def _bold_cells(table: pd.DataFrame, cols, better) -> set[tuple[int, str]]:
    bold = set()
    for ds in dict.fromkeys(table["dataset"]):
        idx = [
            i
            for i in table.index[table["dataset"] == ds]
            if not is_reference(table.at[i, "config"])
        ]
        for col in cols:
            if col not in better and col not in P_COLUMNS:
                continue
            if col in P_COLUMNS:
                for i in table.index[table["dataset"] == ds]:
                    p = table.at[i, col]
                    if not math.isnan(p) and p > ALPHA:
                        bold.add((i, col))
                continue
            vals = [(table.at[i, col], i) for i in idx if not math.isnan(table.at[i, col])]
            if not vals:
                continue
            target = max(v for v, _ in vals) if better[col] > 0 else min(v for v, _ in vals)
            for v, i in vals:
                if _fmt(v, col) == _fmt(target, col):
                    bold.add((i, col))
    return bold


def render(table: pd.DataFrame, fmt: str = "markdown", columns=None) -> str:
    """Render a [`summarize`][acokit.experiments.metrics.summarize] (or
    [`summarize_repetitions`][acokit.experiments.metrics.summarize_repetitions]) table.

    Markdown and LaTeX: one block per dataset, the best ACO value of each column in bold, p-values
    above 0.05 in bold (no significant difference, as in the paper). CSV: the raw numbers.

    Args:
        table: the table.
        fmt: ``"markdown"``, ``"latex"`` or ``"csv"``.
        columns: the columns to show (default: all).

    Returns:
        The text.

    Raises:
        ConfigError: an unknown ``fmt``.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"table format must be one of {', '.join(FORMATS)}: {fmt!r}")
    if columns is None:
        paper = PAPER_P in table.columns
        columns = [c for c in (PAPER_COLUMNS if paper else METRICS) if c in table.columns]
        if PAIRED_P in table.columns:
            columns += list(PAIRED_SHOWN)
        if "Mean" in table.columns:
            columns = list(REP_COLUMNS)
    better = {**BETTER, **REP_BETTER}
    if fmt == "csv":
        raw: list[str] = []
        for col in columns:  # the paired columns as their numbers, the note beside them
            if col == PAIRED_P:
                raw += PAIRED_DATA
            elif col not in ("A12", DIFF):
                raw.append(col)
        return table[["dataset", "config", "variant", "budget", "runs", *raw]].to_csv(
            index=False, float_format="%.6g"
        )
    bold = _bold_cells(table, columns, better)
    blocks = []
    for ds in dict.fromkeys(table["dataset"]):
        idx = list(table.index[table["dataset"] == ds])
        cells = [[table.at[i, "config"]] + [_cell(table, i, c, bold, fmt) for c in columns]
                 for i in idx]  # fmt: skip
        if fmt == "markdown":  # a '|' in a name would start a new cell
            head = "| " + " | ".join(_md([ds, *columns])) + " |"
            sep = "|" + "|".join(["---"] + ["---:"] * len(columns)) + "|"
            body = ["| " + " | ".join(_md(row)) + " |" for row in cells]
            blocks.append("\n".join([head, sep, *body]))
        else:
            blocks.append(_latex(ds, columns, cells, table, idx))
    caption = budget_caption(table["budget"]) if "budget" in table.columns else ""
    if caption:  # every table says what its budgets are, below it
        blocks.append(caption if fmt == "markdown" else f"% {caption}")
    return ("\n\n" if fmt == "markdown" else "\n").join(blocks) + "\n"


def _md(cells: list[Any]) -> list[str]:
    return [str(c).replace("|", "\\|") for c in cells]


def _cell(table: pd.DataFrame, i: int, col: str, bold: set, fmt: str) -> str:
    if col == DIFF:
        text = _diff_text(table, i)
    elif col == PAIRED_P and table.at[i, "note"]:
        text = str(table.at[i, "note"])
    else:
        text = _fmt(table.at[i, col], col)
    if fmt == "latex":
        text = _latex_number(text)
    if (i, col) in bold:
        if fmt == "markdown":
            return f"**{text}**"
        if text.startswith("$"):
            return rf"$\mathbf{{{text.strip('$')}}}$"
        return rf"\textbf{{{text}}}"
    return text


def _latex_number(text: str) -> str:
    if _SCIENTIFIC.fullmatch(text):
        mant, _, exp = text.partition("e")
        return f"${mant}e^{{{int(exp)}}}$"
    return text


def _latex(ds: str, columns, cells, table, idx) -> str:
    esc = {"%": r"\%", "_": r"\_", "#": r"\#", "&": r"\&"}

    def e(s: str) -> str:
        return "".join(esc.get(ch, ch) for ch in s)

    lines = [
        r"\begin{tabular}{l" + "c" * len(columns) + "}",
        r"\toprule",
        rf"\multicolumn{{{len(columns) + 1}}}{{c}}{{{e(ds)}}} \\ \midrule",
        " & ".join([""] + [rf"\textit{{{e(c)}}}" for c in columns]) + r" \\ \midrule",
    ]
    for k, row in enumerate(cells):
        lines.append(" & ".join([e(row[0]), *row[1:]]) + r" \\")
        if is_reference(table.at[idx[k], "config"]):
            lines.append(r"\midrule")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines)


def render_friedman(summary: pd.DataFrame, fmt: str = "markdown") -> str:
    """The Friedman summary as a small table (the p-value cell says why when not tested)."""
    shown = ["dataset", "configurations", "instances", "chi2", "F (Iman-Davenport)", "df",
             "p (Iman-Davenport)"]  # fmt: skip

    def cell(row, col):
        if col == "p (Iman-Davenport)" and row["note"]:
            return row["note"]
        v = row[col]
        if col in ("chi2", "F (Iman-Davenport)"):
            return "-" if math.isnan(v) else f"{v:.2f}"
        return _fmt(v, PAIRED_P) if col.startswith("p ") else str(v)

    return _small_table(summary, shown, cell, fmt, "Friedman test over all configurations")


def _small_table(df: pd.DataFrame, shown, cell, fmt: str, title: str) -> str:
    if fmt not in FORMATS:
        raise ConfigError(f"table format must be one of {', '.join(FORMATS)}: {fmt!r}")
    if fmt == "csv":
        return df.to_csv(index=False, float_format="%.6g")
    rows = [[cell(row, c) for c in shown] for _, row in df.iterrows()]
    if fmt == "markdown":
        lines = [f"{title}:", "", "| " + " | ".join(_md(shown)) + " |",
                 "|" + "|".join(["---"] * len(shown)) + "|"]  # fmt: skip
        lines += ["| " + " | ".join(_md(r)) + " |" for r in rows]
        return "\n".join(lines) + "\n"
    esc = {"%": r"\%", "_": r"\_", "#": r"\#", "&": r"\&"}

    def e(s: str) -> str:
        return "".join(esc.get(ch, ch) for ch in s)

    lines = [f"% {title}", r"\begin{tabular}{" + "l" * len(shown) + "}", r"\toprule",
             " & ".join(rf"\textit{{{e(c)}}}" for c in shown) + r" \\ \midrule"]  # fmt: skip
    lines += [" & ".join(_latex_number(e(x)) for x in r) + r" \\" for r in rows]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"
