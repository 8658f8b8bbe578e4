"""The baselines of issue #3: conformance of every new plugin, each variant's invariants,
and every variant through the CLI."""

from __future__ import annotations

import json
import math
from typing import ClassVar

import attrs
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import acokit
from acokit.cli import cli
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem, astar
from acokit.kernels import combine_factors
from acokit.testing import TRAP_MAP, PluginConformance
from acokit_plugins.acs import ACSGlobalUpdate
from acokit_plugins.baselines import VARIANTS
from acokit_plugins.bwas import BestWorst
from acokit_plugins.dead_end_penalty import DeadEndPenalty, dead_end_moves
from acokit_plugins.elitist import Elitist
from acokit_plugins.estimates import LengthEstimateInit, greedy_walk_length, length_estimate
from acokit_plugins.ihmaco import (
    IhmacoDirection,
    IhmacoEvaporation,
    IhmacoFitness,
    IhmacoTransition,
    IhmacoTurn,
    ihmaco_q0,
)
from acokit_plugins.mmas import (
    MMASBounds,
    MMASDeposit,
    branching_factor,
    options_along,
    tau_min_of,
)
from acokit_plugins.pseudo_random import AdaptiveQ0, PseudoRandomProportional, linear_q0
from acokit_plugins.rank_based import RankBased

NAMES = [v["name"] for v in VARIANTS]
TRAP = Grid.from_ascii(TRAP_MAP)


def trap_problem() -> GridProblem:
    return GridProblem(TRAP, (0, 0), (11, 9))


def colony_of(variant, ants=8, iterations=6, seed=0, params=None, problem=None) -> Colony:
    v = acokit.resolve_variant(variant, params)
    colony = Colony.build(problem or trap_problem(), v, ants, iterations, seed)
    colony.initialize()
    return colony


def existing(colony) -> np.ndarray:
    return colony.problem.neighbors >= 0


# --- conformance: every new plugin of issue #3 ------------------------------------------


class TestLengthEstimateInit(PluginConformance):
    plugin_class = LengthEstimateInit
    base_variant = "as"


class TestLengthEstimateInitN(PluginConformance):
    plugin_class = LengthEstimateInit
    base_variant = "as"
    params: ClassVar[dict] = {"form": "n"}


class TestPseudoRandomProportional(PluginConformance):
    plugin_class = PseudoRandomProportional
    base_variant = "as"


class TestAdaptiveQ0(PluginConformance):
    plugin_class = AdaptiveQ0
    base_variant = "as"


class TestACSGlobalUpdate(PluginConformance):
    plugin_class = ACSGlobalUpdate
    base_variant = "as"


class TestElitist(PluginConformance):
    plugin_class = Elitist
    base_variant = "as"


class TestRankBased(PluginConformance):
    plugin_class = RankBased
    base_variant = "as"


class TestMMASDeposit(PluginConformance):
    plugin_class = MMASDeposit
    base_variant = "as"


class TestMMASBounds(PluginConformance):
    plugin_class = MMASBounds
    base_variant = "as"


class TestMMASBoundsSmoothing(PluginConformance):
    plugin_class = MMASBounds
    base_variant = "mmas"
    params: ClassVar[dict] = {
        "restart": "smooth",
        "check_every": 1,
        "stagnation": 0,
        "branching_limit": 1e9,
    }


class TestBestWorst(PluginConformance):
    plugin_class = BestWorst
    base_variant = "as"
    params: ClassVar[dict] = {"mutate_before_restart": True}


class TestIhmacoTransition(PluginConformance):
    plugin_class = IhmacoTransition
    base_variant = "as"


class TestIhmacoDirection(PluginConformance):
    plugin_class = IhmacoDirection
    base_variant = "as"


class TestIhmacoTurn(PluginConformance):
    plugin_class = IhmacoTurn
    base_variant = "as"


class TestIhmacoFitness(PluginConformance):
    plugin_class = IhmacoFitness
    base_variant = "as"


class TestIhmacoEvaporation(PluginConformance):
    plugin_class = IhmacoEvaporation
    base_variant = "as"


class TestDeadEndPenalty(PluginConformance):
    plugin_class = DeadEndPenalty
    base_variant = "ncaaco"


# --- estimates ----------------------------------------------------------------------------


def test_grid_length_estimate_is_the_octile_distance_and_never_above_the_optimum():
    p = trap_problem()
    length, moves = length_estimate(p)
    assert length == pytest.approx(11 + (math.sqrt(2) - 1) * 9)
    assert moves == 11
    assert length <= astar(p)[0] + 1e-9


def test_greedy_walk_length_on_a_complete_graph_is_the_nearest_neighbour_tour_path():
    # 4 cities on a line at 0, 1, 3, 6: from city 0 the greedy walk goes 0-1-3-6.
    x = np.array([0.0, 1.0, 3.0, 6.0])
    neighbors = np.array([[j for j in range(4) if j != i] for i in range(4)], dtype=np.int32)
    costs = np.abs(x[neighbors] - x[:, None])
    assert greedy_walk_length(neighbors, costs) == (6.0, 4)


def test_length_estimate_init_forms():
    colony = colony_of([("length-estimate-init", {"Q": 2.0, "rho": 0.2}), *BASE_AS])
    length, moves = length_estimate(colony.problem)
    assert np.allclose(colony.tau, 2.0 / (0.2 * length))
    colony = colony_of([("length-estimate-init", {"Q": 2.0, "form": "n"}), *BASE_AS])
    assert np.allclose(colony.tau, 2.0 / (moves * length))


BASE_AS = ["edge-heuristic", "random-proportional", "evaporation", "all-ants", "inverse-length"]


# --- MMAS -----------------------------------------------------------------------------------


def check_mmas_bounds(colony, walks):
    bounds = colony.plugins["mmas-bounds"]
    tau = colony.tau[existing(colony)]
    assert bounds.tau_min <= bounds.tau_max
    assert tau.min() >= bounds.tau_min * (1 - 1e-12)
    assert tau.max() <= bounds.tau_max * (1 + 1e-12)
    if colony.best is not None:
        assert bounds.tau_max == pytest.approx(bounds.Q / (bounds.rho * colony.best.length))


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**16), name=st.sampled_from(["mmas", "mmas-classic"]))
def test_mmas_pheromone_stays_within_its_bounds_after_every_iteration(seed, name):
    result = acokit.run(trap_problem(), name, 8, 8, seed=seed, on_iteration=check_mmas_bounds)
    assert result.iterations_run == 8


def test_mmas_bounds_hold_with_ltos_and_ratio_limits():
    variant = acokit.catalogue().get_variant("mmas").with_plugin("ltos")
    variant = variant.with_params({"mmas-bounds.tau_min_ratio": 0.01})
    acokit.run(trap_problem(), variant, 8, 6, seed=2, on_iteration=check_mmas_bounds)


def test_tau_min_follows_mmas_equation_11():
    p_dec = 0.05 ** (1 / 20)
    assert tau_min_of(1.0, 0.05, 20, 4.0) == pytest.approx((1 - p_dec) / (3.0 * p_dec))
    assert tau_min_of(1.0, 0.05, 20, 1.0) == 1.0  # one option per decision: no spread
    assert tau_min_of(1.0, 0.999, 1, 1.5) < 1.0


def test_options_along_counts_moves_off_the_route_so_far():
    p = GridProblem(Grid.from_ascii("...\n...\n..."), (0, 0), (2, 0))
    route = np.array([p.node((0, 0)), p.node((1, 0)), p.node((2, 0))])
    # (0,0) has 3 moves, none on the route yet; (1,0) has 5, one of them back to (0,0).
    assert options_along(p.neighbors, route) == pytest.approx((3 + 4) / 2)


def test_branching_factor_is_one_when_each_reinforced_node_has_one_dominant_move():
    ok = np.ones((3, 4), dtype=bool)
    tau = np.ones((3, 4))
    assert branching_factor(tau, ok, 0.05) == math.inf
    tau[0, 1] = tau[2, 3] = 10.0
    assert branching_factor(tau, ok, 0.05) == 1.0


def test_a_converged_tour_has_branching_factor_one_as_in_acotsp():
    """Symmetric pheromone on a tour: two dominant edges per city, counted per pair (ACOTSP
    divides by 2n), so MMAS's stagnation limit 1.00001 can fire on a converged TSP colony."""
    n = 6
    tour = np.arange(n)
    tau = np.ones((n, n - 1))  # slot s of city i: city (i + s + 1) % n
    for i in range(n):
        for j in (tour[(i + 1) % n], tour[(i - 1) % n]):
            tau[i, (j - i - 1) % n] = 10.0
    ok = np.ones_like(tau, dtype=bool)
    assert branching_factor(tau, ok, 0.05) == 2.0
    assert branching_factor(tau, ok, 0.05, per_node=2) == 1.0


def test_mmas_restarts_a_stagnated_tsp_colony():
    from pathlib import Path

    from acokit.tsp import TSPProblem

    problem = TSPProblem(Path(__file__).parent / "data" / "tsplib" / "eil51.tsp")
    params = {"mmas-bounds.check_every": 10, "mmas-bounds.stagnation": 20}
    variant = acokit.catalogue().get_variant("mmas-2opt").with_params(params)
    colony = Colony.build(problem, variant, ants=10, iterations=120, seed=1)
    colony.run()
    assert colony.plugins["mmas-bounds"].restarts  # none fired while a tour counted 2 per city


@pytest.mark.parametrize("mode", ["reinit", "smooth"])
def test_mmas_restart_resets_or_smooths_towards_tau_max(mode):
    params: ClassVar[dict] = {"mmas-bounds.restart": mode, "mmas-bounds.delta": 0.5}
    colony = colony_of("mmas", params=params)
    colony.step()
    bounds = colony.plugins["mmas-bounds"]
    before = colony.tau[existing(colony)].copy()
    bounds.restart_trails(colony)
    after = colony.tau[existing(colony)]
    expected = bounds.tau_max if mode == "reinit" else before + 0.5 * (bounds.tau_max - before)
    assert np.allclose(after, expected)
    assert bounds.restarts == [colony.iteration]


def test_mmas_restarts_fire_on_stagnation_with_exposed_thresholds():
    params: ClassVar[dict] = {"check_every": 1, "stagnation": 0, "branching_limit": 1e9}
    seen = []
    acokit.run(trap_problem(), "mmas", 6, 12, seed=0, params=params,
               on_iteration=lambda c, w: seen.append(list(c.plugins["mmas-bounds"].restarts)))  # fmt: skip
    assert seen[-1], "no restart although every threshold allows one"
    default = acokit.run(trap_problem(), "mmas", 6, 12, seed=0)
    assert default.success  # the paper's budgets never reach ACOTSP's thresholds


def test_mmas_deposit_is_iteration_best_except_every_u_gb_th_iteration():
    chosen = []

    def record(colony, walks):
        selection = colony.hooks.deposit_selection(colony, walks).pairs(walks)
        assert len(selection) == 1 and selection[0][1] == 1.0
        chosen.append((colony.iteration, selection[0][0], colony.iteration_best, colony.best))

    acokit.run(trap_problem(), "mmas", 6, 8, seed=1, params={"u_gb": 2}, on_iteration=record)
    for iteration, solution, iteration_best, best in chosen:
        assert solution is (best if (iteration + 1) % 2 == 0 else iteration_best)


# --- ACS --------------------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [5.0, 0.2])
def test_acs_local_update_moves_pheromone_toward_tau0(scale):
    colony = colony_of("acs")
    rule = colony.hooks.construction(colony)
    tau0 = rule.params["tau0_local"]
    assert tau0 == pytest.approx(colony.tau[existing(colony)].mean()) and rule.params["xi"] == 0.1
    colony.tau[existing(colony)] = scale * tau0
    before = colony.tau.copy()
    walks = colony.walk()
    changed = colony.tau != before
    assert changed.any()
    assert (np.abs(colony.tau - tau0) < np.abs(before - tau0))[changed].all()
    assert (np.sign(colony.tau - tau0) == np.sign(before - tau0))[changed].all()
    for k in np.flatnonzero(walks.success):
        assert changed.reshape(-1)[colony.problem.edges_of(walks.routes[k, : walks.sizes[k]])].all()


def test_acs_global_update_touches_only_the_best_so_far_edges():
    colony = colony_of("acs", params={"xi": 0.0})
    for _ in range(3):
        before = colony.tau.copy()
        colony.step()
        colony.iteration += 1
        best_edges = colony.problem.edges_of(colony.best.route)
        changed = np.flatnonzero((colony.tau != before).reshape(-1))
        assert set(changed) <= set(best_edges)
        expected = 0.8 * before.reshape(-1)[best_edges] + 0.2 * 2.0 / colony.best.length
        assert np.allclose(colony.tau.reshape(-1)[best_edges], expected)


# --- rank-based and elitist weights ---------------------------------------------------------


@pytest.mark.parametrize("w", [6, 3, 1])
def test_rank_weights_are_w_minus_r_plus_w_for_the_best_so_far(w):
    colony = colony_of("asrank", ants=10, params={"w": w})
    walks = colony.step()
    selection = colony.hooks.deposit_selection(colony, walks).pairs(walks)
    weights = [weight for _, weight in selection]
    assert walks.success.sum() >= w - 1
    assert weights == [float(w - r) for r in range(1, w)] + [float(w)]
    assert sum(weights) == w * (w + 1) / 2
    ranked = [walks.solution(k) for k in walks.ranked()[: w - 1]]
    assert [s.length for s, _ in selection[:-1]] == [s.length for s in ranked]
    assert selection[-1][0] is colony.best


@pytest.mark.parametrize("e", [None, 2.5, 0.0])
def test_elitist_weights_sum_to_successes_plus_e(e):
    colony = colony_of("eas", ants=7, params={"e": e})
    walks = colony.step()
    selection = colony.hooks.deposit_selection(colony, walks).pairs(walks)
    e_value = 7.0 if e is None else e
    assert sum(w for _, w in selection) == pytest.approx(walks.success.sum() + e_value)
    if e_value:
        assert selection[-1] == (colony.best, e_value)


# --- BWAS -------------------------------------------------------------------------------------


def test_bwas_worst_edges_off_the_best_path_evaporate_twice():
    params: ClassVar[dict] = {"restart_distance": 0.0, "mutation_rate": 0.0}
    colony = colony_of("bwas", ants=10, params=params)
    before = colony.tau.copy().reshape(-1)
    walks = colony.step()
    p, best = colony.problem, colony.best
    worst = walks.solution(walks.ranked()[-1]).route
    expected = 0.8 * before
    expected[p.edges_of(best.route)] += 2.0 / best.length
    off_best = np.setdiff1d(p.edges_of(worst), p.edges_of(best.route))
    assert off_best.size > 0
    expected[off_best] *= 0.8
    assert np.allclose(colony.tau.reshape(-1), expected)


def test_bwas_restart_returns_every_move_to_its_initial_pheromone():
    # One ant: its walk is both the best and the worst, 0 % apart, so BWAS restarts.
    colony = colony_of("bwas", ants=1, params={"restart_distance": 0.05})
    initial = colony.tau.copy()
    colony.step()
    assert colony.best is not None
    assert np.array_equal(colony.tau, initial)
    assert colony.plugins["best-worst"].restarts == [0]


def test_bwas_mutation_changes_random_moves_and_stays_positive():
    params: ClassVar[dict] = {"restart_distance": 0.0, "mutate_before_restart": True}
    a = acokit.run(trap_problem(), "bwas", 8, 4, seed=5, params=params)
    b = acokit.run(trap_problem(), "bwas", 8, 4, seed=5, params=params)
    plain = acokit.run(trap_problem(), "bwas", 8, 4, seed=5, params={"restart_distance": 0.0})
    assert np.array_equal(a.pheromone, b.pheromone)
    assert not np.array_equal(a.pheromone, plain.pheromone)
    assert (a.pheromone[trap_problem().neighbors >= 0] > 0).all()


# --- IHMACO -----------------------------------------------------------------------------------


def test_ihmaco_q0_schedule_is_u_shaped_over_the_run():
    assert ihmaco_q0(1, 30, 0.1, 2.0, 0.45) == pytest.approx(0.1 + 2 * 12.5**2 / 900)
    values = [ihmaco_q0(t, 30, 0.1, 2.0, 0.45) for t in range(1, 31)]
    assert min(values) == pytest.approx(ihmaco_q0(13, 30, 0.1, 2.0, 0.45))
    assert values[0] > values[12] < values[-1]


def rps_q0s(q0, eps, outcomes):
    """RPS's loop, written out: q0 before each ant, from (arrived, length, turns) per ant."""
    m, cnt, out, best = len(outcomes), 0, [], (np.inf, np.inf)
    for arrived, length, turns in outcomes:
        if cnt > 0.5 * m:
            q0 = eps * q0
        out.append(q0)
        if arrived and (round(length, 9), turns) < best:
            best = (round(length, 9), turns)
        else:
            cnt += 1
    return out


@pytest.mark.parametrize("python", [False, True])
def test_ihmaco_transition_shrinks_q0_per_ant_as_rps(python):
    colony = colony_of("ihmaco", ants=12, iterations=10, seed=4)
    if python:  # the same steps on the plain-Python path
        compiled = colony.hooks.construction
        colony.hooks.construction = lambda c: attrs.evolve(
            compiled(c), steps=compiled(c).steps.replace(python=True)
        )
    for iteration in range(3):
        colony.iteration = iteration
        walks = colony.walk()
        state = walks.ant_state["ihmaco-transition"]
        lengths, turns = (np.asarray(x, dtype=float) for x in measure(colony.problem, walks))
        outcomes = list(zip(walks.success, lengths, turns, strict=True))
        expected = rps_q0s(ihmaco_q0(iteration + 1, 10, 0.1, 2.0, 0.45), 0.1, outcomes)
        assert state.q0 == pytest.approx(expected, rel=1e-12)
        assert np.array_equal(state.arrived, walks.success.astype(float))


def measure(problem, walks):
    """Length and turns of each walk by hand (the engine's measure is not the oracle)."""
    lengths, turns = [], []
    for k in range(walks.routes.shape[0]):
        xy = problem.xy(walks.routes[k, : walks.sizes[k]])
        d = np.diff(xy, axis=0)
        lengths.append(float(np.sum(np.where(np.abs(d).sum(axis=1) == 2, np.sqrt(2.0), 1.0))))
        turns.append(int((np.any(d[1:] != d[:-1], axis=1)).sum()))
    return lengths, turns


def test_ihmaco_direction_and_turn_factors():
    colony = colony_of("ihmaco")  # start (0, 0), goal (11, 9): heading (1, 1) = slot 1
    factors = colony.hooks.transition_factors(colony)
    edge, turn = combine_factors(factors, colony.problem.n_nodes, 8)
    assert np.allclose(edge[0], np.array([4, 5, 4, 3, 2, 1, 2, 3]) / 15)
    assert np.allclose(np.diag(turn[:8]), 2.0) and np.allclose(turn[8], 2.0)
    assert np.allclose(turn[:8][~np.eye(8, dtype=bool)], 1.0)


def test_ihmaco_fitness_and_growing_evaporation():
    colony = colony_of("ihmaco-classic", iterations=30)
    amounts = colony.hooks.deposit_amount(colony, np.array([10.0, 8.0]), np.array([2, 0]))
    assert np.allclose(amounts, [2.5 / (5 + 2), 2.5 / 4])
    evaporation = colony.plugins["ihmaco-evaporation"]
    colony.iteration = 29
    assert evaporation.rate(colony) == pytest.approx(0.2 * 1.2)
    before = colony.tau.copy()
    colony.hooks.evaporate(colony)
    assert np.allclose(colony.tau, before * (1 - 0.24))


# --- adaptive q0 and the dead-end penalty ----------------------------------------------------


def test_adaptive_q0_goes_linearly_from_start_to_end():
    assert linear_q0(0.2, 0.8, 0, 10) == 0.2
    assert linear_q0(0.2, 0.8, 9, 10) == pytest.approx(0.8)
    assert linear_q0(0.2, 0.8, 0, 1) == 0.2


POCKET = "..@\n.@@\n.@."


def test_dead_end_penalty_lowers_the_move_into_the_dead_end_only():
    p = GridProblem(Grid.from_ascii(POCKET), (0, 0), (1, 0))
    colony = colony_of("ncaaco", problem=p)
    route = np.array([p.node((0, 0)), p.node((0, 1)), p.node((0, 2))], dtype=np.int32)
    walks = acokit.Walks(
        routes=np.array([route, [p.node((0, 0)), p.node((1, 0)), -1]], dtype=np.int32),
        sizes=np.array([3, 2], dtype=np.int32),
        success=np.array([False, True]),
    )
    before = colony.tau.copy()
    colony.plugins["dead-end-penalty"].acokit_after_deposit(colony, walks)
    into_dead_end = p.edges_of(route[1:])
    expected = before.reshape(-1).copy()
    expected[into_dead_end] *= 0.5
    assert np.array_equal(colony.tau.reshape(-1), expected)


# --- every variant: registered, documented, runs through the CLI -----------------------------


def test_every_variant_says_which_settings_it_runs():
    reg = acokit.catalogue()
    for name in NAMES:
        v = reg.get_variant(name)
        assert v.source
        if name.endswith("-classic"):
            assert "own" in v.description
        else:
            assert "paper" in v.description
    assert reg.get_variant("ncaaco").approximation
    assert not any(reg.get_variant(n).approximation for n in NAMES if n != "ncaaco")


def test_variants_verbose_lists_plugins_and_marks_the_approximation():
    out = CliRunner().invoke(cli, ["variants", "--verbose"])
    assert out.exit_code == 0, out.output
    for name in NAMES:
        assert f"\n{name} " in f"\n{out.output}"
    line = next(x for x in out.output.splitlines() if x.startswith("ncaaco "))
    assert line.endswith("[approximation]")
    assert "    mmas-bounds(Q=2.0, rho=0.2, p_best=0.05" in out.output


@pytest.mark.parametrize("name", NAMES)
def test_every_variant_runs_via_acokit_solve(name, tmp_path):
    map_file = tmp_path / "trap.txt"
    map_file.write_text(TRAP_MAP + "\n")
    args = ["solve", str(map_file), "--start", "0,0", "--goal", "11,9", "--variant", name,
            "--ants", "8", "--iterations", "4", "--json"]  # fmt: skip
    out = CliRunner().invoke(cli, args)
    assert out.exit_code == 0, out.output
    result = json.loads(out.output)
    assert result["success"], result["reason"]
    p = trap_problem()
    route = np.array([p.node(tuple(xy)) for xy in result["path"]])
    assert p.is_legal(route)
    assert result["length"] >= result["optimum"] - 1e-9
    assert result["length"] == pytest.approx(p.route_length(route))


def dead_ends_by_loop(problem, walks) -> list[int]:
    """The definition of a dead-end walk, spelt out one walk at a time."""
    moves = []
    for k in np.flatnonzero(~walks.success & (walks.sizes >= 2)):
        route = walks.routes[k, : walks.sizes[k]]
        targets = problem.neighbors[route[-1]]
        if np.isin(targets[targets >= 0], route).all():
            moves.extend(problem.edges_of(route[-2:]).tolist())
    return moves


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**16))
def test_dead_end_moves_are_the_last_moves_of_killed_walks(seed):
    colony = colony_of("ncaaco", ants=12, seed=seed)
    rule = colony.hooks.construction(colony)
    assert rule.params["kill"] == 1.0
    walks = colony.walk()
    found = dead_end_moves(colony.problem, walks)
    assert found.tolist() == dead_ends_by_loop(colony.problem, walks)
    # the kernel's own report counts the same moves (plus dead ends hit at the step limit)
    reported = np.repeat(np.arange(walks.dead_ends.size), walks.dead_ends)
    assert set(found.tolist()) <= set(reported.tolist())


def test_backtracking_walks_report_the_dead_ends_they_back_out_of():
    p = GridProblem(Grid.from_ascii(POCKET), (0, 0), (1, 0))
    colony = colony_of(["uniform-init", "edge-heuristic", "random-proportional", *BASE_AS[2:]],
                       ants=20, problem=p)  # fmt: skip
    walks = colony.step()
    assert walks.success.all()
    # an ant either steps to the goal (1 step) or goes down the pocket and backs out of
    # both its cells (2 moves + 2 backtracks + the move to the goal = 5 steps)
    entered = (walks.steps - 20) // 4
    assert entered > 0
    pocket = p.edges_of(np.array([p.node((0, 0)), p.node((0, 1)), p.node((0, 2))]))
    assert walks.dead_ends[pocket].tolist() == [entered, entered]
    assert walks.dead_ends.sum() == 2 * entered


def test_dead_end_penalty_lowers_pheromone_into_the_pocket_under_backtracking():
    p = GridProblem(Grid.from_ascii(POCKET), (0, 0), (1, 0))
    plugins = ["uniform-init", "edge-heuristic", "random-proportional", *BASE_AS[2:]]
    with_penalty = colony_of([*plugins, "dead-end-penalty"], ants=20, problem=p, seed=4)
    without = colony_of(plugins, ants=20, problem=p, seed=4)
    walks = with_penalty.step()
    without.step()
    edge = p.edges_of(np.array([p.node((0, 1)), p.node((0, 2))]))[0]
    hits = walks.dead_ends[edge]
    assert hits > 0
    assert with_penalty.tau.flat[edge] == pytest.approx(without.tau.flat[edge] * 0.5**hits)


def test_kill_walks_into_the_pocket_are_all_found():
    p = GridProblem(Grid.from_ascii(POCKET), (0, 0), (1, 0))
    kill = ("random-proportional", {"dead_end": "kill"})
    colony = colony_of(["uniform-init", "edge-heuristic", kill, *BASE_AS[2:]], ants=20, problem=p)
    walks = colony.step()
    failed = int((~walks.success).sum())
    assert failed > 0
    into_pocket = p.edges_of(np.array([p.node((0, 1)), p.node((0, 2))]))
    assert dead_end_moves(p, walks).tolist() == into_pocket.tolist() * failed


GENERIC = ["eas", "asrank", "mmas", "acs", "bwas", "eas-classic", "mmas-classic", "as-classic"]


@pytest.mark.parametrize("name", GENERIC)
def test_generic_variants_run_unchanged_on_a_tsp(name):
    from acokit.tsp.problem import TSPProblem

    coords = np.random.default_rng(3).uniform(0, 100, size=(12, 2))
    p = TSPProblem.from_coords(coords)
    check = check_mmas_bounds if name.startswith("mmas") else None
    result = acokit.run(p, name, ants=6, iterations=5, seed=0, on_iteration=check)
    assert result.success and p.is_legal(result.route)
    assert result.length == pytest.approx(p.route_length(result.route))


@pytest.mark.parametrize("name", NAMES)
def test_shared_parameters_agree_across_a_presets_plugins(name):
    # Q and rho appear in several plugins of one variant (init, evaporation, bounds):
    # a preset must give them one value, and a bare override must reach all of them.
    variant = acokit.catalogue().get_variant(name)
    for key in ("Q", "rho", "beta"):
        values = {p.params()[key] for p in variant_plugins(variant) if key in p.params()}
        assert len(values) <= 1, f"{name}: {key} = {values}"
        overridden = variant_plugins(variant.with_params({key: 0.3})) if values else []
        assert all(p.params()[key] == 0.3 for p in overridden if key in p.params())


@pytest.mark.parametrize(
    "key, default, bad", [("rho", 0.2, (0.0, 1.0, -0.1)), ("Q", 2.0, (0.0, -1.0))]
)
def test_every_plugin_taking_rho_or_q_defaults_to_the_papers_setting(key, default, bad):
    """The PFACO paper's common settings (Q = 2, rho = 0.2, section IV) are the default of every
    plugin that takes the parameter, and each refuses what the rule forbids (0 < rho < 1,
    Q > 0) with an error naming it."""
    reg = acokit.catalogue()
    builtin = [reg.plugin_class(n) for n in sorted(reg.plugins)]
    takers = [c for c in builtin if c.__module__.startswith("acokit_plugins.")
              and key in attrs.fields_dict(c)]  # fmt: skip
    assert len(takers) >= 5, [c.name for c in takers]
    for cls in takers:
        assert cls().params()[key] == default, cls.name
        for value in bad:
            with pytest.raises(acokit.ConfigError, match=key):
                cls.from_params({key: value})


def variant_plugins(variant):
    reg = acokit.catalogue()
    return [reg.plugin_class(s.name).from_params(s.kwargs) for s in variant.plugins]


def test_every_plugin_of_these_modules_has_a_conformance_subclass():
    import acokit_plugins.dead_end_penalty as penalty
    from acokit_plugins import (
        acs,
        bwas,
        elitist,
        estimates,
        ihmaco,
        mmas,
        pseudo_random,
        rank_based,
    )

    modules = [acs, bwas, penalty, elitist, estimates, ihmaco, mmas, pseudo_random, rank_based]
    plugins = {cls for m in modules for cls in m.PLUGINS}
    tested = {
        obj.plugin_class
        for obj in globals().values()
        if isinstance(obj, type)
        and issubclass(obj, PluginConformance)
        and obj is not PluginConformance
    }
    assert plugins <= tested, sorted(c.name for c in plugins - tested)
