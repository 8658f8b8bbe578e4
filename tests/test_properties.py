"""Invariants over random maps: legal paths, never shorter than the optimum (both checked by
the independent oracle in tests/oracle.py), determinism."""

import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from oracle import check_path, dijkstra

import acokit
from acokit.grid import Grid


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
    rules = [s for s in specs if "construction" in reg.plugin_class(s.name).claims]
    assert len(rules) == 1, f"{variant} has {len(rules)} construction rules"
    return all(
        s.kwargs.get("dead_end", reg.plugin_class(s.name).defaults().get("dead_end")) == "backtrack"
        for s in rules
    )


#: Examples of the property test, and how many of them must be real path checks (start !=
#: goal, goal reachable, a path found); the strategy draws reachable pairs most of the time.
EXAMPLES, MIN_CHECKED = 80, 40


@st.composite
def oracle_instances(draw):
    """A random map as the oracle sees it (``free[y][x]``) and as acokit gets it, a start, and a
    goal that is usually in the start's component (sometimes anywhere, to reach unreachable)."""
    width, height = draw(st.integers(2, 12)), draw(st.integers(2, 12))
    density = draw(st.floats(0, 0.45))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    blocked = rng.random((height, width)) < density
    blocked[0, 0] = False
    free = (~blocked).tolist()
    corner = draw(st.sampled_from(acokit.grid.CORNER_POLICIES))
    cells = [(x, y) for y in range(height) for x in range(width) if free[y][x]]
    start = draw(st.sampled_from(cells))
    reachable = [c for c in cells if dijkstra(free, start, c, corner) < math.inf]
    pool = reachable if draw(st.integers(0, 9)) else cells
    goal = draw(st.sampled_from([c for c in pool if c != start] or pool))
    return blocked, free, start, goal, corner


def test_paths_are_legal_and_never_shorter_than_an_independent_optimum():
    """Legality, length, turns and optimality checked by tests/oracle.py (not acokit's A*,
    move table or is_legal), over enough real path checks."""
    kinds = Counter()

    @settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(oracle_instances(), st.sampled_from(grid_variants()), st.integers(0, 2**32 - 1))
    def check(instance, variant, seed):
        blocked, free, start, goal, corner = instance
        result = acokit.solve(Grid.from_array(blocked), start, goal, variant, ants=5, iterations=3,
                              seed=seed, corner=corner)  # fmt: skip
        optimum = dijkstra(free, start, goal, corner)
        kind = _kind(start, goal, optimum, result.success)
        kinds[kind] += 1
        event(kind)
        if optimum == math.inf:
            assert not result.success and "unreachable" in result.reason
            return
        if backtracks(variant):
            assert result.success, "backtracking walks always reach a reachable goal"
        if result.success:
            check_path(free, result.path, start, goal, corner, result.length, result.turns)
            assert result.optimum == pytest.approx(optimum, rel=1e-12)
            assert result.gap >= -1e-12
            assert np.isfinite(result.pheromone).all() and (result.pheromone >= 0).all()

    check()
    assert kinds["path checked"] >= MIN_CHECKED, dict(kinds)


def _kind(start, goal, optimum, success) -> str:
    if start == goal:
        return "start == goal"
    if optimum == math.inf:
        return "unreachable"
    return "path checked" if success else "no path found"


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
