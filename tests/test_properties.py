"""Invariants over random maps: legal paths, never shorter than the optimum, determinism."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import acokit
from acokit.grid import Grid, GridProblem, astar


@st.composite
def instances(draw):
    width = draw(st.integers(2, 12))
    height = draw(st.integers(2, 12))
    density = draw(st.floats(0, 0.45))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    blocked = rng.random((height, width)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    start = free[draw(st.integers(0, len(free) - 1))][::-1]
    goal = free[draw(st.integers(0, len(free) - 1))][::-1]
    corner = draw(st.sampled_from(acokit.grid.CORNER_POLICIES))
    return Grid.from_array(blocked), tuple(map(int, start)), tuple(map(int, goal)), corner


def grid_variants():
    reg = acokit.catalogue()
    names = []
    for name, variant in sorted(reg.variants.items()):
        classes = [reg.plugin_class(p.name) for p in variant.plugins]
        if all(c.problems is None or "grid" in c.problems for c in classes):
            names.append(name)
    return names


def backtracks(variant: str) -> bool:
    """True when the variant's transition rule backtracks out of dead ends."""
    reg = acokit.catalogue()
    specs = reg.get_variant(variant).plugins
    rules = [s for s in specs if "transition_rule" in reg.plugin_class(s.name).claims]
    return all(s.kwargs.get("dead_end", reg.plugin_class(s.name).defaults().get("dead_end")) == "backtrack" for s in rules)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(), st.sampled_from(grid_variants()), st.integers(0, 2**32 - 1))
def test_paths_are_legal_and_never_shorter_than_the_optimum(instance, variant, seed):
    grid, start, goal, corner = instance
    result = acokit.solve(grid, start, goal, variant, ants=5, iterations=3, seed=seed, corner=corner)
    problem = GridProblem(grid, start, goal, corner)
    optimum, _ = astar(problem)
    if not np.isfinite(optimum):
        assert not result.success and "unreachable" in result.reason
        return
    if backtracks(variant):
        assert result.success, "backtracking walks always reach a reachable goal"
    if not result.success:
        return
    assert problem.is_legal(result.route)
    assert result.path[0] == list(start) and result.path[-1] == list(goal)
    assert result.length >= optimum - 1e-9
    assert result.length == np.float64(problem.route_length(result.route))
    assert result.turns == problem.route_turns(result.route)
    assert result.gap >= -1e-12
    assert np.isfinite(result.pheromone).all() and (result.pheromone >= 0).all()


@settings(max_examples=15, deadline=None)
@given(instances(), st.sampled_from(grid_variants()), st.integers(0, 2**32 - 1))
def test_same_seed_same_result_bit_for_bit(instance, variant, seed):
    grid, start, goal, corner = instance
    runs = [
        acokit.solve(grid, start, goal, variant, ants=4, iterations=3, seed=seed, corner=corner)
        for _ in range(2)
    ]
    a, b = runs
    assert np.array_equal(a.route, b.route)
    assert np.array_equal(a.pheromone, b.pheromone)
    assert np.array_equal(a.history_best, b.history_best, equal_nan=True)
    assert np.array_equal(a.history_mean, b.history_mean, equal_nan=True)
