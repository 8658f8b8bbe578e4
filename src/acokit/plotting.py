"""Figures of acokit runs: the PFACO paper's Fig. 2, 3 and 4, paths and ablation charts.

Every figure function returns a :class:`matplotlib.figure.Figure` built without pyplot (no
global state, no display needed); :func:`save` writes it as PNG, SVG or PDF by the file's
suffix. Coordinates follow the grid convention: a point is ``(x, y)`` = (column, row), row 0
at the top, so a plotted line's x data are columns and its y data rows.

Pheromone lives on directed edges ``(node, slot)``; a heat map needs one value per cell.
:func:`cell_pheromone` defines that reduction: by default a cell's value is the **largest
pheromone on any legal move into the cell** (``reduce="max", direction="in"``); ``"sum"`` and
``"mean"``, and moves ``"out"`` of the cell, are options. Blocked cells are NaN.

Artists carry a ``gid`` so tests and scripts can find them: ``"obstacles"``, ``"pheromone"``
(heat-map image), ``"best-path"``, ``"walk"`` (one per ant), ``"start"``, ``"goal"``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from acokit.catalogue import catalogue
from acokit.colony import Colony, Walks
from acokit.errors import ConfigError
from acokit.grid import Grid, GridProblem
from acokit.progress import IterationProgress
from acokit.solve import Result, load_grid, resolve_variant, solve

FORMATS = ("png", "svg", "pdf")
REDUCTIONS = ("max", "sum", "mean")
DIRECTIONS = ("in", "out")
#: The PFACO components an ablation switches, each by the plugin that implements it.
COMPONENTS = ("adpi", "psprs", "ltos")
#: Paper order of Fig. 2's algorithms; the ones installed are the default of the CLI.
PAPER_VARIANTS = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")
#: Paper order of Fig. 4's initialisations: (a) constant ... (f) ADPI.
PAPER_INITS = ("uniform-init", "inverse-distance-init", "ncaaco-init", "iaco-sfla-init",
               "msaaco-init", "adpi")  # fmt: skip

_OBSTACLE_CMAP = ListedColormap(["#3a3a3a"])
_PATH_STYLE = {"color": "#d62728", "linewidth": 2.2, "zorder": 5}
_WALK_STYLE = {"color": "#1f77b4", "linewidth": 0.8, "alpha": 0.35, "zorder": 3}

Progress = Callable[[str], None]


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
    """``values / max`` over the finite entries, so the largest is 1 (all 0 stay 0)."""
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

    ``strategy`` is a plugin claiming ``initial_pheromone`` (inserted into ``pfaco`` in place
    of ADPI) or a variant name (its whole composition is initialised).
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
    """Installed plugins that claim ``initial_pheromone``: the paper's Fig. 4 order
    (:data:`PAPER_INITS`, ADPI last), any others before ADPI."""
    names = sorted(n for n, i in catalogue().plugins.items() if "initial_pheromone" in i.cls.claims)
    first = [n for n in PAPER_INITS[:-1] if n in names]
    last = [n for n in PAPER_INITS[-1:] if n in names]
    return first + [n for n in names if n not in first + last] + last


# --------------------------------------------------------------------------- runs for figures


class WalkRecorder:
    """``on_iteration`` callback keeping every ant's walk of one iteration (0-based).

    Example:
        >>> rec = WalkRecorder(iteration=0)
        >>> r = acokit.solve(grid, start, goal, on_iteration=rec)
        >>> rec.paths   # list of (n_k, 2) arrays of (x, y), after post-walk refinement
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
    """One ``on_iteration`` callback calling each given one (None entries are skipped)."""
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

    ``progress`` (e.g. ``print``) receives one line per finished run, and a line every few
    seconds during a long run (:class:`IterationProgress`).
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


def draw_map(ax: Axes, grid: Grid) -> None:
    """Obstacles as dark cells (free cells transparent); cell (x, y) centred on (x, y)."""
    blocked = np.ma.masked_where(grid.free, np.ones(grid.free.shape))
    ax.imshow(blocked, cmap=_OBSTACLE_CMAP, vmin=0, vmax=1, interpolation="nearest",
              origin="upper", gid="obstacles", zorder=2)  # fmt: skip
    ax.set_xlim(-0.5, grid.width - 0.5)
    ax.set_ylim(grid.height - 0.5, -0.5)
    ax.set_aspect("equal")
    if max(grid.width, grid.height) <= 40:
        ax.set_xticks(np.arange(-0.5, grid.width, 1), minor=True)
        ax.set_yticks(np.arange(-0.5, grid.height, 1), minor=True)
        ax.grid(which="minor", color="#cccccc", linewidth=0.4)
        ax.tick_params(which="minor", length=0)
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def draw_path(ax: Axes, path: Any, gid: str = "best-path", **style: Any) -> None:
    """A path of ``(x, y)`` points as one line (x = column, y = row)."""
    xy = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if xy.size:
        ax.plot(xy[:, 0], xy[:, 1], gid=gid, **{**_PATH_STYLE, **style})


def draw_endpoints(ax: Axes, start: tuple[int, int], goal: tuple[int, int]) -> None:
    """Start as a green circle, goal as a gold star."""
    ax.plot([start[0]], [start[1]], "o", color="#2ca02c", markersize=10, markeredgecolor="k",
            gid="start", zorder=6, label="start")  # fmt: skip
    ax.plot([goal[0]], [goal[1]], "*", color="#ffbf00", markersize=15, markeredgecolor="k",
            gid="goal", zorder=6, label="goal")  # fmt: skip


def draw_heat(ax: Axes, values: np.ndarray, cmap: str = "YlOrRd", vmin: float | None = None,
              vmax: float | None = None) -> Any:  # fmt: skip
    """A ``(height, width)`` cell array as an image (NaN cells masked); returns the image."""
    image = ax.imshow(np.ma.masked_invalid(values), cmap=cmap, vmin=vmin, vmax=vmax,
                      interpolation="nearest", origin="upper", gid="pheromone", zorder=1)  # fmt: skip
    return image


def _path_of(item: Result | Any) -> Any:
    return item.path if isinstance(item, Result) else item


def _title(name: str, res: Result) -> str:
    if not res.success:
        return f"{name}: no path"
    return f"{name}: L = {res.length:.3f}, {res.turns} turns"


def _figure(n_rows: int, n_cols: int, cell: float = 3.6) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(cell * n_cols + 0.6, cell * n_rows), layout="constrained")
    axes = np.atleast_2d(fig.subplots(n_rows, n_cols, squeeze=False))
    return fig, axes


# --------------------------------------------------------------------------- figures


def path_figure(
    grid: Grid | str | Path | np.ndarray,
    result: Result | Any,
    start: tuple[int, int],
    goal: tuple[int, int],
    walks: Iterable[Any] | WalkRecorder | None = None,
    title: str | None = None,
) -> Figure:
    """The map with the best path, start and goal; optionally every ant's walk.

    Args:
        grid: the map (Grid, map file or obstacle array).
        result: a :class:`acokit.Result` or a path (sequence of ``(x, y)``).
        walks: walks to draw under the path: a :class:`WalkRecorder` or paths of ``(x, y)``.
        title: defaults to the variant and the path's length.
    """
    grid = load_grid(grid)
    fig, axes = _figure(1, 1, cell=5.0)
    ax = axes[0, 0]
    draw_map(ax, grid)
    for walk in (walks.paths if isinstance(walks, WalkRecorder) else walks or ()):
        draw_path(ax, walk, gid="walk", **_WALK_STYLE)
    draw_path(ax, _path_of(result))
    draw_endpoints(ax, start, goal)
    if title is None and isinstance(result, Result):
        title = _title(result.variant, result)
    ax.set_title(title or "")
    return fig


def pheromone_figure(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    results: Mapping[str, Result] | Sequence[Result],
    corner: str = "strict",
    reduce: str = "max",
    direction: str = "in",
    normalise: bool = False,
    cmap: str = "YlOrRd",
) -> Figure:
    """The paper's Fig. 2: per variant, its path on the map (top) and its final pheromone
    as a heat map under the path (bottom), side by side.

    The heat map of a panel is :func:`cell_pheromone` of ``result.pheromone`` (divided by its
    maximum when ``normalise``), each panel with its own colour bar.
    """
    grid = load_grid(grid)
    problem = GridProblem(grid, start, goal, corner=corner)
    items = list(results.items()) if isinstance(results, Mapping) else [
        (r.variant, r) for r in results
    ]
    if not items:
        raise ConfigError("pheromone_figure needs at least one result")
    fig, axes = _figure(2, len(items))
    for col, (name, res) in enumerate(items):
        top, bottom = axes[0, col], axes[1, col]
        draw_map(top, grid)
        draw_path(top, res.path)
        draw_endpoints(top, start, goal)
        top.set_title(_title(name, res), fontsize=10)
        values = cell_pheromone(problem, res.pheromone, reduce, direction)
        if normalise:
            values = normalised(values)
        image = draw_heat(bottom, values, cmap=cmap)
        draw_map(bottom, grid)
        bottom.grid(False, which="both")
        draw_path(bottom, res.path, color="#1f4eff", linewidth=1.6)
        draw_endpoints(bottom, start, goal)
        bottom.set_title(f"{name}: pheromone ({reduce} {direction})", fontsize=10)
        fig.colorbar(image, ax=bottom, shrink=0.8)
    return fig


def convergence_figure(
    runs: Mapping[str, Sequence[Result]] | Any,
    spread: str = "minmax",
    title: str | None = None,
    budget: str | None = None,
    instance: str | None = None,
    relative: bool | None = None,
) -> Figure:
    """The paper's Fig. 3: best-so-far and iteration-mean length per iteration, per variant.

    Each line is the mean over the variant's repetitions (NaN entries, iterations before any
    success, are left out of the mean); the band is the ``"minmax"`` range or ``"std"``
    (mean +- one standard deviation) over repetitions.

    Args:
        runs: ``{variant: [Result, ...]}`` (e.g. from :func:`run_variants`), or experiment
            results (a DataFrame with ``variant`` and ``history_best`` columns, or a results
            store file); these hold no iteration means, so only the best-so-far panel is drawn.
        budget, instance: with experiment results, keep only these runs.
        relative: with experiment results, plot each run's gap to its instance's optimum
            (%), ``100 * (length / optimum - 1)``, instead of the length; by default when
            the runs span several instances (whose lengths are not comparable).
    """
    if spread not in ("minmax", "std"):
        raise ConfigError(f"'spread' must be minmax or std: {spread!r}")
    ylabel = "path length"
    if not isinstance(runs, Mapping):
        frame = load_results(runs)
        if relative is None:
            relative = "instance" in frame.columns and frame["instance"].nunique() > 1
        runs = _histories(frame, budget, instance, bool(relative))
        ylabel = "gap to optimum (%)" if relative else ylabel
    if not runs:
        raise ConfigError("convergence_figure needs at least one variant's results")
    fields = [("history_best", "best so far"), ("history_mean", "iteration mean")]
    if not all(hasattr(r, "history_mean") for rs in runs.values() for r in rs):
        fields = fields[:1]
    fig, axes = _figure(1, len(fields), cell=4.6)
    for ax, (field, label) in zip(axes[0], fields, strict=True):
        for name, results in runs.items():
            stats = convergence_stats(results, field, spread)
            line = ax.plot(stats["iteration"], stats["mean"], label=name, gid=f"{field}:{name}")[0]
            ax.fill_between(stats["iteration"], stats["low"], stats["high"],
                            color=line.get_color(), alpha=0.2, linewidth=0)  # fmt: skip
        ax.set_xlabel("iteration")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel(ylabel)
        ax.set_title(label)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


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
               relative: bool = False) -> dict[str, list[_History]]:  # fmt: skip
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
    return out


def convergence_stats(results: Sequence[Result], field: str = "history_best",
                      spread: str = "minmax") -> dict[str, np.ndarray]:  # fmt: skip
    """Mean and band over repetitions of a per-iteration history (what Fig. 3 plots).

    Returns:
        dict of ``(K,)`` arrays: ``iteration`` (1-based), ``mean``, ``low``, ``high``.
    """
    if not results:
        raise ConfigError("no results to average")
    size = max(len(getattr(r, field)) for r in results)
    stack = np.full((len(results), size), np.nan)
    for i, r in enumerate(results):
        h = np.asarray(getattr(r, field), dtype=np.float64)
        stack[i, : h.size] = h
    seen = np.isfinite(stack).any(axis=0)
    safe = stack
    mean = np.full(size, np.nan)
    low, high = mean.copy(), mean.copy()
    cols = np.flatnonzero(seen)
    mean[cols] = np.nanmean(safe[:, cols], axis=0)
    if spread == "minmax":
        low[cols], high[cols] = np.nanmin(safe[:, cols], axis=0), np.nanmax(safe[:, cols], axis=0)
    else:
        sd = np.nanstd(safe[:, cols], axis=0)
        low[cols], high[cols] = mean[cols] - sd, mean[cols] + sd
    return {"iteration": np.arange(1, size + 1), "mean": mean, "low": low, "high": high}


def initial_pheromone_figure(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    strategies: Sequence[str] | None = None,
    corner: str = "strict",
    reduce: str = "max",
    direction: str = "in",
    cmap: str = "jet",
) -> Figure:
    """The paper's Fig. 4: each strategy's initial pheromone per cell, normalised to [0, 1].

    A panel shows ``normalised(cell_pheromone(initial_pheromone(...)))``; ``strategies``
    defaults to every installed plugin claiming ``initial_pheromone`` (:func:`init_strategies`).
    """
    grid = load_grid(grid)
    problem = GridProblem(grid, start, goal, corner=corner)
    names = list(strategies) if strategies else init_strategies()
    if not names:
        raise ConfigError("no initial-pheromone strategy to draw")
    n_cols = min(len(names), max(3, math.ceil(len(names) / 3)))
    n_rows = math.ceil(len(names) / n_cols)
    fig, axes = _figure(n_rows, n_cols, cell=3.4)
    for ax in axes.flat[len(names) :]:
        ax.set_axis_off()
    for col, name in enumerate(names):
        ax = axes.flat[col]
        tau = initial_pheromone(grid, start, goal, name, corner=corner)
        values = normalised(cell_pheromone(problem, tau, reduce, direction))
        image = draw_heat(ax, values, cmap=cmap, vmin=0.0, vmax=1.0)
        draw_map(ax, grid)
        ax.grid(False, which="both")
        draw_endpoints(ax, start, goal)
        ax.set_title(f"({chr(97 + col)}) {name}", fontsize=10)
    fig.colorbar(image, ax=list(axes.flat), shrink=0.8, label="normalised pheromone")
    return fig


def tour_figure(problem: Any, result: Result | Any, optimal: Any = None,
                title: str | None = None) -> Figure:  # fmt: skip
    """A TSP tour over the cities: the closed best tour, city 1 marked, optionally the
    optimal tour dashed beneath.

    Args:
        problem: an :class:`acokit.tsp.TSPProblem` or a ``.tsp`` path.
        result: a :class:`acokit.Result` of ``acokit.tsp.solve_tsp`` (its ``route``: 0-based
            cities) or a sequence of 0-based city ids.
        optimal: 0-based city ids of a reference tour, or a ``.opt.tour`` path, or None.
    """
    from acokit.tsp import load_problem, read_tour

    problem = load_problem(problem)
    coords = problem.instance.coords
    fig, axes = _figure(1, 1, cell=5.5)
    ax = axes[0, 0]
    if optimal is not None:
        if isinstance(optimal, str | Path):
            optimal = read_tour(optimal, problem.n_nodes)
        ref = np.asarray(optimal, dtype=np.int64)
        closed = np.r_[ref, ref[:1]]
        ax.plot(coords[closed, 0], coords[closed, 1], "--", color="#999999", linewidth=1.0,
                gid="optimal-tour", zorder=2, label="optimal")  # fmt: skip
    route = np.asarray(result.route if isinstance(result, Result) else result, dtype=np.int64)
    if route.size:
        closed = np.r_[route, route[:1]]
        ax.plot(coords[closed, 0], coords[closed, 1], gid="best-path", label="tour",
                **{**_PATH_STYLE, "linewidth": 1.6})  # fmt: skip
    ax.scatter(coords[:, 0], coords[:, 1], s=14, color="#222222", zorder=6, gid="cities")
    ax.plot([coords[0, 0]], [coords[0, 1]], "o", color="#2ca02c", markersize=9,
            markeredgecolor="k", gid="start", zorder=7, label="city 1")  # fmt: skip
    ax.set_aspect("equal")
    ax.legend(fontsize=8, loc="best")
    if title is None and isinstance(result, Result):
        gap = f" (gap {100 * result.gap:+.2f}%)" if result.gap is not None else ""
        title = f"{result.variant} on {problem.name}: {result.length:g}{gap}"
    ax.set_title(title or problem.name)
    return fig


# --------------------------------------------------------------------------- ablation


def components_of(variant: str) -> dict[str, bool]:
    """Which of ADPI, PSPRS, LTOS a variant uses: from its plugins when it is registered,
    else from its name (``pfaco`` minus each ``-no-X``; another name lists what it has)."""
    reg = catalogue()
    if variant in reg.variants:
        names = set(reg.variants[variant].names())
        return {c: c in names for c in COMPONENTS}
    tokens = variant.lower().replace("+", "-").split("-")
    if tokens and tokens[0] == "pfaco":  # pfaco-no-adpi-no-ltos or pfaco-no-adpi-ltos
        off = set(tokens[tokens.index("no") :]) if "no" in tokens else set()
        return {c: c not in off for c in COMPONENTS}
    return {c: c in tokens for c in COMPONENTS}


def ablation_table(results: Any, budget: str | None = None, dataset: str | None = None) -> Any:
    """Per variant: components on/off, mean and SD of gap (%) and time (s), success rate (%).

    Args:
        results: a pandas DataFrame with at least ``variant``, ``gap``, ``time_s`` (and
            optionally ``success``, and boolean ``adpi``/``psprs``/``ltos`` columns that then
            override :func:`components_of`), one row per run; or anything
            :func:`load_results` reads.
        budget, dataset: keep only the runs of this budget (``"30-20"``) / dataset.

    Returns:
        a DataFrame indexed by variant, sorted by mean gap (best first). The gap is taken over
        successful runs only.
    """
    import pandas as pd

    df = load_results(results)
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
    df["gap_pct"] = pd.to_numeric(df["gap"], errors="coerce") * 100.0
    df.loc[~df["success"].astype(bool), "gap_pct"] = np.nan
    grouped = df.groupby("variant", sort=False)
    table = pd.DataFrame({
        "gap_mean": grouped["gap_pct"].mean(),
        "gap_sd": grouped["gap_pct"].std(ddof=0),
        "time_mean": grouped["time_s"].mean(),
        "time_sd": grouped["time_s"].std(ddof=0),
        "success_rate": grouped["success"].mean() * 100.0,
        "runs": grouped.size(),
    })  # fmt: skip
    for c in COMPONENTS:
        if c in df.columns:
            table[c] = grouped[c].first().astype(bool)
        else:
            table[c] = [components_of(str(v))[c] for v in table.index]
    return table.sort_values(["gap_mean", "time_mean"], na_position="last")


def load_results(results: Any) -> Any:
    """A results DataFrame from a DataFrame, a CSV file, or an experiment results store.

    A path that is not ``.csv`` is handed to ``acokit.experiments`` (when installed) to read.
    """
    import pandas as pd

    if isinstance(results, pd.DataFrame):
        return results
    if isinstance(results, str | Path):
        path = Path(results)
        if not path.exists():
            raise ConfigError(f"results file not found: {path}")
        if path.suffix.lower() == ".csv":
            return pd.read_csv(path)
        return _experiment_results(path)
    frame = getattr(results, "to_frame", None) or getattr(results, "dataframe", None)
    if callable(frame):
        return frame()
    raise ConfigError(f"results must be a DataFrame, a CSV file or a results store: {results!r}")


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


def ablation_figure(results: Any, title: str | None = None, budget: str | None = None,
                    dataset: str | None = None) -> Figure:  # fmt: skip
    """Each PFACO component on/off (left) against mean gap to the optimum (%) and mean time
    (s) per run, with one-SD error bars; rows sorted by gap, best at the top.

    ``results`` and the filters are those of :func:`ablation_table`."""
    table = ablation_table(results, budget=budget, dataset=dataset)
    n = len(table)
    fig = Figure(figsize=(10.5, 0.5 * n + 1.8), layout="constrained")
    grid_ax, gap_ax, time_ax = fig.subplots(1, 3, sharey=True,
                                            gridspec_kw={"width_ratios": [1, 2.4, 2.4]})  # fmt: skip
    y = np.arange(n)
    for j, comp in enumerate(COMPONENTS):
        on = table[comp].to_numpy(bool)
        grid_ax.scatter(np.full(on.sum(), j), y[on], s=90, color="#222222", gid=f"on:{comp}")
        grid_ax.scatter(np.full((~on).sum(), j), y[~on], s=90, facecolor="white",
                        edgecolor="#999999", gid=f"off:{comp}")  # fmt: skip
    grid_ax.set_xticks(range(len(COMPONENTS)), [c.upper() for c in COMPONENTS])
    grid_ax.set_xlim(-0.6, len(COMPONENTS) - 0.4)
    grid_ax.set_yticks(y, [str(v) for v in table.index])
    grid_ax.set_ylim(n - 0.5, -0.5)
    grid_ax.set_title("components")
    bars = (
        (gap_ax, "gap_mean", "gap_sd", "gap to optimum (%)", "#d62728"),
        (time_ax, "time_mean", "time_sd", "time per run (s)", "#1f77b4"),
    )
    for ax, mean, sd, label, color in bars:
        values = np.nan_to_num(table[mean].to_numpy(float))
        errors = np.nan_to_num(table[sd].to_numpy(float))
        xerr = np.vstack([np.minimum(errors, values), errors])  # gaps and times are >= 0
        ax.barh(y, values, xerr=xerr, color=color, alpha=0.8, gid=mean,
                error_kw={"elinewidth": 1, "capsize": 3})  # fmt: skip
        ax.set_xlabel(label)
        ax.grid(True, axis="x", alpha=0.3)
    for yi, rate in zip(y, table["success_rate"], strict=True):
        if rate < 100:
            gap_ax.annotate(f"{rate:.0f}% success", (0, yi), fontsize=7, va="center",
                            xytext=(3, 0), textcoords="offset points")  # fmt: skip
    if title:
        fig.suptitle(title)
    return fig


# --------------------------------------------------------------------------- output


def save(fig: Figure, path: str | Path, dpi: int = 150) -> Path:
    """Write ``fig`` as PNG, SVG or PDF, chosen by the suffix; parent folders are made."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ConfigError(
            f"figure file must end in {', '.join('.' + f for f in FORMATS)}: {str(path)!r}"
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format=fmt, dpi=dpi)
    return path
