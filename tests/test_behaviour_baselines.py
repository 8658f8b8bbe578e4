"""The classic family's formulas pinned by behaviour, independently of recorded hashes.

AS, EAS, ASrank, MMAS, ACS and BWAS as ``../shared/reference/ACO_VARIANTS.md`` (section 2)
and the PFACO paper's eq. (1)-(4) state them, and the plugins' documented grid choices.
Every expected value is computed here, by hand or by a few lines written from those texts:
moves, lengths, turns and edge indices come from ``tests/oracle.py`` (no acokit code) or
from the slot convention ``slot k = DIRS[k]``; no acokit function is asked for an expected
value.

Random rules are checked statistically, with fixed seeds: each check's threshold is a
p-value of 1e-4 of an exact binomial or a chi-square test, so a correct implementation run
with a seed drawn at random fails one check with probability 1e-4 (the file's ~20 checks:
about 2e-3 in all). The fixed seeds make every run give the same answer.

Mutants these tests kill (each verified against a copy of the package; see docstrings):
ACS's q0 reversed (sampling.py ``draw < q0`` -> ``>=``) and MMAS's tau_min and tau_max
swapped (mmas.py's clip).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from oracle import step_cost, turns
from scipy import stats

import acokit
from acokit import sampling
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem
from acokit.testing import TRAP_MAP

SQRT2 = math.sqrt(2.0)
#: The grid's slot convention (GridProblem: "slot k is the move DIRS[k]", y grows down).
DIRS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))
#: Significance of every statistical check (the false-failure probability of each).
ALPHA = 1e-4
OPEN3 = "...\n...\n..."
CORRIDOR = "...\n@@."  # the only route from (0,0) to (2,1): right, right, down (L 3, 1 turn)


def free_of(text: str) -> list[list[bool]]:
    return [[c == "." for c in row] for row in text.splitlines()]


def problem_of(text: str, start, goal) -> GridProblem:
    return GridProblem(Grid.from_ascii(text), start, goal)


def trap() -> GridProblem:
    return problem_of(TRAP_MAP, (0, 0), (11, 9))


def colony_of(variant, problem, ants=1, iterations=1, seed=0, params=None) -> Colony:
    v = acokit.resolve_variant(variant, params)
    colony = Colony.build(problem, v, ants, iterations, seed)
    colony.initialize()
    return colony


def node(q, width: int) -> int:
    return q[1] * width + q[0]


def point(n: int, width: int) -> tuple[int, int]:
    return (int(n) % width, int(n) // width)


def edge(a, b, width: int) -> int:
    """Flat index into tau (node * 8 + slot) of the move a -> b."""
    return node(a, width) * 8 + DIRS.index((b[0] - a[0], b[1] - a[1]))


def edges(points, width: int) -> list[int]:
    return [edge(a, b, width) for a, b in zip(points[:-1], points[1:], strict=True)]


def length_and_turns(points) -> tuple[float, int]:
    length = sum(SQRT2 if a[0] != b[0] and a[1] != b[1] else 1.0
                 for a, b in zip(points[:-1], points[1:], strict=True))  # fmt: skip
    return length, turns(points)


def ranked_walks(walks, width):
    """(points, length, turns) of each successful walk, best first (shorter, then fewer
    turns, then lower ant index)."""
    rows = []
    for k in np.flatnonzero(walks.success):
        points = [point(n, width) for n in walks.routes[k, : walks.sizes[k]]]
        length, n_turns = length_and_turns(points)
        rows.append(((round(length, 9), n_turns, int(k)), points, length, n_turns))
    rows.sort(key=lambda r: r[0])
    return [(points, length, n_turns) for _, points, length, n_turns in rows]


class BestSoFar:
    """The best-so-far solution, kept by hand: a later solution replaces it only when it is
    shorter (by more than 1e-9) or as long with fewer turns."""

    def __init__(self) -> None:
        self.best = None  # (points, length, turns)

    def update(self, candidate) -> bool:
        if candidate is None:
            return False
        if self.best is None:
            self.best = candidate
            return True
        _, length, n_turns = candidate
        _, best_length, best_turns = self.best
        if abs(length - best_length) > 1e-9:
            better = length < best_length
        else:
            better = n_turns < best_turns
        if better:
            self.best = candidate
        return better


def legal_moves(free) -> dict:
    """Every free cell's legal targets under the strict corner rule."""
    out = {}
    for y, row in enumerate(free):
        for x, ok in enumerate(row):
            if ok:
                out[(x, y)] = [(x + dx, y + dy) for dx, dy in DIRS
                               if step_cost(free, (x, y), (x + dx, y + dy), "strict")]  # fmt: skip
    return out


def exists_mask(free) -> np.ndarray:
    """(N * 8,) True where a move exists."""
    width, height = len(free[0]), len(free)
    mask = np.zeros(width * height * 8, dtype=bool)
    for a, targets in legal_moves(free).items():
        for b in targets:
            mask[edge(a, b, width)] = True
    return mask


# --- evaporation, AS (eq. 1-2) -------------------------------------------------------------


@pytest.mark.parametrize("rho", [0.2, 0.35])
def test_evaporation_multiplies_every_move_by_one_minus_rho(rho):
    colony = colony_of("as", trap(), params={"rho": rho})
    tau = np.random.default_rng(1).uniform(0.1, 5.0, colony.tau.shape)
    colony.tau[...] = tau
    colony.hooks.evaporate(colony)
    assert np.allclose(colony.tau, tau * (1 - rho), rtol=1e-15, atol=0)


def test_ant_system_on_a_forced_route_by_hand():
    """Three ants, one route (L = 3): every edge of it gets (1 - 0.2) * 1 + 3 * 2 / 3 = 2.8,
    every other move 0.8 (uniform tau0 = 1, Q = 2, rho = 0.2)."""
    p = problem_of(CORRIDOR, (0, 0), (2, 1))
    colony = colony_of("as", p, ants=3)
    colony.step()
    expected = np.full(colony.tau.size, 0.8)
    expected[edges([(0, 0), (1, 0), (2, 0), (2, 1)], 3)] = 2.8
    assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-14, atol=0)


def deposits_as(ranked, best, params, ants):
    """AS: every successful walk, weight 1."""
    return [(points, 1.0) for points, _, _ in ranked]


def deposits_eas(ranked, best, params, ants):
    """EAS: every walk, plus e x the best so far (e = M when unset)."""
    e = ants if params.get("e") is None else params["e"]
    return deposits_as(ranked, best, params, ants) + ([(best[0], float(e))] if e else [])


def deposits_asrank(ranked, best, params, ants):
    """ASrank: the best w - 1 walks with weight w - r (rank r = 1..w-1), the best so far w."""
    w = params.get("w", 6)
    return [(points, float(w - r)) for r, (points, _, _) in enumerate(ranked[: w - 1], 1)] + [
        (best[0], float(w))
    ]


@pytest.mark.parametrize(
    ("variant", "params", "rule"),
    [
        ("as", {}, deposits_as),
        ("eas", {}, deposits_eas),
        ("eas", {"e": 2.5}, deposits_eas),
        ("asrank", {}, deposits_asrank),
        ("asrank", {"w": 3}, deposits_asrank),
    ],
)
def test_as_family_pheromone_follows_its_update_rule_over_iterations(variant, params, rule):
    """tau <- (1 - rho) tau + sum over the deposit set of weight * Q / L on each of its moves
    (rho = 0.2, Q = 2), for 5 iterations of 10 ants on the trap map, the deposit set by
    hand: AS every walk; EAS every walk plus e (= M) x the best so far; ASrank the best
    w - 1 walks weighted w - r plus the best so far weighted w (ACO_VARIANTS.md 2.1-2.3).
    Kills a wrong evaporation factor and rank weights ``w - r + 1`` (verified)."""
    p, ants = trap(), 10
    colony = colony_of(variant, p, ants=ants, iterations=5, seed=2, params=params)
    best = BestSoFar()
    for iteration in range(5):
        colony.iteration = iteration
        tau_before = colony.tau.reshape(-1).copy()
        walks = colony.step()
        ranked = ranked_walks(walks, p.width)
        best.update(ranked[0] if ranked else None)
        expected = 0.8 * tau_before
        for points, weight in rule(ranked, best.best, params, ants):
            length, _ = length_and_turns(points)
            for e in edges(points, p.width):
                expected[e] += weight * 2.0 / length
        assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-12, atol=0)


# --- MMAS (ACO_VARIANTS.md 2.4) -------------------------------------------------------------


def mmas_limits(Q, rho, p_best, length, moves, avg):
    """tau_max = Q / (rho L); tau_min = tau_max (1 - p_dec) / ((avg - 1) p_dec), p_dec =
    p_best^(1/n), clamped to tau_max (MMAS eq. 11 as the reference restates it)."""
    tau_max = Q / (rho * length)
    p_dec = p_best ** (1.0 / max(moves, 1))
    if avg <= 1.0:
        return tau_max, tau_max
    return min(tau_max, tau_max * (1 - p_dec) / ((avg - 1) * p_dec)), tau_max


def options_along_by_hand(free, points) -> float:
    """Mean, over the decisions of a route, of the moves to cells not yet on it."""
    moves = legal_moves(free)
    counts = [sum(t not in points[: i + 1] for t in moves[q]) for i, q in enumerate(points[:-1])]
    return sum(counts) / len(counts)


def run_mmas_by_hand(text, start, goal, ants, iterations, seed):
    """Run ``mmas`` (Q = 2, rho = 0.2, p_best = 0.05, u_gb = 25) and check every iteration
    against the rule, by hand:

    * tau0 = Q / (rho L_hat) on every move, L_hat the octile distance start -> goal;
    * one solution deposits Q / L: the iteration-best, the best so far every 25th iteration
      (no restart happens this early);
    * then every existing move is clipped into [tau_min, tau_max], tau_max = Q / (rho L_bs),
      tau_min by MMAS eq. 11 with n = moves of the best route and avg = mean options along
      it (before any success: L_hat, its max(|dx|, |dy|) moves, and the mean number of moves
      per cell minus one).

    Returns the colony, the best so far, which moves were deposited on, how many of the last
    iterations in a row the best route deposited with the limits unchanged, and the limits.
    """
    p, free = problem_of(text, start, goal), free_of(text)
    mask = exists_mask(free)
    dx, dy = abs(goal[0] - start[0]), abs(goal[1] - start[1])
    l_hat = max(dx, dy) + (SQRT2 - 1) * min(dx, dy)
    colony = colony_of("mmas", p, ants=ants, iterations=iterations, seed=seed)
    assert np.allclose(colony.tau, 2.0 / (0.2 * l_hat), rtol=1e-14)
    options = [len(t) for t in legal_moves(free).values()]
    limits = mmas_limits(2.0, 0.2, 0.05, l_hat, max(dx, dy), sum(options) / len(options) - 1)
    best, restart_best = BestSoFar(), BestSoFar()
    deposited = np.zeros(mask.size, dtype=bool)
    streak = 0
    for iteration in range(iterations):
        colony.iteration = iteration
        tau = colony.tau.reshape(-1).copy()
        walks = colony.step()
        ranked = ranked_walks(walks, p.width)
        iteration_best = ranked[0] if ranked else None
        restart_best.update(iteration_best)
        improved = best.update(iteration_best)
        if improved:
            points, length, _ = best.best
            limits = mmas_limits(2.0, 0.2, 0.05, length, len(points) - 1,
                                 options_along_by_hand(free, points))  # fmt: skip
        chosen = restart_best.best if (iteration + 1) % 25 == 0 else iteration_best
        tau *= 0.8
        if chosen is not None:
            tau[edges(chosen[0], p.width)] += 2.0 / chosen[1]
            deposited[edges(chosen[0], p.width)] = True
        tau[mask] = np.clip(tau[mask], *limits)
        assert np.allclose(colony.tau.reshape(-1), tau, rtol=1e-12, atol=0)
        bounds = colony.plugins["mmas-bounds"]
        assert (bounds.tau_min, bounds.tau_max) == pytest.approx(limits, rel=1e-12)
        same = chosen is not None and chosen[0] == best.best[0] and not improved
        streak = streak + 1 if same else 0
    return colony, best.best, mask, deposited, streak, limits


def test_mmas_pheromone_follows_its_rule_on_the_trap_map():
    """30 iterations of 10 ants, every one checked (see ``run_mmas_by_hand``). Kills the
    mutant that swaps tau_min and tau_max in the clip (every move would sit at tau_min;
    verified) and eq. 11 with ``avg`` for ``avg - 1`` (verified)."""
    colony, best, mask, _, _, (tau_min, tau_max) = run_mmas_by_hand(
        TRAP_MAP, (0, 0), (11, 9), ants=10, iterations=30, seed=4
    )
    tau = colony.tau.reshape(-1)[mask]
    assert tau_min < tau_max / 5
    assert (tau >= tau_min * (1 - 1e-12)).all() and (tau <= tau_max * (1 + 1e-12)).all()
    assert np.isclose(tau, tau_min, rtol=1e-12).mean() > 0.5  # most moves at the floor


def test_mmas_reaches_tau_max_on_the_best_route_and_tau_min_elsewhere():
    """A two-row corridor (unique optimum: straight along the top row, L = 5 = L_hat), 60
    iterations of 20 ants, checked by hand every iteration. Each iteration the best route
    deposits, its moves close the gap to tau_max by the factor 1 - rho = 0.8, so after a
    run of j such iterations they are within 0.8^j (tau_max - tau_min) of tau_max; the
    moves no solution ever deposited on sit at tau_min. Kills the swapped-limits mutant
    (verified)."""
    colony, best, mask, deposited, streak, (tau_min, tau_max) = run_mmas_by_hand(
        "......\n......", (0, 0), (5, 0), ants=20, iterations=60, seed=0
    )
    assert best[0] == [(x, 0) for x in range(6)]
    assert tau_max == pytest.approx(2.0 / (0.2 * 5)) and tau_min < tau_max / 2
    tau = colony.tau.reshape(-1)
    assert streak >= 20  # this run: the straight route deposited in the last 20+ iterations
    gap = np.abs(tau[edges(best[0], 6)] - tau_max)
    assert (gap <= 0.8**streak * (tau_max - tau_min) + 1e-12).all()
    never = mask & ~deposited
    assert never.sum() >= 20
    assert np.allclose(tau[never], tau_min, rtol=1e-12, atol=0)


# --- ACS (ACO_VARIANTS.md 2.5) ---------------------------------------------------------------


def test_acs_local_and_global_update_on_a_forced_route_by_hand():
    """One ant on the corridor (L = 3): each move it makes gets tau <- (1 - xi) tau + xi tau0
    (xi = 0.1) during the walk, then the best so far (its route) tau <- (1 - rho) tau + rho
    Q / L (rho = 0.2, Q = 2); no other move changes. tau0 = Q / (n L_hat), L_hat = the
    octile distance 1 + sqrt2, n = 2 moves. Kills a local update towards the edge's own
    value instead of tau0 (verified)."""
    p = problem_of(CORRIDOR, (0, 0), (2, 1))
    colony = colony_of("acs", p)
    tau0 = 2.0 / (2 * (1 + SQRT2))
    assert np.allclose(colony.tau, tau0, rtol=1e-14)
    route = edges([(0, 0), (1, 0), (2, 0), (2, 1)], 3)
    colony.tau.reshape(-1)[route] = [1.0, 2.0, 0.05]  # away from tau0, both ways
    before = colony.tau.reshape(-1).copy()
    colony.step()
    expected = before.copy()
    for e, value in zip(route, [1.0, 2.0, 0.05], strict=True):
        expected[e] = 0.8 * (0.9 * value + 0.1 * tau0) + 0.2 * 2.0 / 3.0
    assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-14, atol=0)


#  .   The cross: from its centre (1, 1) four orthogonal moves (the corners are blocked, so
# ... no diagonal), each into an arm with no way on but the goal (1, 0). With dead ends
#  .   killing, an ant's second route node is its first move, and it makes exactly one.
CROSS = "@.@\n...\n@.@"
CROSS_SLOTS = {0: (2, 1), 2: (1, 2), 4: (0, 1), 6: (1, 0)}  # slot -> arm
CROSS_TAU = {0: 4.0, 2: 3.0, 4: 2.0, 6: 1.0}  # roulette 0.4, 0.3, 0.2, 0.1; greedy slot 0


def first_moves(variant, params, tau_at_centre, ants, seed, text=CROSS, start=(1, 1),
                goal=(1, 0), iteration=0, iterations=1):  # fmt: skip
    """Counts of each first move of ``ants`` walks from ``start`` with the given pheromone."""
    p = problem_of(text, start, goal)
    colony = colony_of(variant, p, ants=ants, iterations=iterations, seed=seed,
                       params={**params, "dead_end": "kill"})  # fmt: skip
    colony.iteration = iteration
    centre = node(start, p.width)
    colony.tau[centre] = 0.0
    for slot, value in tau_at_centre.items():
        colony.tau[centre, slot] = value
    walks = colony.walk()
    assert (walks.sizes >= 2).all()
    moved = [point(n, p.width) for n in walks.routes[:, 1]]
    x, y = start
    return {s: sum(m == (x + DIRS[s][0], y + DIRS[s][1]) for m in moved) for s in tau_at_centre}


@pytest.mark.parametrize("q0", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_acs_exploits_with_probability_q0(q0):
    """ACS's rule in the walk (``pseudo-random-proportional``, local update off so the
    weights stay put): the greedy move with probability q0, else the roulette. With weights
    4, 3, 2, 1 the greedy move is taken with probability q0 + 0.4 (1 - q0) and the others
    with 0.3, 0.2, 0.1 times 1 - q0. 20,000 ants: an exact binomial test of the greedy count
    (the exploitation rate; 0.9 exploits 9 walks in 10, as ACS does) and a chi-square over
    the four moves, each at ALPHA. Kills the mutant ``draw >= q0`` (verified): at q0 = 0.9
    it exploits 10 % of the time (greedy share 0.46 instead of 0.94). At q0 = 0.5 the
    reversal changes nothing: that case checks the rate only."""
    n = 20_000
    counts = first_moves("acs", {"q0": q0, "xi": 0.0}, CROSS_TAU, n, seed=11)
    roulette = {s: w / 10.0 for s, w in CROSS_TAU.items()}
    expected = {s: (1 - q0) * roulette[s] + (q0 if s == 0 else 0.0) for s in CROSS_TAU}
    assert stats.binomtest(counts[0], n, expected[0]).pvalue > ALPHA
    observed = [counts[s] for s in CROSS_TAU]
    assert sum(observed) == n
    assert stats.chisquare(observed, [n * expected[s] for s in CROSS_TAU]).pvalue > ALPHA


def test_acs_with_q0_one_always_exploits_and_with_q0_zero_is_the_roulette():
    assert first_moves("acs", {"q0": 1.0, "xi": 0.0}, CROSS_TAU, 500, seed=1)[0] == 500
    n = 20_000
    counts = first_moves("acs", {"q0": 0.0, "xi": 0.0}, CROSS_TAU, n, seed=2)
    observed = [counts[s] for s in CROSS_TAU]
    assert stats.chisquare(observed, [n * w / 10 for w in CROSS_TAU.values()]).pvalue > ALPHA


@pytest.mark.parametrize(("iteration", "q0"), [(0, 0.2), (9, 0.8)])
def test_adaptive_q0_exploits_with_its_linear_q0_of_the_iteration(iteration, q0):
    """``adaptive-q0`` (NCAACO's stand-in): q0 linear from 0.2 at the first iteration to 0.8
    at the last of 10; its walks exploit at that rate (binomial test at ALPHA, 20,000 ants,
    weights as above: greedy share q0 + 0.4 (1 - q0))."""
    variant = acokit.resolve_variant("as").with_plugin("adaptive-q0")
    n = 20_000
    counts = first_moves(variant, {}, CROSS_TAU, n, seed=13, iteration=iteration, iterations=10)
    assert stats.binomtest(counts[0], n, q0 + 0.4 * (1 - q0)).pvalue > ALPHA


@njit
def _pseudo_random_draws(weights, q0, n, ptrs):
    cum = np.cumsum(weights)
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        out[i] = sampling.pseudo_random(weights, cum, cum[-1], q0, ptrs)
    return out


@pytest.mark.parametrize("q0", [0.1, 0.25, 0.75, 0.9, 0.98])
def test_pseudo_random_step_exploits_with_probability_q0(q0):
    """``acokit.sampling.pseudo_random`` itself, 40,000 draws over weights 1, 0, 2, 5, 2
    (greedy slot 3, roulette share 0.5): slot 3 with probability q0 + 0.5 (1 - q0), never
    slot 1; binomial and chi-square tests at ALPHA. 0.98 is ACS's q0 with local search.
    Kills the mutant ``draw >= q0`` (verified)."""
    weights = np.array([1.0, 0.0, 2.0, 5.0, 2.0])
    n = 40_000
    draws = _pseudo_random_draws(weights, q0, n, sampling.rng_pointers(np.random.default_rng(7)))
    counts = np.bincount(draws, minlength=5)
    assert counts[1] == 0
    share = weights / weights.sum()
    expected = (1 - q0) * share + q0 * (np.arange(5) == 3)
    assert stats.binomtest(int(counts[3]), n, expected[3]).pvalue > ALPHA
    positive = weights > 0
    assert stats.chisquare(counts[positive], n * expected[positive]).pvalue > ALPHA


# --- the random-proportional rule, eq. (3)-(4) ---------------------------------------------


def test_random_proportional_first_move_follows_equation_3():
    """From the centre of an open 3x3 map, 8 moves with pheromone 1..8 (slot order), alpha = 2,
    beta = 3, eta = 1 / d_ij (1 or 1/sqrt2): p_ij = tau^2 eta^3 / sum. 40,000 ants; a
    chi-square at ALPHA. Kills a roulette that picks by ``cum < 0.9 r`` (verified)."""
    tau = {s: float(s + 1) for s in range(8)}
    n = 40_000
    counts = first_moves("as", {"alpha": 2.0, "beta": 3.0}, tau, n, seed=5,
                         text="...\n...\n...", start=(1, 1), goal=(0, 0))  # fmt: skip
    weights = np.array([tau[s] ** 2 * (1.0 if s % 2 == 0 else 1 / SQRT2) ** 3 for s in range(8)])
    expected = n * weights / weights.sum()
    assert stats.chisquare([counts[s] for s in range(8)], expected).pvalue > ALPHA


# --- BWAS (ACO_VARIANTS.md 2.6) --------------------------------------------------------------


def test_bwas_update_over_iterations_by_hand():
    """Restart and mutation off: tau <- 0.8 tau, the best so far lays Q / L_bs, then every
    move of the iteration's worst walk that is not on the best-so-far route evaporates once
    more (x 0.8). Four iterations of 10 ants on the trap map. Kills a BWAS without the
    worst ant's extra evaporation (verified)."""
    p = trap()
    colony = colony_of("bwas", p, ants=10, iterations=4, seed=6,
                       params={"restart_distance": 0.0, "mutation_rate": 0.0})  # fmt: skip
    best = BestSoFar()
    for iteration in range(4):
        colony.iteration = iteration
        expected = 0.8 * colony.tau.reshape(-1)
        walks = colony.step()
        ranked = ranked_walks(walks, p.width)
        best.update(ranked[0])
        best_points, best_length, _ = best.best
        on_best = set(edges(best_points, p.width))
        expected[list(on_best)] += 2.0 / best_length
        off_best = set(edges(ranked[-1][0], p.width)) - on_best
        assert off_best or iteration > 0
        expected[list(off_best)] *= 0.8
        assert np.allclose(colony.tau.reshape(-1), expected, rtol=1e-12, atol=0)


# --- heuristics and initial pheromone -----------------------------------------------------


def test_heuristics_by_hand():
    """edge-heuristic: eta = 1 / d_ij (eq. 4): 1 orthogonal, 1/sqrt2 diagonal, 0 where no
    move; goal-heuristic: eta = 1 / Euc(j, T), 100 for the move into T."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    eta = colony_of("as", p).eta.reshape(-1)
    assert eta[edge((0, 0), (1, 0), 3)] == 1.0
    assert eta[edge((0, 0), (1, 1), 3)] == pytest.approx(1 / SQRT2, rel=1e-15)
    assert eta[node((0, 0), 3) * 8 + DIRS.index((-1, 0))] == 0.0  # off the map
    eta = colony_of("ihmaco", p).eta.reshape(-1)
    assert eta[edge((0, 0), (1, 0), 3)] == pytest.approx(1 / math.sqrt(5), rel=1e-15)
    assert eta[edge((0, 0), (1, 1), 3)] == pytest.approx(1 / SQRT2, rel=1e-15)
    assert eta[edge((1, 1), (2, 2), 3)] == 100.0
    assert eta[edge((2, 2), (1, 1), 3)] == pytest.approx(1 / SQRT2, rel=1e-15)


def test_initial_pheromone_constants_by_hand():
    """uniform-init: 1 everywhere; length-estimate-init on the trap map (L_hat = octile
    distance 11 + 9 (sqrt2 - 1) = 14.7279): Q / (rho L_hat) (AS, MMAS; ``mmas-classic``
    Q = 1, rho = 0.02) and Q / (n L_hat) with n = 11 moves (ACS, BWAS)."""
    l_hat = 11 + 9 * (SQRT2 - 1)
    assert l_hat == pytest.approx(14.727922061357855)
    assert np.all(colony_of("as", trap()).tau == 1.0)
    assert np.allclose(colony_of("mmas", trap()).tau, 2 / (0.2 * l_hat), rtol=1e-14)
    assert np.allclose(colony_of("mmas-classic", trap()).tau, 1 / (0.02 * l_hat), rtol=1e-14)
    assert np.allclose(colony_of("acs", trap()).tau, 2 / (11 * l_hat), rtol=1e-14)
    assert np.allclose(colony_of("bwas-classic", trap()).tau, 1 / (11 * l_hat), rtol=1e-14)


def test_fig3_initialisations_by_hand():
    """The initial-pheromone comparators on the open 3x3 map, S = (0,0), T = (2,2), with the
    start-goal ratio r(x) = Euc(S,T) / (Euc(S,x) + Euc(x,T)) worked out by hand:
    r(0,0) = r(1,1) = 1, r(1,0) = 2 sqrt2 / (1 + sqrt5), r(1,2) = 2 sqrt2 / (sqrt5 + 1).

    inverse-distance-init tau0 / max(d(j,T), 0.5); msaaco-init tau0 r(i) (``head``: r(j));
    ncaaco-init tau0 r(j)^2; ihmaco-init a (r(i) + r(j)) tau0 with a = 1 when d(j,T) < d(i,T),
    else 0.5 (ACO_VARIANTS.md 3.3 and 4)."""
    p = problem_of(OPEN3, (0, 0), (2, 2))
    rest = ["edge-heuristic", "random-proportional", "evaporation", "all-ants", "inverse-length"]

    def tau(init, **params):
        return colony_of([(init, params), *rest], p).tau.reshape(-1)

    r10 = 2 * SQRT2 / (1 + math.sqrt(5))
    e = {name: edge(a, b, 3) for name, (a, b) in {
        "S->(1,0)": ((0, 0), (1, 0)), "(1,0)->S": ((1, 0), (0, 0)),
        "(2,1)->T": ((2, 1), (2, 2)), "(1,2)->(2,1)": ((1, 2), (2, 1)),
    }.items()}  # fmt: skip
    inverse = tau("inverse-distance-init", tau0=3.0)
    assert inverse[e["S->(1,0)"]] == pytest.approx(3 / math.sqrt(5), rel=1e-12)
    assert inverse[e["(2,1)->T"]] == pytest.approx(3 / 0.5, rel=1e-12)
    tail = tau("msaaco-init", tau0=2.0)
    assert tail[e["S->(1,0)"]] == pytest.approx(2.0, rel=1e-12)
    assert tail[e["(1,0)->S"]] == pytest.approx(2 * r10, rel=1e-12)
    head = tau("msaaco-init", tau0=2.0, mapping="head")
    assert head[e["S->(1,0)"]] == pytest.approx(2 * r10, rel=1e-12)
    assert head[e["(1,0)->S"]] == pytest.approx(2.0, rel=1e-12)
    focused = tau("ncaaco-init")
    assert focused[e["S->(1,0)"]] == pytest.approx(r10**2, rel=1e-12)
    assert focused[e["(2,1)->T"]] == pytest.approx(1.0, rel=1e-12)
    directional = tau("ihmaco-init", tau0=1.5)
    assert directional[e["S->(1,0)"]] == pytest.approx(1.5 * (1 + r10), rel=1e-12)
    assert directional[e["(1,0)->S"]] == pytest.approx(1.5 * 0.5 * (r10 + 1), rel=1e-12)
    assert directional[e["(1,2)->(2,1)"]] == pytest.approx(1.5 * 0.5 * 2 * r10, rel=1e-12)
    assert np.array_equal(tau("iaco-sfla-init", tau0=1.5), directional)
