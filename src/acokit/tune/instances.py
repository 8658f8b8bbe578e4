"""Tuning instances (grid scenarios or TSPLIB files) and the evaluation of one run on one.

A run's cost is its relative gap to the instance's known optimum, `length / optimum - 1`;
a run that finds no solution costs `failure_cost`. Costs are what the tuner averages and the
racing test compares, so every instance needs a known optimum.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from acokit.errors import ConfigError
from acokit.experiments.spec import Budget, DatasetRef
from acokit.grid import Grid, GridProblem, astar
from acokit.limits import read_file
from acokit.variant import PluginSpec, Variant

#: Lengths closer than this to the optimum are optimal. Distinct grid path lengths a + b*sqrt(2)
#: under 1000 differ by far more; a .scen file gives optima to 8 decimals.
LENGTH_TOLERANCE = 1e-6
#: Iterations of a run whose budget is in seconds: enough never to be the limit in practice,
#: few enough that the per-iteration history arrays stay small.
SECONDS_BUDGET_ITERATIONS = 100_000


@attrs.frozen(eq=False)
class TuneInstance:
    """One problem instance: a grid (map, start, goal) or a TSPLIB file, with its optimum."""

    id: str
    kind: str  # "grid" or "tsp"
    optimum: float
    grid: Grid | None = None
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None
    path: str | None = None

    def fingerprint(self) -> tuple:
        """What makes two instances the same problem, wherever they were read from."""
        if self.kind == "tsp":
            return ("tsp", read_file(self.path, "TSPLIB", ConfigError))
        return ("grid", self.grid.free.tobytes(), self.grid.free.shape, self.start, self.goal)


def load_instances(entries: list[Any], key: str) -> list[TuneInstance]:
    """The instances of a spec's `train` or `test` list: built-in dataset names, Moving AI
    paths or tables (as in experiment specs), and `.tsp` files."""
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"tune spec key '{key}' must be a non-empty list of datasets or .tsp "
                          f"files: {entries!r}")  # fmt: skip
    out: list[TuneInstance] = []
    for entry in entries:
        if isinstance(entry, str) and entry.endswith(".tsp"):
            out.append(_tsp_instance(entry, key))
        else:
            try:
                ref = DatasetRef.of(entry)
            except ConfigError as exc:
                raise ConfigError(str(exc).replace("experiment spec key 'datasets'",
                                                   f"tune spec key '{key}'")) from None  # fmt: skip
            out.extend(_grid_instances(ref))
    kinds = sorted({i.kind for i in out})
    if len(kinds) > 1:
        raise ConfigError(f"tune spec key '{key}' mixes problem kinds ({', '.join(kinds)}); a tune "
                          "is over one kind")  # fmt: skip
    seen: set[str] = set()
    for inst in out:
        if inst.id in seen:
            raise ConfigError(f"tune spec key '{key}' lists instance '{inst.id}' twice")
        seen.add(inst.id)
    return out


def _grid_instances(ref: DatasetRef) -> list[TuneInstance]:
    out = []
    for inst in ref.load().instances:
        optimum = inst.optimum
        if optimum is None:
            optimum, _ = astar(GridProblem(inst.grid, inst.start, inst.goal))
        if not math.isfinite(optimum):
            continue  # an unreachable goal says nothing about a configuration
        out.append(TuneInstance(f"{ref.name}/{inst.id}", "grid", float(optimum), grid=inst.grid,
                                start=inst.start, goal=inst.goal))  # fmt: skip
    return out


def _tsp_instance(path: str, key: str) -> TuneInstance:
    from acokit.tsp.solve import known_optimum

    if not Path(path).is_file():
        raise ConfigError(f"tune spec key '{key}': TSP file not found: {path}")
    optimum, _ = known_optimum(_tsp_problem(str(Path(path).resolve())))
    if optimum is None:
        raise ConfigError(f"tune spec key '{key}': {path} has no known optimum (NAME.opt.tour or a "
                          "bestSolutions.txt line beside it); tuning compares gaps")  # fmt: skip
    return TuneInstance(Path(path).stem, "tsp", float(optimum), path=str(Path(path).resolve()))


@functools.lru_cache(maxsize=32)
def _tsp_problem(path: str):
    from acokit.tsp.problem import TSPProblem

    return TSPProblem(path)


def problem_of(instance: TuneInstance):
    if instance.kind == "tsp":
        return _tsp_problem(instance.path)
    return GridProblem(instance.grid, instance.start, instance.goal)


@attrs.frozen(eq=False)
class Run:
    """One run of a configuration on an instance: everything a worker needs."""

    plugins: tuple[PluginSpec, ...]
    instance: TuneInstance
    budget: Budget
    seed: int
    time_limit: float | None
    failure_cost: float
    registry: Any = None  # None: the installed catalogue
    tag: Any = None  # the caller's bookkeeping, returned with the result


def evaluate(run: Run) -> dict[str, Any]:
    """Run one configuration on one instance: cost, length, gap, success, seconds."""
    from acokit.solving import run as solve_run

    variant = Variant.compose(run.plugins, "candidate", run.registry)
    r = solve_run(problem_of(run.instance), variant, run.budget.ants, run.budget.max_iterations,
                  run.seed, None, run.time_limit, run.instance.optimum, None,
                  run.registry, **run.budget.limits())  # fmt: skip
    gap = float(r.length) / run.instance.optimum - 1.0 if r.success else math.inf
    if abs(float(r.length) - run.instance.optimum) <= LENGTH_TOLERANCE:
        gap = 0.0  # an optimal path: summed in another order, or a .scen optimum's 8 decimals
    return {"tag": run.tag, "instance": run.instance.id, "success": bool(r.success),
            "length": float(r.length), "gap": gap,
            "cost": gap if r.success else run.failure_cost, "time_s": float(r.time_s)}  # fmt: skip


def budget_of(value: Any, key: str = "budget") -> tuple[Budget, float | None]:
    """A run's budget: `"ANTS-ITERATIONS"`, a table of an experiment budget's keys
    (`{ ants = N, cpu_s = S }` CPU seconds of the run, `evaluations = E` walks constructed,
    `ant_steps = A`, `iterations = K`: the first reached ends the run, see
    `acokit.experiments.Budget`), or `{ ants = N, seconds = S }`: wall-clock seconds (as many
    iterations as fit, at most `SECONDS_BUDGET_ITERATIONS`). A CPU or wall budget makes the
    result depend on the machine's speed."""
    if isinstance(value, Mapping) and "seconds" not in value:
        try:
            return Budget.parse(value), None
        except ConfigError as exc:
            raise ConfigError(str(exc).replace("experiment spec key 'budgets'",
                                               f"tune spec key '{key}'")) from None  # fmt: skip
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - {"ants", "seconds"})
        if unknown or "ants" not in value:
            raise ConfigError(f"tune spec key '{key}' is 'ANTS-ITERATIONS', a table of ants and "
                              f"iterations, cpu_s, evaluations or ant_steps, or "
                              f"{{ ants = N, seconds = S }}: {dict(value)!r}")  # fmt: skip
        seconds = value["seconds"]
        if isinstance(seconds, bool) or not isinstance(seconds, int | float) or not 0 < seconds < math.inf:
            raise ConfigError(f"tune spec key '{key}.seconds' must be a number > 0: {seconds!r}")
        ants = value["ants"]
        if isinstance(ants, bool) or not isinstance(ants, int) or ants < 1:
            raise ConfigError(f"tune spec key '{key}.ants' must be a whole number >= 1: "
                              f"{value['ants']!r}")  # fmt: skip
        return Budget(ants, SECONDS_BUDGET_ITERATIONS), float(seconds)
    try:
        return Budget.parse(value), None
    except ConfigError as exc:
        raise ConfigError(str(exc).replace("experiment spec key 'budgets'",
                                           f"tune spec key '{key}'")) from None  # fmt: skip


def run_all(runs: list[Run], workers: int | None = None, scheduler: str | None = None,
            local_dask: int | None = None, client: Any = None) -> list[dict[str, Any]]:  # fmt: skip
    """Every run's result, in the order of `runs`, computed where the options say (a local
    process pool by default, this process with 1 worker, or Dask)."""
    from acokit.experiments.runner import executor

    results: list[dict[str, Any] | None] = [None] * len(runs)
    with executor(workers, scheduler, local_dask, client, len(runs), evaluate) as ex:
        pending = list(enumerate(runs))
        in_flight: dict[Any, int] = {}
        while pending or in_flight:
            while pending and len(in_flight) < ex.capacity:
                i, run = pending.pop(0)
                in_flight[ex.submit(run)] = i
            for fut in ex.wait_first(list(in_flight)):
                results[in_flight.pop(fut)] = fut.result()
    return results


def registry_for_runs(registry: Any) -> Any:
    """None for the installed catalogue (workers load their own), else the registry itself."""
    from acokit.catalogue import catalogue

    return None if registry is None or registry is catalogue() else registry
