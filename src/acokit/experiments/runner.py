"""Run an experiment: expand the spec into runs, skip those in the store, execute the rest on a
local process pool (default), in this process, or on Dask distributed, and store each result as
it arrives.

Results do not depend on the executor or the worker count: a run's seed comes from
(master seed, variant, instance, repetition) only (`acokit.experiments.spec.run_seed`).

A run is claimed in the store just before it is handed to a worker
([`Store.claim`][acokit.experiments.store.Store.claim]), so several sweeps of one spec on one
store, started at once, share the runs instead of each doing all of them; a sweep whose own runs
are done waits for the runs others hold, and redoes those of a sweep that died. Pool workers
exit when their parent process dies (even by ``kill -9``).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import hashlib
import importlib.metadata
import json
import math
import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import attrs
import numpy as np
import pandas as pd

from acokit._version import __version__
from acokit.catalogue import catalogue
from acokit.errors import ConfigError
from acokit.experiments.budgets import NO_POINT, Budget
from acokit.experiments.datasets import Dataset, Instance
from acokit.experiments.spec import ExperimentSpec, VariantRef, run_seed
from acokit.experiments.store import BUSY, CLAIMED, Store
from acokit.grid import GridProblem, astar
from acokit.solving import run, solve
from acokit.tsp.problem import TSPProblem
from acokit.variant import Variant


@attrs.frozen(eq=False)
class RunTask:
    """One run: everything a worker needs, nothing it must look up (so remote workers need
    only acokit and the plugins installed, not the data files)."""

    task: int
    variant: str
    definition: Variant
    dataset: str
    instance: str
    #: The instance itself (grid or TSP): what its problem is built from, on the worker.
    case: Instance
    budget: Budget
    repetition: int
    seed: int
    time_limit: float | None
    corner: str
    #: The instance's exact optimum (grid: A*, this corner rule, inf: unreachable; TSP: the
    #: published optimum), once known.
    optimum: float | None = None
    #: Where the variant's plugin names are looked up; None: the installed catalogue (which
    #: a worker loads itself).
    registry: Any = None

    @property
    def key(self) -> tuple[str, str, int, str]:
        return (self.variant, self.instance, self.seed, self.budget.label)


def acokit_version() -> str:
    try:
        return importlib.metadata.version("acokit")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        return __version__


def load_datasets(spec: ExperimentSpec) -> list[Dataset]:
    return [d.load() for d in spec.datasets]


def expand(spec: ExperimentSpec, datasets: list[Dataset] | None = None) -> list[RunTask]:
    """Every run of the spec, in a fixed order: dataset, budget, variant, instance, repetition."""
    datasets = load_datasets(spec) if datasets is None else datasets
    tasks: list[RunTask] = []
    for ds in datasets:
        for budget in spec.budgets:
            for v in spec.variants:
                for inst in ds.instances:
                    for rep in range(spec.repetitions):
                        tasks.append(_task(len(tasks), spec, v, inst, budget, rep))
    return tasks


def _task(index: int, spec: ExperimentSpec, v: VariantRef, inst: Instance, budget: Budget,
          rep: int) -> RunTask:  # fmt: skip
    return RunTask(
        task=index, variant=v.label, definition=v.variant, dataset=inst.dataset,
        instance=inst.id, case=inst, budget=budget, repetition=rep,
        seed=run_seed(spec.seed, v.label, inst.id, rep, spec.common_random_numbers),
        time_limit=spec.time_limit,
        corner=spec.corner,
    )  # fmt: skip


def spec_hash(spec: ExperimentSpec, datasets: list[Dataset]) -> str:
    """Hash of the spec's result-deciding content and of every instance (map cells, cities
    and a TSP instance's optimum included)."""
    h = hashlib.sha256(json.dumps(spec.canonical(), sort_keys=True).encode())
    for ds in datasets:
        for inst in ds.instances:
            h.update(inst.fingerprint())
            if inst.kind == "tsp":  # a grid's optimum is A*'s, decided by the cells
                h.update(f"|{inst.id}|{inst.optimum}|".encode())
    return h.hexdigest()


_WARM: set[str] = set()
#: Five cities on which a TSP variant is warmed up.
_WARM_CITIES = np.array([[0, 0], [3, 0], [3, 2], [1, 3], [0, 2]])


def warm_up(definition: Variant, corner: str = "strict", kind: str = "grid",
            registry: Any = None) -> None:  # fmt: skip
    """Run a variant once on a tiny problem of ``kind`` so that compiling (numba) is not
    timed in a run."""
    # a registry travels to a worker with every run: its plugin classes, not its identity
    classes = (
        ""
        if registry is None
        else ",".join(
            f"{c.__module__}.{c.__qualname__}"
            for c in map(registry.plugin_class, definition.names())
        )
    )
    key = f"{definition.describe()}|{corner}|{kind}|{classes}"
    if key in _WARM:
        return
    if kind == "tsp":
        run(TSPProblem.from_coords(_WARM_CITIES), definition, 2, 2, 0, registry=registry)
    else:
        solve(np.ones((3, 3), dtype=bool) == 0, (0, 0), (2, 2), variant=definition, ants=2,
              iterations=2, seed=0, corner=corner, registry=registry)  # fmt: skip
    _WARM.add(key)


def _solve(task: RunTask) -> Any:
    """The run's result: on a grid through `acokit.solve` (an unreachable goal fails at once),
    on a TSP through `acokit.run`."""
    budget, case = task.budget, task.case
    if case.kind == "tsp":
        return run(case.problem(), task.definition, budget.ants, budget.max_iterations,
                   task.seed, None, task.time_limit, task.optimum, None, task.registry,
                   **budget.limits())  # fmt: skip
    return solve(
        *case.cells(), variant=task.definition, ants=budget.ants,
        iterations=budget.max_iterations, seed=task.seed, corner=task.corner,
        time_limit=task.time_limit, optimum=task.optimum, registry=task.registry,
        **budget.limits(),
    )  # fmt: skip


def execute(task: RunTask) -> dict[str, Any]:
    """Run one task (in any process), grid or TSP, and return its row (a TSP row's ``path``
    is the tour as TSPLIB city ids from city 1, its start and goal `NO_POINT`)."""
    case = task.case
    warm_up(task.definition, task.corner, case.kind, task.registry)
    budget = task.budget
    r = _solve(task)
    start, goal = case.cells()[1:] if case.kind == "grid" else (NO_POINT, NO_POINT)
    return {
        "task": task.task, "variant": task.variant, "dataset": task.dataset,
        "instance": task.instance, "map": case.map_name,
        "start_x": start[0], "start_y": start[1], "goal_x": goal[0], "goal_y": goal[1],
        "budget": budget.label, "ants": budget.ants,
        "iterations": budget.max_iterations, "repetition": task.repetition, "seed": task.seed,
        "success": bool(r.success), "length": float(r.length), "turns": int(r.turns),
        "time_s": float(r.time_s),
        "optimum": None if r.optimum is None else float(r.optimum),
        "gap": None if r.gap is None else float(r.gap),
        "convergence_iteration": int(r.convergence_iteration),
        "iterations_run": int(r.iterations_run),
        "timed_out": r.timed_out,
        "reason": r.reason, "path": r.path,
        # float64 -> float, as float(x) each; a CPU budget's iterations are a cap of 100,000:
        # an unreachable goal's NaN history is cut to the iterations run (none)
        "history_best": (r.history_best if budget.iterations is not None
                         else r.history_best[: r.iterations_run]).tolist(),
        "cpu_s": float(r.cpu_s), "evaluations": int(r.evaluations), "ant_steps": int(r.steps),
        # cumulative per iteration; CPU to 0.1 us, so that the stored JSON stays short
        "history_cpu_s": r.history_cpu_s.round(7).tolist(),
        "history_evaluations": r.history_evaluations.tolist(),
    }  # fmt: skip


def references(datasets: list[Dataset], corner: str = "strict") -> list[dict[str, Any]]:
    """The reference rows: per grid instance A*'s optimum, turns of its path and its time;
    per TSP instance of known optimum that optimum (no turns, no time)."""
    out = []
    for ds in datasets:
        for inst in ds.instances:
            if inst.kind == "tsp":
                if inst.optimum is not None:
                    out.append({"dataset": ds.name, "instance": inst.id, "map": inst.map_name,
                                "optimum": inst.optimum, "turns": 0, "time_s": None})  # fmt: skip
                continue
            problem = GridProblem(*inst.cells(), corner=corner)
            t0 = time.perf_counter()
            length, route = astar(problem)
            dt = time.perf_counter() - t0
            out.append({
                "dataset": ds.name, "instance": inst.id, "map": inst.map_name,
                "optimum": length if math.isfinite(length) else None,
                "turns": problem.route_turns(route) if route is not None else 0, "time_s": dt,
            })  # fmt: skip
    return out


#: How often a pool worker checks that its parent is alive, and how often a sweep waiting
#: for runs claimed by another process looks at the store again (seconds).
PARENT_CHECK_S = 0.5
POLL_S = 0.25


def _init_worker(parent: int) -> None:
    """Pool worker set-up: Ctrl-C is the parent's to handle, and the worker exits as soon as
    its parent dies (a killed parent cannot shut its pool down; without this the workers
    would wait on their task queue for ever)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with, args=(parent,), daemon=True, name="acokit-parent").start()


def _exit_with(parent: int) -> None:
    while os.getppid() == parent:  # an orphan is re-parented (to init or a subreaper)
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


class _PartialBatch(Exception):
    """A task of a batch raised: the results of the tasks before it, and what it raised."""

    def __init__(self, done: list, error: BaseException) -> None:
        super().__init__(done, error)
        self.done, self.error = done, error


def _run_all(fn: Callable[[Any], Any], tasks: list) -> list:
    """``fn`` over ``tasks``, in one call (a batch travels to a worker as one message)."""
    done = []
    for task in tasks:
        try:
            done.append(fn(task))
        except Exception as exc:
            raise _PartialBatch(done, exc) from exc  # a pool shows the worker's traceback
    return done


def _results(futures: list) -> Iterator[Any]:
    """The results of finished batches, in order; if a task raised, every result finished
    before it (in its batch and in the others), then its error."""
    error = None
    for fut in futures:
        try:
            yield from fut.result()
        except _PartialBatch as partial:
            yield from partial.done
            if error is None:
                error = partial.error
                if partial.__cause__ is not error:  # from a pool: the worker's traceback, as text
                    error.__cause__ = partial.__cause__
        except Exception as exc:  # the batch never ran (a worker died, a scheduler failed)
            error = error or exc
    if error is not None:
        raise error


class _Inline:
    """Runs each task in this process when it is submitted."""

    #: Most tasks per batch (see `submit_batch`): one, run by run, here.
    max_batch = 1

    def __init__(self, fn: Callable[[Any], Any] | None = None) -> None:
        self.fn = fn or execute

    @property
    def capacity(self) -> int:
        """How many tasks to keep submitted at once."""
        return 1

    def submit(self, task: Any) -> cf.Future:
        fut: cf.Future = cf.Future()
        fut.set_result(self.fn(task))
        return fut

    def submit_batch(self, tasks: list) -> cf.Future:
        """A future of ``[fn(task) for task in tasks]``."""
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(_run_all(self.fn, tasks))
        except _PartialBatch as partial:
            fut.set_exception(partial)
        return fut

    @staticmethod
    def wait_first(futures: list) -> set:
        return cf.wait(futures, return_when=cf.FIRST_COMPLETED).done

    def close(self) -> None:
        pass


class _Pool(_Inline):
    """A local process pool; workers fork from a parent whose plugin catalogue is loaded."""

    def __init__(self, workers: int, fn: Callable[[Any], Any] | None = None) -> None:
        super().__init__(fn)
        catalogue()  # load once here; forked workers inherit it
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
        self.pool = cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_init_worker, initargs=(os.getpid(),)
        )
        self.workers = workers

    #: A short run costs the pool about as much to send and return as to do.
    max_batch = 16

    @property
    def capacity(self) -> int:
        return 2 * self.workers  # one running and one queued per worker

    def submit(self, task: Any) -> cf.Future:
        return self.pool.submit(self.fn, task)

    def submit_batch(self, tasks: list) -> cf.Future:
        return self.pool.submit(_run_all, self.fn, tasks)

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Dask(_Inline):
    """A Dask distributed client."""

    def __init__(self, client: Any, fn: Callable[[Any], Any] | None = None) -> None:
        super().__init__(fn)
        self.client = client

    @property
    def capacity(self) -> int:
        return 2 * max(1, sum(self.client.nthreads().values()))

    def submit(self, task: Any) -> Any:
        return self.client.submit(self.fn, task, pure=False)

    def submit_batch(self, tasks: list) -> Any:
        return self.client.submit(_run_all, self.fn, tasks, pure=False)

    @staticmethod
    def wait_first(futures: list) -> set:
        from distributed import wait

        return wait(futures, return_when="FIRST_COMPLETED").done


#: Seconds to reach a Dask scheduler; as long again for it to answer as one (a server that is
#: not Dask may never answer, and distributed would wait for ever).
CONNECT_S = 10.0
#: Seconds to wait for a scheduler's first worker before saying it has none.
WORKER_WAIT_S = 60.0


def _scheduler_client(scheduler: str) -> Any:
    """A client of the Dask scheduler at `scheduler` that has at least one worker."""
    from distributed import Client

    _handshake(scheduler)
    try:
        client = Client(scheduler, timeout=f"{CONNECT_S}s")
    except (OSError, ValueError, TypeError) as exc:
        raise ConfigError(f"cannot reach Dask scheduler {scheduler!r}: {exc}") from None
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except TimeoutError:
        client.close()
        raise ConfigError(f"Dask scheduler {scheduler!r} has no workers after {WORKER_WAIT_S:g} s; "
                          f"start some (dask worker {scheduler}) or run without --scheduler") from None  # fmt: skip
    return client


def _handshake(scheduler: str) -> None:
    """Connect to `scheduler` and exchange Dask's handshake once, both within bounds (in a
    thread of its own: the caller may be inside an event loop, as in a notebook)."""
    import asyncio

    from distributed.comm import connect

    async def hello() -> None:
        comm = await asyncio.wait_for(connect(scheduler, timeout=CONNECT_S), 2 * CONNECT_S)
        await comm.close()

    with cf.ThreadPoolExecutor(1) as pool:
        try:
            pool.submit(asyncio.run, hello()).result()
        except TimeoutError:  # reached, but no Dask answer (connect's own timeout is not this)
            raise ConfigError(f"{scheduler!r} is not a Dask scheduler: it gave no Dask handshake "
                              f"within {2 * CONNECT_S:g} s") from None  # fmt: skip
        except (OSError, ValueError, TypeError) as exc:
            raise ConfigError(f"cannot reach Dask scheduler {scheduler!r}: {exc}") from None


@contextlib.contextmanager
def executor(workers: int | None = None, scheduler: str | None = None,
             local_dask: int | None = None, client: Any = None, tasks: int | None = None,
             fn: Callable[[Any], Any] | None = None, warm: Callable[[], None] | None = None
             ) -> Iterator[_Inline]:  # fmt: skip
    """Where tasks run: a Dask scheduler, a local Dask cluster, a client, a local process pool
    of ``workers`` (default: all cores, at most ``tasks``), or this process (1 worker).
    ``warm`` runs here first (compiling kernels once, before pool workers fork)."""
    cluster = own_client = None
    try:
        if scheduler is not None or local_dask is not None:
            from distributed import Client, LocalCluster

            if scheduler is not None:
                own_client = _scheduler_client(scheduler)
            else:
                cluster = LocalCluster(n_workers=local_dask, threads_per_worker=1,
                                       processes=True, dashboard_address=None)  # fmt: skip
                own_client = Client(cluster)
            yield _Dask(own_client, fn)
        elif client is not None:
            yield _Dask(client, fn)
        else:
            n = min(workers or os.cpu_count() or 1, tasks or os.cpu_count() or 1)
            if warm is not None:
                warm()
            pool = _Pool(n, fn) if n > 1 else _Inline(fn)
            try:
                yield pool
            finally:
                pool.close()
    finally:
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()


#: Seconds of runs sent to a worker at once, once the runs' own times are known: the cost of
#: a message is amortised, and finished runs still reach the store within a fraction of a
#: second (a run as long as this or longer travels alone).
BATCH_S = 0.03


def _shared_runs(
    db: Store, todo: list[RunTask], executor: _Inline
) -> Iterator[list[dict[str, Any]]]:
    """Rows of the runs of ``todo`` that this process claims, as they finish, a list at a
    time (those that finished together). Runs claimed by a live process are left to it; once
    ours are done, wait until those are finished too (so that the store holds every run on
    return), taking over any whose process died. A run that raised ends it, after the rows
    of every run that finished before it."""
    pending = deque(todo)
    others: list[RunTask] = []
    in_flight: dict[Any, list[RunTask]] = {}
    run_s, runs = 0.0, 0  # the runs' own times so far, for the batch size
    try:
        while pending or others or in_flight:
            while pending and len(in_flight) < executor.capacity:
                size = 1 if not runs else int(BATCH_S * runs / max(run_s, 1e-9))
                batch = _claim(db, pending, others, max(1, min(size, executor.max_batch)))
                if batch:
                    in_flight[executor.submit_batch(batch)] = batch
            if in_flight:
                done = executor.wait_first(list(in_flight))
                finished = [fut for fut in in_flight if fut in done]  # in submission order
                for fut in finished:
                    del in_flight[fut]
                rows: list[dict[str, Any]] = []
                error: Exception | None = None
                try:
                    rows.extend(_results(finished))
                except Exception as exc:  # after the rows before it: keep those first
                    error = exc
                if rows:
                    run_s, runs = run_s + sum(r["time_s"] for r in rows), runs + len(rows)
                    yield rows
                if error is not None:
                    raise error
            elif not pending:  # only runs held by other processes are left
                time.sleep(POLL_S)
                pending, others = deque(others), []
    finally:
        for fut in in_flight:
            fut.cancel()


def _claim(db: Store, pending: deque, others: list, size: int) -> list[RunTask]:
    """Up to ``size`` runs of ``pending`` claimed for this process; the ones a live process
    holds go to ``others``, finished ones are dropped."""
    batch: list[RunTask] = []
    while pending and len(batch) < size:  # one transaction for each try at the rest
        tasks = [pending.popleft() for _ in range(min(size - len(batch), len(pending)))]
        for task, state in zip(tasks, db.claim_all([t.key for t in tasks]), strict=True):
            if state == CLAIMED:
                batch.append(task)
            elif state == BUSY:
                others.append(task)
    return batch


def run_experiment(
    spec: ExperimentSpec | str | Path,
    store: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    local_dask: int | None = None,
    client: Any = None,
    progress: bool = False,
    on_result: Callable[[dict[str, Any]], None] | None = None,
) -> pd.DataFrame:
    """Run (or resume) an experiment; returns every run of the spec as a DataFrame.

    Args:
        spec: an [`ExperimentSpec`][acokit.experiments.spec.ExperimentSpec] or the path of its
            TOML file.
        store: SQLite results file; finished runs in it are skipped. None keeps results in memory.
        workers: local processes (default: all cores; 1 runs in this process).
        scheduler: address of a Dask scheduler (``tcp://HOST:PORT``) to run on instead.
        local_dask: start a local Dask cluster of this many worker processes and run on it.
        client: an existing ``distributed.Client`` to run on.
        progress: show a progress bar (runs done, rate, ETA) on stderr.

        on_result: called with each finished run's row, as it arrives.

    Returns:
        Every run of the spec, one row each (with the ``A*`` rows in ``attrs["reference"]``).

    Raises:
        ConfigError: more than one of ``scheduler``, ``local_dask`` and ``client``, fewer
            than 1 worker, or a spec that is refused.
        StoreError: ``store`` belongs to another experiment or is not an acokit store.
    """
    if not isinstance(spec, ExperimentSpec):
        spec = ExperimentSpec.from_toml(spec)
    chosen = [x is not None for x in (scheduler, local_dask, client)]
    if sum(chosen) > 1:
        raise ConfigError("choose one of 'scheduler', 'local_dask' and 'client'")
    if workers is not None and (workers < 1):
        raise ConfigError(f"'workers' must be >= 1: {workers!r}")
    if local_dask is not None and local_dask < 1:
        raise ConfigError(f"'local_dask' (workers) must be >= 1: {local_dask!r}")
    datasets = load_datasets(spec)
    tasks = expand(spec, datasets)
    digest = spec_hash(spec, datasets)
    db = Store.open(":memory:" if store is None else store, digest, acokit_version(),
                    spec.to_json())  # fmt: skip
    try:
        if not len(db.references()):
            db.add_references(references(datasets, spec.corner))
        done = db.done()
        refs = db.references()  # A* once per instance, not once per run
        optima = dict(zip(refs["instance"], refs["optimum"].fillna(math.inf), strict=True))
        todo = [attrs.evolve(t, optimum=optima.get(t.instance)) for t in tasks
                if t.key not in done]  # fmt: skip
        if todo:
            _sweep(db, todo, len(tasks), workers, scheduler, local_dask, client, progress,
                   on_result)  # fmt: skip
        return db.frame()
    finally:
        db.close()


def _sweep(db, todo, total, workers, scheduler, local_dask, client, progress, on_result) -> None:
    def warm() -> None:
        for definition, corner, kind in {(t.definition, t.corner, t.case.kind) for t in todo}:
            warm_up(definition, corner, kind)

    bar = _Progress(total, total - len(todo)) if progress else None
    try:
        with executor(workers, scheduler, local_dask, client, len(todo), execute, warm) as ex:
            for rows in _shared_runs(db, todo, ex):
                db.add_all(rows)
                for row in rows:
                    if on_result is not None:
                        on_result(row)
                    if bar is not None:
                        bar.advance()
    finally:
        db.release_claims()
        if bar is not None:
            bar.stop()


class _Progress:
    """A rich progress bar on stderr: runs done of total, runs per second, ETA."""

    def __init__(self, total: int, done: int) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,  # fmt: skip
            TimeRemainingColumn,
        )

        self.progress = Progress(
            TextColumn("runs"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"),
            TimeRemainingColumn(), console=Console(stderr=True), transient=False,
        )  # fmt: skip
        self.progress.start()
        self.task = self.progress.add_task("runs", total=total, completed=done, rate="")
        self.t0, self.n = time.perf_counter(), 0

    def advance(self) -> None:
        self.n += 1
        rate = self.n / max(time.perf_counter() - self.t0, 1e-9)
        self.progress.update(self.task, advance=1, rate=f"{rate:.1f} runs/s")

    def stop(self) -> None:
        self.progress.stop()
