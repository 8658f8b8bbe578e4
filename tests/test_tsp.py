"""The TSP on the generic engine: TSPLIB reader, TSPProblem, tour kernel, 2-opt, CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from cli_runner import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

import acokit
from acokit.testing import PluginConformance
from acokit.tsp import (
    TSPProblem,
    distance_matrix,
    known_optimum,
    read_tour,
    read_tsp,
    solve_tsp,
    tour_length,
)
from acokit.tsp.kernels import build_tours, candidate_lists
from acokit_plugins.two_opt import TwoOpt, move_segment, or_opt, two_opt

OPTIMA = {"eil51": 426, "berlin52": 7542, "st70": 675, "kroA100": 21282}

# Public TSPLIB instances (coordinates and optimal tours) for the GEO and ATT rules.
ULYSSES16 = """NAME: ulysses16.tsp
TYPE: TSP
COMMENT: Odyssey of Ulysses (Groetschel/Padberg)
DIMENSION: 16
EDGE_WEIGHT_TYPE: GEO
DISPLAY_DATA_TYPE: COORD_DISPLAY
NODE_COORD_SECTION
1 38.24 20.42
2 39.57 26.15
3 40.56 25.32
4 36.26 23.12
5 33.48 10.54
6 37.56 12.19
7 38.42 13.11
8 37.52 20.44
9 41.23 9.10
10 41.17 13.05
11 36.08 -5.21
12 38.47 15.13
13 38.15 15.35
14 37.51 15.17
15 35.49 14.32
16 39.36 19.56
EOF
"""
ULYSSES16_TOUR = [1, 14, 13, 12, 7, 6, 15, 5, 11, 9, 10, 16, 3, 2, 4, 8]
ATT48_COORDS = [
    (6734, 1453),
    (2233, 10),
    (5530, 1424),
    (401, 841),
    (3082, 1644),
    (7608, 4458),
    (7573, 3716),
    (7265, 1268),
    (6898, 1885),
    (1112, 2049),
    (5468, 2606),
    (5989, 2873),
    (4706, 2674),
    (4612, 2035),
    (6347, 2683),
    (6107, 669),
    (7611, 5184),
    (7462, 3590),
    (7732, 4723),
    (5900, 3561),
    (4483, 3369),
    (6101, 1110),
    (5199, 2182),
    (1633, 2809),
    (4307, 2322),
    (675, 1006),
    (7555, 4819),
    (7541, 3981),
    (3177, 756),
    (7352, 4506),
    (7545, 2801),
    (3245, 3305),
    (6426, 3173),
    (4608, 1198),
    (23, 2216),
    (7248, 3779),
    (7762, 4595),
    (7392, 2244),
    (3484, 2829),
    (6271, 2135),
    (4985, 140),
    (1916, 1569),
    (7280, 4899),
    (7509, 3239),
    (10, 2676),
    (6807, 2993),
    (5185, 3258),
    (3023, 1942),
]
ATT48_TOUR = [
    1,
    8,
    38,
    31,
    44,
    18,
    7,
    28,
    6,
    37,
    19,
    27,
    17,
    43,
    30,
    36,
    46,
    33,
    20,
    47,
    21,
    32,
    39,
    48,
    5,
    42,
    24,
    10,
    45,
    35,
    4,
    26,
    2,
    29,
    34,
    41,
    16,
    22,
    3,
    23,
    14,
    25,
    13,
    11,
    12,
    15,
    40,
    9,
]


def write_tsp(path: Path, coords, kind: str, name: str = "t") -> Path:
    rows = "\n".join(f"{i + 1} {x} {y}" for i, (x, y) in enumerate(coords))
    path.write_text(
        f"NAME : {name}\nTYPE : TSP\nDIMENSION : {len(coords)}\nEDGE_WEIGHT_TYPE : {kind}\n"
        f"NODE_COORD_SECTION\n{rows}\nEOF\n"
    )
    return path


def att48() -> TSPProblem:
    return TSPProblem.from_coords(np.array(ATT48_COORDS, dtype=float), "ATT")


# ---- TSPLIB distance rules, transcribed from the TSPLIB 95 documentation ------------------


def _nint(x: float) -> int:
    return int(x + 0.5)


def _geo_rad(v: float) -> float:
    deg = int(v)
    return 3.141592 * (deg + 5.0 * (v - deg) / 3.0) / 180.0


def tsplib_distance(a, b, kind: str) -> int:
    xd, yd = a[0] - b[0], a[1] - b[1]
    if kind == "EUC_2D":
        return _nint(math.sqrt(xd * xd + yd * yd))
    if kind == "CEIL_2D":
        return math.ceil(math.sqrt(xd * xd + yd * yd))
    if kind == "ATT":
        rij = math.sqrt((xd * xd + yd * yd) / 10.0)
        tij = _nint(rij)
        return tij + 1 if tij < rij else tij
    lat_i, lon_i, lat_j, lon_j = _geo_rad(a[0]), _geo_rad(a[1]), _geo_rad(b[0]), _geo_rad(b[1])
    q1, q2, q3 = math.cos(lon_i - lon_j), math.cos(lat_i - lat_j), math.cos(lat_i + lat_j)
    return int(6378.388 * math.acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0)


planar = st.tuples(
    st.floats(-10_000, 10_000, allow_nan=False), st.floats(-10_000, 10_000, allow_nan=False)
)
geographic = st.tuples(st.floats(-89.59, 89.59), st.floats(-179.59, 179.59))


@settings(max_examples=150, deadline=None)
@given(
    kind=st.sampled_from(["EUC_2D", "CEIL_2D", "ATT"]),
    points=st.lists(planar, min_size=2, max_size=8, unique=True),
)
def test_planar_distances_follow_the_tsplib_rules(kind, points):
    d = distance_matrix(np.array(points), kind)
    for i, a in enumerate(points):
        for j, b in enumerate(points):
            assert d[i, j] == (0 if i == j else tsplib_distance(a, b, kind))
    euclid = np.hypot(*(np.array(points)[:, None, :] - np.array(points)[None, :, :]).T)
    assert np.array_equal(d, d.T)
    if kind == "EUC_2D":
        assert (np.abs(d - euclid) <= 0.5 + 1e-9).all()
    if kind == "CEIL_2D":
        assert ((d >= euclid - 1e-9) & (d <= euclid + 1)).all()


@settings(max_examples=100, deadline=None)
@given(points=st.lists(geographic, min_size=2, max_size=6, unique=True))
def test_geo_distances_follow_the_tsplib_rule(points):
    d = distance_matrix(np.array(points), "GEO")
    for i, a in enumerate(points):
        for j, b in enumerate(points[i + 1 :], start=i + 1):
            assert d[i, j] == d[j, i] == tsplib_distance(a, b, "GEO")


def test_ceil_2d_rounds_up(tmp_path):
    inst = read_tsp(write_tsp(tmp_path / "c.tsp", [(0, 0), (1, 1), (3, 0)], "CEIL_2D"))
    assert inst.distances().tolist() == [[0, 2, 3], [2, 0, 3], [3, 3, 0]]


# ---- TSPLIB files and the known optima -----------------------------------------------------


@pytest.mark.parametrize("name", sorted(OPTIMA))
def test_bundled_optimal_tours_reproduce_the_listed_optima(shared_data, name):
    tsp = shared_data / "tsplib" / f"{name}.tsp"
    inst = read_tsp(tsp)
    tour = read_tour(tsp.with_name(f"{name}.opt.tour"), inst.n)
    assert tour_length(tour, inst.distances()) == OPTIMA[name]
    assert known_optimum(TSPProblem(inst))[0] == OPTIMA[name]
    table = (shared_data / "tsplib" / "bestSolutions.txt").read_text()
    assert f"{name} : {OPTIMA[name]}" in table


def test_geo_instance_ulysses16_has_its_published_optimum(tmp_path):
    path = tmp_path / "ulysses16.tsp"
    path.write_text(ULYSSES16)
    inst = read_tsp(path)
    assert (inst.name, inst.edge_weight_type, inst.n) == ("ulysses16.tsp", "GEO", 16)
    assert tour_length(np.array(ULYSSES16_TOUR) - 1, inst.distances()) == 6859


def test_att_instance_att48_has_its_published_optimum():
    assert att48().route_length(np.array(ATT48_TOUR) - 1) == 10628


def test_optimum_found_in_best_solutions_without_a_tour_file(tmp_path, shared_data):
    src = (shared_data / "tsplib" / "eil51.tsp").read_text()
    (tmp_path / "eil51.tsp").write_text(src)
    (tmp_path / "bestSolutions.txt").write_text("berlin52 : 7542\neil51 : 426\n")
    value, where = known_optimum(TSPProblem(tmp_path / "eil51.tsp"))
    assert value == 426 and where.endswith("bestSolutions.txt")
    (tmp_path / "bestSolutions.txt").unlink()
    assert known_optimum(TSPProblem(tmp_path / "eil51.tsp")) == (None, "")


HEAD = "NAME : bad\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "file is empty"),
        (HEAD.replace("DIMENSION : 3\n", ""), "no DIMENSION"),
        (HEAD.replace("DIMENSION : 3", "DIMENSION : three"), "DIMENSION must be a whole number"),
        (HEAD.replace("DIMENSION : 3", "DIMENSION : 2"), "DIMENSION must be in 3.."),
        (HEAD.replace("EUC_2D", "EXPLICIT"), "EDGE_WEIGHT_TYPE EXPLICIT .* is not supported"),
        (HEAD.replace("TYPE : TSP", "TYPE : ATSP"), "TYPE must be TSP"),
        ("NAME : x\nthis is not a header\n", "line 2: expected 'KEY : VALUE'"),
        (HEAD.replace("NODE_COORD_SECTION\n", ""), "no NODE_COORD_SECTION"),
        (HEAD + "1 0 0\n2 1 1\n3 2\n", r"line 8: expected 'id x y', got 2 fields"),
        (HEAD + "1 0 0\n2 1 one\n3 2 2\n", "line 7: expected 'id x y' numbers"),
        (HEAD + "1 0 0\n2 1 1\n4 2 2\n", "line 8: city id must be in 1..3: 4"),
        (HEAD + "1 0 0\n2 1 1\n2 2 2\n", "line 8: city 2 is listed twice"),
        (HEAD + "1 0 0\n3 1 1\nEOF\n", "lacks 1 of 3 cities"),
        (HEAD + "1 0 0\n2 1 1\n3 nan 2\n", "line 8: coordinates must be finite"),
    ],
)
def test_bad_tsp_files_get_one_line_errors(tmp_path, text, message):
    path = tmp_path / "bad.tsp"
    path.write_text(text)
    with pytest.raises(acokit.MapError, match=message) as info:
        read_tsp(path)
    assert "\n" not in str(info.value)


def test_missing_tsp_file_is_named(tmp_path):
    with pytest.raises(acokit.MapError, match="not found: .*nope.tsp"):
        read_tsp(tmp_path / "nope.tsp")


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("1\n2\n2\n-1\n", "exactly once"),
        ("1\n2\n-1\n", "has 2 cities, expected 3"),
        ("1\nb\n3\n-1\n", "line 6: city id must be a whole number"),
        ("-1\n", "tour is empty"),
    ],
)
def test_bad_tour_files_get_one_line_errors(tmp_path, body, message):
    path = tmp_path / "t.opt.tour"
    path.write_text(f"NAME : t\nTYPE : TOUR\nDIMENSION : 3\nTOUR_SECTION\n{body}EOF\n")
    with pytest.raises(acokit.MapError, match=message):
        read_tour(path, 3)


# ---- the problem and its kernels -----------------------------------------------------------


@pytest.fixture(scope="module")
def eil51(shared_data) -> TSPProblem:
    return TSPProblem(shared_data / "tsplib" / "eil51.tsp")


def test_candidate_lists_hold_the_nearest_other_cities(eil51):
    n, k = eil51.n_nodes, eil51.n_slots
    assert (eil51.neighbors.shape, k) == ((n, 20), 20)
    assert (eil51.neighbors != np.arange(n)[:, None]).all()
    assert (np.diff(eil51.costs, axis=1) >= 0).all()
    kth = np.sort(eil51.dist + np.diag(np.full(n, np.inf)), axis=1)[:, k - 1]
    assert np.array_equal(eil51.costs[:, -1], kth)
    i, s = np.nonzero(eil51.reverse >= 0)
    assert (eil51.neighbors[eil51.neighbors[i, s], eil51.reverse[i, s]] == i).all()
    assert TSPProblem.from_coords(np.array(ATT48_COORDS[:5], float), "ATT").n_slots == 4


@settings(max_examples=80, deadline=None)
@given(
    n=st.integers(3, 60),
    seed=st.integers(0, 2**32 - 1),
    spread=st.sampled_from([3, 10, 1000]),
    whole=st.booleans(),
    data=st.data(),
)
def test_candidate_lists_are_a_stable_sort_of_the_distances(n, seed, spread, whole, data):
    rng = np.random.default_rng(seed)  # a small spread: many equal distances, ties by id
    dist = rng.integers(0, spread, (n, n)).astype(float)
    dist = dist + dist.T if whole else (dist + dist.T) * 0.37
    k = data.draw(st.integers(1, n - 1))
    expected = np.argsort(dist + np.diag(np.full(n, np.inf)), axis=1, kind="stable")[:, :k]
    assert np.array_equal(candidate_lists(dist, k), expected)


@pytest.mark.parametrize(
    ("coords", "kind", "message"),
    [
        (np.zeros((2, 2)), "EUC_2D", r"shape \(n, 2\) with n >= 3"),
        (np.array([[0, 0], [1, np.nan], [2, 2]]), "EUC_2D", "finite"),
        (np.zeros((3, 2)), "MAN_2D", "edge_weight_type must be one of"),
    ],
)
def test_bad_coordinates_are_refused(coords, kind, message):
    with pytest.raises(acokit.ConfigError, match=message):
        TSPProblem.from_coords(coords, kind)


def test_edges_of_covers_both_directions_of_candidate_edges(eil51):
    route = np.arange(eil51.n_nodes, dtype=np.int32)
    edges = eil51.edges_of(route)
    a, s = np.divmod(edges, eil51.n_slots)
    b = eil51.neighbors[a, s]
    on_tour = {frozenset(e) for e in zip(route, np.roll(route, -1), strict=True)}
    assert all(frozenset(e) in on_tour for e in zip(a, b, strict=True))
    expected = sum(
        int(y in eil51.neighbors[x]) + int(x in eil51.neighbors[y]) for x, y in map(tuple, on_tour)
    )
    assert edges.size == expected


def test_describe_gives_tsplib_ids_from_city_one(eil51):
    route = np.roll(np.arange(eil51.n_nodes), 7)
    tour = eil51.describe(route)
    assert tour[0] == 1 and sorted(tour) == list(range(1, eil51.n_nodes + 1))


@pytest.mark.parametrize("candidates", [20, 2])
def test_every_tour_is_a_permutation_and_its_length_is_the_tsplib_distance(shared_data, candidates):
    path = shared_data / "tsplib" / "eil51.tsp"
    problem = TSPProblem(path, candidates=candidates)
    coords = read_tsp(path).coords

    def check(colony, walks):
        for k in range(colony.n_ants):
            route = walks.routes[k]
            assert problem.is_legal(route)
            assert walks.lengths[k] == tour_length(route, problem.dist)

    result = acokit.run(problem, "as", ants=8, iterations=5, seed=2, on_iteration=check)
    pairs = zip(result.route, np.roll(result.route, -1), strict=True)
    assert result.length == sum(tsplib_distance(coords[a], coords[b], "EUC_2D") for a, b in pairs)


def test_acs_rule_local_update_keeps_pheromone_symmetric(eil51):
    tau = np.ones((eil51.n_nodes, eil51.n_slots))
    eta_beta = (1.0 / eil51.costs) ** 2
    routes = build_tours(
        eil51.neighbors,
        eil51.reverse,
        eil51.dist,
        tau,
        eta_beta,
        1.0,
        0.9,
        0.1,
        0.01,
        10,
        np.random.default_rng(0),
    )
    assert all(eil51.is_legal(r) for r in routes)
    assert (tau < 1).any()
    i, s = np.nonzero(eil51.reverse >= 0)
    assert np.array_equal(tau[i, s], tau[eil51.neighbors[i, s], eil51.reverse[i, s]])


def test_same_seed_same_result(eil51):
    a, b = (solve_tsp(eil51, "mmas-2opt", ants=10, iterations=10, seed=5) for _ in range(2))
    assert np.array_equal(a.route, b.route) and a.length == b.length
    assert np.array_equal(a.pheromone, b.pheromone)
    assert np.array_equal(a.history_best, b.history_best)


GENERIC_VARIANTS = ["as", "eas", "asrank", "mmas", "acs", "bwas", "mmas-classic", "acs-classic"]


@pytest.mark.parametrize("variant", [*GENERIC_VARIANTS, "mmas-2opt", "acs-2opt", "as-2opt"])
def test_variants_run_unchanged_on_the_tsp(eil51, variant):
    result = solve_tsp(eil51, variant, ants=10, iterations=10, seed=0)
    assert result.success and eil51.is_legal(result.route)
    assert result.length >= 426 and result.optimum == 426
    assert np.isfinite(result.pheromone).all() and (result.pheromone >= 0).all()


def test_mmas_with_2opt_reaches_one_percent_on_eil51(eil51):
    result = solve_tsp(eil51, "mmas-2opt", ants=30, iterations=100, seed=0)
    assert result.gap is not None and result.gap <= 0.01


def test_plugin_for_grids_is_refused_on_the_tsp(eil51):
    with pytest.raises(acokit.ConfigError, match="works on grid problems, not on a tsp"):
        solve_tsp(
            eil51,
            [
                "uniform-init",
                "goal-heuristic",
                "random-proportional",
                "evaporation",
                "all-ants",
                "inverse-length",
            ],
        )


# ---- 2-opt ---------------------------------------------------------------------------------


def _two_opt_gain_exists(tour: np.ndarray, dist: np.ndarray) -> bool:
    n = tour.size
    for i in range(n - 1):
        for j in range(i + 2, n if i else n - 1):
            a, b, c, d = tour[i], tour[i + 1], tour[j], tour[(j + 1) % n]
            if dist[a, b] + dist[c, d] - dist[a, c] - dist[b, d] > 1e-9:
                return True
    return False


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(4, 40),
    seed=st.integers(0, 2**32 - 1),
    full=st.booleans(),
    confirm=st.booleans(),
)
def test_two_opt_never_lengthens_and_keeps_a_permutation(n, seed, full, confirm):
    rng = np.random.default_rng(seed)
    problem = TSPProblem.from_coords(rng.integers(0, 200, size=(n, 2)), "EUC_2D")
    nn = candidate_lists(problem.dist, n - 1 if full else min(5, n - 1))
    tour = rng.permutation(n).astype(np.int32)
    before = problem.route_length(tour)
    two_opt(tour, problem.dist, nn, confirm)
    assert problem.is_legal(tour)
    assert problem.route_length(tour) <= before
    if full and confirm:  # with complete neighbour lists the result is 2-opt optimal
        assert not _two_opt_gain_exists(tour, problem.dist)


def _two_opt_as_acotsp(tour: list[int], dist: np.ndarray, nn: np.ndarray) -> tuple[list, int]:
    """The 2-opt that ``two_opt`` documents without ``confirm``, written plainly: passes over the cities in the
    starting tour's order; from a city whose don't-look bit is clear, the first improving
    move over its successor, then its predecessor, among candidates nearer than that tour
    neighbour; the shorter side reversed; the four cities' bits cleared. Returns the tour and
    the number of moves."""
    n, t, moves = len(tour), list(tour), 0
    dlb = [False] * n
    improved = True
    while improved:
        improved = False
        for c1 in list(tour):
            if dlb[c1]:
                continue
            move = None
            for step in (1, -1):
                x = t[(t.index(c1) + step) % n]
                for c2 in nn[c1]:
                    if dist[c1, c2] >= dist[c1, x]:
                        break
                    y = t[(t.index(c2) + step) % n]
                    gain = dist[c1, x] + dist[c2, y] - dist[c1, c2] - dist[x, y]
                    if c2 != x and y != c1 and gain > 1e-9:
                        move = (x, c2, y) if step == 1 else (c2, x, y)
                        break
                if move:
                    break
            if move is None:
                dlb[c1] = True
                continue
            i, j = t.index(move[0]), t.index(move[1])
            span = (j - i) % n + 1
            if 2 * span > n:
                i, j, span = (j + 1) % n, (i - 1) % n, n - span
            cities = [t[(i + s) % n] for s in range(span)]
            for s, c in enumerate(reversed(cities)):
                t[(i + s) % n] = c
            for c in (c1, *move):
                dlb[c] = False
            improved, moves = True, moves + 1
    return t, moves


@settings(max_examples=60, deadline=None)
@given(n=st.integers(4, 40), seed=st.integers(0, 2**32 - 1), k=st.integers(3, 8))
def test_two_opt_makes_the_moves_acotsps_rule_makes(n, seed, k):
    rng = np.random.default_rng(seed)
    problem = TSPProblem.from_coords(rng.integers(0, 200, size=(n, 2)), "EUC_2D")
    nn = candidate_lists(problem.dist, min(k, n - 1))
    tour = rng.permutation(n).astype(np.int32)
    expected, moves = _two_opt_as_acotsp(tour.tolist(), problem.dist, nn)
    assert two_opt(tour, problem.dist, nn, False) == moves
    assert tour.tolist() == expected


@pytest.mark.parametrize(("confirm", "left"), [("none", 1), (None, 0)])
def test_two_opt_confirms_the_iterations_best_tour_by_default(confirm, left):
    problem = TSPProblem.from_coords(np.random.default_rng(4).integers(0, 500, (40, 2)))
    best_tours = []

    def keep_best(colony, walks):
        best_tours.append(walks.routes[np.argmin(walks.lengths)].copy())

    params = {"neighbours": 39, "beta": 0.5}  # complete lists; a weak heuristic: poor tours
    if confirm:
        params["confirm"] = confirm
    solve_tsp(problem, "mmas-2opt", ants=8, iterations=6, seed=1, params=params,
              on_iteration=keep_best)  # fmt: skip
    assert len(best_tours) == 6  # ACOTSP's rule leaves a 2-opt move in one of these six
    assert sum(_two_opt_gain_exists(tour, problem.dist) for tour in best_tours) == left


def _cycle(tour) -> list[int]:
    """The tour as a canonical cycle: from city 0, in the direction of its smaller neighbour."""
    t = list(tour)
    i = t.index(0)
    forward = t[i:] + t[:i]
    backward = [forward[0], *forward[:0:-1]]
    return min(forward, backward)


@settings(max_examples=200, deadline=None)
@given(data=st.data(), n=st.integers(5, 14), reverse=st.booleans())
def test_move_segment_moves_exactly_the_segment(data, n, reverse):
    tour = np.array(data.draw(st.permutations(range(n))), dtype=np.int32)
    length = data.draw(st.integers(1, 3))
    i = data.draw(st.integers(0, n - 1))
    segment = [int(tour[(i + k) % n]) for k in range(length)]
    rest = [int(c) for c in tour if c not in segment]
    before = int(tour[(i - 1) % n])
    j = data.draw(st.sampled_from([k for k, c in enumerate(rest) if c != before]))
    c, d = rest[j], rest[(j + 1) % len(rest)]
    pos = np.empty(n, dtype=np.int64)
    pos[tour] = np.arange(n)
    move_segment(tour, pos, segment[0], segment[-1], c, d, reverse)
    expected = rest[: j + 1] + (segment[::-1] if reverse else segment) + rest[j + 1 :]
    assert _cycle(tour) == _cycle(expected)
    assert (pos[tour] == np.arange(n)).all()


def _or_gain_exists(tour: np.ndarray, dist: np.ndarray) -> bool:
    """An improving Or-opt move within the search's gain criterion, by brute force."""
    n, t = tour.size, list(tour)
    for length in range(1, min(3, n - 3) + 1):
        for i in range(n):
            seg = [t[(i + k) % n] for k in range(length)]
            p, nx = t[(i - 1) % n], t[(i + length) % n]
            removal = dist[p, seg[0]] + dist[seg[-1], nx] - dist[p, nx]
            rest = [c for c in t if c not in seg]
            for j, c in enumerate(rest):
                d = rest[(j + 1) % len(rest)]
                for a, b in ((seg[0], seg[-1]), (seg[-1], seg[0])):
                    add = dist[c, a] + dist[b, d] - dist[c, d]
                    near = min(dist[c, a], dist[d, b]) < removal
                    if c != p and near and removal - add > 1e-9:
                        return True
    return False


@settings(max_examples=40, deadline=None)
@given(n=st.integers(5, 25), seed=st.integers(0, 2**32 - 1))
def test_or_opt_never_lengthens_and_leaves_no_move_in_its_scope(n, seed):
    rng = np.random.default_rng(seed)
    problem = TSPProblem.from_coords(rng.integers(0, 200, size=(n, 2)), "EUC_2D")
    tour = rng.permutation(n).astype(np.int32)
    before = problem.route_length(tour)
    or_opt(tour, problem.dist, candidate_lists(problem.dist, n - 1))
    assert problem.is_legal(tour) and problem.route_length(tour) <= before
    assert not _or_gain_exists(tour, problem.dist)


def test_or_opt_switch_shortens_tours_of_a_larger_instance():
    problem = TSPProblem.from_coords(np.random.default_rng(0).uniform(0, 1e4, (300, 2)))
    plain, both = (
        solve_tsp(problem, "mmas-2opt", ants=5, iterations=5, seed=0, params={"or_opt": flag})
        for flag in (False, True)
    )
    assert problem.is_legal(both.route) and both.length < plain.length
    with pytest.raises(acokit.ConfigError, match="'or_opt' of plugin 'two-opt' must be true"):
        solve_tsp(problem, "mmas-2opt", params={"or_opt": 1})


def test_two_opt_best_only_touches_one_tour(eil51):
    variant = acokit.catalogue().get_variant("as").with_plugin(("two-opt", {"apply_to": "best"}))
    result = acokit.run(eil51, variant, ants=6, iterations=3, seed=0)
    assert eil51.is_legal(result.route)


class TestTwoOpt(PluginConformance):
    plugin_class = TwoOpt
    base_variant = "as"

    def make_problem(self, seed: int = 0) -> TSPProblem:
        return att48()

    def reference_length(self, problem: TSPProblem) -> float:
        return 10628.0  # att48's optimum

    def is_legal(self, problem: TSPProblem, route: np.ndarray) -> bool:
        return problem.is_legal(route)


# ---- the command line ----------------------------------------------------------------------


_cli = run_cli


def test_cli_solves_a_tsp_file_with_json(monkeypatch, capsys, shared_data):
    path = str(shared_data / "tsplib" / "eil51.tsp")
    code, out, _ = _cli(
        monkeypatch,
        capsys,
        "solve",
        path,
        "--variant",
        "mmas-2opt",
        "--ants",
        "10",
        "--iterations",
        "10",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and data["instance"] == "eil51" and data["optimum"] == 426
    assert sorted(data["tour"]) == list(range(1, 52)) and data["tour"][0] == 1
    assert data["gap"] == pytest.approx(data["length"] / 426 - 1)
    coords = read_tsp(path).coords
    tour = np.array(data["tour"]) - 1
    pairs = zip(tour, np.roll(tour, -1), strict=True)
    assert data["length"] == sum(tsplib_distance(coords[a], coords[b], "EUC_2D") for a, b in pairs)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "1,1"], "--start/--goal apply to grid maps"),
        (["--optimum", "-1"], "'optimum' must be a number > 0"),
        (["--variant", "no-such"], "unknown variant 'no-such'"),
    ],
)
def test_cli_tsp_errors_are_one_line(monkeypatch, capsys, shared_data, args, message):
    path = str(shared_data / "tsplib" / "eil51.tsp")
    code, _, err = _cli(monkeypatch, capsys, "solve", path, "--iterations", "1", *args)
    assert code == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err


def test_cli_grid_map_without_start_is_a_clear_error(monkeypatch, capsys, tmp_path):
    (tmp_path / "g.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    code, _, err = _cli(monkeypatch, capsys, "solve", str(tmp_path / "g.map"))
    assert code == 2 and "a grid map needs --start X,Y and --goal X,Y" in err


def test_edges_of_routes_is_edges_of_for_each_tour(eil51):
    rng = np.random.default_rng(0)
    routes = [rng.permutation(eil51.n_nodes) for _ in range(4)]
    edges, counts = eil51.edges_of_routes(routes)
    each = [eil51.edges_of(r) for r in routes]
    assert counts.tolist() == [e.size for e in each]
    assert np.array_equal(edges, np.concatenate(each))
