"""The TSP's Python API: solve a TSPLIB instance and report the gap to its known optimum."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from acokit.colony import Colony
from acokit.errors import ConfigError, MapError
from acokit.limits import read_file
from acokit.solving import Result, run
from acokit.tsp.problem import DEFAULT_CANDIDATES, TSPProblem
from acokit.tsp.tsplib import read_tour, tour_length
from acokit.walks import Walks

#: The variant ``solve_tsp`` and ``acokit solve FILE.tsp`` use unless told otherwise.
DEFAULT_VARIANT = "mmas-2opt"
BEST_SOLUTIONS = "bestSolutions.txt"


def load_problem(
    problem: TSPProblem | str | Path, candidates: int = DEFAULT_CANDIDATES
) -> TSPProblem:
    """A TSPProblem from a problem or a ``.tsp`` path."""
    if isinstance(problem, TSPProblem):
        return problem
    if isinstance(problem, str | Path):
        return TSPProblem(problem, candidates=candidates)
    raise ConfigError(f"problem must be a TSPProblem or a .tsp path: {type(problem).__name__}")


def known_optimum(problem: TSPProblem) -> tuple[float | None, str]:
    """The instance's optimum and where it came from, found beside its file.

    Looks for ``NAME.opt.tour`` (its length under the instance's own distances), then a
    ``bestSolutions.txt`` line ``NAME : VALUE``. Returns ``(None, "")`` when neither exists.
    """
    path = problem.instance.path
    if path is None:
        return None, ""
    tour_file = path.with_name(path.name.removesuffix(path.suffix) + ".opt.tour")
    if tour_file.is_file():
        tour = read_tour(tour_file, problem.n_nodes)
        return tour_length(tour, problem.dist), str(tour_file)
    table = path.with_name(BEST_SOLUTIONS)
    if table.is_file():
        value = _best_solution(table, path.stem)
        if value is not None:
            return value, str(table)
    return None, ""


def _best_solution(table: Path, name: str) -> float | None:
    pattern = re.compile(rf"^\s*{re.escape(name)}\s*:\s*([0-9.eE+-]+)")
    text = read_file(table, BEST_SOLUTIONS, MapError).decode("utf-8-sig", errors="replace")
    for line in text.splitlines():
        match = pattern.match(line)
        if match:
            try:
                value = float(match.group(1))
            except ValueError:
                raise MapError(f"{table}: optimum of {name} is not a number: {line!r}") from None
            if not (math.isfinite(value) and value > 0):  # a gap is relative to it
                raise MapError(f"{table}: optimum of {name} must be a finite number > 0: "
                               f"{match.group(1)!r}")  # fmt: skip
            return value
    return None


def solve_tsp(
    problem: TSPProblem | str | Path,
    variant: Any = DEFAULT_VARIANT,
    ants: int = 30,
    iterations: int = 100,
    seed: Any = 0,
    params: Mapping[str, Any] | None = None,
    candidates: int = DEFAULT_CANDIDATES,
    optimum: float | None = None,
    time_limit: float | None = None,
    on_iteration: Callable[[Colony, Walks], None] | None = None,
) -> Result:
    """Solve a symmetric TSP with a variant; same seed, same result.

    ``Result.route`` is the best tour as 0-based city ids, ``Result.path`` the same tour as
    TSPLIB ids (1-based) starting at city 1. ``optimum`` defaults to the known optimum found
    beside the file (see `known_optimum`), for the gap.

    Args:
        problem: a [`TSPProblem`][acokit.tsp.TSPProblem] or the path of a ``.tsp`` file.
        variant: a TSP variant's name, a TOML file, a list of plugins or a
            [`Variant`][acokit.Variant].
        ants: ants per iteration.
        iterations: the most iterations the run makes.
        seed: the seed of the run's generator.
        params: parameter overrides applied to the variant.
        candidates: the candidate list length of a problem read from a file.
        optimum: the optimal tour length, for the gap (> 0; default: the known one, if any).
        time_limit: wall-clock seconds.
        on_iteration: called as ``f(colony, walks)`` after every iteration.

    Returns:
        The best tour found, its length and gap, and the run's history.

    Raises:
        ConfigError: ``optimum`` is not a finite number > 0, or a run option or the variant
            is refused.
        MapError: the file cannot be read as a symmetric TSPLIB instance.

    Examples:
        MMAS with 2-opt on eil51 (optimum 426, read from ``bestSolutions.txt`` beside it):

        ```python
        import acokit

        r = acokit.tsp.solve_tsp("tests/data/tsplib/eil51.tsp", variant="mmas-2opt",
                                 ants=30, iterations=100, seed=0)
        print(r.length, r.gap, r.path[:5])  # path: TSPLIB city ids from city 1
        ```
    """
    problem = load_problem(problem, candidates)
    if optimum is None:
        optimum, _ = known_optimum(problem)
    elif isinstance(optimum, bool) or not isinstance(optimum, int | float) or not optimum > 0:
        raise ConfigError(f"'optimum' must be a number > 0: {optimum!r}")
    elif not math.isfinite(optimum):
        raise ConfigError(f"'optimum' must be finite: {optimum!r}")
    return run(problem, variant, ants, iterations, seed, params, time_limit, optimum, on_iteration)


def result_dict(result: Result, problem: TSPProblem) -> dict[str, Any]:
    """JSON-ready summary of a TSP result: the grid keys plus ``tour`` and the instance."""
    out = result.to_dict()
    out.update(
        problem="tsp",
        instance=problem.name,
        n_cities=problem.n_nodes,
        tour=result.path,
        candidates=problem.n_slots,
    )
    return out


def summary(result: Result, problem: TSPProblem) -> str:
    """One line for a human: the tour's length, its gap and the time."""
    head = f"{result.variant}: {problem.name} ({problem.n_nodes} cities)"
    if not result.success:
        return f"{head}: no tour ({result.reason}); {result.time_s:.3f} s"
    gap = ""
    if result.gap is not None:
        gap = f", optimum {result.optimum:g} (gap {100 * result.gap:+.2f}%)"
    return (
        f"{head}: length {result.length:g}{gap}, {result.time_s:.3f} s, "
        f"best found in iteration {result.convergence_iteration + 1}"
    )
