"""The engine: assembly rules, phase order and counts, error naming, variant composition,
and the PFACO rules (ADPI, LTOS, PSPRS) checked against the paper's formulas."""

import functools
import re
from pathlib import Path

import attrs
import numpy as np
import pytest

import acokit
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem
from acokit.hooks import assemble
from acokit.testing import TRAP_MAP

SRC = Path(acokit.__file__).parent


def trap_problem():
    return GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))


@attrs.define(kw_only=True)
class PhaseSpy(acokit.Plugin):
    """Records every phase hook call (a real plugin, registered through acokit_register)."""

    name = "test-phase-spy"
    summary = "records phase calls"
    calls: list = attrs.field(init=False, factory=list)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        self.calls.append("initialize")

    @acokit.hookimpl
    def acokit_transition_factors(self, colony):
        self.calls.append("transition")

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        assert walks.routes.shape[0] == colony.n_ants  # whole-colony arrays
        self.calls.append("post_walk")

    @acokit.hookimpl
    def acokit_after_deposit(self, colony, walks):
        self.calls.append("after_deposit")


@attrs.define(kw_only=True)
class Broken(acokit.Plugin):
    name = "test-broken"
    summary = "raises in post-walk"

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        raise ZeroDivisionError("boom")


@attrs.define(kw_only=True)
class BadAmount(acokit.Plugin):
    name = "test-bad-amount"
    claims = frozenset({"deposit_amount"})
    summary = "returns one amount too many"

    @acokit.hookimpl
    def acokit_deposit_amount(self, colony, lengths, turns):
        return np.ones(lengths.size + 1)


@attrs.define(kw_only=True)
class BadRule(acokit.Plugin):
    name = "test-bad-rule"
    claims = frozenset({"construction"})
    summary = "returns no rule"

    @acokit.hookimpl
    def acokit_construction(self, colony):
        return None


@attrs.define(kw_only=True)
class TopAsPairs(acokit.Plugin):
    """The iteration's best walks (weights 3, 2, 1) and the best so far (weight 4), as pairs."""

    name = "test-top-pairs"
    claims = frozenset({"deposit_selection"})
    summary = "top 3 and the best so far, as (Solution, weight) pairs"
    mode: str = "pairs"

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        top = walks.ranked()[:3]
        weights = [3.0, 2.0, 1.0][: top.size]
        kept = [(colony.best, 4.0)]
        if self.mode == "pairs":
            return [*zip(walks.solutions(top), weights, strict=True), *kept]
        if self.mode == "failed-walk":
            return acokit.Selection(np.flatnonzero(~walks.success)[:1])
        return acokit.Selection(top, weights, kept)


TEST_PLUGINS = (PhaseSpy, Broken, BadAmount, BadRule, TopAsPairs)


class _Registration:
    @acokit.hookimpl
    def acokit_register(self, registry):
        for cls in TEST_PLUGINS:
            registry.plugin(cls)


@pytest.fixture(scope="module")
def registry():
    """A copy of the catalogue with this module's plugins, registered through
    acokit_register (the process-wide catalogue is never touched)."""
    registry = acokit.catalogue().copy()
    registry.load(_Registration())
    return registry


def test_the_catalogue_has_none_of_the_test_plugins(registry):
    assert not set(acokit.catalogue().plugins) & {cls.name for cls in TEST_PLUGINS}
    assert {cls.name for cls in TEST_PLUGINS} <= set(registry.plugins)


def test_hooks_are_called_once_per_phase_per_iteration(registry):
    variant = registry.get_variant("pfaco").with_plugin("test-phase-spy")
    colony = Colony.build(trap_problem(), variant, ants=6, iterations=4, seed=0, registry=registry)
    colony.run()
    calls = colony.plugins["test-phase-spy"].calls
    assert calls == ["initialize"] + ["transition", "post_walk", "after_deposit"] * 4


def test_a_colony_holds_exactly_its_variants_plugins():
    variant = acokit.catalogue().get_variant("as")
    colony = Colony.build(trap_problem(), variant, ants=3, iterations=1, seed=0)
    assert list(colony.plugins) == variant.names()
    calls = colony.hooks._calls["acokit_initialize"][1]  # the bound plan: this colony's own
    assert {id(f.__self__) for f, _ in calls} <= {id(p) for p in colony.plugins.values()}


def test_engine_imports_no_builtin_plugin_module():
    pattern = re.compile(r"^\s*(from|import)\s+acokit_plugins", re.M)
    offenders = [p for p in SRC.rglob("*.py") if pattern.search(p.read_text())]
    assert offenders == []


def test_builtins_come_through_the_entry_point_group():
    import importlib.metadata

    eps = importlib.metadata.entry_points(group="acokit")
    assert "acokit_plugins" in {ep.value for ep in eps}
    assert acokit.catalogue().plugins["adpi"].origin.startswith("acokit ")


def test_two_plugins_claiming_one_role_are_refused_with_both_names():
    variant = acokit.Variant.compose(["adpi", "uniform-init", "edge-heuristic"])
    with pytest.raises(acokit.ConfigError, match="'adpi' and 'uniform-init' both claim"):
        assemble(variant, trap_problem())


def test_a_missing_role_is_named_with_the_plugins_that_fill_it():
    variant = acokit.catalogue().get_variant("pfaco").without("psprs")
    with pytest.raises(acokit.ConfigError, match=r"'deposit_selection' \(e\.g\. [^)]*\ball-ants\b"):
        assemble(variant, trap_problem())


def test_a_plugin_that_raises_is_named(registry):
    variant = registry.get_variant("as").with_plugin("test-broken")
    with pytest.raises(acokit.PluginError, match="plugin 'test-broken' raised in acokit_post_walk"):
        acokit.run(trap_problem(), variant, ants=3, iterations=1)


def test_with_plugin_swaps_the_plugin_of_the_same_role():
    as_adpi = acokit.catalogue().get_variant("as").with_plugin("adpi")
    assert as_adpi.names()[0] == "adpi" and "uniform-init" not in as_adpi.names()
    assert acokit.solve(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9), as_adpi, 5, 2).success


def test_parameters_route_to_every_plugin_that_has_them():
    v = acokit.resolve_variant("pfaco", {"Q": 3.0, "ltos.depth": 1})
    params = {p.name: p.kwargs for p in v.plugins}
    assert params["ltos"] == {"Q": 3.0, "depth": 1}


def test_toml_variant_with_base_add_remove_and_params(tmp_path):
    spec = tmp_path / "mine.toml"
    spec.write_text(
        'base = "pfaco"\nremove = ["ltos"]\nadd = ["inverse-length"]\n'
        '[params]\nrho = 0.3\n"adpi.gain" = 3.0\n'
    )
    v = acokit.Variant.from_toml(spec)
    assert v.name == "mine" and "ltos" not in v.names() and "inverse-length" in v.names()
    params = {p.name: p.kwargs for p in v.plugins}
    assert params["evaporation"] == {"rho": 0.3} and params["adpi"] == {"gain": 3.0}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('base = "pfaco"\nbogus = 1\n', "unknown key 'bogus'"),
        ("plugins = [1]\n", "a plugin entry must be"),
        ("name = 'x'\n", "needs 'plugins"),
        ("plugins = [", "not valid TOML"),
    ],
)
def test_bad_variant_files(tmp_path, text, message):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    with pytest.raises(acokit.ConfigError, match=message):
        acokit.Variant.from_toml(spec)


def test_adpi_matches_equation_5_and_6():
    problem = trap_problem()
    colony = Colony.build(problem, acokit.catalogue().get_variant("pfaco"), 2, 1, 0)
    colony.initialize()
    s, t = np.array(problem.start_xy), np.array(problem.goal_xy)
    euc = lambda a, b: float(np.hypot(*(np.asarray(a) - np.asarray(b))))  # noqa: E731
    for node in (0, 13, 40, 100):
        for slot, target in enumerate(problem.neighbors[node]):
            if target < 0:
                assert colony.tau[node, slot] == 0
                continue
            i, j = problem.xy(node), problem.xy(target)
            a = 2.0 if euc(i, t) > euc(j, t) else 1.0
            expected = a * euc(s, t) / (euc(s, j) + euc(j, t))
            assert colony.tau[node, slot] == pytest.approx(expected)


def test_ltos_reparenting_shortens_detours_and_keeps_routes_legal():
    from acokit_plugins.ltos import reparent_routes

    problem = GridProblem(Grid.from_ascii("\n".join(["....."] * 3)), (0, 0), (4, 0))
    detour = [(0, 0), (0, 1), (1, 1), (1, 0), (2, 0), (3, 0), (4, 0)]
    routes = np.array([[problem.node(p) for p in detour]], dtype=np.int32)
    sizes = np.array([len(detour)], dtype=np.int32)
    reparent_routes(routes, sizes, np.array([True]), problem.neighbors, 2)
    route = routes[0, : sizes[0]]
    assert problem.is_legal(route)
    assert problem.describe(route) == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    assert (routes[0, sizes[0] :] == -1).all()


def test_psprs_deposit_set_is_top_half_plus_five_copies_of_each_elite():
    problem = trap_problem()
    colony = Colony.build(problem, acokit.catalogue().get_variant("pfaco"), 30, 1, 0)
    colony.initialize()
    walks = colony.walk()
    problem.measure(walks)
    colony._record(walks)
    selection = colony.hooks.deposit_selection(colony, walks).pairs(walks)
    top = [s for s, w in selection if w == 1.0]
    elites = [s for s, w in selection if w == 5.0]
    assert len(top) == 15 and len(elites) == 3
    assert elites[0].length == colony.best.length
    assert all(e.length <= top[-1].length for e in elites)


def test_time_limit_stops_between_iterations():
    grid = Grid.from_ascii("\n".join(["." * 40] * 40))
    result = acokit.solve(grid, (0, 0), (39, 39), "as", ants=30, iterations=10_000, time_limit=0.2)
    assert result.iterations_run < 10_000 and result.time_s < 5


EIL51 = Path(__file__).parent / "data" / "tsplib" / "eil51.tsp"
OPEN_20 = Grid.from_ascii("\n".join(["." * 20] * 20))


@pytest.mark.parametrize("problem", ["grid", "tsp"])
def test_a_time_limit_holds_inside_the_first_iteration(problem):
    """An iteration of this many ants takes 8 s and more here (the walks of 100,000 ants on
    20x20 cells; 600,000 tours of 51 cities): the walk kernels give up when the limit passes
    and the unfinished iteration is dropped, so the run ends near its limit, with no path."""
    if problem == "grid":
        run = functools.partial(acokit.solve, OPEN_20, (0, 0), (19, 19), "pfaco", ants=100_000)
    else:
        run = functools.partial(acokit.tsp.solve_tsp, EIL51, "as", ants=600_000)
    run(ants=10, iterations=1)  # compiled outside the test's clock
    r = run(iterations=3, time_limit=0.3)
    assert r.timed_out and not r.success and r.iterations_run == 0 and r.evaluations == 0
    assert r.reason == "time limit reached before the first iteration ended"
    assert r.time_s < 0.3 + 1.5, r.time_s  # the limit, and what a busy machine adds


@pytest.mark.parametrize(
    ("problem", "variant"),
    [("grid", "pfaco"), ("grid", "acs"), ("tsp", "acs"), ("tsp", "mmas-2opt")],
)
def test_a_time_limit_that_never_passes_changes_nothing(problem, variant):
    """The timer's flag is read in the kernels' loops: unset, the run is the one without it."""
    if problem == "grid":
        run = functools.partial(acokit.solve, Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    else:
        run = functools.partial(acokit.tsp.solve_tsp, EIL51)
    a = run(variant, ants=8, iterations=6, seed=4)
    b = run(variant, ants=8, iterations=6, seed=4, time_limit=1e6)
    assert not b.timed_out and b.iterations_run == 6
    assert np.array_equal(a.route, b.route) and np.array_equal(a.pheromone, b.pheromone)
    assert np.array_equal(a.history_best, b.history_best, equal_nan=True)


def test_a_walk_given_a_set_stop_flag_returns_no_routes():
    problem = GridProblem(OPEN_20, (0, 0), (19, 19))
    colony = Colony.build(problem, acokit.resolve_variant("as", None), 50, 1, 0)
    colony.initialize()
    parts = colony._walk_parts()
    stop = np.ones(1, np.uint8)
    (routes, *_), _ = problem.walk(parts, colony.tau, colony.eta, colony.eta, None, 50,
                                   colony.rng, stop)  # fmt: skip
    assert routes.shape[0] == 0
    (routes, sizes, *_), _ = problem.walk(parts, colony.tau, colony.eta, colony.eta, None, 50,
                                          colony.rng, stop * 0)  # fmt: skip
    assert routes.shape[0] == 50 and sizes.min() >= 2


@pytest.mark.parametrize(
    ("plugin", "message"),
    [
        ("test-bad-amount", r"plugin 'test-bad-amount' must return an array of shape \(\d+,\)"),
        ("test-bad-rule", "plugin 'test-bad-rule' must return an acokit.WalkPart"),
    ],
)
def test_a_plugin_returning_the_wrong_thing_is_named(plugin, message, registry):
    variant = registry.get_variant("as").with_plugin(plugin)
    with pytest.raises(acokit.PluginError, match=message):
        acokit.run(trap_problem(), variant, ants=3, iterations=1)


def test_an_absurd_colony_is_refused_before_allocating():
    with pytest.raises(acokit.ConfigError, match="colony too large"):
        acokit.run(trap_problem(), "pfaco", ants=10**8, iterations=1)


_NO_COMPILE_IN_THE_CLOCK = """
import sys
from numba.core.registry import CPUDispatcher
import acokit
from acokit.colony import Colony
from acokit.solving import resolve_variant
from acokit.testing import TRAP_MAP

def signatures():
    return {(m, n): len(d.overloads) for m, mod in list(sys.modules.items())
            if m.startswith("acokit") for n, d in vars(mod).items() if isinstance(d, CPUDispatcher)}

grid = acokit.GridProblem(acokit.Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
tsp = acokit.tsp.TSPProblem.from_coords([[0, 0], [3, 0], [3, 2], [1, 3], [0, 2], [2, 1]])
cases = [(grid, "as", {"dead_end": "kill"}, 1),  # first: the throwaway iteration's one ant dies
         (grid, "pfaco", {"reparent": False}, 5),  # then with LTOS re-parenting: its own kernel
         (grid, "pfaco", None, 5), (grid, "pfaco-large", None, 5), (grid, "mmas", None, 5),
         (tsp, "mmas-2opt", None, 5), (tsp, "acs", None, 5)]
for problem, name, params, ants in cases:
    colony = Colony.build(problem, resolve_variant(name, params), ants, 30, 0)
    colony.warm_up()
    before = signatures()
    colony.run()
    grown = {k: v for k, v in signatures().items() if v != before.get(k, 0)}
    assert not grown, f"{name}: kernels compiled inside the run's clock: {grown}"
print("ok")
"""


def test_every_kernel_is_loaded_before_a_runs_clock_starts():
    # a fresh process, so that no earlier test has already compiled the kernels
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _NO_COMPILE_IN_THE_CLOCK], capture_output=True,
                         text=True, timeout=600)  # fmt: skip
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]


def test_solutions_in_one_go_equal_solutions_one_by_one():
    p = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    colony = Colony.build(p, acokit.resolve_variant("pfaco", None), 8, 2, 3)
    colony.initialize()
    walks = colony.step()
    ks = walks.ranked()[::-1]
    for one, batch in zip([walks.solution(k) for k in ks], walks.solutions(ks), strict=True):
        assert np.array_equal(one.route, batch.route) and one.route.dtype == batch.route.dtype
        assert (one.length, one.turns) == (batch.length, batch.turns)
        assert type(batch.length) is float and type(batch.turns) is int
    assert walks.solutions([]) == []


def test_hooks_held_by_an_instance_are_seen_per_instance():
    from acokit import hookspecs
    from acokit.hooks import _PluginManager

    @acokit.hookimpl(specname="acokit_after_deposit")
    def callback(colony, walks):
        pass

    @attrs.define(kw_only=True)
    class Holder(acokit.Plugin):
        name = "holder"
        hook: object = None  # an attrs slot: a value of the instance, not of the class

    for value, expected in ((callback, 1), (None, 0), (callback, 1)):
        pm = _PluginManager("acokit")
        pm.add_hookspecs(hookspecs)
        plugin = Holder(hook=value)
        pm.register(plugin, name="holder")
        assert len(pm.get_hookcallers(plugin) or []) == expected


def test_time_limit_counts_from_the_first_iteration_not_the_history_allocation():
    # 2e7 iterations: the history arrays alone take a large part of the limit to allocate
    r = acokit.run(trap_problem(), "as", ants=5, iterations=20_000_000, time_limit=0.3)
    assert r.timed_out and r.iterations_run > 10


def test_adding_a_plugin_that_replaces_one_with_other_work_warns_and_names_it():
    with pytest.warns(UserWarning, match="replaces 'ltos', and with it acokit_walk_steps"):
        acokit.Variant.from_mapping({"base": "pfaco", "add": ["inverse-length"]})
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # removed first: nothing is dropped by surprise
        acokit.Variant.from_mapping(
            {"base": "pfaco", "remove": ["ltos"], "add": ["inverse-length"]}
        )


# ---- the hook plan: later colonies of a composition are called as pluggy would call them


def _order_plugins():
    """Three plugins on one hook, with pluggy's ordering marks, and a decision hook."""

    def make(label, **marks):
        @attrs.define(kw_only=True)
        class Marked(acokit.Plugin):
            name = f"test-order-{label}"
            summary = "records its calls"
            log: list = attrs.field(factory=list)

            @acokit.hookimpl(**marks)
            def acokit_initialize(self, colony):
                colony.append(label)
                self.log.append(label)

            @acokit.hookimpl
            def acokit_walk_steps(self, colony):
                return None if label == "b" else label

        return Marked

    return [make("a", trylast=True), make("b"), make("c", tryfirst=True), make("d")]


def _pluggy_calls(plugins):
    """The oracle: pluggy's own manager and call loop over the same instances."""
    import pluggy

    from acokit import hookspecs

    pm = pluggy.PluginManager("acokit")
    pm.add_hookspecs(hookspecs)
    for p in reversed(plugins):
        pm.register(p, name=p.name)
    order: list = []
    pm.hook.acokit_initialize(colony=order)
    return order, pm.hook.acokit_walk_steps(colony=[])


def test_a_cached_plan_calls_hooks_in_pluggys_order_with_pluggys_results():
    from acokit.hooks import PhaseHooks

    classes = _order_plugins()
    for _ in range(3):  # the first builds the plan with pluggy, the others reuse it
        plugins = [cls() for cls in classes]
        hooks = PhaseHooks(plugins)
        order: list = []
        hooks._call("acokit_initialize", colony=order)
        steps = hooks._call("acokit_walk_steps", colony=[])
        expected_order, expected_steps = _pluggy_calls([cls() for cls in classes])
        assert (
            (order, steps)
            == (expected_order, expected_steps)
            == (["c", "b", "d", "a"], ["a", "c", "d"])
        )
        assert [p.log for p in plugins] == [["a"], ["b"], ["c"], ["d"]]  # its own instances


def test_a_wrapper_composition_is_called_by_pluggy_every_time():
    from acokit.hooks import PhaseHooks

    @attrs.define(kw_only=True)
    class Wrapping(acokit.Plugin):
        name = "test-wrapper"
        summary = "wraps initialize"

        @acokit.hookimpl(wrapper=True)
        def acokit_initialize(self, colony):
            colony.append("before")
            result = yield
            colony.append("after")
            return result

    classes = [*_order_plugins(), Wrapping]
    for _ in range(2):
        hooks = PhaseHooks([cls() for cls in classes])
        order: list = []
        hooks._call("acokit_initialize", colony=order)
        assert order == ["before", "c", "b", "d", "a", "after"]
        assert hooks._calls is None


def test_a_hook_held_by_an_instance_is_called_and_not_cached_for_its_class():
    from acokit.hooks import PhaseHooks

    @attrs.define(kw_only=True)
    class Holder(acokit.Plugin):
        name = "test-holder"
        summary = "may hold an initialize hook of its own"
        hook: object = None

    def own(colony):
        colony.append("own")

    marked = acokit.hookimpl(specname="acokit_initialize")(own)
    for hook, expected in ((marked, ["own"]), (None, []), (marked, ["own"])):
        order: list = []
        PhaseHooks([Holder(hook=hook)])._call("acokit_initialize", colony=order)
        assert order == expected


def test_a_hook_no_spec_names_is_refused_naming_the_plugin():
    from acokit.hooks import PhaseHooks

    @attrs.define(kw_only=True)
    class Misspelt(acokit.Plugin):
        name = "test-misspelt"
        summary = "implements a hook acokit does not specify"

        @acokit.hookimpl
        def acokit_no_such_hook(self, colony):
            return None

    with pytest.raises(
        acokit.PluginError, match="plugin 'test-misspelt': unknown hook 'acokit_no_such_hook'"
    ):
        PhaseHooks([Misspelt()])


def test_a_selection_of_walks_deposits_exactly_what_the_same_pairs_do(registry):
    base = registry.get_variant("as").with_plugin("test-top-pairs")
    results = [
        acokit.solve(Grid.from_ascii(acokit.testing.TRAP_MAP), (0, 0), (11, 9),
                     base.with_params({"test-top-pairs.mode": mode}), ants=12, iterations=6,
                     seed=3, registry=registry)
        for mode in ("pairs", "selection")
    ]  # fmt: skip
    a, b = results
    assert a.pheromone.tobytes() == b.pheromone.tobytes()
    assert a.route.tolist() == b.route.tolist() and a.length == b.length


def test_a_selection_of_a_failed_walk_is_refused_with_the_plugins_name(registry):
    variant = (
        registry.get_variant("as")
        .with_plugin("test-top-pairs")
        .with_params({"test-top-pairs.mode": "failed-walk", "dead_end": "kill"})
    )
    grid = Grid.from_ascii(acokit.testing.TRAP_MAP)
    with pytest.raises(acokit.PluginError, match="'test-top-pairs' must return indices of succ"):
        acokit.solve(grid, (0, 0), (11, 9), variant, ants=30, iterations=5, seed=0,
                     registry=registry)  # fmt: skip


def test_a_selection_checks_its_weights():
    assert acokit.Selection([4, 1], 2.5).ant_weights().tolist() == [2.5, 2.5]
    with pytest.raises(ValueError):
        acokit.Selection([4, 1], [1.0, 2.0, 3.0]).ant_weights()


def test_local_search_stops_before_the_next_tour_once_the_flag_is_set():
    from acokit_plugins.three_opt import three_opt_all
    from acokit_plugins.two_opt import local_search_all

    rng = np.random.default_rng(0)
    xy = rng.random((30, 2)) * 1000
    dist = np.rint(np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)))
    nn = np.argsort(dist, axis=1)[:, 1:11].astype(np.int32)
    routes = np.array([rng.permutation(30) for _ in range(4)], dtype=np.int32)
    which = np.arange(4)
    for search in (lambda r, s: local_search_all(r, which, dist, nn, False, True, s),
                   lambda r, s: three_opt_all(r, which, dist, nn, True, s)):  # fmt: skip
        stopped = routes.copy()
        assert search(stopped, np.ones(1, np.uint8)) == 0 and np.array_equal(stopped, routes)
        searched = routes.copy()
        assert search(searched, np.zeros(1, np.uint8)) > 0 and not np.array_equal(searched, routes)
