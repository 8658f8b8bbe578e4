"""Figures for comparing configurations: critical-difference diagrams and anytime ECDFs.

Both are drawn in the style of `acokit.plotting` (7-8 pt fonts at a journal width:
``size="page"``, 7.16 in, by default, or ``"column"``, 3.5 in).

- `cd_figure`: mean ranks over instances (1 = shortest path) on an axis, with bars
  joining the configurations not significantly different by pairwise Wilcoxon signed-rank
  tests with Holm's correction (`acokit.experiments.stats.posthoc`), titled with the
  Friedman / Iman-Davenport result. The drawing is scikit-posthocs'
  ``critical_difference_diagram``: a well-kept implementation that takes ranks and any
  significance matrix (so the test stays ours, the same as in the tables); autorank draws
  only from its own Nemenyi / Bayesian analysis, and drawing by hand would duplicate it.
- `ecdf_figure`: the ECDF of (run, target) pairs reached per iteration (left) and
  the expected running time per target gap (right), from the runs' best-so-far histories.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from acokit.errors import ConfigError
from acokit.experiments import anytime, stats
from acokit.experiments.metrics import instance_matrix
from acokit.plotting import _styled, figure_width, line_style


def _runs(results: Any) -> Any:
    from acokit.plotting import load_results

    runs = load_results(results)
    if "length" not in runs.columns:
        raise ConfigError("results need a 'length' column (an experiment store or its CSV)")
    return runs


def _filter(runs: Any, dataset: str | None, budget: str | None) -> Any:
    for column, value in (("dataset", dataset), ("budget", budget)):
        if value is not None:
            keep = runs[column].astype(str) == value
            if not keep.any():
                have = ", ".join(sorted(map(str, runs[column].unique())))
                raise ConfigError(f"no runs with {column} {value!r}; {column}s: {have}")
            runs = runs[keep]
    return runs


@_styled
def cd_figure(results: Any, dataset: str | None = None, budget: str | None = None,
              alpha: float = stats.ALPHA, title: str | None = None,
              size: str | float = "page") -> Figure:  # fmt: skip
    """Critical-difference diagram of every configuration in ``results``.

    Args:
        results: a runs DataFrame, CSV or experiment store.
        dataset: rank per instance of this dataset (default: all instances of all datasets).
        budget: only this budget (default: all budgets, each configuration a
            variant-budget).
        alpha: significance level of the bars.
        title: replaces the default title (the tests and their result).
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches; the
            configurations' names sit beside the axis, so long names need ``"page"``.
    """
    import scikit_posthocs as sp

    runs = _filter(_runs(results), dataset, budget)
    matrix = instance_matrix(runs, dataset, budget)
    if matrix.isna().any().any():
        raise ConfigError("a CD diagram needs every configuration on the same instances; "
                          "filter with --dataset / --budget")  # fmt: skip
    if matrix.shape[1] < 2:
        raise ConfigError(f"a CD diagram needs 2 or more configurations: {list(matrix.columns)}")
    test = stats.friedman(matrix)
    ranks = stats.mean_ranks(matrix)
    # an untestable pair (all ties, too few instances) is not shown as different
    sig = stats.posthoc(matrix).fillna(1.0)
    k = matrix.shape[1]
    fig = Figure(figsize=(figure_width(size), 1.2 + 0.2 * k), layout="constrained")
    ax = fig.subplots()
    sp.critical_difference_diagram(ranks, sig, ax=ax, alpha=alpha,
                                   label_fmt_left="{label} ({rank:.2f})",
                                   label_fmt_right="({rank:.2f}) {label}",
                                   crossbar_props={"linewidth": 2, "color": "black"})  # fmt: skip
    if test.note:
        verdict = f"Friedman {test.note}"
    else:
        verdict = (f"Friedman (Iman-Davenport) F({test.df[0]}, {test.df[1]}) = {test.f:.1f}, "
                   f"p = {test.p:.1e}")  # fmt: skip
    where = ", ".join(x for x in (dataset, budget) if x) or "all runs"
    fig.suptitle(title or f"Mean rank over {len(matrix)} instances ({where}); bars: no "
                 f"significant difference (Wilcoxon-Holm, alpha {alpha:g})\n{verdict}",
                 wrap=True)  # fmt: skip
    return fig


@_styled
def ecdf_figure(results: Any, targets: Sequence[float] = anytime.DEFAULT_TARGETS,
                dataset: str | None = None, budget: str | None = None,
                title: str | None = None, size: str | float = "page") -> Figure:  # fmt: skip
    """Anytime performance: left, the fraction of (run, target) pairs reached by each
    iteration; right, the expected running time (iterations) to reach each target gap.

    Args:
        results: a runs DataFrame, CSV or experiment store (with best-so-far histories).
        targets: target gaps to the optimum (fractions: 0.01 = 1 %).
        dataset: only this dataset.
        budget: only this budget.
        title: replaces the default title.
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches.
    """
    runs = _filter(_runs(results), dataset, budget)
    targets = anytime.check_targets(targets)
    curves = anytime.ecdf(runs, targets)
    times = anytime.ert(runs, targets)
    width = figure_width(size)
    stacked = width < 5  # one column: the two panels one above the other
    rows = math.ceil(curves["config"].nunique() / (2 if stacked else 3))
    height = (4.6 if stacked else 0.36 * width + 0.5) + 0.14 * rows
    fig = Figure(figsize=(width, height), layout="constrained")
    left, right = fig.subplots(2, 1) if stacked else fig.subplots(1, 2)
    colors = {}
    for k, (name, g) in enumerate(curves.groupby("config", sort=False)):
        color, dashes, _ = line_style(k)
        left.step(g["iteration"], g["fraction"], where="post", label=name, gid=name,
                  color=color, linestyle=dashes)  # fmt: skip
        colors[name] = line_style(k)
    left.set_xlabel("iteration")
    left.xaxis.set_major_locator(MaxNLocator(integer=True))
    left.set_ylabel("fraction of (run, target)\npairs reached")
    left.set_ylim(-0.02, 1.02)
    left.grid(True, alpha=0.3)
    shown = ", ".join(f"{100 * t:g}%" for t in targets)
    left.set_title(f"ECDF over target gaps\n{shown}")
    order = sorted(targets, reverse=True)
    x = np.arange(len(order))
    for name, g in times.groupby("config", sort=False):
        by = dict(zip(g["target"], g["ERT"], strict=True))
        y = np.array([by[t] for t in order], float)
        color, dashes, marker = colors[name]
        right.plot(x[np.isfinite(y)], y[np.isfinite(y)], marker=marker, markersize=3.5,
                   color=color, linestyle=dashes, label=name, gid=f"ert:{name}")  # fmt: skip
    right.set_xticks(x, [f"{100 * t:g}%" for t in order])
    right.set_xlabel("target gap to the optimum")
    right.set_ylabel("ERT (iterations)")
    right.set_yscale("log")
    right.grid(True, alpha=0.3, which="both")
    right.set_title("expected running time\n(missing: no run reached it)")
    fig.legend(*right.get_legend_handles_labels(), loc="outside lower center",
               ncols=2 if stacked else 3)  # fmt: skip
    where = ", ".join(x for x in (dataset, budget) if x)
    fig.suptitle(title or f"Anytime performance ({len(runs)} runs{', ' + where if where else ''})",
                 wrap=True)  # fmt: skip
    return fig
