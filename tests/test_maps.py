"""Map and scenario parsing, the grid's move rules, and the exact reference planner."""

from pathlib import Path

import numpy as np
import pytest

import acokit
from acokit.grid import Grid, GridProblem, astar, octile, read_map, read_scenarios
from acokit.grid.walk import DIRS, SQRT2, move_bits, walk_colony


def write(tmp_path: Path, text: str, name: str = "m.map") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_movingai_map_is_read_with_x_column_y_row(tmp_path):
    grid = read_map(write(tmp_path, "type octile\nheight 2\nwidth 3\nmap\n..@\nT..\n"))
    assert (grid.width, grid.height) == (3, 2)
    assert not grid.is_free((2, 0)) and not grid.is_free((0, 1))
    assert grid.is_free((1, 0)) and grid.is_free((2, 1))


def test_ascii_and_numpy_maps_agree():
    text = "..@\n#.."
    from_text = Grid.from_ascii(text)
    from_array = Grid.from_array(np.array([[0, 0, 1], [1, 0, 0]]))
    assert from_text == from_array
    assert Grid.from_ascii(from_text.to_ascii()) == from_text


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("type octile\nheight x\nwidth 3\nmap\n...\n", "whole numbers"),
        ("type octile\nwidth 3\nheight 1\nmap\n...\n", "header must be"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "line 6 has 2 cells, expected 3"),
        ("type octile\nheight 1\nwidth 3\nmap\n.x.\n", "unknown character 'x'"),
        ("type octile\nheight 0\nwidth 0\nmap\n", "size must be"),
        ("type octile\nheight 100000\nwidth 100000\nmap\n", "size must be"),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n", "has 1 rows, header says height 3"),
        ("", "no rows"),
        ("...\n..\n", "line 2 has 2 cells, expected 3"),
    ],
)
def test_malformed_maps_are_refused_with_the_reason(tmp_path, text, message):
    with pytest.raises(acokit.MapError, match=message):
        read_map(write(tmp_path, text))


def test_missing_map_file_is_named(tmp_path):
    with pytest.raises(acokit.MapError, match="map file not found"):
        read_map(tmp_path / "nope.map")


def test_map_array_with_nan_is_refused():
    with pytest.raises(acokit.MapError, match="NaN"):
        Grid.from_array(np.array([[0.0, np.nan]]))


def test_points_outside_or_on_obstacles_are_refused():
    grid = Grid.from_ascii("..\n.@")
    with pytest.raises(acokit.MapError, match=r"start \(2, 0\) is outside"):
        GridProblem(grid, (2, 0), (0, 0))
    with pytest.raises(acokit.MapError, match=r"goal \(1, 1\) is on an obstacle"):
        GridProblem(grid, (0, 0), (1, 1))


def test_moves_follow_the_corner_rules():
    grid = Grid.from_ascii(".@\n..")
    diagonal = 1  # slot of (+1, +1)
    assert tuple(DIRS[diagonal]) == (1, 1)
    strict = GridProblem(grid, (0, 0), (1, 1), corner="strict")
    assert strict.neighbors[strict.node((0, 0)), diagonal] == -1
    for corner in ("one-side", "any"):
        p = GridProblem(grid, (0, 0), (1, 1), corner=corner)
        assert p.neighbors[p.node((0, 0)), diagonal] == p.node((1, 1))
    blocked_both = Grid.from_ascii(".@\n@.")
    assert GridProblem(blocked_both, (0, 0), (1, 1), "one-side").neighbors[0, diagonal] == -1
    assert GridProblem(blocked_both, (0, 0), (1, 1), "any").neighbors[0, diagonal] == 3


def test_problems_of_one_map_share_its_tables_and_an_edited_map_gets_its_own():
    grid = Grid.from_ascii("...\n.@.\n...")
    a, b = GridProblem(grid, (0, 0), (2, 2)), GridProblem(Grid(grid.free.copy()), (2, 2), (0, 0))
    assert a.neighbors is b.neighbors and a.costs is b.costs  # same content, same tables
    assert GridProblem(grid, (0, 0), (2, 2), corner="any").neighbors is not a.neighbors
    with pytest.raises(ValueError, match="read-only"):
        a.costs[0, 0] = 0.0
    free = grid.free.copy()
    free[1, 1] = True  # the obstacle cleared: (0, 0) -> (1, 1) becomes legal
    c = GridProblem(Grid(free), (0, 0), (2, 2))
    assert c.neighbors[0, 1] == 4 and a.neighbors[0, 1] == -1
    assert c.n_free == 9 and a.n_free == 8


def test_move_bits_match_the_move_table_and_refuse_one_that_is_not_a_grids():
    p = GridProblem(Grid.from_ascii("...\n.@.\n..."), (0, 0), (2, 2), corner="any")
    for node in range(p.n_nodes):
        for slot in range(8):
            assert bool(p.moves[node] >> slot & 1) == (p.neighbors[node, slot] >= 0)
    wrapped = p.neighbors.copy()
    wrapped[2, 0] = 3  # (+1, 0) from the end of row 0 onto the start of row 1
    with pytest.raises(ValueError, match="slot 0 does not move by"):
        move_bits(wrapped, p.width)
    with pytest.raises(ValueError, match="not an"):
        move_bits(p.neighbors, 4)
    with pytest.raises(ValueError, match="read-only"):
        p.neighbors[0, 0] = -1  # the kernel's move bits are built from it once
    with pytest.raises(ValueError, match="read-only"):
        p.moves[0] = 0
    with pytest.raises(AttributeError):
        p.neighbors = wrapped


def test_the_walk_kernel_refuses_inputs_of_another_shape():
    p = GridProblem(Grid.from_ascii("...\n.@.\n..."), (0, 0), (2, 2))
    tau = np.ones((p.n_nodes, 8))
    args = dict(alpha=1.0, q0=0.0, xi=0.0, tau0=0.0, start=p.start, goal=p.goal, n_ants=2,
                max_steps=20, dead_end=0, capacity=p.n_free, rng=np.random.default_rng(0))  # fmt: skip
    with pytest.raises(ValueError, match="move_bits"):
        walk_colony(p.moves, tau, tau, np.ones((9, 8)), width=4, **args)
    with pytest.raises(ValueError, match="move_bits"):
        walk_colony(p.neighbors, tau, tau, np.ones((9, 8)), width=3, **args)
    with pytest.raises(ValueError, match=r"turn must have shape \(9, 8\)"):
        walk_colony(p.moves, tau, tau, np.ones((8, 8)), width=3, **args)
    with pytest.raises(ValueError, match="eta_beta"):
        walk_colony(p.moves, tau, tau[:-1], np.ones((9, 8)), width=3, **args)
    bad = np.full(9, 0xFF, dtype=np.uint8)  # every move legal everywhere, even off the grid
    with pytest.raises(ValueError, match="leaves the grid"):
        walk_colony(bad, tau, tau, np.ones((9, 8)), width=3, **args | {"n_ants": 30})


def test_octile_is_the_empty_grid_optimum():
    p = GridProblem(Grid.from_ascii("\n".join(["......"] * 4)), (0, 0), (5, 3))
    assert astar(p)[0] == pytest.approx(octile(5, 3)) == pytest.approx(2 + 3 * SQRT2)


def test_astar_reports_unreachable_goals():
    p = GridProblem(Grid.from_ascii(".@.\n.@.\n.@."), (0, 0), (2, 2))
    length, route = astar(p)
    assert length == float("inf") and route is None


def _scenario_files(shared_data: Path):
    return sorted(shared_data.glob("*/scen/*.scen")) + [shared_data / "bench" / "bench.scen"]


def test_every_bundled_scenario_optimum_is_reproduced_by_astar(shared_data):
    checked = 0
    for scen in _scenario_files(shared_data):
        maps = scen.parent.parent / "maps" if scen.parent.name == "scen" else scen.parent
        grids: dict[str, Grid] = {}
        for s in read_scenarios(scen):
            grid = grids.setdefault(s.map_name, read_map(maps / s.map_name))
            assert (grid.width, grid.height) == (s.width, s.height)
            length, route = astar(GridProblem(grid, s.start, s.goal))
            assert length == pytest.approx(s.optimal_length, abs=1e-6), (scen.name, s)
            checked += 1
    assert checked > 2000


def test_bad_scenario_lines_are_named(tmp_path):
    path = write(tmp_path, "version 1\n0\tm.map\t3\t3\t0\t0\n", "x.scen")
    with pytest.raises(acokit.MapError, match="line 2 has 6 fields"):
        read_scenarios(path)
