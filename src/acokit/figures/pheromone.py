"""Pheromone on the map: the final pheromone of each variant (Fig. 2) and the initial
pheromone of each strategy (Fig. 3), reduced from edges to cells by `cell_pheromone`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from acokit.catalogue import catalogue
from acokit.errors import ConfigError
from acokit.figures.maps import (
    _HEAT_PATH_STYLE,
    _map_figure,
    _title,
    draw_endpoints,
    draw_heat,
    draw_map,
    draw_path,
)
from acokit.figures.style import (
    _NARROW_PANELS,
    _WIDE,
    CELL_LABELS,
    SIZES,
    STYLE,
    _check_cmap,
    _colorbar,
    _outer_labels,
    _styled,
    figure_width,
)
from acokit.grid import Grid, GridProblem
from acokit.paper import PAPER_INITS, display_name, is_approximation
from acokit.recording import initial_pheromone
from acokit.solving import Result, load_grid

REDUCTIONS = ("max", "sum", "mean")


DIRECTIONS = ("in", "out")


def cell_pheromone(
    problem: GridProblem, tau: np.ndarray, reduce: str = "max", direction: str = "in"
) -> np.ndarray:
    """One pheromone value per cell, from the ``(n_nodes, n_slots)`` edge pheromone.

    Args:
        problem: the grid problem the pheromone belongs to (its legal moves).
        tau: ``(n_nodes, n_slots)`` float64 pheromone, e.g. ``Result.pheromone``.
        reduce: ``"max"``, ``"sum"`` or ``"mean"`` over the cell's legal moves.
        direction: ``"in"`` (moves whose target is the cell) or ``"out"`` (moves leaving it).

    Returns:
        ``(height, width)`` float64; NaN on blocked cells, 0 on a free cell with no legal
            move in that direction. Entries of ``tau`` on missing moves are ignored.

    Raises:
        ConfigError: an unknown ``reduce`` or ``direction``, or ``tau`` of another shape.
    """
    if reduce not in REDUCTIONS:
        raise ConfigError(f"'reduce' must be one of {', '.join(REDUCTIONS)}: {reduce!r}")
    if direction not in DIRECTIONS:
        raise ConfigError(f"'direction' must be one of {', '.join(DIRECTIONS)}: {direction!r}")
    tau = np.asarray(tau, dtype=np.float64)
    shape = (problem.n_nodes, problem.n_slots)
    if tau.shape != shape:
        raise ConfigError(f"pheromone must have shape {shape} for this map: got {tau.shape}")
    legal = problem.neighbors >= 0
    if direction == "in":
        cells = problem.neighbors[legal]
    else:
        cells = np.nonzero(legal)[0]
    values = tau[legal]
    n = problem.n_nodes
    count = np.bincount(cells, minlength=n)
    if reduce == "max":
        out = np.zeros(n)
        np.maximum.at(out, cells, values)
    else:
        out = np.bincount(cells, weights=values, minlength=n).astype(np.float64)
        if reduce == "mean":
            out = np.divide(out, count, out=np.zeros(n), where=count > 0)
    out[~problem.grid.free.ravel()] = np.nan
    return out.reshape(problem.height, problem.width)


def normalised(values: np.ndarray) -> np.ndarray:
    """``values / max`` over the finite entries, so the largest is 1 (all 0 stay 0).

    Args:
        values: an array, NaN allowed.

    Returns:
        The same shape, divided by its largest finite value (unchanged when that is 0).
    """
    values = np.asarray(values, dtype=np.float64)
    top = np.nanmax(values) if np.isfinite(values).any() else 0.0
    return values / top if top > 0 else np.where(np.isnan(values), np.nan, 0.0)


@_styled
def pheromone_figure(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    results: Mapping[str, Result] | Sequence[Result],
    corner: str = "strict",
    reduce: str = "max",
    direction: str = "in",
    normalise: bool = False,
    cmap: str = "viridis",
    colorbar: str = "shared",
    size: str | float = "page",
    title: str | None = None,
) -> Figure:
    """The paper's Fig. 2: per variant, its path on the map (top) and its final pheromone
    as a heat map under the path (bottom), side by side.

    The heat map of a panel is [cell_pheromone][acokit.figures.pheromone.cell_pheromone] of
    ``result.pheromone`` (divided by its maximum when ``normalise``).

    Args:
        grid: the map (Grid, map file or obstacle array).
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        results: ``{name: Result}`` or Results (each titled by its variant).
        corner: the diagonal-move rule the runs used.
        reduce: edge pheromone to cell value: ``"max"``, ``"sum"`` or ``"mean"``.
        direction: over moves ``"in"`` to the cell or ``"out"`` of it.
        normalise: divide each panel by its own maximum (shape, not level, is compared).
        cmap: a matplotlib colormap; the default, viridis, is perceptually uniform.
        colorbar: ``"shared"`` (the default: one scale from 0 to the largest value of all
            panels and one labelled colour bar, so that levels can be compared between
            algorithms) or ``"each"`` (a colour bar per panel, each scaled to its own
            maximum; at a column's width only for up to two panels).
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in; three variants to a row,
            a row of paths above a row of heat maps) or a width in inches.
        title: a figure title (suptitle), e.g. the map and the budget; none by default.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).

    Raises:
        ConfigError: no results, an unknown ``colorbar``, ``cmap``, ``reduce`` or
            ``direction``, or a colour bar per panel for more panels than the width holds.
    """
    if colorbar not in ("each", "shared"):
        raise ConfigError(f"'colorbar' must be each or shared: {colorbar!r}")
    _check_cmap(cmap)
    grid = load_grid(grid)
    problem = GridProblem(grid, start, goal, corner=corner)
    items = (
        list(results.items()) if isinstance(results, Mapping) else [(r.variant, r) for r in results]
    )
    if not items:
        raise ConfigError("pheromone_figure needs at least one result")
    width = figure_width(size)
    per_row = len(items) if width >= _WIDE else min(len(items), _NARROW_PANELS)
    if colorbar == "each" and width < _WIDE and len(items) > 2:
        raise ConfigError(f"a colour bar per panel does not fit {len(items)} panels at "
                          f"{width:g} in: use the shared colour bar, or size page "
                          f"({SIZES['page']} in)")  # fmt: skip
    values = [cell_pheromone(problem, res.pheromone, reduce, direction) for _, res in items]
    if normalise:
        values = [normalised(v) for v in values]
    where = {"in": "into", "out": "out of"}[direction]
    label = f"pheromone{' / panel max' if normalise else ''} ({reduce} {where} cell)"
    blocks = math.ceil(len(items) / per_row)
    bars = 0.75 if colorbar == "shared" else 0.3 * per_row
    narrow = width < _WIDE
    titles = [_title(name, res, sep="\n", narrow=narrow) for name, res in items]
    lines = max(t.count("\n") + 1 for t in titles)
    fig, axes = _map_figure(grid, 2 * blocks, per_row, size, lines, colorbar=bars,
                            titled_rows=blocks)  # fmt: skip
    for ax in axes.flat:
        ax.set_axis_off()
    top_all = max((np.nanmax(v) for v in values if np.isfinite(v).any()), default=1.0) or 1.0
    for k, ((_name, res), cells) in enumerate(zip(items, values, strict=True)):
        block, col = divmod(k, per_row)
        top, bottom = axes[2 * block, col], axes[2 * block + 1, col]
        top.set_axis_on()
        bottom.set_axis_on()
        draw_map(top, grid)
        draw_path(top, res.path)
        draw_endpoints(top, start, goal)
        top.set_title(titles[k], fontsize=STYLE["xtick.labelsize"])
        vmax = top_all if colorbar == "shared" else None
        image = draw_heat(bottom, cells, cmap=cmap, vmin=0.0, vmax=vmax)
        draw_map(bottom, grid, cells=False)
        draw_path(bottom, res.path, **_HEAT_PATH_STYLE)
        draw_endpoints(bottom, start, goal)
        if colorbar == "each":
            _colorbar(fig, image, bottom, label if col == per_row - 1 else "",
                      shrink=0.9, pad=0.02)  # fmt: skip
    _outer_labels(axes, len(items))
    if colorbar == "shared":
        heat_axes = [axes[2 * b + 1, c] for b in range(blocks) for c in range(per_row)
                     if b * per_row + c < len(items)]  # fmt: skip
        _colorbar(fig, image, heat_axes, label, shrink=0.9 if blocks == 1 else 0.6, pad=0.02)
    if title:
        fig.suptitle(title, wrap=True)
    return fig


def init_panel_title(name: str, letter: str) -> str:
    r"""A Fig. 3 panel's title: its letter and the paper's name, with ``"(approx.)"`` on a
    second line when acokit reconstructs the strategy (``"(d) IACO-SFLA\n(approx.)"``).

    Args:
        name: the strategy's plugin or variant name.
        letter: the panel's letter, ``"a"``, ``"b"``...

    Returns:
        The title, one or two lines.
    """
    shown = display_name(name).removesuffix(" (approx.)")
    return f"({letter}) {shown}" + ("\n(approx.)" if is_approximation(name) else "\n")


COINCIDE = 0.05
"""Two normalised panels of Fig. 3 "coincide" when no cell differs by more than this."""


def coinciding(panels: Sequence[np.ndarray], tolerance: float = COINCIDE) -> list[tuple[int, int, float]]:  # fmt: skip
    """Pairs of panels a reader cannot tell apart: ``(i, j, d)`` for every ``i < j`` whose
    largest difference ``d`` over the cells both define (free cells) is at most
    ``tolerance``, the panels normalised to [0, 1] (Fig. 3: IACO-SFLA's and ADPI's on the
    reconstruction of Instance 1 are 2.4% apart).

    Args:
        panels: ``(height, width)`` arrays, NaN on blocked cells.
        tolerance: the largest difference still called coinciding.

    Returns:
        The pairs, by ``i`` then ``j``.
    """
    out = []
    for i in range(len(panels)):
        for j in range(i + 1, len(panels)):
            a, b = np.asarray(panels[i], float), np.asarray(panels[j], float)
            both = np.isfinite(a) & np.isfinite(b)
            if a.shape == b.shape and both.any():
                d = float(np.max(np.abs(a[both] - b[both])))
                if d <= tolerance:
                    out.append((i, j, d))
    return out


def _coinciding_note(panels: Sequence[np.ndarray], names: Sequence[str], narrow: bool) -> str:
    """The note under Fig. 3 naming the panels that `coinciding` finds, or ""."""
    same = coinciding(panels)
    if not same:
        return ""
    letter = {k: f"({chr(97 + k)}) {display_name(names[k]).removesuffix(' (approx.)')}"
              for pair in same for k in pair[:2]}  # fmt: skip
    pairs = ";\n".join(f"{letter[i]} and {letter[j]}, at most {100 * d:.1f}% apart"
                       for i, j, d in same)  # fmt: skip
    return (
        f"Coinciding on this map (largest difference, of the maximum):"
        f"{chr(10) if narrow else ' '}{pairs}"
    )


@_styled
def initial_pheromone_figure(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    strategies: Sequence[str] | None = None,
    corner: str = "strict",
    reduce: str = "max",
    direction: str = "in",
    cmap: str = "viridis",
    size: str | float = "column",
    title: str | None = None,
) -> Figure:
    """The paper's Fig. 3: each strategy's initial pheromone per cell, normalised to [0, 1].

    A panel shows ``normalised(cell_pheromone(initial_pheromone(...)))``, titled
    ``"(a) constant"`` ... ``"(f) ADPI"``; a strategy acokit reconstructs rather than takes
    from a published rule is marked ``"(approx.)"``. One colour bar serves every panel. Panels
    that coincide on the map ([coinciding][acokit.figures.pheromone.coinciding]: no cell more than
    `COINCIDE` apart) are named in a note under the panels, with their largest difference.

    Args:
        grid: the map (Grid, map file or obstacle array).
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        strategies: plugins claiming ``initial_pheromone`` or variant names; by default the
            paper's six (`PAPER_INITS`, those installed) in the paper's order.
        corner: the diagonal-move rule.
        reduce: edge pheromone to cell value: ``"max"``, ``"sum"`` or ``"mean"``.
        direction: over moves ``"in"`` to the cell or ``"out"`` of it.
        cmap: a matplotlib colormap; the default, viridis, is perceptually uniform.
        size: ``"column"`` (3.5 in wide, as in the paper), ``"page"`` (7.16 in) or inches.
        title: a figure title (suptitle); none by default.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).

    Raises:
        ConfigError: no strategy to draw, or one that is not a known plugin or variant.
    """
    grid = load_grid(grid)
    problem = GridProblem(grid, start, goal, corner=corner)
    installed = set(catalogue().plugins)
    names = list(strategies) if strategies else [s for s in PAPER_INITS if s in installed]
    if not names:
        raise ConfigError("no initial-pheromone strategy to draw")
    n_cols = min(len(names), 3)
    n_rows = math.ceil(len(names) / n_cols)
    panels = [normalised(cell_pheromone(problem, initial_pheromone(grid, start, goal, name,
                                                                   corner=corner),
                                        reduce, direction)) for name in names]  # fmt: skip
    note = _coinciding_note(panels, names, figure_width(size) < _WIDE)
    note_height = (note.count("\n") + 1.5) * 1.25 * STYLE["xtick.labelsize"] / 72 if note else 0
    fig, axes = _map_figure(grid, n_rows, n_cols, size, 2, colorbar=0.55, extra=note_height)
    for ax in axes.flat[len(names) :]:
        ax.set_axis_off()
    for k, (name, values) in enumerate(zip(names, panels, strict=True)):
        ax = axes.flat[k]
        image = draw_heat(ax, values, cmap=cmap, vmin=0.0, vmax=1.0)
        draw_map(ax, grid, cells=False)
        draw_endpoints(ax, start, goal, scale=0.8)
        ax.set_title(init_panel_title(name, chr(97 + k)), fontsize=STYLE["xtick.labelsize"])
    _outer_labels(axes)
    for k in range(len(names), axes.size):  # an empty slot: its column's last panel is bottom
        above = axes.flat[k - n_cols]
        above.tick_params(labelbottom=True)
        above.set_xlabel(CELL_LABELS[0])
    _colorbar(fig, image, list(axes.flat), "initial pheromone / max", shrink=0.9, pad=0.02)
    if note:
        fig.supxlabel(note, fontsize=STYLE["xtick.labelsize"]).set_gid("coincide-note")
    if title:
        fig.suptitle(title, wrap=True)
    return fig
