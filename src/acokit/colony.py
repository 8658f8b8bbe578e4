"""The generic colony engine: assembles a variant's plugins and runs the phases.

The engine knows problems only through `acokit.problem.Problem` and strategies only
through hooks; it imports no strategy.
"""

from __future__ import annotations

import functools
import inspect
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np
import pluggy

from acokit import hookspecs
from acokit.catalogue import Registry, catalogue
from acokit.construction.parts import WalkPart, check_composition
from acokit.errors import AcokitError, ConfigError, PluginError
from acokit.kernels import TransitionFactors, combine_factors, deposit
from acokit.limits import MAX_ANT_CELLS, MAX_WALK_BYTES, WALK_BYTES_PER_ANT_NODE
from acokit.plugin import ROLES, Plugin
from acokit.problem import Problem
from acokit.variant import Variant
from acokit.walks import Selection, Solution, Walks

#: Per (plugin class, attribute name): its hookimpl options, None when it is not a hook.
_HOOKIMPL_OPTS: dict[tuple[type, str], Any] = {}


@functools.cache
def _slots(cls: type) -> frozenset[str]:
    """Names of the per-instance slots of ``cls`` (attrs classes keep their fields there)."""
    return frozenset(name for c in cls.__mro__ for name in getattr(c, "__slots__", ()))


class _PluginManager(pluggy.PluginManager):
    """A pluggy manager that remembers, per plugin class, which attributes are hooks.

    Registering a plugin makes pluggy inspect every attribute of the instance statically;
    a colony registers fresh instances of the same classes every run, so the answers are
    cached per class (each caller gets its own copy of the options). Attributes the
    instance holds itself (in its ``__dict__`` or a slot) are always inspected.
    """

    def parse_hookimpl_opts(self, plugin: Any, name: str) -> Any:
        if name in getattr(plugin, "__dict__", ()) or name in _slots(type(plugin)):
            if not inspect.isroutine(getattr(plugin, name, None)):  # a value, not a hook
                return None
            return super().parse_hookimpl_opts(plugin, name)
        key = (type(plugin), name)
        if key not in _HOOKIMPL_OPTS:
            _HOOKIMPL_OPTS[key] = super().parse_hookimpl_opts(plugin, name)
        opts = _HOOKIMPL_OPTS[key]
        return None if opts is None else dict(opts)


#: A hook's call plan: firstresult, then its implementations in call order, each as (index
#: of the plugin in the composition or -1, function, argument names); a function of a
#: plugin index is bound to that colony's instance of the plugin.
_Plan = tuple[bool, list[tuple[int, Callable[..., Any], tuple[str, ...]]]]

#: Per composition (the plugin classes, in order): every hook's plan, or None where an
#: implementation is a wrapper or takes keyword arguments (pluggy then calls every hook).
_PLANS: dict[tuple[type, ...], dict[str, _Plan] | None] = {}


def _manager(plugins: list[Plugin]) -> _PluginManager:
    """A pluggy manager holding ``plugins``: pluggy checks each implementation against its
    spec and orders the implementations."""
    pm = _PluginManager("acokit")
    pm.add_hookspecs(hookspecs)
    for plugin in reversed(plugins):  # pluggy calls last-registered first
        pm.register(plugin, name=plugin.name)
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"plugin '{exc.plugin_name}': {exc}") from None
    return pm


def _plan(pm: _PluginManager, plugins: list[Plugin]) -> dict[str, _Plan] | None:
    """What pluggy would call for each hook of ``pm``, in its order, by plugin position."""
    index = {id(p): i for i, p in enumerate(plugins)}
    plans: dict[str, _Plan] = {}
    for name, caller in vars(pm.hook).items():
        impls = caller.get_hookimpls()
        if any(i.wrapper or i.hookwrapper or getattr(i, "kwargnames", ()) for i in impls):
            return None
        firstresult = bool(caller.spec is not None and caller.spec.opts.get("firstresult"))
        plans[name] = (firstresult, [_entry(i, index) for i in reversed(impls)])
    return plans


def _entry(impl: Any, index: dict[int, int]) -> tuple[int, Callable[..., Any], tuple[str, ...]]:
    function = impl.function
    if getattr(function, "__self__", None) is impl.plugin:  # a method: bound per colony
        return index[id(impl.plugin)], function.__func__, tuple(impl.argnames)
    return -1, function, tuple(impl.argnames)  # a static function: the same for every colony


def _holds_hooks(plugin: Plugin) -> bool:
    """Whether the instance itself holds a hook function (one its class does not show)."""
    names = [*getattr(plugin, "__dict__", ()), *_slots(type(plugin))]
    return any(hasattr(getattr(plugin, n, None), "acokit_impl") for n in names)


class PhaseHooks:
    """The one typed wrapper through which the engine calls phase hooks.

    pluggy validates a composition and orders its implementations the first time a process
    assembles it; later colonies of the same plugin classes bind their own instances to that
    plan and are called in pluggy's order with pluggy's semantics (``firstresult`` stops at
    the first non-None result; otherwise the non-None results, as a list). Registering six
    plugins with pluggy cost about half a millisecond, a seventh of a Table I run.
    Compositions with wrappers, and plugins that hold hook functions of their own, are
    registered with pluggy every time.
    """

    def __init__(self, plugins: list[Plugin]) -> None:
        self._plugins = plugins
        self._owner = {role: p.name for p in plugins for role in p.claims}
        key = tuple(type(p) for p in plugins)
        cacheable = not any(_holds_hooks(p) for p in plugins)
        if cacheable and key in _PLANS:
            plans = _PLANS[key]
            pm = None if plans is not None else _manager(plugins)
        else:
            pm = _manager(plugins)
            plans = _plan(pm, plugins)
            if cacheable:
                _PLANS[key] = plans
        self._pm = pm  # None when the plan is bound below
        self._calls = None if plans is None else {
            name: (first, [(f if i < 0 else f.__get__(plugins[i]), args) for i, f, args in impls])
            for name, (first, impls) in plans.items()
        }  # fmt: skip

    def _call(self, name: str, **kwargs: Any) -> Any:
        try:
            if self._calls is None:
                return getattr(self._pm.hook, name)(**kwargs)
            firstresult, impls = self._calls[name]
            results = []
            for function, argnames in impls:
                result = function(*[kwargs[a] for a in argnames])
                if result is not None:
                    if firstresult:
                        return result
                    results.append(result)
            return None if firstresult else results
        except AcokitError:
            raise
        except Exception as exc:
            raise PluginError(
                f"plugin '{self._culprit(exc)}' raised in {name}: {type(exc).__name__}: {exc}"
            ) from exc

    def _culprit(self, exc: BaseException) -> str:
        for frame, _ in traceback.walk_tb(exc.__traceback__):
            owner = frame.f_locals.get("self")
            if any(owner is p for p in self._plugins):
                return owner.name
        return "?"

    def _wrong(self, role: str, hook: str, expected: str, got: Any) -> PluginError:
        return PluginError(
            f"plugin '{self._owner.get(role, '?')}' must return {expected} from {hook}: got {got!r}"
        )

    def _edge_array(self, colony: Colony, role: str, hook: str) -> np.ndarray:
        shape = (colony.problem.n_nodes, colony.problem.n_slots)
        array = self._call(hook, colony=colony)
        if not isinstance(array, np.ndarray) or array.shape != shape:
            raise self._wrong(role, hook, f"an array of shape {shape}", getattr(array, "shape", array))
        array = np.ascontiguousarray(array, dtype=np.float64)
        if not np.isfinite(array).all() or (array < 0).any():
            raise self._wrong(role, hook, "finite values >= 0", "negative or non-finite values")
        return array.copy()

    def initial_pheromone(self, colony: Colony) -> np.ndarray:
        return self._edge_array(colony, "initial_pheromone", "acokit_initial_pheromone")

    def heuristic(self, colony: Colony) -> np.ndarray:
        return self._edge_array(colony, "heuristic", "acokit_heuristic")

    def initialize(self, colony: Colony) -> None:
        self._call("acokit_initialize", colony=colony)

    def construction(self, colony: Colony) -> WalkPart:
        rule = self._call("acokit_construction", colony=colony)
        if not isinstance(rule, WalkPart):
            raise self._wrong("construction", "acokit_construction", "an acokit.WalkPart", rule)
        return rule

    def walk_steps(self, colony: Colony) -> list[WalkPart]:
        parts = [p for p in self._call("acokit_walk_steps", colony=colony) if p is not None]
        for part in parts:
            if not isinstance(part, WalkPart):
                raise PluginError(f"acokit_walk_steps must return acokit.WalkPart or None: {part!r}")
        return parts

    def transition_factors(self, colony: Colony) -> list[TransitionFactors]:
        factors = [f for f in self._call("acokit_transition_factors", colony=colony) if f is not None]
        for f in factors:
            if not isinstance(f, TransitionFactors):
                raise PluginError(
                    f"acokit_transition_factors must return acokit.TransitionFactors or None: {f!r}"
                )
        return factors

    def post_walk(self, colony: Colony, walks: Walks) -> None:
        self._call("acokit_post_walk", colony=colony, walks=walks)

    def evaporate(self, colony: Colony) -> None:
        self._call("acokit_evaporate", colony=colony)

    def deposit_selection(self, colony: Colony, walks: Walks) -> Selection:
        """The selection, either form, as a Selection of an intp index array, one float64
        weight per index, and a list of kept (solution, weight) pairs."""
        hook = "acokit_deposit_selection"
        selection = self._call(hook, colony=colony, walks=walks)
        if isinstance(selection, Selection):
            ants = np.asarray(selection.ants, dtype=np.intp).reshape(-1)
            try:
                weights = selection.ant_weights().reshape(-1)
            except ValueError:
                raise self._wrong("deposit_selection", hook, f"{ants.size} weights for "
                                  f"{ants.size} walks", selection.weights) from None  # fmt: skip
            kept = list(selection.solutions)
        else:
            ants, weights, kept = _NO_ANTS, _NO_WEIGHTS, list(selection or ())
        for item in kept:
            if not (
                isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Solution)
            ):
                raise self._wrong("deposit_selection", hook,
                                  "a Selection or a list of (Solution, weight) pairs", item)  # fmt: skip
        listed = ants.tolist()  # min and max of a short list: faster in Python than numpy
        if listed and not (
            min(listed) >= 0 and max(listed) < walks.success.size and walks.success[ants].all()
        ):  # fmt: skip
            raise self._wrong("deposit_selection", hook, "indices of successful walks", ants)
        return Selection(ants, weights, kept)

    def deposit_amount(self, colony: Colony, lengths: np.ndarray, turns: np.ndarray) -> np.ndarray:
        hook = "acokit_deposit_amount"
        amounts = self._call(hook, colony=colony, lengths=lengths, turns=turns)
        amounts = np.asarray(amounts, dtype=np.float64) if amounts is not None else None
        if amounts is None or amounts.shape != lengths.shape:
            shape = None if amounts is None else amounts.shape
            raise self._wrong("deposit_amount", hook, f"an array of shape {lengths.shape}", shape)
        if not np.isfinite(amounts).all():
            raise self._wrong("deposit_amount", hook, "finite amounts", amounts)
        return amounts

    def after_deposit(self, colony: Colony, walks: Walks) -> None:
        self._call("acokit_after_deposit", colony=colony, walks=walks)


def assemble(variant: Variant, problem: Problem, registry: Registry | None = None) -> list[Plugin]:
    """Fresh plugin instances for one colony, after checking the composition.

    Raises:
        ConfigError: duplicate plugin, two plugins claiming one role, a missing role, or a
            plugin that does not support the problem.
    """
    registry = registry or catalogue()
    plugins = [registry.plugin_class(s.name).from_params(s.kwargs) for s in variant.plugins]
    seen: dict[str, str] = {}
    for plugin in plugins:
        if plugin.problems is not None and problem.kind not in plugin.problems:
            raise ConfigError(
                f"plugin '{plugin.name}' works on {', '.join(sorted(plugin.problems))} problems, "
                f"not on a {problem.kind} problem"
            )
        if plugin.name in seen.values():
            raise ConfigError(f"variant '{variant.name}' lists plugin '{plugin.name}' twice")
        for role in plugin.claims:
            if role in seen:
                raise ConfigError(
                    f"plugins '{seen[role]}' and '{plugin.name}' both claim role '{role}' "
                    f"in variant '{variant.name}'; keep one"
                )
            seen[role] = plugin.name
    missing = [r for r in ROLES if r not in seen]
    if missing:
        offers = {
            r: sorted(n for n, i in registry.plugins.items() if r in i.cls.claims) for r in missing
        }
        text = "; ".join(f"'{r}' (e.g. {', '.join(offers[r]) or 'none installed'})" for r in missing)
        raise ConfigError(f"variant '{variant.name}' has no plugin for role {text}")
    return plugins


def check_counts(ants: Any, iterations: Any) -> None:
    """Raise ConfigError unless ``ants`` and ``iterations`` are whole numbers >= 1."""
    for name, value in (("ants", ants), ("iterations", iterations)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ConfigError(f"'{name}' must be a whole number >= 1: {value!r}")


_NO_ANTS = np.empty(0, dtype=np.intp)
_NO_WEIGHTS = np.empty(0)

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
        """A colony of fresh plugin instances from ``registry`` (default: the catalogue)."""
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
        other plugins, over the product of every transition factor."""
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
        self.tau = self.hooks.initial_pheromone(self)
        self.eta = self.hooks.heuristic(self)
        self.hooks.initialize(self)

    def step(self) -> Walks:
        """One iteration: walks, post-walk, checks, measure, deposit."""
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
        ants, weights, kept = selection.ants, selection.weights, selection.solutions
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

