"""Figures of acokit runs: the PFACO paper's Fig. 2, 3 and 4, paths and ablation charts.

Every figure function returns a `matplotlib.figure.Figure` built without pyplot (no global
state, no display needed); [save][acokit.plotting.save] writes it as PNG, SVG or PDF by the
file's suffix. Coordinates follow the grid convention: a point is ``(x, y)`` = (column, row),
row 0 at the top, so a plotted line's x data are columns and its y data rows.

The defaults are those of a journal figure: a width preset (`size="column"`, 3.5 in, or
`size="page"`, 7.16 in, the IEEE one- and two-column widths; see `SIZES`) with 7-8 pt fonts,
the perceptually uniform colormap `viridis`, obstacles drawn dark *and hatched* so that they
stay distinct from any pheromone value in greyscale, the paper's algorithm names in titles
([display_name][acokit.plotting.display_name]), and line styles as well as colours telling
lines apart.

Pheromone lives on directed edges ``(node, slot)``; a heat map needs one value per cell.
[cell_pheromone][acokit.plotting.cell_pheromone] defines that reduction: by default a cell's
value is the **largest pheromone on any legal move into the cell** (``reduce="max",
direction="in"``); ``"sum"`` and ``"mean"``, and moves ``"out"`` of the cell, are options.
Blocked cells are NaN.

Artists carry a ``gid`` so tests and scripts can find them: ``"obstacles"`` (image) and
``"obstacle-hatch"``, ``"pheromone"`` (heat-map image), ``"colorbar"`` (colour-bar axes),
``"best-path"``, ``"walk"`` (one per ant), ``"start"``, ``"goal"``, ``"optimum"``,
``"band:FIELD:NAME"`` (a convergence band).
"""

from __future__ import annotations

import functools
import io
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.ticker import MaxNLocator

from acokit.catalogue import catalogue
from acokit.colony import Colony
from acokit.errors import ConfigError
from acokit.grid import Grid, GridProblem
from acokit.limits import read_file
from acokit.progress import IterationProgress
from acokit.solving import Result, load_grid, resolve_variant, solve
from acokit.walks import Walks

FORMATS = ("png", "svg", "pdf")
REDUCTIONS = ("max", "sum", "mean")
DIRECTIONS = ("in", "out")
#: The PFACO components an ablation switches, each by the plugin that implements it.
COMPONENTS = ("adpi", "psprs", "ltos")
#: Paper order of Fig. 2's algorithms; the ones installed are the default of the CLI.
PAPER_VARIANTS = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")
#: Paper order of Fig. 3's initialisations, panels (a) constant ... (f) ADPI.
PAPER_INITS = ("uniform-init", "inverse-distance-init", "ncaaco-init", "iaco-sfla-init",
               "msaaco-init", "adpi")  # fmt: skip
#: Display names: the names the PFACO paper prints in its figures and tables (Table I/II,
#: the text of Fig. 2), and the usual short names of the other algorithms.
ALGORITHM_NAMES = {
    "as": "AS", "eas": "EliteACO", "mmas": "MMACO", "ncaaco": "NCAACO", "ihmaco": "IHMACO",
    "pfaco": "PFACO", "acs": "ACS", "asrank": "ASrank", "bwas": "BWAS", "pfaco-large": "PFACO-large",
    "acs-2opt": "ACS + 2-opt", "mmas-2opt": "MMAS + 2-opt", "as-2opt": "AS + 2-opt",
    "uniform-init": "constant", "inverse-distance-init": "inverse distance",
    "ncaaco-init": "NCAACO", "iaco-sfla-init": "IACO-SFLA", "msaaco-init": "MsAACO",
    "ihmaco-init": "IHMACO", "adpi": "ADPI", "psprs": "PSPRS", "ltos": "LTOS",
}  # fmt: skip
#: Strategies acokit reconstructs from the paper's words although their plugin's source does
#: not start with "approximation": Fig. 3(b)'s formula is read from its description.
RECONSTRUCTED = frozenset({"inverse-distance-init"})
#: Figure widths in inches: one column and two columns of a journal page (IEEE).
SIZES = {"column": 3.5, "page": 7.16}
#: Confidence level of the ablation chart's intervals.
CONFIDENCE = 0.95
#: matplotlib's perceptually uniform sequential colormaps; heat maps use the first.
UNIFORM_CMAPS = ("viridis", "cividis", "plasma", "inferno", "magma")
#: Font sizes (pt) and line widths of every figure: readable when printed at `SIZES`.
STYLE = {
    "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "figure.titlesize": 8,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 7,
    "axes.linewidth": 0.6, "lines.linewidth": 1.2, "patch.linewidth": 0.6,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6,
    "xtick.major.size": 2.5, "ytick.major.size": 2.5, "legend.frameon": False,
    "figure.constrained_layout.h_pad": 0.02, "figure.constrained_layout.w_pad": 0.02,
}  # fmt: skip
#: How text is written into a file, applied by [save][acokit.plotting.save]: TrueType (Type 42)
#: fonts embedded in PDF and PostScript (publishers' checks, IEEE PDF eXpress among them,
#: reject the Type 3 fonts matplotlib embeds by default) and SVG text kept as text, not paths.
TEXT_OUTPUT = {"pdf.fonttype": 42, "ps.fonttype": 42, "svg.fonttype": "none"}
#: Okabe & Ito's colour-blind-safe palette, paired with line styles and markers so that
#: lines stay apart in greyscale and where they coincide.
LINE_STYLES = (
    ("#0072B2", "-", "o"), ("#D55E00", "--", "s"), ("#009E73", "-.", "^"),
    ("#CC79A7", ":", "D"), ("#E69F00", (0, (5, 1, 1, 1, 1, 1)), "v"),
    ("#56B4E9", (0, (1, 1)), "P"), ("#000000", (0, (3, 1)), "X"),
    ("#888888", (0, (6, 2)), "*"),
)  # fmt: skip



def line_style(k: int) -> tuple[str, Any, str]:
    """Line ``k``'s ``(colour, dashes, marker)``: `LINE_STYLES` in turn; past its end the
    dash pattern and the marker shift against the colour, so that up to 64 lines differ in
    their colour and dash pattern together (lines 0 and 8: one colour, other dashes).

    Args:
        k: the line's index, from 0.

    Returns:
        A colour, a matplotlib dash pattern and a marker.
    """
    n = len(LINE_STYLES)
    color = LINE_STYLES[k % n][0]
    _, dashes, marker = LINE_STYLES[(k + k // n) % n]
    return color, dashes, marker


_OBSTACLE_CMAP = ListedColormap(["#141414"])  # darker than viridis at 0 (L* 8 vs 16)
_PATH_STYLE = {"color": "#D55E00", "linewidth": 1.5, "zorder": 5}
_HEAT_PATH_STYLE = {"color": "white", "linewidth": 1.2, "zorder": 5,
                    "path_effects": [patheffects.Stroke(linewidth=2.4, foreground="black"),
                                     patheffects.Normal()]}  # fmt: skip
_WALK_STYLE = {"color": "#0072B2", "linewidth": 0.6, "alpha": 0.35, "zorder": 3}
_HATCH_MAX_SIDE = 32  # beyond this, cells are too small for a hatch to read
#: Axis labels of a map: x = column, y = row, in cells (a cell is the unit of length).
CELL_LABELS = ("x (cells)", "y (cells)")
_WIDE = 5.0  # inches: narrower figures (a column) stack or wrap their panels
_NARROW_PANELS = 3  # Fig. 2's variants per row in a narrow figure

Progress = Callable[[str], None]


# --------------------------------------------------------------------------- names and sizes


def display_name(name: str) -> str:
    """The name a figure prints for a variant or strategy: the paper's (`ALGORITHM_NAMES`),
    ``"PFACO w/o ADPI"`` for an ablation ``pfaco-no-adpi``, marked ``"(approx.)"`` when acokit
    reconstructs it (a variant flagged `approximation`, a plugin whose source says so).

    Args:
        name: a variant or plugin name; an unknown name is returned unchanged.

    Returns:
        The display name, e.g. ``"EliteACO"`` for ``"eas"``, ``"NCAACO (approx.)"``.
    """
    shown = ALGORITHM_NAMES.get(name)
    if shown is None and name.startswith("pfaco-no-"):
        parts = name.removeprefix("pfaco-no-").replace("-no-", "-").split("-")
        shown = "PFACO w/o " + ", ".join(p.upper() for p in parts)
    shown = shown or name
    return f"{shown} (approx.)" if is_approximation(name) else shown


def is_approximation(name: str) -> bool:
    """Whether acokit's version of a variant or plugin is a reconstruction, not the published
    rule: its variant is flagged `approximation`, its plugin's source starts with
    "approximation", or it is in `RECONSTRUCTED`.

    Args:
        name: a variant or plugin name.

    Returns:
        True for a reconstruction.
    """
    reg = catalogue()
    if name in RECONSTRUCTED:
        return True
    if name in reg.variants:
        return bool(reg.variants[name].approximation)
    if name in reg.plugins:
        return reg.plugin_class(name).source.lower().startswith("approximation")
    return False


def figure_width(size: str | float) -> float:
    """The width in inches of a size preset (`SIZES`: ``"column"``, ``"page"``) or a number.

    Args:
        size: ``"column"`` (3.5 in), ``"page"`` (7.16 in) or inches in [1, 30].

    Returns:
        The width in inches.

    Raises:
        ConfigError: an unknown preset, or a width outside [1, 30].
    """
    if isinstance(size, str):
        if size not in SIZES:
            raise ConfigError(f"'size' must be one of {', '.join(SIZES)} or a width in "
                              f"inches: {size!r}")  # fmt: skip
        return SIZES[size]
    number = isinstance(size, int | float) and not isinstance(size, bool)
    if not (number and math.isfinite(size) and 1.0 <= size <= 30.0):
        raise ConfigError(f"'size' must be one of {', '.join(SIZES)} or a width in inches "
                          f"in [1, 30]: {size!r}")  # fmt: skip
    return float(size)


def _styled(build: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build a figure under `STYLE`; ticks are made lazily, so their sizes are set here too."""

    @functools.wraps(build)
    def styled(*args: Any, **kwargs: Any) -> Figure:
        with mpl.rc_context(STYLE):
            fig = build(*args, **kwargs)
            for ax in fig.axes:
                ax.tick_params(labelsize=STYLE["xtick.labelsize"], width=STYLE["axes.linewidth"],
                               length=STYLE["xtick.major.size"])  # fmt: skip
        return fig

    return styled


def _check_cmap(cmap: str) -> str:
    if cmap not in mpl.colormaps:
        raise ConfigError(f"'cmap' must be a matplotlib colormap, e.g. viridis: {cmap!r}")
    return cmap


# --------------------------------------------------------------------------- data reductions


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


def initial_pheromone(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    strategy: str,
    corner: str = "strict",
    seed: int = 0,
) -> np.ndarray:
    """The ``(n_nodes, n_slots)`` pheromone a strategy gives before the first iteration.

    Args:
        grid: the map (Grid, map file or obstacle array).
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        strategy: a plugin claiming ``initial_pheromone`` (inserted into ``pfaco`` in place
            of ADPI) or a variant name (its whole composition is initialised).
        corner: the diagonal-move rule.
        seed: the colony's seed (a strategy may draw random numbers).

    Returns:
        ``(n_nodes, n_slots)`` float64, the colony's pheromone right after ``initialize``.

    Raises:
        ConfigError: ``strategy`` is a plugin that does not claim ``initial_pheromone``, or
            no known plugin or variant.
    """
    problem = GridProblem(load_grid(grid), start, goal, corner=corner)
    reg = catalogue()
    if strategy in reg.plugins:
        if "initial_pheromone" not in reg.plugin_class(strategy).claims:
            raise ConfigError(f"plugin '{strategy}' does not claim role 'initial_pheromone'")
        variant = reg.get_variant("pfaco").with_plugin(strategy)
    else:
        variant = resolve_variant(strategy)
    colony = Colony.build(problem, variant, 1, 1, seed)
    colony.initialize()
    return colony.tau


def init_strategies() -> list[str]:
    """Installed plugins that claim ``initial_pheromone``: the paper's Fig. 3 order
    (`PAPER_INITS`, ADPI last), any others before ADPI.

    Returns:
        Plugin names, in the order Fig. 3 draws them.
    """
    names = sorted(n for n, i in catalogue().plugins.items() if "initial_pheromone" in i.cls.claims)
    first = [n for n in PAPER_INITS[:-1] if n in names]
    last = [n for n in PAPER_INITS[-1:] if n in names]
    return first + [n for n in names if n not in first + last] + last


# --------------------------------------------------------------------------- runs for figures


class WalkRecorder:
    """``on_iteration`` callback keeping every ant's walk of one iteration (0-based).

    Args:
        iteration: the iteration to keep, from 0.

    Attributes:
        paths (list[numpy.ndarray]): one ``(n_k, 2)`` array of ``(x, y)`` per ant, after
            post-walk refinement.
        success (list[bool]): whether each walk reached the goal.

    Raises:
        ConfigError: ``iteration`` is negative.

    Examples:
        Keep the walks of the first iteration, then draw them under the best path:

        ```python
        import acokit
        from acokit.plotting import WalkRecorder, path_figure

        grid = "examples/maps/instance1.map"
        rec = WalkRecorder(iteration=0)
        r = acokit.solve(grid, (0, 0), (9, 9), on_iteration=rec)
        print(len(rec.paths), rec.paths[0][:2])  # (n_k, 2) arrays of (x, y)
        fig = path_figure(grid, r, (0, 0), (9, 9), walks=rec)
        ```
    """

    def __init__(self, iteration: int) -> None:
        if iteration < 0:
            raise ConfigError(f"'iteration' must be >= 0: {iteration!r}")
        self.iteration = iteration
        self.paths: list[np.ndarray] = []
        self.success: list[bool] = []

    def __call__(self, colony: Colony, walks: Walks) -> None:
        if colony.iteration != self.iteration:
            return
        width = colony.problem.width
        for k in range(walks.routes.shape[0]):
            route = walks.routes[k, : walks.sizes[k]].astype(np.int64)
            self.paths.append(np.stack([route % width, route // width], axis=1))
            self.success.append(bool(walks.success[k]))


def chain(*callbacks: Callable[[Colony, Walks], None] | None) -> Callable[[Colony, Walks], None]:
    """One ``on_iteration`` callback calling each given one (None entries are skipped).

    Args:
        *callbacks: ``f(colony, walks)`` callbacks, or None.

    Returns:
        A callback calling them in the order given.
    """
    active = [c for c in callbacks if c is not None]

    def call(colony: Colony, walks: Walks) -> None:
        for c in active:
            c(colony, walks)

    return call


def run_variants(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    variants: Sequence[str],
    ants: int = 30,
    iterations: int = 20,
    seed: int = 0,
    repetitions: int = 1,
    corner: str = "strict",
    progress: Progress | None = None,
) -> dict[str, list[Result]]:
    """Solve one instance with each variant, ``repetitions`` times (seeds ``seed + r``).

    Args:
        grid: the map (Grid, map file or obstacle array).
        start: the start ``(x, y)``.
        goal: the goal ``(x, y)``.
        variants: variant names or TOML files.
        ants: ants per iteration (M).
        iterations: iterations (K).
        seed: the first repetition's seed.
        repetitions: runs per variant.
        corner: the diagonal-move rule.
        progress: receives (e.g. ``print``) one line per finished run, and a line every few
            seconds during a long run (`IterationProgress`).

    Returns:
        ``{variant: [Result, ...]}`` in the order given.

    Raises:
        ConfigError: ``repetitions`` is not a whole number >= 1, or a run option is refused.
    """
    if repetitions < 1:
        raise ConfigError(f"'repetitions' must be a whole number >= 1: {repetitions!r}")
    grid = load_grid(grid)
    out: dict[str, list[Result]] = {}
    total, done = len(variants) * repetitions, 0
    for name in variants:
        out[name] = []
        for r in range(repetitions):
            label = f"{name} seed {seed + r}"
            ticker = None if progress is None else IterationProgress(progress, label)
            res = solve(grid, start, goal, name, ants, iterations, seed + r, corner=corner,
                        on_iteration=ticker)  # fmt: skip
            out[name].append(res)
            done += 1
            if progress is not None:
                length = f"{res.length:.3f}" if res.success else "no path"
                progress(f"[{done}/{total}] {name} seed {seed + r}: {length} ({res.time_s:.2f} s)")
    return out


# --------------------------------------------------------------------------- drawing pieces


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


def draw_endpoints(ax: Axes, start: tuple[int, int], goal: tuple[int, int],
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


def _colorbar(fig: Figure, image: Any, axes: Any, label: str, **kwargs: Any) -> Any:
    bar = fig.colorbar(image, ax=axes, label=label, **kwargs)
    bar.ax.set_gid("colorbar")
    bar.outline.set_linewidth(STYLE["axes.linewidth"])
    return bar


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


def _outer_labels(axes: np.ndarray, panels: int | None = None) -> None:
    """Tick labels and axis labels only on the left column and the lowest panel of each
    column; with ``panels`` (Fig. 2's variants, two rows each, filled row by row) a column
    whose last block is empty keeps its labels on the block above."""
    n_rows, n_cols = axes.shape
    for (r, c), ax in np.ndenumerate(axes):
        lowest = n_rows - 1
        if panels is not None:  # rows come in pairs: path, pheromone
            lowest = 2 * ((panels - 1 - c) // n_cols) + 1 if c < panels else -1
        if r < lowest:
            ax.tick_params(labelbottom=False)
            ax.set_xlabel("")
        if c > 0:
            ax.tick_params(labelleft=False)
            ax.set_ylabel("")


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


# --------------------------------------------------------------------------- figures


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
    handles = [mpl.lines.Line2D([], [], **{**_PATH_STYLE, "zorder": None},
                                label=f"best path ({name})" if name else "path")]  # fmt: skip
    if shown:
        when = (f" of iteration {walks.iteration + 1}" if isinstance(walks, WalkRecorder)
                else "")  # fmt: skip
        handles.append(mpl.lines.Line2D([], [], **{**_WALK_STYLE, "zorder": None, "alpha": 0.6},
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


def _world_view(ax: Axes, grid: Grid, margin: float) -> None:
    """Limits in metres: the cells of known occupancy, ``margin`` metres around them."""
    res, (ox, oy) = grid.frame.resolution, grid.frame.origin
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
    from acokit.grid import astar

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
        _world_view(ax, grid, margin)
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
    shown = {"unknown": grid.unknown is not None, "inflated": planned.inflated is not None}
    names = [n for n in ROBOT_MAP_COLOURS if shown.get(n, True)]
    handles = [Patch(facecolor=ROBOT_MAP_COLOURS[n], edgecolor="#808080", linewidth=0.4, label=n)
               for n in names]  # fmt: skip
    handles += axes[2].get_legend_handles_labels()[0]
    if optimal:
        handles.append(mpl.lines.Line2D([], [], color="black", linewidth=0.8,
                                        linestyle=(0, (3, 1.5)), label="optimum (A*)"))  # fmt: skip
    handles.append(mpl.lines.Line2D([], [], **{**_PATH_STYLE, "zorder": None},
                                    label=display_name(result.variant)))  # fmt: skip
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles))
    return fig


def _robot_title(r: Result) -> str:
    if not r.success:
        return f"(c) {display_name(r.variant)}: no path\n{r.reason}"
    gap = "" if r.gap is None else f"\noptimum {r.optimum_m:.2f} m, gap {100 * r.gap:+.1f}%"
    return f"(c) {display_name(r.variant)}: {r.length_m:.2f} m, {r.turns} turns{gap}"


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

    The heat map of a panel is [cell_pheromone][acokit.plotting.cell_pheromone] of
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
    items = list(results.items()) if isinstance(results, Mapping) else [
        (r.variant, r) for r in results
    ]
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
            [run_variants][acokit.plotting.run_variants]), or experiment results (a DataFrame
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
        frame = load_results(runs)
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


def convergence_stats(results: Sequence[Result], field: str = "history_best",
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


#: Two normalised panels of Fig. 3 "coincide" when no cell differs by more than this.
COINCIDE = 0.05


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
    return (f"Coinciding on this map (largest difference, of the maximum):"
            f"{chr(10) if narrow else ' '}{pairs}")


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
    that coincide on the map ([coinciding][acokit.plotting.coinciding]: no cell more than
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
    from acokit.tsp import load_problem, read_tour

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
                **{**_PATH_STYLE, "linewidth": 1.1})  # fmt: skip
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


# --------------------------------------------------------------------------- ablation


def components_of(variant: str) -> dict[str, bool]:
    """Which of ADPI, PSPRS, LTOS a variant uses: from its plugins when it is registered,
    else from its name (``pfaco`` minus each ``-no-X``; another name lists what it has).

    Args:
        variant: a variant name.

    Returns:
        ``{"adpi": bool, "psprs": bool, "ltos": bool}``.
    """
    reg = catalogue()
    if variant in reg.variants:
        names = set(reg.variants[variant].names())
        return {c: c in names for c in COMPONENTS}
    tokens = variant.lower().replace("+", "-").split("-")
    if tokens and tokens[0] == "pfaco":  # pfaco-no-adpi-no-ltos or pfaco-no-adpi-ltos
        off = set(tokens[tokens.index("no") :]) if "no" in tokens else set()
        return {c: c not in off for c in COMPONENTS}
    return {c: c in tokens for c in COMPONENTS}


def ablation_table(results: Any, budget: str | None = None, dataset: str | None = None,
                   confidence: float = CONFIDENCE) -> Any:  # fmt: skip
    """Per variant: components on/off; mean, SD and confidence interval of the gap (%) and
    of the time (s); success rate (%).

    The interval is Student's t interval of the mean, ``mean -+ t(1 - a/2, n - 1) s / sqrt(n)``
    with the sample SD ``s`` (ddof 1) over the variant's ``n`` runs (successful runs for
    the gap); NaN when ``n < 2``.

    Args:
        results: a pandas DataFrame with at least ``variant``, ``gap``, ``time_s`` (and
            optionally ``success``, and boolean ``adpi``/``psprs``/``ltos`` columns that then
            override [components_of][acokit.plotting.components_of]), one row per run; or
            anything [load_results][acokit.plotting.load_results] reads.
        budget: keep only the runs of this budget (``"30-20"``: ants-iterations).
        dataset: keep only the runs of this dataset.
        confidence: the intervals' confidence level, in (0, 1).

    Returns:
        A DataFrame indexed by variant, sorted by mean gap (best first), with columns
            ``gap_mean``, ``gap_sd`` (population SD), ``gap_ci_low``, ``gap_ci_high``,
            ``gap_n``, the same for ``time``, ``success_rate``, ``runs`` and the components.

    Raises:
        ConfigError: ``confidence`` is not in (0, 1), the results lack a needed column, or no
            run has the ``budget`` or ``dataset`` asked for.
    """
    import pandas as pd

    if not 0 < confidence < 1:
        raise ConfigError(f"'confidence' must be in (0, 1): {confidence!r}")
    df = _ablation_runs(load_results(results), budget, dataset)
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
    for c in COMPONENTS:
        if c in df.columns:
            table[c] = grouped[c].first().astype(bool)
        else:
            table[c] = [components_of(str(v))[c] for v in table.index]
    table.attrs.update(_ablation_scope(df, confidence))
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
    from scipy import stats

    n = np.asarray(n, dtype=np.float64)
    dof = np.where(n >= 2, n - 1, np.nan)
    half = stats.t.ppf(0.5 + confidence / 2, dof) * np.asarray(sd, dtype=np.float64) / np.sqrt(n)
    return mean - half, mean + half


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


def load_results(results: Any) -> Any:
    """A results DataFrame from a DataFrame, a CSV file, or an experiment results store.

    Args:
        results: a DataFrame, a ``.csv`` path, or another path, which is handed to
            ``acokit.experiments`` (when installed) to read as a results store.

    Returns:
        The runs as a pandas DataFrame, one row per run.

    Raises:
        ConfigError: a missing or unreadable file, or something that is none of those.
    """
    import pandas as pd

    if isinstance(results, pd.DataFrame):
        return results
    if isinstance(results, str | Path):
        path = Path(results)
        if not path.exists():
            raise ConfigError(f"results file not found: {path}")
        if path.suffix.lower() == ".csv":
            return _read_csv(path)
        return _experiment_results(path)
    frame = getattr(results, "to_frame", None) or getattr(results, "dataframe", None)
    if callable(frame):
        return frame()
    raise ConfigError(f"results must be a DataFrame, a CSV file or a results store: {results!r}")


def _read_csv(path: Path) -> Any:
    """A runs CSV, or one line saying why it cannot be read."""
    import pandas as pd

    try:
        return pd.read_csv(io.BytesIO(read_file(path, "results", ConfigError)))
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        reason = next((line for line in str(exc).splitlines() if line.strip()), type(exc).__name__)
        raise ConfigError(f"runs CSV {path} cannot be read: {reason}") from None


def _experiment_results(path: Path) -> Any:
    try:
        from acokit import experiments  # type: ignore[attr-defined]
    except ImportError:
        raise ConfigError(f"cannot read {path}: not a .csv file, and acokit.experiments "
                          "is not available to read a results store") from None  # fmt: skip
    for name in ("load_results", "read_results", "results_frame"):
        reader = getattr(experiments, name, None)
        if callable(reader):
            return reader(path)
    store = getattr(experiments, "ResultsStore", None) or getattr(experiments, "Store", None)
    if store is not None:
        opened = store.open(path) if hasattr(store, "open") else store(path)
        for name in ("to_frame", "dataframe", "frame", "results"):
            method = getattr(opened, name, None)
            if callable(method):
                return method()
    raise ConfigError(f"cannot read {path}: acokit.experiments has no results reader")


@_styled
def ablation_figure(results: Any, title: str | None = None, budget: str | None = None,
                    dataset: str | None = None, confidence: float = CONFIDENCE,
                    size: str | float = "page") -> Figure:  # fmt: skip
    """Each PFACO component on/off (left) against the mean gap to the optimum (%) and the
    mean time per run (s, or ms when every run is short), with confidence intervals of the
    means; rows sorted by gap, best at the top. At a column's width the components' panel is
    left out: each row's name says what it lacks ("PFACO w/o ADPI, LTOS").

    The title names the dataset, the budget (ants-iterations), the runs per variant ``n``
    and the interval (Student's t, see [ablation_table][acokit.plotting.ablation_table]).
    An interval's lower end is drawn clipped at 0 (gaps and times are not negative).

    Args:
        results: the runs, as for [ablation_table][acokit.plotting.ablation_table].
        title: replaces the default title (the scope of the runs).
        budget: keep only the runs of this budget (``"30-20"``).
        dataset: keep only the runs of this dataset.
        confidence: the intervals' level.
        size: ``"page"`` (7.16 in wide), ``"column"`` (3.5 in) or a width in inches.

    Returns:
        The figure (save it with `save`, or ``fig.savefig``).
    """
    table = ablation_table(results, budget=budget, dataset=dataset, confidence=confidence)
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
        for j, comp in enumerate(COMPONENTS):
            on = table[comp].to_numpy(bool)
            grid_ax.scatter(np.full(on.sum(), j), y[on], s=22, color="#222222", gid=f"on:{comp}")
            grid_ax.scatter(np.full((~on).sum(), j), y[~on], s=22, facecolor="white",
                            edgecolor="#777777", linewidth=0.6, gid=f"off:{comp}")  # fmt: skip
        grid_ax.set_xticks(range(len(COMPONENTS)), [c.upper() for c in COMPONENTS])
        grid_ax.set_xlim(-0.6, len(COMPONENTS) - 0.4)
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


# --------------------------------------------------------------------------- output


def save(fig: Figure, path: str | Path, dpi: int = 300,
         inputs: Iterable[str | Path] = ()) -> Path:  # fmt: skip
    """Write ``fig`` as PNG, SVG or PDF, chosen by the suffix, by `acokit.outputs`' rule:
    never over one of ``inputs``, a store or anything but a regular file, atomically, through
    a symlink; the folder must exist. Fonts are embedded as TrueType (Type 42) in a PDF and
    SVG text stays text (`TEXT_OUTPUT`), as publishers require.

    Args:
        fig: the figure.
        path: the file; its suffix (``.png``, ``.svg``, ``.pdf``) picks the format.
        dpi: resolution of a PNG (300, a journal's usual minimum for raster figures).
        inputs: the files the figure was drawn from.

    Returns:
        The path written.

    Raises:
        ConfigError: an unknown suffix, or a text of the figure that is bad mathtext.
        acokit.outputs.OutputError: the file may not or cannot be written.
    """
    from acokit.outputs import replace_output

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ConfigError(
            f"figure file must end in {', '.join('.' + f for f in FORMATS)}: {str(path)!r}"
        )
    try:
        with mpl.rc_context(TEXT_OUTPUT):  # read when the file is written, not when drawn
            replace_output(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi), inputs)
    except ValueError as exc:
        if not _from_mathtext(exc):
            raise
        raise ConfigError(f"cannot draw {path}: a text of the figure (a title, label or name) "
                          f"is not valid mathtext ({_mathtext_reason(exc)}); write \\$ for a "
                          "literal dollar sign") from None  # fmt: skip
    return path


def check_mathtext(text: str | None, what: str = "--title") -> str | None:
    """Refuse a text that matplotlib would read as a formula (between two ``$``) and cannot
    parse: the figure would fail only when drawn, after every run. A literal dollar sign is
    ``\\$``."""
    from matplotlib import cbook
    from matplotlib.font_manager import FontProperties
    from matplotlib.mathtext import MathTextParser

    if text is None or not cbook.is_math_text(text):
        return text
    try:
        MathTextParser("path").parse(text, 72, FontProperties())
    except ValueError as exc:
        raise ConfigError(f"{what} '{text}' is not valid mathtext ({_mathtext_reason(exc)}); "
                          "write \\$ for a literal dollar sign") from None  # fmt: skip
    return text


def _from_mathtext(exc: BaseException) -> bool:
    """Whether the error came from matplotlib's mathtext parser."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is not None and "mathtext" in Path(tb.tb_frame.f_code.co_filename).name


def _mathtext_reason(exc: BaseException) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return lines[-1] if lines else type(exc).__name__
