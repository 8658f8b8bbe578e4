"""The generic colony engine: runs a variant's plugins through the phases of each iteration.

The engine knows problems only through `acokit.problem.Problem` and strategies only
through hooks (`acokit.hooks` assembles the plugins and calls them); it imports no strategy.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from acokit.catalogue import Registry, catalogue
from acokit.construction.parts import WalkPart, check_composition
from acokit.errors import ConfigError, PluginError
from acokit.hooks import PhaseHooks, assemble
from acokit.kernels import combine_factors, deposit
from acokit.limits import MAX_ANT_CELLS, MAX_WALK_BYTES, WALK_BYTES_PER_ANT_NODE
from acokit.plugin import Plugin
from acokit.problem import Problem
from acokit.variant import Variant
from acokit.walks import Solution, Walks


def check_counts(ants: Any, iterations: Any) -> None:
    """Raise ConfigError unless ``ants`` and ``iterations`` are whole numbers >= 1."""
    for name, value in (("ants", ants), ("iterations", iterations)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ConfigError(f"'{name}' must be a whole number >= 1: {value!r}")


@attrs.define(eq=False)
class Colony:
    """One run of one variant on one problem. Hooks read and write its public fields.

    Attributes:
        problem: the problem being solved.
        variant: the variant being run.
        n_ants: ants per iteration (``M`` of ``M-K``).
        n_iterations: the iteration budget (``K``).
        rng: the run's only random generator.
        tau: ``(n_nodes, n_slots)`` float64 pheromone.
        eta: ``(n_nodes, n_slots)`` float64 heuristic.
        iteration: 0-based index of the current iteration.
        best: the best [`Solution`][acokit.Solution] so far, None until an ant succeeds.
            Updated once per iteration, after the walks are measured and before evaporation
            and deposits, so every deposit hook sees this iteration's improvement. "Best"
            is [`Solution.better_than`][acokit.Solution.better_than]: shorter, ties (to
            1e-9) broken by fewer turns; a later equal solution does not replace it.
            Plugins read it (elitist and MMAS deposits, restarts) and must not modify it.
        iteration_best: best solution of the current iteration (None if none succeeded).
        best_iteration: the iteration that found ``best`` (-1 until one succeeds).
        steps: ant-steps taken so far (moves plus backtracks).
        plugins: the variant's plugin instances by name.
        hooks: the typed wrapper through which the engine calls the plugins' hooks.
        registry: the [`Registry`][acokit.Registry] the plugins came from.
    """

    problem: Problem
    variant: Variant
    n_ants: int
    n_iterations: int
    rng: np.random.Generator
    plugins: dict[str, Plugin]
    hooks: PhaseHooks
    tau: np.ndarray = attrs.field(factory=lambda: np.empty((0, 0)))
    eta: np.ndarray = attrs.field(factory=lambda: np.empty((0, 0)))
    iteration: int = 0
    best: Solution | None = None
    iteration_best: Solution | None = None
    best_iteration: int = -1
    steps: int = 0

    registry: Registry | None = None
    #: Set (to 1) when the run's time limit passes, by a timer thread: the walk kernels read
    #: it once per round and abandon the iteration (`run`).
    stop: np.ndarray = attrs.field(factory=lambda: np.zeros(1, np.uint8), init=False, repr=False)
    #: The last walk parts and the plugins that may reshape their routes: checked again only
    #: when a plugin hands over other parts (most give the same objects every iteration).
    _parts: list[WalkPart] = attrs.field(factory=list, init=False, repr=False)
    _shapers: list[str] = attrs.field(factory=list, init=False, repr=False)

    @classmethod
    def build(
        cls,
        problem: Problem,
        variant: Variant,
        ants: int,
        iterations: int,
        seed: Any,
        registry: Registry | None = None,
    ) -> Colony:
        """A colony of fresh plugin instances from ``registry`` (default: the catalogue).

        Args:
            problem: the problem to solve.
            variant: the plugins and their parameters.
            ants: ants per iteration (M).
            iterations: the most iterations (K).
            seed: the seed of the colony's generator.
            registry: where the variant's plugin names are looked up.

        Returns:
            The colony, not yet initialised (`run` initialises it).

        Raises:
            ConfigError: ants times nodes exceeds `MAX_ANT_CELLS`, or a plugin refuses its
                parameters or the problem.
        """
        check_counts(ants, iterations)
        if ants * problem.n_nodes > MAX_ANT_CELLS:  # refused before anything is allocated
            raise ConfigError(
                f"colony too large: ants x nodes = {ants} x {problem.n_nodes} exceeds the limit "
                f"MAX_ANT_CELLS = {MAX_ANT_CELLS} ({WALK_BYTES_PER_ANT_NODE} bytes per ant and "
                f"node, {MAX_WALK_BYTES // 1024**3} GiB)"
            )
        registry = registry or catalogue()
        plugins = assemble(variant, problem, registry)
        return cls(
            problem=problem,
            variant=variant,
            n_ants=int(ants),
            n_iterations=int(iterations),
            rng=np.random.default_rng(seed),
            plugins={p.name: p for p in plugins},
            hooks=PhaseHooks(plugins),
            registry=registry,
        )

    def walk(self) -> Walks:
        """This iteration's walks, as built (before post-walk, measuring and deposits): the
        problem's kernel composed with the walk steps of the construction rule and of the
        other plugins, over the product of every transition factor.

        Returns:
            The walks, not yet measured.
        """
        return self._walk(self._walk_parts())

    def _walk_parts(self) -> list[WalkPart]:
        parts = [self.hooks.construction(self), *self.hooks.walk_steps(self)]
        if len(parts) != len(self._parts) or any(
            a is not b for a, b in zip(parts, self._parts, strict=True)
        ):  # fmt: skip
            check_composition(parts[0], parts[1:], getattr(self.problem, "walk_context", None))
            self._parts, self._shapers = parts, self._route_shapers(parts)
        return parts

    def _walk(self, parts: list[WalkPart]) -> Walks:
        factors = self.hooks.transition_factors(self)
        edge, turn = combine_factors(factors, self.problem.n_nodes, self.problem.n_slots)
        return self.problem.construct(self, parts, edge, turn)

    def _route_shapers(self, parts: list[WalkPart]) -> list[str]:
        """Plugins that may rewrite routes after the kernel made them: a ``moved`` step that
        says it does (``Steps.rewrites_routes``; ACS's local update leaves the route alone)
        or a post-walk hook. The kernel checks every move it makes itself."""
        moving = {p.plugin for p in parts if p.steps.rewrites_routes}
        return [
            p.name for p in self.plugins.values()
            if p.name in moving or hasattr(p, "acokit_post_walk")
        ]  # fmt: skip

    def _check_routes(self, walks: Walks, shapers: list[str]) -> None:
        """Every route legal before anything deposits on it (a plugin's bug stops the run
        with its name, instead of laying pheromone on moves that do not exist)."""
        bad = self.problem.illegal_route(walks)
        if bad is not None:
            k, why = bad
            raise PluginError(
                f"walk {k} is not a legal route after the walk steps and post-walk of "
                f"{', '.join(shapers)}: {why}"
            )

    def initialize(self) -> None:
        """Set the initial pheromone and the heuristic from the plugins that claim them, then let
        every plugin's ``initialize`` hook run (`run` calls it first).
        """
        self.tau = self.hooks.initial_pheromone(self)
        self.eta = self.hooks.heuristic(self)
        self.hooks.initialize(self)

    def step(self) -> Walks:
        """One iteration: walks, post-walk, checks, measure, deposit.

        Returns:
            The iteration's walks, measured.
        """
        parts = self._walk_parts()
        walks = self._walk(parts)
        self._check_stop()
        self.steps += walks.steps
        self.hooks.post_walk(self, walks)
        self._check_stop()
        if self._shapers:
            self._check_routes(walks, self._shapers)
        self.problem.measure(walks)
        self._record(walks)
        self.hooks.evaporate(self)
        self._deposit(walks)
        self.hooks.after_deposit(self, walks)
        return walks

    def _check_stop(self) -> None:
        if self.stop[0]:  # the time limit passed in the walk or post-walk
            raise _Abandoned

    def _record(self, walks: Walks) -> None:
        ranked = walks.ranked()
        self.iteration_best = walks.solution(ranked[0]) if ranked.size else None
        if self.iteration_best is not None and self.iteration_best.better_than(self.best):
            self.best = self.iteration_best
            self.best_iteration = self.iteration

    def _deposit(self, walks: Walks) -> None:
        selection = self.hooks.deposit_selection(self, walks)
        ants, kept = selection.ants, selection.solutions
        weights = np.asarray(selection.weights)  # the hooks' wrapper gives one per ant
        if not (ants.size or kept):
            return
        lengths, turns = walks.lengths[ants], walks.turns[ants]
        if kept:  # through lists: for a few values, faster than np.concatenate
            lengths = np.array([*lengths.tolist(), *(s.length for s, _ in kept)])
            turns = np.array([*turns.tolist(), *(s.turns for s, _ in kept)], np.int64)
            weights = np.array([*weights.tolist(), *(w for _, w in kept)])
        amounts = self.hooks.deposit_amount(self, lengths, turns) * weights
        edges, counts = self._edges(walks, ants, [s.route for s, _ in kept])
        deposit(self.tau, edges, np.repeat(amounts, counts))

    def _edges(self, walks: Walks, ants: np.ndarray, routes: list[np.ndarray]) -> tuple:
        """The edges of walks ``ants``, then of ``routes``, one after the other, and how many
        belong to each. A problem's optional batch forms take them all in one call (the
        walks' rows read in place)."""
        if not (ants.size and hasattr(self.problem, "edges_of_nodes")):
            return self._route_edges([walks.routes[k, : walks.sizes[k]] for k in ants] + routes)
        nodes = walks.routes.reshape(-1)
        starts = ants * walks.routes.shape[1]
        ends = starts + walks.sizes[ants]
        if routes:  # laid after the walks' rows (bounds through lists, as above)
            starts, ends, base = starts.tolist(), ends.tolist(), nodes.size
            for route in routes:
                starts.append(base)
                base += len(route)
                ends.append(base)
            nodes = np.concatenate([nodes, *routes])
            starts, ends = np.array(starts), np.array(ends)
        return self.problem.edges_of_nodes(nodes, starts, ends)

    def _route_edges(self, routes: list[np.ndarray]) -> tuple:
        many = getattr(self.problem, "edges_of_routes", None)
        if many is not None:  # optional batch form of edges_of: one call for all routes
            return many(routes)
        each = [self.problem.edges_of(r) for r in routes]
        return np.concatenate(each), [e.size for e in each]

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) the kernels of this variant on this kind of
        problem before a run's clock starts, so that ``time_s`` measures the algorithm.

        Once per process for each problem type and composition (plugin names and parameter
        values, which may decide which kernels run): the problem's own ``warm_up`` if it has
        one, then one iteration of a throwaway colony of at most `WARM_UP_ANTS` ants (fresh
        plugins, its own generator), which reaches the kernels of every phase with the real
        run's argument types. A kernel that this iteration does not reach (one behind a restart, or behind the first ant to
        reach the goal when none of its ants did) still compiles inside the clock.
        """
        key = (type(self.problem), tuple(
            (spec.name, tuple((k, repr(v)) for k, v in spec.params)) for spec in self.variant.plugins
        ))  # fmt: skip
        if key in _WARM:
            return
        problem_warm_up = getattr(self.problem, "warm_up", None)
        if problem_warm_up is not None:
            problem_warm_up()
        # a few ants reach the same kernels with the same types: the whole colony made the
        # untimed warm-up as long as an iteration, outside any time limit
        ants = min(self.n_ants, WARM_UP_ANTS)
        scratch = Colony.build(self.problem, self.variant, ants, 1, 0, self.registry)
        scratch.initialize()
        scratch.step()
        _WARM.add(key)

    def run(
        self,
        time_limit: float | None = None,
        on_iteration: Callable[[Colony, Walks], None] | None = None,
        *,
        cpu_s: float | None = None,
        evaluations: int | None = None,
        ant_steps: int | None = None,
    ) -> RunTrace:
        """Initialize and iterate, at most ``n_iterations`` times.

        A budget ends the run at the end of the iteration that reaches it: ``cpu_s`` CPU
        seconds, ``evaluations`` walks constructed, ``ant_steps`` ant-steps (moves plus
        backtracks). ``time_limit`` wall seconds (``timed_out`` is then set) also holds inside
        an iteration: when it passes during the walks (the kernels poll `stop` once per round)
        or the post-walk, that iteration is abandoned and not recorded (pheromone that ACS's
        local update already changed in it stays changed); a limit that passes in a later
        phase ends the run after that iteration. Clocks and counters start, like ``time_s``,
        at the initialization, after the history arrays are allocated.

        CPU time is ``time.thread_time()``, the CPU of the thread that runs the colony: the walk
        kernels run in it (numba, not parallel), and it charges a run alone whether runs go to
        worker processes, to threads of one Dask worker, or beside a progress bar's thread
        (``process_time`` would count every thread of the process).

        Args:
            time_limit: wall-clock seconds, or None.
            on_iteration: called as ``f(colony, walks)`` after every recorded iteration.
            cpu_s: CPU-seconds budget, or None.
            evaluations: budget in walks constructed, or None.
            ant_steps: budget in ant steps, or None.

        Returns:
            The per-iteration history, the time taken and what stopped the run.
        """
        self.warm_up()
        trace = RunTrace(self.n_iterations)  # K entries each: for a huge K, not the run's time
        self.stop[0] = 0
        timer = None
        if time_limit is not None:  # daemon: never keeps a process alive
            timer = threading.Timer(time_limit, self.stop.fill, (1,))
            timer.daemon = True
        start, cpu0 = time.perf_counter(), time.thread_time()
        if timer is not None:
            timer.start()
        try:
            evals = self._iterate(trace, start, cpu0, time_limit, on_iteration, cpu_s,
                                  evaluations, ant_steps)  # fmt: skip
        finally:
            if timer is not None:
                timer.cancel()
        trace.time_s = time.perf_counter() - start
        trace.cpu_s, trace.n_evaluations = time.thread_time() - cpu0, evals
        if trace.stopped_by and trace.iterations_run < self.n_iterations:
            # n_iterations was only a cap: the history is as long as the run
            for name in ("best", "mean", "success_rate", "cpu", "evaluations"):
                setattr(trace, name, getattr(trace, name)[: trace.iterations_run].copy())
        return trace

    def _iterate(self, trace, start, cpu0, time_limit, on_iteration, cpu_s, evaluations,
                 ant_steps) -> int:  # fmt: skip
        """`run`'s loop: initialize and iterate until a budget ends it; the walks built."""
        evals = 0
        try:
            self.initialize()
            self._check_stop()
            walks = None
            for iteration in range(self.n_iterations):
                self.iteration = iteration
                del walks  # free the last iteration's routes before the kernel makes new ones
                walks = self.step()
                evals += walks.success.size
                trace.record(self.iteration, walks, self.best)
                if on_iteration is not None:
                    on_iteration(self, walks)
                cpu = time.thread_time() - cpu0
                trace.cpu[iteration], trace.evaluations[iteration] = cpu, evals
                if time_limit is not None and time.perf_counter() - start > time_limit:
                    trace.timed_out = True
                    break
                if cpu_s is not None and cpu >= cpu_s:
                    trace.stopped_by = "cpu_s"
                elif evaluations is not None and evals >= evaluations:
                    trace.stopped_by = "evaluations"
                elif ant_steps is not None and self.steps >= ant_steps:
                    trace.stopped_by = "ant_steps"
                if trace.stopped_by:
                    break
        except _Abandoned:
            trace.timed_out = True
        return evals


class _Abandoned(Exception):
    """The time limit passed inside an iteration (`Colony.stop`): the iteration is dropped."""


#: Ants of the throwaway colony of `Colony.warm_up`.
WARM_UP_ANTS = 16
#: Compositions whose kernels this process has loaded (see Colony.warm_up).
_WARM: set[tuple] = set()


@attrs.define(eq=False)
class RunTrace:
    """Per-iteration history of a run."""

    n_iterations: int
    best: np.ndarray = attrs.field(init=False)
    mean: np.ndarray = attrs.field(init=False)
    success_rate: np.ndarray = attrs.field(init=False)
    iterations_run: int = 0
    timed_out: bool = False
    time_s: float = 0.0
    #: CPU seconds of the run (its thread's), walks constructed, and which budget ended it
    #: ("cpu_s", "evaluations", "ant_steps"; "" for the iterations or the time limit).
    cpu_s: float = 0.0
    n_evaluations: int = 0
    stopped_by: str = ""
    #: Per iteration: cumulative CPU seconds and walks constructed at its end.
    cpu: np.ndarray = attrs.field(init=False)
    evaluations: np.ndarray = attrs.field(init=False)

    def __attrs_post_init__(self) -> None:
        self.best = np.full(self.n_iterations, np.nan)
        self.mean = np.full(self.n_iterations, np.nan)
        self.success_rate = np.zeros(self.n_iterations)
        self.cpu = np.full(self.n_iterations, np.nan)
        self.evaluations = np.zeros(self.n_iterations, np.int64)

    def record(self, iteration: int, walks: Walks, best: Solution | None) -> None:
        ok = walks.success
        n_ok = np.count_nonzero(ok)  # count and sum: the same values as .mean(), cheaper
        self.success_rate[iteration] = n_ok / ok.size
        if n_ok:
            self.mean[iteration] = walks.lengths[ok].sum() / n_ok
        if best is not None:
            self.best[iteration] = best.length
        self.iterations_run = iteration + 1
