"""Tuning instances (grid scenarios or TSPLIB files, as experiments'
[`Instance`][acokit.experiments.datasets.Instance]s) and the evaluation of one run on one.

A run's cost is its relative gap to the instance's known optimum, `length / optimum - 1`;
a run that finds no solution costs `failure_cost`. Costs are what the tuner averages and the
racing test compares, so every instance needs a known optimum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from acokit.catalogue import catalogue
from acokit.errors import ConfigError
from acokit.experiments.budgets import Budget
from acokit.experiments.datasets import Instance, load_dataset
from acokit.experiments.runner import RunTask, execute, executor
from acokit.experiments.spec import DatasetRef
from acokit.grid import GridProblem, astar
from acokit.limits import read_file
from acokit.solving import is_seconds
from acokit.variant import PluginSpec, Variant

#: Lengths closer than this to the optimum are optimal. Distinct grid path lengths a + b*sqrt(2)
#: under 1000 differ by far more; a .scen file gives optima to 8 decimals.
LENGTH_TOLERANCE = 1e-6
#: Iterations of a run whose budget is in seconds: enough never to be the limit in practice,
#: few enough that the per-iteration history arrays stay small.
SECONDS_BUDGET_ITERATIONS = 100_000


def load_instances(entries: list[Any], key: str) -> list[Instance]:
    """The instances of a spec's `train` or `test` list: built-in dataset names, Moving AI
    paths or tables (as in experiment specs), and `.tsp` files."""
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"tune spec key '{key}' must be a non-empty list of datasets or .tsp "
                          f"files: {entries!r}")  # fmt: skip
    out: list[Instance] = []
    for entry in entries:
        if isinstance(entry, str) and entry.endswith(".tsp"):
            out.append(_tsp_instance(entry, key))
        else:
            try:
                ref = DatasetRef.of(entry)
            except ConfigError as exc:
                raise ConfigError(str(exc).replace("experiment spec key 'datasets'",
                                                   f"tune spec key '{key}'")) from None  # fmt: skip
            out.extend(_dataset_instances(ref, key))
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


def _dataset_instances(ref: DatasetRef, key: str) -> list[Instance]:
    """A dataset's instances (grid, or TSP as the ``tsplib`` set), each with its optimum."""
    out = []
    for inst in ref.load().instances:
        optimum = inst.optimum
        if optimum is None and inst.kind == "tsp":
            raise ConfigError(f"tune spec key '{key}': {inst.map_name} of dataset '{ref.name}' has "
                              "no known optimum; tuning compares gaps")  # fmt: skip
        if optimum is None:
            optimum, _ = astar(GridProblem(*inst.cells()))
        if not math.isfinite(optimum):
            continue  # an unreachable goal says nothing about a configuration
        out.append(attrs.evolve(inst, id=f"{ref.name}/{inst.id}", optimum=float(optimum)))
    return out


def _tsp_instance(path: str, key: str) -> Instance:
    if not Path(path).is_file():
        raise ConfigError(f"tune spec key '{key}': TSP file not found: {path}")
    (inst,) = load_dataset(str(Path(path).resolve()), Path(path).stem).instances
    if inst.optimum is None:
        raise ConfigError(f"tune spec key '{key}': {path} has no known optimum (NAME.opt.tour or a "
                          "bestSolutions.txt line beside it); tuning compares gaps")  # fmt: skip
    return attrs.evolve(inst, id=Path(path).stem, optimum=float(inst.optimum))


def _file(instance: Instance) -> Path:
    """The TSPLIB file a TSP tuning instance was read from (tuning reads every one from a
    file: its digest takes the file's bytes)."""
    path = instance.cities().path
    if path is None:
        raise ConfigError(f"TSP instance {instance.id} was read from no file")
    return path


def fingerprint(instance: Instance) -> tuple:
    """What makes two tuning instances the same problem, as the tune stores' digests have
    always taken it: a TSP's file bytes, a grid's cells, start and goal."""
    if instance.kind == "tsp":
        return ("tsp", read_file(_file(instance), "TSPLIB", ConfigError))
    grid, start, goal = instance.cells()
    return ("grid", grid.free.tobytes(), grid.free.shape, start, goal)


@attrs.frozen(eq=False)
class Run:
    """One run of a configuration on an instance: everything a worker needs."""

    plugins: tuple[PluginSpec, ...]
    instance: Instance
    budget: Budget
    seed: int
    time_limit: float | None
    failure_cost: float
    registry: Any = None  # None: the installed catalogue
    tag: Any = None  # the caller's bookkeeping, returned with the result


def evaluate(run: Run) -> dict[str, Any]:
    """Run one configuration on one instance (`acokit.experiments.runner.execute`, as an
    experiment runs it): cost, length, gap, success, seconds."""
    inst = run.instance
    variant = Variant.compose(run.plugins, "candidate", run.registry)
    row = execute(RunTask(task=0, variant=variant.name, definition=variant, dataset=inst.dataset,
                          instance=inst.id, case=inst, budget=run.budget, repetition=0,
                          seed=run.seed, time_limit=run.time_limit, corner="strict",
                          optimum=inst.optimum, registry=run.registry))  # fmt: skip
    gap = row["length"] / inst.optimum - 1.0 if row["success"] else math.inf
    if abs(row["length"] - inst.optimum) <= LENGTH_TOLERANCE:
        gap = 0.0  # an optimal path: summed in another order, or a .scen optimum's 8 decimals
    return {"tag": run.tag, "instance": inst.id, "success": row["success"],
            "length": row["length"], "gap": gap,
            "cost": gap if row["success"] else run.failure_cost, "time_s": row["time_s"]}  # fmt: skip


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
        if not is_seconds(seconds):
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
    results: dict[int, dict[str, Any]] = {}
    with executor(workers, scheduler, local_dask, client, len(runs), evaluate) as ex:
        pending = list(enumerate(runs))
        in_flight: dict[Any, int] = {}
        while pending or in_flight:
            while pending and len(in_flight) < ex.capacity:
                i, run = pending.pop(0)
                in_flight[ex.submit(run)] = i
            for fut in ex.wait_first(list(in_flight)):
                results[in_flight.pop(fut)] = fut.result()
    return [results[i] for i in range(len(runs))]


def registry_for_runs(registry: Any) -> Any:
    """None for the installed catalogue (workers load their own), else the registry itself."""
    return None if registry is None or registry is catalogue() else registry
