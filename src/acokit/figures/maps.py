"""Maps and paths: the map with start and goal (Fig. 1), the best path over the walks of
one iteration, and a ROS map in metres with the robot's path.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.ticker import MaxNLocator

from acokit.errors import ConfigError
from acokit.figures.style import (
    _WIDE,
    CELL_LABELS,
    SIZES,
    STYLE,
    _check_cmap,
    _styled,
    figure_width,
)
from acokit.grid import Grid, GridProblem, astar
from acokit.grid.maps import Frame
from acokit.paper import display_name
from acokit.recording import WalkRecorder
from acokit.solving import Result, load_grid

_OBSTACLE_CMAP = ListedColormap(["#141414"])  # darker than viridis at 0 (L* 8 vs 16)


_PATH_STYLE: dict[str, Any] = {"color": "#D55E00", "linewidth": 1.5, "zorder": 5}


_HEAT_PATH_STYLE: dict[str, Any] = {"color": "white", "linewidth": 1.2, "zorder": 5,
                    "path_effects": [patheffects.Stroke(linewidth=2.4, foreground="black"),
                                     patheffects.Normal()]}  # fmt: skip


_WALK_STYLE: dict[str, Any] = {"color": "#0072B2", "linewidth": 0.6, "alpha": 0.35, "zorder": 3}


def _legend_style(style: dict[str, Any], **changes: Any) -> dict[str, Any]:
    """A line style for a legend handle: ``style`` with ``changes`` and no z-order."""
    return {**style, "zorder": None, **changes}


_HATCH_MAX_SIDE = 32  # beyond this, cells are too small for a hatch to read


def draw_map(ax: Axes, grid: Grid, hatch: bool | None = None, cells: bool = True) -> None:
    """Obstacles as dark, hatched cells (free cells transparent); cell (x, y) centred on (x, y).

    Args:
        ax: the axes to draw on.
        grid: the map.
        hatch: hatch the obstacles so they stay distinct from dark heat-map cells in
            greyscale; by default on maps up to 32 cells a side (on larger ones a cell is too
            small for a hatch to read).
        cells: thin grey lines between the cells, on maps up to 40 cells a side.
    """
    blocked = np.ma.masked_where(grid.free, np.ones(grid.free.shape))
    ax.imshow(blocked, cmap=_OBSTACLE_CMAP, vmin=0, vmax=1, interpolation="nearest",
              origin="upper", gid="obstacles", zorder=2)  # fmt: skip
    if hatch if hatch is not None else max(grid.width, grid.height) <= _HATCH_MAX_SIDE:
        _hatch_obstacles(ax, grid)
    ax.set_xlim(-0.5, grid.width - 0.5)
    ax.set_ylim(grid.height - 0.5, -0.5)
    ax.set_aspect("equal")
    if cells and max(grid.width, grid.height) <= 40:  # lines, not minor ticks: far cheaper
        ax.vlines(np.arange(0.5, grid.width - 1), -0.5, grid.height - 0.5, color="#cccccc",
                  linewidth=0.3, zorder=0.5, gid="cells")  # fmt: skip
        ax.hlines(np.arange(0.5, grid.height - 1), -0.5, grid.width - 0.5, color="#cccccc",
                  linewidth=0.3, zorder=0.5, gid="cells")  # fmt: skip
    ax.xaxis.set_major_locator(MaxNLocator(nbins=4, integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=4, integer=True))
    ax.set_xlabel(CELL_LABELS[0])
    ax.set_ylabel(CELL_LABELS[1])


def _hatch_obstacles(ax: Axes, grid: Grid) -> None:
    """One compound path of every blocked cell's square, hatched in light grey."""
    rows, cols = np.nonzero(~grid.free)
    if rows.size == 0:
        return
    corners = np.array([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5)])
    verts = (np.stack([cols, rows], axis=1)[:, None, :] + corners[None]).reshape(-1, 2)
    codes = np.tile([MplPath.MOVETO] + [MplPath.LINETO] * 3 + [MplPath.CLOSEPOLY], rows.size)
    ax.add_patch(PathPatch(MplPath(verts, codes), facecolor="none", edgecolor="#b0b0b0",
                           linewidth=0, hatch="/////", gid="obstacle-hatch", zorder=2.5))  # fmt: skip


def draw_path(ax: Axes, path: Any, gid: str = "best-path", **style: Any) -> None:
    """A path of ``(x, y)`` points as one line (x = column, y = row).

    Args:
        ax: the axes to draw on.
        path: ``(n, 2)`` points ``(x, y)``.
        gid: the line's SVG id.
        **style: matplotlib line properties, over the defaults.
    """
    xy = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if xy.size:
        ax.plot(xy[:, 0], xy[:, 1], gid=gid, **{**_PATH_STYLE, **style})


def draw_endpoints(ax: Axes, start: tuple[float, float], goal: tuple[float, float],
                   scale: float = 1.0) -> None:  # fmt: skip
    """Start as a green circle, goal as a gold star (black edges: shapes tell them apart in
    greyscale); ``scale`` multiplies the marker sizes.

    Args:
        ax: the axes to draw on.
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        scale: the marker size factor.
    """
    ax.plot([start[0]], [start[1]], "o", color="#009E73", markersize=6 * scale,
            markeredgecolor="k", markeredgewidth=0.6, gid="start", zorder=6,
            label="start")  # fmt: skip
    ax.plot([goal[0]], [goal[1]], "*", color="#F0E442", markersize=9 * scale,
            markeredgecolor="k", markeredgewidth=0.6, gid="goal", zorder=6,
            label="goal")  # fmt: skip


def draw_heat(ax: Axes, values: np.ndarray, cmap: str = "viridis", vmin: float | None = None,
              vmax: float | None = None) -> Any:  # fmt: skip
    """A ``(height, width)`` cell array as an image (NaN cells masked).

    Args:
        ax: the axes to draw on.
        values: ``(height, width)`` float64, NaN where nothing is drawn.
        cmap: a matplotlib colormap name.
        vmin: the colour scale's low end (default: the smallest value).
        vmax: the colour scale's high end (default: the largest value).

    Returns:
        The ``AxesImage``, for a colour bar.
    """
    image = ax.imshow(np.ma.masked_invalid(values), cmap=_check_cmap(cmap), vmin=vmin, vmax=vmax,
                      interpolation="nearest", origin="upper", gid="pheromone", zorder=1)  # fmt: skip
    return image


def _path_of(item: Result | Any) -> Any:
    return item.path if isinstance(item, Result) else item


def _title(name: str, res: Result, sep: str = ": ", narrow: bool = False) -> str:
    """A panel's title: the display name, the length and the turns; ``narrow`` (a panel under
    an inch wide) puts "(approx.)", the length and the turns on lines of their own."""
    shown = display_name(name)
    if narrow:
        shown = shown.replace(" (approx.)", "\n(approx.)")
        sep = "\n"
    if not res.success:
        return f"{shown}{sep}no path"
    turns = f"{res.turns} turns"
    return f"{shown}{sep}L = {res.length:.2f}{sep if narrow else ', '}{turns}"


def _map_figure(grid: Grid, n_rows: int, n_cols: int, size: str | float, title_lines: int,
                colorbar: float = 0.0, titled_rows: int | None = None,
                extra: float = 0.0) -> tuple[Figure, np.ndarray]:  # fmt: skip
    """A grid of map panels at the preset width; the height follows the map's aspect, the
    title lines of the titled rows (default all) and the colour bars' width (inches), so
    that constrained layout leaves no empty band."""
    width = figure_width(size)
    panel = (width - 0.4 - colorbar - 0.06 * (n_cols - 1)) / n_cols
    title = title_lines * STYLE["axes.titlesize"] * 1.25 / 72
    titled = n_rows if titled_rows is None else titled_rows
    height = n_rows * (panel * grid.height / grid.width + 0.05) + titled * title + 0.4 + extra
    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, np.atleast_2d(fig.subplots(n_rows, n_cols, squeeze=False))


@_styled
def path_figure(
    grid: Grid | str | Path | np.ndarray,
    result: Result | Any,
    start: tuple[int, int],
    goal: tuple[int, int],
    walks: Iterable[Any] | WalkRecorder | None = None,
    title: str | None = None,
    size: str | float = "column",
) -> Figure:
    """The map with the best path, start and goal; optionally every ant's walk.

    Args:
        grid: the map (Grid, map file or obstacle array).
        result: a `acokit.Result` or a path (sequence of ``(x, y)``).
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        walks: walks to draw under the path: a `WalkRecorder` or paths of ``(x, y)``.
        title: defaults to the variant's display name and the path's length.
        size: ``"column"`` (3.5 in wide), ``"page"`` (7.16 in) or a width in inches.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).
    """
    grid = load_grid(grid)
    width = figure_width(size)
    fig = Figure(figsize=(width, width * grid.height / grid.width + 0.55), layout="constrained")
    ax = fig.subplots()
    draw_map(ax, grid)
    shown = list(walks.paths if isinstance(walks, WalkRecorder) else walks or ())
    for walk in shown:
        draw_path(ax, walk, gid="walk", **_WALK_STYLE)
    draw_path(ax, _path_of(result))
    draw_endpoints(ax, start, goal, scale=1.3)
    if title is None and isinstance(result, Result):
        title = _title(result.variant, result)
    ax.set_title(title or "")
    name = display_name(result.variant) if isinstance(result, Result) else None
    path_label = f"best path ({name})" if name else "path"
    handles: list[Artist] = [mpl.lines.Line2D([], [], **_legend_style(_PATH_STYLE),
                                              label=path_label)]  # fmt: skip
    if shown:
        when = (f" of iteration {walks.iteration + 1}" if isinstance(walks, WalkRecorder)
                else "")  # fmt: skip
        handles.append(mpl.lines.Line2D([], [], **_legend_style(_WALK_STYLE, alpha=0.6),
                                        label=f"ants' walks{when}"))  # fmt: skip
    handles += ax.get_legend_handles_labels()[0]  # start, goal
    handles.append(_obstacle_handle())
    fig.legend(handles=handles, loc="outside lower center",
               ncols=3 if width < _WIDE else 5).set_gid("legend")  # fmt: skip
    return fig


def _obstacle_handle() -> Patch:
    return Patch(facecolor=_OBSTACLE_CMAP(0), edgecolor="#b0b0b0", hatch="/////",
                 linewidth=0, label="obstacle")  # fmt: skip


@_styled
def map_figure(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    title: str | None = None,
    size: str | float = "column",
) -> Figure:
    """The paper's Fig. 1: the map, obstacles dark and hatched on white free cells, with
    the cell grid; start and goal marked when given.

    Args:
        grid: the map (Grid, map file or obstacle array).
        start: the start ``(x, y)``, or None.
        goal: the goal ``(x, y)``, or None.
        title: defaults to the map's name and size in cells.
        size: ``"column"`` (3.5 in wide; the paper prints Fig. 1 at 0.6 of a column, 2.1 in),
            ``"page"`` (7.16 in) or a width in inches.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).

    Raises:
        ConfigError: a start or goal outside the map or on an obstacle.
    """
    grid = load_grid(grid)
    for what, point in (("start", start), ("goal", goal)):
        if point is not None:
            x, y = point
            if not (0 <= x < grid.width and 0 <= y < grid.height):
                raise ConfigError(f"{what} {x},{y} is outside the {grid.width}x{grid.height} map")
            if not grid.free[y, x]:
                raise ConfigError(f"{what} {x},{y} is an obstacle")
    width = figure_width(size)
    fig = Figure(figsize=(width, width * grid.height / grid.width + 0.55), layout="constrained")
    ax = fig.subplots()
    draw_map(ax, grid)
    if start is not None:
        ax.plot([start[0]], [start[1]], "o", color="#009E73", markersize=7.8, markeredgecolor="k",
                markeredgewidth=0.6, gid="start", zorder=6, label="start")  # fmt: skip
    if goal is not None:
        ax.plot([goal[0]], [goal[1]], "*", color="#F0E442", markersize=11.7, markeredgecolor="k",
                markeredgewidth=0.6, gid="goal", zorder=6, label="goal")  # fmt: skip
    ax.set_title(title if title is not None else
                 f"{grid.name or 'map'}: {grid.width} x {grid.height} cells, "
                 f"{int((~grid.free).sum())} blocked")  # fmt: skip
    free = Patch(facecolor="white", edgecolor="#808080", linewidth=0.5, label="free")
    blocked = [_obstacle_handle()] if (~grid.free).any() else []
    handles = [free, *blocked, *ax.get_legend_handles_labels()[0]]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles)).set_gid("legend")
    return fig


#: Colours of a robot map's cells: free, occupied, unknown (ROS's grey 205), inflated; the four
#: stay apart in greyscale (L* 100, 8, 82, 46).
ROBOT_MAP_COLOURS = {"free": "#ffffff", "occupied": "#141414", "unknown": "#cdcdcd",
                     "inflated": "#0072B2"}  # fmt: skip


def robot_map_image(grid: Grid) -> np.ndarray:
    """``(height, width, 3)`` RGB in [0, 1] of a map's cells by class (`ROBOT_MAP_COLOURS`),
    rows as the grid's (row 0 at the top)."""
    classes = np.zeros(grid.free.shape, dtype=np.int8)  # 0 free
    classes[grid.occupied()] = 1
    for k, mask in ((2, grid.unknown), (3, grid.inflated)):
        if mask is not None:
            classes[mask & ~grid.free] = k
    palette = np.array([mpl.colors.to_rgb(c) for c in ROBOT_MAP_COLOURS.values()])
    return palette[classes]


def _world_view(ax: Axes, grid: Grid, frame: Frame, margin: float) -> None:
    """Limits in metres: the cells of known occupancy, ``margin`` metres around them
    (``frame`` is ``grid.frame``, checked present by the caller)."""
    res, (ox, oy) = frame.resolution, frame.origin
    known = ~grid.unknown if grid.unknown is not None else np.ones_like(grid.free)
    rows, cols = np.nonzero(known)
    if rows.size == 0:
        rows, cols = np.array([0, grid.height - 1]), np.array([0, grid.width - 1])
    ax.set_xlim(ox + cols.min() * res - margin, ox + (cols.max() + 1) * res + margin)
    ax.set_ylim(oy + (grid.height - rows.max() - 1) * res - margin,
                oy + (grid.height - rows.min()) * res + margin)  # fmt: skip
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


@_styled
def robot_map_figure(
    grid: Grid | str | Path,
    result: Result,
    start: tuple[float, float],
    goal: tuple[float, float],
    inflate: float = 0.0,
    unknown: str = "blocked",
    optimal: bool = True,
    size: str | float = "page",
    margin: float = 0.25,
) -> Figure:
    """A robot's map in metres (a ROS map_server map): (a) the map as read, free, occupied and
    unknown cells; (b) the map planned on, obstacles inflated by ``inflate`` metres and unknown
    cells ``unknown``; (c) the result's path (``result.path_m``) on it, with the exact optimum
    (``A*``) dashed when ``optimal``. Axes are world x and y in metres, y up; ``start`` and ``goal``
    are world points. The view keeps the cells of known occupancy and ``margin`` metres.
    ``size`` is ``"page"`` or 5 in or more: three panels do not fit a column (refused).

    Args:
        grid: the map with a resolution (a [`Grid`][acokit.Grid] or a map_server YAML file).
        result: a result of [`solve`][acokit.solving.solve] on that map (its ``path_m``).
        start: the start, world ``(x, y)`` in metres.
        goal: the goal, world ``(x, y)`` in metres.
        inflate: the robot's radius in metres.
        unknown: ``"blocked"`` or ``"free"``: what unknown cells become in panel (b).
        optimal: draw the exact optimum dashed in panel (c).
        size: ``"page"`` (7.16 in) or a width in inches, at least 5.
        margin: metres of view kept around the known cells.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).

    Raises:
        ConfigError: the map has no resolution or the result was not solved on one, or
            ``size`` is narrower than 5 in.
    """
    grid = load_grid(grid)
    if grid.frame is None or result.path_m is None:
        raise ConfigError(f"robot_map_figure needs a map with a resolution and a result "
                          f"solved on it: map '{grid.name}'")  # fmt: skip
    res = grid.frame.resolution
    planned = grid.for_robot(inflate / res, unknown)
    width = figure_width(size)
    if width < _WIDE:
        raise ConfigError(f"the robot map figure's three panels need a page's width: size "
                          f"page ({SIZES['page']} in) or {_WIDE:g} in or more, not {width:g} in")  # fmt: skip
    fig = Figure(figsize=(width, width / 3 + 0.75), layout="constrained")
    axes = fig.subplots(1, 3, sharex=True, sharey=True)
    extent = (grid.frame.origin[0], grid.frame.origin[0] + grid.width * res,
              grid.frame.origin[1], grid.frame.origin[1] + grid.height * res)  # fmt: skip
    for ax, shown in zip(axes, (grid, planned, planned), strict=True):
        ax.imshow(robot_map_image(shown), extent=extent, origin="upper",
                  interpolation="nearest", gid="robot-map", zorder=1)  # fmt: skip
        _world_view(ax, grid, grid.frame, margin)
    for ax in axes[1:]:
        ax.set_ylabel("")
        ax.tick_params(labelleft=False)
    if optimal:
        cells = [grid.to_cell(start), grid.to_cell(goal)]
        _, route = astar(GridProblem(planned, cells[0], cells[1]))
        if route is not None:
            draw_path(axes[2], planned.to_world(np.stack([route % grid.width,
                                                          route // grid.width], axis=1)),
                      gid="optimal-path", color="black", linewidth=0.8,
                      linestyle=(0, (3, 1.5)), zorder=4)  # fmt: skip
    draw_path(axes[2], result.path_m)
    draw_endpoints(axes[2], start, goal)
    axes[0].set_title(f"(a) {grid.name} as read\n{res:g} m per cell")
    axes[1].set_title(f"(b) planned on: inflated by {inflate:g} m\nunknown cells {unknown}")
    axes[2].set_title(_robot_title(result))
    present = {"unknown": grid.unknown is not None, "inflated": planned.inflated is not None}
    names = [n for n in ROBOT_MAP_COLOURS if present.get(n, True)]
    handles: list[Artist] = [Patch(facecolor=ROBOT_MAP_COLOURS[n], edgecolor="#808080",
                                   linewidth=0.4, label=n) for n in names]  # fmt: skip
    handles += axes[2].get_legend_handles_labels()[0]
    if optimal:
        handles.append(mpl.lines.Line2D([], [], color="black", linewidth=0.8,
                                        linestyle=(0, (3, 1.5)), label="optimum (A*)"))  # fmt: skip
    handles.append(mpl.lines.Line2D([], [], **_legend_style(_PATH_STYLE),
                                    label=display_name(result.variant)))  # fmt: skip
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles))
    return fig


def _robot_title(r: Result) -> str:
    if not r.success:
        return f"(c) {display_name(r.variant)}: no path\n{r.reason}"
    gap = "" if r.gap is None else f"\noptimum {r.optimum_m:.2f} m, gap {100 * r.gap:+.1f}%"
    return f"(c) {display_name(r.variant)}: {r.length_m:.2f} m, {r.turns} turns{gap}"
