"""Tests that kill the mutants the mutation run left alive (benchmarks/results/mutation.md).

``python benchmarks/mutation.py`` (cosmic-ray, configured in benchmarks/mutation.toml) mutates
the strategy plugins, ``acokit.sampling`` and ``acokit.experiments.stats`` with
tests/test_speed_invariants.py excluded. Each test here names the mutant it kills (module,
line, the change), and was checked against it: the mutant applied in a worktree, the test
failing, the file restored. Expected values are computed here, by hand or by a few lines of
independent arithmetic, never by asking acokit.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import os
import subprocess
import sys
from collections import namedtuple
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit
from scipy import stats as scipy_stats

import acokit
from acokit import sampling
from acokit.colony import Colony
from acokit.experiments.ranks import critical_difference
from acokit.experiments.stats import (
    a12,
    compare,
    differences,
    factorial_effects,
    friedman,
    iman_davenport,
    mean_ci,
    mean_ranks,
    median_with_ci,
)
from acokit.grid import SLOT_OF, Grid, GridProblem
from acokit.tsp import TSPProblem
from acokit.tune.race import n_elites, wilcoxon_prunes
from acokit.walks import Solution
from acokit_plugins.acs import ACSGlobalUpdate
from acokit_plugins.adpi import ADPI
from acokit_plugins.ant_system import InverseLength
from acokit_plugins.bwas import BestWorst
from acokit_plugins.dead_end_penalty import dead_end_moves
from acokit_plugins.elitist import Elitist
from acokit_plugins.estimates import greedy_walk_length, length_estimate
from acokit_plugins.heuristics import EdgeHeuristic, GoalHeuristic
from acokit_plugins.ihmaco import (
    IhmacoEvaporation,
    IhmacoFitness,
    IhmacoTurn,
    _shrink_before,
    start_goal_heading,
)
from acokit_plugins.ihmaco import _end as _ihmaco_end
from acokit_plugins.init_strategies import IhmacoInit, InverseDistanceInit, MsaacoInit, NcaacoInit
from acokit_plugins.ltos import LTOS, reparent_routes
from acokit_plugins.mmas import (
    MMASBounds,
    MMASDeposit,
    branching_factor,
    options_along,
    tau_min_of,
)
from acokit_plugins.pseudo_random import linear_q0, mean_initial_pheromone
from acokit_plugins.psprs import PSPRS
from acokit_plugins.rules import Heterogeneous, _look_ahead_weight, _own_weight
from acokit_plugins.scale import ProgressHeuristic, _line_is_clear, shortcut_routes
from acokit_plugins.three_opt import ThreeOpt, _improve_city, three_opt, three_opt_all
from acokit_plugins.two_opt import TwoOpt, local_search, local_search_all, or_opt, two_opt

#: The grid's slot convention (GridProblem: "slot k is the move DIRS[k]", y grows down).
DIRS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))
OPEN3 = "...\n...\n..."
CORRIDOR = "...\n@@."  # the only route from (0,0) to (2,1): right, right, down (L 3, 1 turn)


def problem_of(text: str, start, goal) -> GridProblem:
    return GridProblem(Grid.from_ascii(text), start, goal)


def node(q, width: int) -> int:
    return q[1] * width + q[0]


def edge(a, b, width: int) -> int:
    """Flat index into tau (node * 8 + slot) of the move a -> b."""
    return node(a, width) * 8 + DIRS.index((b[0] - a[0], b[1] - a[1]))


def colony_of(variant, problem, ants=1, iterations=1, seed=0) -> Colony:
    colony = Colony.build(problem, acokit.resolve_variant(variant), ants, iterations, seed)
    colony.initialize()
    return colony


# --- ant_system.py -------------------------------------------------------------------------


def test_inverse_length_is_q_over_l_below_one_too():
    """``Q / L`` for every length, also below 1 (a TSP with small coordinates): kills
    ant_system.py line 57 ``np.maximum(lengths, 1e-12)`` -> ``1.000000000001``."""
    amount = InverseLength(Q=2.0).acokit_deposit_amount(None, np.array([0.5, 0.25, 4.0]),
                                                        np.zeros(3, dtype=np.int64))  # fmt: skip
    assert amount.tolist() == [4.0, 8.0, 0.5]


# --- adpi.py -------------------------------------------------------------------------------


def test_adpi_on_a_one_cell_map_is_zero():
    """One cell, start == goal: no moves, no pheromone (and no IndexError from looking up a
    second cell): kills adpi.py line 39 ``np.where(p.neighbors >= 0, p.neighbors, 0)`` ->
    ``..., 1)`` (missing moves then look up node 1, which a one-cell map lacks)."""
    p = problem_of(".", (0, 0), (0, 0))
    tau0 = ADPI().acokit_initial_pheromone(SimpleNamespace(problem=p))
    assert tau0.shape == (1, 8) and not tau0.any()


# --- acs.py --------------------------------------------------------------------------------


def _acs_colony():
    """An open 3x3 map whose best-so-far route (along the top row) differs from this
    iteration's best (down the left column); pheromone 1 everywhere."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    best = [(0, 0), (1, 0), (2, 0)]
    iteration_best = [(0, 0), (0, 1), (0, 2)]

    def solution(points):
        return Solution(np.array([node(q, 3) for q in points], dtype=np.int32), 2.0, 0)

    colony = SimpleNamespace(problem=p, tau=np.ones((9, 8)), best=solution(best),
                             iteration_best=solution(iteration_best))  # fmt: skip
    return colony, best, iteration_best


@pytest.mark.parametrize("target", ["best-so-far", "iteration-best"])
def test_acs_global_update_uses_the_solution_its_target_names(target):
    """ACS as published updates the best-so-far route's edges only; ``target =
    "iteration-best"`` the iteration's best. Kills acs.py line 35 ``self.target ==
    "best-so-far"`` -> ``!=`` (the two targets swapped; with one iteration they coincide)."""
    colony, best, iteration_best = _acs_colony()
    plugin = ACSGlobalUpdate(rho=0.25, target=target)
    chosen = best if target == "best-so-far" else iteration_best
    [(solution, weight)] = plugin.acokit_deposit_selection(colony, None)
    assert weight == 0.25 and solution is (colony.best if chosen is best else colony.iteration_best)
    plugin.acokit_evaporate(colony)
    expected = np.ones(9 * 8)
    for a, b in zip(chosen[:-1], chosen[1:], strict=True):
        expected[edge(a, b, 3)] = 0.75
    assert colony.tau.reshape(-1).tolist() == expected.tolist()


# --- psprs.py ------------------------------------------------------------------------------


def test_psprs_with_fewer_distinct_routes_than_elites_keeps_what_there_is():
    """M = 20 on the corridor: the elite list has room for round(0.1 M) = 2 routes but only one
    exists; the list holds it once. Each of its edges then gets the top half (10 walks,
    weight 1) plus 5 elite copies: 15 Q / (L + Turn) = 15 * 2 / (3 + 1) = 7.5 after
    evaporation by rho = 0.2. Kills psprs.py line 60 ``i < len(elites)`` -> ``<=`` in the
    merge loop's condition (reads past the elites once both lists are spent)."""
    p = problem_of(CORRIDOR, (0, 0), (2, 1))
    colony = colony_of("pfaco", p, ants=20)
    tau_before = colony.tau.reshape(-1).copy()
    walks = colony.step()
    assert walks.success.all()
    psprs = colony.plugins["psprs"]
    assert [e.route.tolist() for e in psprs.elites] == [[0, 1, 2, 5]]
    expected = 0.8 * tau_before
    for a, b in [((0, 0), (1, 0)), ((1, 0), (2, 0)), ((2, 0), (2, 1))]:
        expected[edge(a, b, 3)] += 15 * 2.0 / (3 + 1)
    assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-12, atol=0.0)
    assert math.isclose(psprs.elites[0].length, 3.0)


def _walks(routes, lengths, turns, success=None) -> acokit.Walks:
    """Crafted walks (PSPRS reads only routes, sizes, success, lengths and turns)."""
    longest = max(len(r) for r in routes)
    return acokit.Walks(
        routes=np.array([r + [-1] * (longest - len(r)) for r in routes], dtype=np.int32),
        sizes=np.array([len(r) for r in routes], dtype=np.int32),
        success=np.ones(len(routes), bool) if success is None else np.array(success),
        lengths=np.array(lengths, dtype=np.float64),
        turns=np.array(turns, dtype=np.int64),
    )


def test_psprs_keeps_its_elites_through_an_iteration_without_a_success():
    """M = 1 (one elite): a first iteration fills the list, a second where no ant arrives
    leaves it, and the elite still deposits its 5 copies. Kills psprs.py line 54 ``not
    lengths or ...`` -> ``not lengths and ...`` (then reads the first of no walks)."""
    psprs, colony = PSPRS(), SimpleNamespace(n_ants=1)
    psprs.acokit_deposit_selection(colony, _walks([[0, 1, 2]], [2.0], [0]))
    selection = psprs.acokit_deposit_selection(
        colony, _walks([[0, 3]], [math.inf], [0], success=[False])
    )
    assert [e.route.tolist() for e in psprs.elites] == [[0, 1, 2]]
    assert list(selection.ants) == []
    assert [(e.route.tolist(), w) for e, w in selection.solutions] == [([0, 1, 2], 5.0)]


def test_psprs_ranks_lengths_equal_to_1e_9_by_their_turns():
    """Lengths within 1e-9 are equal (the same path summed in another order): a walk 4e-10
    longer than the elite but with fewer turns ranks before it and replaces it (M = 1).
    Kills psprs.py line 52 ``.round(9)`` -> ``.round(10)``."""
    psprs, colony = PSPRS(), SimpleNamespace(n_ants=1)
    psprs.acokit_deposit_selection(colony, _walks([[0, 1, 2]], [3.0], [1]))
    psprs.acokit_deposit_selection(colony, _walks([[0, 4, 2]], [3.0 + 4e-10], [0]))
    assert [e.route.tolist() for e in psprs.elites] == [[0, 4, 2]]


# --- init_strategies.py ------------------------------------------------------------------


def test_goal_distance_inits_on_a_one_cell_map_are_zero():
    """One cell: no moves, so no pheromone (and no look-up of a second cell). Kills
    init_strategies.py line 26 ``np.where(p.neighbors >= 0, p.neighbors, 0)`` -> ``..., 1)``."""
    p = problem_of(".", (0, 0), (0, 0))
    for plugin in (InverseDistanceInit(), IhmacoInit(), NcaacoInit(), MsaacoInit(mapping="head")):
        tau0 = plugin.acokit_initial_pheromone(SimpleNamespace(problem=p))
        assert tau0.shape == (1, 8) and not tau0.any(), plugin.name


def test_start_goal_ratio_is_zero_everywhere_when_start_is_goal():
    """``r(x) = d(S, E) / (d(S, x) + d(x, E))`` is 0 / (...) = 0 when S == E, also at x = S
    (0 / 0, taken as 0: the module's rule), so MAACO's rule lays nothing on a 2-cell map with
    S == E. Kills init_strategies.py line 34 ``nan=0.0`` -> ``nan=1.0`` (r(S) = 1: the
    move out of S would get tau0)."""
    p = problem_of("..", (0, 0), (0, 0))
    tau0 = MsaacoInit().acokit_initial_pheromone(SimpleNamespace(problem=p))
    assert tau0.shape == (2, 8) and not tau0.any()


# --- sampling.py ---------------------------------------------------------------------------
# The sampling rules called with chosen draws: ``sampling.draw`` calls the C function at the
# address ``rng[0]`` with ``rng[1]``; a ctypes callback there returns the draws a test names.
# U_MAX: the largest double below 1, the largest draw a Generator's random() returns.
U_MAX = (2**53 - 1) / 2**53
_DRAW = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p)


class FixedDraws:
    """rng pointers whose draws are ``values`` in turn; ``used`` counts the draws taken."""

    def __init__(self, *values: float):
        self.values, self.used = list(values), 0

        def draw(_state):
            self.used += 1
            return self.values[self.used - 1]

        self._callback = _DRAW(draw)  # kept alive as long as the pointers are used
        address = ctypes.cast(self._callback, ctypes.c_void_p).value
        self.pointers = np.array([address, 0], dtype=np.uintp)


@njit
def _roulette(weights, rng):
    cum = np.cumsum(weights)
    return sampling.roulette(weights, cum, cum[-1], rng)


@njit
def _roulette_total(weights, cum, total, rng):
    return sampling.roulette(weights, cum, total, rng)


@njit
def _greedy(weights, rng):
    return sampling.greedy(weights, rng)


@njit
def _uniform(free, rng):
    return sampling.uniform(free, free.sum(), rng)


def test_roulette_with_a_draw_of_zero_takes_the_first_weighted_slot():
    """u = 0 (random() returns 0.0 once in 2**53 draws): r = 0, and the first running sum
    above 0 is slot 1's, not the zero-weight slot 0. Kills sampling.py line 89 ``cum[s] <=
    r`` -> ``cum[s] < r`` (which then picks slot 0, a move of weight 0)."""
    rng = FixedDraws(0.0)
    assert _roulette(np.array([0.0, 1.0, 0.0, 2.0]), rng.pointers) == 1
    assert rng.used == 1


def test_roulette_with_a_draw_on_a_running_sum_takes_the_next_weighted_slot():
    """weights 1, 0, 1 (sums 1, 1, 2), u = 0.5: r = 1 equals the first sums, and the first
    sum *exceeding* r is slot 2's (the rule: ``r < cum[s]``). Kills the same mutant as above."""
    assert _roulette(np.array([1.0, 0.0, 1.0]), FixedDraws(0.5).pointers) == 2


def test_roulette_whose_draw_reaches_the_running_sums_takes_the_last_weighted_slot():
    """A total summed in another order than the running sums (``weights.sum()`` is pairwise,
    ``np.cumsum`` left to right) can lie an ulp above the last sum; then u * total can reach
    it, and the rule takes the last slot of positive weight (the module's convention), not
    slot n. weights 0.5, 0.25, 0 (sums 0.5, 0.75, 0.75), total one ulp above 0.75, the
    largest u: r rounds to 0.75, every sum <= r, so slot 1. Kills sampling.py line 92
    ``weights[s] > 0.0`` -> ``> 1.0`` (returns slot 3 of 3) and the fallback's other mutants."""
    weights = np.array([0.5, 0.25, 0.0])
    cum = np.cumsum(weights)
    total = np.nextafter(cum[-1], 1.0)
    assert U_MAX * total == cum[-1]  # the draw reaches the last running sum
    assert _roulette_total(weights, cum, total, FixedDraws(U_MAX).pointers) == 1


def test_greedy_reads_only_its_own_slots():
    """Greedy over a view of the first 3 of 5 weights, [1, 5, 2]: slot 1, without a draw
    (no tie), whatever lies past the view. Kills sampling.py line 106 ``range(n - 1, -1,
    -1)`` -> ``range(n + 1, ...)`` (reads the two weights past the view, 5 and 5: a tie)."""
    buffer = np.array([1.0, 5.0, 2.0, 5.0, 5.0])
    rng = FixedDraws(0.0, 0.0)
    assert _greedy(buffer[:3], rng.pointers) == 1
    assert rng.used == 0


@njit
def _pseudo_random(weights, q0, rng):
    cum = np.cumsum(weights)
    return sampling.pseudo_random(weights, cum, cum[-1], q0, rng)


@pytest.mark.parametrize(("u", "slot"), [(0.0, 1), (U_MAX, 3)])
def test_greedy_breaks_a_tie_of_two_with_one_draw(u, slot):
    """Two maxima (slots 1 and 3): one draw picks the first for u < 1/2, the second above.
    Kills sampling.py line 110 ``ties > 1`` -> ``ties > 2`` (a tie of two then takes slot 1
    without a draw) and line 112 ``seen = -1`` -> ``-2`` (counts the maxima from one too
    low: u = 0 then takes slot 3)."""
    rng = FixedDraws(u)
    assert _greedy(np.array([1.0, 3.0, 0.0, 3.0]), rng.pointers) == slot
    assert rng.used == 1


def test_pseudo_random_exploits_only_when_the_draw_is_below_q0():
    """``q0 > 0 and u < q0``: the greedy move with probability exactly q0 (u uniform on the
    2**-53 grid). u = q0 = 0.5 is not below q0, so the roulette draws again (u = 0: slot 0),
    not the greedy slot 1. Kills sampling.py line 137 ``draw(rng) < q0`` -> ``<=``."""
    rng = FixedDraws(0.5, 0.0)
    assert _pseudo_random(np.array([1.0, 3.0, 0.0]), 0.5, rng.pointers) == 0
    assert rng.used == 2


def test_rng_pointers_asked_twice_give_the_generators_addresses():
    """The addresses of the generator's C ``next_double`` and of its state, read here through
    numpy's ctypes interface; asked again for the same generator (a run asks every
    iteration), the same. Kills sampling.py line 71 ``return last[1]`` -> ``last[2]``."""
    generator = np.random.default_rng(7)
    ct = generator.bit_generator.ctypes
    expected = [ctypes.cast(ct.next_double, ctypes.c_void_p).value, ct.state_address]
    assert sampling.rng_pointers(generator).tolist() == expected
    assert sampling.rng_pointers(generator).tolist() == expected


def test_pseudo_random_with_q0_zero_is_the_roulette_and_draws_once():
    """q0 = 0: the roulette alone, one draw per choice (the draw stream stays the Ant
    System's). u = 0 picks slot 0. Kills sampling.py line 137 ``q0 > 0.0`` -> ``q0 >= 0.0``
    (an extra draw first: the roulette then gets u = 0.9, slot 1)."""
    rng = FixedDraws(0.0, 0.9)
    assert _pseudo_random(np.array([1.0, 3.0, 0.0]), 0.0, rng.pointers) == 0
    assert rng.used == 1


def test_greedy_takes_a_maximum_in_the_last_slot_without_a_draw():
    """The largest weight last, no tie: slot n - 1 and no draw. Kills sampling.py line 106
    ``range(n - 1, -1, -1)`` -> ``range(n - 1, -2, -1)`` (its extra pass reads slot -1, the
    last slot again, and counts the maximum twice: a tie that draws)."""
    rng = FixedDraws(0.0, 0.0)
    assert _greedy(np.array([1.0, 2.0, 5.0]), rng.pointers) == 2
    assert rng.used == 0


# --- experiments/stats.py ------------------------------------------------------------------


def test_a_failure_ranks_last_whatever_the_path_lengths():
    """Friedman's ranks put a failure (inf) behind every path, whatever the lengths: with
    lengths 0.5 and 0.25 (a TSP with small coordinates) or 20 and 10 it ranks 3. Kills
    stats.py line 265 ``2.0 * max + 1.0`` -> ``2.0 * max - 1.0`` (a stand-in of 0, the
    shortest, for the failure) and -> ``2.0 / max + 1.0`` (1.1 with lengths 20 and 10)."""
    matrix = pd.DataFrame([[0.5, 0.25, math.inf]] * 6, columns=["a", "b", "c"])
    assert mean_ranks(matrix).tolist() == [2.0, 1.0, 3.0]
    matrix = pd.DataFrame([[20.0, 10.0, math.inf]] * 6, columns=["a", "b", "c"])
    assert mean_ranks(matrix).tolist() == [2.0, 1.0, 3.0]


def test_an_incomplete_three_factor_design_names_its_eight_cells():
    """A 2^3 design has 8 on/off cells; 4 of them are not a design. Kills stats.py line 347
    ``2 ** len(factors)`` -> ``2 * len(factors)`` in the note (the same for 2 factors)."""
    cells = ["c0", "c1", "c2", "c3"]
    design = pd.DataFrame([[False, False, False], [True, False, False], [False, True, False],
                           [False, False, True]], index=cells, columns=["x", "y", "z"])  # fmt: skip
    matrix = pd.DataFrame(np.arange(24.0).reshape(6, 4), columns=cells)
    effects = factorial_effects(matrix, design)
    assert {e.note for e in effects} == {"n/a: design incomplete (4 of 8 on/off cells)"}


def test_a12_with_one_run_against_three_is_the_mean_over_the_runs():
    """X: one run per instance (10); Y: three (9, 9, 11). Per instance A12 = P(X > Y) +
    P(X = Y) / 2 over the 3 pairs = 2/3, not the 1 of comparing X with Y's median 9.
    Kills stats.py line 216 ``x.index.is_unique and y.index.is_unique`` -> ``or``."""
    instances = [f"i{n}" for n in range(6)]
    x = pd.Series(10.0, index=instances)
    y = pd.Series([9.0, 9.0, 11.0] * 6, index=[i for i in instances for _ in range(3)])
    assert compare(x, y).a12 == pytest.approx(2 / 3, abs=1e-12)


def test_the_median_difference_is_inf_when_the_middle_pair_is_a_finite_and_a_failure():
    """Differences 0.25, 0.5, 0.5 and three failures of Y (+inf): the median of six is the
    mean of the 3rd and 4th, 0.5 and +inf: +inf. Kills stats.py line 150 ``limit + 1e-12``
    -> ``limit + 1.000000000001`` (the stand-in's mean with 0.5, 1.25, then passes as a
    finite difference)."""
    median, _ = median_with_ci(np.array([0.25, 0.5, 0.5, math.inf, math.inf, math.inf]))
    assert median == math.inf


def test_the_median_of_three_failures_and_three_paths_is_a_failure():
    """Differences -inf (X failed) x 3, 1, 2, 2: sorted, the middle pair is -inf and 1, whose
    mean is -inf. (Before the fix the stand-in -5 = -(2 * 2 + 1) was averaged with 1: a
    median of -2.0, a difference no instance has.) Kills stats.py ``_rankable``'s stand-in
    ``3.0 * max + 1.0`` and ``2.0 * max + 2.0`` and ``back``'s ``>`` -> ``>=`` as they were
    survivors on the unfixed code (benchmarks/results/mutation.md)."""
    median, _ = median_with_ci(np.array([-math.inf] * 3 + [1.0, 2.0, 2.0]))
    assert median == -math.inf


def test_a_failure_against_one_path_is_a_failure_with_the_path_as_the_upper_end():
    """Differences -inf and 1: the median of two is their mean, -inf. A resample of two has
    median 1 only when both draws are the 1 (probability 1/4), else -inf: the bootstrap
    distribution is 3/4 at -inf, 1/4 at 1, so its 2.5% point is -inf and its 97.5% point 1.
    (Before the fix: median -1.0 = (-3 + 1) / 2 and the CI (-inf, 1.0).)"""
    assert median_with_ci(np.array([-math.inf, 1.0])) == (-math.inf, (-math.inf, 1.0))


def _bootstrap_indices(n: int) -> np.ndarray:
    """The resamples (as indices) of scipy's seeded bootstrap that ``median_with_ci`` runs:
    4999 resamples, seed 20250101 (recorded by a statistic that keeps its input)."""
    seen = []

    def keep(idx, axis=-1):
        seen.append(idx.astype(int))
        return idx.mean(axis=axis)

    scipy_stats.bootstrap((np.arange(n, dtype=float),), keep, n_resamples=4999,
                          method="percentile", rng=20250101)  # fmt: skip
    return seen[-1]


def test_a_ci_end_interpolated_between_a_failure_and_a_path_is_a_failure():
    """15 differences, X failed on instances 0, 1, 2 and 10, finite 1..11 elsewhere. In
    exactly 125 of scipy's 4999 seeded resamples 8 or more of the 15 draws are failures, so
    the median is -inf (counted here from the resamples); sorted, the bootstrap medians are
    -inf at places 0-124 and finite from 125 on. The 2.5% point lies at place 0.025 * 4998
    = 124.95, 95% of the way from the last -inf to the first finite median: with -inf at
    one side it is -inf (before the fix, an interpolation with the stand-in -23: a finite
    lower end). The 97.5% point, at 4873.05, lies between two finite medians, computed here
    from the resamples with the median of the real values."""
    values = np.full(15, -math.inf)
    values[[3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]] = np.arange(1.0, 12.0)
    idx = _bootstrap_indices(15)
    medians = np.sort(np.median(values[idx], axis=1))  # odd n: a median is one of the values
    assert (medians == -math.inf).sum() == 125 and np.isfinite(medians[125])
    upper = medians[4873] + 0.05 * (medians[4874] - medians[4873])
    median, (low, high) = median_with_ci(values)
    assert median == 4.0  # sorted: four -inf, then 1..11; the 8th value is 4
    assert low == -math.inf
    assert high == pytest.approx(upper, abs=1e-12)


def test_a_ci_end_between_two_paths_is_interpolated_with_failures_present():
    """15 differences, two failures of X (-inf) and the paths 1..15 but 6 and 10 (a data set
    found by searching for one whose 97.5% point falls between two distinct finite bootstrap
    medians): with failures present, a CI end between two finite medians is their linear
    interpolation, here 5% of the way from the 4874th to the 4875th sorted median (11 and
    12: 11.05), computed from scipy's recorded resamples. Kills stats.py ``ci_end``'s ``above
    == big`` -> ``!=`` (+inf)."""
    values = np.array([-math.inf, -math.inf, 8, 13, 3, 9, 4, 5, 15, 14, 11, 1, 12, 7, 2])
    medians = np.sort(np.median(values[_bootstrap_indices(15)], axis=1))
    assert (medians[4873], medians[4874]) == (11.0, 12.0)
    _, (_, high) = median_with_ci(values)
    assert high == pytest.approx(11.05, abs=1e-9)


def test_a_ci_end_between_opposite_failures_is_the_failure_it_lies_nearer():
    """15 differences: X failed on instances 0, 1, 2 and 10 (-inf), Y on the other 11
    (+inf). The median is the 8th sorted value, +inf. In 125 of the 4999 resamples 8 or more
    draws are X's failures (median -inf, as counted in the test above), in the rest +inf:
    the 2.5% point lies 95% of the way from the last -inf to the first +inf, so on the
    +inf side (the limit of the interpolation as the stand-ins grow): the CI is (+inf,
    +inf). Kills stats.py ``ci_end``'s ``below == -big and above == big`` -> ``!=`` (either),
    ``-big`` -> ``+big`` and ``np.sign(v) * math.inf`` -> ``/`` (-inf or 0 for the lower
    end)."""
    values = np.full(15, math.inf)
    values[[0, 1, 2, 10]] = -math.inf
    medians = np.sort(np.median(values[_bootstrap_indices(15)], axis=1))
    assert (medians == -math.inf).sum() == 125
    assert median_with_ci(values) == (math.inf, (math.inf, math.inf))


def test_a_ci_end_between_a_failure_and_a_path_is_the_failure_whatever_the_paths_sign():
    """As above, X failed on instances 0, 1, 2 and 10, the paths now 5..15: the 2.5% point
    lies between the last -inf median and the first finite one (>= 5), where the
    interpolation with the stand-in -31 is positive (at least 0.95 * 5 - 0.05 * 31 = 3.2),
    and still the end is -inf. Kills stats.py ``ci_end``'s ``below == -big and above ==
    big`` -> ``or`` (the sign of the interpolation: +inf)."""
    values = np.full(15, -math.inf)
    values[[3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]] = np.arange(5.0, 16.0)
    _, (low, _) = median_with_ci(values)
    assert low == -math.inf


def test_the_median_of_an_even_count_with_failures_is_the_mean_of_two_paths():
    """Differences -inf, 1, 2, 4 (X failed once): sorted, the middle pair is 1 and 2, their
    mean 1.5; with a failure of each side, -inf, 1, 3, +inf: 2. Kills stats.py
    ``median_of``'s ``lo_in & ~hi_in`` -> ``|`` (the lower of the pair, 1) and ``hi_in &
    ~lo_in`` -> ``|`` (the upper, 2 and 3)."""
    assert median_with_ci(np.array([-math.inf, 1.0, 2.0, 4.0]))[0] == 1.5
    assert median_with_ci(np.array([-math.inf, 1.0, 3.0, math.inf]))[0] == 2.0


def test_differences_that_are_all_the_same_failure_need_no_bootstrap():
    """Every difference +inf (or one -inf): median and both ends are that failure, returned
    without a bootstrap (scipy warns on degenerate data; the tests turn warnings into
    errors). Kills stats.py line 188 ``np.all(r == r[0])`` -> ``r[1]`` (one difference: no
    second) and ``==`` -> ``!=`` (the bootstrap of three equal values)."""
    assert median_with_ci(np.array([math.inf] * 3)) == (math.inf, (math.inf, math.inf))
    assert median_with_ci(np.array([-math.inf])) == (-math.inf, (-math.inf, -math.inf))


def test_a_difference_as_large_as_the_largest_is_finite_at_every_size():
    """Three equal differences M: the median and both CI ends are M, at M = 3 and at M =
    20000, where M + 1e-12 rounds to M (the float spacing at 20000 is 3.6e-12). Kills
    stats.py ``back``'s ``abs(v) > limit + 1e-12`` -> ``>=`` (M reported as +inf)."""
    for m in (3.0, 20000.0):
        assert median_with_ci(np.array([m, m, m])) == (m, (m, m))


def test_two_failures_and_a_zero_have_a_failure_as_median():
    """Differences 0, +inf, +inf (no finite difference but 0): the median is +inf. Kills
    stats.py ``back``'s ``limit + 1e-12`` -> ``limit + 1.000000000001`` on the fixed code
    (the stand-in is 2 * 0 + 1 = 1, not beyond 0 + 1.000000000001)."""
    median, _ = median_with_ci(np.array([0.0, math.inf, math.inf]))
    assert median == math.inf


def test_the_median_of_one_difference_is_itself_with_a_zero_width_ci():
    """Kills stats.py line 153 ``np.all(r == r[0])`` -> ``r[1]`` (no second value)."""
    assert median_with_ci(np.array([3.0])) == (3.0, (3.0, 3.0))


def test_iman_davenport_of_perfect_agreement_is_infinite_with_p_zero():
    """Every instance ranks the k configurations the same way: chi2 = N (k - 1), the F
    denominator N (k - 1) - chi2 is 0, and F = inf, p = 0 (N = 6, k = 3: chi2 = 12). Kills
    stats.py line 249 ``denom <= 0`` -> ``denom < 0`` (divides by zero)."""
    assert iman_davenport(12.0, 6, 3) == (math.inf, 0.0)


def test_a_zero_main_effect_does_not_end_the_list_of_effects():
    """Two factors; only Y changes the length (+2 with Y on, on every instance): X's
    contrasts are all zero (n/a), and Y's effect (2) and the interaction (0, n/a) still
    follow. Kills stats.py line 364 ``continue`` -> ``break`` (stops after X)."""
    cells = ["none", "x", "y", "xy"]
    design = pd.DataFrame([[False, False], [True, False], [False, True], [True, True]],
                          index=cells, columns=["x", "y"])  # fmt: skip
    matrix = pd.DataFrame([[10.0 + i, 10.0 + i, 12.0 + i, 12.0 + i] for i in range(6)],
                          columns=cells)  # fmt: skip
    effects = factorial_effects(matrix, design)
    assert [e.term for e in effects] == ["X", "Y", "X x Y"]
    assert [e.effect for e in effects] == [0.0, 2.0, 0.0]
    assert effects[0].note == effects[2].note == "n/a: all 6 contrasts zero"
    assert effects[1].note == "" and effects[1].p == pytest.approx(2 / 2**6)


def test_a_float_noise_difference_is_a_positive_zero():
    """1 - (1 + 1e-12) is float noise: the difference is 0, and +0 (a table never shows
    "-0.0"). Kills stats.py line 123 ``np.round(values, 9) + 0.0`` -> ``- 0.0`` (keeps -0)."""
    d = differences(pd.Series([1.0], index=["i"]), pd.Series([1.0 + 1e-12], index=["i"]))
    assert d.tolist() == [0.0] and not np.signbit(d).any()


def test_friedman_of_configurations_that_tie_everywhere_says_why():
    """Three configurations with the same length on every instance: no test, a note.
    Kills stats.py line 280 ``np.all(a == a[:, :1])`` -> ``!=``."""
    result = friedman(pd.DataFrame([[5.0 + i] * 3 for i in range(6)], columns=["a", "b", "c"]))
    assert result.note == "n/a: all 3 configurations tie everywhere" and math.isnan(result.p)
    assert result.ranks.tolist() == [2.0, 2.0, 2.0]


def test_a_comparison_does_not_depend_on_the_order_the_runs_were_stored_in():
    """Per-instance medians come in instance order, so the seeded bootstrap (which resamples
    by position) gives the same CI whatever order a store returned the runs in. Kills
    stats.py line 130 ``groupby(level=0, sort=True)`` -> ``sort=False``."""
    rng = np.random.default_rng(3)
    instances = [f"i{n:02d}" for n in range(60)]
    index = [i for i in instances for _ in range(2)]
    x = pd.Series(rng.normal(100, 5, len(index)), index=index)
    y = pd.Series(rng.normal(101, 5, len(index)), index=index)
    order = rng.permutation(len(index))
    assert compare(x.iloc[order], y.iloc[order]) == compare(x, y)


def test_a12_of_two_failures_is_a_tie():
    """Both runs failed (inf - inf): a tie, counted half; one failure against a path counts
    whole. Kills stats.py line 85 ``nan=0.0`` -> ``nan=1.0`` (both failed: X longer) and
    line 86 ``neginf=-np.inf`` -> ``+np.inf`` (Y failed: X counted longer)."""
    assert a12([math.inf], [math.inf]) == 0.5
    assert a12([math.inf, 3.0], [math.inf, 3.0]) == 0.5
    assert a12([math.inf], [3.0]) == 1.0
    assert a12([3.0], [math.inf]) == 0.0


def test_lengths_within_1e_9_are_equal_in_differences_and_a12():
    """The same path summed in another order may differ in the last bits; lengths within
    1e-9 are equal: a difference of 4e-10 is 0, and A12 counts it as a tie. Kills stats.py
    line 123 ``np.round(values, 9)`` -> ``np.round(values, 10)``."""
    d = differences(pd.Series([3.0], index=["i"]), pd.Series([3.0 + 4e-10], index=["i"]))
    assert d.tolist() == [0.0]
    assert a12([3.0 + 4e-10], [3.0]) == 0.5


def test_the_mean_of_one_contrast_is_itself_with_a_zero_width_ci():
    """Kills stats.py line 321 ``float(values[0])`` -> ``values[1]`` (no second value)."""
    assert mean_ci(np.array([2.0])) == (2.0, 2.0)


def test_comparisons_on_different_instances_count_the_shared_ones():
    """X on i0..i6, Y on i3..i9: 4 shared of 7 and 7, no test. Kills stats.py line 165
    ``set(mx.index) & set(my.index)`` -> ``|`` (would count the 10 of either)."""
    x = pd.Series(1.0, index=[f"i{n}" for n in range(7)])
    y = pd.Series(2.0, index=[f"i{n}" for n in range(3, 10)])
    result = compare(x, y)
    assert result.pairs == 4 and math.isnan(result.p)
    assert result.note == "n/a: different instances (4 shared of 7 and 7)"


@pytest.mark.parametrize(
    ("n", "note"), [(1, "n/a: 1 pair"), (2, "n/a: 2 pairs"), (5, "n/a: 5 pairs")]
)
def test_too_few_pairs_are_counted_in_words(n, note):
    """Kills stats.py line 168 ``'s' * (n != 1)`` -> ``(n != 2)`` ("2 pair")."""
    index = [f"i{k}" for k in range(n)]
    result = compare(pd.Series(1.0, index=index), pd.Series(2.0, index=index))
    assert (result.pairs, result.note) == (n, note)


def test_a_design_with_a_repeated_on_off_cell_is_incomplete():
    """Four cells for two factors, but two of them are the same on/off combination (x on,
    y off): 3 of the 4 combinations, no effects. Kills stats.py line 346 ``len(combos) !=
    2 ** k or len(matrix.columns) != 2 ** k`` -> ``and``."""
    cells = ["none", "x", "x again", "xy"]
    design = pd.DataFrame([[False, False], [True, False], [True, False], [True, True]],
                          index=cells, columns=["x", "y"])  # fmt: skip
    matrix = pd.DataFrame([[10.0 + i, 11.0 + i, 11.0 + i, 12.0 + i] for i in range(6)],
                          columns=cells)  # fmt: skip
    effects = factorial_effects(matrix, design)
    assert {e.note for e in effects} == {"n/a: design incomplete (3 of 4 on/off cells)"}


def test_iman_davenport_near_perfect_agreement_is_finite():
    """N = 6, k = 3, chi2 = 11.5: F = (N - 1) chi2 / (N (k - 1) - chi2) = 5 * 11.5 / 0.5 =
    115 (Demsar 2006, eq. 2), p from F with 2 and 10 degrees of freedom. Kills stats.py line
    249 ``denom <= 0`` -> ``denom <= 1`` (would call a denominator of 0.5 perfect agreement)."""
    f, p = iman_davenport(11.5, 6, 3)
    assert f == pytest.approx(115.0, rel=1e-12)
    assert p == pytest.approx(scipy_stats.f.sf(115.0, 2, 10), rel=1e-12) and 0 < p < 1e-6


def test_the_default_significance_is_five_percent():
    """Nemenyi's CD at the default alpha is Demsar's (2006, Table 5) alpha = 0.05 value:
    q = 2.343 for k = 3, CD = q sqrt(k (k + 1) / (6 N)) = 2.343 sqrt(12 / 60) over N = 10.
    Kills stats.py line 53 ``ALPHA = 0.05`` -> ``1.05`` (the default of every CD)."""
    assert critical_difference(3, 10) == pytest.approx(2.343 * math.sqrt(12 / 60), abs=1e-3)


# --- ltos.py -------------------------------------------------------------------------------

# A = (0,0) start, B = (1,0), G = (2,0) goal; C = (0,1), P = (1,1); (2,1) blocked, so the
# diagonal P -> G is no move (strict corners) and G is reached from B only.
POCKET = "...\n..@"


def test_in_walk_ltos_frees_a_dropped_cell_when_the_ant_backs_in_beside_it():
    """One ant, pheromone 1 on A->B, B->C, C->P, C->A and B->A only (each step has one move
    of positive weight, or moves that all weigh 0: uniform). By hand: A, B, C: C re-parents to
    A and B leaves the route, tabu but *dropped*; C, P: P re-parents to A (C dropped); P is a
    dead end, the ant backs to A, which frees B and C; A, B, C again: C re-parents to A, B
    dropped; C is a dead end, back to A, B freed; A, B, then G: the route A, B, G, after 7
    moves and 2 backtracks (9 steps).
    Kills ltos.py line 54 ``range(size - 1 - back, size - 1)`` -> ``range(size + 1 - back,
    ...)`` (nodes left the route are not marked dropped, stay tabu for good, and the ant
    ends at A with no way on) and -> ``range(size - 2 - back, ...)`` (the new parent A is
    marked dropped too, freed by the backtrack, and walked into again from B: 12 steps)."""
    p = problem_of(POCKET, (0, 0), (2, 0))
    colony = colony_of("pfaco", p)
    colony.tau[...] = 0.0
    forced = [
        ((0, 0), (1, 0)),
        ((1, 0), (0, 1)),
        ((0, 1), (1, 1)),
        ((0, 1), (0, 0)),
        ((1, 0), (0, 0)),
    ]
    for a, b in forced:
        colony.tau.reshape(-1)[edge(a, b, 3)] = 1.0
    walks = colony.walk()
    assert walks.success[0] and walks.steps == 9
    assert walks.routes[0, : walks.sizes[0]].tolist() == [
        node(q, 3) for q in [(0, 0), (1, 0), (2, 0)]
    ]


def forced_walk(variant, route, text=OPEN3):
    """One ant walking ``route``: pheromone 1 on its moves, 0 on every other move, so each
    step has one move of positive weight (the roulette takes it). The route it ends with."""
    p = problem_of(text, route[0], route[-1])
    colony = colony_of(variant, p)
    colony.tau[...] = 0.0
    for a, b in zip(route[:-1], route[1:], strict=True):
        colony.tau.reshape(-1)[edge(a, b, p.width)] = 1.0
    walks = colony.walk()
    assert walks.success[0]
    return [(int(n) % p.width, int(n) // p.width) for n in walks.routes[0, : walks.sizes[0]]]


def test_in_walk_ltos_takes_a_shortcut_along_slot_0():
    """(0,0), (0,1), then (1,0): the ancestor (0,0) reaches (1,0) by the move east, slot 0
    (``DIRS[0] = (1, 0)``), so (1,0) re-parents to it. Kills ltos.py line 53 ``s >= 0`` ->
    ``s > 0`` and -> ``s >= 1`` (slot 0 taken for no move)."""
    assert forced_walk("pfaco", [(0, 0), (0, 1), (1, 0)]) == [(0, 0), (1, 0)]


ONE_BACK = [(0, 0), (1, 0), (2, 0), (2, 1)]  # D = (2,1): B = (1,0) reaches it, A = (0,0) not


def test_in_walk_ltos_looks_back_one_node_when_two_is_no_shortcut():
    """Depth 2 at D: two back, A, has no move to D; one back, B, has: D re-parents to B and C
    leaves the route. Kills ltos.py line 51 ``range(min(depth, size - 2), 0, -1)`` -> step
    ``-2`` (looks back 2 only)."""
    assert forced_walk("pfaco", ONE_BACK) == [(0, 0), (1, 0), (2, 1)]


def test_post_walk_re_parenting_looks_back_one_node_when_two_is_no_shortcut():
    """``reparent_routes`` on the same route, depth 2, after a failed walk that it leaves
    alone: A, B, D, padded with -1. Kills ltos.py line 88 ``range(min(depth, out - 2), 0,
    -1)`` -> step ``-2``, line 82 ``continue`` -> ``break`` (stops at the failed walk) and
    line 99 ``routes[k, out : sizes[k]] = -1`` -> ``+1`` and -> ``-2`` (the padding)."""
    p = problem_of(OPEN3, ONE_BACK[0], ONE_BACK[-1])
    failed = [node(q, 3) for q in [(0, 0), (1, 0), (1, 1), (0, 1)]]
    routes = np.array([failed, [node(q, 3) for q in ONE_BACK]], dtype=np.int32)
    sizes, success = np.array([4, 4], dtype=np.int32), np.array([False, True])
    reparent_routes(routes, sizes, success, p.neighbors, 2)
    assert routes[0].tolist() == failed and sizes[0] == 4
    assert routes[1].tolist() == [node(q, 3) for q in [(0, 0), (1, 0), (2, 1)]] + [-1]
    assert sizes[1] == 3


def test_ltos_makes_a_new_walk_part_when_its_depth_changes():
    """The walk part is made once per depth: the same object while the depth stays, a new
    one with the new depth when it changes. Kills ltos.py line 151 ``params["depth"] !=
    self.depth`` -> ``==`` (keeps the part of the old depth)."""
    ltos = LTOS()
    part = ltos.acokit_walk_steps(None)
    assert ltos.acokit_walk_steps(None) is part and part.params["depth"] == 2
    ltos.depth = 1
    assert ltos.acokit_walk_steps(None).params["depth"] == 1


def test_ltos_deposit_amount_is_q_over_length_plus_turns_below_one_too():
    """``Q / (L + Turn)`` for every L + Turn, also below 1. Kills ltos.py line 118
    ``np.maximum(..., 1e-12)`` -> ``1.000000000001``."""
    amount = LTOS(Q=2.0).acokit_deposit_amount(None, np.array([0.5, 0.25, 3.0]),
                                                np.array([0, 0, 1]))  # fmt: skip
    assert amount.tolist() == [4.0, 8.0, 0.5]


# A = (0,1) start, B = (1,2), C = (1,1), D = (1,0) a dead end (walls at (0,0) and (2,0): no
# diagonal reaches or leaves it), G = (3,1) the goal; E = (2,1), F = (2,2).
TURN_MAP = "@.@.\n....\n...."


def test_ltos_backing_into_a_re_parented_cell_turns_from_its_new_parents_heading():
    """Greedy ACS steps (q0 = 1, xi = 0) with IHMACO's turn factor (x2 to keep the heading),
    eta = 1/d (beta 3) and LTOS; pheromone on A->B, B->C, C->D (10), C->E (1), C->F
    (2 sqrt 2), E->G and F->G, 0 elsewhere. By hand: A->B (SE), B->C (N); C re-parents to A
    (A->C is the move east) and B leaves the route. At C the weights are D 10, E 1 * 1 * 2
    (east keeps the heading east), F 2 sqrt 2 / 2 sqrt 2 = 1: the ant goes to D, a dead end,
    and backs into C, whose heading is again its move from A, east. E then weighs 2 and F 1:
    E, then G. The route A, C, E, G. Kills ltos.py line 58 ``ctx.slots[k, size - 1] = s`` ->
    ``slots[k, size + 1]`` and -> ``slots[k, size - 2]``: C keeps B's heading (SE) and the
    ant backs into C heading SE, where F weighs 2 and E 1: the route A, C, F, G."""
    p = problem_of(TURN_MAP, (0, 1), (3, 1))
    plugins = ["uniform-init", "edge-heuristic", "pseudo-random-proportional", "ihmaco-turn",
               "ltos", "all-ants", "evaporation"]  # fmt: skip
    colony = Colony.build(p, acokit.resolve_variant(plugins), 1, 1, 0)
    rule = colony.plugins["pseudo-random-proportional"]
    rule.q0, rule.xi = 1.0, 0.0
    colony.initialize()
    colony.tau[...] = 0.0
    forced = {((0, 1), (1, 2)): 1.0, ((1, 2), (1, 1)): 1.0, ((1, 1), (1, 0)): 10.0,
              ((1, 1), (2, 1)): 1.0, ((1, 1), (2, 2)): 2 * math.sqrt(2),
              ((2, 1), (3, 1)): 1.0, ((2, 2), (3, 1)): 1.0}  # fmt: skip
    for (a, b), value in forced.items():
        colony.tau.reshape(-1)[edge(a, b, 4)] = value
    walks = colony.walk()
    assert walks.success[0]
    assert walks.routes[0, : walks.sizes[0]].tolist() == [
        node(q, 4) for q in [(0, 1), (1, 1), (2, 1), (3, 1)]
    ]
    assert walks.steps == 6  # A->B, B->C, C->D, the backtrack, C->E, E->G


# --- mmas.py -------------------------------------------------------------------------------
# Values by hand against ACO_VARIANTS.md 2.4 (MMAS eq. 11, ACOTSP's u_gb schedule, the
# lambda-branching factor, re-initialisation and PTS) on hand-made arrays and fake colonies.


def test_tau_min_of_one_decision_and_of_two_options_per_decision():
    """Eq. 11, tau_min = tau_max (1 - p_dec) / ((avg - 1) p_dec), p_dec = p_best^(1/n).
    n = 1, p_best = 0.25, avg = 5: p_dec = 0.25, 0.75 / (4 * 0.25) = 0.75. n = 2, p_best =
    0.81, avg = 2: p_dec = 0.9, 9 * 0.1 / (1 * 0.9) = 1. Kills mmas.py line 32 ``max(n, 1)``
    -> ``max(n, 2)`` (p_dec = 0.5: 0.25) and line 33 ``avg <= 1.0`` -> ``avg <= 2.0``
    (tau_max, 9)."""
    assert tau_min_of(1.0, 0.25, 1, 5.0) == pytest.approx(0.75, abs=1e-12)
    assert tau_min_of(9.0, 0.81, 2, 2.0) == pytest.approx(1.0, abs=1e-12)


def test_options_along_counts_moves_into_node_0_and_a_one_move_route():
    """A path graph 0 - 1 - 2 (slots: hand-made neighbors). Route 1, 2: at node 1 both moves
    (to 0, off the route, and to 2, later on it) are options: 2. Route 1: no decision, 1.0.
    Kills mmas.py line 48 ``targets >= 0`` -> ``> 0`` and -> ``>= 1`` (the move into node 0
    not counted: 1), line 42 ``route.size < 2`` -> ``<= 2`` and -> ``< 3`` (1.0 for a route of
    two) and line 43 ``return 1.0`` -> ``2.0``."""
    neighbors = np.array([[1, -1], [0, 2], [1, -1]])
    assert options_along(neighbors, np.array([1, 2])) == 2.0
    assert options_along(neighbors, np.array([1])) == 1.0


def test_options_along_does_not_count_a_move_back_into_the_node_itself():
    """Hand-made slots with a self-loop: node 0's moves are to 0 (itself, on the route) and to
    1; node 1's to 0. Route 0, 1: at node 0 only the move to 1 leads off the route so far:
    1 option. Kills mmas.py line 47 ``position[...] > arange`` -> ``>=`` (the node itself
    counted: 2)."""
    neighbors = np.array([[0, 1], [0, -1]])
    assert options_along(neighbors, np.array([0, 1])) == 1.0


def test_branching_factor_by_hand_with_missing_moves_ties_and_symmetric_pheromone():
    """lam = 0.5, per_node = 2. Row 0: moves 1, 5, 3.5 and a missing one (tau 9): cutoff
    1 + 0.5 (5 - 1) = 3, two moves above it (the missing one is not a move). Row 1: all 2,
    not differentiated, left out. Row 2: no moves. Row 3: 0, 4, 2, 1: cutoff 2, one move
    strictly above (2 is not). Mean (2 + 1) / 2 = 1.5, per pair 0.75. Kills mmas.py line 70
    ``lo + lam (hi - lo)`` -> ``lo - lam (...)`` (1.75) and -> ``(hi + lo)`` (0.5), line 71
    ``existing & (tau > cutoff)`` -> ``|`` (2.0) and ``>`` -> ``>=`` (1.0), line 72 ``/
    per_node`` -> ``*`` (3.0), line 67 ``hi > lo`` -> ``>=`` (row 1 counted: 0.5) and line
    66 ``-np.inf`` -> ``+np.inf`` (row 0's maximum inf: 0.25)."""
    tau = np.array([[1.0, 5.0, 3.5, 9.0], [2.0] * 4, [7.0] * 4, [0.0, 4.0, 2.0, 1.0]])
    existing = np.array([[True, True, True, False], [True] * 4, [False] * 4, [True] * 4])
    assert branching_factor(tau, existing, 0.5, per_node=2) == 0.75


class _FakeBounds:
    def __init__(self):
        self.restarts = []


def _deposit_colony(bounds):
    return SimpleNamespace(iteration=0, iteration_best=None, best=None,
                           plugins={} if bounds is None else {"mmas-bounds": bounds})  # fmt: skip


def _solution(length):
    return Solution(np.array([0, 1], dtype=np.int32), float(length), 0)


def test_mmas_ls_schedule_of_u_gb_as_the_run_ages_since_the_last_restart():
    """ACOTSP with local search: u_gb = 25 below 25 iterations since the last restart, 5
    below 75, 3 below 125, 2 below 250, then 1 (ACO_VARIANTS.md 2.4), read off the deposit
    chosen at iteration t + 1 = u_gb (restart-best) and t + 1 = u_gb + 1 (iteration-best).
    Kills mmas.py line 126 (the age: ``iteration + restart``, ``restarts[+1]``,
    ``restarts[-2]``, ``bounds or bounds.restarts``, ``else 1``), line 127 (every limit and
    u + 1, the loop over nothing), line 128 ``since < limit`` -> ``<=`` and line 130
    ``return 1`` -> ``2``."""
    cases = [(0, 25), (24, 25), (25, 5), (74, 5), (75, 3), (124, 3), (125, 2), (249, 2),
             (250, 1), (400, 1)]  # fmt: skip
    for restarts in ([], [3, 50, 100]):
        last = restarts[-1] if restarts else 0
        for since, u in cases:
            dep = MMASDeposit(schedule="ls")
            bounds = _FakeBounds()
            bounds.restarts = list(restarts)
            colony = _deposit_colony(bounds)
            colony.iteration = last + since
            assert dep._ls_u_gb(colony) == u, (restarts, since)
    dep = MMASDeposit(schedule="ls")  # no mmas-bounds: the age is the iteration itself
    colony = _deposit_colony(None)
    colony.iteration = 25
    assert dep._ls_u_gb(colony) == 5


def _run_deposits(dep, bounds, plan, best):
    """Call the deposit selection for each (iteration, iteration-best) of ``plan``, the
    colony's best-so-far ``best``; a restart (appended to ``bounds.restarts``) at iteration
    5. Returns what deposited, per iteration."""
    colony = _deposit_colony(bounds)
    colony.best = best
    out = {}
    for iteration, it_best in plan:
        if bounds is not None and iteration == 5:
            bounds.restarts.append(5)
        colony.iteration, colony.iteration_best = iteration, it_best
        [(chosen, weight)] = dep.acokit_deposit_selection(colony, None)
        assert weight == 1.0
        out[iteration] = chosen
    return out


def test_mmas_deposit_restart_best_forgets_on_restart_and_the_best_so_far_after_50():
    """S (10) at iteration 0, a restart at 5, then S' (12) at 5 and worse ones (14) after.
    u_gb = 1: every iteration the restart-best deposits, S' (the restart forgot S), until
    S' is more than 50 iterations old: at 56 (56 - 5 = 51 > 50) the best so far, S;
    at 55 still S'. u_gb = 2: at 57 (t = 58, even) S', never the best so far (that rule is
    u_gb = 1's). Kills mmas.py line 120 (``u_gb != 1``, ``u_gb == 2``, ``iteration +
    found_at``, ``>= 50``, ``> 51``, ``and`` -> ``or``) and line 111 ``bounds is not None``
    -> ``is None`` (the restart not seen: S stays the restart-best)."""
    s, s2, worse = _solution(10), _solution(12), _solution(14)
    plan = [(0, s)] + [(i, worse) for i in range(1, 5)] + [(5, s2)]
    plan += [(i, worse) for i in range(6, 60)]
    out = _run_deposits(MMASDeposit(u_gb=1), _FakeBounds(), plan, s)
    assert out[4] is s and out[5] is s2 and out[54] is s2 and out[55] is s2
    assert out[56] is s and out[59] is s
    out = _run_deposits(MMASDeposit(u_gb=2), _FakeBounds(), plan, s)
    assert out[56] is worse and out[57] is s2 and out[59] is s2


def test_mmas_initial_tau_min_uses_the_mean_options_of_the_cells_that_have_moves():
    """3x3 map, walls at (0,2) and (2,2), start (0,0), goal (1,2). Moves (strict corners),
    counted by hand: row 0: 3, 5, 3; row 1: 3, 6, 3; (1,2): 1 (north only); walls 0. avg =
    24 / 7 - 1 = 17 / 7 over the 7 cells with moves. L_hat = octile(1, 2) = 1 + sqrt 2, n =
    2: tau_max = Q / (rho L_hat); p_best = 0.25: p_dec = 0.5 and tau_min = tau_max / (avg -
    1) = 0.7 tau_max. Kills mmas.py line 184 ``neighbors >= 0`` -> ``> 0`` and -> ``>= 1``
    (the 3 moves into (0,0) lost: avg 2), line 186 ``options > 0`` -> ``>= 0`` (walls
    counted: 15 / 9), -> ``> 1`` ((1,2) left out: 17 / 6), ``- 1.0`` -> ``- 2.0`` and ``+
    1.0``."""
    p = problem_of("...\n...\n@.@", (0, 0), (1, 2))
    assert sorted((p.neighbors >= 0).sum(axis=1).tolist()) == [0, 0, 1, 3, 3, 3, 3, 5, 6]
    bounds = MMASBounds(Q=2.0, rho=0.2, p_best=0.25)
    bounds.acokit_initialize(SimpleNamespace(problem=p))
    assert bounds.tau_max == pytest.approx(2.0 / (0.2 * (1 + math.sqrt(2))), abs=1e-12)
    assert bounds.tau_min == pytest.approx(0.7 * bounds.tau_max, abs=1e-12)


def test_mmas_initial_tau_min_on_a_map_without_moves_is_tau_max():
    """One cell, start = goal: no moves, one option per decision (avg 1): tau_min = tau_max
    whatever p_best. Kills mmas.py line 186 ``else 1.0`` -> ``else 2.0`` (with p_best 0.9 and
    n = 1: tau_max 0.1 / 0.9)."""
    p = problem_of(".", (0, 0), (0, 0))
    bounds = MMASBounds(p_best=0.9)
    bounds.acokit_initialize(SimpleNamespace(problem=p))
    assert bounds.tau_min == bounds.tau_max


def _bounds_colony(neighbors, kind="grid"):
    neighbors = np.asarray(neighbors)
    return SimpleNamespace(problem=SimpleNamespace(neighbors=neighbors, kind=kind), iteration=0,
                           best=None, iteration_best=None, tau=np.zeros(neighbors.shape))  # fmt: skip


def _run_bounds(bounds, colony, pattern, iterations, improve_at=(0,), best_length=2.0):
    """``acokit_after_deposit`` for iterations 0..iterations-1, the pheromone set to
    ``pattern(tau_max, tau_min)`` before each (the deposits of a converged colony); the
    iteration-best improves only at the iterations of ``improve_at`` and right after each
    restart (a fresh restart-best). Returns the restarts and the pheromone after each."""
    best = _solution(best_length)
    colony.best, after = best, {}
    for i in range(iterations):
        colony.iteration = i
        restarted = bounds.restarts and bounds.restarts[-1] == i - 1
        colony.iteration_best = best if (i in improve_at or restarted) else _solution(99)
        colony.tau[...] = pattern(bounds.tau_max, bounds.tau_min) if i else 0.0
        bounds.acokit_after_deposit(colony, None)
        after[i] = colony.tau.copy()
    return bounds.restarts, after


# Nodes 0-3; node 1's and node 2's moves into node 0 carry tau_min, their other move tau_max.
A_NEIGHBORS = [[1, 2, -1], [0, 2, -1], [0, 3, -1], [2, -1, -1]]


def a_pattern(hi, lo):
    return np.array([[hi, lo, 0.0], [lo, hi, 0.0], [lo, hi, 0.0], [hi, 0.0, 0.0]])


def test_mmas_restarts_every_check_after_more_than_stagnation_iterations_without_improving():
    """check_every 4, stagnation 7, a converged colony (branching factor 1 < 1.5): checks at
    iterations 3, 7, 11, ... (t = i + 1 a multiple of 4); the restart-best improved at 0, so
    the first check with i - 0 > 7 is 11 (7 - 0 = 7 is not more than 7). The restart
    forgets the restart-best; it is found again at 12: next restart at 23 (19 - 12 = 7 is
    not). Reinit sets every move to tau_max, the moves into node 0 too. Q 1, rho 0.5, L 2:
    tau_max 1, tau_min 0.1 (ratio). Kills mmas.py line 221 (``iteration - 1``, ``+ 2``,
    ``or`` -> ``and``), line 223 (``iteration + improved_at``, ``<=`` -> ``<``), line 224
    ``return False`` -> ``True``, line 215 ``iteration_best is not None`` -> ``is None`` (never
    improves: 11, 19), line 231 ``neighbors >= 0`` -> ``> 0`` and ``>= 1`` (moves into node
    0 stay at tau_min) and line 232 ``== "reinit"`` -> ``!=`` (smoothing instead)."""
    bounds = MMASBounds(Q=1.0, rho=0.5, tau_min_ratio=0.1, check_every=4, stagnation=7,
                        branching_limit=1.5)  # fmt: skip
    colony = _bounds_colony(A_NEIGHBORS)
    restarts, after = _run_bounds(bounds, colony, a_pattern, 25)
    assert (bounds.tau_max, bounds.tau_min) == (1.0, pytest.approx(0.1, abs=1e-15))
    assert restarts == [11, 23]
    existing = np.asarray(A_NEIGHBORS) >= 0
    assert (after[11][existing] == 1.0).all() and (after[23][existing] == 1.0).all()


# Node 0: moves to 1, 2, 3 with tau_max, tau_min, tau_min (one dominant move); node 1: to
# 0 and 3 dominant, to 2 not (two): a branching factor of (1 + 2) / 2 = 1.5.
B_NEIGHBORS = [[1, 2, 3], [0, 2, 3], [-1, -1, -1], [-1, -1, -1]]


def b_pattern(hi, lo):
    return np.array([[hi, lo, lo], [hi, lo, hi], [0.0] * 3, [0.0] * 3])


def test_mmas_does_not_restart_a_grid_colony_whose_branching_factor_is_the_limit():
    """Branching factor 1.5 (by hand, per node on a grid), limit 1.5: not below it, no
    restart in 6 iterations with every check due. Kills mmas.py line 227 ``<`` -> ``<=``,
    line 225 ``neighbors >= 0`` -> ``> 0`` and ``>= 1`` (node 1's move into node 0 not a
    move: factor 1), line 226 ``kind == "tsp"`` -> ``!=`` and ``else 1`` -> ``else 2``
    (0.75 on a grid)."""
    bounds = MMASBounds(Q=1.0, rho=0.5, tau_min_ratio=0.1, check_every=1, stagnation=0,
                        branching_limit=1.5)  # fmt: skip
    restarts, _ = _run_bounds(bounds, _bounds_colony(B_NEIGHBORS), b_pattern, 6)
    assert restarts == []
    # the same colony just below: it restarts at the first due check (1 - 0 > 0)
    bounds = MMASBounds(Q=1.0, rho=0.5, tau_min_ratio=0.1, check_every=1, stagnation=0,
                        branching_limit=1.5000001)  # fmt: skip
    restarts, _ = _run_bounds(bounds, _bounds_colony(B_NEIGHBORS), b_pattern, 2)
    assert restarts == [1]


def test_mmas_counts_a_tsp_colony_s_branching_factor_per_pair_of_edges():
    """A TSP row with three of four moves at tau_max: 3 dominant moves, over 2 (symmetric
    pheromone) 1.5, not below the limit 1.2: no restart. Kills mmas.py line 226 ``2 if`` ->
    ``3 if`` (1.0: a restart)."""
    bounds = MMASBounds(Q=1.0, rho=0.5, tau_min_ratio=0.1, check_every=1, stagnation=0,
                        branching_limit=1.2)  # fmt: skip
    colony = _bounds_colony([[1, 2, 3, 4]] + [[-1] * 4] * 4, kind="tsp")

    def pattern(hi, lo):
        tau = np.zeros((5, 4))
        tau[0] = [hi, hi, hi, lo]
        return tau

    restarts, _ = _run_bounds(bounds, colony, pattern, 4)
    assert restarts == []


def test_mmas_smoothing_moves_every_trail_half_way_to_tau_max_of_a_short_best():
    """restart "smooth", delta 0.5, a best of length 0.5 (Q 1, rho 0.5: tau_max = 1 / 0.25 =
    4, tau_min 0.4 by the ratio 0.1). The check at iteration 1 (1 - 0 > 0, converged)
    smooths: tau_min moves to 0.4 + 0.5 (4 - 0.4) = 2.2, tau_max stays 4. Kills mmas.py
    line 235 ``tau_max - tau`` -> ``+`` (2.4) and ``delta * (...)`` -> ``/`` (0.539) and line
    202 ``max(length, 1e-12)`` -> ``max(length, 1.000000000001)`` (tau_max 2)."""
    bounds = MMASBounds(Q=1.0, rho=0.5, tau_min_ratio=0.1, check_every=1, stagnation=0,
                        branching_limit=1.5, restart="smooth", delta=0.5)  # fmt: skip
    colony = _bounds_colony(A_NEIGHBORS)
    restarts, after = _run_bounds(bounds, colony, a_pattern, 2, best_length=0.5)
    assert restarts == [1]
    assert bounds.tau_max == 4.0
    assert after[1][np.asarray(A_NEIGHBORS) >= 0].tolist() == pytest.approx(
        a_pattern(4.0, 2.2)[np.asarray(A_NEIGHBORS) >= 0].tolist(), abs=1e-12
    )


# --- estimates.py --------------------------------------------------------------------------
# L_hat, the length estimate the initial pheromone and MMAS's first tau_max scale by (ACOTSP's
# L_nn; on a grid the octile distance start -> goal, ACO_VARIANTS.md 2.1 and 5).


def test_grid_length_estimate_is_the_octile_distance_from_a_start_off_the_origin():
    """Start (4, 1), goal (1, 3) on an open 5x4 map: dx = -3, dy = 2, so L_hat = 3 + 2 (sqrt 2
    - 1) = 1 + 2 sqrt 2 over max(3, 2) = 3 moves. Kills estimates.py lines 32-33 ``goal -
    start`` -> ``goal + start`` (dx 5, dy 4) and ``start_xy[0]`` -> ``start_xy[1]`` (dx 0)."""
    p = problem_of("\n".join(["....."] * 4), (4, 1), (1, 3))
    length, moves = length_estimate(p)
    assert length == pytest.approx(1 + 2 * math.sqrt(2), rel=1e-15) and moves == 3


def test_length_estimate_of_a_start_on_its_goal_is_one_move_of_length_one():
    """One cell, start == goal: the octile distance is 0 and there are no costs at all, so
    L_hat is the floor 1 and the move count its floor 1 (a positive estimate to divide by).
    Kills estimates.py line 38 ``initial=1.0`` -> ``2.0`` and line 39 ``max(int(moves), 1)``
    -> ``2``."""
    assert length_estimate(problem_of(".", (0, 0), (0, 0))) == (1.0, 1)


def test_length_estimate_is_at_least_the_shortest_positive_move():
    """A problem of its own whose estimate is (0, 0) (coincident cities) and whose moves cost
    0, 0.25 and inf: L_hat is raised to the shortest positive finite move, 0.25, and the move
    count to 1. Kills estimates.py line 37 ``isfinite & (costs > 0)`` -> ``|`` and ``>= 0``
    (the zero cost: L_hat 0) and ``> 1`` (no cost left: the floor 1)."""
    problem = SimpleNamespace(length_estimate=lambda: (0.0, 0),
                              costs=np.array([[0.0, 0.25, np.inf]]))  # fmt: skip
    assert length_estimate(problem) == (0.25, 1)


def test_nearest_neighbour_walk_by_hand():
    """Four nodes on a line at 0, 10, 1, 3 (nodes 0, 1, 2, 3), each with the other three as
    candidates, cost = distance. From node 0: the nearest unvisited is 2 (1), then 3 (2; node
    0 at 1 is visited), then 1 (7): length 10 over all 4 nodes, (10, 4). Kills estimates.py
    line 48 ``shape[0]`` -> ``shape[1]``, line 50 (start node 1, total 1, count 2), line 51
    ``visited[0] = True`` -> ``False`` and -> ``visited[1]``, line 53 ``&`` -> ``|`` and
    ``np.maximum(..., 0)`` -> ``1`` (the move 2 -> 0 open while node 1 is not visited), line
    54 ``not`` dropped, line 59 ``visited[node] = True`` -> ``False``, line 60 ``count += 2``
    and line 61 ``total * n / count`` -> ``/ n`` and -> ``* count``."""
    x = np.array([0.0, 10.0, 1.0, 3.0])
    neighbors = np.array([[j for j in range(4) if j != i] for i in range(4)])
    costs = np.abs(x[neighbors] - x[:, None])
    assert greedy_walk_length(neighbors, costs) == (10.0, 4)


@pytest.mark.timeout(10)
def test_nearest_neighbour_walk_that_gets_stuck_is_scaled_to_every_node():
    """Node 0 <-> 1 (cost 2), node 2 unreachable: the walk 0, 1 stops after 2 of 3 nodes and
    its length 2 is scaled by 3 / 2: (3, 3). Kills estimates.py line 55 ``break`` ->
    ``continue`` (the stuck walk never ends)."""
    neighbors = np.array([[1, -1], [0, -1], [-1, -1]])
    costs = np.array([[2.0, np.inf], [2.0, np.inf], [np.inf, np.inf]])
    assert greedy_walk_length(neighbors, costs) == (3.0, 3)


# --- heuristics.py -------------------------------------------------------------------------


def test_edge_heuristic_is_zero_where_one_over_the_cost_is_not_a_number():
    """eta = 1 / d (PFACO eq. 4) for the costs 2, 0.5 and 4; a missing move (cost inf) and a
    move of cost 0 (two coincident cities: 1/0 = inf) get 0. Kills heuristics.py line 23
    ``np.where(np.isfinite(eta), eta, 0.0)`` -> ``..., 1.0)`` (1 for the zero-cost move)."""
    costs = np.array([[2.0, 0.0, np.inf], [0.5, 4.0, np.inf]])
    eta = EdgeHeuristic().acokit_heuristic(SimpleNamespace(problem=SimpleNamespace(costs=costs)))
    assert eta.tolist() == [[0.5, 0.0, 0.0], [2.0, 0.25, 0.0]]


def test_goal_heuristic_by_hand_on_a_row_of_three_with_the_goal_at_its_end():
    """Cells x = 0, 1, 2 in a row, goal x = 2: eta = 1 / Euc(j, T) (ACO_VARIANTS.md 1.4),
    100 for a move into T: 0 -> 1: 1; 1 -> 2 (the goal): 100; 1 -> 0: 1/2; 2 -> 1: 1; every
    missing slot 0. Kills heuristics.py line 48 ``np.where(p.neighbors >= 0, eta, 0.0)`` ->
    ``> 0`` and -> ``>= 1`` (the move into node 0 zeroed) and -> ``..., 1.0)`` (missing
    moves 1)."""
    p = problem_of("...", (0, 0), (2, 0))
    expected = np.zeros((3, 8))
    east, west = DIRS.index((1, 0)), DIRS.index((-1, 0))
    expected[0, east], expected[1, east], expected[1, west], expected[2, west] = 1, 100, 0.5, 1
    eta = GoalHeuristic().acokit_heuristic(SimpleNamespace(problem=p))
    assert eta.tolist() == expected.tolist()


def test_goal_heuristic_on_a_one_cell_map_is_zero():
    """One cell, start == goal: no moves, eta 0 everywhere (and no look-up of a second cell).
    Kills heuristics.py line 45 ``np.where(p.neighbors >= 0, p.neighbors, 0)`` -> ``..., 1)``
    (missing moves then look up node 1, which a one-cell map lacks)."""
    p = problem_of(".", (0, 0), (0, 0))
    eta = GoalHeuristic().acokit_heuristic(SimpleNamespace(problem=p))
    assert eta.shape == (1, 8) and not eta.any()


# --- scale.py ------------------------------------------------------------------------------


def test_progress_heuristic_on_a_one_cell_map_is_zero():
    """One cell, start == goal: no moves, eta 0 everywhere (and no look-up of a second cell).
    Kills scale.py line 193 ``np.where(legal, p.neighbors, 0)`` -> ``..., 1)`` (missing moves
    then look up node 1, which a one-cell map lacks)."""
    p = problem_of(".", (0, 0), (0, 0))
    eta = ProgressHeuristic().acokit_heuristic(SimpleNamespace(problem=p))
    assert eta.shape == (1, 8) and not eta.any()


def test_shortcut_pulls_a_successful_route_after_a_failed_one():
    """Open 3x3 map: walk 0 failed (left as it is), walk 1 went (0,0) -> (2,0) -> (2,2) round
    two sides: pulled straight along the diagonal, (0,0), (1,1), (2,2); walk 2, three cells
    (0,0), (1,0), (1,1): pulled to the one diagonal move. Kills scale.py line 94 ``continue``
    -> ``break`` (the routes after a failed walk left unpulled), line 97 ``n < 3`` -> ``<=``
    (a three-cell route never pulled) and line 60 ``moves >> slot`` -> ``<<`` (every line
    but an eastward one blocked)."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    detour = [node(q, 3) for q in [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)]]
    corner = [node(q, 3) for q in [(0, 0), (1, 0), (1, 1)]] + [-1, -1]
    routes = np.array([[0, 1, -1, -1, -1], detour, corner], dtype=np.int32)
    sizes, success = np.array([2, 5, 3], dtype=np.int32), np.array([False, True, True])
    shortcut_routes(routes, sizes, success, p.moves, 3, 8, 3, SLOT_OF, 1)
    assert sizes.tolist() == [2, 3, 2]
    assert routes.tolist() == [[0, 1, -1, -1, -1], [0, 4, 8, -1, -1], [0, 4, -1, -1, -1]]


def _clear(free, a, b) -> bool:
    """Independent line of sight: the cells ``(x0 + floor((2 t dx + n) / 2n), ...)``, t = 0..n,
    each step a legal move (in the grid, onto a free cell, diagonals with both side cells free:
    the strict corner rule)."""
    (x0, y0), (dx, dy) = a, (b[0] - a[0], b[1] - a[1])
    n = max(abs(dx), abs(dy))
    cells = [a] + [
        (x0 + (2 * t * dx + n) // (2 * n), y0 + (2 * t * dy + n) // (2 * n))
        for t in range(1, n + 1)
    ]  # Python's // on integers is the exact floor
    h, w = len(free), len(free[0])
    for (px, py), (qx, qy) in itertools.pairwise(cells):
        if not (0 <= qx < w and 0 <= qy < h and free[qy][qx]):
            return False
        if px != qx and py != qy and not (free[py][qx] and free[qy][px]):
            return False
    return True


def _pulled(free, route, window, patience, passes):
    """Independent string pulling, as `shortcut_routes` documents it: from cell i the farthest
    clear j <= i + window (giving up after ``patience`` blocked candidates in a row) replaces
    i..j by the line's cells, a cell already on the output cuts the loop back to it; passes
    repeat while a pass leaves fewer cells."""
    for _ in range(passes):
        if len(route) < 3:
            break
        out, i, n = [route[0]], 0, len(route)
        while i < n - 1:
            best, misses = i + 1, 0
            for j in range(i + 2, min(n - 1, i + window) + 1):
                if _clear(free, route[i], route[j]):
                    best, misses = j, 0
                else:
                    misses += 1
                    if misses >= patience:
                        break
            (x0, y0), (x1, y1) = route[i], route[best]
            m = max(abs(x1 - x0), abs(y1 - y0))
            for t in range(1, m + 1):
                v = (
                    x0 + (2 * t * (x1 - x0) + m) // (2 * m),
                    y0 + (2 * t * (y1 - y0) + m) // (2 * m),
                )
                if v in out:
                    del out[out.index(v) + 1 :]
                else:
                    out.append(v)
            i = best
        shorter, route = len(out) < n, out
        if not shorter:
            break
    return route


def _random_walk(free, rng, steps):
    """A self-avoiding walk of legal moves (strict corners) from a random free cell."""
    h, w = len(free), len(free[0])
    cells = [(x, y) for y in range(h) for x in range(w) if free[y][x]]
    walk = [cells[rng.integers(len(cells))]]
    for _ in range(steps):
        (x, y) = walk[-1]
        nexts = [(x + dx, y + dy) for dx, dy in DIRS if (x + dx, y + dy) not in walk
                 and _clear(free, (x, y), (x + dx, y + dy))]  # fmt: skip
        if not nexts:
            break
        walk.append(nexts[rng.integers(len(nexts))])
    return walk


def _random_maps(seed, count):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        h, w = rng.integers(4, 10, size=2)
        free = (rng.random((h, w)) > rng.uniform(0.1, 0.4)).tolist()
        if sum(map(sum, free)) >= 2:
            yield rng, free


def test_line_of_sight_is_the_octile_line_on_random_maps():
    """`_line_is_clear` against `_clear` on every pair of free cells of 150 random maps.
    Kills scale.py line 38 (``_carry``: ``r + two_n`` -> ``r - two_n``, a line whose minor
    axis runs backwards drifts off after its first wrap)."""
    checked = 0
    for _, free in _random_maps(1, 150):
        h, w = len(free), len(free[0])
        p = GridProblem(Grid(np.array(free)), (0, 0), (0, 0)) if free[0][0] else None
        if p is None:
            continue
        cells = [(x, y) for y in range(h) for x in range(w) if free[y][x]]
        for a in cells:
            for b in cells:
                got = _line_is_clear(node(a, w), node(b, w), w, p.moves, SLOT_OF)
                assert got == _clear(free, a, b), (free, a, b)
                checked += 1
    assert checked > 10_000


@pytest.mark.parametrize("window, patience, passes", [(3, 1, 1), (4, 2, 3), (6, 1, 3), (8, 3, 2)])
def test_shortcut_is_the_documented_string_pulling_on_random_walks(window, patience, passes):
    """`shortcut_routes` against `_pulled` on random self-avoiding walks over random maps
    (several walks per call, some failed: left as they are). Kills scale.py line 112
    (``best = i - 1``), 113 (``misses = 1``), 114 (``i + 3`` and ``i - 2``), 120 (``misses >
    patience``), 121 (``break`` -> ``continue``), 109 (``where[src[0]] = 1``), 129 (``1 <= p``)
    and 97 (``or not _pull`` -> ``or _pull``)."""
    for rng, free in _random_maps(window * 10 + patience, 60):
        w = len(free[0])
        walks = [_random_walk(free, rng, int(rng.integers(2, 30))) for _ in range(4)]
        failed = rng.random(4) < 0.25
        routes = np.full((4, max(map(len, walks))), -1, dtype=np.int32)
        for k, walk in enumerate(walks):
            routes[k, : len(walk)] = [node(q, w) for q in walk]
        sizes = np.array([len(wk) for wk in walks], dtype=np.int32)
        p = GridProblem(Grid(np.array(free)), walks[0][0], walks[0][0])
        shortcut_routes(routes, sizes, ~failed, p.moves, w, window, patience, SLOT_OF, passes)
        for k, walk in enumerate(walks):
            want = walk if failed[k] else _pulled(free, walk, window, patience, passes)
            got = [(int(v) % w, int(v) // w) for v in routes[k, : sizes[k]]]
            assert got == want, (free, walk, window, patience, passes)
            assert (routes[k, sizes[k] :] == -1).all()


# --- pseudo_random.py ----------------------------------------------------------------------


def test_acs_local_tau0_is_the_mean_over_every_existing_move_including_those_into_node_0():
    """A two-cell map: the moves 0 -> 1 (pheromone 1) and 1 -> 0 (pheromone 3), every other
    slot missing (pheromone 7, never read): tau0_local = (1 + 3) / 2 = 2. Kills
    pseudo_random.py line 21 ``neighbors >= 0`` -> ``> 0`` (the move into node 0 left out: 1)."""
    p = problem_of("..", (0, 0), (1, 0))
    tau = np.full((2, 8), 7.0)
    tau[0, DIRS.index((1, 0))], tau[1, DIRS.index((-1, 0))] = 1.0, 3.0
    assert mean_initial_pheromone(SimpleNamespace(problem=p, tau=tau)) == 2.0


def test_acs_local_tau0_on_a_map_without_moves_is_zero():
    """One cell, no move at all: no pheromone to average, tau0_local = 0. Kills
    pseudo_random.py line 22 ``else 0.0`` -> ``else 1.0``."""
    p = problem_of(".", (0, 0), (0, 0))
    assert mean_initial_pheromone(SimpleNamespace(problem=p, tau=np.zeros((1, 8)))) == 0.0


def test_adaptive_q0_over_two_iterations_is_start_then_end():
    """A two-iteration run: q0_start at iteration 0, q0_end at iteration 1 (linear between the
    first and the last iteration). Kills pseudo_random.py line 63 ``n_iterations <= 1`` ->
    ``<= 2`` (q0_start both times)."""
    assert linear_q0(0.25, 0.75, 0, 2) == 0.25
    assert linear_q0(0.25, 0.75, 1, 2) == 0.75


# --- ihmaco.py (code-derived: rps/aco/ihmaco.py, as the module says) -------------------------

_IHMACO_ANT = [("q0", "f8"), ("arrived", "f8"), ("length", "f8"), ("turns", "f8")]
_EndCtx = namedtuple("_EndCtx", "success sizes slots")


def test_ihmaco_shrink_counts_a_walk_that_only_ties_the_iteration_best_as_no_improvement():
    """Ants 0, 1, 2 all arrive with length 5 and 2 turns: ant 0 improves the iteration best,
    ants 1 and 2 only tie it (neither shorter nor, at equal length, fewer turns): 2 ants of
    a colony of 2 did not improve, more than half, so ant 3 starts with q0 x epsilon = 0.1
    (in a colony of 4 the same 2 are half, not more: factor 1). The same when ant 0's length
    is 5 + 4e-10 (equal to 1e-9, as lengths are compared), and when ant 1 failed after a
    shorter partial walk (length 1: a failed ant improves nothing). Kills ihmaco.py line 55
    ``length < best_length`` -> ``<=`` and ``turns < best_turns`` -> ``<=`` (a tie counted
    as an improvement: factor 1), line 53 ``round(length, 9)`` -> ``round(length, 10)`` and
    line 54 ``arrived > 0.0`` -> ``>= 0.0``."""
    ants = np.zeros(4, dtype=_IHMACO_ANT)
    ants["arrived"], ants["length"], ants["turns"] = 1.0, 5.0, 2.0
    assert _shrink_before(ants, 3, 2, 0.1) == pytest.approx(0.1, rel=1e-15)
    assert _shrink_before(ants, 3, 4, 0.1) == 1.0
    noisy = ants.copy()
    noisy[0]["length"] = 5.0 + 4e-10
    assert _shrink_before(noisy, 3, 2, 0.1) == pytest.approx(0.1, rel=1e-15)
    failed = ants.copy()
    failed[1]["arrived"], failed[1]["length"] = 0.0, 1.0
    assert _shrink_before(failed, 3, 2, 0.1) == pytest.approx(0.1, rel=1e-15)


def test_ihmaco_records_each_ants_length_turns_and_arrival_by_hand():
    """Ant 0 reached the goal by the slots 0, 0, 2 (east, east, south: length 3, one turn, at
    the third move); ant 1 failed after one diagonal move (slot 1: sqrt 2, no turn); ant 2
    arrived by 0, 2 (a turn at its second move). Kills ihmaco.py line 76 ``else 0.0`` ->
    ``else 1.0`` (a failed ant recorded as arrived), line 77 ``length = 0.0`` -> ``1.0`` and
    ``turns = 0.0`` -> ``1.0``, line 78 ``range(1, ...)`` -> ``range(2, ...)`` (the first move
    left out), line 81 ``slots[k, i - 1]`` -> ``slots[k, i + 1]`` and -> ``i - 2`` (two
    turns), ``i > 1`` -> ``>=`` (the first move a turn) and -> ``i > 2`` (ant 2's turn
    missed), and line 82 ``turns += 1.0`` -> ``2.0``."""
    slots = np.array([[-1, 0, 0, 2, -1, -1], [-1, 1, -1, -1, -1, -1], [-1, 0, 2, -1, -1, -1]],
                     dtype=np.int32)  # fmt: skip
    ctx = _EndCtx(np.array([True, False, True]), np.array([4, 2, 3]), slots)
    ants = np.zeros(3, dtype=_IHMACO_ANT)
    for k in range(3):
        _ihmaco_end(ctx, None, ants, k)
    assert ants[["arrived", "length", "turns"]].tolist() == [
        (1.0, 3.0, 1.0), (0.0, math.sqrt(2), 0.0), (1.0, 2.0, 1.0)]  # fmt: skip


def test_ihmaco_heading_straight_east_is_the_east_slot():
    """Goal due east of the start (dy = 0): the heading is slot 0 (east), not "no heading";
    from (0, 2) to (2, 0): dx = +1, dy = -1 (y grows down), the north-east slot; from (2, 0)
    to (0, 2) the south-west one. Kills ihmaco.py line 137 ``dx == dy == 0`` -> ``dx != dy ==
    0``, lines 135-136 ``goal - start`` -> ``goal + start`` (dx +1, dy +1) and line 135
    ``goal_xy[0]`` -> ``[1]`` and ``start_xy[0]`` -> ``[1]`` (dx 0)."""
    assert start_goal_heading(problem_of("...", (0, 0), (2, 0))) == DIRS.index((1, 0))
    assert start_goal_heading(problem_of(OPEN3, (0, 2), (2, 0))) == DIRS.index((1, -1))
    assert start_goal_heading(problem_of(OPEN3, (2, 0), (0, 2))) == DIRS.index((-1, 1))
    assert start_goal_heading(problem_of("...", (1, 0), (1, 0))) is None


def test_ihmaco_turn_factor_is_twice_t0_to_keep_the_heading():
    """T0 = 0.5: keeping the heading (and the first move, the last row) 2 T0 = 1, any turn
    T0 = 0.5. Kills ihmaco.py line 192 ``2.0 * self.T0`` -> ``2.0 / self.T0`` (4 here; the
    same at the default T0 = 1)."""
    turn = (
        IhmacoTurn(T0=0.5)
        .acokit_transition_factors(SimpleNamespace(problem=SimpleNamespace(n_slots=8)))
        .turn
    )
    expected = np.full((9, 8), 0.5)
    expected[np.arange(8), np.arange(8)] = 1.0
    expected[8] = 1.0
    assert turn.tolist() == expected.tolist()


def test_ihmaco_fitness_deposit_is_q_over_w1_l_plus_w2_turns_below_one_too():
    """Q / (w1 L + w2 Turns) with Q = 2, w1 = 0.5, w2 = 1: L = 1, no turn: 2 / 0.5 = 4;
    L = 2, 1 turn: 2 / 2 = 1. Kills ihmaco.py line 215 ``np.maximum(..., 1e-12)`` ->
    ``1.000000000001`` (a fitness below 1 raised to 1)."""
    amount = IhmacoFitness(Q=2.0, w1=0.5, w2=1.0).acokit_deposit_amount(
        None, np.array([1.0, 2.0]), np.array([0, 1])
    )
    assert amount.tolist() == [4.0, 1.0]


def test_ihmaco_evaporation_rate_is_capped_at_one():
    """rho (1 + growth t / NC) with rho 0.9, growth 1 at the last iteration t = NC = 4 is
    1.8: capped at 1 (all pheromone evaporates, none turns negative); at t = 1: 0.9 x 1.25 =
    1.125, also 1; rho 0.2, growth 0.2, t = 2 of 4: 0.2 x 1.1 = 0.22. Kills ihmaco.py line 235
    ``min(1.0, ...)`` -> ``min(2.0, ...)``."""
    assert (
        IhmacoEvaporation(rho=0.9, growth=1.0).rate(SimpleNamespace(iteration=3, n_iterations=4))
        == 1.0
    )
    assert (
        IhmacoEvaporation(rho=0.9, growth=1.0).rate(SimpleNamespace(iteration=0, n_iterations=4))
        == 1.0
    )
    rate = IhmacoEvaporation(rho=0.2, growth=0.2).rate(SimpleNamespace(iteration=1, n_iterations=4))
    assert rate == pytest.approx(0.22, rel=1e-15)


# --- bwas.py -------------------------------------------------------------------------------
# BWAS (ACO_VARIANTS.md 2.6): the worst walk's edges off the best path evaporate once more; a
# restart when few are off it; else the mutation: round(rate n / 2) random moves get
# +-4 mean(tau on the best path) (t - t_restart) / (K - t_restart), floored at EPSILON = 1e-12.
# The random choices come from a stand-in generator that returns the moves and draws named.


class _ChosenDraws:
    """``colony.rng`` stand-in: ``choice`` returns ``existing[picks]`` (and checks the size
    asked), ``random`` returns ``draws``."""

    def __init__(self, picks, draws):
        self.picks, self.draws = picks, draws

    def choice(self, existing, size):
        assert size == len(self.picks)
        return existing[self.picks]

    def random(self, count):
        assert count == len(self.draws)
        return np.array(self.draws)


def _bwas_colony(best, iteration, n_iterations, rng, text="..."):
    p = problem_of(text, (0, 0), (len(text) - 1, 0))
    tau = np.ones((p.n_nodes, 8))
    tau.reshape(-1)[p.edges_of(np.array(best))] = 2.0  # mean on the best path: 2
    return SimpleNamespace(problem=p, tau=tau, rng=rng, iteration=iteration,
                           n_iterations=n_iterations,
                           best=Solution(np.array(best, dtype=np.int32), 1.0, 0))  # fmt: skip


def test_bwas_mutation_by_hand_after_restarts():
    """Row of three cells (moves 0: 0->1, 8: 1->2, 12: 1->0, 20: 2->1), best path 0, 1, 2.
    Restarts at 1, 2, 3; iteration 7 of 11: elapsed (7 - 3) / (11 - 3) = 0.5, strength
    4 x 2 x 0.5 = 4; rate 8/3: round(8/3 x 3 / 2) = 4 moves, here 12, 12, 0, 20 with draws
    0.25, 0.5, 0.75, 0.125: signs +, -, -, + (a draw of exactly 0.5 is the minus half).
    tau 12: 1 + 4 - 4 = 1; tau 0: 2 - 4, floored at 1e-12; tau 20: 1 + 4 = 5; tau 8 stays 2.
    Kills bwas.py line 16 ``EPSILON = 1e-12`` -> ``1.000000000001``, line 84 ``not`` dropped,
    line 87 ``neighbors >= 0`` -> ``> 0`` and -> ``>= 1``, line 88 ``/ 2`` -> ``/ 3`` and ->
    ``* 2``, line 91 ``restarts[-1]`` -> ``[+1]`` and -> ``[-2]``, line 92 ``iteration -
    since`` -> ``+``, ``n_iterations - since`` -> ``+`` and ``/ max(...)`` -> ``*``, line 94
    ``4.0 *`` -> ``4.0 /`` and -> ``5.0``, and line 96 ``< 0.5`` -> ``<= 0.5`` and -> ``<
    1.5``, ``1.0`` -> ``2.0``, ``-1.0`` -> ``+1.0`` and -> ``-2.0``."""
    draws = _ChosenDraws([2, 2, 0, 3], [0.25, 0.5, 0.75, 0.125])
    colony = _bwas_colony([0, 1, 2], 7, 11, draws)
    plugin = BestWorst(mutation_rate=8 / 3)
    plugin.restarts = [1, 2, 3]
    expected = colony.tau.reshape(-1).copy()
    expected[[12, 0, 20]] = 1.0, 1e-12, 5.0
    plugin._mutate(colony)
    assert colony.tau.reshape(-1).tolist() == expected.tolist()


def test_bwas_mutation_before_any_restart_counts_from_iteration_0():
    """mutate_before_restart, no restart yet: elapsed = 2 / 4 at iteration 2 of 4; best path
    0, 1 (one move, tau 2): strength 4 x 2 x 0.5 = 4; rate 2/3: round(2/3 x 3 / 2) = 1 move,
    here 8 (1 -> 2), draw 0.25: tau 8 = 1 + 4 = 5. Kills bwas.py line 91 ``else 0`` -> ``else
    1`` (elapsed 1/3), line 84 ``route.size < 2`` -> ``<= 2`` and -> ``< 3`` (a one-move best
    path never mutates) and line 89 ``count == 0`` -> ``== 1``."""
    colony = _bwas_colony([0, 1], 2, 4, _ChosenDraws([1], [0.25]))
    BestWorst(mutation_rate=2 / 3, mutate_before_restart=True)._mutate(colony)
    expected = np.ones(3 * 8)
    expected[0], expected[8] = 2.0, 5.0
    assert colony.tau.reshape(-1).tolist() == expected.tolist()


def test_bwas_mutation_of_a_problem_with_a_single_move():
    """A hand-made problem of two nodes and one move (0 -> 1, tau 2): rate 1, one move
    mutated, strength 4 x 2 x 1/2 at iteration 1 of 2: tau 2 + 4 = 6. Kills bwas.py line 89
    ``existing.size == 0`` -> ``== 1``."""
    problem = SimpleNamespace(neighbors=np.array([[1, -1], [-1, -1]]), n_nodes=2,
                              edges_of=lambda route: np.array([0]))  # fmt: skip
    colony = SimpleNamespace(problem=problem, tau=np.array([[2.0, 1.0], [1.0, 1.0]]),
                             rng=_ChosenDraws([0], [0.25]), iteration=1, n_iterations=2,
                             best=Solution(np.array([0, 1], dtype=np.int32), 1.0, 0))  # fmt: skip
    BestWorst(mutation_rate=1.0, mutate_before_restart=True)._mutate(colony)
    assert colony.tau.tolist() == [[6.0, 1.0], [1.0, 1.0]]


def test_bwas_mutation_of_a_problem_without_moves_does_nothing():
    """No move exists (a hand-made problem): nothing to mutate, nothing drawn, whatever the
    rate. Kills bwas.py line 89 ``count == 0 or existing.size == 0`` -> ``and`` (a choice
    among no moves: numpy's ValueError)."""
    problem = SimpleNamespace(neighbors=np.full((2, 2), -1), n_nodes=2,
                              edges_of=lambda route: np.array([0]))  # fmt: skip
    colony = SimpleNamespace(problem=problem, tau=np.ones((2, 2)), iteration=1, n_iterations=2,
                             rng=np.random.default_rng(0),
                             best=Solution(np.array([0, 1], dtype=np.int32), 1.0, 0))  # fmt: skip
    BestWorst(mutation_rate=1.0, mutate_before_restart=True)._mutate(colony)
    assert colony.tau.tolist() == [[1.0, 1.0], [1.0, 1.0]]


def _bwas_after_deposit(best, worst, restart_distance, text="..."):
    """One best-worst update (no mutation: no restart yet); returns (restarted, tau)."""
    colony = _bwas_colony(best, 4, 10, None, text)
    plugin = BestWorst(restart_distance=restart_distance, rho=0.5)
    plugin.acokit_initialize(SimpleNamespace(tau=np.full_like(colony.tau, 3.0)))
    walks = SimpleNamespace(ranked=lambda: np.array([0]),
                            solution=lambda k: Solution(np.array(worst, np.int32), 2.0, 0))  # fmt: skip
    plugin.acokit_after_deposit(colony, walks)
    return plugin.restarts == [4], colony.tau.reshape(-1)


def test_bwas_restarts_when_fewer_than_the_distance_of_the_best_paths_edges_differ():
    """Restart when the worst walk's edges off the best path are fewer than restart_distance
    x the best path's edge count (ACOTSP's 5 % of n, per edge of the best path here). Best 0,
    1, 2 (2 edges), worst 0, 1, 0 (1 edge off it): at 0.75, 1 < 1.5: restart (every move back
    to its initial 3); at 0.5, 1 < 1 fails: no restart, the off edge 12 evaporates once more
    (x 0.5). Best 0, 1 (1 edge), worst 1, 2 (edge 8 off it), at 0.75: 1 < 0.75 fails. Kills
    bwas.py line 76 ``route.size - 1`` -> ``- 2`` and ``max(..., 1)`` -> ``2``, and line 77
    ``<`` -> ``<=`` and ``restart_distance * best_edges`` -> ``/``."""
    restarted, tau = _bwas_after_deposit([0, 1, 2], [0, 1, 0], 0.75)
    assert restarted and (tau == 3.0).all()
    restarted, tau = _bwas_after_deposit([0, 1, 2], [0, 1, 0], 0.5)
    assert not restarted and tau[12] == 0.5 and tau[[0, 8]].tolist() == [2.0, 2.0]
    restarted, tau = _bwas_after_deposit([0, 1], [1, 2], 0.75)
    assert not restarted and tau[8] == 0.5 and tau[0] == 2.0


def test_bwas_update_of_an_iteration_without_a_successful_walk_does_nothing():
    """A best so far exists but no walk of this iteration succeeded: no worst walk, nothing
    changes. Kills bwas.py line 71 ``best is None or ranked.size == 0`` -> ``and``."""
    colony = _bwas_colony([0, 1, 2], 4, 10, None)
    before = colony.tau.copy()
    plugin = BestWorst()
    plugin.acokit_initialize(colony)
    plugin.acokit_after_deposit(colony, SimpleNamespace(ranked=lambda: np.array([], np.int64)))
    assert plugin.restarts == [] and (colony.tau == before).all()


# --- dead_end_penalty.py --------------------------------------------------------------------
# dead_end_moves: for a kernel that does not count dead ends itself, the last move of each
# failed walk whose last cell has no move to a cell off its route.


def _failed_walks(*routes, success=False):
    width = max(len(r) for r in routes) + 1
    return SimpleNamespace(success=np.full(len(routes), success),
                           sizes=np.array([len(r) for r in routes]),
                           routes=np.array([list(r) + [-1] * (width - len(r)) for r in routes]))  # fmt: skip


def test_a_failed_walk_of_one_move_into_a_dead_end_reports_that_move():
    """Row ``..@.``, start x = 0: the failed walk 0, 1 ends at cell 1, whose moves lead back
    to cell 0 (on the route) or into the wall: a dead end, reported as the move 0 -> 1 (node 0,
    slot east: edge 0). Kills dead_end_penalty.py line 25 ``sizes >= 2`` -> ``> 2`` and ->
    ``>= 3`` (a walk of one move left out) and line 32 ``routes >= 0`` -> ``> 0`` and ->
    ``>= 1`` (cell 0 not counted as on the route: the move back looks open)."""
    p = problem_of("..@.", (0, 0), (3, 0))
    assert dead_end_moves(p, _failed_walks([0, 1])).tolist() == [DIRS.index((1, 0))]


def test_a_failed_walk_that_can_still_move_into_node_0_is_not_at_a_dead_end():
    """Row ``...@.``, start x = 2: the failed walk 2, 1 (a step limit) ends at cell 1, which
    can still move west into cell 0, off the route: no dead end. Kills dead_end_penalty.py
    line 37 ``targets >= 0`` -> ``> 0`` and -> ``>= 1`` (a move into node 0 taken as closed)."""
    p = problem_of("...@.", (2, 0), (4, 0))
    assert dead_end_moves(p, _failed_walks([2, 1])).tolist() == []


def test_successful_walks_report_no_dead_end():
    """Every walk reached the goal: no move is reported. Kills dead_end_penalty.py line 27
    ``np.empty(0, ...)`` -> ``np.empty(1, ...)`` (one move of whatever the memory held)."""
    p = problem_of("...", (0, 0), (2, 0))
    assert dead_end_moves(p, _failed_walks([0, 1, 2], success=True)).size == 0


# --- rules.py: look-ahead and heterogeneous --------------------------------------------------
# The two weight functions called from Python with hand-made walk contexts (namedtuples of
# the fields they read; ``visited[k, node + pad]`` as in the grid kernel, pad 1).

_LookCtx = namedtuple("_LookCtx", "neighbors goal visited pad table turn")
_OwnCtx = namedtuple("_OwnCtx", "neighbors visited pad tau eta eta_beta turn")
_Depth = namedtuple("_Depth", "depth_weight")


def _look_ahead_ctx():
    """Five nodes, node 4 the goal, three slots each (-1: no move); ``table`` holds each
    move's tau^alpha eta^beta (the 13 on node 0's missing slot must never count). Ant 0 has
    visited nothing, ant 1 the nodes 2 and 3."""
    neighbors = np.array([[1, 3, -1], [0, 2, -1], [1, 3, 4], [0, 2, 4], [2, 3, -1]], np.int32)
    table = np.array([[11, 5, 13], [2, 3, 17], [7, 0.5, 0.25], [19, 0.75, 1.5], [29, 31, 37]],
                     dtype=np.float64)  # fmt: skip
    visited = np.zeros((2, 6), dtype=np.bool_)
    visited[1, [2 + 1, 3 + 1]] = True
    return _LookCtx(neighbors, 4, visited, 1, table, np.ones((3, 3)))


def test_look_ahead_weight_by_hand():
    """w_ij (max_l w_jl)^depth_weight over the moves l from j to unvisited nodes other than i
    (any move from the goal counts). Ant 0: 1 -> 0: from 0 only 0 -> 3 (5; 0 -> 1 goes back,
    the 13 is no move): 2 x 5 = 10, with depth_weight 2: 2 x 25 = 50; 2 -> 3: from 3 the move
    into node 0 (19) beats 3 -> 4 (1.5): 0.5 x 19 = 9.5; node 0's missing slot: 0. Ant 1
    (2 and 3 visited): 1 -> 0 is a pocket (0 -> 3 visited): 0; 2 -> 4, the goal: its move to
    the visited node 3 (31) counts: 0.25 x 31 = 7.75.
    Kills rules.py line 28 ``j < 0`` -> ``<= 0`` and -> ``< 1`` (the move into node 0), line 29
    ``return 0.0`` -> ``1.0``, line 30 ``best = 0.0`` -> ``1.0`` (the pocket), line 33's
    ``t >= 0`` -> ``> 0`` and -> ``>= 1``, each ``and`` -> ``or``, ``or`` -> ``and``, ``not``
    dropped, ``t + pad`` -> ``t - pad`` and ``j == goal`` -> ``!=``, and line 36
    ``best**depth_weight`` -> ``best * depth_weight``."""
    ctx, one, two = _look_ahead_ctx(), _Depth(1.0), _Depth(2.0)
    assert _look_ahead_weight(ctx, one, None, 0, 1, 0, 0) == 10.0
    assert _look_ahead_weight(ctx, two, None, 0, 1, 0, 0) == 50.0
    assert _look_ahead_weight(ctx, one, None, 0, 2, 0, 1) == 9.5
    assert _look_ahead_weight(ctx, one, None, 0, 0, 0, 2) == 0.0
    assert _look_ahead_weight(ctx, one, None, 1, 1, 0, 0) == 0.0
    assert _look_ahead_weight(ctx, one, None, 1, 2, 0, 2) == 7.75


def test_heterogeneous_weight_uses_the_ants_own_exponents_by_hand():
    """A path 0 - 1 - 2. Ant 0 (alpha 2, beta 3) at node 1 moving to node 0: tau 3, eta 0.5,
    edge factors 1.5, turn 2: 3^2 x 0.5^3 x 1.5 x 2 = 3.375. Ant 1 has visited node 2: its
    move 1 -> 2 weighs 0. Kills rules.py line 72 ``t < 0`` -> ``<= 0`` and -> ``< 1`` (the
    move into node 0), ``t + pad`` -> ``t - pad`` and ``or`` -> ``and``, line 77 ``tau **
    alpha`` -> ``tau * alpha`` and ``eta ** beta`` -> ``eta * beta``, and line 78 ``eta_beta *
    turn`` -> ``/``."""
    exponents = np.zeros(2, dtype=[("alpha", "f8"), ("beta", "f8")])
    exponents[0], exponents[1] = (2.0, 3.0), (1.0, 1.0)
    visited = np.zeros((2, 4), dtype=np.bool_)
    visited[1, 2 + 1] = True
    ctx = _OwnCtx(np.array([[1, -1], [0, 2], [1, -1]], np.int32), visited, 1, np.full((3, 2), 3.0),
                  np.full((3, 2), 0.5), np.full((3, 2), 1.5), np.full((2, 2), 2.0))  # fmt: skip
    assert _own_weight(ctx, None, exponents, 0, 1, 0, 0) == 3.375
    assert _own_weight(ctx, None, exponents, 1, 1, 0, 1) == 0.0


def test_heterogeneous_ranges_may_be_one_value_but_not_reversed():
    """alpha_low = alpha_high (every ant the same alpha) is a valid range; alpha_low above
    alpha_high, or beta_low above beta_high, is a one-line ConfigError. Kills rules.py line
    111 ``low > high`` -> ``>=`` and line 110's loop over nothing (no check at all)."""
    assert Heterogeneous(alpha_low=1.0, alpha_high=1.0, beta_low=3.0, beta_high=3.0)
    with pytest.raises(acokit.ConfigError, match="'alpha_low' of plugin 'heterogeneous'"):
        Heterogeneous(alpha_low=2.0, alpha_high=1.0)
    with pytest.raises(acokit.ConfigError, match="'beta_low' of plugin 'heterogeneous'"):
        Heterogeneous(beta_low=5.0, beta_high=4.0)


def test_heterogeneous_rule_leaves_the_heuristic_out_of_the_shared_table():
    """Each ant raises eta to its own beta, so the table the kernel builds must hold the edge
    factors alone: the rule's construction part has beta 0 (ctx.eta_beta = eta^0 x edge).
    Kills rules.py line 124 ``beta=0.0`` -> ``1.0`` (eta counted twice)."""
    p = problem_of("...", (0, 0), (2, 0))
    variant = acokit.catalogue().get_variant("as").with_plugin(("heterogeneous", {}))
    colony = Colony.build(p, variant, 2, 1, 0)
    colony.initialize()
    assert colony.plugins["heterogeneous"].acokit_construction(colony).beta == 0.0


# --- elitist.py ----------------------------------------------------------------------------
# EAS (ACO_VARIANTS.md 2.2): every ant's Q/L plus e Q/L_bs, i.e. every successful walk with
# weight 1 and the best-so-far with weight e (e "elitist ants").


def _eas_selection(e, best):
    colony = SimpleNamespace(best=best, n_ants=3)
    walks = SimpleNamespace(success=np.array([True, False, True]))
    return Elitist(e=e).acokit_deposit_selection(colony, walks)


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_eas_with_one_elitist_ant_or_less_still_deposits_the_best_so_far(e):
    """Walks 0 and 2 succeed; e = 1 (and 0.5): both walks with weight 1, then the best so
    far with weight e. Kills elitist.py line 33 ``self.weight(colony) > 0`` -> ``> 1`` (the
    best so far dropped for e <= 1)."""
    best = Solution(np.array([0, 1], dtype=np.int32), 1.0, 0)
    selection = _eas_selection(e, best)
    assert selection.ants.tolist() == [0, 2] and selection.ant_weights().tolist() == [1.0, 1.0]
    [(solution, weight)] = selection.solutions
    assert solution is best and weight == e


def test_eas_with_no_elitist_ant_is_ant_system():
    """e = 0: the successful walks and nothing else (no best-so-far entry of weight 0).
    Kills elitist.py line 33 ``> 0`` -> ``>= 0``."""
    selection = _eas_selection(0.0, Solution(np.array([0, 1], dtype=np.int32), 1.0, 0))
    assert selection.ants.tolist() == [0, 2] and list(selection.solutions) == []


def test_eas_before_any_success_keeps_no_best_so_far():
    """No best so far yet (e = M = 3 elitist ants, nothing to retrace): only the walks.
    Kills elitist.py line 33 ``colony.best is not None and ...`` -> ``or`` (a (None, 3.0)
    entry, which the deposit cannot lay)."""
    selection = _eas_selection(None, None)
    assert selection.ants.tolist() == [0, 2] and list(selection.solutions) == []


# --- tune/race.py: the racing rule -----------------------------------------------------------


def _steps(values):
    return dict(enumerate(float(v) for v in values))


def test_n_elites_counts_roles_extras_and_ranges():
    """irace's N_min = floor(2 + log2(d)), d the tuned dimensions: 1 role + 1 extra + 1
    range: 3 (floor(3.58)); 4 + 2 + 2 = 8: 5; nothing tuned: 2. Kills race.py line 342
    ``roles + extras`` -> ``roles - extras`` (d = 1: 2) and line 343 ``else 2`` -> ``else 3``."""

    def spec(roles, extras, ranges):
        return SimpleNamespace(space=SimpleNamespace(roles=dict.fromkeys(roles),
                               extras=tuple(extras), ranges=dict.fromkeys(ranges)))  # fmt: skip

    assert n_elites(spec(["r"], ["x"], ["p"])) == 3
    assert n_elites(spec("abcd", "xy", "pq")) == 5
    assert n_elites(spec([], [], [])) == 2


def test_the_racing_rule_tests_two_steps_exactly():
    """Two steps, the trial worse by 1 and 2: one-sided exact Wilcoxon, W+ = 3, the largest
    of the 4 equally likely sign patterns: p = 1/4 < 0.3, pruned. Kills race.py line 149
    ``len(steps) < max(2, n)`` -> ``<=`` and -> ``max(3, n)`` (two steps never tested)."""
    assert wilcoxon_prunes(_steps([2, 3]), _steps([1, 1]), 0.3, 0)
    assert not wilcoxon_prunes(_steps([2]), _steps([1]), 0.99, 0)  # one step: never


def test_the_racing_rule_keeps_a_trial_with_a_failure_or_an_equal_mean():
    """A failed run (inf) among the steps: never pruned on it. Means equal (3, 3, 3, 1 against
    2, 2, 2, 4: both 2.5) though three of four steps are worse: kept racing ('no worse').
    Kills race.py line 153 ``return False`` -> ``True`` and line 154 ``>=`` -> ``>`` (the
    approximate p = 0.35 of W+ = 6 of 10, tied ranks, would prune at 0.99)."""
    assert not wilcoxon_prunes(_steps([math.inf, 5, 5]), _steps([1, 1, 1]), 0.99, 0)
    assert not wilcoxon_prunes(_steps([3, 3, 3, 1]), _steps([2, 2, 2, 4]), 0.99, 0)


def test_the_racing_rule_uses_the_exact_test_only_for_distinct_nonzero_differences():
    """Differences 1..5 (distinct, nonzero, 5 of them): exact p = 1/32 = 0.03125 (only the
    all-positive pattern reaches W+ = 15), not pruned at 0.025; the normal approximation
    would give 0.0216 and prune. At a threshold of exactly 1/32 not pruned (p < threshold).
    Differences 0..5 (a zero): the approximation, 0.0180 (scipy), pruned at 0.025; the exact
    test would give 1/32. Kills race.py line 156 ``== len(d)`` -> ``!=``, ``d != 0`` -> ``d ==
    0`` and -> ``d != 1`` (1..5 contains a 1), ``and`` -> ``or`` (0..5: exact) and line 159
    ``p < p_threshold`` -> ``<=``."""
    theirs = _steps([10] * 6)
    assert not wilcoxon_prunes(_steps([11, 12, 13, 14, 15]), theirs, 0.025, 0)
    assert not wilcoxon_prunes(_steps([11, 12, 13, 14, 15]), theirs, 1 / 32, 0)
    assert wilcoxon_prunes(_steps([10, 11, 12, 13, 14, 15]), theirs, 0.025, 0)


@pytest.mark.parametrize(("n", "exact"), [(50, True), (51, False)])
def test_the_racing_rule_is_exact_up_to_50_steps(n, exact):
    """n distinct nonzero differences k = 1..n, every third negative: up to 50 steps the
    exact test, from 51 the normal approximation (p-values from scipy, the threshold half
    way between them). Kills race.py line 156 ``len(d) <= 50`` -> ``< 50`` and -> ``<= 51``."""
    d = np.array([-k if k % 3 == 0 else k for k in range(1, n + 1)], float)
    p = {m: scipy_stats.wilcoxon(d, alternative="greater", zero_method="zsplit", method=m).pvalue
         for m in ("exact", "approx")}  # fmt: skip
    assert abs(p["exact"] - p["approx"]) > 1e-6
    threshold = (p["exact"] + p["approx"]) / 2
    prunes = (p["exact"] if exact else p["approx"]) < threshold
    theirs = _steps([100.0] * n)
    assert wilcoxon_prunes(_steps(100.0 + d), theirs, threshold, 0) == prunes


# --- baselines.py / variants.py: the presets' numbers -----------------------------------------
# Every number a preset sets, against its source: the PFACO paper's common settings (alpha 1,
# beta 3, rho 0.2, Q 2; section IV-B) for the paper presets, ACO_VARIANTS.md section 5
# (ACOTSP's defaults; RPS's for IHMACO) for the -classic ones.

_PAPER_RULE = {"alpha": 1.0, "beta": 3.0}


def _as_family(init, selection, *, rho, beta, Q):
    return {**init, "random-proportional": {"alpha": 1.0, "beta": beta},
            "evaporation": {"rho": rho}, **selection, "inverse-length": {"Q": Q}}  # fmt: skip


def _estimate(form, Q, rho):
    return {"length-estimate-init": {"form": form, "Q": Q, "rho": rho}}


_MMAS_ACOTSP = {"p_best": 0.05, "check_every": 100, "branching_limit": 1.00001,
                "stagnation": 250, "lam": 0.05}  # fmt: skip
_IHMACO_RPS = {"ihmaco-init": {"tau0": 1.0}, "ihmaco-turn": {"T0": 1.0},
               "ihmaco-evaporation": {"rho": 0.2}}  # fmt: skip
_IHMACO_Q0 = {"alpha": 1.0, "q0_base": 0.1, "q0_gain": 2.0, "q0_center": 0.45, "epsilon_q": 0.1}

PRESETS = {
    "as": _as_family({"uniform-init": {"tau0": 1.0}}, {}, rho=0.2, beta=3.0, Q=2.0),
    "as-classic": _as_family(_estimate("rho", 1.0, 0.5), {}, rho=0.5, beta=2.0, Q=1.0),
    "eas": _as_family(
        {"uniform-init": {"tau0": 1.0}}, {"elitist": {"e": None}}, rho=0.2, beta=3.0, Q=2.0
    ),
    "eas-classic": _as_family(
        _estimate("rho", 1.0, 0.5), {"elitist": {"e": None}}, rho=0.5, beta=2.0, Q=1.0
    ),
    "asrank": _as_family(
        {"uniform-init": {"tau0": 1.0}}, {"rank-based": {"w": 6}}, rho=0.2, beta=3.0, Q=2.0
    ),
    "asrank-classic": _as_family(
        _estimate("rho", 1.0, 0.1), {"rank-based": {"w": 6}}, rho=0.1, beta=2.0, Q=1.0
    ),
    "mmas": _as_family(
        _estimate("rho", 2.0, 0.2), {"mmas-deposit": {"u_gb": 25}}, rho=0.2, beta=3.0, Q=2.0
    )
    | {"mmas-bounds": {"Q": 2.0, "rho": 0.2, **_MMAS_ACOTSP}},
    "mmas-classic": _as_family(
        _estimate("rho", 1.0, 0.02), {"mmas-deposit": {"u_gb": 25}}, rho=0.02, beta=2.0, Q=1.0
    )
    | {"mmas-bounds": {"Q": 1.0, "rho": 0.02, **_MMAS_ACOTSP}},
    "acs": {
        **_estimate("n", 2.0, 0.2),
        "pseudo-random-proportional": {**_PAPER_RULE, "q0": 0.9, "xi": 0.1},
        "acs-global-update": {"rho": 0.2},
        "inverse-length": {"Q": 2.0},
    },
    "acs-classic": {
        **_estimate("n", 1.0, 0.1),
        "pseudo-random-proportional": {"alpha": 1.0, "beta": 2.0, "q0": 0.9, "xi": 0.1},
        "acs-global-update": {"rho": 0.1},
        "inverse-length": {"Q": 1.0},
    },
    "bwas": _as_family(
        _estimate("n", 2.0, 0.2),
        {"best-worst": {"rho": 0.2, "mutation_rate": 0.3, "restart_distance": 0.05}},
        rho=0.2,
        beta=3.0,
        Q=2.0,
    ),
    "bwas-classic": _as_family(
        _estimate("n", 1.0, 0.1),
        {"best-worst": {"rho": 0.1, "mutation_rate": 0.3, "restart_distance": 0.05}},
        rho=0.1,
        beta=2.0,
        Q=1.0,
    ),
    "ihmaco": {
        **_IHMACO_RPS,
        "ihmaco-transition": {**_IHMACO_Q0, "beta": 3.0},
        "ihmaco-fitness": {"Q": 2.0, "w1": 0.5, "w2": 1.0},
    },
    "ihmaco-classic": {
        **_IHMACO_RPS,
        "ihmaco-transition": {**_IHMACO_Q0, "beta": 7.0},
        "ihmaco-fitness": {"Q": 2.5, "w1": 0.5, "w2": 1.0},
    },
    # NCAACO-approx: the paper's common settings, BWAS's restart and mutation off (guesses)
    "ncaaco": {
        "adaptive-q0": _PAPER_RULE,
        "evaporation": {"rho": 0.2},
        "best-worst": {"rho": 0.2, "restart_distance": 0.0, "mutation_rate": 0.0},
        "inverse-length": {"Q": 2.0},
    },
    "pfaco": {
        "random-proportional": _PAPER_RULE,
        "evaporation": {"rho": 0.2},
        "ltos": {"Q": 2.0},
    },
}


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_number_a_preset_sets_is_its_sources(name):
    """Each plugin parameter above, read off the plugins a colony of the preset builds.
    Kills every number mutant of baselines.py's and variants.py's presets (n -> n + 1)."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    colony = Colony.build(p, acokit.resolve_variant(name), 2, 2, 0)
    for plugin, params in PRESETS[name].items():
        assert plugin in colony.plugins, (name, plugin)
        for key, value in params.items():
            got = getattr(colony.plugins[plugin], key)
            assert got == value, (name, plugin, key, got, value)


# The TSP presets (two_opt.py, three_opt.py) against ACOTSP's settings with local search
# (InOut.c set_default_ls_parameters, acotsp.c problem_set_default_ls_parameters): alpha 1,
# beta 2, rho 0.5 (AS), 0.2 (MMAS), 0.1 (ACS), q0 0.98 and xi 0.1 (ACS), 20 neighbours for the
# search; Q 2, acokit's one deposit constant (every amount and tau0 scale with it alike).
_TSP_RULE = {"alpha": 1.0, "beta": 2.0}
_MMAS_LS = {
    **_estimate("rho", 2.0, 0.2),
    "edge-heuristic": {},
    "random-proportional": _TSP_RULE,
    "evaporation": {"rho": 0.2},
    "mmas-deposit": {"schedule": "ls"},
    "inverse-length": {"Q": 2.0},
    "mmas-bounds": {"Q": 2.0, "rho": 0.2, **_MMAS_ACOTSP},
}
TSP_PRESETS = {
    "mmas-2opt": {**_MMAS_LS, "two-opt": {"neighbours": 20, "apply_to": "all"}},
    "mmas-3opt": {
        **_MMAS_LS,
        "three-opt": {"neighbours": 20, "apply_to": "all", "confirm": False},
    },  # fmt: skip
    "acs-2opt": {
        "length-estimate-init": {"form": "n", "Q": 2.0},
        "edge-heuristic": {},
        "pseudo-random-proportional": {**_TSP_RULE, "q0": 0.98, "xi": 0.1},
        "acs-global-update": {"rho": 0.1},
        "inverse-length": {"Q": 2.0},
        "two-opt": {"neighbours": 20, "apply_to": "all"},
    },
    "as-2opt": {
        **_estimate("rho", 2.0, 0.5),
        "edge-heuristic": {},
        "random-proportional": _TSP_RULE,
        "evaporation": {"rho": 0.5},
        "all-ants": {},
        "inverse-length": {"Q": 2.0},
        "two-opt": {"neighbours": 20, "apply_to": "all"},
    },
}


@pytest.mark.parametrize("name", sorted(TSP_PRESETS))
def test_every_number_a_tsp_preset_sets_is_acotsps(name):
    """As for the grid presets, on a five-city problem. Kills the number mutants of
    two_opt.py's and three_opt.py's presets (e.g. two_opt.py line 373 q0 0.98 -> 1.98)."""
    points = np.array([[0, 0], [3, 0], [3, 4], [0, 4], [1, 2]])
    colony = Colony.build(TSPProblem.from_coords(points), acokit.resolve_variant(name), 2, 2, 0)
    assert set(colony.plugins) == set(TSP_PRESETS[name]), name
    for plugin, params in TSP_PRESETS[name].items():
        for key, value in params.items():
            got = getattr(colony.plugins[plugin], key)
            assert got == value, (name, plugin, key, got, value)


# --- two_opt.py: Or-opt ---------------------------------------------------------------------


def _reversed_shorter_side(t: list, i: int, j: int) -> None:
    """Reverse tour positions i..j (cyclic, inclusive), or the other side when it is shorter."""
    n = len(t)
    span = (j - i) % n + 1
    if 2 * span > n:
        i, j, span = (j + 1) % n, (i - 1) % n, n - span
    cities = [t[(i + s) % n] for s in range(span)]
    for s, c in enumerate(reversed(cities)):
        t[(i + s) % n] = c


def _two_opt_exchange(t: list, a, b, c, d) -> None:
    """Tour edges {a, b}, {c, d}, met as a -> b ... c -> d, become {a, c}, {b, d}."""
    n = len(t)
    if t[(t.index(a) + 1) % n] == b:
        _reversed_shorter_side(t, t.index(b), t.index(c))
    else:
        _reversed_shorter_side(t, t.index(c), t.index(b))


def _or_opt_as_documented(tour: list, dist, nn) -> tuple[list, int]:
    """`or_opt` as its docstrings state it, written plainly on a list: sweeps over the cities in
    the order of the tour the sweep started from, repeated with cleared don't-look bits until
    one finds nothing; from a city c1 whose bit is clear, the first improving move of the
    segment of 1-3 cities starting there, trying its first end then its last, candidates
    nearer to that end than the removal gain (nearest first), each between the candidate and
    its tour successor then its predecessor; the move made as three 2-opt exchanges, the six
    cities' bits cleared. Returns the tour and the number of moves."""
    t, n = list(tour), len(tour)

    def nxt(c, step=1):
        return t[(t.index(c) + step) % n]

    def move(c1) -> bool:
        for length in range(1, min(3, n - 3) + 1):
            first, last = c1, nxt(c1, length - 1)
            p, after = nxt(first, -1), nxt(last)
            removal = dist[p, first] + dist[last, after] - dist[p, after]
            if removal <= 1e-9:
                continue
            segment = {nxt(first, s) for s in range(length)}
            for x in (first, last):
                for c2 in nn[x]:
                    if dist[x, c2] >= removal:
                        break
                    if c2 in segment:
                        continue
                    for c in (c2, nxt(c2, -1)):
                        d = nxt(c)
                        if c in (p, last) or d == first:
                            continue
                        a, b = (first, last) if (x == first) == (c == c2) else (last, first)
                        if removal - (dist[c, a] + dist[b, d] - dist[c, d]) > 1e-9:
                            _two_opt_exchange(t, p, first, c, d)
                            _two_opt_exchange(t, p, c, after, last)
                            if a != last:
                                _two_opt_exchange(t, c, last, first, d)
                            for city in (p, after, first, last, c, d):
                                dlb[city] = False
                            return True
        return False

    dlb, moves = [False] * n, 0
    while True:
        order, found, improved = list(t), 0, True
        while improved:
            improved = False
            for c1 in order:
                if dlb[c1]:
                    continue
                if move(c1):
                    found, improved = found + 1, True
                else:
                    dlb[c1] = True
        if found == 0:
            return t, moves
        moves += found
        dlb[:] = [False] * n


@settings(max_examples=120, deadline=None)
@given(n=st.integers(5, 30), seed=st.integers(0, 2**32 - 1), k=st.integers(3, 10),
       euclidean=st.booleans())  # fmt: skip
def test_or_opt_makes_the_moves_its_documentation_states(n, seed, k, euclidean):
    """`or_opt` against `_or_opt_as_documented` on random instances and tours: the same tour,
    position by position. Kills two_opt.py line 179 (``improved = True`` -> ``False``: a sweep
    ends after one pass), 181 (a failed city's bit left clear), 239 (the moved cities' bits
    set instead of cleared), 216 (segments of 4 cities) and 178 (``moves += 2``). Besides
    Euclidean instances, symmetric ones of distances 0, 1e-9, 1, 2 and 3 (no triangle
    inequality), where a removal gain of exactly the 1e-9 tolerance occurs: kills line 220
    (``removal <= _GAIN_EPS`` -> ``<``)."""
    rng = np.random.default_rng(seed)
    if euclidean:
        dist = _nint_distances(rng.integers(0, 200, size=(n, 2)))
    else:
        upper = np.triu(rng.choice([0.0, 1e-9, 1.0, 2.0, 3.0], size=(n, n)), 1)
        dist = upper + upper.T
    nn = _nearest_lists(dist, min(k, n - 1))
    tour = rng.permutation(n).astype(np.int32)
    expected, moves = _or_opt_as_documented(tour.tolist(), dist, nn)
    assert or_opt(tour, dist, nn) == moves
    assert tour.tolist() == expected


def _nint_distances(points) -> np.ndarray:
    """TSPLIB EUC_2D: Euclidean distance rounded to the nearest whole number (nint)."""
    return np.array([[math.floor(math.dist(a, b) + 0.5) for b in points] for a in points], float)


def _nearest_lists(dist, k: int) -> np.ndarray:
    """Each city's k nearest other cities, nearest first (ties by city number)."""
    n = len(dist)
    return np.array([sorted((j for j in range(n) if j != i), key=lambda j: (dist[i, j], j))[:k]
                     for i in range(n)], dtype=np.int32)  # fmt: skip


@pytest.mark.parametrize("search", ["two_opt", "or_opt", "three_opt"])
def test_moves_gaining_no_more_than_the_tolerance_are_not_made(search):
    """Five cities, every distance 0 but d(0, 1) = 1e-9: any move dropping edge 0-1 gains
    exactly 1e-9, the searches' tolerance for rounding (``_GAIN_EPS``), so none is made.
    Kills two_opt.py line 90 (``gain > _GAIN_EPS`` -> ``>=``) and the searches' other
    tolerance comparisons turned around."""
    dist = np.zeros((5, 5))
    dist[0, 1] = dist[1, 0] = 1e-9
    tour = np.arange(5, dtype=np.int32)
    nn = _nearest_lists(dist, 4)
    run = {"two_opt": lambda: two_opt(tour, dist, nn), "or_opt": lambda: or_opt(tour, dist, nn),
           "three_opt": lambda: three_opt(tour, dist, nn)}[search]  # fmt: skip
    assert run() == 0 and tour.tolist() == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("apply_to, searched", [("best", [2]), ("all", [0, 2, 3])])
def test_local_search_searches_the_tours_apply_to_names(apply_to, searched):
    """Four tours of a square's corners (side 1), the second a failed walk: tour 2 runs round
    the square (length 4), tours 0 and 3 cross it (2 + 2 sqrt 2). ``apply_to = "best"``
    searches the shortest complete tour only. Kills two_opt.py line 305 (``best + 1`` ->
    ``best - 1``: an empty selection)."""
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    dist = np.hypot(*(corners[:, None, :] - corners[None, :, :]).transpose(2, 0, 1))
    routes = np.array([[0, 2, 1, 3], [0, 1, 2, 3], [0, 1, 2, 3], [0, 2, 3, 1]], dtype=np.int32)
    walks = SimpleNamespace(routes=routes, success=np.array([True, False, True, True]))
    colony = SimpleNamespace(problem=SimpleNamespace(dist=dist))
    assert TwoOpt(apply_to=apply_to).searched(colony, walks).tolist() == searched


def test_local_search_with_or_opt_counts_every_move_of_both_searches():
    """`local_search` with Or-opt is 2-opt, then Or-opt and 2-opt in turn until Or-opt finds
    nothing; it returns the moves of all of them (counted here by running the parts in that
    order on a copy). Kills two_opt.py line 253 (``found + two_opt(...)`` -> ``found - ...``)."""
    rng = np.random.default_rng(3)
    dist = _nint_distances(rng.integers(0, 300, size=(60, 2)))
    nn = _nearest_lists(dist, 8)
    tour = rng.permutation(60).astype(np.int32)
    copy = tour.copy()
    parts = [two_opt(copy, dist, nn)]
    while (found := or_opt(copy, dist, nn)) > 0:
        parts += [found, two_opt(copy, dist, nn)]
    assert len(parts) >= 3 and local_search(tour, dist, nn, True) == sum(parts)
    assert tour.tolist() == copy.tolist()


@pytest.mark.parametrize("search", [TwoOpt, ThreeOpt])
def test_search_lists_of_a_small_instance_hold_every_other_city_once(search):
    """Five cities and the default 20 neighbours: each list holds the 4 other cities, nearest
    first, never the city itself. Kills two_opt.py line 295 (``n - 1`` -> ``n + 1``: lists
    of 6, with the city itself among them)."""
    points = np.array([[0, 0], [3, 0], [3, 4], [0, 4], [1, 2]])
    dist = _nint_distances(points.tolist())
    plugin = search()
    plugin.acokit_initialize(SimpleNamespace(problem=TSPProblem.from_coords(points)))
    assert plugin._nn.tolist() == _nearest_lists(dist, 4).tolist()


@pytest.mark.parametrize("search", [TwoOpt, ThreeOpt])
def test_local_searches_refuse_distances_whose_tour_could_reach_2_to_the_53(search):
    """A tour of n cities is at most n x the longest distance; from 2^53 on, whole numbers are
    no longer exact in float64, rounded gains could undo each other and the search might never
    end. Eight cities with a longest distance of 2^50 reach 2^53 exactly and are refused; one
    less is accepted. Kills two_opt.py line 291 (``< EXACT_LIMIT`` -> ``<=``)."""
    for longest, refused in [(2.0**50, True), (2.0**50 - 1, False)]:
        dist = np.ones((8, 8))
        np.fill_diagonal(dist, 0.0)
        dist[0, 1] = dist[1, 0] = longest
        neighbours = _nearest_lists(dist, 7)
        colony = SimpleNamespace(problem=SimpleNamespace(dist=dist, neighbors=neighbours))
        if refused:
            with pytest.raises(acokit.ConfigError, match="n x max below 2"):
                search().acokit_initialize(colony)
        else:
            search().acokit_initialize(colony)


@pytest.mark.parametrize("search", [TwoOpt, ThreeOpt])
def test_search_lists_longer_than_the_problems_are_made_for_the_search(search):
    """A problem holding 5 candidates a city and a search of 12 neighbours: the search's lists
    are each city's 12 nearest, not the problem's 5 (reused only when long enough). Kills
    two_opt.py line 297 (``>= k and int32`` -> ``or``: the problem's short lists reused)."""
    points = np.random.default_rng(8).integers(0, 200, size=(30, 2))
    problem = TSPProblem.from_coords(points, candidates=5)
    plugin = search(neighbours=12)
    plugin.acokit_initialize(SimpleNamespace(problem=problem))
    assert plugin._nn.tolist() == _nearest_lists(_nint_distances(points.tolist()), 12).tolist()


def _two_opt_moves_left(tour, dist, nn) -> bool:
    """An improving 2-opt move of ACOTSP's neighbourhood remains: c1 and its successor (or
    predecessor) x, c2 in c1's list while nearer than x, y c2's successor (predecessor)."""
    n, pos = len(tour), {int(c): i for i, c in enumerate(tour)}
    for c1 in range(n):
        for s in (1, -1):
            x = tour[(pos[c1] + s) % n]
            for c2 in nn[c1]:
                if dist[c1, c2] >= dist[c1, x]:
                    break
                y = tour[(pos[c2] + s) % n]
                if c2 != x and y != c1 and (dist[c1, x] + dist[c2, y] - dist[c1, c2]
                                            - dist[x, y]) > 1e-9:  # fmt: skip
                    return True
    return False


_CONFIRM_POINTS = [[371, 468], [389, 873], [587, 152], [294, 264], [842, 559], [323, 52], [510, 477], [969, 396], [343, 989], [62, 65], [390, 933], [147, 176], [368, 755], [512, 355], [485, 738], [954, 596], [909, 180], [233, 881], [129, 164], [266, 793], [40, 525], [430, 767], [93, 171], [208, 940], [8, 113], [288, 550], [530, 395], [573, 197], [452, 421], [12, 964], [707, 542], [785, 133], [16, 553], [561, 725], [268, 217]]  # fmt: skip
_CONFIRM_TOUR = [29, 27, 26, 0, 21, 7, 34, 28, 30, 31, 15, 13, 5, 1, 20, 2, 14, 9, 16, 22, 23, 11, 10, 25, 17, 24, 6, 8, 12, 19, 3, 4, 33, 18, 32]  # fmt: skip


def test_two_opt_confirms_the_best_tour_until_a_sweep_finds_nothing():
    """35 cities, lists of 3 (found by a search over random instances): ACOTSP's rule, run
    once and then once more on its result, still leaves a 2-opt move; ``confirm = "best"``
    sweeps the best tour until one finds nothing, so none is left. Kills two_opt.py line 342
    (the best tour's search with ``confirm`` -> without)."""
    dist = _nint_distances(_CONFIRM_POINTS)
    nn = _nearest_lists(dist, 3)
    twice = np.array(_CONFIRM_TOUR, dtype=np.int32)
    two_opt(twice, dist, nn, False)
    two_opt(twice, dist, nn, False)
    assert _two_opt_moves_left(twice.tolist(), dist, nn)
    plugin = TwoOpt(neighbours=3)
    colony = SimpleNamespace(problem=TSPProblem.from_coords(np.array(_CONFIRM_POINTS)),
                             stop=np.zeros(1, dtype=np.uint8))  # fmt: skip
    plugin.acokit_initialize(colony)
    walks = SimpleNamespace(routes=np.array([_CONFIRM_TOUR], dtype=np.int32),
                            success=np.array([True]))  # fmt: skip
    plugin.acokit_post_walk(colony, walks)
    assert sorted(walks.routes[0]) == list(range(35))
    assert not _two_opt_moves_left(walks.routes[0].tolist(), dist, nn)


def test_two_opt_makes_no_move_of_zero_gain_however_it_rounds():
    """Five cities on the tour 0 1 2 3 4, d(0, 1) = 29971189.05373848, d(0, 4) =
    12668438.617114397, every other distance 1e8: no 2-opt move gains (in exact arithmetic
    each loses or gains 0), so none is made. From city 0, the candidate 4 is followed by 0
    itself, a move of zero gain that sums to 3.7e-9 in floating point. Kills two_opt.py line
    88 (``c2 == x or y == c1`` -> ``and``: that candidate tried)."""
    r, a = 29971189.05373848, 12668438.617114397
    assert (r + a) - a - r > 1e-9  # the rounding the test is about
    dist = np.full((5, 5), 1e8)
    np.fill_diagonal(dist, 0.0)
    dist[0, 1] = dist[1, 0] = r
    dist[0, 4] = dist[4, 0] = a
    tour = np.arange(5, dtype=np.int32)
    assert two_opt(tour, dist, _nearest_lists(dist, 4)) == 0
    assert tour.tolist() == [0, 1, 2, 3, 4]


def test_local_search_all_counts_the_moves_of_the_tours_it_searches():
    """`local_search_all` returns the moves `local_search` makes on each named row (counted
    here on copies), 0 when it names none. Kills two_opt.py line 261 (``moves = 0`` -> 1)."""
    rng = np.random.default_rng(12)
    dist = _nint_distances(rng.integers(0, 300, size=(30, 2)))
    nn = _nearest_lists(dist, 6)
    routes = np.array([rng.permutation(30) for _ in range(3)], dtype=np.int32)
    copies = routes.copy()
    expected = sum(local_search(copies[a], dist, nn, True, False) for a in (0, 2))
    no_stop = np.zeros(1, dtype=np.uint8)
    assert local_search_all(routes, np.array([0, 2]), dist, nn, True, False, no_stop) == expected
    assert routes.tolist() == copies.tolist()
    assert local_search_all(routes, np.array([], dtype=np.int64), dist, nn, True, False,
                            no_stop) == 0  # fmt: skip


# --- three_opt.py --------------------------------------------------------------------------


def _closed_length(tour, dist) -> float:
    return sum(dist[tour[i - 1], tour[i]] for i in range(len(tour)))


def _three_opt_improvable(tour, dist) -> bool:
    """An improving 2-opt or pure 3-opt move exists (every one tried: brute force)."""
    t, here = list(tour), _closed_length(tour, dist)
    candidates = [t[: i + 1] + t[i + 1 : j + 1][::-1] + t[j + 1 :]
                  for i, j in itertools.combinations(range(len(t)), 2)]  # fmt: skip
    for i, j, k in itertools.combinations(range(len(t)), 3):
        rest, b, c = t[k + 1 :] + t[: i + 1], t[i + 1 : j + 1], t[j + 1 : k + 1]
        candidates += [rest + x + y for x, y in ((b[::-1], c[::-1]), (c, b), (c[::-1], b),
                                                 (c, b[::-1]))]  # fmt: skip
    return any(_closed_length(c, dist) < here - 1e-9 for c in candidates)


def test_three_opt_without_confirm_repeats_its_passes_until_one_finds_nothing():
    """Seven cities (found by a search over random instances): the first pass over the cities
    makes a move that opens one more for a city already passed, which the second pass takes;
    so even without ``confirm`` (ACOTSP's rule: passes repeat until one finds nothing, each
    city's bit set) the search ends 3-opt optimal, checked by trying every move. Kills
    three_opt.py line 244 (``improved = True`` -> ``False``: one pass only) and 241
    (``continue`` -> ``break``: a pass stops at the first city whose bit is set)."""
    points = [(33, 19), (1, 5), (29, 4), (10, 7), (28, 2), (21, 2), (16, 3)]
    dist = _nint_distances(points)
    start = [2, 5, 3, 6, 4, 0, 1]
    assert _three_opt_improvable(start, dist)
    tour = np.array(start, dtype=np.int32)
    three_opt(tour, dist, _nearest_lists(dist, 6), False)
    assert sorted(tour) == list(range(7)) and not _three_opt_improvable(tour, dist)


def _one_cycle(n, edges) -> bool:
    """The edges (pairs of cities, none twice) make one tour through all n cities."""
    if len({frozenset(e) for e in edges}) != n or any(a == b for a, b in edges):
        return False
    adjacent = {c: [] for c in range(n)}
    for a, b in edges:
        adjacent[a].append(b)
        adjacent[b].append(a)
    if any(len(v) != 2 for v in adjacent.values()):
        return False
    seen, prev, city = {0}, adjacent[0][0], 0
    while True:
        prev, city = city, adjacent[city][1] if adjacent[city][0] == prev else adjacent[city][0]
        if city in seen:
            return len(seen) == n
        seen.add(city)


def _sequential_moves_left(tour, dist, nn) -> list:
    """Every improving move the 3-opt search's neighbourhood holds, found by trying them all:
    drop t1 t2 (t2 either tour neighbour of t1), add t2 t3 (t3 in the list of t2, while the
    partial gain stays positive), drop t3 t4 (t4 a tour neighbour of t3 other than t2), then
    close with t4 t1, or add t4 t5 (t5 in the list of t4, other than t3, gain positive), drop
    t5 t6 (t6 a tour neighbour of t5 other than t4 and t1) and close with t6 t1; a move
    counts when its edges make one tour (checked by walking them) and it gains > 1e-9."""
    n, t = len(tour), [int(c) for c in tour]
    pos = {c: i for i, c in enumerate(t)}
    near = [t[(pos[c] - 1) % n] for c in range(n)], [t[(pos[c] + 1) % n] for c in range(n)]
    tour_edges = {frozenset((t[i], t[(i + 1) % n])) for i in range(n)}

    def makes_tour(drop, add):
        kept = tour_edges - {frozenset(e) for e in drop}
        new = [tuple(e) for e in kept] + list(add)
        return len(kept) == n - len(drop) and _one_cycle(n, new)

    left = []
    for t1 in range(n):
        for t2 in {near[0][t1], near[1][t1]}:
            for t3 in nn[t2]:
                g1 = dist[t1, t2] - dist[t2, t3]
                if g1 <= 1e-9:
                    break
                if t3 == t1:
                    continue
                for t4 in {near[0][t3], near[1][t3]} - {t2}:
                    g1b = g1 + dist[t3, t4]
                    if g1b - dist[t4, t1] > 1e-9 and makes_tour([(t1, t2), (t3, t4)],
                                                               [(t2, t3), (t4, t1)]):  # fmt: skip
                        left.append((t1, t2, t3, t4))
                    for t5 in nn[t4]:
                        g2 = g1b - dist[t4, t5]
                        if g2 <= 1e-9:
                            break
                        if t5 == t3:
                            continue
                        for t6 in {near[0][t5], near[1][t5]} - {t4, t1}:
                            drop, add = (
                                [(t1, t2), (t3, t4), (t5, t6)],
                                [(t2, t3), (t4, t5), (t6, t1)],
                            )
                            if g2 + dist[t5, t6] - dist[t6, t1] > 1e-9 and makes_tour(drop, add):
                                left.append((t1, t2, t3, t4, t5, t6))
    return left


@settings(max_examples=150, deadline=None)
@given(n=st.integers(4, 14), seed=st.integers(0, 2**32 - 1), k=st.integers(1, 5),
       euclidean=st.booleans())  # fmt: skip
def test_three_opt_leaves_no_move_of_its_neighbourhood(n, seed, k, euclidean):
    """With ``confirm`` the result is 3-opt optimal over the lists, whatever their length:
    `_sequential_moves_left` finds no improving move. Kills three_opt.py line 138 (``t3 == t1``:
    ``continue`` -> ``break``, the rest of t2's list never read)."""
    rng = np.random.default_rng(seed)
    if euclidean:
        dist = _nint_distances(rng.integers(0, 30, size=(n, 2)))
    else:
        upper = np.triu(rng.integers(1, 50, size=(n, n)), 1)
        dist = (upper + upper.T).astype(float)
    nn = _nearest_lists(dist, min(k, n - 1))
    tour = rng.permutation(n).astype(np.int32)
    three_opt(tour, dist, nn)
    assert sorted(tour) == list(range(n))
    assert not _sequential_moves_left(tour, dist, nn)


_IN_BOUNDS = """
import numpy as np
from acokit_plugins.three_opt import ThreeOpt, _improve_city, three_opt, three_opt_all
from acokit_plugins.two_opt import local_search
rng = np.random.default_rng(0)
for n, k in [(6, 5), (12, 3), (25, 6)]:
    xy = rng.integers(0, 100, size=(n, 2))
    dist = np.floor(np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) + 0.5)
    nn = np.argsort(dist + np.diag(np.full(n, np.inf)), axis=1, kind="stable")[:, :k]
    nn = np.ascontiguousarray(nn, dtype=np.int32)
    for confirm in (True, False):
        three_opt(rng.permutation(n).astype(np.int32), dist, nn, confirm)
        local_search(rng.permutation(n).astype(np.int32), dist, nn, confirm, confirm)
print("in bounds")
"""


def test_local_search_kernels_stay_inside_their_arrays(tmp_path):
    """2-opt, Or-opt and 3-opt compiled with numba's bounds checking on (a fresh process and
    caches, ``NUMBA_BOUNDSCHECK=1``): no index outside an array. Kills three_opt.py line 76
    (``scratch[2]`` -> ``scratch[3]``: work space read and written past the (3, 6) array,
    unchecked in the compiled kernel)."""
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               ACOKIT_CACHE_DIR=str(tmp_path / "acokit"))  # fmt: skip
    done = subprocess.run([sys.executable, "-c", _IN_BOUNDS], env=env, capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0 and "in bounds" in done.stdout, done.stderr[-2000:]


@pytest.mark.parametrize("confirm", [False, True])
def test_three_opt_searches_its_one_tour_once(confirm):
    """`three_opt` is `three_opt_all` on a single row: the same moves and tour on 30 random
    instances, with ``confirm`` and without (ACOTSP's rule, where a second search of the same
    tour, its bits cleared, could still find moves). Kills three_opt.py line 196
    (``np.zeros(1)`` -> ``np.zeros(2)`` rows: the tour searched twice)."""
    rng = np.random.default_rng(11)
    for _ in range(30):
        n = int(rng.integers(8, 40))
        dist = _nint_distances(rng.integers(0, 100, size=(n, 2)).tolist())
        nn = _nearest_lists(dist, 5)
        one = rng.permutation(n).astype(np.int32)
        rows = one.reshape(1, -1).copy()
        moves = three_opt_all(rows, np.zeros(1, np.int64), dist, nn, confirm, np.zeros(1, np.uint8))
        assert three_opt(one, dist, nn, confirm) == moves and one.tolist() == rows[0].tolist()


def _first_move_from(tour, dist, nn, t1):
    """The first improving move the 3-opt neighbourhood holds from ``t1``, in the order the
    module's docstring and `_improve_city` give (t2 the next city along the tour array, then
    the previous; t3 and t5 nearest first while the partial gain exceeds 1e-9; t4 before t3
    (closing as 2-opt), then after it; t6 after t5, then before it), as (cities named,
    edges dropped, edges added); None if there is none. A move counts when its edges make
    one tour (checked by walking them), nothing else: written from the rule, not the code."""
    n, eps = len(tour), 1e-9
    t = [int(c) for c in tour]
    pos = {c: i for i, c in enumerate(t)}
    edges = {frozenset((t[i], t[(i + 1) % n])) for i in range(n)}

    def along(c, step):
        return t[(pos[c] + step) % n]

    def one_tour(drop, add):
        kept = edges - {frozenset(e) for e in drop}
        return len(kept) == n - len(drop) and _one_cycle(n, [tuple(e) for e in kept] + add)

    for direction in (1, -1):
        t2 = along(t1, direction)
        for t3 in map(int, nn[t2]):
            g1 = dist[t1, t2] - dist[t2, t3]
            if g1 <= eps:
                break
            if t3 == t1:
                continue
            for side in (-1, 1):
                t4 = along(t3, side * direction)
                if t4 == t2:
                    continue
                g1b = g1 + dist[t3, t4]
                drop, add = [(t1, t2), (t3, t4)], [(t2, t3), (t4, t1)]
                if side == -1 and g1b - dist[t4, t1] > eps and one_tour(drop, add):
                    return (t1, t2, t3, t4), drop, add
                for t5 in map(int, nn[t4]):
                    g2 = g1b - dist[t4, t5]
                    if g2 <= eps:
                        break
                    if t5 == t3:
                        continue
                    for step in (1, -1):
                        t6 = along(t5, step * direction)
                        if t6 in (t4, t1) or g2 + dist[t5, t6] - dist[t6, t1] <= eps:
                            continue
                        drop3, add3 = drop + [(t5, t6)], [(t2, t3), (t4, t5), (t6, t1)]
                        if one_tour(drop3, add3):
                            return (t1, t2, t3, t4, t5, t6), drop3, add3
    return None


_DISTANCE_CHOICES = {
    # gains of exactly the 1e-9 tolerance, computed exactly (x - y is exact when
    # y/2 <= x <= 2y, and doubling is exact), with whole-number distances beside them
    "exact tolerance": [0.0, 1e-9, 2e-9, 1.0, 2.0],
    "tolerance multiples": [0.0, 1e-9, 2e-9],  # every gain a small multiple of it
    "decimals": [0.0, 1e-9, 0.1, 0.2, 0.3, 0.7],  # sums that round
}


def _symmetric_distances(rng, n, choices) -> np.ndarray:
    """Symmetric distances drawn from ``choices`` (no triangle inequality)."""
    upper = np.triu(rng.choice(choices, size=(n, n)), 1)
    return upper + upper.T


@pytest.mark.parametrize("kind", ["euclidean", "integer", *_DISTANCE_CHOICES])
def test_three_opt_makes_the_first_move_its_neighbourhood_holds_from_each_city(kind):
    """From each city ``t1`` of random tours, `_improve_city` applies exactly the first move
    `_first_move_from` finds (the same tour edges after it), or none when there is none, and
    clears the don't-look bits of the cities the move names, no others. On instances with
    gains of exactly the tolerance too. Kills three_opt.py's tolerance comparisons turned
    around (lines 130, 141, 152, 164) and the mutants that make the search skip a move of
    its neighbourhood or take another first: line 143 (bits set, not cleared, after a 2-opt
    move), 178 (``_same_edge`` holding for t6 == t2), 48 (a re-added edge refused)."""
    rng = np.random.default_rng(["euclidean", "integer", *_DISTANCE_CHOICES].index(kind))
    checked = moved = 0
    for _ in range(120):
        n = int(rng.integers(5, 12))
        if kind == "euclidean":
            dist = _nint_distances(rng.integers(0, 40, size=(n, 2)).tolist())
        elif kind == "integer":
            upper = np.triu(rng.integers(1, 30, size=(n, n)), 1)
            dist = (upper + upper.T).astype(float)
        else:
            dist = _symmetric_distances(rng, n, _DISTANCE_CHOICES[kind])
        nn = _nearest_lists(dist, int(rng.integers(1, n)))
        nd = np.take_along_axis(dist, nn.astype(np.int64), axis=1)
        start = rng.permutation(n).astype(np.int32)
        for t1 in range(n):
            tour, dlb = start.copy(), np.ones(n, dtype=np.bool_)
            pos = np.argsort(tour).astype(np.int64)
            work, scratch = np.empty(6, np.int64), np.empty((3, 6), np.int64)
            applied = _improve_city(tour, pos, dist, nn, nd, t1, dlb, work, scratch)
            expected = _first_move_from(start, dist, nn, t1)
            assert applied == (expected is not None), (n, t1, expected)
            checked += 1
            if expected is None:
                assert tour.tolist() == start.tolist() and dlb.all()
                continue
            moved += 1
            named, drop, add = expected
            before = {frozenset((start[i], start[i - 1])) for i in range(n)}
            after = {frozenset((tour[i], tour[i - 1])) for i in range(n)}
            assert after == (before - {frozenset(e) for e in drop}) | {frozenset(e) for e in add}
            assert np.flatnonzero(~dlb).tolist() == sorted(set(named))
            assert pos.tolist() == np.argsort(tour).tolist()
    assert moved > checked // 10  # the instances do hold moves


def test_three_opt_uncrosses_a_tour_of_four_cities():
    """Four corners of a 4 x 3 rectangle visited crosswise (length 16): the 2-opt move to the
    perimeter (14) is one of 3-opt's; it was missed while tours of four cities were taken to
    be 3-opt optimal."""
    dist = _nint_distances([(0, 0), (4, 0), (4, 3), (0, 3)])
    tour = np.array([0, 2, 1, 3], dtype=np.int32)
    assert three_opt(tour, dist, _nearest_lists(dist, 3)) == 1
    assert _closed_length(tour, dist) == 14 and sorted(tour) == [0, 1, 2, 3]


def test_three_opt_counts_no_move_on_three_cities():
    """Three cities have one tour: no move, and 0 moves counted. Kills three_opt.py line 206
    (``return 0`` -> ``return 1``)."""
    dist = _nint_distances([(0, 0), (4, 0), (4, 3)])
    for confirm in (True, False):
        tour = np.array([0, 2, 1], dtype=np.int32)
        assert three_opt(tour, dist, _nearest_lists(dist, 2), confirm) == 0
        assert tour.tolist() == [0, 2, 1]


def test_three_opt_refuses_a_tolerance_move_however_its_gain_is_summed():
    """Six cities on the tour 0 1 2 3 4 5, every distance 10 but the tour's edges (0.9, 0.5,
    0.3, 0, 0.5, 0.5) and two chords, d(1, 4) = 0 and d(3, 0) = 0.899999999. Every move adds an
    edge of 10 except the 2-opt move 0-1, 3-4 -> 1-4, 3-0, whose gain is 1e-9 exactly in
    decimal arithmetic: no more than the tolerance, so no move is made. Reached as a 3-opt move
    that removes and adds back 2-3 (t6 == t4), the same move's gain sums to more than 1e-9 in
    floating point. Kills three_opt.py line 164 (``t6 == t4 or t6 == t1`` -> ``and``)."""
    from decimal import Decimal

    chords = {(1, 4): "0", (0, 3): "0.899999999"}
    tour_edges = {(0, 1): "0.9", (1, 2): "0.5", (2, 3): "0.3", (3, 4): "0", (4, 5): "0.5",
                  (0, 5): "0.5"}  # fmt: skip
    edges = tour_edges | chords
    assert Decimal(edges[0, 1]) + Decimal(edges[3, 4]) - sum(map(Decimal, chords.values())) \
        == Decimal("1e-9")  # fmt: skip
    dist = np.full((6, 6), 10.0)
    np.fill_diagonal(dist, 0.0)
    for (a, b), d in edges.items():
        dist[a, b] = dist[b, a] = float(d)
    tour = np.arange(6, dtype=np.int32)
    assert three_opt(tour, dist, _nearest_lists(dist, 5)) == 0
    assert tour.tolist() == list(range(6))


_ACOTSP_RULE_POINTS = [[173, 52], [159, 94], [129, 152], [179, 121], [127, 86], [10, 38], [23, 156], [21, 37], [45, 144], [62, 99], [136, 110], [96, 76], [188, 40], [158, 33], [95, 128], [58, 55], [34, 2], [52, 38], [130, 184], [5, 142], [80, 116], [192, 80], [23, 163], [177, 52], [116, 126], [25, 2], [4, 129], [123, 194]]  # fmt: skip
_ACOTSP_RULE_START = [16, 19, 9, 17, 4, 23, 1, 26, 2, 5, 7, 15, 24, 12, 27, 22, 8, 0, 6, 25, 13, 14, 3, 21, 20, 10, 18, 11]  # fmt: skip


def test_three_opt_without_confirm_stops_when_every_bit_is_set():
    """ACOTSP's rule (``confirm`` off): a city whose search found nothing is skipped until one
    of its tour edges changes, and the search ends once every bit is set, which can leave a
    move of the neighbourhood unfound: here (28 cities, lists of 2, found by a search over
    random instances) it does, and ``confirm`` finds it (both checked by trying every move).
    Kills three_opt.py line 246 (``dlb[c1] = True`` -> ``False``: every city searched again
    on every pass, which is ``confirm``)."""
    dist = _nint_distances(_ACOTSP_RULE_POINTS)
    nn = _nearest_lists(dist, 2)
    acotsp, confirmed = (np.array(_ACOTSP_RULE_START, dtype=np.int32) for _ in range(2))
    three_opt(acotsp, dist, nn, False)
    three_opt(confirmed, dist, nn, True)
    assert _sequential_moves_left(acotsp, dist, nn)
    assert not _sequential_moves_left(confirmed, dist, nn)
