"""A TSP tour drawn over its cities."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from acokit.figures.maps import _PATH_STYLE
from acokit.figures.style import _styled, figure_width
from acokit.paper import display_name
from acokit.solving import Result
from acokit.tsp import load_problem, read_tour

_TOUR_STYLE: dict[str, Any] = {**_PATH_STYLE, "linewidth": 1.1}


@_styled
def tour_figure(problem: Any, result: Result | Any, optimal: Any = None,
                title: str | None = None, size: str | float = "column") -> Figure:  # fmt: skip
    """A TSP tour over the cities: the closed best tour, city 1 marked, optionally the
    optimal tour dashed beneath.

    Args:
        problem: an `acokit.tsp.TSPProblem` or a ``.tsp`` path.
        result: a `acokit.Result` of ``acokit.tsp.solve_tsp`` (its ``route``:
            0-based cities) or a sequence of 0-based city ids.
        optimal: 0-based city ids of a reference tour, or a ``.opt.tour`` path, or None.
        title: defaults to the variant, the instance and the gap.
        size: ``"column"`` (3.5 in wide), ``"page"`` (7.16 in) or a width in inches.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).
    """
    problem = load_problem(problem)
    coords = problem.instance.coords
    width = figure_width(size)
    fig = Figure(figsize=(width, width * 0.95 + 0.25), layout="constrained")
    ax = fig.subplots()
    if optimal is not None:
        if isinstance(optimal, str | Path):
            optimal = read_tour(optimal, problem.n_nodes)
        ref = np.asarray(optimal, dtype=np.int64)
        closed = np.r_[ref, ref[:1]]
        ax.plot(coords[closed, 0], coords[closed, 1], "--", color="#777777", linewidth=0.8,
                gid="optimal-tour", zorder=2, label="optimal")  # fmt: skip
    route = np.asarray(result.route if isinstance(result, Result) else result, dtype=np.int64)
    if route.size:
        closed = np.r_[route, route[:1]]
        ax.plot(coords[closed, 0], coords[closed, 1], gid="best-path", label="tour",
                **_TOUR_STYLE)  # fmt: skip
    ax.scatter(coords[:, 0], coords[:, 1], s=6, color="#222222", zorder=6, gid="cities")
    ax.plot([coords[0, 0]], [coords[0, 1]], "o", color="#009E73", markersize=6,
            markeredgecolor="k", markeredgewidth=0.6, gid="start", zorder=7,
            label="city 1")  # fmt: skip
    ax.set_aspect("equal")
    fig.legend(loc="outside lower center", ncols=3).set_gid("legend")  # off the cities
    if title is None and isinstance(result, Result):
        gap = f" (gap {100 * result.gap:+.2f}%)" if result.gap is not None else ""
        title = f"{display_name(result.variant)} on {problem.name}: {result.length:g}{gap}"
    ax.set_title(title or problem.name)
    return fig
