"""PFACO's three strategies pinned by their behaviour, independently of recorded hashes.

Every expected value is computed here, by hand or by a few lines written from the paper
(``../shared/papers/pfaco.tex``, section III: eq. 5-6 ADPI, Algorithm 1 and III-B PSPRS,
eq. 7 and III-C LTOS) and the plugins' documented choices (the elite list holds the best
``round(0.1 M)`` distinct routes, the top-quality set the best ``ceil(0.5 M)`` walks, each
elite deposits 5 times; LTOS looks back ``depth`` = 2 nodes beyond the parent). Nothing
here asks acokit for an expected value: moves, lengths, turns and edge indices come from
``tests/oracle.py`` (which shares no code with acokit) or from the slot convention
``slot k = DIRS[k]`` spelt out below.

Mutants these tests kill (each verified by applying it to a copy of the package and
running this file against the copy; see the docstrings):

* PSPRS merge ranked the wrong way round (psprs.py ``ranks[i][0] <= keys[j]`` -> ``>=``);
* LTOS deposit without its Turn term (ltos.py ``Q / (L + w Turn)`` -> ``Q / L``);
* LTOS looking back one node less, in the walk (``reparent_step``) and after it
  (``reparent_routes``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle import path_length, step_cost, turns

import acokit
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem
from acokit.testing import TRAP_MAP
from acokit_plugins.ltos import reparent_routes

SQRT2, SQRT5 = math.sqrt(2.0), math.sqrt(5.0)
#: The grid's slot convention (GridProblem: "slot k is the move DIRS[k]", y grows down).
DIRS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))
OPEN3 = "...\n...\n..."


def free_of(text: str) -> list[list[bool]]:
    return [[c == "." for c in row] for row in text.splitlines()]


def problem_of(text: str, start, goal) -> GridProblem:
    return GridProblem(Grid.from_ascii(text), start, goal)


def colony_of(variant, problem, ants=1, iterations=1, seed=0) -> Colony:
    colony = Colony.build(problem, acokit.resolve_variant(variant), ants, iterations, seed)
    colony.initialize()
    return colony


def node(point, width: int) -> int:
    return point[1] * width + point[0]


def point(n: int, width: int) -> tuple[int, int]:
    return (int(n) % width, int(n) // width)


def edge(a, b, width: int) -> int:
    """Flat index into tau (node * 8 + slot) of the move a -> b."""
    return node(a, width) * 8 + DIRS.index((b[0] - a[0], b[1] - a[1]))


def route_points(walks, k: int, width: int) -> list[tuple[int, int]]:
    return [point(n, width) for n in walks.routes[k, : walks.sizes[k]]]


def edge_value(tau: np.ndarray, a, b, width: int) -> float:
    return float(tau.reshape(-1)[edge(a, b, width)])


# --- ADPI, eq. (5)-(6) -------------------------------------------------------------------


def test_adpi_values_computed_by_hand_on_an_open_3x3_map():
    """tau0_ij = a Euc(S,T) / (Euc(S,j) + Euc(j,T)), a = 2 iff d(i,T) > d(j,T), else 1.

    S = (0, 0), T = (2, 2), Euc(S, T) = 2 sqrt 2. Each case worked out in its comment.
    """
    p = problem_of(OPEN3, (0, 0), (2, 2))
    tau = colony_of("pfaco", p).tau
    cases = {
        # on the segment S-T, approaching T: ratio 1, a = 2
        ((0, 0), (1, 1)): 2.0,
        # back to S: Euc(S,S) + Euc(S,T) = Euc(S,T): ratio 1; d(i,T) = sqrt2 < 2 sqrt2: a = 1
        ((1, 1), (0, 0)): 1.0,
        # j = (1,0): 2 sqrt2 / (1 + sqrt5) = 0.87403..., approaching (2.83 > 2.24): a = 2
        ((0, 0), (1, 0)): 2 * (2 * SQRT2 / (1 + SQRT5)),
        # j = (2,0): 2 sqrt2 / (2 + 2) = 0.70711, d(i,T) = sqrt5 > 2: a = 2
        ((1, 0), (2, 0)): 2 * (2 * SQRT2 / 4),
        # into T: Euc(S,T) / (Euc(S,T) + 0) = 1, approaching: a = 2
        ((2, 1), (2, 2)): 2.0,
        # out of T: j = (2,1), 2 sqrt2 / (sqrt5 + 1), d(T,T) = 0 is not > 1: a = 1
        ((2, 2), (2, 1)): 2 * SQRT2 / (SQRT5 + 1),
        # equal distance to T (1 and 1): not closer, a = 1
        ((1, 2), (2, 1)): 2 * SQRT2 / (SQRT5 + 1),
        # diagonal away from T: j = (0,1)... from (1,2): d(i,T) = 1 < sqrt5: a = 1
        ((1, 2), (0, 1)): 2 * SQRT2 / (1 + SQRT5),
    }
    for (a, b), expected in cases.items():
        assert edge_value(tau, a, b, 3) == pytest.approx(expected, rel=1e-12), (a, b)


def test_adpi_gives_no_pheromone_to_moves_that_do_not_exist():
    # the centre is blocked: no move into it, and (strict corners) no diagonal past it
    p = problem_of("...\n.@.\n...", (0, 0), (2, 2))
    tau = colony_of("pfaco", p).tau
    assert edge_value(tau, (1, 0), (1, 1), 3) == 0.0
    assert edge_value(tau, (1, 0), (2, 1), 3) == 0.0  # cuts the blocked corner
    assert (tau[node((1, 1), 3)] == 0).all()  # a blocked cell has no moves
    assert edge_value(tau, (1, 0), (2, 0), 3) == pytest.approx(2 * (2 * SQRT2 / 4))


def adpi_by_hand(free, start, goal) -> dict:
    """Eq. (5)-(6) on every legal move (a, b) of the map, written from the paper alone."""

    def euc(u, v):
        return math.hypot(u[0] - v[0], u[1] - v[1])

    values = {}
    for y, row in enumerate(free):
        for x, ok in enumerate(row):
            for dx, dy in DIRS:
                i, j = (x, y), (x + dx, y + dy)
                if ok and step_cost(free, i, j, "strict") is not None:
                    denominator = euc(start, j) + euc(j, goal)
                    ratio = euc(start, goal) / denominator if denominator > 0 else 0.0
                    values[(i, j)] = (2.0 if euc(i, goal) > euc(j, goal) else 1.0) * ratio
    return values


@st.composite
def maps_with_ends(draw, max_side=6):
    w, h = draw(st.integers(2, max_side)), draw(st.integers(2, max_side))
    cells = draw(st.lists(st.booleans(), min_size=w * h, max_size=w * h))
    free = [[not cells[y * w + x] or (x, y) == (0, 0) for x in range(w)] for y in range(h)]
    open_cells = [(x, y) for y in range(h) for x in range(w) if free[y][x]]
    start = draw(st.sampled_from(open_cells))
    goal = draw(st.sampled_from(open_cells))
    text = "\n".join("".join("." if c else "@" for c in row) for row in free)
    return text, free, start, goal


@settings(max_examples=40, deadline=None)
@given(case=maps_with_ends())
def test_adpi_is_equation_5_on_every_move_of_random_maps(case):
    """Kills ``a = 2`` also at equal distance (adpi.py ``>`` -> ``>=``; verified)."""
    text, free, start, goal = case
    p = problem_of(text, start, goal)
    tau = colony_of("pfaco", p).tau
    expected = np.zeros(tau.size)
    for (a, b), value in adpi_by_hand(free, start, goal).items():
        expected[edge(a, b, p.width)] = value
    if start == goal:  # the plugin's documented choice: 0 everywhere
        expected[:] = 0.0
    assert np.allclose(tau.reshape(-1), expected, rtol=1e-12, atol=0.0)


# --- LTOS deposit, eq. (7) ---------------------------------------------------------------


def test_ltos_deposit_amount_is_q_over_length_plus_turns():
    """Eq. (7): Delta tau = Q / (L_k + Turn_k). Kills the mutant ``Q / L`` (verified)."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    for variant, Q, weight in (("pfaco", 2.0, 1.0),
                               (acokit.resolve_variant("pfaco", {"Q": 3.0, "turn_weight": 0.5}),
                                3.0, 0.5)):  # fmt: skip
        colony = colony_of(variant, p)
        lengths = np.array([10.0, 8.5, 3 * SQRT2, 4.0])
        n_turns = np.array([3, 0, 1, 2])
        amounts = colony.hooks.deposit_amount(colony, lengths, n_turns)
        by_hand = [Q / (10 + 3 * weight), Q / 8.5, Q / (3 * SQRT2 + weight), Q / (4 + 2 * weight)]
        assert amounts == pytest.approx(by_hand, rel=1e-12)


CORRIDOR = "...\n@@."  # the only route from (0,0) to (2,1): right, right, down (L 3, 1 turn)


def test_one_pfaco_iteration_on_a_forced_route_lays_six_times_q_over_l_plus_turn():
    """M = 1: the walk is the top-quality set (weight 1) and the single elite (5 copies), so
    each of its edges gets 6 Q / (L + Turn) = 6 * 2 / (3 + 1) = 3 after evaporation by
    rho = 0.2 (eq. 1 and 7, Algorithm 1). The initial values are ADPI's, by hand
    (S = (0,0), T = (2,1), Euc(S,T) = sqrt5). Kills the mutant ``Q / L`` (would lay 4,
    verified)."""
    p = problem_of(CORRIDOR, (0, 0), (2, 1))
    colony = colony_of("pfaco", p)
    tau_before = colony.tau.copy()
    walks = colony.step()
    assert walks.success[0] and route_points(walks, 0, 3) == [(0, 0), (1, 0), (2, 0), (2, 1)]
    tau0 = {
        ((0, 0), (1, 0)): 2 * SQRT5 / (1 + SQRT2),  # approaching: sqrt5 > sqrt2
        ((1, 0), (2, 0)): 2 * SQRT5 / (2 + 1),  # approaching: sqrt2 > 1
        ((2, 0), (2, 1)): 2.0,  # into T
    }
    expected = 0.8 * tau_before.reshape(-1)
    for (a, b), value in tau0.items():
        expected[edge(a, b, 3)] = 0.8 * value + 6 * 2.0 / (3 + 1)
    assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-12, atol=0.0)


# --- LTOS re-parenting: the look-back depth ----------------------------------------------

# Around the centre of an open 3x3 map: A (0,1) -> B (1,2) -> C (2,1) -> D (1,0), three
# diagonal moves. A-C and B-D are two cells apart (no move), A-D is a legal diagonal: only a
# look-back of 2 (D's parent C, then B, then A) finds the shortcut; a look-back of 1 never
# does. The route A, D is sqrt2 long instead of 3 sqrt2.
DIAMOND = [(0, 1), (1, 2), (2, 1), (1, 0)]


def crafted_walks(p: GridProblem, routes: list[list[tuple[int, int]]]) -> acokit.Walks:
    longest = max(len(r) for r in routes)
    rows = [[node(q, p.width) for q in r] + [-1] * (longest - len(r)) for r in routes]
    return acokit.Walks(
        routes=np.array(rows, dtype=np.int32),
        sizes=np.array([len(r) for r in routes], dtype=np.int32),
        success=np.ones(len(routes), dtype=bool),
    )


def post_walk(routes, depth=None, text=OPEN3, start=None, goal=None):
    """The ``ltos-post-walk`` plugin's hook on crafted walks; the routes it leaves."""
    start, goal = start or routes[0][0], goal or routes[0][-1]
    p = problem_of(text, start, goal)
    params = {} if depth is None else {"depth": depth}
    variant = acokit.resolve_variant("pfaco").with_plugin(("ltos-post-walk", params))
    colony = colony_of(variant, p)
    walks = crafted_walks(p, routes)
    colony.hooks.post_walk(colony, walks)
    return [route_points(walks, k, p.width) for k in range(len(routes))]


def test_post_walk_ltos_default_depth_removes_a_detour_only_depth_2_can_remove():
    """Kills the post-walk mutant that looks back one node less (verified): with it the
    default depth acts as 1 and the diamond stays."""
    assert post_walk([DIAMOND]) == [[DIAMOND[0], DIAMOND[-1]]]
    assert post_walk([DIAMOND], depth=2) == [[DIAMOND[0], DIAMOND[-1]]]
    assert post_walk([DIAMOND], depth=1) == [DIAMOND]


def test_post_walk_ltos_takes_the_earliest_ancestor_and_depth_1_removes_one_node():
    """Kills a look-back that tries the nearest ancestor first (verified)."""
    # (0,0) (1,0) (2,1) (1,1): at (1,1) both (1,0) [back 1] and (0,0) [back 2] reach it;
    # the earliest wins with depth 2, the only one in reach with depth 1.
    route = [(0, 0), (1, 0), (2, 1), (1, 1)]
    assert post_walk([route]) == [[(0, 0), (1, 1)]]
    assert post_walk([route], depth=1) == [[(0, 0), (1, 0), (1, 1)]]
    # a one-node detour: (0,0) -> (1,0) -> (1,1), and (0,0) -> (1,1) is a legal diagonal
    assert post_walk([[(0, 0), (1, 0), (1, 1)]], depth=1) == [[(0, 0), (1, 1)]]
    # strict corners: the diagonal (1,0) -> (2,1) past the blocked (1,1) is no move, so the
    # corridor's route keeps every node
    assert post_walk([[(0, 0), (1, 0), (2, 0), (2, 1)]], text=CORRIDOR) == [
        [(0, 0), (1, 0), (2, 0), (2, 1)]
    ]


def forced_walk(variant, route):
    """One ant walking ``route`` on the open 3x3 map: pheromone 1 on its moves, 0 on every
    other move, so each step has one move of positive weight (the roulette takes it)."""
    p = problem_of(OPEN3, route[0], route[-1])
    colony = colony_of(variant, p)
    colony.tau[...] = 0.0
    for a, b in zip(route[:-1], route[1:], strict=True):
        colony.tau.reshape(-1)[edge(a, b, 3)] = 1.0
    walks = colony.walk()
    assert walks.success[0]
    return route_points(walks, 0, 3)


def test_in_walk_ltos_default_depth_removes_a_detour_only_depth_2_can_remove():
    """LTOS during the walk (the ``ltos`` plugin of ``pfaco``): the ant walks the diamond and,
    on reaching D, re-parents it to A. Kills the in-walk mutant that looks back one node
    less (verified)."""
    assert forced_walk("pfaco", DIAMOND) == [DIAMOND[0], DIAMOND[-1]]
    depth_1 = acokit.resolve_variant("pfaco", {"ltos.depth": 1})
    assert forced_walk(depth_1, DIAMOND) == DIAMOND
    assert (
        forced_walk(acokit.resolve_variant("pfaco", {"ltos.reparent": False}), DIAMOND) == DIAMOND
    )


def test_in_walk_ltos_takes_the_earliest_ancestor():
    route = [(0, 0), (1, 0), (2, 1), (1, 1)]
    assert forced_walk("pfaco", route) == [(0, 0), (1, 1)]
    assert forced_walk(acokit.resolve_variant("pfaco", {"ltos.depth": 1}), route) == [
        (0, 0),
        (1, 0),
        (1, 1),
    ]


def reparent_by_hand(free, route, depth):
    """The rule of LTOS (section III-C as the plugin documents it), one node at a time: each
    node reached is re-parented to the earliest of the ``depth`` route nodes before its
    parent that reaches it in one legal move; the nodes in between leave the route."""
    out = [route[0]]
    for v in route[1:]:
        out.append(v)
        for back in range(min(depth, len(out) - 2), 0, -1):
            if step_cost(free, out[-2 - back], v, "strict") is not None:
                del out[-1 - back : -1]
                break
    return out


@st.composite
def random_walks(draw):
    """A map and a self-avoiding walk on it (my own random walk, legal moves only)."""
    text, free, start, _ = draw(maps_with_ends(max_side=7))
    route, seen = [start], {start}
    for _ in range(draw(st.integers(1, 30))):
        x, y = route[-1]
        options = [(x + dx, y + dy) for dx, dy in DIRS
                   if (x + dx, y + dy) not in seen
                   and step_cost(free, (x, y), (x + dx, y + dy), "strict") is not None]  # fmt: skip
        if not options:
            break
        route.append(draw(st.sampled_from(options)))
        seen.add(route[-1])
    return text, free, route


@settings(max_examples=60, deadline=None)
@given(case=random_walks(), depth=st.integers(1, 4))
def test_post_walk_re_parenting_follows_the_rule_on_random_walks(case, depth):
    text, free, route = case
    w = len(free[0])
    walks = acokit.Walks(
        routes=np.array([[node(q, w) for q in route]], dtype=np.int32),
        sizes=np.array([len(route)], dtype=np.int32),
        success=np.array([True]),
    )
    neighbors = problem_of(text, route[0], route[-1]).neighbors
    reparent_routes(walks.routes, walks.sizes, walks.success, neighbors, depth)
    got = route_points(walks, 0, w)
    assert got == reparent_by_hand(free, route, depth)
    # what follows from the rule: a legal route with the same ends, a subsequence of the
    # walk, never longer
    assert got[0] == route[0] and got[-1] == route[-1]
    assert all(q in route for q in got) and sorted(got, key=route.index) == got
    assert path_length(free, got) <= path_length(free, route) + 1e-12


# --- PSPRS over several iterations --------------------------------------------------------


def length_and_turns(points) -> tuple[float, int]:
    length = sum(SQRT2 if a[0] != b[0] and a[1] != b[1] else 1.0
                 for a, b in zip(points[:-1], points[1:], strict=True))  # fmt: skip
    return length, turns(points)


class EliteOracle:
    """The global elite list as the paper and the plugin's docstring state it, kept by hand:
    the best ``size`` distinct routes seen so far (shorter, then fewer turns), an earlier
    route before a later one of equal rank."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.seen: dict[tuple, tuple] = {}  # route -> (rounded length, turns, order seen)

    def add(self, walks_ranked) -> None:
        for points, length, n_turns in walks_ranked:
            self.seen.setdefault(tuple(points), (round(length, 9), n_turns, len(self.seen)))

    def elites(self) -> list[tuple[tuple, float, int]]:
        best = sorted(self.seen.items(), key=lambda item: item[1])[: self.size]
        return [(route, key[0], key[1]) for route, key in best]


def successful_walks_ranked(walks, width):
    """(points, length, turns) of each successful walk, best first, ties by ant index."""
    rows = []
    for k in np.flatnonzero(walks.success):
        points = route_points(walks, k, width)
        length, n_turns = length_and_turns(points)
        rows.append((round(length, 9), n_turns, int(k), points, length))
    rows.sort(key=lambda r: r[:3])
    return [(points, length, n_turns) for _, n_turns, _, points, length in rows]


@pytest.mark.parametrize(("ants", "seed"), [(20, 0), (25, 1)])
def test_psprs_keeps_the_best_routes_so_far_and_deposits_them_five_times(ants, seed):
    """Over 10 iterations of PFACO on the trap map, after every iteration:

    * the elite list is the best ``round(0.1 M)`` distinct routes seen in any iteration
      so far (kept by hand), its first the colony's best so far;
    * the pheromone is eq. (1) with the deposit set of Algorithm 1: the iteration's best
      ``ceil(M / 2)`` walks once and each elite 5 times, each laying Q / (L + Turn) (eq. 7)
      on its moves, all computed here from the walks' routes.

    Kills the mutant that ranks the merge of elites and walks the wrong way round (the elite
    list keeps iteration 0's routes while the best so far improves; verified) and the
    deposit mutant ``Q / L`` (verified).
    """
    p = problem_of(TRAP_MAP, (0, 0), (11, 9))
    colony = colony_of("pfaco", p, ants=ants, iterations=10, seed=seed)
    size, top = max(1, math.floor(0.1 * ants + 0.5)), math.ceil(0.5 * ants)
    oracle = EliteOracle(size)
    best_lengths = []
    for iteration in range(10):
        colony.iteration = iteration
        tau_before = colony.tau.copy()
        walks = colony.step()
        ranked = successful_walks_ranked(walks, p.width)
        oracle.add(ranked)
        elites = colony.plugins["psprs"].elites
        want = oracle.elites()
        assert [tuple(point(n, p.width) for n in e.route) for e in elites] == [
            route for route, _, _ in want
        ]
        assert [(round(e.length, 9), e.turns) for e in elites] == [(L, t) for _, L, t in want]
        assert elites[0].length == pytest.approx(colony.best.length, abs=1e-9)
        best_lengths.append(colony.best.length)

        expected = 0.8 * tau_before.reshape(-1)
        deposit_set = [(points, length, n_turns, 1.0) for points, length, n_turns in ranked[:top]]
        for route, _, _ in want:
            length, n_turns = length_and_turns(route)
            deposit_set.append((list(route), length, n_turns, 5.0))
        for points, length, n_turns, weight in deposit_set:
            for a, b in zip(points[:-1], points[1:], strict=True):
                expected[edge(a, b, p.width)] += weight * 2.0 / (length + n_turns)
        assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-12, atol=1e-300)
    # the case that matters: the best so far improved after the first iteration
    assert best_lengths[-1] < best_lengths[0] - 1e-9


@pytest.mark.parametrize(("ants", "size", "top"), [(1, 1, 1), (7, 1, 4), (15, 2, 8), (25, 3, 13)])
def test_psprs_sizes_follow_point_one_m_and_half_m(ants, size, top):
    """The top-quality set is the best ceil(0.5 M) walks (weight 1) and the elite list
    round(0.1 M) routes, at least 1 (weight 5), section III-B. Kills ``copies - 1`` and a
    top half of ``floor(0.5 M)`` (verified)."""
    p = problem_of(TRAP_MAP, (0, 0), (11, 9))
    colony = colony_of("pfaco", p, ants=ants, seed=3)
    walks = colony.step()
    selection = colony.hooks.deposit_selection(colony, walks)  # same walks: elites unchanged
    ranked = successful_walks_ranked(walks, p.width)
    assert walks.success.sum() >= top
    assert selection.ants.size == top
    assert selection.ant_weights().tolist() == [1.0] * top
    got = [length_and_turns(route_points(walks, k, p.width)) for k in selection.ants]
    assert [n_turns for _, n_turns in got] == [n_turns for _, _, n_turns in ranked[:top]]
    assert [length for length, _ in got] == pytest.approx([length for _, length, _ in ranked[:top]])
    distinct = len({tuple(points) for points, _, _ in ranked})
    assert [w for _, w in selection.solutions] == [5.0] * min(size, distinct)


def test_psprs_elite_list_holds_the_best_distinct_routes_even_when_the_top_half_repeats_one():
    """The docstring: the elite list keeps the best round(0.1 M) distinct solutions found so
    far. M = 20 (2 elites, top half 10): ten walks repeat R1 (L 3), ten walk R2 (L 1 + 2
    sqrt2). Two distinct solutions were found, so the list should be [R1, R2]."""
    p = problem_of("....\n....", (0, 0), (3, 0))
    colony = colony_of("pfaco", p, ants=20)
    r1, r2 = [(0, 0), (1, 0), (2, 0), (3, 0)], [(0, 0), (1, 1), (2, 1), (3, 0)]
    walks = crafted_walks(p, [r1] * 10 + [r2] * 10)
    walks.lengths = np.array([3.0] * 10 + [1 + 2 * SQRT2] * 10)
    walks.turns = np.array([0] * 10 + [2] * 10, dtype=np.int64)
    colony.hooks.deposit_selection(colony, walks)
    elites = colony.plugins["psprs"].elites
    assert [[point(n, p.width) for n in e.route] for e in elites] == [r1, r2]
