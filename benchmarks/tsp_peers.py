"""acokit on the TSP side by side with acopy, scikit-opt's ACA_TSP and aco-pants, in one run.

Every solver gets the same budget (30 ants x 100 iterations by default) on the same TSPLIB
instance and five seeds; each peer keeps its own default parameters. Every returned tour is
re-measured here under the TSPLIB EUC_2D rule (``nint`` of the Euclidean distance), so the
gaps to the optimum are comparable whatever distance a peer uses inside. Time per solve is
the wall time of the solve call only (instance loading excluded); acokit's is taken after a
warm-up solve, so numba compilation (or loading its cache) is excluded and reported apart
(``first_solve_s``), as is the one-off start-up (``acokit_startup``: import and catalogue).
The machine's load average is recorded: timings on a shared machine are only comparable
within one run.

The peers pin old packages (scikit-opt needs a numpy alias ``np.int`` that numpy 2 removed,
set here before import; acopy needs tsplib95 0.7 and networkx 2), so they run in their own
virtual environment, in a subprocess of this script::

    python3 -m venv /work/bench-venv-tsp
    /work/bench-venv-tsp/bin/pip install acopy scikit-opt aco-pants
    /work/venv/bin/python benchmarks/tsp_peers.py --peer-python /work/bench-venv-tsp/bin/python

Writes ``benchmarks/results/tsp_peers.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DATA = HERE.parent.parent / "shared" / "data" / "tsplib"
PEERS = ("acopy", "scikit-opt", "aco-pants")


# ---- peer side: runs in the peers' virtual environment, imports no acokit -----------------


def read_coords(path: Path) -> list[tuple[float, float]]:
    """Coordinates of a NODE_COORD_SECTION, in city order (enough for these EUC_2D files)."""
    coords, inside = {}, False
    for line in path.read_text().splitlines():
        words = line.replace(":", " ").split()
        if not words:
            continue
        if words[0] == "NODE_COORD_SECTION":
            inside = True
        elif words[0] == "EOF":
            break
        elif inside:
            coords[int(words[0])] = (float(words[1]), float(words[2]))
    return [coords[i] for i in sorted(coords)]


def euc_2d(a, b) -> int:
    return int(math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) + 0.5)


def tsplib_length(tour: list[int], coords) -> int:
    """Closed-tour length of 0-based ``tour`` under TSPLIB EUC_2D."""
    assert sorted(tour) == list(range(len(coords))), "peer returned a tour that is no permutation"
    return sum(euc_2d(coords[a], coords[b]) for a, b in zip(tour, tour[1:] + tour[:1], strict=True))


def solve_acopy(path: Path, coords, ants: int, iterations: int, seed: int) -> list[int]:
    import random

    import acopy
    import tsplib95

    random.seed(seed)
    graph = tsplib95.load(str(path)).get_graph()
    solver, colony = acopy.Solver(), acopy.Colony()
    tour = solver.solve(graph, colony, gen_size=ants, limit=iterations)
    return [node - 1 for node in tour.nodes]


def solve_sko(path: Path, coords, ants: int, iterations: int, seed: int) -> list[int]:
    import numpy as np

    np.int = int  # scikit-opt 0.6.6 still spells the alias numpy 2 removed
    from sko.ACA import ACA_TSP

    np.random.seed(seed)
    n = len(coords)
    xy = np.array(coords)
    dist = np.floor(np.hypot(*(xy[:, None, :] - xy[None, :, :]).T) + 0.5)

    def total(route):
        return dist[route, np.roll(route, -1)].sum()

    aca = ACA_TSP(func=total, n_dim=n, size_pop=ants, max_iter=iterations, distance_matrix=dist)
    best_x, _ = aca.run()
    return [int(c) for c in best_x]


def solve_pants(path: Path, coords, ants: int, iterations: int, seed: int) -> list[int]:
    import random

    import pants

    random.seed(seed)
    world = pants.World(list(range(len(coords))), lambda a, b: euc_2d(coords[a], coords[b]))
    solution = pants.Solver(ant_count=ants, limit=iterations).solve(world)
    return list(solution.tour)


SOLVERS = {"acopy": solve_acopy, "scikit-opt": solve_sko, "aco-pants": solve_pants}


def peer_main(name: str, path: Path, ants: int, iterations: int, seeds: list[int]) -> None:
    """Print one JSON line per seed: length (TSPLIB) and the solve's wall time."""
    coords = read_coords(path)
    for seed in seeds:
        start = time.perf_counter()
        tour = SOLVERS[name](path, coords, ants, iterations, seed)
        elapsed = time.perf_counter() - start
        print(json.dumps({"seed": seed, "length": tsplib_length(tour, coords), "time_s": elapsed}))


# ---- acokit side ----------------------------------------------------------------------------


def acokit_startup() -> dict:
    """Seconds to import acokit and to load its plugin catalogue (entry points), once."""
    start = time.perf_counter()
    import acokit

    imported = time.perf_counter()
    acokit.catalogue()
    return {"import_s": imported - start, "catalogue_s": time.perf_counter() - imported}


def acokit_runs(variant: str, path: Path, ants: int, iterations: int, seeds: list[int]) -> dict:
    from acokit.tsp import TSPProblem, solve_tsp

    problem = TSPProblem(path)
    start = time.perf_counter()
    solve_tsp(problem, variant, ants=ants, iterations=iterations, seed=seeds[0])
    first = time.perf_counter() - start
    runs = []
    for seed in seeds:
        start = time.perf_counter()
        result = solve_tsp(problem, variant, ants=ants, iterations=iterations, seed=seed)
        elapsed = time.perf_counter() - start
        assert problem.is_legal(result.route)
        runs.append({"seed": seed, "length": result.length, "time_s": elapsed})
    return {"runs": runs, "first_solve_s": first}


def peer_runs(python: str, name: str, path: Path, ants: int, iterations: int, seeds) -> dict:
    cmd = [
        python,
        __file__,
        "--as-peer",
        name,
        "--instance",
        str(path),
        "--ants",
        str(ants),
        "--iterations",
        str(iterations),
        "--seeds",
        *map(str, seeds),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode:
        return {"runs": [], "error": done.stderr.strip().splitlines()[-1:]}
    return {"runs": [json.loads(line) for line in done.stdout.splitlines() if line.strip()]}


def summarise(entry: dict, optimum: float) -> dict:
    runs = entry["runs"]
    if not runs:
        return entry
    gaps = [r["length"] / optimum - 1 for r in runs]
    entry.update(
        median_gap=statistics.median(gaps),
        best_gap=min(gaps),
        median_time_s=statistics.median(r["time_s"] for r in runs),
    )
    return entry


def main() -> None:
    args = _arguments()
    if args.as_peer:
        peer_main(args.as_peer, Path(args.instance), args.ants, args.iterations, args.seeds)
        return
    results = {
        "budget": {"ants": args.ants, "iterations": args.iterations, "seeds": args.seeds},
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_average_at_start": os.getloadavg(),
        },
        "acokit_startup": acokit_startup(),
        "instances": {},
    }
    for name in args.instances:
        path = DATA / f"{name}.tsp"
        optimum = OPTIMA[name]
        table = {}
        for variant in args.variants:
            table[f"acokit {variant}"] = acokit_runs(
                variant, path, args.ants, args.iterations, args.seeds
            )
        if name in args.peer_instances:
            for peer in PEERS:
                table[peer] = peer_runs(
                    args.peer_python, peer, path, args.ants, args.iterations, args.seeds
                )
        results["instances"][name] = {
            "optimum": optimum,
            "solvers": {k: summarise(v, optimum) for k, v in table.items()},
        }
    results["machine"]["load_average_at_end"] = os.getloadavg()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    _print_table(results)


OPTIMA = {"eil51": 426, "berlin52": 7542, "st70": 675, "kroA100": 21282}


def _print_table(results: dict) -> None:
    for name, inst in results["instances"].items():
        print(f"{name} (optimum {inst['optimum']})")
        for solver, entry in inst["solvers"].items():
            if "median_gap" not in entry:
                print(f"  {solver:<22} failed: {entry.get('error')}")
                continue
            print(
                f"  {solver:<22} median gap {100 * entry['median_gap']:+6.2f}%  "
                f"best {100 * entry['best_gap']:+6.2f}%  median {entry['median_time_s']:.3f} s"
            )


def _arguments() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--peer-python", default="/work/bench-venv-tsp/bin/python")
    p.add_argument("--instances", nargs="+", default=["eil51", "kroA100"])
    p.add_argument("--peer-instances", nargs="+", default=["eil51"])
    p.add_argument("--variants", nargs="+", default=["mmas-2opt", "acs-2opt", "as-2opt"])
    p.add_argument("--ants", type=int, default=30)
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--out", type=Path, default=HERE / "results" / "tsp_peers.json")
    p.add_argument("--as-peer", choices=PEERS, help=argparse.SUPPRESS)
    p.add_argument("--instance", help=argparse.SUPPRESS)
    return p.parse_args()


if __name__ == "__main__":
    sys.exit(main())
