"""The Python API: run a variant on a problem and get a result."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from acokit.catalogue import Registry, catalogue
from acokit.colony import Colony, check_counts
from acokit.errors import ConfigError
from acokit.grid import Grid, GridProblem, astar, read_map
from acokit.problem import Problem
from acokit.variant import Variant
from acokit.walks import Walks


@attrs.frozen(eq=False)
class Result:
    """The outcome of one run: the best solution found (the colony's
    [`best`][acokit.Colony] at the end) and the run's history.

    Attributes:
        variant: name of the variant that ran.
        success: a walk reached the goal (within the time limit).
        route: best route as node ids (empty when no success).
        path: the best route in the problem's terms: ``[x, y]`` points on a grid, TSPLIB
            city ids on a TSP (empty when no success).
        length: length of the best route (inf when no success).
        turns: turns of the best route (0 when no success).
        time_s: wall-clock seconds of the run (kernel compilation excluded).
        iterations_run: iterations completed (fewer than asked when the time limit hit).
        history_best: ``(K,)`` best-so-far length after each iteration (NaN until a success).
        history_mean: ``(K,)`` mean length of the iteration's successful walks (NaN where none).
        success_rate: ``(K,)`` fraction of the iteration's ants that reached the goal.
        convergence_iteration: last iteration at which the best-so-far improved (-1 if none).
        pheromone: final ``(n_nodes, n_slots)`` pheromone.
        steps: ant-steps taken (moves plus backtracks), for throughput.
        seed: the seed the run was given.
        optimum: exact optimum when known (A* on a grid, the published optimum on TSPLIB).
        gap: relative gap ``length / optimum - 1`` when the optimum is known, else None.
        reason: why there is no solution (empty on success).
        timed_out: the time limit stopped the run.
        resolution: metres per cell of a grid with a world frame (a ROS map), else None.
        path_m: on such a grid, the world ``[x, y]`` in metres of each path cell's centre
            (y up, in the map frame); None otherwise.
        cpu_s: CPU seconds of the run (``time.thread_time`` of its thread; kernel compilation
            excluded).
        evaluations: walks (ant tours) constructed.
        history_cpu_s: ``(K,)`` cumulative CPU seconds at the end of each iteration.
        history_evaluations: ``(K,)`` cumulative walks constructed at the end of each iteration.
        stopped_by: the budget that ended the run early: ``"cpu_s"``, ``"evaluations"`` or
            ``"ant_steps"`` (the histories then hold ``iterations_run`` entries); empty when
            the iterations or the time limit did.
    """

    variant: str
    success: bool
    route: np.ndarray
    path: Any
    length: float
    turns: int
    time_s: float
    iterations_run: int
    history_best: np.ndarray
    history_mean: np.ndarray
    success_rate: np.ndarray
    convergence_iteration: int
    pheromone: np.ndarray
    steps: int
    seed: Any = None
    optimum: float | None = None
    gap: float | None = None
    reason: str = ""
    timed_out: bool = False
    resolution: float | None = None
    path_m: list | None = None
    cpu_s: float = 0.0
    evaluations: int = 0
    history_cpu_s: np.ndarray = attrs.field(factory=lambda: np.empty(0))
    history_evaluations: np.ndarray = attrs.field(factory=lambda: np.empty(0, np.int64))
    stopped_by: str = ""

    @property
    def length_m(self) -> float | None:
        """``length`` in metres (cells are square: a move of ``d`` cells is ``d *
        resolution`` metres); None without a resolution."""
        return None if self.resolution is None else self.length * self.resolution

    @property
    def optimum_m(self) -> float | None:
        """``optimum`` in metres; None without a resolution or an optimum."""
        if self.resolution is None or self.optimum is None:
            return None
        return self.optimum * self.resolution

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no pheromone array); on a grid with a resolution also
        ``resolution``, ``path_m``, ``length_m`` and ``optimum_m`` (metres).

        Returns:
            Plain values by field name; non-finite numbers become None.
        """

        def clean(x: float | None) -> float | None:
            return None if x is None or not math.isfinite(x) else float(x)

        metres = {} if self.resolution is None else {
            "resolution": self.resolution, "path_m": self.path_m,
            "length_m": clean(self.length_m), "optimum_m": clean(self.optimum_m),
        }  # fmt: skip
        return {
            "variant": self.variant,
            "success": self.success,
            "path": self.path,
            "length": clean(self.length),
            "turns": self.turns,
            "time_s": self.time_s,
            "optimum": None if self.optimum is None else clean(self.optimum),
            "gap": None if self.gap is None else clean(self.gap),
            "iterations_run": self.iterations_run,
            "convergence_iteration": self.convergence_iteration,
            "history_best": [clean(v) for v in self.history_best],
            "history_mean": [clean(v) for v in self.history_mean],
            "steps": self.steps,
            "seed": self.seed if isinstance(self.seed, int | None) else str(self.seed),
            "reason": self.reason,
            "timed_out": self.timed_out,
            **metres,
            "cpu_s": self.cpu_s,
            "evaluations": self.evaluations,
            "stopped_by": self.stopped_by,
        }


def resolve_variant(
    variant: Any, params: Mapping[str, Any] | None = None, registry: Registry | None = None
) -> Variant:
    """A [`Variant`][acokit.Variant] from a name, a TOML path, a list of plugins, or a Variant,
    with plugin names looked up in ``registry`` (default: the catalogue).

    Args:
        variant: a catalogue name, a path ending in ``.toml``, a list of plugins (names or
            ``(name, params)`` pairs) or a Variant.
        params: parameter overrides applied to the result.
        registry: where names are looked up (default: the catalogue).

    Returns:
        The variant, with ``params`` applied.

    Raises:
        ConfigError: ``variant`` is none of those, names no known variant or plugin, or a
            parameter is refused.
    """
    registry = registry or catalogue()
    if isinstance(variant, Variant):
        resolved = variant
    elif isinstance(variant, str) and variant.endswith(".toml"):
        resolved = Variant.from_toml(variant, registry)
    elif isinstance(variant, str):
        resolved = registry.get_variant(variant)
    elif isinstance(variant, list | tuple):
        resolved = Variant.compose(variant, registry=registry)
    else:
        raise ConfigError(f"variant must be a name, a TOML file or a list of plugins: {variant!r}")
    return resolved.with_params(params, registry) if params else resolved


def run(
    problem: Problem,
    variant: Any = "pfaco",
    ants: int = 30,
    iterations: int = 20,
    seed: Any = 0,
    params: Mapping[str, Any] | None = None,
    time_limit: float | None = None,
    optimum: float | None = None,
    on_iteration: Callable[[Colony, Walks], None] | None = None,
    registry: Registry | None = None,
    *,
    cpu_s: float | None = None,
    evaluations: int | None = None,
    ant_steps: int | None = None,
) -> Result:
    """Run a variant on any problem; same seed, same result. Plugin names are looked up in
    ``registry`` (default: the catalogue of installed plugins).

    Besides ``iterations``, a run may be budgeted in ``cpu_s`` CPU seconds, ``evaluations``
    (walks constructed) or ``ant_steps``; the first budget reached ends it at the end of that
    iteration ([`Colony.run`][acokit.Colony.run]). ``iterations`` stays a cap.

    Args:
        problem: the problem to solve: a [`GridProblem`][acokit.GridProblem], a
            [`TSPProblem`][acokit.tsp.TSPProblem] or any [`Problem`][acokit.problem.Problem].
        variant: a variant name, a TOML file, a list of plugins or a
            [`Variant`][acokit.Variant].
        ants: ants per iteration.
        iterations: the most iterations the run makes.
        seed: the seed of the run's generator (anything ``numpy.random.default_rng`` takes).
        params: parameter overrides applied to the variant.
        time_limit: wall-clock seconds (> 0); the run stops inside the iteration that
            reaches it.
        optimum: the known optimum, for the result's ``gap`` (None: no gap).
        on_iteration: called as ``f(colony, walks)`` after every iteration.
        registry: where plugin names are looked up (default: the variant's, else the
            catalogue).
        cpu_s: CPU-seconds budget (> 0).
        evaluations: budget in walks constructed (>= 1).
        ant_steps: budget in ant steps (>= 1).

    Returns:
        The best solution found and the run's history; ``reason`` says why there is none.

    Raises:
        ConfigError: ``time_limit`` or a budget is out of range, or the variant or one of its
            parameters is refused.
    """
    if time_limit is not None and not (time_limit > 0):
        raise ConfigError(f"'time_limit' must be > 0 seconds: {time_limit!r}")
    _check_budgets(cpu_s, evaluations, ant_steps)
    registry = registry or getattr(variant, "registry", None) or catalogue()
    v = resolve_variant(variant, params, registry)
    colony = Colony.build(problem, v, ants, iterations, seed, registry)
    trace = colony.run(time_limit=time_limit, on_iteration=on_iteration, cpu_s=cpu_s,
                       evaluations=evaluations, ant_steps=ant_steps)  # fmt: skip
    best = colony.best
    reason = ""
    if best is None and trace.timed_out and not trace.iterations_run:
        reason = "time limit reached before the first iteration ended"
    elif best is None:
        reason = "time limit reached before any ant" if trace.timed_out else "no ant"
        reason += " reached the goal"
    gap = None
    if best is not None and optimum is not None and math.isfinite(optimum):
        if optimum > 0:
            gap = best.length / optimum - 1.0
        else:  # start == goal
            gap = 0.0 if best.length == 0 else math.inf
    return Result(
        variant=v.name,
        success=best is not None,
        route=best.route if best is not None else np.empty(0, dtype=np.int32),
        path=problem.describe(best.route) if best is not None else [],
        length=best.length if best is not None else math.inf,
        turns=best.turns if best is not None else 0,
        time_s=trace.time_s,
        iterations_run=trace.iterations_run,
        history_best=trace.best,
        history_mean=trace.mean,
        success_rate=trace.success_rate,
        convergence_iteration=colony.best_iteration,
        pheromone=colony.tau,
        steps=colony.steps,
        seed=seed,
        optimum=optimum,
        gap=gap,
        reason=reason,
        timed_out=trace.timed_out,
        cpu_s=trace.cpu_s,
        evaluations=trace.n_evaluations,
        history_cpu_s=trace.cpu,
        history_evaluations=trace.evaluations,
        stopped_by=trace.stopped_by,
    )


def is_seconds(value: Any) -> bool:
    """Whether ``value`` is a number of seconds: an int or a float, > 0 and finite (a bool,
    which Python counts as an int, is not)."""
    return not isinstance(value, bool) and isinstance(value, int | float) and 0 < value < math.inf


def _check_budgets(cpu_s: Any, evaluations: Any, ant_steps: Any) -> None:
    if cpu_s is not None and not is_seconds(cpu_s):
        raise ConfigError(f"'cpu_s' must be a number of CPU seconds > 0: {cpu_s!r}")
    for name, value in (("evaluations", evaluations), ("ant_steps", ant_steps)):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1
        ):
            raise ConfigError(f"'{name}' must be a whole number >= 1: {value!r}")


#: Units of points (and of ``inflate``) in `solve`: grid cells, or metres in the map frame.
UNITS = ("cells", "m")


def load_grid(grid: Grid | str | Path | np.ndarray) -> Grid:
    """A Grid from a Grid, a map file path (Moving AI, ASCII, ROS map_server YAML, PGM/PNG
    image), or an array whose truthy cells are obstacles."""
    if isinstance(grid, Grid):
        return grid
    if isinstance(grid, str | Path):
        return read_map(grid)
    if isinstance(grid, np.ndarray):
        return Grid.from_array(grid)
    raise ConfigError(f"grid must be a Grid, a map file path or a numpy array: {type(grid)}")


def solve(
    grid: Grid | str | Path | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    variant: Any = "pfaco",
    ants: int = 30,
    iterations: int = 20,
    seed: Any = 0,
    params: Mapping[str, Any] | None = None,
    corner: str = "strict",
    time_limit: float | None = None,
    reference: bool = True,
    on_iteration: Callable[[Colony, Walks], None] | None = None,
    registry: Registry | None = None,
    optimum: float | None = None,
    units: str = "cells",
    inflate: float = 0.0,
    unknown: str | None = None,
    *,
    cpu_s: float | None = None,
    evaluations: int | None = None,
    ant_steps: int | None = None,
) -> Result:
    """Plan a path on a grid from ``start`` to ``goal`` (points are ``(x, y)``).

    With ``reference`` the exact optimum (``A*``) is computed first, for the gap; an unreachable
    goal then returns at once with ``success=False`` and the reason. A caller that already
    knows the exact optimum (an experiment computes it once per instance) passes it as
    ``optimum`` (``inf``: unreachable) and no ``A*`` runs. ``cpu_s``, ``evaluations`` and
    ``ant_steps`` budget the run as in [`run`][acokit.solving.run].

    On a map with a resolution (a ROS map_server YAML map), ``units="m"`` takes ``start``,
    ``goal`` and ``inflate`` in metres in the map frame (y up; see
    [`Grid.to_cell`][acokit.Grid.to_cell]); the result's ``path_m``, ``length_m`` and
    ``optimum_m`` are in metres whatever the units. ``inflate`` (the robot's radius) blocks
    every cell whose centre lies within that distance of an occupied cell's centre, and
    ``unknown`` (``"blocked"`` or ``"free"``) decides the cells of unknown occupancy
    ([`Grid.for_robot`][acokit.Grid.for_robot]); the optimum and the gap are those of
    that map. With both left at their defaults the grid is used as given (a map read from a
    file: unknown cells blocked).

    Args:
        grid: a [`Grid`][acokit.Grid], a map file (Moving AI, ASCII, ROS map_server YAML,
            PGM/PNG image) or a 2-D array whose truthy cells are obstacles.
        start: the start point, ``(x, y)`` in ``units``.
        goal: the goal point, ``(x, y)`` in ``units``.
        variant: a variant name, a TOML file, a list of plugins or a
            [`Variant`][acokit.Variant] (see [`resolve_variant`][acokit.solving.resolve_variant]).
        ants: ants per iteration.
        iterations: the most iterations the run makes.
        seed: the seed of the run's generator (anything ``numpy.random.default_rng`` takes):
            same seed, same result.
        params: parameter overrides, ``{"rho": 0.3}``, applied to the variant.
        corner: the diagonal rule, ``"strict"`` (both side cells free), ``"one-side"`` or
            ``"any"``.
        time_limit: wall-clock seconds; the run stops inside the iteration that reaches it.
        reference: compute the exact optimum with ``A*`` first (for ``optimum`` and ``gap``).
        on_iteration: called as ``f(colony, walks)`` after every iteration (e.g. a
            [`WalkRecorder`][acokit.recording.WalkRecorder]).
        registry: where plugin names are looked up (default: the catalogue).
        optimum: the known exact optimum (``inf``: unreachable); no ``A*`` runs.
        units: ``"cells"`` or ``"m"`` (metres in the map frame; maps with a resolution).
        inflate: the robot's radius, in ``units``; 0 uses the grid as given.
        unknown: ``"blocked"`` or ``"free"``: what cells of unknown occupancy become.
        cpu_s: CPU-seconds budget.
        evaluations: budget in walks constructed.
        ant_steps: budget in ant steps.

    Returns:
        The best path found, its length, the optimum and gap, and the run's history.

    Raises:
        MapError: the map cannot be read, or ``start`` or ``goal`` is off the map or blocked.
        ConfigError: a parameter, budget or option is out of range, or the variant is unknown.

    Examples:
        PFACO with 30 ants and 20 iterations on the bundled Instance 1 (a reconstruction
        of the paper's map), then a variant of your own:

        ```python
        import acokit

        r = acokit.solve("examples/maps/instance1.map", (0, 0), (9, 9),
                         variant="pfaco", ants=30, iterations=20, seed=0)
        print(r.success, r.length, r.optimum, r.gap, r.turns)
        print(r.path[:3])  # [x, y] points: (column, row)

        mine = acokit.catalogue().get_variant("pfaco").with_params({"rho": 0.3})
        r = acokit.solve("examples/maps/instance1.map", (0, 0), (9, 9), variant=mine)
        ```
    """
    grid, start, goal = _place(load_grid(grid), start, goal, units, inflate, unknown)
    problem = GridProblem(grid, start, goal, corner=corner)
    if reference or optimum is not None:
        t0 = time.perf_counter()
        if optimum is None:
            optimum, _ = astar(problem)
        if not math.isfinite(optimum):  # no run, but a bad count is still the user's error
            check_counts(ants, iterations)
            v = resolve_variant(variant, params, registry)
            shape = (problem.n_nodes, problem.n_slots)
            return _in_metres(grid, Result(
                variant=v.name, success=False, route=np.empty(0, dtype=np.int32), path=[],
                length=math.inf, turns=0, time_s=time.perf_counter() - t0, iterations_run=0,
                history_best=np.full(iterations, np.nan), history_mean=np.full(iterations, np.nan),
                success_rate=np.zeros(iterations), convergence_iteration=-1,
                pheromone=np.zeros(shape), steps=0, seed=seed, optimum=math.inf,
                reason=f"goal {tuple(goal)} is unreachable from start {tuple(start)}",
            ))  # fmt: skip
    result = run(problem, variant, ants, iterations, seed, params, time_limit, optimum,
                 on_iteration, registry, cpu_s=cpu_s, evaluations=evaluations,
                 ant_steps=ant_steps)  # fmt: skip
    return _in_metres(grid, result)


def _place(grid: Grid, start: Any, goal: Any, units: str, inflate: float,
           unknown: str | None) -> tuple[Grid, Any, Any]:  # fmt: skip
    """The grid to plan on and the start and goal cells, from points in ``units``."""
    if units not in UNITS:
        raise ConfigError(f"'units' must be one of {', '.join(UNITS)}: {units!r}")
    if (
        isinstance(inflate, bool)
        or not isinstance(inflate, int | float)
        or not (math.isfinite(inflate) and inflate >= 0)
    ):
        raise ConfigError(f"'inflate' must be a finite distance >= 0: {inflate!r}")
    radius = inflate
    if units == "m":
        start, goal = grid.to_cell(start, "start"), grid.to_cell(goal, "goal")
        frame = grid.frame
        assert frame is not None  # to_cell refuses a grid without one
        radius = inflate / frame.resolution
    if radius != 0 or unknown is not None:
        grid = grid.for_robot(radius, unknown or "blocked")
    return grid, start, goal


def _in_metres(grid: Grid, result: Result) -> Result:
    """The result with its path in metres, on a grid with a world frame."""
    if grid.frame is None:
        return result
    path_m = np.round(grid.to_world(result.path), 9).tolist() if result.path else []
    return attrs.evolve(result, resolution=grid.frame.resolution, path_m=path_m)
