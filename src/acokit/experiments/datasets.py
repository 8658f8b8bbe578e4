"""Benchmark datasets: the paper's three map sets and Instance 1 (both rebuilt from the paper's
description: its maps are not published), and loaders for any Moving AI
scenario set or directory of maps.

The shipped sets live in ``acokit/data/datasets/<name>/`` in the Moving AI layout
(``maps/*.map`` + ``scen/<name>.scen``); they were written by this module's generator:

```bash
python -m acokit.experiments.datasets [--out DIR]
```

which is deterministic (fixed seed `SEED`): running it again rewrites the same bytes.

The paper (PFACO, section IV-A) builds three datasets of 10 maps each, 10x10, 15x15 and 20x20:
one obstacle-free map, five maps with distinct obstacle configurations and four with mixed
obstacles, and draws 100 random (start, goal) instances per dataset. Here map 0 is free, maps
1-5 are a C-trap, L-shapes, a U-trap, walls with gaps and maze-like blocks, maps 6-9 mix
randomly placed copies of those shapes; each map carries 10 of its set's 100 instances, drawn
uniformly among mutually reachable free cells (start != goal, no pair twice). Every scenario
line carries the exact optimum (A*, Moving AI rules: sqrt(2) diagonals, no corner cutting).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from acokit.errors import ConfigError, MapError
from acokit.grid import Grid, GridProblem, astar, read_map, read_scenarios
from acokit.grid.mapfiles import Scenario
from acokit.grid.rosmap import IMAGE_SUFFIXES, YAML_SUFFIXES
from acokit.tsp.problem import TSPProblem
from acokit.tsp.solve import known_optimum
from acokit.tsp.tsplib import Instance as TSPInstance
from acokit.tsp.tsplib import read_tsp

SEED = 20250711
SIZES = (10, 15, 20)
MAPS_PER_SET = 10
INSTANCES_PER_SET = 100
DATA_DIR = Path(__file__).resolve().parents[1] / "data" / "datasets"
#: A reconstruction of the paper's "Instance 1" from its text (10x10, central C-trap and
#: maze-like obstacles, start (0, 0), goal (9, 9)); the paper's figure is not available, and
#: this map's optimum (16.83) differs from the paper's A* length on its own map (19.657).
INSTANCE1_START, INSTANCE1_GOAL = (0, 0), (9, 9)
INSTANCE1 = """\
..........
......@@..
.@.@@@@...
.@....@.@.
......@.@.
.@....@...
.@.@@@@.@@
.@......@.
...@@.@...
.....@....
"""
#: Files a dataset path may name as one map; a directory's maps are its .map and ROS .yaml
#: files (not the images a YAML names).
MAP_SUFFIXES = (".map", *YAML_SUFFIXES, *IMAGE_SUFFIXES)
MAP_KINDS = ("free", "c-trap", "l-shapes", "u-trap", "walls-with-gaps", "maze-blocks",
             "mixed", "mixed", "mixed", "mixed")  # fmt: skip


@attrs.frozen(eq=False)
class Instance:
    """One problem of a dataset, grid or TSP, with all it needs to be built on a worker that
    has no data files; ``id`` is unique within an experiment.

    A grid instance (``kind = "grid"``) is a (map, start, goal) problem; a TSP instance
    (``kind = "tsp"``) holds its TSPLIB cities in ``tsp``, and its ``map_name`` is the
    instance's name. ``optimum``: the exact optimum (grid: A* under the strict corner rule;
    TSP: the published optimal tour length), None when not known.
    """

    id: str
    dataset: str
    map_name: str
    grid: Grid | None = None
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None
    optimum: float | None = None
    kind: str = "grid"
    tsp: TSPInstance | None = None

    def problem(self, corner: str = "strict") -> Any:
        """The problem to solve: a `GridProblem` under ``corner``, or a `TSPProblem` (which
        has no corner rule; built once per process and instance, as its distance matrix
        and candidate lists take longer than a short run)."""
        if self.kind == "tsp":
            return _tsp_problem(self)
        return GridProblem(*self.cells(), corner=corner)

    def cells(self) -> tuple[Grid, tuple[int, int], tuple[int, int]]:
        """A grid instance's map, start and goal.

        Raises:
            ValueError: a TSP instance (which has none).
        """
        if self.grid is None or self.start is None or self.goal is None:
            raise ValueError(f"instance {self.id} is a {self.kind} instance: it has no map")
        return self.grid, self.start, self.goal

    def cities(self) -> TSPInstance:
        """A TSP instance's TSPLIB cities.

        Raises:
            ValueError: a grid instance (which has none).
        """
        if self.tsp is None:
            raise ValueError(f"instance {self.id} is a {self.kind} instance: it has no cities")
        return self.tsp

    @property
    def size(self) -> int:
        """Cells of the map, or cities of the tour."""
        return self.cities().n if self.kind == "tsp" else int(self.cells()[0].free.size)

    def fingerprint(self) -> bytes:
        """What makes two instances the same problem, wherever they were read from (the
        spec hashes take it)."""
        if self.kind == "tsp":
            tsp = self.cities()
            coords = np.ascontiguousarray(tsp.coords, dtype=np.float64)
            return f"tsp|{tsp.edge_weight_type}|{coords.shape}|".encode() + coords.tobytes()
        grid, start, goal = self.cells()
        return (f"{self.id}|{start}|{goal}|".encode() + grid.free.tobytes()
                + str(grid.free.shape).encode())  # fmt: skip


#: TSP problems built in this process, by instance fingerprint (a worker receives a new copy
#: of an instance with every run).
_TSP_PROBLEMS: dict[bytes, Any] = {}
_TSP_PROBLEMS_KEPT = 32


def _tsp_problem(instance: Instance) -> Any:
    key = instance.fingerprint()
    if key not in _TSP_PROBLEMS:
        if len(_TSP_PROBLEMS) >= _TSP_PROBLEMS_KEPT:
            del _TSP_PROBLEMS[next(iter(_TSP_PROBLEMS))]  # the oldest
        _TSP_PROBLEMS[key] = TSPProblem(instance.cities())
    return _TSP_PROBLEMS[key]


@attrs.frozen(eq=False)
class Dataset:
    """A named, ordered tuple of instances and where they came from."""

    name: str
    instances: tuple[Instance, ...]
    source: str = ""

    def __len__(self) -> int:
        return len(self.instances)


# --------------------------------------------------------------------------- generator


def _frame(b: np.ndarray, x0: int, y0: int, w: int, h: int, open_side: str) -> None:
    """A rectangle outline with one side left open (C: 'left'/'right', U: 'top'/'bottom')."""
    x1, y1 = x0 + w - 1, y0 + h - 1
    if open_side != "top":
        b[y0, x0 : x1 + 1] = True
    if open_side != "bottom":
        b[y1, x0 : x1 + 1] = True
    if open_side != "left":
        b[y0 : y1 + 1, x0] = True
    if open_side != "right":
        b[y0 : y1 + 1, x1] = True


def _c_trap(b: np.ndarray, rng: np.random.Generator, x0=None, y0=None, s=None) -> None:
    n = b.shape[0]
    s = s or max(4, n // 2)
    x0 = (n - s) // 2 if x0 is None else x0
    y0 = (n - s) // 2 if y0 is None else y0
    _frame(b, x0, y0, s, s, str(rng.choice(["left", "right"])))


def _u_trap(b: np.ndarray, rng: np.random.Generator, x0=None, y0=None, s=None) -> None:
    n = b.shape[0]
    s = s or max(4, n // 2)
    h = s + max(1, n // 10)  # deeper than wide
    h = min(h, n - 2)
    x0 = (n - s) // 2 if x0 is None else x0
    y0 = (n - h) // 2 if y0 is None else y0
    _frame(b, x0, y0, s, min(h, n - y0), str(rng.choice(["top", "bottom"])))


def _l_shape(b: np.ndarray, x: int, y: int, a: int, orient: int) -> None:
    """An L of two arms of length ``a`` with its corner at (x, y); orient picks the quadrant."""
    n = b.shape[0]
    dx, dy = (1, -1, 1, -1)[orient], (1, 1, -1, -1)[orient]
    for k in range(a):
        if 0 <= y + dy * k < n and 0 <= x < n:
            b[y + dy * k, x] = True
        if 0 <= x + dx * k < n and 0 <= y < n:
            b[y, x + dx * k] = True


def _l_shapes(b: np.ndarray, rng: np.random.Generator) -> None:
    """Three separate L-shaped obstacles (no two touch) at random places and orientations."""
    n = b.shape[0]
    a = max(3, n // 3)
    placed = 0
    for _ in range(500):
        trial = np.zeros_like(b)
        _l_shape(trial, int(rng.integers(1, n - 1)), int(rng.integers(1, n - 1)), a,
                 int(rng.integers(4)))  # fmt: skip
        if (
            trial.sum() < 2 * a - 1
            or (_ndimage().binary_dilation(trial, np.ones((3, 3))) & b).any()
        ):
            continue
        b |= trial
        placed += 1
        if placed == 3:
            return


def _walls_with_gaps(b: np.ndarray, rng: np.random.Generator) -> None:
    n = b.shape[0]
    gap = max(1, n // 10)
    for x in (n // 3, (2 * n) // 3):
        b[:, x] = True
        g = int(rng.integers(0, n - gap + 1))
        b[g : g + gap, x] = False


def _maze_blocks(b: np.ndarray, rng: np.random.Generator) -> None:
    n = b.shape[0]
    for y in range(1, n - 1, 3):
        for x in range(1, n - 1, 3):
            if rng.random() < 0.75:
                w, h = (2, 1) if rng.random() < 0.5 else (1, 2)
                b[y : y + h, x : x + w] = True


def _mixed(b: np.ndarray, rng: np.random.Generator) -> None:
    n = b.shape[0]
    for _ in range(int(rng.integers(2, 4))):
        kind = int(rng.integers(0, 5))
        s = int(rng.integers(3, max(4, n // 2) + 1))
        x0, y0 = (int(v) for v in rng.integers(0, n - s + 1, size=2))
        if kind == 0:
            _c_trap(b, rng, x0, y0, s)
        elif kind == 1:
            _u_trap(b, rng, x0, y0, s)
        elif kind == 2:
            _l_shape(b, int(rng.integers(0, n)), int(rng.integers(0, n)), s, int(rng.integers(4)))
        elif kind == 3:
            x = int(rng.integers(1, n - 1))
            g = int(rng.integers(0, n - 1))
            b[:, x] = True
            b[g : g + max(1, n // 10), x] = False
        else:
            b[y0 : y0 + 2, x0 : x0 + 2] = True
    # sprinkle a few single-cell obstacles
    cells = rng.integers(0, n, size=(max(1, n // 3), 2))
    b[cells[:, 1], cells[:, 0]] = True


_SHAPES: dict[str, Callable[[np.ndarray, np.random.Generator], None]] = {
    "free": lambda b, rng: None,
    "c-trap": _c_trap,
    "l-shapes": _l_shapes,
    "u-trap": _u_trap,
    "walls-with-gaps": _walls_with_gaps,
    "maze-blocks": _maze_blocks,
    "mixed": _mixed,
}


def _ndimage():
    """scipy.ndimage, imported when a map is made (a fifth of a second that loading the
    bundled datasets does not need)."""
    from scipy import ndimage

    return ndimage


def _largest_component_share(free: np.ndarray) -> float:
    labels, count = _ndimage().label(free)  # 4-connected: the strict corner rule's reachability
    if count == 0:
        return 0.0
    sizes = np.bincount(labels.ravel())[1:]
    return sizes.max() / free.sum()


def make_map(n: int, kind: str, rng: np.random.Generator) -> np.ndarray:
    """A blocked-cell array of one map of the given kind; retried until well connected."""
    for _ in range(200):
        blocked = np.zeros((n, n), dtype=bool)
        _SHAPES[kind](blocked, rng)
        free = ~blocked
        if free.sum() >= 0.5 * n * n and _largest_component_share(free) >= 0.9:
            return blocked
    raise RuntimeError(f"could not build a connected {kind} map of size {n}")  # pragma: no cover


def draw_instances(
    grids: list[Grid], count: int, rng: np.random.Generator
) -> list[tuple[int, tuple[int, int], tuple[int, int], float]]:
    """``count`` (map index, start, goal, optimum) spread evenly over ``grids``: start uniform
    among free cells, goal uniform among the other free cells reachable from it; no pair twice."""
    out = []
    per_map = [count // len(grids) + (i < count % len(grids)) for i in range(len(grids))]
    for index, (grid, k) in enumerate(zip(grids, per_map, strict=True)):
        labels, _ = _ndimage().label(grid.free)
        ys, xs = np.nonzero(grid.free)
        seen: set[tuple[tuple[int, int], tuple[int, int]]] = set()
        tries = 0
        while len(seen) < k:
            tries += 1
            if tries > 100 * k + 1000:
                raise MapError(f"map '{grid.name}' has too few reachable pairs for {k} instances")
            i = int(rng.integers(0, len(xs)))
            start = (int(xs[i]), int(ys[i]))
            same = np.nonzero(labels[ys, xs] == labels[start[1], start[0]])[0]
            same = same[same != i]
            if same.size == 0:
                continue
            j = int(same[int(rng.integers(0, same.size))])
            goal = (int(xs[j]), int(ys[j]))
            if (start, goal) in seen:
                continue
            optimum, _ = astar(GridProblem(grid, start, goal))
            if not math.isfinite(optimum):  # pragma: no cover - labels say reachable
                continue
            seen.add((start, goal))
            out.append((index, start, goal, optimum))
    return out


def _scen_line(map_name: str, grid: Grid, start, goal, optimum: float) -> str:
    bucket = int(optimum // 4)
    return (
        f"{bucket}\t{map_name}\t{grid.width}\t{grid.height}\t{start[0]}\t{start[1]}\t"
        f"{goal[0]}\t{goal[1]}\t{optimum:.8f}"
    )


def _write_set(root: Path, name: str, grids: list[Grid], instances) -> None:
    (root / name / "maps").mkdir(parents=True, exist_ok=True)
    (root / name / "scen").mkdir(parents=True, exist_ok=True)
    for grid in grids:
        (root / name / "maps" / grid.name).write_text(grid.to_movingai())
    lines = ["version 1"]
    for index, start, goal, optimum in instances:
        lines.append(_scen_line(grids[index].name, grids[index], start, goal, optimum))
    (root / name / "scen" / f"{name}.scen").write_text("\n".join(lines) + "\n")


def generate(out: Path = DATA_DIR, seed: int = SEED) -> list[Path]:
    """Write the three paper sets and Instance 1 under ``out``; returns the set directories."""
    out = Path(out)
    written = []
    for n in SIZES:
        rng = np.random.default_rng([seed, n])
        name = f"{n}x{n}"
        grids = []
        for index, kind in enumerate(MAP_KINDS):
            blocked = make_map(n, kind, rng)
            grids.append(Grid.from_array(blocked, name=f"{name}-{index:02d}-{kind}.map"))
        instances = draw_instances(grids, INSTANCES_PER_SET, rng)
        _write_set(out, name, grids, instances)
        written.append(out / name)
    grid = Grid.from_ascii(INSTANCE1, name="instance1.map")
    optimum, _ = astar(GridProblem(grid, INSTANCE1_START, INSTANCE1_GOAL))
    _write_set(out, "instance1", [grid], [(0, INSTANCE1_START, INSTANCE1_GOAL, optimum)])
    written.append(out / "instance1")
    return written


# --------------------------------------------------------------------------- loaders


def path_exists(path: str | Path) -> bool:
    """Whether ``path`` exists; False (not an exception) for a name the system cannot hold,
    too long or with a NUL byte (a TOML string may carry one)."""
    try:
        return Path(path).exists()
    except (OSError, ValueError):
        return False


def builtin_datasets() -> dict[str, Path]:
    """Names of the shipped datasets and their directories: grid sets (``scen/``) and TSPLIB
    sets (``.tsp`` files with a ``bestSolutions.txt`` of their published optima)."""
    if not DATA_DIR.is_dir():
        return {}
    return {p.name: p for p in sorted(DATA_DIR.iterdir())
            if (p / "scen").is_dir() or _tsp_files(p)}  # fmt: skip


def _tsp_files(folder: Path) -> list[Path]:
    """A directory's TSPLIB instances, by name."""
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.iterdir() if p.suffix.lower() == ".tsp" and p.is_file())


def is_tsp(path: str | Path) -> bool:
    """Whether a dataset path (or built-in name) holds TSP instances: a ``.tsp`` file, or a
    directory of them without Moving AI scenarios."""
    path = builtin_datasets().get(str(path), Path(path))
    if path.is_file():
        return path.suffix.lower() == ".tsp"
    return not (path / "scen").is_dir() and bool(_tsp_files(path))


def _allowed_text() -> str:
    names = ", ".join(builtin_datasets()) or "(none installed)"
    return (
        f"built-in datasets: {names}; or a path to a Moving AI set (maps/ + scen/), "
        f"a .scen file, a directory of .map or ROS .yaml maps, one map file "
        f"(.map, .yaml, .pgm, .png), a TSPLIB .tsp file or a directory of them"
    )


def load_dataset(
    ref: str | Path,
    name: str | None = None,
    limit: int | None = None,
    instances_per_map: int = 10,
    seed: int = 0,
) -> Dataset:
    """A dataset from a built-in name or a path.

    A path may be a Moving AI scenario set (a directory with ``maps/`` and ``scen/``), one
    ``.scen`` file (maps beside it or in ``../maps``), a directory of ``.map`` files and ROS
    map_server ``.yaml`` maps, or one map file (``.map``, ``.yaml``, ``.pgm``, ``.png``; read
    by `acokit.read_map`, unknown cells blocked, points in cells); maps without scenarios
    get ``instances_per_map`` random reachable (start, goal) pairs each, drawn with ``seed``.
    ``limit`` keeps the first instances.
    """
    if limit is not None and (not isinstance(limit, int) or limit < 1):
        raise ConfigError(f"dataset 'limit' must be a whole number >= 1: {limit!r}")
    builtins = builtin_datasets()
    if isinstance(ref, str) and ref in builtins:
        path = builtins[ref]
    else:
        path = Path(ref)
        if not path_exists(path):
            raise ConfigError(f"unknown dataset '{ref}'; {_allowed_text()}")
    name = name or (path.stem if path.is_file() else path.name)
    if is_tsp(path):
        return _tsp_dataset(name, [path] if path.is_file() else _tsp_files(path), limit, str(path))
    if path.is_dir() and (path / "scen").is_dir():
        scen_files = sorted((path / "scen").glob("*.scen"))
        map_dirs = [path / "maps", path]
    elif path.is_file() and path.suffix == ".scen":
        scen_files = [path]
        map_dirs = [path.parent, path.parent.parent / "maps", path.parent / "maps"]
    elif path.is_dir() or (path.is_file() and path.suffix.lower() in MAP_SUFFIXES):
        maps = _map_files(path) if path.is_dir() else [path]
        if not maps:
            raise ConfigError(f"dataset '{ref}' holds no .map, .yaml or .scen files; "
                              f"{_allowed_text()}")  # fmt: skip
        return _random_dataset(name, maps, instances_per_map, seed, limit, str(path))
    else:
        raise ConfigError(f"dataset '{ref}' is not a dataset; {_allowed_text()}")
    if not scen_files:
        raise ConfigError(f"dataset '{ref}' has no .scen files in {path / 'scen'}")
    instances: list[Instance] = []
    grids: dict[str, Grid] = {}
    for scen in scen_files:
        for sc in read_scenarios(scen):
            if limit is not None and len(instances) >= limit:
                break
            base = Path(sc.map_name).name
            if base not in grids:
                found = [d / base for d in map_dirs if (d / base).is_file()]
                if not found:
                    raise MapError(f"scenario file {scen} names map '{sc.map_name}', not found")
                grids[base] = read_map(found[0])
            _check_scenario(scen, sc, grids[base])
            instances.append(
                Instance(
                    id=f"{name}:{Path(base).stem}:{len(instances)}", dataset=name, map_name=base,
                    grid=grids[base], start=sc.start, goal=sc.goal, optimum=sc.optimal_length,
                )
            )  # fmt: skip
    return Dataset(name, tuple(instances), str(path))


def _check_scenario(scen: Path, sc: Scenario, grid: Grid) -> None:
    """A scenario of another map, or with a point off the map's free cells, is refused while
    the spec is read, before any store is created."""
    if (sc.width, sc.height) != (grid.width, grid.height):
        raise MapError(f"scenario file {scen}: map '{sc.map_name}' is {grid.width}x{grid.height},"
                       f" the scenario says {sc.width}x{sc.height}")  # fmt: skip
    grid.check_point(f"scenario file {scen}: start", sc.start)
    grid.check_point(f"scenario file {scen}: goal", sc.goal)


def _tsp_dataset(name: str, files: list[Path], limit: int | None, source: str) -> Dataset:
    """TSPLIB instances, each with its known optimum (a ``NAME.opt.tour`` or a
    ``bestSolutions.txt`` line beside it), or None."""
    instances = []
    for file in files[:limit]:
        tsp = read_tsp(file)
        optimum, _ = known_optimum(TSPProblem(tsp, candidates=1))
        instances.append(Instance(id=f"{name}:{file.stem}", dataset=name, map_name=tsp.name,
                                  optimum=optimum, kind="tsp", tsp=tsp))  # fmt: skip
    return Dataset(name, tuple(instances), source)


def _map_files(folder: Path) -> list[Path]:
    """A directory's maps: its Moving AI and ROS YAML files, by name."""
    suffixes = (".map", *YAML_SUFFIXES)
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in suffixes and p.is_file())


def _random_dataset(name, maps, per_map, seed, limit, source) -> Dataset:
    if not isinstance(per_map, int) or per_map < 1:
        raise ConfigError(f"dataset 'instances' (per map) must be a whole number >= 1: {per_map!r}")
    grids = [read_map(p) for p in maps]
    rng = np.random.default_rng(seed)
    drawn = draw_instances(grids, per_map * len(grids), rng)
    instances: list[Instance] = []
    for index, start, goal, optimum in drawn[:limit]:
        base = grids[index].name
        instances.append(
            Instance(
                id=f"{name}:{Path(base).stem}:{len(instances)}", dataset=name, map_name=base,
                grid=grids[index], start=start, goal=goal, optimum=optimum,
            )
        )  # fmt: skip
    return Dataset(name, tuple(instances), source)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Write acokit's benchmark datasets.")
    parser.add_argument("--out", type=Path, default=DATA_DIR, help="target directory")
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args(argv)
    for path in generate(args.out, args.seed):
        print(path)


if __name__ == "__main__":
    main()
