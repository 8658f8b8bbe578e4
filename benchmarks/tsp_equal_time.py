"""acokit and ACOTSP side by side at equal time on the TSP: MMAS + 3-opt, 25 ants, 10 s.

For each seed, one after the other (never two solvers at once on this 2-core machine):
each acokit variant solves with ``time_limit`` (wall seconds, counted from the colony's
initialisation; the instance is loaded and the kernels compiled beforehand by a warm-up
solve), then ACOTSP (``--mmas -m ANTS -l 3 -d 1 -t SECONDS -s 1``) on the same file.
ACOTSP stops once both its tour budget ``-s`` and its time ``-t`` are used up, so ``-s 1``
leaves the time alone in charge; its clock is the process's CPU time (user + system), so its
wall time is recorded too. ACOTSP prints its iteration count only every 100 iterations:
its ``iterations`` is the larger of that last printed count and the iteration of its best
tour (the run did up to 99 more).

ACOTSP is built from the tarball in ``../shared/peers`` into a scratch folder (a fresh
temporary one unless ``--scratch``), never into the project; its GPL source is only
compiled and run. Every acokit tour is checked to be a permutation and re-measured here.

    python benchmarks/tsp_equal_time.py                  # pr1002, seeds 1-5, 10 s each
    python benchmarks/tsp_equal_time.py --seeds 1 2 3 --seconds 5 --variants mmas-3opt
    python benchmarks/tsp_equal_time.py --variants mmas-3opt mmas-3opt:confirm=true

Writes ``benchmarks/results/tsp_equal_time.json`` (every run) and ``tsp_equal_time.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shlex
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PEERS = ROOT.parent / "shared" / "peers"
TARBALL = "ACOTSPQAP-17c40f4.tar.gz"
BEST_SOLUTIONS = ROOT / "tests" / "data" / "tsplib" / "bestSolutions.txt"


def optimum_of(name: str) -> float:
    """The instance's optimum from TSPLIB's table bundled with the tests."""
    for line in BEST_SOLUTIONS.read_text().splitlines():
        words = line.replace(":", " ").split()
        if words and words[0] == name:
            return float(words[1])
    sys.exit(f"{BEST_SOLUTIONS}: no optimum listed for {name!r}")


def build_acotsp(peers: Path, scratch: Path) -> Path:
    """Unpack ACOTSP into ``scratch`` and compile it with its own Makefile; the binary."""
    with tarfile.open(peers / TARBALL) as archive:
        archive.extractall(scratch, filter="data")
    source = scratch / "ACOTSPQAP"
    subprocess.run(["make", "-C", str(source), "acotsp"], check=True, capture_output=True)
    return source / "acotsp"


def run_acotsp(binary: Path, instance: Path, seed: int, ants: int, seconds: float) -> dict:
    """One ACOTSP run in a folder of its own (it writes report files where it runs)."""
    cmd = [str(binary), "-i", str(instance.resolve()), "--mmas", "-m", str(ants), "-l", "3",
           "-d", "1", "-t", str(seconds), "-s", "1", "-r", "1", "--seed", str(seed)]  # fmt: skip
    with tempfile.TemporaryDirectory() as work:
        start = time.perf_counter()
        done = subprocess.run(cmd, cwd=work, capture_output=True, text=True, check=True)
        wall = time.perf_counter() - start
        report = (Path(work) / f"best.{instance.stem}").read_text()
    out = done.stdout
    printed = [int(i) for i in re.findall(r"try 0, iteration (\d+)", out)]
    found_at = int(re.search(r"found after (\d+) iterations", out).group(1))
    return {
        "seed": seed,
        "length": float(re.search(r"Best Solution in try 0 is (\d+)", out).group(1)),
        "iterations": max(printed + [found_at]),  # a lower bound, see the module's text
        "found_at_iteration": found_at,
        "cpu_s": float(re.search(r"Tot\.time ([\d.]+)", report).group(1)),
        "wall_s": wall,
        "command": shlex.join(cmd),
    }


def variant_and_params(spec: str) -> tuple[str, dict]:
    """``NAME`` or ``NAME:param=value,...`` (values in JSON: ``confirm=true``, ``rho=0.1``)."""
    name, _, rest = spec.partition(":")
    pairs = (item.split("=", 1) for item in rest.split(",") if item)
    return name, {key: json.loads(value) for key, value in pairs}


def run_acokit(problem, spec: str, seed: int, ants: int, seconds: float, optimum) -> dict:
    from acokit.tsp import solve_tsp, tour_length

    variant, params = variant_and_params(spec)
    cpu = time.process_time()
    result = solve_tsp(problem, variant, ants=ants, iterations=1_000_000, seed=seed,
                       time_limit=seconds, optimum=optimum, params=params)  # fmt: skip
    cpu = time.process_time() - cpu
    assert problem.is_legal(result.route), "acokit returned a tour that is no permutation"
    assert tour_length(result.route, problem.dist) == result.length
    return {
        "seed": seed,
        "length": result.length,
        "iterations": result.iterations_run,
        "found_at_iteration": result.convergence_iteration + 1,
        "cpu_s": cpu,  # the whole call's; below wall_s when other jobs share the cores
        "wall_s": result.time_s,
    }


def summarise(runs: list[dict], optimum: float) -> dict:
    gaps = [r["length"] / optimum - 1 for r in runs]
    return {
        "runs": runs,
        "median_length": statistics.median(r["length"] for r in runs),
        "median_gap": statistics.median(gaps),
        "best_gap": min(gaps),
        "worst_gap": max(gaps),
        "median_iterations": statistics.median(r["iterations"] for r in runs),
        "median_cpu_s": statistics.median(r["cpu_s"] for r in runs),
        "median_wall_s": statistics.median(r["wall_s"] for r in runs),
    }


def main() -> None:
    args = _arguments()
    from acokit.tsp import TSPProblem, solve_tsp

    optimum = optimum_of(args.instance.stem)
    problem = TSPProblem(args.instance)
    for spec in args.variants:  # compile (or load) the kernels outside the timed runs
        variant, params = variant_and_params(spec)
        solve_tsp(problem, variant, ants=args.ants, iterations=2, seed=0, params=params)
    binary = None
    if not args.no_acotsp:
        scratch = args.scratch or Path(tempfile.mkdtemp(prefix="acotsp-"))
        binary = build_acotsp(args.peers, scratch)
    runs: dict[str, list[dict]] = {f"acokit {v}": [] for v in args.variants}
    if binary:
        runs["ACOTSP mmas 3-opt"] = []
    load_start = os.getloadavg()
    for seed in args.seeds:
        for variant in args.variants:
            runs[f"acokit {variant}"].append(
                run_acokit(problem, variant, seed, args.ants, args.seconds, optimum)
            )
        if binary:
            runs["ACOTSP mmas 3-opt"].append(
                run_acotsp(binary, args.instance, seed, args.ants, args.seconds)
            )
        print(f"seed {seed}: " + ", ".join(f"{k} {v[-1]['length']:g}" for k, v in runs.items()))
    results = {
        "instance": args.instance.stem,
        "optimum": optimum,
        "ants": args.ants,
        "seconds": args.seconds,
        "seeds": args.seeds,
        "command": shlex.join(["python", "benchmarks/tsp_equal_time.py", *sys.argv[1:]]),
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_average_at_start": load_start,
            "load_average_at_end": os.getloadavg(),
        },
        "solvers": {name: summarise(r, optimum) for name, r in runs.items()},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    args.out.with_suffix(".md").write_text(markdown(results))
    print(markdown(results))


def markdown(res: dict) -> str:
    machine = res["machine"]
    lines = [
        f"# {res['instance']} at equal time: {res['ants']} ants, {res['seconds']:g} s",
        "",
        f"Measured with `{res['command']}` (Python {machine['python']}, {machine['cpus']} "
        f"cores shared with other jobs, load average {machine['load_average_at_start'][0]:.1f} "
        f"at the start and {machine['load_average_at_end'][0]:.1f} at the end). Optimum "
        f"{res['optimum']:g}; seeds {', '.join(map(str, res['seeds']))}. acokit's limit is wall "
        "time, ACOTSP's CPU time (user + system); a CPU time below the wall time means other "
        "jobs took part of the cores. ACOTSP's iterations are a lower bound (it prints every "
        "100th; up to 99 more ran).",
        "",
        "| solver | median gap | best / worst gap | median length | median iterations "
        "| median CPU / wall s |",
        "|---|---|---|---|---|---|",
    ]
    for name, s in res["solvers"].items():
        lines.append(
            f"| {name} | {100 * s['median_gap']:+.2f}% | {100 * s['best_gap']:+.2f}% / "
            f"{100 * s['worst_gap']:+.2f}% | {s['median_length']:g} | "
            f"{s['median_iterations']:g} | {s['median_cpu_s']:.1f} / {s['median_wall_s']:.1f} |"
        )
    lines += ["", "Every run (length, iterations, iteration of the best tour):", "",
              "| solver | " + " | ".join(f"seed {s}" for s in res["seeds"]) + " |",
              "|---|" + "---|" * len(res["seeds"])]  # fmt: skip
    for name, s in res["solvers"].items():
        cells = [
            f"{r['length']:g}, {r['iterations']}, {r['found_at_iteration']}" for r in s["runs"]
        ]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _arguments() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--instance", type=Path, default=HERE / "data" / "tsplib" / "pr1002.tsp")
    p.add_argument(
        "--variants",
        nargs="+",
        default=["mmas-3opt", "mmas-2opt"],
        help="NAME or NAME:param=value,... (JSON values)",
    )
    p.add_argument("--ants", type=int, default=25)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    p.add_argument("--peers", type=Path, default=PEERS, help=f"folder holding {TARBALL}")
    p.add_argument("--scratch", type=Path, help="where to build ACOTSP (default: a temp dir)")
    p.add_argument("--no-acotsp", action="store_true", help="acokit alone")
    p.add_argument("--out", type=Path, default=HERE / "results" / "tsp_equal_time.json")
    return p.parse_args()


if __name__ == "__main__":
    main()
