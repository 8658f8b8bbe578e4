"""Table I metrics and statistics, and the Markdown / LaTeX / CSV renderings.

Per (dataset, variant, budget), over the runs of that configuration (all instances, all
repetitions), as the PFACO paper defines them (section IV-B):

- ``AveragePath``: mean path length. **Failed runs are excluded** (they have no path); how
  many failed is in ``SuccessRate``. ``Turning``, ``SD-P``, ``Gap`` and ``ConvIter`` are over
  the same successful runs.
- ``Time(s)``: mean wall time of a run (failed ones included: their time was spent).
- ``SD-P``, ``SD-T``: sample standard deviation (ddof=1) of path length and time.
- ``SuccessRate(%)``: 100 x successful runs / runs. A run that reaches the per-run time limit
  without a path is a failure (the paper's 120 s cut-off).
- ``PathImprove(%)``: for each larger budget a'' of a variant, against its smallest budget a',
  ``100 * (AP(a') - AP(a'')) / AP(a')``. This is what the paper's table reports (e.g. AS on
  10x10: (6.157 - 5.766) / 6.157 = 6.35 %, EliteACO 3.17 %, MMACO 3.73 %); eq. (8) as printed
  divides by AP(a'') instead, which would give 6.78 %, 3.28 %, 3.87 %. ``-`` (NaN) on the
  smallest budget.
- ``p-value``: two-sided Mann-Whitney U test (scipy.stats.mannwhitneyu) of the configuration's
  path lengths against those of the ACO configuration with the best AveragePath of the
  dataset (``-`` on that one); p > 0.05 (no significant difference) is set in bold as in the
  paper. The A* row is tested against the same best configuration.

Added (not in the paper): ``Gap(%)`` mean relative gap to the exact optimum; ``SD-rep``
mean over instances of the standard deviation of length across repetitions (NaN with one
repetition); ``ConvIter`` mean iteration (1-based) at which the best path was found.

The A* row (one per dataset) comes from the reference planner: mean optimum, turns of its path,
time, over the dataset's instances.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from acokit.errors import ConfigError

COLUMNS = ("AveragePath", "Time(s)", "Turning", "SD-P", "SD-T", "SuccessRate(%)",
           "PathImprove(%)", "p-value", "Gap(%)", "SD-rep", "ConvIter")  # fmt: skip
#: For the bold "best ACO value": +1 bigger is better, -1 smaller is better.
BETTER = {"AveragePath": -1, "Time(s)": -1, "Turning": -1, "SD-P": -1, "SD-T": -1,
          "SuccessRate(%)": 1, "PathImprove(%)": -1, "Gap(%)": -1, "SD-rep": -1, "ConvIter": -1}
REP_COLUMNS = ("Mean", "Best", "Std.", "Turning", "Time(s)", "SuccessRate(%)", "Gap(%)")
REP_BETTER = {"Mean": -1, "Best": -1, "Std.": -1, "Turning": -1, "Time(s)": -1,
              "SuccessRate(%)": 1, "Gap(%)": -1}  # fmt: skip
DISPLAY = {"as": "AS", "eas": "EAS", "asrank": "ASrank", "mmas": "MMAS", "acs": "ACS",
           "ncaaco": "NCAACO(approx)", "ihmaco": "IHMACO(RPS)", "bwas": "BWAS", "pfaco": "PFACO"}
FORMATS = ("markdown", "latex", "csv")
ALPHA = 0.05


def _budget_size(label: str) -> tuple[int, int]:
    ants, _, iters = label.partition("-")
    return int(ants) * int(iters), int(ants)


def _sd(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else math.nan


def _mean(x: np.ndarray) -> float:
    return float(np.mean(x)) if len(x) else math.nan


def summarize(runs: pd.DataFrame, reference: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per (dataset, configuration) with :data:`COLUMNS`; A* rows first per dataset.

    Columns ``dataset``, ``config`` (``"PFACO-30-20"``), ``variant``, ``budget``, ``runs``
    come before the metrics.
    """
    if reference is None and runs.attrs.get("reference"):
        reference = pd.DataFrame(runs.attrs["reference"])
    out: list[dict[str, Any]] = []
    order_ds = list(dict.fromkeys(runs["dataset"]))
    variants = list(dict.fromkeys(runs["variant"]))
    budgets = sorted(dict.fromkeys(runs["budget"]), key=_budget_size)
    for ds in order_ds:
        d = runs[runs["dataset"] == ds]
        rows: list[dict[str, Any]] = []
        for budget in budgets:
            for v in variants:
                g = d[(d["variant"] == v) & (d["budget"] == budget)]
                if not len(g):
                    continue
                ok = g[g["success"]]
                lengths = ok["length"].to_numpy(float)
                by_inst = ok.groupby("instance")["length"]
                spread = by_inst.std(ddof=1).dropna()
                config = f"{DISPLAY.get(v, v)}-{budget}"
                rows.append({
                    "dataset": ds, "config": config, "variant": v, "budget": budget,
                    "runs": len(g), "AveragePath": _mean(lengths),
                    "Time(s)": _mean(g["time_s"].to_numpy(float)),
                    "Turning": _mean(ok["turns"].to_numpy(float)), "SD-P": _sd(lengths),
                    "SD-T": _sd(g["time_s"].to_numpy(float)),
                    "SuccessRate(%)": 100.0 * len(ok) / len(g),
                    "PathImprove(%)": math.nan, "p-value": math.nan,
                    "Gap(%)": 100 * _mean(ok["gap"].dropna().to_numpy(float)),
                    "SD-rep": float(spread.mean()) if len(spread) else math.nan,
                    "ConvIter": _mean(ok["convergence_iteration"].to_numpy(float) + 1),
                    "_lengths": lengths,
                })  # fmt: skip
        # PathImprove against the variant's smallest budget
        for row in rows:
            base = [r for r in rows if r["variant"] == row["variant"]]
            smallest = min(base, key=lambda r: _budget_size(r["budget"]))
            if smallest is not row and smallest["AveragePath"] > 0:
                row["PathImprove(%)"] = (
                    100 * (smallest["AveragePath"] - row["AveragePath"]) / smallest["AveragePath"]
                )
        ranked = [r for r in rows if not math.isnan(r["AveragePath"])]
        best = min(ranked, key=lambda r: r["AveragePath"]) if ranked else None
        astar_row = _astar_row(ds, reference, d)
        all_rows = ([astar_row] if astar_row else []) + rows
        if best is not None:
            for row in all_rows:
                if row is best:
                    continue
                x, y = row["_lengths"], best["_lengths"]
                if len(x) and len(y):
                    row["p-value"] = float(mannwhitneyu(x, y, alternative="two-sided").pvalue)
        for row in all_rows:
            row.pop("_lengths", None)
        out.extend(all_rows)
    cols = ["dataset", "config", "variant", "budget", "runs", *COLUMNS]
    return pd.DataFrame(out, columns=cols)


def _astar_row(ds: str, reference: pd.DataFrame | None, d: pd.DataFrame) -> dict[str, Any] | None:
    if reference is not None and len(reference):
        ref = reference[reference["dataset"] == ds]
        ref = ref[ref["optimum"].notna()]
        lengths = ref["optimum"].to_numpy(float)
        times = ref["time_s"].to_numpy(float)
        turns = ref["turns"].to_numpy(float)
    else:  # no reference table: the optimum column of the runs
        inst = d.drop_duplicates("instance")
        lengths = inst["optimum"].dropna().to_numpy(float)
        lengths = lengths[np.isfinite(lengths)]
        times = turns = np.array([])
    if not len(lengths):
        return None
    return {
        "dataset": ds, "config": "A*", "variant": "A*", "budget": "", "runs": len(lengths),
        "AveragePath": _mean(lengths), "Time(s)": _mean(times), "Turning": _mean(turns),
        "SD-P": _sd(lengths), "SD-T": _sd(times), "SuccessRate(%)": 100.0,
        "PathImprove(%)": math.nan, "p-value": math.nan, "Gap(%)": 0.0, "SD-rep": math.nan,
        "ConvIter": math.nan, "_lengths": lengths,
    }  # fmt: skip


def summarize_repetitions(runs: pd.DataFrame, reference: pd.DataFrame | None = None) -> pd.DataFrame:
    """Table II layout: per (dataset, configuration), path length Mean / Best / Std. over the
    repetitions (and instances), mean Turning and Time(s), SuccessRate(%) and Gap(%)."""
    if reference is None and runs.attrs.get("reference"):
        reference = pd.DataFrame(runs.attrs["reference"])
    out = []
    budgets = sorted(dict.fromkeys(runs["budget"]), key=_budget_size)
    for ds in dict.fromkeys(runs["dataset"]):
        d = runs[runs["dataset"] == ds]
        if reference is not None and len(reference):
            ref = reference[(reference["dataset"] == ds) & reference["optimum"].notna()]
            if len(ref):
                o = ref["optimum"].to_numpy(float)
                out.append({"dataset": ds, "config": "A*", "variant": "A*", "budget": "",
                            "runs": len(o), "Mean": _mean(o), "Best": float(o.min()),
                            "Std.": float(np.std(o, ddof=1)) if len(o) > 1 else 0.0,
                            "Turning": _mean(ref["turns"].to_numpy(float)),
                            "Time(s)": _mean(ref["time_s"].to_numpy(float)),
                            "SuccessRate(%)": 100.0, "Gap(%)": 0.0})  # fmt: skip
        multi = len(budgets) > 1
        for budget in budgets:
            for v in dict.fromkeys(runs["variant"]):
                g = d[(d["variant"] == v) & (d["budget"] == budget)]
                if not len(g):
                    continue
                ok = g[g["success"]]
                lengths = ok["length"].to_numpy(float)
                name = DISPLAY.get(v, v)
                out.append({
                    "dataset": ds, "config": f"{name}-{budget}" if multi else name, "variant": v,
                    "budget": budget, "runs": len(g), "Mean": _mean(lengths),
                    "Best": float(lengths.min()) if len(lengths) else math.nan,
                    "Std.": _sd(lengths), "Turning": _mean(ok["turns"].to_numpy(float)),
                    "Time(s)": _mean(g["time_s"].to_numpy(float)),
                    "SuccessRate(%)": 100.0 * len(ok) / len(g),
                    "Gap(%)": 100 * _mean(ok["gap"].dropna().to_numpy(float)),
                })  # fmt: skip
    cols = ["dataset", "config", "variant", "budget", "runs", *REP_COLUMNS]
    return pd.DataFrame(out, columns=cols)


# --------------------------------------------------------------------------- rendering


def _fmt(value: float, col: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if abs(value) < 1e-9:  # float noise (e.g. the std of equal lengths)
        value = 0.0
    if col == "SuccessRate(%)":
        return f"{value:.0f}" if float(value).is_integer() else f"{value:.1f}"
    if col == "runs":
        return str(int(value))
    if col in ("PathImprove(%)", "Gap(%)"):
        return f"{value:.2f}".replace("-0.00", "0.00")
    a = abs(value)
    if a != 0 and (a < 1e-3 or (col == "p-value" and a < 1e-2)):
        return f"{value:.3e}"
    return f"{value:.3f}"


def _bold_cells(table: pd.DataFrame, cols, better) -> set[tuple[int, str]]:
    bold = set()
    for ds in dict.fromkeys(table["dataset"]):
        idx = [i for i in table.index[table["dataset"] == ds] if table.at[i, "config"] != "A*"]
        for col in cols:
            if col == "p-value":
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
    """Render a :func:`summarize` (or :func:`summarize_repetitions`) table.

    Markdown and LaTeX: one block per dataset, the best ACO value of each column in bold, p-values
    above 0.05 in bold (no significant difference, as in the paper). CSV: the raw numbers.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"table format must be one of {', '.join(FORMATS)}: {fmt!r}")
    if columns is None:
        columns = [c for c in COLUMNS if c in table.columns] or list(REP_COLUMNS)
        if "Mean" in table.columns:
            columns = list(REP_COLUMNS)
    better = {**BETTER, **REP_BETTER}
    if fmt == "csv":
        return table[["dataset", "config", "variant", "budget", "runs", *columns]].to_csv(
            index=False, float_format="%.6g")
    bold = _bold_cells(table, columns, better)
    blocks = []
    for ds in dict.fromkeys(table["dataset"]):
        idx = list(table.index[table["dataset"] == ds])
        cells = [[table.at[i, "config"]] + [_cell(table, i, c, bold, fmt) for c in columns]
                 for i in idx]  # fmt: skip
        if fmt == "markdown":
            head = "| " + " | ".join([ds, *columns]) + " |"
            sep = "|" + "|".join(["---"] + ["---:"] * len(columns)) + "|"
            body = ["| " + " | ".join(row) + " |" for row in cells]
            blocks.append("\n".join([head, sep, *body]))
        else:
            blocks.append(_latex(ds, columns, cells, table, idx))
    return ("\n\n" if fmt == "markdown" else "\n").join(blocks) + "\n"


def _cell(table: pd.DataFrame, i: int, col: str, bold: set, fmt: str) -> str:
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
    if "e" in text and text != "-":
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
        if table.at[idx[k], "config"] == "A*":
            lines.append(r"\midrule")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines)
