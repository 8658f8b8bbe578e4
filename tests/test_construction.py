"""The walk as a strategy component: sampling, composed kernels, step points, bad steps."""

from __future__ import annotations

import attrs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit
from scipy import stats

import acokit
from acokit import sampling
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem
from acokit.testing import TRAP_MAP

# --- the sampling module, against the weights ------------------------------------------------


@njit
def _draws(kind, weights, q0, n, ptrs):
    cum = np.cumsum(weights)
    total = cum[-1]
    free = (weights > 0).astype(np.uint8)
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        if kind == 0:
            out[i] = sampling.roulette(weights, cum, total, ptrs)
        elif kind == 1:
            out[i] = sampling.greedy(weights, ptrs)
        elif kind == 2:
            out[i] = sampling.uniform(free, free.sum(), ptrs)
        else:
            out[i] = sampling.pseudo_random(weights, cum, total, q0, ptrs)
    return out


def _sample(kind, weights, n=40_000, q0=0.0, seed=0):
    weights = np.asarray(weights, dtype=np.float64)
    rng = np.random.default_rng(seed)
    return _draws(kind, weights, q0, n, sampling.rng_pointers(rng))


def test_roulette_draws_in_proportion_to_the_weights():
    weights = np.array([0.0, 1.0, 2.0, 0.0, 4.0, 0.5, 0.0, 2.5])
    counts = np.bincount(_sample(0, weights), minlength=8)
    assert counts[weights == 0].sum() == 0
    expected = weights[weights > 0] / weights.sum() * counts.sum()
    assert stats.chisquare(counts[weights > 0], expected).pvalue > 1e-3


def test_greedy_breaks_ties_uniformly_among_the_maxima():
    weights = np.array([1.0, 3.0, 0.0, 3.0, 2.0, 3.0, 0.0, 1.0])
    counts = np.bincount(_sample(1, weights, n=30_000), minlength=8)
    assert set(np.flatnonzero(counts)) == {1, 3, 5}
    assert stats.chisquare(counts[[1, 3, 5]]).pvalue > 1e-3


def test_greedy_without_a_tie_takes_the_maximum_and_draws_nothing():
    rng = np.random.default_rng(3)
    before = np.random.default_rng(3).random()
    assert _draws(1, np.array([1.0, 5.0, 2.0]), 0.0, 1, sampling.rng_pointers(rng))[0] == 1
    assert rng.random() == before  # no draw was consumed


def test_uniform_chooses_every_free_slot_equally():
    counts = np.bincount(_sample(2, [1, 0, 1, 1, 0, 0, 1, 0], n=20_000), minlength=8)
    assert set(np.flatnonzero(counts)) == {0, 2, 3, 6}
    assert stats.chisquare(counts[[0, 2, 3, 6]]).pvalue > 1e-3


def test_pseudo_random_mixes_greedy_and_roulette_by_q0():
    weights = np.array([1.0, 2.0, 1.0])
    counts = np.bincount(_sample(3, weights, q0=0.5), minlength=3)
    expected = 0.5 * weights / weights.sum() + 0.5 * np.array([0, 1, 0])
    assert stats.chisquare(counts, expected * counts.sum()).pvalue > 1e-3


weight_vectors = st.lists(
    st.one_of(st.just(0.0), st.just(1.0), st.floats(1e-6, 1e6)), min_size=1, max_size=12
).filter(lambda w: sum(w) > 0)


@settings(max_examples=60, deadline=None)
@given(weights=weight_vectors, seed=st.integers(0, 2**32 - 1))
def test_every_draw_is_a_slot_of_positive_weight_and_greedy_a_maximum(weights, seed):
    w = np.asarray(weights)
    for kind in (0, 3):
        assert (w[_sample(kind, w, n=200, q0=0.7, seed=seed)] > 0).all()
    assert (w[_sample(1, w, n=50, seed=seed)] == w.max()).all()


def test_the_roulette_is_the_first_slot_whose_running_sum_exceeds_the_draw():
    # by hand: weights 1, 0, 3 -> sums 1, 1, 4; the draw u * 4 picks slot 0 below 1, else 2
    weights = np.array([1.0, 0.0, 3.0])
    for seed in range(20):
        u = np.random.default_rng(seed).random()
        assert _sample(0, weights, n=1, seed=seed)[0] == (0 if u * 4 < 1 else 2)


# --- the plain-Python path gives the compiled path's walks -----------------------------------


def _python(colony: Colony) -> Colony:
    """The same colony, its construction rule's steps run as plain Python."""
    compiled = colony.hooks.construction

    def construction(c):
        part = compiled(c)
        return attrs.evolve(part, steps=part.steps.replace(python=True))

    colony.hooks.construction = construction
    return colony


def _random_problem(seed: int, size: int) -> GridProblem:
    rng = np.random.default_rng(seed)
    blocked = rng.random((size, size)) < 0.25
    blocked[0, 0] = blocked[-1, -1] = False
    return GridProblem(Grid.from_array(blocked), (0, 0), (size - 1, size - 1))


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000), size=st.integers(4, 9),
       variant=st.sampled_from(["as", "acs", "pfaco", "ihmaco"]))  # fmt: skip
def test_the_plain_python_path_gives_the_compiled_walks(seed, size, variant):
    problem = _random_problem(seed, size)
    runs = []
    for python in (False, True):
        colony = Colony.build(problem, acokit.resolve_variant(variant), 6, 3, seed)
        if python:
            _python(colony)
        colony.initialize()
        for iteration in range(3):
            colony.iteration = iteration
            walks = colony.step()
        runs.append((walks.routes, walks.sizes, colony.tau, colony.rng.random()))
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)


# --- LTOS in the walk and after it -----------------------------------------------------------


def _no_backtrack_problem():
    # open map, a start in a corner: with backtracking impossible to need before the goal?
    # Not guaranteed: the test keeps only seeds whose walks never backtracked (kill = no pop).
    return GridProblem(Grid.from_ascii("\n".join(["." * 9] * 7)), (0, 0), (8, 6))


@pytest.mark.parametrize("seed", range(6))
def test_in_walk_and_post_walk_ltos_give_the_same_routes_when_no_ant_backtracks(seed):
    problem = _no_backtrack_problem()
    variant = acokit.catalogue().get_variant("pfaco").with_params({"dead_end": "kill"})
    out = {}
    for ltos in ("ltos", "ltos-post-walk"):
        colony = Colony.build(problem, variant.with_plugin(ltos), 20, 1, seed)
        colony.initialize()
        walks = colony.walk()
        if ltos == "ltos-post-walk":
            colony.hooks.post_walk(colony, walks)
        out[ltos] = walks
    a, b = out["ltos"], out["ltos-post-walk"]
    ok = a.success & b.success  # killed walks stop where they are: compare the arrived ones
    assert ok.sum() >= 5
    for k in np.flatnonzero(ok):
        assert np.array_equal(a.routes[k, : a.sizes[k]], b.routes[k, : b.sizes[k]])


def test_in_walk_ltos_changes_the_walk_after_a_backtrack():
    # on the trap map ants back out of pockets; in the walk they back out to the new parent
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    variant = acokit.catalogue().get_variant("pfaco")
    routes = []
    for ltos in ("ltos", "ltos-post-walk"):
        r = acokit.run(problem, variant.with_plugin(ltos), 30, 3, seed=1)
        assert r.success and problem.is_legal(r.route)
        routes.append(r.pheromone)
    assert not np.array_equal(*routes)


# --- per-ant state, look-ahead, heterogeneous colony -----------------------------------------


def test_a_heterogeneous_colony_draws_each_ants_exponents_in_their_ranges():
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    variant = acokit.catalogue().get_variant("as").with_plugin(("heterogeneous", {}))
    colony = Colony.build(problem, variant, 40, 1, 0)
    colony.initialize()
    state = colony.walk().ant_state["heterogeneous"]
    assert ((0.5 <= state.alpha) & (state.alpha <= 1.5)).all()
    assert ((2.0 <= state.beta) & (state.beta <= 4.0)).all()
    assert np.unique(state.alpha).size == 40  # every ant its own
    assert stats.kstest(state.beta, stats.uniform(2, 2).cdf).pvalue > 1e-3


def test_look_ahead_never_walks_into_a_pocket_when_another_move_leads_on():
    # from (0, 1) a move right enters the pocket (1, 1) whose only other way on is blocked
    grid = Grid.from_ascii("...\n..@\n.@.\n...")
    problem = GridProblem(grid, (0, 0), (2, 3), corner="any")
    variant = acokit.catalogue().get_variant("as").with_plugin("look-ahead")
    r = acokit.run(problem, variant, 20, 5, seed=0)
    assert r.success and problem.is_legal(r.route)


@pytest.mark.parametrize("rule", ["look-ahead", "heterogeneous"])
def test_the_new_rules_return_legal_paths_no_shorter_than_the_optimum(rule):
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    variant = acokit.catalogue().get_variant("pfaco").with_plugin(rule)
    r = acokit.run(problem, variant, 20, 5, seed=2)
    assert r.success and problem.is_legal(r.route)
    assert r.length >= acokit.astar(problem)[0] - 1e-9


# --- bad steps get one line naming the plugin ------------------------------------------------


@njit
def _negative_weight(ctx, P, A, k, node, prev, s):
    return -1.0


@njit
def _nan_weight(ctx, P, A, k, node, prev, s):
    return np.nan


@njit
def _first_slot(ctx, P, A, k, weights, cum, total):
    return 0  # legal or not


@njit
def _teleport(ctx, P, A, k, node, slot, target):
    ctx.routes[k, ctx.sizes[k] - 1] = ctx.goal  # jumps to the goal: not a legal move


def _bad_rule(steps: acokit.Steps, name: str):
    @attrs.define(kw_only=True)
    class Bad(acokit.Rule):
        pass

    Bad.name, Bad.steps, Bad.summary = name, steps, "a broken rule (test)"
    return Bad


@pytest.mark.parametrize(
    ("steps", "message"),
    [
        (acokit.PROPORTIONAL.replace(weight=_negative_weight),
         r"weight step _negative_weight \(tests/test_construction.py:\d+\): a weight is negative"),
        (acokit.PROPORTIONAL.replace(weight=_nan_weight),
         r"weight step _nan_weight \(.*\): a weight is negative or not finite"),
        (acokit.PROPORTIONAL.replace(choose=_first_slot),
         r"choose step _first_slot \(.*\): the chosen slot is not a legal"),
        (acokit.PROPORTIONAL.replace(moved=_teleport), "not a legal route after the walk steps"),
    ],
)  # fmt: skip
def test_a_broken_step_is_named_in_one_line(steps, message):
    registry = acokit.catalogue().copy()
    registry.plugin(_bad_rule(steps, "test-bad-steps"))
    variant = registry.get_variant("as").with_plugin("test-bad-steps")
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    with pytest.raises(acokit.PluginError, match=message) as err:
        acokit.run(problem, variant, ants=4, iterations=1, registry=registry)
    assert "test-bad-steps" in str(err.value) and "\n" not in str(err.value)


def test_an_extension_may_not_decide_for_the_rule():
    @attrs.define(kw_only=True)
    class Meddler(acokit.Plugin):
        name = "test-meddler"
        summary = "supplies a weight (test)"

        @acokit.hookimpl
        def acokit_walk_steps(self, colony):
            return acokit.WalkPart(self.name, acokit.Steps(weight=_negative_weight))

    registry = acokit.catalogue().copy()
    registry.plugin(Meddler)
    variant = registry.get_variant("as").with_plugin("test-meddler")
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    with pytest.raises(acokit.PluginError, match="'test-meddler' supplies walk step 'weight'"):
        acokit.run(problem, variant, ants=2, iterations=1, registry=registry)


def test_walk_parameters_must_be_finite_numbers():
    with pytest.raises(acokit.PluginError, match="walk parameter 'q0' must be a finite number"):
        acokit.WalkPart("x", acokit.PROPORTIONAL, {"q0": float("nan")})


# --- kernels compile once per machine --------------------------------------------------------


def test_a_composition_is_loaded_from_the_disk_cache_in_a_new_process(tmp_path):
    import subprocess
    import sys

    code = (
        "import acokit, numba, sys\n"
        "r = acokit.solve('examples/maps/grid20.map', (0, 0), (19, 19), variant='as', "
        "ants=4, iterations=1, reference=False)\n"
        "from acokit.construction import compose\n"
        "k = next(v for v in compose._KERNELS.values())\n"
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    env = {**__import__("os").environ, "ACOKIT_CACHE_DIR": str(tmp_path)}
    first, second = (
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
            cwd=__import__("pathlib").Path(__file__).parents[1],
        )  # fmt: skip
        for _ in range(2)
    )
    assert first.returncode == 0, first.stderr[-1500:]
    assert first.stdout.split() == ["0", "1"]  # compiled, and written to the cache
    assert second.stdout.split() == ["1", "0"], second.stderr[-1500:]  # loaded, not compiled
    assert list((tmp_path / "kernels").glob("acokit_walk_*.py"))
