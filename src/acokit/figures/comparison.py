"""Figures for comparing configurations: critical-difference diagrams and anytime ECDFs.

Both are drawn in the style of `acokit.figures.style` (7-8 pt fonts at a journal width:
``size="page"``, 7.16 in, by default, or ``"column"``, 3.5 in).

- `cd_figure`: mean ranks over instances (1 = shortest path) on an axis, titled with the
  Friedman / Iman-Davenport result, with one of three post-hoc tests: bars joining the
  configurations not significantly different by pairwise Wilcoxon signed-rank tests with
  Holm's correction (``method="holm"``, `acokit.experiments.stats.posthoc`, the default);
  Nemenyi's test (all pairs against one critical difference CD of mean ranks, bars joining
  groups whose ranks differ by less than CD); or Bonferroni-Dunn's (each configuration
  against a control, the interval control +/- CD drawn on the axis). The last two draw the
  whole rank axis 1..k and the CD bar with its value (Demsar, JMLR 2006, section 3.2.2).
  The drawing is scikit-posthocs' ``critical_difference_diagram``: a well-kept
  implementation that takes ranks and any significance matrix (so the test stays ours, the
  same as in the tables); autorank draws only from its own analysis.
- `rank_test`, `critical_difference`, `q_alpha`: the Nemenyi and Bonferroni-Dunn numbers
  behind those diagrams (q from scipy's studentized range and normal quantiles, not a table).
- `ecdf_figure`: the ECDF of (run, target) pairs reached per iteration (left) and
  the expected running time per target gap (right), from the runs' best-so-far histories.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import offset_copy

from acokit.errors import ConfigError
from acokit.experiments import anytime, stats
from acokit.experiments.metrics import _config, budget_caption, instance_matrix
from acokit.experiments.ranks import RankTest, _check_method, rank_test
from acokit.figures.runs import runs_frame
from acokit.figures.style import _WIDE, _styled, figure_width, line_style
from acokit.paper import display_name

#: The columns every figure here reads from a runs table.
_NEEDED = ("variant", "dataset", "instance", "budget", "length")


def _runs(results: Any) -> Any:
    runs = runs_frame(results)
    missing = [c for c in _NEEDED if c not in runs.columns]
    if missing:
        raise ConfigError("the runs need the column(s) "
                          f"{', '.join(map(repr, missing))} (an experiment store or its runs CSV "
                          "has them)")  # fmt: skip
    length = pd.to_numeric(runs["length"], errors="coerce")
    wrong = length.isna() & runs["length"].notna()
    if wrong.any():  # a hand-made CSV: text where a length goes
        raise ConfigError("the runs' column 'length' must hold numbers: "
                          f"{runs['length'][wrong].iloc[0]!r}")  # fmt: skip
    return runs.assign(length=length)


def display_labels(runs: Any) -> dict[str, str]:
    """Each configuration's label in the tables (``EAS-30-20``) -> its label in a figure,
    the paper's display name of the variant and the budget (``EliteACO-30-20``, "PFACO w/o
    ADPI-15-10"), as [display_name][acokit.paper.display_name] names it everywhere.

    Args:
        runs: a runs table with ``variant`` and ``budget`` columns.

    Returns:
        ``{table label: figure label}`` for each configuration of the runs.
    """
    pairs = dict.fromkeys(zip(runs["variant"].astype(str), runs["budget"].astype(str),
                              strict=True))  # fmt: skip
    return {_config(v, b): f"{display_name(v)}-{b}" for v, b in pairs}


def _filter(runs: Any, dataset: str | None, budget: str | None) -> Any:
    for column, value in (("dataset", dataset), ("budget", budget)):
        if value is not None:
            keep = runs[column].astype(str) == value
            if not keep.any():
                have = ", ".join(sorted(map(str, runs[column].unique())))
                raise ConfigError(f"no runs with {column} {value!r}; {column}s: {have}")
            runs = runs[keep]
    return runs


def _aliases(runs: Any) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for v, b in dict.fromkeys(zip(runs["variant"].astype(str), runs["budget"].astype(str),
                                  strict=True)):  # fmt: skip
        for key in (f"{v}-{b}", v):
            out.setdefault(key.lower(), set()).add(_config(v, b))
    return out


def _friedman_verdict(test: stats.Friedman) -> str:
    if test.note:
        return f"Friedman {test.note}"
    return (f"Friedman (Iman-Davenport) F({test.df[0]}, {test.df[1]}) = {test.f:.1f}, "
            f"p = {test.p:.1e}")  # fmt: skip


def _cd_bar(ax: Any, test: RankTest, k: int, narrow: bool = False) -> None:
    """The rank axis 1..k, the CD bar above its tick labels and axis label from rank 1
    (Demsar's place), and for Bonferroni-Dunn the interval control +/- CD on the axis."""
    ax.set_xlim(1, k)
    ax.set_xticks(range(1, k + 1, max(1, math.ceil(k / (6 if narrow else 16)))))
    fig = ax.get_figure()
    above = offset_copy(ax.transData, fig=fig, y=32, units="points")  # clear of tick labels
    ends = offset_copy(ax.transData, fig=fig, y=29, units="points")
    hi = 1 + test.cd
    ax.add_artist(Line2D([1, hi], [0, 0], transform=above, color="black", linewidth=1.5,
                         clip_on=False, gid="cd-bar"))  # fmt: skip
    for x in (1, hi):
        ax.add_artist(Line2D([x, x], [0, 0], transform=ends, color="black", linewidth=1,
                             marker="|", markersize=6, clip_on=False))  # fmt: skip
    ax.annotate(f"CD = {test.cd:.3f}", (1 + test.cd / 2, 0), xytext=(0, 34),
                textcoords="offset points", ha="center", va="bottom",
                annotation_clip=False, gid="cd-label")  # fmt: skip
    if test.control is not None:
        rc = float(test.ranks[test.control])
        lo, up = max(1.0, rc - test.cd), min(float(k), rc + test.cd)
        ax.plot([lo, up], [0, 0], color="0.45", linewidth=6, alpha=0.5, solid_capstyle="butt",
                zorder=2, clip_on=False, gid="control-interval")  # fmt: skip


@_styled
def cd_figure(results: Any, dataset: str | None = None, budget: str | None = None,
              alpha: float = stats.ALPHA, title: str | None = None,
              size: str | float = "page", method: str = "holm",
              control: str | None = None) -> Figure:  # fmt: skip
    """Critical-difference diagram of every configuration in ``results``.

    Args:
        results: a runs DataFrame (`acokit.experiments.load_results` reads one from a store).
        dataset: rank per instance of this dataset (default: all instances of all datasets).
        budget: only this budget (default: all budgets, each configuration a
            variant-budget).
        alpha: significance level of the bars (and of the CD).
        title: replaces the default title (the tests and their result).
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches; the
            configurations' names sit beside the axis, so long names need ``"page"``.
        method: ``"holm"`` (bars: pairwise Wilcoxon-Holm not significant), ``"nemenyi"``
            (bars: mean ranks within CD) or ``"bonferroni-dunn"`` (against ``control``).
        control: Bonferroni-Dunn's control: a configuration (``PFACO-30-20`` or
            ``pfaco-30-20``), or a variant run at one budget [default: the best mean rank].

    Returns:
        The figure (save it with `acokit.figures.style.save`, or ``fig.savefig``).

    Raises:
        ConfigError: fewer than 2 configurations, configurations not all on the same
            instances, or a ``control`` without ``method="bonferroni-dunn"``.
    """
    import scikit_posthocs as sp

    _check_method(method)
    if control is not None and method != "bonferroni-dunn":
        raise ConfigError("a control is for --method bonferroni-dunn")
    runs = _filter(_runs(results), dataset, budget)
    matrix = instance_matrix(runs, dataset, budget)
    if matrix.isna().any().any():
        raise ConfigError("a CD diagram needs every configuration on the same instances; "
                          "filter with --dataset / --budget")  # fmt: skip
    if matrix.shape[1] < 2:
        raise ConfigError(f"a CD diagram needs 2 or more configurations: {list(matrix.columns)}")
    verdict = _friedman_verdict(stats.friedman(matrix))
    k = matrix.shape[1]
    where = ", ".join(x for x in (dataset, budget) if x) or "all runs"
    if method == "holm":
        ranks = stats.mean_ranks(matrix)
        # an untestable pair (all ties, too few instances) is not shown as different
        sig = stats.posthoc(matrix).fillna(1.0)
        head = f"bars: no significant difference (Wilcoxon-Holm, alpha {alpha:g})"
        test = None
    else:
        test = rank_test(matrix, method, alpha, control, _aliases(runs))
        ranks = test.ranks
        # as p-values for scikit-posthocs: 0 = different, 1 = not (Bonferroni-Dunn: no bars)
        sig = (~test.different).astype(float) if method == "nemenyi" else \
            pd.DataFrame(np.eye(k), index=matrix.columns, columns=matrix.columns)  # fmt: skip
        alpha_for_sig = 0.5
        if method == "nemenyi":
            head = f"Nemenyi, alpha {alpha:g}: bars join ranks less than CD apart"
        else:
            head = (f"Bonferroni-Dunn, alpha {alpha:g}: outside the grey control "
                    f"{test.control} +/- CD differs from it")  # fmt: skip
    shown = display_labels(runs)
    ranks = ranks.rename(index=shown)
    sig = sig.rename(index=shown, columns=shown)
    tested = test.control if test is not None else None
    control_shown = shown.get(tested, tested) if tested is not None else None
    if control_shown is not None:
        head = head.replace(f"control {tested} ", f"control {control_shown} ")
    width = figure_width(size)
    narrow = width < _WIDE  # a column: every name on the left, the rank axis on the right
    fig = Figure(figsize=(width, 1.2 + (0.2 + 0.12 * narrow) * k + 0.3 * (test is not None)),
                 layout="constrained")  # fmt: skip
    ax = fig.subplots()
    styles = {name: line_style(j) for j, name in enumerate(ranks.index)}
    drawn = sp.critical_difference_diagram(
        ranks, sig, ax=ax, alpha=alpha if test is None else alpha_for_sig,
        label_fmt_left="{label} ({rank:.2f})", label_fmt_right="({rank:.2f}) {label}",
        color_palette={name: style[0] for name, style in styles.items()}, left_only=narrow,
        marker_props={"clip_on": False}, elbow_props={"clip_on": False},
        crossbar_props={"linewidth": 2, "color": "black", "clip_on": False,
                        "gid": "group"})  # fmt: skip
    _style_elbows(ax, drawn, styles)
    if test is not None:
        _cd_bar(ax, test, k, narrow)
        for label in drawn["labels"]:
            if control_shown is not None and control_shown in label.get_text():
                label.set_fontweight("bold")
    else:
        ax.xaxis.set_major_locator(MaxNLocator(nbins=4 if narrow else 8, integer=True))
    ax.set_xlabel("mean rank" if narrow else "mean rank (1 = shortest path)")
    ax.xaxis.set_label_position("top")
    fig.suptitle(title or f"Mean rank over {len(matrix)} instances ({where}); {head}\n"
                 f"{verdict}", wrap=True)  # fmt: skip
    return fig


def _configuration_of(text: str) -> str:
    """The configuration a CD label names: ``"NAME (2.50)"`` or ``"(2.50) NAME"``."""
    if text.startswith("("):
        return text.split(") ", 1)[1]
    return text.rsplit(" (", 1)[0]


def _style_elbows(ax: Any, drawn: dict, styles: dict[str, tuple]) -> None:
    """Each configuration's elbow in its colour and dash pattern and its rank marked on the
    axis by its marker (`line_style`): configurations stay apart past the palette's eight
    colours, and in greyscale."""
    for elbow, marker, label in zip(drawn["elbows"], drawn["markers"], drawn["labels"],
                                    strict=True):  # fmt: skip
        name = _configuration_of(label.get_text())
        color, dashes, shape = styles[name]
        elbow.set_linestyle(dashes)
        elbow.set_gid(f"elbow:{name}")
        rank = marker.get_offsets()[0]
        marker.remove()
        ax.plot([rank[0]], [rank[1]], marker=shape, color=color, markersize=5,
                markeredgecolor="black", markeredgewidth=0.4, linestyle="none", zorder=4,
                clip_on=False, gid=f"rank:{name}")  # fmt: skip


@_styled
def ecdf_figure(results: Any, targets: Sequence[float] = anytime.DEFAULT_TARGETS,
                dataset: str | None = None, budget: str | None = None,
                title: str | None = None, size: str | float = "page",
                x: str = "iterations") -> Figure:  # fmt: skip
    """Anytime performance: left, the fraction of (run, target) pairs reached by each
    iteration (or evaluation count, or CPU time); right, the expected running time to reach
    each target gap, in the same unit. The title names the budgets in words.

    Args:
        results: a runs DataFrame with best-so-far histories (`acokit.experiments.load_results`).
        targets: target gaps to the optimum (fractions: 0.01 = 1 %).
        dataset: only this dataset.
        budget: only this budget.
        title: replaces the default title.
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches.
        x: ``"iterations"``, ``"evaluations"`` (ant walks: fair between colony sizes) or
            ``"cpu"`` (CPU seconds of the runs; a store written before acokit recorded
            them has none).

    Returns:
        The figure (save it with `acokit.figures.style.save`, or ``fig.savefig``).
    """
    runs = _filter(_runs(results), dataset, budget)
    targets = anytime.check_targets(targets)
    x = anytime.check_x(x)
    shown = display_labels(runs)
    curves = anytime.ecdf(runs, targets, x).replace({"config": shown})
    times = anytime.ert(runs, targets, x).replace({"config": shown})
    column, unit = anytime.X_COLUMN[x], anytime.X_LABEL[x]
    width = figure_width(size)
    stacked = width < 5  # one column: the two panels one above the other
    rows = math.ceil(curves["config"].nunique() / (2 if stacked else 3))
    height = (4.6 if stacked else 0.36 * width + 0.5) + 0.14 * rows
    fig = Figure(figsize=(width, height), layout="constrained")
    left, right = fig.subplots(2, 1) if stacked else fig.subplots(1, 2)
    colors = {}
    for k, (name, g) in enumerate(curves.groupby("config", sort=False)):
        color, dashes, _ = line_style(k)
        left.step(g[column], g["fraction"], where="post", label=name, gid=name,
                  color=color, linestyle=dashes)  # fmt: skip
        colors[name] = line_style(k)
    left.set_xlabel(unit if x != "iterations" else "iteration")
    if x != "cpu":
        left.xaxis.set_major_locator(MaxNLocator(integer=True))
    left.set_ylabel("fraction of (run, target)\npairs reached")
    left.set_ylim(-0.02, 1.02)
    left.grid(True, alpha=0.3)
    gaps = ", ".join(f"{100 * t:g}%" for t in targets)
    left.set_title(f"ECDF over target gaps\n{gaps}")
    order = sorted(targets, reverse=True)
    pos = np.arange(len(order))
    for name, g in times.groupby("config", sort=False):
        by = dict(zip(g["target"], g["ERT"], strict=True))
        y = np.array([by[t] for t in order], float)
        color, dashes, marker = colors[name]
        right.plot(pos[np.isfinite(y)], y[np.isfinite(y)], marker=marker, markersize=3.5,
                   color=color, linestyle=dashes, label=name, gid=f"ert:{name}")  # fmt: skip
    right.set_xticks(pos, [f"{100 * t:g}%" for t in order])
    right.set_xlabel("target gap to the optimum")
    right.set_ylabel(f"ERT ({unit})")
    if any(line.get_xydata().size for line in right.lines):
        right.set_yscale("log")
    else:  # a log axis of nothing cannot be drawn
        right.set_yticks([])
        right.text(0.5, 0.5, "no run reached\nany target", transform=right.transAxes,
                   ha="center", va="center")  # fmt: skip
    right.grid(True, alpha=0.3, which="both")
    right.set_title("expected running time\n(missing: no run reached it)")
    fig.legend(*right.get_legend_handles_labels(), loc="outside lower center",
               ncols=2 if stacked else 3)  # fmt: skip
    where = ", ".join(v for v in (dataset, budget) if v)
    budgets = budget_caption(runs["budget"].astype(str)).removesuffix(".")
    fig.suptitle(title or f"Anytime performance over {unit} ({len(runs)} runs"
                 f"{', ' + where if where else ''})\n{budgets}", wrap=True)  # fmt: skip
    return fig
