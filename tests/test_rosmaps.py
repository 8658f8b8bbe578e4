"""ROS map_server maps (YAML + PGM/PNG) and plain images: read as map_server reads them, world
coordinates in metres both ways, inflation by the robot's radius, unknown cells, the bundled
SLAM map solved end to end, and one-line errors. Every expected cell is computed by hand here
(with the arithmetic in the comments); the end-to-end test reads the map with its own PGM
parser, inflates by brute force and checks against its own Dijkstra."""

from __future__ import annotations

import heapq
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from cli_runner import run_cli
from PIL import Image

import acokit
from acokit.grid import Frame, Grid, read_image, read_ros_map

DATA = Path(__file__).resolve().parent / "data" / "rosmaps"
SANDBOX = DATA / "tb3_sandbox.yaml"
F, B = True, False  # free, blocked: readable grids below


def pgm(path: Path, rows: list[list[int]]) -> Path:
    """A binary 8-bit PGM written byte by byte (no image library)."""
    h, w = len(rows), len(rows[0])
    path.write_bytes(f"P5\n{w} {h}\n255\n".encode() + bytes(v for row in rows for v in row))
    return path


def ros_yaml(path: Path, image: str, **keys) -> Path:
    """A map_server YAML; defaults: 0.5 m cells at the origin, tb3_sandbox's thresholds."""
    values = {"image": image, "resolution": 0.5, "origin": "[0.0, 0.0, 0.0]", "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196, **keys}  # fmt: skip
    path.write_text("".join(f"{k}: {v}\n" for k, v in values.items() if v is not None))
    return path


# Grey values and their occupancy p = (255 - v) / 255 against 0.65 and 0.196:
#   0 -> 1.0 occupied; 254 -> 0.0039 free; 205 -> 0.19608 unknown (not < 0.196);
#   89 -> 0.65098 occupied; 90 -> 0.64706 unknown; 255 -> 0 free.
GREYS = [[0, 254, 205], [89, 90, 255]]


def test_trinary_map_is_read_as_map_server_publishes_it(tmp_path):
    pgm(tmp_path / "m.pgm", GREYS)
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.pgm"))
    assert occ.values.tolist() == [[100, 0, -1], [100, -1, 0]]  # rows as the image's
    assert occ.ros_data().tolist() == [100, -1, 0, 100, 0, -1]  # OccupancyGrid: bottom row first
    grid = occ.grid()
    assert grid.free.tolist() == [[B, F, B], [B, B, F]]
    assert grid.unknown.tolist() == [[B, B, F], [B, F, B]]
    assert grid.occupied().tolist() == [[F, B, B], [F, B, B]]
    assert grid.frame == Frame(0.5, (0.0, 0.0)) and grid.name == "m.yaml"
    assert acokit.read_map(tmp_path / "m.yaml") == grid  # read_map dispatches on .yaml


def test_negate_reads_white_as_occupied(tmp_path):
    # p = v / 255: 0 -> 0 free; 254, 205, 255 -> occupied; 89 -> 0.349, 90 -> 0.353 unknown
    pgm(tmp_path / "m.pgm", GREYS)
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", negate=1))
    assert occ.values.tolist() == [[0, 100, 100], [-1, -1, 100]]


def test_thresholds_come_from_the_yaml(tmp_path):
    # occupied 0.5, free 0.4: 120 -> p 0.529 occupied, 140 -> 0.451 unknown, 160 -> 0.373 free
    pgm(tmp_path / "m.pgm", [[120, 140, 160]])
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", occupied_thresh=0.5,
                                free_thresh=0.4))  # fmt: skip
    assert occ.values.tolist() == [[100, -1, 0]]


def test_scale_mode_scales_between_thresholds_and_transparency_is_unknown(tmp_path):
    # free 0.2, occupied 0.7; grey 115: p = 140/255 = 0.54902, rint(100 * 0.34902 / 0.5) = 70.
    # Alpha 128 (not opaque) is unknown whatever the grey; alpha is not averaged in this mode.
    rgba = np.array([[[0, 0, 0, 255], [115, 115, 115, 255], [255, 255, 255, 255],
                      [0, 0, 0, 128]]], dtype=np.uint8)  # fmt: skip
    Image.fromarray(rgba, "RGBA").save(tmp_path / "m.png")
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.png", mode="scale", occupied_thresh=0.7,
                                free_thresh=0.2))  # fmt: skip
    assert occ.values.tolist() == [[100, 70, 0, -1]]
    assert occ.occupied.tolist() == [[True, False, False, False]]
    assert occ.unknown.tolist() == [[False, True, False, True]]  # between thresholds: unknown


def test_trinary_mode_averages_alpha_in_as_nav2_does(tmp_path):
    # mean of R, G, B, A: black opaque -> 255/4/255 = 0.25, p = 0.75 occupied; white fully
    # transparent -> shade 0.75, p = 0.25 unknown; white opaque -> free
    rgba = np.array([[[0, 0, 0, 255], [255, 255, 255, 0], [255, 255, 255, 255]]], dtype=np.uint8)
    Image.fromarray(rgba, "RGBA").save(tmp_path / "m.png")
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.png"))
    assert occ.values.tolist() == [[100, -1, 0]]


def test_colour_pixels_are_averaged(tmp_path):
    # (255, 0, 0): mean 85, p = 170/255 = 0.667 occupied; (255, 255, 0): mean 170, p = 0.333
    # unknown; (255, 255, 255) free
    rgb = np.array([[[255, 0, 0], [255, 255, 0], [255, 255, 255]]], dtype=np.uint8)
    Image.fromarray(rgb, "RGB").save(tmp_path / "m.png")
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.png"))
    assert occ.values.tolist() == [[100, -1, 0]]


def test_raw_mode_takes_the_pixel_value_and_ignores_negate(tmp_path):
    # values 0..100 are occupancy percents, above 100 unknown; acokit's classes use p = v / 100
    # against 0.65 / 0.196: 0 free, 50 and 65 unknown, 66 and 100 occupied, 101 and 255 unknown
    pgm(tmp_path / "m.pgm", [[0, 50, 65, 66, 100, 101, 255]])
    for negate in (0, 1):
        occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", mode="raw", negate=negate))
        assert occ.values.tolist() == [[0, 50, 65, 66, 100, -1, -1]]
        assert occ.occupied.tolist() == [[B, B, B, F, F, B, B]]
        assert occ.grid().free.tolist() == [[F, B, B, B, B, B, B]]


def test_image_path_is_relative_to_the_yaml_not_the_working_directory(tmp_path, monkeypatch):
    (tmp_path / "maps" / "img").mkdir(parents=True)
    pgm(tmp_path / "maps" / "img" / "m.pgm", GREYS)
    relative = ros_yaml(tmp_path / "maps" / "rel.yaml", "img/m.pgm")
    absolute = ros_yaml(tmp_path / "abs.yaml", str(tmp_path / "maps" / "img" / "m.pgm"))
    monkeypatch.chdir(tmp_path / "maps" / "img")  # a working directory that would mislead
    assert read_ros_map(relative).values.tolist() == [[100, 0, -1], [100, -1, 0]]
    assert read_ros_map(absolute).values.tolist() == [[100, 0, -1], [100, -1, 0]]


def test_a_missing_mode_is_trinary_and_negate_may_be_a_bool(tmp_path):
    pgm(tmp_path / "m.pgm", GREYS)
    occ = read_ros_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", negate="false", mode=None))
    assert occ.values.tolist() == [[100, 0, -1], [100, -1, 0]]


def test_plain_images_use_ros1_defaults_or_a_threshold(tmp_path, monkeypatch, capsys):
    # no YAML: occupied 0.65, free 0.196, cells only
    pgm(tmp_path / "m.pgm", GREYS)
    grid = acokit.read_map(tmp_path / "m.pgm")
    assert grid.frame is None and grid.free.tolist() == [[B, F, B], [B, B, F]]
    # --threshold 0.5: one value is both thresholds, 205 (p 0.196) and 90 (p 0.647) split
    assert read_image(tmp_path / "m.pgm", 0.5, 0.5).grid().free.tolist() == [[B, F, F], [B, B, F]]
    pgm(tmp_path / "corridor.pgm", [[255, 205, 255]])
    args = ["solve", tmp_path / "corridor.pgm", "--start", "0,0", "--goal", "2,0", "--json"]
    code, _, _ = run_cli(monkeypatch, capsys, *args)
    assert code == 1  # 205 is unknown, blocked
    code, out, _ = run_cli(monkeypatch, capsys, *args, "--threshold", "0.5,0.3")
    assert code == 0 and json.loads(out)["length"] == 2 and "path_m" not in json.loads(out)


# ----------------------------------------------------------------------- world <-> cell


def frame_grid() -> Grid:
    """4 cells wide, 3 high, 0.5 m cells, origin (-1, 2): x in [-1, 1), y in [2, 3.5)."""
    return Grid(free=np.ones((3, 4), dtype=bool), name="f", frame=Frame(0.5, (-1.0, 2.0)))


def test_cell_centres_in_metres_by_hand():
    grid = frame_grid()
    # bottom-left cell (x 0, y 2 = last row): (-1 + 0.25, 2 + 0.25)
    # top-right cell (3, 0): (-1 + 3.5 * 0.5, 2 + (3 - 0 - 0.5) * 0.5) = (0.75, 3.25)
    # cell (1, 1): (-1 + 0.75, 2 + 1.5 * 0.5) = (-0.25, 2.75)
    assert grid.to_world([(0, 2), (3, 0), (1, 1)]).tolist() == [[-0.75, 2.25], [0.75, 3.25],
                                                                 [-0.25, 2.75]]  # fmt: skip


def test_world_points_to_cells_by_hand():
    grid = frame_grid()
    assert grid.to_cell((-0.75, 2.25)) == (0, 2)
    assert grid.to_cell((-1.0, 2.0)) == (0, 2)  # the origin: lower-left corner of cell (0, 2)
    assert grid.to_cell((0.99, 3.49)) == (3, 0)
    # on an edge: column floor(1.0 / 0.5) = 2, map row floor(0.5 / 0.5) = 1 -> y = 3 - 1 - 1 = 1
    assert grid.to_cell((0.0, 2.5)) == (2, 1)
    for outside in ((1.0, 2.0), (-1.0001, 2.0), (0.0, 3.5), (0.0, 1.99)):
        with pytest.raises(acokit.MapError, match=r"outside map 'f' \(x in \[-1, 1\), y in "
                                                  r"\[2, 3.5\) m\)"):  # fmt: skip
            grid.to_cell(outside, "start")
    cells = [(x, y) for x in range(4) for y in range(3)]
    assert [grid.to_cell(tuple(p)) for p in grid.to_world(cells)] == cells


def test_decimal_metres_on_an_edge_land_on_the_cell_they_name():
    # x -9.65 on a 0.05 m map at -10: (-9.65 + 10) / 0.05 = 7 exactly, 6.999999999999993 in
    # binary; the point is on the edge of columns 6 and 7 and belongs to 7. y 0.3 on a 0.1 m
    # map at 0: 0.3 / 0.1 = 2.9999999999999996, map row 3
    grid = Grid(free=np.ones((384, 384), dtype=bool), frame=Frame(0.05, (-10.0, -10.0)))
    assert (-9.65 + 10) / 0.05 < 7 and 0.3 / 0.1 < 3
    assert grid.to_cell((-9.65, 0.0)) == (7, 383 - 200)
    grid = Grid(free=np.ones((5, 5), dtype=bool), frame=Frame(0.1))
    assert grid.to_cell((0.0, 0.3)) == (0, 4 - 3)


# ----------------------------------------------------------------------- inflation, unknown


def test_inflation_blocks_cells_within_the_radius_centre_to_centre():
    blocked = np.zeros((9, 9), dtype=bool)
    blocked[4, 4] = True
    grid = Grid.from_array(blocked)
    # lattice points with dx^2 + dy^2 <= r^2 around the obstacle, less the obstacle itself:
    # r 1: the 4 orthogonal; 1.5: + 4 diagonals (1.414); 2: + 4 at distance 2;
    # 2.25: + 8 at sqrt(5) = 2.236; 3: 29 points (7 + 2*5 + 2*5 + 2) - 1 = 28
    for radius, count in ((0.9, 0), (1, 4), (1.5, 8), (2, 12), (2.25, 20), (3, 28)):
        robot = grid.for_robot(radius)
        assert int((~robot.free).sum()) - 1 == count, radius
        assert int(robot.inflated.sum()) == count if count else robot.inflated.sum() == 0
    ring = grid.for_robot(1.5).free
    assert ring[2:7, 2:7].tolist() == [[F, F, F, F, F], [F, B, B, B, F], [F, B, B, B, F],
                                       [F, B, B, B, F], [F, F, F, F, F]]  # fmt: skip


def test_inflation_in_metres_keeps_decimal_radii(tmp_path):
    # 0.3 m at 0.1 m a cell is 3 cells (2.9999999999999996 in binary): the 28 cells above
    rows = [[255] * 9 for _ in range(9)]
    rows[4][4] = 0
    pgm(tmp_path / "m.pgm", rows)
    grid = acokit.read_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", resolution=0.1))
    r = acokit.solve(grid, (0.05, 0.05), (0.85, 0.85), units="m", inflate=0.3, ants=4,
                     iterations=2)  # fmt: skip
    assert r.success and (0.3 / 0.1) < 3
    robot = grid.for_robot(0.3 / 0.1)
    assert int(robot.inflated.sum()) == 28


def test_unknown_cells_and_the_border_do_not_inflate(tmp_path):
    # an unknown cell at (1, 1) and an obstacle at (4, 1); radius 1 blocks the obstacle's 4
    # neighbours only, not the unknown cell's, nor the cells along the border
    pgm(tmp_path / "m.pgm", [[255] * 6, [255, 205, 255, 255, 0, 255], [255] * 6])
    grid = acokit.read_map(ros_yaml(tmp_path / "m.yaml", "m.pgm"))
    for unknown, open_unknown in (("blocked", B), ("free", F)):
        robot = grid.for_robot(1, unknown)
        assert robot.free.tolist() == [[F, F, F, F, B, F], [F, open_unknown, F, B, B, B],
                                       [F, F, F, F, B, F]]  # fmt: skip


def test_unknown_blocked_or_free_decides_a_corridor(tmp_path, monkeypatch, capsys):
    # free | unknown | free in a row of 0.5 m cells: x 0.25 -> x 1.25 crosses the unknown cell
    pgm(tmp_path / "m.pgm", [[255, 205, 255]])
    path = ros_yaml(tmp_path / "m.yaml", "m.pgm")
    args = ["solve", path, "--start", "0.25,0.25", "--goal", "1.25,0.25", "--json"]
    code, out, _ = run_cli(monkeypatch, capsys, *args)
    assert code == 1 and "unreachable" in json.loads(out)["reason"]
    code, out, _ = run_cli(monkeypatch, capsys, *args, "--unknown", "free")
    data = json.loads(out)
    assert code == 0 and data["path"] == [[0, 0], [1, 0], [2, 0]]
    assert data["path_m"] == [[0.25, 0.25], [0.75, 0.25], [1.25, 0.25]]
    assert data["length"] == 2 and data["length_m"] == 1.0 and data["optimum_m"] == 1.0


def test_python_solve_takes_metres_and_reports_both(tmp_path):
    # 3 x 2 free map, 0.5 m cells, origin (1, -1): world (1.25, -0.75) is cell (0, 1),
    # (2.25, -0.25) is cell (2, 0); the optimum is one diagonal and one straight move
    pgm(tmp_path / "m.pgm", [[255] * 3, [255] * 3])
    grid = acokit.read_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", origin="[1.0, -1.0, 0.0]"))
    r = acokit.solve(grid, (1.25, -0.75), (2.25, -0.25), units="m", ants=5, iterations=3)
    assert r.path[0] == [0, 1] and r.path[-1] == [2, 0]
    assert r.optimum == pytest.approx(1 + math.sqrt(2))
    assert r.optimum_m == pytest.approx(0.5 * (1 + math.sqrt(2)))
    assert r.length_m == r.length * 0.5 and r.path_m[0] == [1.25, -0.75]
    cells = acokit.solve(grid, (0, 1), (2, 0), ants=5, iterations=3)  # default: cells
    assert cells.path == r.path and cells.path_m == r.path_m


# ----------------------------------------------------------------------- the bundled SLAM map


def read_pgm(path: Path) -> np.ndarray:
    """An 8-bit binary PGM by hand: magic, width, height, maxval (comments skipped), bytes."""
    data = path.read_bytes()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end : end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert magic == b"P5" and maxval == 255
    return np.frombuffer(data[pos + 1 : pos + 1 + w * h], dtype=np.uint8).reshape(h, w)


def inflated_free(pixels: np.ndarray, radius: int) -> np.ndarray:
    """Free cells of a trinary map (thresholds 0.65 / 0.196, unknown blocked) less every cell
    within ``radius`` cells (centre to centre, dx^2 + dy^2 <= r^2) of an occupied one."""
    p = (255 - pixels.astype(np.int64)) / 255
    occupied, free = p > 0.65, p < 0.196
    near = np.zeros_like(occupied)
    h, w = occupied.shape
    ys, xs = np.nonzero(occupied)
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            if dx * dx + dy * dy <= radius * radius:
                ok = (ys + dy >= 0) & (ys + dy < h) & (xs + dx >= 0) & (xs + dx < w)
                near[ys[ok] + dy, xs[ok] + dx] = True
    return free & ~near


def legal(free: np.ndarray, a, b) -> bool:
    """One 8-connected move on free cells; a diagonal needs both side cells free."""
    (ax, ay), (bx, by) = a, b
    dx, dy = bx - ax, by - ay
    if max(abs(dx), abs(dy)) != 1 or not (free[ay, ax] and free[by, bx]):
        return False
    return dx == 0 or dy == 0 or (free[ay, bx] and free[by, ax])


def dijkstra(free: np.ndarray, start, goal) -> float:
    h, w = free.shape
    dist, heap = {start: 0.0}, [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nxt = (x + dx, y + dy)
                if 0 <= nxt[0] < w and 0 <= nxt[1] < h and legal(free, (x, y), nxt):
                    nd = d + (math.sqrt(2) if dx and dy else 1.0)
                    if nd < dist.get(nxt, math.inf):
                        dist[nxt] = nd
                        heapq.heappush(heap, (nd, nxt))
    return math.inf


def test_the_bundled_slam_map_is_solved_in_metres_through_the_cli(monkeypatch, capsys):
    # tb3_sandbox: 384 x 384 pixels, 0.05 m, origin (-10, -10). Start (-2, -0.5) m: column
    # (-2 + 10) / 0.05 = 160, map row (-0.5 + 10) / 0.05 = 190, so y = 383 - 190 = 193.
    # Goal (2, 0.5) m: column 240, map row 210, y = 173. Radius 0.15 m = 3 cells.
    start, goal = (160, 193), (240, 173)
    code, out, err = run_cli(monkeypatch, capsys, "solve", SANDBOX, "--start", "-2,-0.5",
                             "--goal", "2,0.5", "--inflate", "0.15", "--ants", "10",
                             "--iterations", "5", "--json", "-q")  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    free = inflated_free(read_pgm(DATA / "tb3_sandbox.pgm"), 3)
    path = [tuple(p) for p in data["path"]]
    assert path[0] == start and path[-1] == goal
    moves = list(zip(path[:-1], path[1:], strict=True))
    assert all(legal(free, a, b) for a, b in moves)  # legal on the inflated map
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in moves)
    optimum = dijkstra(free, start, goal)
    assert data["length"] == pytest.approx(length, abs=1e-9)
    assert data["optimum"] == pytest.approx(optimum, abs=1e-9) and length >= optimum - 1e-9
    assert data["resolution"] == 0.05
    assert data["length_m"] == pytest.approx(0.05 * length, abs=1e-12)
    assert data["optimum_m"] == pytest.approx(0.05 * optimum, abs=1e-12)
    for (x, y), (wx, wy) in zip(path, data["path_m"], strict=True):  # cell centres, y up
        assert (wx, wy) == pytest.approx((-10 + (x + 0.5) * 0.05, -10 + (384 - y - 0.5) * 0.05))
    assert free.sum() < acokit.read_map(SANDBOX).free.sum()  # the inflation blocked cells


def test_the_summary_line_reports_metres_beside_cells(monkeypatch, capsys):
    code, out, _ = run_cli(monkeypatch, capsys, "solve", SANDBOX, "--start", "160,193",
                           "--goal", "240,173", "--inflate", "3", "--cells", "--ants", "5",
                           "--iterations", "2", "-q")  # fmt: skip
    assert code == 0
    assert " m = " in out and "cells, optimum 4.414 m (gap +" in out and " m)," in out


# ----------------------------------------------------------------------- bad input


def bad_maps(tmp_path: Path) -> dict[str, Path]:
    pgm(tmp_path / "ok.pgm", GREYS)
    Image.new("CMYK", (3, 2)).save(tmp_path / "cmyk.tiff")
    (tmp_path / "wide.pgm").write_bytes(b"P5\n8193 1\n255\n" + bytes([255]) * 8193)
    return {
        "missing image": ros_yaml(tmp_path / "a.yaml", "nope.pgm"),
        "image mode": ros_yaml(tmp_path / "b.yaml", "cmyk.tiff"),
        "image size": ros_yaml(tmp_path / "c.yaml", "wide.pgm"),
        "occupied_thresh": ros_yaml(tmp_path / "d.yaml", "ok.pgm", occupied_thresh=1.5),
        "free_thresh": ros_yaml(tmp_path / "e.yaml", "ok.pgm", free_thresh=-0.1),
        "order": ros_yaml(tmp_path / "f.yaml", "ok.pgm", free_thresh=0.8),
        "mode": ros_yaml(tmp_path / "g.yaml", "ok.pgm", mode="fancy"),
        "yaw": ros_yaml(tmp_path / "h.yaml", "ok.pgm", origin="[0, 0, 0.5]"),
        "missing key": ros_yaml(tmp_path / "i.yaml", "ok.pgm", resolution=None),
        "resolution": ros_yaml(tmp_path / "j.yaml", "ok.pgm", resolution=-1),
        "not yaml": (tmp_path / "k.yaml").write_text("image: [\n") and tmp_path / "k.yaml",
        "not an image": ros_yaml(tmp_path / "l.yaml", "l.yaml"),
    }


@pytest.mark.parametrize(("case", "message"), [
    ("missing image", r"'image' names .*nope\.pgm, which is not a file"),
    ("image mode", r"pixel mode 'CMYK': a map image must be greyscale, RGB or a palette"),
    ("image size", r"wide\.pgm is 8193x1 pixels: a map must have 1\.\.8192 pixels a side"),
    ("occupied_thresh", r"'occupied_thresh' must be a probability in \[0, 1\]: 1\.5"),
    ("free_thresh", r"'free_thresh' must be a probability in \[0, 1\]: -0\.1"),
    ("order", r"'free_thresh' must be <= 'occupied_thresh': 0\.8 > 0\.65"),
    ("mode", r"'mode' must be one of trinary, scale, raw: 'fancy'"),
    ("yaw", r"'origin' yaw must be 0 \(rotated maps are not supported\): 0\.5"),
    ("missing key", r"lacks the key 'resolution'"),
    ("resolution", r"'resolution' must be a number of metres per pixel > 0: -1"),
    ("not yaml", r"is not valid YAML"),
    ("not an image", r"is not an image Pillow can read"),
])  # fmt: skip
def test_bad_maps_are_one_line_errors_naming_the_key(tmp_path, monkeypatch, capsys, case, message):
    path = bad_maps(tmp_path)[case]
    code, out, err = run_cli(monkeypatch, capsys, "solve", path, "--start", "0.25,0.25",
                             "--goal", "0.75,0.75")  # fmt: skip
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("acokit: error: map ")
    assert re.search(message, err), err


@pytest.mark.parametrize(("args", "message"), [
    (["--start", "-2.475,-0.5", "--goal", "2,0.5", "--inflate", "0.15"],
     # column (-2.475 + 10) / 0.05 = 150.5 -> 150; y -0.5 is an edge: map row 190, y 193;
     # pixel (148, 194) is black, sqrt(2^2 + 1^2) = 2.24 cells away
     r"start \(150, 193\) \(cell centre \(-2\.475, -0\.475\) m\) is within the robot radius "
     r"0\.15 m \(3 cells\) of the obstacle cell \(148, 194\) of map 'tb3_sandbox\.yaml' "
     r"\(inflated\)"),
    (["--start", "-2,-0.5", "--goal", "0,0"],
     r"goal \(200, 183\) \(cell centre \(0\.025, 0\.025\) m\) is on a cell of unknown occupancy"),
    (["--start", "-2,-0.5", "--goal", "9.2,0"], r"goal \(9\.2, 0\) m is outside map "
                                                r"'tb3_sandbox\.yaml' \(x in \[-10, 9\.2\)"),
    (["--start", "-2,-0.5", "--goal", "2,nan"], r"must be finite metres"),
    (["--start", "-2,-0.5", "--goal", "2,0.5", "--cells"], r"must be X,Y with whole numbers"),
    (["--start", "-2,-0.5", "--goal", "2,0.5", "--inflate", "-1"],
     r"'inflate' must be a finite distance >= 0: -1\.0$"),
    (["--start", "-2,-0.5", "--goal", "2,0.5", "--threshold", "0.5"], r"--threshold applies"),
])  # fmt: skip
def test_bad_points_on_the_real_map_name_the_cell(monkeypatch, capsys, args, message):
    code, out, err = run_cli(monkeypatch, capsys, "solve", SANDBOX, *args, "-q")
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert re.search(message, err), err


# ----------------------------------------------------------------------- datasets, figures


def test_datasets_take_yaml_maps_and_their_folders(tmp_path):
    from acokit.experiments.datasets import load_dataset

    pgm(tmp_path / "m.pgm", [[255] * 4, [255, 0, 0, 255], [255] * 4])
    ros_yaml(tmp_path / "m.yaml", "m.pgm")
    (tmp_path / "b.map").write_text("type octile\nheight 1\nwidth 3\nmap\n...\n")
    one = load_dataset(tmp_path / "m.yaml", instances_per_map=3)
    assert len(one) == 3 and one.instances[0].grid.frame == Frame(0.5, (0.0, 0.0))
    folder = load_dataset(tmp_path, instances_per_map=2)  # the .map and the .yaml, not the .pgm
    assert sorted({i.map_name for i in folder.instances}) == ["b.map", "m.yaml"]


def test_the_robot_map_figure_draws_metres(tmp_path):
    from acokit.figures import maps

    pgm(tmp_path / "m.pgm", [[255] * 6, [255, 255, 0, 255, 255, 255], [205] * 6])
    grid = acokit.read_map(ros_yaml(tmp_path / "m.yaml", "m.pgm", origin="[-1.0, 0.0, 0.0]"))
    start, goal = (-0.75, 1.25), (1.75, 1.25)  # cells (0, 0) and (5, 0)
    r = acokit.solve(grid, start, goal, units="m", ants=5, iterations=3)
    fig = maps.robot_map_figure(grid, r, start, goal)
    axes = fig.axes[:3]
    assert [ax.get_xlabel() for ax in axes] == ["x (m)"] * 3 and axes[0].get_ylabel() == "y (m)"
    line = next(a for a in axes[2].lines if a.get_gid() == "best-path")
    assert np.column_stack(line.get_data()).tolist() == r.path_m
    # the view keeps the known rows (0 and 1, y in [0.5, 1.5]) and 0.25 m around them
    assert axes[0].get_ylim() == pytest.approx((0.25, 1.75))
    assert axes[0].get_xlim() == pytest.approx((-1.25, 2.25))


def test_the_solving_page_figure_is_drawn_by_the_docs_hook():
    import importlib.util

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("figures_hook",
                                                  root / "docs" / "hooks" / "figures.py")  # fmt: skip
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    page = (root / "docs" / "solving.md").read_text()
    shown = re.findall(r"!\[[^\]]*\]\(img/figures/([\w-]+)\.png\)", page)
    assert shown == list(hook.SOLVING_FIGURE_NAMES) == ["robot-map"]
    fig = hook.draw_solving()["robot-map"]
    assert [ax.get_xlabel() for ax in fig.axes[:3]] == ["x (m)"] * 3
