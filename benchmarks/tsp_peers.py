"""acokit on the TSP side by side with other solvers, in one run: ACOTSP (the reference C
implementation) and LKH (``elkai``) as the quality limit, or acopy, scikit-opt's ACA_TSP and
aco-pants (Python ACO libraries).

Every solver gets the same budget (30 ants x 100 iterations by default) on the same TSPLIB
instance and seeds; each peer keeps its own default parameters. Every tour a Python solver
returns is re-measured here under the TSPLIB EUC_2D rule (``nint`` of the Euclidean
distance), so the gaps to the optimum are comparable whatever distance a peer uses inside;
ACOTSP reports the length under the same rule itself. acokit's time per solve is the wall
time of the solve call (instance loaded), taken after a warm-up solve, so numba compilation
(or loading its cache) is excluded and reported apart (``first_solve_s``), as is the one-off
start-up (``acokit_startup``: import and catalogue); ``load_s`` is the time to read the
instance and compute its distances and candidate lists, which ACOTSP's process time holds.
The machine's load average is recorded: timings on a shared machine are only comparable
within one run, which is why the solvers run interleaved, seed by seed; CPU times (acokit's
process time of the solve, ACOTSP's user + system time) are recorded too, as they are less
disturbed by other jobs than wall times.

ACOTSP and LKH (no other virtual environment needed; LKH needs ``pip install -e .[bench]``)::

    python benchmarks/tsp_peers.py --peers acotsp lkh \
        --instances eil76 ch130 a280 d198 lin318 pcb442 rat783 --seeds 1 2 3 4 5 6 7

builds ACOTSP from ``../shared/peers/ACOTSPQAP-17c40f4.tar.gz`` in a scratch folder (GPL; it
is never copied into the project) and runs it as ``acotsp --mmas -m 30 -l 1 -d 1 -s 3000
-t 0.001`` (MMAS, 2-opt with don't-look bits, a budget of 3000 tours), once per seed; its
seeds start at 1 (its generator stays at 0 from seed 0). Instances are read from
``benchmarks/data/tsplib``, ``tests/data/tsplib`` or that archive's ``tsp/`` folder.

The Python peers pin old packages (scikit-opt needs a numpy alias ``np.int`` that numpy 2
removed, set here before import; acopy needs tsplib95 0.7 and networkx 2), so they run in
their own virtual environment, in a subprocess of this script::

    python3 -m venv /work/bench-venv-tsp
    /work/bench-venv-tsp/bin/pip install acopy scikit-opt aco-pants
    /work/venv/bin/python benchmarks/tsp_peers.py --peer-python /work/bench-venv-tsp/bin/python

Writes ``benchmarks/results/tsp_peers.json`` (Python peers) or ``tsp_acotsp.json`` (ACOTSP and
LKH only) and prints a table.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
#: Where instances are looked for, in this order (then in the ACOTSP archive's tsp/ folder).
DATA = [HERE / "data" / "tsplib", ROOT / "tests" / "data" / "tsplib",
        ROOT.parent / "shared" / "data" / "tsplib"]  # fmt: skip
BEST_SOLUTIONS = ROOT / "tests" / "data" / "tsplib" / "bestSolutions.txt"
ACOTSP_ARCHIVE = ROOT.parent / "shared" / "peers" / "ACOTSPQAP-17c40f4.tar.gz"
PEERS = ("acopy", "scikit-opt", "aco-pants")
REFERENCES = ("acotsp", "lkh")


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


def acokit_warm_up(variant: str, path: Path, args: argparse.Namespace) -> float:
    """Seconds of a first solve (numba compiling or loading its cache), left out of timings."""
    from acokit.tsp import TSPProblem, solve_tsp

    name, params = _variant(variant, args)
    start = time.perf_counter()
    solve_tsp(TSPProblem(path), name, ants=args.ants, iterations=args.iterations,
              seed=args.seeds[0], params=params, optimum=1)  # fmt: skip
    return time.perf_counter() - start


def acokit_run(variant: str, path: Path, args: argparse.Namespace, seed: int) -> dict:
    """One solve: ``load_s`` reads the instance (distances, candidate lists), ``time_s`` is
    the solve call's wall time."""
    from acokit.tsp import TSPProblem, solve_tsp

    name, params = _variant(variant, args)
    start, cpu_start = time.perf_counter(), time.process_time()
    problem = TSPProblem(path)
    loaded, cpu_loaded = time.perf_counter(), time.process_time()
    result = solve_tsp(problem, name, ants=args.ants, iterations=args.iterations, seed=seed,
                       params=params, optimum=1)  # fmt: skip
    elapsed, cpu = time.perf_counter() - loaded, time.process_time() - cpu_loaded
    assert problem.is_legal(result.route)
    return {"seed": seed, "length": result.length, "time_s": elapsed, "load_s": loaded - start,
            "cpu_s": cpu, "load_cpu_s": cpu_loaded - cpu_start}  # fmt: skip


def _variant(label: str, args: argparse.Namespace) -> tuple[str, dict]:
    """``NAME`` or ``NAME:KEY=VALUE,...``: the variant and its parameters (over --param)."""
    name, _, own = label.partition(":")
    pairs = [_parameter(text) for text in own.split(",") if text]
    return name, {**args.params, **dict(pairs)}


# ---- ACOTSP and LKH ---------------------------------------------------------------------------


def build_acotsp(scratch: Path) -> Path | None:
    """ACOTSP's binary, built from the archive in ``scratch``; None without the archive."""
    if not ACOTSP_ARCHIVE.is_file():
        return None
    with tarfile.open(ACOTSP_ARCHIVE) as tar:
        tar.extractall(scratch, filter="data")
    source = scratch / "ACOTSPQAP"
    subprocess.run(["make", "-C", str(source), "acotsp"], check=True, capture_output=True)
    return source / "acotsp"


def acotsp_input(path: Path, scratch: Path) -> Path:
    """The instance as ACOTSP's reader needs it: ``KEY : VALUE`` headers (it splits words
    at blanks, so ``NAME:a280`` is not read); the coordinates unchanged."""
    out = scratch / "acotsp-input" / path.name
    out.parent.mkdir(exist_ok=True)
    text = re.sub(r"^([A-Z_]+)\s*:\s*", r"\1 : ", path.read_text(), flags=re.MULTILINE)
    out.write_text(text)
    return out


def acotsp_run(binary: Path, path: Path, ants: int, iterations: int, seed: int) -> dict:
    """One ACOTSP process: MMAS + 2-opt (don't-look bits, 20 neighbours), ``ants x
    iterations`` tours; ``time_s`` is the process's wall time (reading the file, distances
    and neighbour lists included), ``try_s`` ACOTSP's own time of the try."""
    if seed < 1:
        raise SystemExit(f"tsp_peers: ACOTSP needs seeds >= 1 (its generator stays at 0): {seed}")
    cmd = [str(binary), "-i", str(path), "--mmas", "-m", str(ants), "-l", "1", "-d", "1",
           "-s", str(ants * iterations), "-t", "0.001", "-r", "1", "--seed", str(seed),
           "--quiet"]  # fmt: skip
    start, cpu_start = time.perf_counter(), _children_cpu()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=path.parent)
    elapsed, cpu = time.perf_counter() - start, _children_cpu() - cpu_start
    length = re.search(r"Best Solution in try 0 is (\d+)", done.stdout)
    try_s = re.search(r"t_avgtotal = ([0-9.]+)", done.stdout)
    return {"seed": seed, "length": int(length.group(1)), "time_s": elapsed, "cpu_s": cpu,
            "try_s": float(try_s.group(1))}  # fmt: skip


def _children_cpu() -> float:
    """CPU seconds (user + system) of this process's finished children."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def lkh_run(path: Path) -> dict:
    """One LKH run (``elkai``, its default settings but one run): the quality limit."""
    import elkai
    import numpy as np

    from acokit.tsp import TSPProblem

    problem = TSPProblem(path)
    start = time.perf_counter()
    if problem.instance.edge_weight_type == "EUC_2D":  # LKH computes TSPLIB's EUC_2D itself
        cities = {str(i): tuple(map(float, xy)) for i, xy in enumerate(problem.instance.coords)}
        tour = [int(c) for c in elkai.Coordinates2D(cities).solve_tsp(runs=1)[:-1]]
    else:
        tour = elkai.DistanceMatrix(problem.dist.astype(int).tolist()).solve_tsp(runs=1)[:-1]
    elapsed = time.perf_counter() - start
    assert problem.is_legal(np.array(tour))
    return {"length": problem.route_length(np.array(tour)), "time_s": elapsed}


# ---- the run ----------------------------------------------------------------------------------


def find_instance(name: str, scratch: Path) -> Path:
    for folder in [*DATA, scratch / "ACOTSPQAP" / "tsp"]:
        if (folder / f"{name}.tsp").is_file():
            return folder / f"{name}.tsp"
    if ACOTSP_ARCHIVE.is_file():
        with tarfile.open(ACOTSP_ARCHIVE) as tar:
            member = f"ACOTSPQAP/tsp/{name}.tsp"
            if member in tar.getnames():
                tar.extract(member, scratch, filter="data")
                return scratch / member
    raise SystemExit(f"tsp_peers: no instance {name}.tsp in {', '.join(map(str, DATA))} or "
                     f"{ACOTSP_ARCHIVE}")  # fmt: skip


def optima() -> dict[str, float]:
    """Published optima, from bestSolutions.txt (``name : value`` lines)."""
    found = re.findall(r"^\s*(\w+)\s*:\s*(\d+)", BEST_SOLUTIONS.read_text(), re.MULTILINE)
    return {name: float(value) for name, value in found}


def peer_runs(python: str, name: str, path: Path, ants: int, iterations: int, seeds) -> dict:
    if not Path(python).is_file():
        return {"runs": [], "error": f"no peer Python at {python} (see --peer-python)"}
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
    entry.update(median_gap=statistics.median(gaps), best_gap=min(gaps))
    for key in ("time_s", "load_s", "try_s", "cpu_s"):
        if key in runs[0]:
            entry[f"median_{key}"] = statistics.median(r[key] for r in runs)
    if "load_s" in runs[0]:
        entry["median_with_load_s"] = statistics.median(r["time_s"] + r["load_s"] for r in runs)
        entry["median_cpu_with_load_s"] = statistics.median(
            r["cpu_s"] + r["load_cpu_s"] for r in runs
        )
    return entry


def instance_table(name: str, path: Path, optimum: float, args, acotsp: Path | None) -> dict:
    """Every solver on one instance; acokit and ACOTSP alternate seed by seed."""
    table = {f"acokit {v}": {"runs": []} for v in args.variants}
    for variant in args.variants:
        table[f"acokit {variant}"]["first_solve_s"] = acokit_warm_up(variant, path, args)
    if acotsp is not None:
        table["acotsp mmas 2-opt"] = {"runs": []}
        acotsp_path = acotsp_input(path, acotsp.parent)
    for seed in args.seeds:
        for variant in args.variants:
            run = acokit_run(variant, path, args, seed)
            table[f"acokit {variant}"]["runs"].append(run)
        if acotsp is not None:
            run = acotsp_run(acotsp, acotsp_path, args.ants, args.iterations, seed)
            table["acotsp mmas 2-opt"]["runs"].append(run)
    if "lkh" in args.peers:
        table["lkh (elkai)"] = {"runs": [lkh_run(path)]}
    if name in args.peer_instances:
        for peer in (p for p in args.peers if p in PEERS):
            table[peer] = peer_runs(
                args.peer_python, peer, path, args.ants, args.iterations, args.seeds
            )
    return {k: summarise(v, optimum) for k, v in table.items()}


def main() -> None:
    args = _arguments()
    if args.as_peer:
        peer_main(args.as_peer, Path(args.instance), args.ants, args.iterations, args.seeds)
        return
    results = {
        "budget": {"ants": args.ants, "iterations": args.iterations, "seeds": args.seeds},
        "acokit_params": args.params,
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_average_at_start": os.getloadavg(),
        },
        "command": " ".join(["python", *sys.argv]),
        "acokit_startup": acokit_startup(),
        "instances": {},
    }
    if "lkh" in args.peers and importlib.util.find_spec("elkai") is None:
        raise SystemExit("tsp_peers: LKH needs the elkai package: pip install -e '.[bench]'")
    best = optima()
    with tempfile.TemporaryDirectory(prefix="acokit-tsp-peers-") as folder:
        scratch = Path(folder)
        acotsp = build_acotsp(scratch) if "acotsp" in args.peers else None
        if "acotsp" in args.peers and acotsp is None:
            print(f"tsp_peers: no {ACOTSP_ARCHIVE}: ACOTSP left out")
        for name in args.instances:
            path = find_instance(name, scratch)
            results["instances"][name] = {
                "optimum": best[name],
                "solvers": instance_table(name, path, best[name], args, acotsp),
            }
    results["machine"]["load_average_at_end"] = os.getloadavg()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    _print_table(results)


def _print_table(results: dict) -> None:
    for name, inst in results["instances"].items():
        print(f"{name} (optimum {inst['optimum']:g})")
        solvers = inst["solvers"]
        reference = solvers.get("acotsp mmas 2-opt", {})
        for solver, entry in solvers.items():
            if "median_gap" not in entry:
                print(f"  {solver:<30} failed: {entry.get('error')}")
                continue
            line = (
                f"  {solver:<30} median gap {100 * entry['median_gap']:+6.2f}%  "
                f"best {100 * entry['best_gap']:+6.2f}%  median {entry['median_time_s']:.3f} s"
            )
            if "median_with_load_s" in entry:
                line += f" ({entry['median_with_load_s']:.3f} s with loading)"
            if reference and solver.startswith("acokit"):
                wall = entry["median_time_s"] / reference["median_time_s"]
                cpu = entry["median_cpu_s"] / reference["median_cpu_s"]
                line += f"  {wall:.2f}x ACOTSP (CPU time {cpu:.2f}x)"
            print(line)


def _arguments() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--peers", nargs="+", choices=PEERS + REFERENCES, default=list(PEERS))
    p.add_argument("--peer-python", default="/work/bench-venv-tsp/bin/python")
    p.add_argument("--instances", nargs="+", default=["eil51", "kroA100"])
    p.add_argument("--peer-instances", nargs="+", default=["eil51"])
    p.add_argument("--variants", nargs="+", default=None,
                   help="acokit variants, NAME or NAME:KEY=VALUE,... (default: mmas-2opt "
                   "acs-2opt as-2opt; with ACOTSP or LKH only, mmas-2opt)")  # fmt: skip
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a parameter of acokit's variants, e.g. confirm=none (repeatable)",
    )
    p.add_argument("--ants", type=int, default=30)
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--seeds", type=int, nargs="+", default=None,
                   help="default 0-4 (1-5 with ACOTSP, whose seeds start at 1)")  # fmt: skip
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--as-peer", choices=PEERS, help=argparse.SUPPRESS)
    p.add_argument("--instance", help=argparse.SUPPRESS)
    args = p.parse_args()
    python_peers = any(peer in PEERS for peer in args.peers)
    try:
        args.params = dict(_parameter(text) for text in args.param)
        for label in args.variants or []:
            _variant(label, args)
    except ValueError as exc:
        p.error(str(exc))
    if args.variants is None:
        args.variants = ["mmas-2opt", "acs-2opt", "as-2opt"] if python_peers else ["mmas-2opt"]
    if args.seeds is None:
        args.seeds = [1, 2, 3, 4, 5] if "acotsp" in args.peers else [0, 1, 2, 3, 4]
    if args.out is None:
        args.out = HERE / "results" / ("tsp_peers.json" if python_peers else "tsp_acotsp.json")
    return args


def _parameter(text: str) -> tuple[str, object]:
    """``KEY=VALUE`` with VALUE read as JSON (true, 3, 0.5), else kept as a string."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise ValueError(f"a parameter must be KEY=VALUE: {text!r}")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


if __name__ == "__main__":
    sys.exit(main())
