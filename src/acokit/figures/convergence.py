"""Convergence (Fig. 4): best-so-far and iteration-mean length per iteration of each
variant, from runs or from an experiment's runs table.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from acokit.errors import ConfigError
from acokit.figures.runs import runs_frame
from acokit.figures.style import _styled, figure_width, line_style
from acokit.paper import display_name
from acokit.solving import Result


@_styled
def convergence_figure(
    runs: Mapping[str, Sequence[Result]] | Any,
    spread: str = "minmax",
    title: str | None = None,
    budget: str | None = None,
    instance: str | None = None,
    relative: bool | None = None,
    optimum: float | bool | None = None,
    size: str | float = "column",
) -> Figure:
    """The paper's Fig. 4: best-so-far and iteration-mean length per iteration, per variant.

    Each line is the mean over the variant's repetitions (NaN entries, iterations before any
    success, are left out of the mean); the shaded band is the ``"minmax"`` range or
    ``"std"`` (mean +- one standard deviation) over repetitions, clipped at 0 (lengths and
    gaps are never negative), and the legend says which and over how many runs. A thin grey
    line marks the optimum. Lines differ in colour, dash pattern and marker.

    Args:
        runs: ``{variant: [Result, ...]}`` (e.g. from
            [run_variants][acokit.recording.run_variants]), or experiment results (a DataFrame
            with ``variant`` and ``history_best`` columns, or a results store file); these
            hold no iteration means, so only the best-so-far panel is drawn.
        spread: the band: ``"minmax"`` or ``"std"``.
        title: a figure title (suptitle).
        budget: with experiment results, keep only the runs of this budget.
        instance: with experiment results, keep only the runs of this instance.
        relative: with experiment results, plot each run's gap to its instance's optimum
            (%), ``100 * (length / optimum - 1)``, instead of the length; by default when
            the runs span several instances (whose lengths are not comparable).
        optimum: the optimum line's value; None finds it (the runs' common ``optimum``, 0
            for gaps), False draws none.
        size: ``"column"`` (3.5 in wide; panels stacked), ``"page"`` (7.16 in; panels side
            by side) or a width in inches.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).

    Raises:
        ConfigError: no runs, an unknown ``spread``, or experiment results without the
            columns or runs asked for.
    """
    if spread not in ("minmax", "std"):
        raise ConfigError(f"'spread' must be minmax or std: {spread!r}")
    ylabel = "path length (cells)"
    found: float | None = _common_optimum(runs) if isinstance(runs, Mapping) else None
    if not isinstance(runs, Mapping):
        frame = runs_frame(runs)
        if relative is None:
            relative = "instance" in frame.columns and frame["instance"].nunique() > 1
        runs, found = _histories(frame, budget, instance, bool(relative))
        ylabel = "gap to optimum (%)" if relative else ylabel
    if not runs:
        raise ConfigError("convergence_figure needs at least one variant's results")
    line_at = found if optimum is None else (None if optimum is False else float(optimum))
    fields = [("history_best", "best so far"), ("history_mean", "iteration mean")]
    if not all(hasattr(r, "history_mean") for rs in runs.values() for r in rs):
        fields = fields[:1]
    width = figure_width(size)
    stacked = width < 5.0 and len(fields) > 1
    shape = (len(fields), 1) if stacked else (1, len(fields))
    height = (2.0 if stacked else 2.3) * shape[0] + 0.15 * math.ceil(len(runs) / 3) + 0.5
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(*shape, squeeze=False, sharex=True).ravel()
    for ax, (field, label) in zip(axes, fields, strict=True):
        for k, (name, results) in enumerate(runs.items()):
            stats = convergence_stats(results, field, spread, floor=0.0)
            _convergence_line(ax, k / len(runs), k, name, stats, field)
        if line_at is not None:
            ax.axhline(line_at, color="#444444", linewidth=0.7, zorder=1, gid="optimum",
                       label=f"optimum ({_number(line_at)})")  # fmt: skip
        ax.set_ylabel(ylabel)
        ax.set_title(label)
        ax.grid(True, alpha=0.3, linewidth=0.4)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    for ax in axes[-1:] if stacked else axes:
        ax.set_xlabel("iteration")
    handles, labels = axes[0].get_legend_handles_labels()
    handles.append(Patch(facecolor="#888888", alpha=0.3, linewidth=0))
    labels.append(f"band: {_band_meaning(spread, runs)}")
    fig.legend(handles, labels, loc="outside lower center", ncols=2 if width < 5.0 else 4,
               handlelength=2.4, columnspacing=1.0)  # fmt: skip
    if title:
        fig.suptitle(title, wrap=True)
    return fig


def _convergence_line(ax: Axes, phase: float, k: int, name: str, stats: dict[str, np.ndarray],
                      field: str) -> None:  # fmt: skip
    """Line ``k`` in its colour, dashes and marker; markers every 0.16 of the axes' diagonal,
    shifted by ``phase`` of that step, so that coinciding lines still show every marker."""
    color, dashes, marker = line_style(k)
    x = stats["iteration"]
    ax.plot(x, stats["mean"], color=color, linestyle=dashes, marker=marker, markersize=3.5,
            markevery=(0.16 * phase, 0.16), label=display_name(name),
            gid=f"{field}:{name}")  # fmt: skip
    ax.fill_between(x, stats["low"], stats["high"], color=color, alpha=0.15, linewidth=0,
                    gid=f"band:{field}:{name}")  # fmt: skip


def _band_meaning(spread: str, runs: Mapping[str, Sequence[Any]]) -> str:
    sizes = sorted({len(rs) for rs in runs.values()})
    n = str(sizes[0]) if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
    what = "min-max" if spread == "minmax" else "mean ± 1 SD"
    return f"{what} over {n} runs" + ("" if n != "1" else " (no spread)")


def _number(value: float) -> str:
    return f"{value:.2f}" if value != 0 else "gap 0"


def _common_optimum(runs: Mapping[str, Sequence[Any]]) -> float | None:
    """The optimum every run shares (they solved one instance), else None."""
    optima = {getattr(r, "optimum", None) for rs in runs.values() for r in rs}
    if len(optima) != 1 or None in optima:
        return None
    (value,) = optima
    return float(value) if value is not None and math.isfinite(value) else None


class _History:
    """The per-iteration history of one stored run (experiment results hold no means)."""

    def __init__(self, history_best: Any, optimum: float | None = None) -> None:
        if isinstance(history_best, str):  # from a CSV file: a JSON (or Python) list
            history_best = json.loads(history_best.replace("nan", "NaN"))
        values = np.asarray([np.nan if v is None else v for v in history_best], dtype=float)
        if optimum is not None:
            values = 100.0 * (values / optimum - 1.0)
        self.history_best = values


def _histories(df: Any, budget: str | None, instance: str | None,
               relative: bool = False) -> tuple[dict[str, list[_History]], float | None]:  # fmt: skip
    """The runs' histories by variant, and the optimum line: 0 for gaps, else the one
    optimum of the runs' instance (None when there are several or none)."""
    need = ["variant", "history_best"] + (["optimum"] if relative else [])
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ConfigError(f"convergence from results needs columns {', '.join(missing)}")
    for column, value in (("budget", budget), ("instance", instance)):
        if value is not None:
            if column not in df.columns or not (df[column].astype(str) == value).any():
                raise ConfigError(f"no runs with {column} {value!r}")
            df = df[df[column].astype(str) == value]
    optima = df["optimum"] if relative else [None] * len(df)
    out: dict[str, list[_History]] = {}
    for name, history, opt in zip(df["variant"], df["history_best"], optima, strict=True):
        out.setdefault(str(name), []).append(_History(history, opt))
    if relative:
        return out, 0.0
    known = df["optimum"].dropna().unique() if "optimum" in df.columns else []
    return out, float(known[0]) if len(known) == 1 else None


def convergence_stats(results: Sequence[object], field: str = "history_best",
                      spread: str = "minmax", floor: float | None = None) -> dict[str, np.ndarray]:  # fmt: skip
    """Mean and band over repetitions of a per-iteration history (what Fig. 4 plots).

    Args:
        results: runs (anything with the ``field`` attribute, a ``(K,)`` array).
        field: ``"history_best"`` or ``"history_mean"``.
        spread: the band: ``"minmax"`` (min and max over runs) or ``"std"`` (mean -+ the
            population SD).
        floor: clip the band's lower edge at this value (0 for lengths and gaps).

    Returns:
        dict of ``(K,)`` arrays: ``iteration`` (1-based), ``mean``, ``low``, ``high``.

    Raises:
        ConfigError: no results, or an unknown ``spread``.
    """
    if not results:
        raise ConfigError("no results to average")
    size = max(len(getattr(r, field)) for r in results)
    stack = np.full((len(results), size), np.nan)
    for i, r in enumerate(results):
        h = np.asarray(getattr(r, field), dtype=np.float64)
        stack[i, : h.size] = h
    mean = np.full(size, np.nan)
    low, high = mean.copy(), mean.copy()
    cols = np.flatnonzero(np.isfinite(stack).any(axis=0))
    mean[cols] = np.nanmean(stack[:, cols], axis=0)
    if spread == "minmax":
        low[cols], high[cols] = np.nanmin(stack[:, cols], axis=0), np.nanmax(stack[:, cols], axis=0)
    else:
        sd = np.nanstd(stack[:, cols], axis=0)
        low[cols], high[cols] = mean[cols] - sd, mean[cols] + sd
    if floor is not None:
        low = np.where(np.isnan(low), low, np.maximum(low, floor))
    return {"iteration": np.arange(1, size + 1), "mean": mean, "low": low, "high": high}
