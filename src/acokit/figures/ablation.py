"""The ablation chart: each factor of an ablation (PFACO's components by default) on or off
against the mean gap and time, with Student's t intervals (`ablation_table` holds the numbers
drawn).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from scipy import stats

from acokit.errors import ConfigError
from acokit.figures.runs import runs_frame
from acokit.figures.style import _WIDE, _styled, figure_width
from acokit.paper import COMPONENTS, components_of, display_name

#: Confidence level of the ablation chart's intervals.
CONFIDENCE = 0.95


def ablation_table(results: Any, budget: str | None = None, dataset: str | None = None,
                   confidence: float = CONFIDENCE, design: Any = None) -> Any:  # fmt: skip
    """Per variant: factors on/off; mean, SD and confidence interval of the gap (%) and
    of the time (s); success rate (%).

    The interval is Student's t interval of the mean, ``mean -+ t(1 - a/2, n - 1) s / sqrt(n)``
    with the sample SD ``s`` (ddof 1) over the variant's ``n`` runs (successful runs for
    the gap); NaN when ``n < 2``.

    Args:
        results: a pandas DataFrame with at least ``variant``, ``gap``, ``time_s`` (and
            optionally ``success``, and boolean ``adpi``/``psprs``/``ltos`` columns that then
            override [components_of][acokit.paper.components_of]), one row per run (such as
            `acokit.experiments.load_results` reads from a results store).
        budget: keep only the runs of this budget (``"30-20"``: ants-iterations).
        dataset: keep only the runs of this dataset.
        confidence: the intervals' confidence level, in (0, 1).
        design: which factors are on in each variant, a DataFrame of variant labels x factor
            names, True where on (what a factorial ablation's
            [`design`][acokit.experiments.factorial.Ablation.design] returns); by default
            PFACO's components.

    Returns:
        A DataFrame indexed by variant, sorted by mean gap (best first), with columns
            ``gap_mean``, ``gap_sd`` (population SD), ``gap_ci_low``, ``gap_ci_high``,
            ``gap_n``, the same for ``time``, ``success_rate``, ``runs`` and the factors
            (their names in ``attrs["factors"]``).

    Raises:
        ConfigError: ``confidence`` is not in (0, 1), the results lack a needed column, no
            run has the ``budget`` or ``dataset`` asked for, or ``design`` lacks a variant.
    """

    if not 0 < confidence < 1:
        raise ConfigError(f"'confidence' must be in (0, 1): {confidence!r}")
    df = _ablation_runs(runs_frame(results), budget, dataset)
    df["gap_pct"] = pd.to_numeric(df["gap"], errors="coerce") * 100.0
    df.loc[~df["success"].astype(bool), "gap_pct"] = np.nan
    grouped = df.groupby("variant", sort=False)
    columns: dict[str, Any] = {}
    for key, column in (("gap", "gap_pct"), ("time", "time_s")):
        values = grouped[column]
        columns[f"{key}_mean"] = values.mean()
        columns[f"{key}_sd"] = values.std(ddof=0)
        low, high = t_interval(values.mean(), values.std(ddof=1), values.count(), confidence)
        columns.update({f"{key}_ci_low": low, f"{key}_ci_high": high, f"{key}_n": values.count()})
    columns["success_rate"] = grouped["success"].mean() * 100.0
    columns["runs"] = grouped.size()
    table = pd.DataFrame(columns)
    factors = _factors(table.index, grouped, design)
    table = table.join(factors)
    table.attrs.update(_ablation_scope(df, confidence), factors=list(factors.columns))
    return table.sort_values(["gap_mean", "time_mean"], na_position="last")


def t_interval(mean: Any, sd: Any, n: Any, confidence: float = CONFIDENCE) -> tuple[Any, Any]:
    """Student's t confidence interval of a mean: ``mean -+ t(1 - a/2, n - 1) sd / sqrt(n)``.

    Args:
        mean: sample means (scalars or arrays, broadcast together).
        sd: sample standard deviations (ddof 1).
        n: sample sizes; the interval is NaN where ``n < 2``.
        confidence: the level, e.g. 0.95.

    Returns:
        ``(low, high)``.
    """
    n = np.asarray(n, dtype=np.float64)
    dof = np.where(n >= 2, n - 1, np.nan)
    half = stats.t.ppf(0.5 + confidence / 2, dof) * np.asarray(sd, dtype=np.float64) / np.sqrt(n)
    return mean - half, mean + half


def _factors(variants: pd.Index, grouped: Any, design: Any) -> pd.DataFrame:
    """Each variant's factors on (True) or off: from ``design``, else PFACO's components
    (boolean ``adpi``/``psprs``/``ltos`` columns of the runs, or
    [components_of][acokit.paper.components_of])."""
    if design is not None:
        missing = [str(v) for v in variants if v not in design.index]
        if missing:
            raise ConfigError(f"the ablation's design has no cell {', '.join(missing)}; "
                              f"cells: {', '.join(map(str, design.index))}")  # fmt: skip
        return design.loc[variants].astype(bool)
    given = grouped.obj.columns
    return pd.DataFrame({c: grouped[c].first().astype(bool) if c in given else
                         [components_of(str(v))[c] for v in variants] for c in COMPONENTS},
                        index=variants)  # fmt: skip


def _ablation_runs(df: Any, budget: str | None, dataset: str | None) -> Any:
    missing = [c for c in ("variant", "gap", "time_s") if c not in df.columns]
    if missing:
        raise ConfigError(f"ablation results need columns {', '.join(missing)}; "
                          f"got {', '.join(map(str, df.columns))}")  # fmt: skip
    for column, value in (("budget", budget), ("dataset", dataset)):
        if value is not None:
            if column not in df.columns or not (df[column].astype(str) == value).any():
                have = sorted(map(str, df[column].unique())) if column in df.columns else []
                raise ConfigError(f"no runs with {column} {value!r}; "
                                  f"{column}s: {', '.join(have) or '(none)'}")  # fmt: skip
            df = df[df[column].astype(str) == value]
    df = df.copy()
    if "success" not in df.columns:
        df["success"] = df["gap"].notna()
    return df


def _ablation_scope(df: Any, confidence: float) -> dict[str, str]:
    """What the table covers, in words: dataset, budget, runs per variant, interval."""

    def values(column: str) -> str:
        if column not in df.columns:
            return "not recorded"
        return ", ".join(sorted(map(str, df[column].dropna().unique()))) or "not recorded"

    sizes = sorted(set(df.groupby("variant", sort=False).size()))
    n = str(sizes[0]) if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
    return {"dataset": values("dataset"), "budget": values("budget"), "n": n,
            "interval": f"{100 * confidence:g}% t interval of the mean"}  # fmt: skip


@_styled
def ablation_figure(results: Any, title: str | None = None, budget: str | None = None,
                    dataset: str | None = None, confidence: float = CONFIDENCE,
                    size: str | float = "page", design: Any = None) -> Figure:  # fmt: skip
    """Each factor on/off (left; PFACO's components by default) against the mean gap to the optimum (%) and the
    mean time per run (s, or ms when every run is short), with confidence intervals of the
    means; rows sorted by gap, best at the top. At a column's width the components' panel is
    left out: each row's name says what it lacks ("PFACO w/o ADPI, LTOS").

    The title names the dataset, the budget (ants-iterations), the runs per variant ``n``
    and the interval (Student's t, see [ablation_table][acokit.figures.ablation.ablation_table]).
    An interval's lower end is drawn clipped at 0 (gaps and times are not negative).

    Args:
        results: the runs, as for [ablation_table][acokit.figures.ablation.ablation_table].
        title: replaces the default title (the scope of the runs).
        budget: keep only the runs of this budget (``"30-20"``).
        dataset: keep only the runs of this dataset.
        confidence: the intervals' level.
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches.
        design: the factors on in each variant, as for
            [ablation_table][acokit.figures.ablation.ablation_table].

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).
    """
    table = ablation_table(results, budget=budget, dataset=dataset, confidence=confidence,
                           design=design)  # fmt: skip
    factors = table.attrs["factors"]
    scope = table.attrs
    n = len(table)
    width = figure_width(size)
    narrow = width < _WIDE  # a column: no components panel (the names say them), two-line labels
    fig = Figure(figsize=(width, 0.22 * n + 1.1 + 0.3 * narrow), layout="constrained")
    y = np.arange(n)
    names = [display_name(str(v)) for v in table.index]
    if narrow:
        gap_ax, time_ax = fig.subplots(1, 2, sharey=True)
        gap_ax.set_yticks(y, names)
        gap_ax.set_ylim(n - 0.5, -0.5)
    else:
        grid_ax, gap_ax, time_ax = fig.subplots(1, 3, sharey=True,
                                                gridspec_kw={"width_ratios": [1, 2.2, 2.2]})  # fmt: skip
        for j, comp in enumerate(factors):
            on = table[comp].to_numpy(bool)
            grid_ax.scatter(np.full(on.sum(), j), y[on], s=22, color="#222222", gid=f"on:{comp}")
            grid_ax.scatter(np.full((~on).sum(), j), y[~on], s=22, facecolor="white",
                            edgecolor="#777777", linewidth=0.6, gid=f"off:{comp}")  # fmt: skip
        grid_ax.set_xticks(range(len(factors)), [str(c).upper() for c in factors])
        grid_ax.set_xlim(-0.6, len(factors) - 0.4)
        grid_ax.set_yticks(y, names)
        grid_ax.set_ylim(n - 0.5, -0.5)
        grid_ax.set_title("components (filled: on)")
    level = f"{100 * confidence:g}% CI"
    sep = "\n" if narrow else ", "
    gap, time = ("gap (%)", "time (s)") if narrow else ("gap to optimum (%)", "time per run (s)")
    bars = ((gap_ax, "gap", f"{gap}{sep}mean, {level}", "#D55E00"),
            (time_ax, "time", f"{time}{sep}mean, {level}", "#0072B2"))  # fmt: skip
    for ax, key, label, color in bars:
        scale = 1000.0 if key == "time" and table["time_ci_high"].max() < 1 else 1.0
        if scale != 1.0:
            label = label.replace("(s)", "(ms)")
        values = table[f"{key}_mean"].to_numpy(float) * scale
        low = np.maximum(table[f"{key}_ci_low"].to_numpy(float) * scale, 0.0)
        high = table[f"{key}_ci_high"].to_numpy(float) * scale
        xerr = np.nan_to_num(np.vstack([values - low, high - values]))
        ax.barh(y, np.nan_to_num(values), xerr=xerr, height=0.6, color=color, alpha=0.85,
                gid=f"{key}_mean", error_kw={"elinewidth": 0.8, "capsize": 2,
                                             "capthick": 0.8, "gid": f"{key}_ci"})  # fmt: skip
        ax.set_xlabel(label)
        ax.set_xlim(left=0)
        ax.xaxis.set_major_locator(MaxNLocator(nbins=3 if narrow else 5))
        ax.grid(True, axis="x", alpha=0.3, linewidth=0.4)
    for yi, rate, gap in zip(y, table["success_rate"], table["gap_mean"], strict=True):
        notes = (["mean gap 0"] if gap == 0 else []) + (
            [f"{rate:.0f}% success"] if rate < 100 else [])  # fmt: skip
        if notes:  # a zero bar would look like a missing one
            gap_ax.annotate(", ".join(notes), (0, yi), fontsize=6, va="center",
                            xytext=(2, 0), textcoords="offset points")  # fmt: skip
    fig.suptitle(title or (f"Ablation on {scope['dataset']}, budget {scope['budget']} "
                           f"(ants-iterations), n = {scope['n']} runs per variant; "
                           f"error bars: {scope['interval']}"), wrap=True)  # fmt: skip
    return fig
