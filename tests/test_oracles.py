"""acokit's paths and the bundled optima against an oracle that shares no code with acokit
(tests/oracle.py: a Dijkstra written from the move rules, reading the map files itself).

* Every line of every bundled scenario file (Moving AI, the bug-trap set, the bench maps and
  acokit's own datasets): the published ``optimal_length`` is the oracle's optimum.
* On every scenario file, ACO paths (spread over its lines) are legal, of the reported length
  and turns, and never shorter than the optimum; acokit's own A* agrees with the oracle.
"""

import math
from pathlib import Path

import pytest
from oracle import check_path, dijkstra, graph, read_free

import acokit

TESTS = Path(__file__).resolve().parent
PACKAGE_DATA = TESTS.parent / "src" / "acokit" / "data" / "datasets"
SCENARIO_FILES = sorted(TESTS.glob("data/*/scen/*.scen")) + [TESTS / "data/bench/bench.scen"] + \
    sorted(PACKAGE_DATA.glob("*/scen/*.scen"))  # fmt: skip
#: ACO runs per scenario file (spread over its lines) and their budget.
ACO_PER_FILE, ANTS, ITERATIONS = 12, 8, 4


def scenario_lines(scen: Path) -> list[tuple[Path, tuple, tuple, float]]:
    """(map file, start, goal, published optimum) of each line, parsed here, not by acokit."""
    out = []
    for line in scen.read_text().splitlines()[1:]:
        if line.strip():
            f = line.split("\t")
            name = Path(f[1]).name
            path = next(p for p in (scen.parent / name, scen.parent.parent / "maps" / name)
                        if p.is_file())  # fmt: skip
            out.append((path, (int(f[4]), int(f[5])), (int(f[6]), int(f[7])), float(f[8])))
    return out


def test_every_bundled_scenario_file_is_found():
    names = {p.parent.parent.name if p.parent.name == "scen" else p.parent.name
             for p in SCENARIO_FILES}  # fmt: skip
    assert {"movingai", "mpd32", "bench", "10x10", "15x15", "20x20", "instance1"} <= names
    assert sum(len(scenario_lines(s)) for s in SCENARIO_FILES) > 2500


@pytest.mark.parametrize("scen", SCENARIO_FILES, ids=lambda p: p.name)
def test_published_optima_are_the_oracles_optima(scen):
    graphs = {}
    for map_path, start, goal, published in scenario_lines(scen):
        if map_path not in graphs:
            free = read_free(map_path)
            graphs[map_path] = free, graph(free)
        free, moves = graphs[map_path]
        found = dijkstra(free, start, goal, moves=moves)
        assert math.isclose(found, published, rel_tol=1e-7, abs_tol=1e-6), (start, goal)


@pytest.mark.parametrize("scen", SCENARIO_FILES, ids=lambda p: p.name)
def test_aco_paths_on_each_scenario_file_pass_the_oracle(scen):
    lines = scenario_lines(scen)
    picked = lines[:: max(1, len(lines) // ACO_PER_FILE)][:ACO_PER_FILE]
    for k, (map_path, start, goal, published) in enumerate(picked):
        r = acokit.solve(map_path, start, goal, variant="pfaco", ants=ANTS,
                         iterations=ITERATIONS, seed=k)  # fmt: skip
        assert r.success, (map_path.name, start, goal, r.reason)  # PFACO backtracks
        optimum = check_path(read_free(map_path), r.path, start, goal, "strict", r.length, r.turns)
        assert math.isclose(r.optimum, optimum, rel_tol=1e-12), "acokit's A* differs"
        assert math.isclose(optimum, published, rel_tol=1e-7, abs_tol=1e-6)


def test_the_oracle_itself_on_values_computed_by_hand():
    open3 = [[True] * 3 for _ in range(3)]
    assert dijkstra(open3, (0, 0), (2, 2)) == pytest.approx(2 * math.sqrt(2))
    corner = read_free_text(".@\n..")
    assert dijkstra(corner, (0, 0), (1, 1), "strict") == 2.0  # the diagonal cuts the corner
    assert dijkstra(corner, (0, 0), (1, 1), "one-side") == pytest.approx(math.sqrt(2))
    assert dijkstra(read_free_text(".@.\n.@."), (0, 0), (2, 0)) == math.inf
    with pytest.raises(AssertionError, match="illegal move"):
        check_path(corner, [[0, 0], [1, 1]], (0, 0), (1, 1), "strict", math.sqrt(2), 0)
    with pytest.raises(AssertionError, match="illegal move"):
        check_path(open3, [[0, 0], [2, 2]], (0, 0), (2, 2), "strict", 2.0, 0)
    with pytest.raises(AssertionError):  # a wrong length is caught
        check_path(open3, [[0, 0], [1, 0], [2, 0]], (0, 0), (2, 0), "strict", 2.5, 0)
    with pytest.raises(AssertionError):  # a wrong turn count is caught
        check_path(open3, [[0, 0], [1, 0], [2, 1]], (0, 0), (2, 1), "strict", 1 + math.sqrt(2), 0)


def read_free_text(text: str) -> list[list[bool]]:
    return [[c == "." for c in row] for row in text.split("\n")]
