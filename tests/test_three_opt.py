"""The 3-opt local search (``three-opt``) and ``mmas-3opt``, against a brute-force oracle.

The oracle shares no code with the kernel: it lists every tour one 2-opt or 3-opt move away
(segment reversals, segment moves in either orientation, pure 3-opt reconnections) by slicing
Python lists, and measures tours with a sum written here.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import acokit
from acokit.testing import PluginConformance
from acokit.tsp import TSPProblem, solve_tsp
from acokit_plugins.three_opt import ThreeOpt, three_opt, three_opt_all

EIL51 = Path(__file__).parent / "data" / "tsplib" / "eil51.tsp"


def length(tour, dist) -> float:
    return sum(dist[tour[i - 1], tour[i]] for i in range(len(tour)))


#: The pure 3-opt reconnections of segments b, c (the tour is rest + b + c; ' = reversed).
PURE_KINDS = ("b'c'", "cb", "c'b", "cb'")


def one_move_away(tour: list[int]):
    """``(kind, tour)`` for every tour one 2-opt or pure 3-opt move from ``tour``."""
    n = len(tour)
    for i, j in itertools.combinations(range(n), 2):
        yield "2-opt", tour[: i + 1] + tour[i + 1 : j + 1][::-1] + tour[j + 1 :]
    for i, j, k in itertools.combinations(range(n), 3):
        rest, b, c = tour[k + 1 :] + tour[: i + 1], tour[i + 1 : j + 1], tour[j + 1 : k + 1]
        for kind, x, y in (("b'c'", b[::-1], c[::-1]), ("cb", c, b), ("c'b", c[::-1], b),
                           ("cb'", c, b[::-1])):  # fmt: skip
            yield kind, rest + x + y


def improving_kinds(tour, dist) -> set[str]:
    here = length(tour, dist)
    return {kind for kind, other in one_move_away(list(tour)) if length(other, dist) < here - 1e-9}


def improvable(tour, dist) -> bool:
    return bool(improving_kinds(tour, dist))


def all_cities_lists(dist: np.ndarray) -> np.ndarray:
    """Each city's list of every other city, nearest first."""
    n = dist.shape[0]
    order = np.argsort(dist + np.diag(np.full(n, np.inf)), axis=1, kind="stable")
    return np.ascontiguousarray(order[:, : n - 1], dtype=np.int32)


@st.composite
def instances(draw, low=5, high=10):
    """Whole-number distances: rounded Euclidean on a small grid (repeated points and ties
    included) or a random symmetric matrix (no triangle inequality)."""
    n = draw(st.integers(low, high))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if draw(st.booleans()):
        xy = rng.integers(0, 12, size=(n, 2))
        dist = np.floor(np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) + 0.5)
    else:
        upper = np.triu(rng.integers(1, 50, size=(n, n)), 1)
        dist = (upper + upper.T).astype(float)
    return dist, rng.permutation(n).astype(np.int32)


@settings(max_examples=120, deadline=None)
@given(instance=instances())
def test_with_every_city_listed_no_improving_move_is_left(instance):
    dist, start = instance
    tour = start.copy()
    three_opt(tour, dist, all_cities_lists(dist))
    assert sorted(tour) == list(range(len(tour)))
    assert length(tour, dist) <= length(start, dist)
    assert not improvable(tour, dist)


@settings(max_examples=80, deadline=None)
@given(instance=instances(5, 40), data=st.data(), confirm=st.booleans())
def test_short_lists_keep_a_permutation_and_every_move_gains(instance, data, confirm):
    dist, start = instance
    n = len(start)
    nn = all_cities_lists(dist)[:, : data.draw(st.integers(1, n - 1))]
    tour = start.copy()
    moves = three_opt(tour, dist, nn, confirm)
    assert sorted(tour) == list(range(n))
    # whole-number distances: each applied move shortens the tour by at least 1
    assert length(start, dist) - length(tour, dist) >= moves
    assert moves > 0 or np.array_equal(tour, start)
    again = start.copy()
    assert three_opt(again, dist, nn, confirm) == moves and np.array_equal(again, tour)


def tours_only_improvable_by(kind: str, count: int, n: int = 7):
    """``count`` (distances, tour) pairs whose only improving moves are of ``kind``: a
    descent by every other kind, on random symmetric matrices, kept when it ends so."""
    rng = np.random.default_rng(PURE_KINDS.index(kind))
    found = []
    for _ in range(2000):
        upper = np.triu(rng.integers(1, 50, size=(n, n)), 1)
        dist = (upper + upper.T).astype(float)
        tour = list(rng.permutation(n))
        while True:
            here = length(tour, dist)
            better = (t for k, t in one_move_away(tour) if k != kind and length(t, dist) < here)
            tour = next(better, tour)
            if length(tour, dist) == here:
                break
        if improving_kinds(tour, dist) == {kind}:
            found.append((dist, np.array(tour, dtype=np.int32)))
            if len(found) == count:
                break
    return found


@pytest.mark.parametrize("kind", PURE_KINDS)
def test_finds_each_pure_3_opt_move_when_it_is_the_only_one(kind):
    cases = tours_only_improvable_by(kind, 2)
    assert len(cases) == 2  # the search found its cases
    for dist, start in cases:
        tour = start.copy()
        assert three_opt(tour, dist, all_cities_lists(dist)) > 0
        assert length(tour, dist) < length(start, dist) and not improvable(tour, dist)


def test_all_rows_are_searched_independently():
    rng = np.random.default_rng(3)
    xy = rng.integers(0, 100, size=(30, 2))
    dist = np.floor(np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) + 0.5)
    nn = all_cities_lists(dist)[:, :8]
    routes = np.array([rng.permutation(30) for _ in range(4)], dtype=np.int32)
    alone = routes.copy()
    moves = sum(three_opt(alone[a], dist, nn) for a in (0, 2))
    together = routes.copy()
    assert three_opt_all(together, np.array([0, 2]), dist, nn, True, np.zeros(1, np.uint8)) == moves
    assert np.array_equal(together[[0, 2]], alone[[0, 2]])
    assert np.array_equal(together[[1, 3]], routes[[1, 3]])  # rows not asked for: untouched


@pytest.fixture(scope="module")
def eil51() -> TSPProblem:
    return TSPProblem(EIL51)


def test_mmas_3opt_same_seed_same_result_and_near_the_optimum(eil51):
    a, b = (solve_tsp(eil51, "mmas-3opt", ants=10, iterations=15, seed=4) for _ in range(2))
    assert np.array_equal(a.route, b.route) and np.array_equal(a.pheromone, b.pheromone)
    assert eil51.is_legal(a.route) and a.optimum == 426
    assert a.length <= 426 * 1.01


def test_mmas_3opt_is_mmas_2opt_with_three_opt_in_place_of_two_opt():
    catalogue = acokit.catalogue()
    two, three = catalogue.get_variant("mmas-2opt"), catalogue.get_variant("mmas-3opt")
    assert [n for n in two.names() if n != "two-opt"] + ["three-opt"] == list(three.names())
    shared = {s.name: s for s in two.plugins if s.name != "two-opt"}
    assert all(shared[s.name] == s for s in three.plugins if s.name != "three-opt")
    assert dict(three.plugins[-1].params) == {"confirm": False}


def test_refuses_distances_it_could_loop_on():
    problem = TSPProblem.from_coords(np.array([(0, 0), (3, 0), (3, 4), (0, 4), (1, 1)], float))
    problem.dist[0, 3] = problem.dist[3, 0] = np.inf  # as a hand-made problem might hold
    with pytest.raises(acokit.ConfigError, match="three-opt needs finite distances"):
        solve_tsp(problem, variant="mmas-3opt", ants=3, iterations=2)


def test_bad_parameters_are_one_line_errors(eil51):
    with pytest.raises(acokit.ConfigError, match="'confirm' of plugin 'three-opt' must be true"):
        solve_tsp(eil51, "mmas-3opt", params={"confirm": "yes"})
    with pytest.raises(acokit.ConfigError, match="'apply_to' of plugin 'three-opt'"):
        solve_tsp(eil51, "mmas-3opt", params={"three-opt.apply_to": "worst"})


@pytest.mark.parametrize("apply_to", ["all", "best"])
def test_apply_to_chooses_the_tours_searched(eil51, apply_to):
    variant = (
        acokit.catalogue().get_variant("as").with_plugin(("three-opt", {"apply_to": apply_to}))
    )
    optimal = []  # per iteration: how many tours no further search improves

    def count(colony, walks):
        again = walks.routes.copy()
        nn = colony.plugins["three-opt"]._nn
        optimal.append(sum(three_opt(r, eil51.dist, nn) == 0 for r in again))

    acokit.run(eil51, variant, ants=6, iterations=3, seed=0, on_iteration=count)
    assert optimal == ([6] * 3 if apply_to == "all" else [1] * 3)


class TestThreeOpt(PluginConformance):
    plugin_class = ThreeOpt
    base_variant = "as"

    def make_problem(self, seed: int = 0) -> TSPProblem:
        return TSPProblem(EIL51)

    def reference_length(self, problem: TSPProblem) -> float:
        return 426.0  # eil51's optimum

    def is_legal(self, problem: TSPProblem, route: np.ndarray) -> bool:
        return problem.is_legal(route)
