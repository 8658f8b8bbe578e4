"""Runs kept for drawing: the walks of one iteration (`WalkRecorder`), several variants'
results on one map (`run_variants`), and a strategy's initial pheromone (`initial_pheromone`).
The figures of `acokit.figures` draw what these return.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from acokit.catalogue import catalogue
from acokit.colony import Colony
from acokit.errors import ConfigError
from acokit.grid import Grid, GridProblem
from acokit.paper import PAPER_INITS
from acokit.progress import IterationProgress
from acokit.solving import Result, load_grid, resolve_variant, solve
from acokit.walks import Walks

Progress = Callable[[str], None]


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
        from acokit.figures.maps import path_figure
        from acokit.recording import WalkRecorder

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
        if not isinstance(colony.problem, GridProblem):
            raise ConfigError(f"WalkRecorder records walks on a grid: problem kind "
                              f"'{colony.problem.kind}'")  # fmt: skip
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
