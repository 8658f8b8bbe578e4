"""Build the 256x256 benchmark maps of benchmarks/maps/ (deterministic; fixed seeds).

    python benchmarks/make_maps.py            # writes benchmarks/maps/*.map and scale.scen

There are no 256x256 Moving AI maps in ../shared/data, so four are generated here:

* ``random20-256``: 20% random obstacles, only the largest 8-connected free region kept
  (other free cells become obstacles), like ``bench/rand100.map`` at 256x256;
* ``rooms-256``: a 16 x 16 grid of 16-cell rooms, walls one cell thick, one to three
  doors of width 2 to 4 per wall, 5% scattered obstacles;
* ``maze-256``: a depth-first maze on a 32 x 32 cell lattice, corridors 6 cells wide and walls
  2 thick, with 12% of the walls knocked open so that there are loops;
* ``den312d-256``: the Moving AI map ``den312d`` (65 x 81) resampled to 256 x 256 by
  nearest neighbour.

``scale.scen`` (Moving AI scenario format) gives, per map, a far-apart start/goal pair
and the exact optimum from acokit's reference A* (used only to report the gap).
"""

from __future__ import annotations

import sys
from collections import deque
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MAPS = HERE / "maps"
DATA = HERE.parent.parent / "shared" / "data"
SIDE = 256


def largest_region(free: np.ndarray) -> np.ndarray:
    """Free cells of the largest 8-connected free region (corner cutting not allowed
    is ignored here: the scenarios below are checked with the exact planner)."""
    h, w = free.shape
    label = np.full(free.shape, -1, dtype=np.int64)
    best, best_size, n = -1, 0, 0
    for y0, x0 in zip(*np.nonzero(free), strict=True):
        if label[y0, x0] >= 0:
            continue
        size, queue = 0, deque([(y0, x0)])
        label[y0, x0] = n
        while queue:
            y, x = queue.popleft()
            size += 1
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    yy, xx = y + dy, x + dx
                    if 0 <= yy < h and 0 <= xx < w and free[yy, xx] and label[yy, xx] < 0:
                        if dx and dy and not (free[y, xx] and free[yy, x]):
                            continue  # strict corner rule, as the problem's moves
                        label[yy, xx] = n
                        queue.append((yy, xx))
        if size > best_size:
            best, best_size = n, size
        n += 1
    return label == best


def random_map(rng: np.random.Generator, density: float = 0.2) -> np.ndarray:
    free = rng.random((SIDE, SIDE)) >= density
    return largest_region(free)


def rooms_map(rng: np.random.Generator, room: int = 16) -> np.ndarray:
    free = np.ones((SIDE, SIDE), dtype=bool)
    for k in range(room, SIDE, room):
        free[k, :] = False
        free[:, k] = False
    for k in range(room, SIDE, room):  # doors through horizontal and vertical walls
        for j in range(0, SIDE, room):
            for line in (0, 1):
                for _ in range(rng.integers(1, 4)):
                    width = int(rng.integers(2, 5))
                    at = j + 1 + int(rng.integers(0, room - width - 1))
                    if line == 0:
                        free[k, at : at + width] = True
                    else:
                        free[at : at + width, k] = True
    free &= rng.random((SIDE, SIDE)) >= 0.05
    return largest_region(free)


def maze_map(rng: np.random.Generator, cells: int = 32, wall: int = 2) -> np.ndarray:
    pitch = SIDE // cells  # 8: corridor 6, wall 2
    free = np.zeros((SIDE, SIDE), dtype=bool)
    seen = np.zeros((cells, cells), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True

    def carve(cy: int, cx: int) -> None:
        free[cy * pitch : cy * pitch + pitch - wall, cx * pitch : cx * pitch + pitch - wall] = True

    carve(0, 0)
    while stack:
        cy, cx = stack[-1]
        options = [
            (cy + dy, cx + dx)
            for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= cy + dy < cells and 0 <= cx + dx < cells and not seen[cy + dy, cx + dx]
        ]
        if not options:
            stack.pop()
            continue
        ny, nx = options[int(rng.integers(len(options)))]
        seen[ny, nx] = True
        carve(ny, nx)
        y0, y1 = sorted((cy, ny))
        x0, x1 = sorted((cx, nx))
        free[y0 * pitch : y1 * pitch + pitch - wall, x0 * pitch : x1 * pitch + pitch - wall] = True
        stack.append((ny, nx))
    for cy in range(cells):  # knock open some walls: loops
        for cx in range(cells):
            if rng.random() < 0.12 and cx + 1 < cells:
                free[cy * pitch : cy * pitch + pitch - wall, cx * pitch : (cx + 1) * pitch] = True
            if rng.random() < 0.12 and cy + 1 < cells:
                free[cy * pitch : (cy + 1) * pitch, cx * pitch : cx * pitch + pitch - wall] = True
    return largest_region(free)


def resampled(free: np.ndarray) -> np.ndarray:
    h, w = free.shape
    ys = np.arange(SIDE) * h // SIDE
    xs = np.arange(SIDE) * w // SIDE
    return largest_region(free[np.ix_(ys, xs)])


def far_pair(free: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """The free cells nearest to the top-left and the bottom-right corner: (x, y) each."""
    ys, xs = np.nonzero(free)
    a = int(np.argmin(xs + ys))
    b = int(np.argmax(xs + ys))
    return (int(xs[a]), int(ys[a])), (int(xs[b]), int(ys[b]))


def build() -> list[tuple[str, np.ndarray]]:
    import acokit

    den = acokit.read_map(DATA / "movingai" / "maps" / "den312d.map").free
    return [
        ("random20-256", random_map(np.random.default_rng(20))),
        ("rooms-256", rooms_map(np.random.default_rng(16))),
        ("maze-256", maze_map(np.random.default_rng(32))),
        ("den312d-256", resampled(den)),
    ]


def main() -> int:
    import acokit

    MAPS.mkdir(parents=True, exist_ok=True)
    lines = ["version 1"]
    for name, free in build():
        grid = acokit.Grid.from_array(~free, name=name)
        (MAPS / f"{name}.map").write_text(grid.to_movingai())
        start, goal = far_pair(free)
        optimum, _ = acokit.astar(acokit.GridProblem(grid, start, goal))
        lines.append(
            f"0\t{name}.map\t{SIDE}\t{SIDE}\t{start[0]}\t{start[1]}\t{goal[0]}\t{goal[1]}\t{optimum:.8f}"
        )
        print(f"{name}: {int(free.sum())} free cells, {start} -> {goal}, optimum {optimum:.3f}")
    (MAPS / "scale.scen").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
