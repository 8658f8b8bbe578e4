"""Same-machine determinism: recorded hashes of routes and pheromone, a guard for speed work.

What this file is: same seed, same path, same pheromone, on this machine. The speed work must
not change results, and these rows pin that across it. The expected values below were recorded
from the code *before* the speed work (commit 56e69f3: lockstep walk kernel drawing through
numba's ``Generator`` support, per-route ``edges_of`` in numpy, ``np.bincount`` deposit) on
this machine. They pin same-machine determinism across the change, not a cross-platform
golden: a different libm or CPU may legitimately change the last bits of a float and with
them a sampled move.

What it is not: a behaviour test. A hash says that something changed, never what is wrong, so
no behaviour is tested by this file alone: the rules themselves (ADPI, LTOS, PSPRS, the AS
family, MMAS, ACS, the sampling rules) are pinned by tests/test_behaviour_*.py, the modules'
own tests and tests/test_mutation_kills.py against hand values and independent oracles, and
the mutation score (benchmarks/mutation.py, benchmarks/results/mutation.md) is measured
with this file excluded.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

import acokit
from acokit.grid.walk import walk_colony
from acokit.kernels import deposit
from acokit.sampling import draw as draw_one
from acokit.sampling import rng_pointers
from acokit.testing import TRAP_MAP

DATA = Path(__file__).resolve().parent / "data"

# map, start, goal, variant, ants, iterations, seed,
# sha256(route int32)[:16], nodes, length, ant-steps, sha256(final pheromone)[:16]
RECORDED = [
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 0, "bfe9cf643e69b394", 45, 47.31370849898475, 85389, "13161c0911ec4f77"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 1, "2c3cde86f0a0e034", 45, 47.31370849898475, 89406, "6a63c4a9010278d4"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 2, "dfc25303f961f1fd", 45, 47.31370849898475, 87875, "9f90f253ddb6cce0"),
    ("bench/grid20.map", (0, 0), (19, 19), "as", 10, 5, 0, "b7add637dfbdad59", 88, 94.87005768508878, 14145, "9d8ff9ad4c112d9b"),
    ("bench/grid20.map", (0, 0), (19, 19), "as", 10, 5, 1, "1e9b4e4e1251ef13", 92, 97.2132034355964, 13214, "463bf53a696ceedd"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco-no-ltos", 10, 5, 0, "437e40f638c8105b", 79, 85.45584412271567, 13025, "24064da869a94fea"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco-no-ltos", 10, 5, 2, "5762612c3b708218", 73, 78.6274169979695, 12651, "2a2adee684a02f45"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco", 10, 3, 0, "405ef52c49ccc955", 93, 106.08326112068518, 51434, "a6f6d5372f4e3fb1"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco", 10, 3, 1, "81146d910dc2b89a", 113, 128.5685424949237, 37219, "a95181beb7eb25d9"),
    # recorded at commit 9221217, before the shortcut plugin's line-of-sight speed work
    ("bench/rand100.map", (0, 0), (99, 99), "pfaco-large", 10, 3, 0, "106d265a2d39ce0d", 141, 164.85281374238576, 5578, "7bbd79fcaa9899e7"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco-large", 10, 3, 1, "fef21ac634352a0f", 72, 82.18376618407353, 2880, "2406b1cc69f3d707"),
]  # fmt: skip

# Recorded after issue 11, where LTOS moved from after the walk into it (the paper's order):
# the variants with LTOS walk differently whenever an ant backtracks. The rows above still
# pin them, composed with ``ltos-post-walk`` (the LTOS they were recorded with); these pin
# the variants as they are now.
RECORDED_IN_WALK = [
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 0, "5c6749492faca4da", 45, 47.31370849898475, 119172, "279e592e2258ca68"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 1, "3365d1696d8e2e1a", 45, 47.31370849898475, 119957, "3992d96ca701ce34"),
    ("bench/grid20.map", (0, 0), (19, 19), "pfaco", 30, 20, 2, "8559cc73e0ee72de", 45, 47.31370849898475, 118931, "9aed827f4de450d1"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco", 10, 3, 0, "add222e0d00e2eec", 111, 128.22539674441612, 55508, "0801c002ff6d40ca"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco", 10, 3, 1, "661a6ad396f5e902", 104, 118.32590180780446, 50263, "d081cd9c7802b64a"),
    ("bench/rand100.map", (0, 0), (99, 99), "pfaco-large", 10, 3, 0, "691bac4fa5d2999d", 144, 165.78174593052032, 21317, "48a2395c76e48316"),
    ("bench/rand50.map", (0, 0), (49, 49), "pfaco-large", 10, 3, 1, "fef21ac634352a0f", 72, 82.18376618407353, 3139, "353d6a0090754b82"),
]  # fmt: skip

# Kernel cases on TRAP_MAP covering every branch of the walk kernel: alpha != 1, q0 rule,
# ACS local update (tau changes during the walk), turn factors, kill, step limit, all-zero
# weights. (case, sha256(routes, sizes, success, tau after)[:16], steps, next rng draw)
KERNEL_RECORDED = [
    (0, "989a893f2969a315", 1273, 0.2934082569002835),
    (1, "3557c14748cf0cea", 262, 0.03404558227777543),
    (2, "ee7796b94e295a5e", 360, 0.7482710433592799),
    (3, "0a21d78d9ad438a8", 1113, 0.9877152519534441),
    # case 4 changed on purpose (issue 11: one rule for all-zero weights): legal moves that
    # all weigh 0 are chosen uniformly with one draw; before, the q0 draw came first and its
    # greedy branch took the first legal slot. Recorded before: "0764dc1be8b31404", 285,
    # 0.628997832258832.
    (4, "40019ef69cd7755c", 371, 0.6902257428360772),
    (5, "e584cd9950d27d05", 1161, 0.2738809748241554),
]


def _sha(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def _as_recorded(name: str) -> acokit.Variant:
    """The variant as RECORDED ran it: LTOS re-parenting after the walk."""
    variant = acokit.catalogue().get_variant(name)
    return variant.with_plugin("ltos-post-walk") if "ltos" in variant.names() else variant


@pytest.mark.parametrize(
    ("case", "compose"),
    [(c, _as_recorded) for c in RECORDED] + [(c, str) for c in RECORDED_IN_WALK],
    ids=lambda c: f"{c[0]}-{c[3]}-{c[4]}x{c[5]}-s{c[6]}" if isinstance(c, tuple) else c.__name__,
)
def test_solve_matches_the_results_recorded_before_the_speed_work(case, compose):
    path, start, goal, variant, ants, iters, seed, route_sha, nodes, length, steps, tau_sha = case
    if not (DATA / path).exists():
        pytest.skip(f"benchmark data {DATA / path} not present")
    variant = compose(variant)
    r = acokit.solve(DATA / path, start, goal, variant=variant, ants=ants, iterations=iters,
                     seed=seed, reference=False)  # fmt: skip
    assert r.steps == steps
    assert len(r.route) == nodes and r.length == length
    assert _sha(np.asarray(r.route, dtype=np.int32)) == route_sha
    assert _sha(r.pheromone) == tau_sha


def _kernel_inputs(case: int, problem: acokit.GridProblem):
    r0 = np.random.default_rng(100 + case)
    tau = r0.random((problem.n_nodes, 8)) + 0.05
    eta_beta = (r0.random((problem.n_nodes, 8)) + 0.05) ** 3
    if case == 4:
        eta_beta[:] = 0.0
    turn = np.ones((9, 8)) if case % 2 == 0 else r0.random((9, 8)) + 0.1
    alpha = [1.0, 2.0, 0.5, 1.0, 1.0, 1.5][case]
    q0 = [0.0, 0.0, 0.9, 0.0, 0.3, 0.5][case]
    xi = [0.0, 0.0, 0.0, 0.1, 0.0, 0.2][case]
    dead_end = [0, 1, 0, 0, 1, 0][case]
    default = 2 * problem.n_free + 2
    max_steps = [default, default, 30, default, 200, default][case]
    return tau, eta_beta, turn, alpha, q0, xi, dead_end, max_steps


@pytest.mark.parametrize("case, sha, steps, next_draw", KERNEL_RECORDED)
def test_walk_kernel_matches_the_results_recorded_before_the_speed_work(
    case, sha, steps, next_draw
):
    p = acokit.GridProblem(acokit.Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    tau, eta_beta, turn, alpha, q0, xi, dead_end, max_steps = _kernel_inputs(case, p)
    rng = np.random.default_rng(case)
    routes, sizes, success, n, _ = walk_colony(
        p.moves, tau, eta_beta, turn, alpha, q0, xi, 0.01, p.start, p.goal, 12, max_steps,
        dead_end, p.n_free, rng, p.width,
    )  # fmt: skip
    assert n == steps
    assert routes.shape[1] == sizes.max()  # the kernel returns the longest route's width;
    padded = np.full((routes.shape[0], p.n_free), -1, dtype=np.int32)  # recorded at n_free
    padded[:, : routes.shape[1]] = routes
    assert _sha(padded, sizes.astype(np.int32), success.astype(np.bool_), tau) == sha
    assert rng.random() == next_draw  # the kernel consumed exactly the draws it did before


def test_kernel_draws_are_those_of_rng_random():
    from numba import njit

    @njit
    def draw(ptrs, n):
        out = np.empty(n)
        for i in range(n):
            out[i] = draw_one(ptrs)
        return out

    a, b = np.random.default_rng(7), np.random.default_rng(7)
    assert np.array_equal(draw(rng_pointers(a), 1000), b.random(1000))
    assert a.random() == b.random()  # and the generator's state advanced alike


def test_sparse_deposit_equals_bincount_bit_for_bit():
    rng = np.random.default_rng(0)
    for _ in range(20):
        tau = rng.random((50, 8)) * rng.integers(0, 2, (50, 8))
        edges = rng.integers(0, tau.size, rng.integers(0, 300))
        amounts = rng.random(edges.size) * 3
        expected = tau.reshape(-1) + np.bincount(edges, weights=amounts, minlength=tau.size)
        deposit(tau, edges, amounts)
        assert np.array_equal(tau.reshape(-1), expected)


def test_deposit_refuses_out_of_range_edges():
    with pytest.raises(ValueError):
        deposit(np.zeros((2, 8)), np.array([16]), np.array([1.0]))


def test_batched_edges_equal_per_route_edges():
    g = acokit.read_map(DATA / "bench/grid20.map") if (DATA / "bench/grid20.map").exists() else (
        acokit.Grid.from_ascii(TRAP_MAP)
    )  # fmt: skip
    p = acokit.GridProblem(g, (0, 0), (g.width - 1, g.height - 1))
    r = acokit.solve(g, p.start_xy, p.goal_xy, ants=10, iterations=3, seed=0, reference=False)
    routes = [r.route, r.route[:1], r.route[3:9], np.asarray(r.route, dtype=np.int64)]
    edges, counts = p.edges_of_routes(routes)
    xy = p.xy(r.route)
    d = np.diff(xy, axis=0)
    from acokit.grid.walk import SLOT_OF

    by_formula = r.route[:-1].astype(np.int64) * 8 + SLOT_OF[d[:, 1] + 1, d[:, 0] + 1]
    assert np.array_equal(p.edges_of(r.route), by_formula)
    assert counts.tolist() == [len(x) - 1 for x in routes]
    assert np.array_equal(edges, np.concatenate([p.edges_of(x) for x in routes]))
    with pytest.raises(ValueError, match="unit moves"):
        p.edges_of(np.array([0, 2]))


# The TSP, recorded at commit cac2bc6, before the 2-opt kernel was rewritten (one fused
# loop, no negative-index checks, no modulo per swapped city) and the tour kernel's indices
# made unsigned: every tour and every pheromone value is still the same with ``confirm =
# "all"`` (sweeps with cleared don't-look bits until one finds nothing on every tour: the
# search as it was).
# (instance, variant, ants, iterations, seed, params, sha256(route int32)[:16], length,
# sha256(final pheromone)[:16])
TSP_RECORDED_BEFORE = [
    ("eil51", "mmas-2opt", 30, 100, 0, {}, "c6285aecb37ae71c", 426.0, "0f252a80d9a4c930"),
    ("eil51", "mmas-2opt", 30, 100, 1, {}, "55014d9a71cc767a", 426.0, "f61cc77b83e18d30"),
    ("kroA100", "mmas-2opt", 10, 30, 0, {}, "4c22788654255fb6", 21282.0, "1fdd2ba742f4a049"),
    ("kroA100", "acs-2opt", 10, 20, 0, {}, "7e742fd0b84e29b7", 21383.0, "f30340c0a101fe77"),
    ("kroA100", "as-2opt", 10, 20, 0, {}, "b5bc397d74d35baf", 21384.0, "300c82b27610af67"),
    ("kroA100", "mmas-2opt", 5, 10, 2, {"or_opt": True}, "3e008ce8737ce7a8", 21305.0, "4c625942860a6623"),
]  # fmt: skip

# ``confirm = "none"`` (new in issue 16): the 2-opt stops, as ACOTSP's does, when a pass finds
# nothing among the cities whose don't-look bits are clear. Tours differ wherever the
# confirming sweeps would have found a move. Recorded when it was added.
TSP_RECORDED = [
    ("eil51", "mmas-2opt", 30, 100, 0, {}, "c6285aecb37ae71c", 426.0, "0f252a80d9a4c930"),
    ("eil51", "mmas-2opt", 30, 100, 1, {}, "751291b1e07ffbec", 427.0, "853049baa44cfd6b"),
    ("kroA100", "mmas-2opt", 10, 30, 0, {}, "4c22788654255fb6", 21282.0, "1fdd2ba742f4a049"),
    ("kroA100", "acs-2opt", 10, 20, 0, {}, "7e742fd0b84e29b7", 21383.0, "f30340c0a101fe77"),
    ("kroA100", "as-2opt", 10, 20, 0, {}, "75ba851ce0d2bf6e", 21320.0, "9c6a15e25bd75500"),
    ("kroA100", "mmas-2opt", 5, 10, 2, {"or_opt": True}, "3e008ce8737ce7a8", 21305.0, "4c625942860a6623"),
]  # fmt: skip


# The default, ``confirm = "best"`` (issue 16): every tour's 2-opt stops as ACOTSP's does, then
# the iteration's best tour (the one MMAS deposits with) gets the confirming sweeps. Over
# 10-21 seeds of eil76 to rat783 its median gaps equal those of "all" (benchmarks/README-tsp.md)
# at nearly the cost of "none". The rows above run alike under it (its sweeps found nothing
# more on their best tours); these two differ from both. Recorded when it was added.
TSP_RECORDED_DEFAULT = [
    ("eil51", "mmas-2opt", 30, 100, 1, {}, "751291b1e07ffbec", 427.0, "853049baa44cfd6b"),
    ("st70", "mmas-2opt", 10, 30, 0, {}, "c567d33629371028", 676.0, "e017803beed02b92"),
    ("berlin52", "mmas-2opt", 10, 30, 3, {}, "770855efb1bc1ba0", 7542.0, "b917de60e8ed3696"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("case", "extra"),
    [(c, {"confirm": "all"}) for c in TSP_RECORDED_BEFORE]
    + [(c, {"confirm": "none"}) for c in TSP_RECORDED]
    + [(c, {}) for c in TSP_RECORDED_DEFAULT],
    ids=lambda c: f"{c[0]}-{c[1]}-{c[2]}x{c[3]}-s{c[4]}" if isinstance(c, tuple) else str(c),
)
def test_tsp_solve_matches_the_recorded_results(case, extra):
    from acokit.tsp import TSPProblem, solve_tsp

    name, variant, ants, iters, seed, params, route_sha, length, tau_sha = case
    problem = TSPProblem(DATA / "tsplib" / f"{name}.tsp")
    r = solve_tsp(problem, variant, ants=ants, iterations=iters, seed=seed,
                  params={**params, **extra})  # fmt: skip
    assert r.length == length
    assert _sha(np.asarray(r.route, dtype=np.int32)) == route_sha
    assert _sha(r.pheromone) == tau_sha
