"""Memory and scale: time and peak memory of one solve on pr2392 and on a 1024x1024 map.

Each case runs in a fresh subprocess (so that peak memory is the solve's own, read from
`resource.getrusage(RUSAGE_SELF).ru_maxrss` at the end), after a warm-up solve on a small
instance in the same process, so that compiling is not timed. pr2392 comes from the ACOTSP
source archive in `../shared/peers` (unpacked into a scratch folder, with TSPLIB's published
optimum beside it); the 1024x1024 map is made here: 20% random obstacles, the largest
8-connected free region kept, start and goal in opposite corners of it.

    python benchmarks/scale.py [--repeats 3]

Writes `benchmarks/results/scale.md`.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PEERS = ROOT.parent / "shared" / "peers" / "ACOTSPQAP-17c40f4.tar.gz"
RESULTS = HERE / "results"

#: (label, kind, variant, ants, iterations)
CASES = [
    ("pr2392, mmas-2opt, 25 ants x 20 iterations", "tsp", "mmas-2opt", 25, 20),
    ("1024x1024 random 20%, pfaco-large, 30 ants x 20 iterations", "grid", "pfaco-large", 30, 20),
]

CHILD = r"""
import json, resource, sys, time
import numpy as np
import acokit
from acokit.tsp import solve_tsp
kind, path, variant, ants, iterations, start, goal = json.loads(sys.argv[1])
if kind == "tsp":
    solve_tsp(sys.argv[2], variant, ants=2, iterations=2, seed=0)  # compile
    t0 = time.perf_counter()
    r = solve_tsp(path, variant, ants=ants, iterations=iterations, seed=0)
else:
    acokit.solve(np.zeros((8, 8), bool), (0, 0), (7, 7), variant=variant, ants=2,
                 iterations=2, seed=0)  # compile (False: a free cell)
    t0 = time.perf_counter()
    r = acokit.solve(path, tuple(start), tuple(goal), variant=variant, ants=ants,
                     iterations=iterations, seed=0)
wall = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux -> MiB
print(json.dumps({"wall_s": wall, "peak_mib": peak, "gap": r.gap, "success": bool(r.success),
                  "length": float(r.length), "optimum": r.optimum}))
"""


def big_map(folder: Path, side: int = 1024, seed: int = 1) -> tuple[Path, tuple, tuple]:
    rng = np.random.default_rng(seed)
    free = rng.random((side, side)) >= 0.2
    labels, n = ndimage.label(free, structure=np.ones((3, 3)))
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    free = labels == sizes.argmax()
    ys, xs = np.nonzero(free)
    corner = np.argmin(xs + ys), np.argmax(xs + ys)
    start, goal = (int(xs[corner[0]]), int(ys[corner[0]])), (int(xs[corner[1]]), int(ys[corner[1]]))
    rows = ["".join("." if f else "@" for f in row) for row in free]
    path = folder / f"random20-{side}.map"
    path.write_text(f"type octile\nheight {side}\nwidth {side}\nmap\n" + "\n".join(rows) + "\n")
    return path, start, goal


def tsp_file(folder: Path) -> Path | None:
    if not PEERS.is_file():
        return None
    with tarfile.open(PEERS) as tar:
        member = tar.getmember("ACOTSPQAP/tsp/pr2392.tsp")
        member.name = "pr2392.tsp"
        tar.extract(member, folder, filter="data")
    shutil.copy(ROOT / "tests" / "data" / "tsplib" / "bestSolutions.txt", folder)
    return folder / "pr2392.tsp"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        grid, start, goal = big_map(scratch)
        tsp = tsp_file(scratch)
        small_tsp = ROOT / "tests" / "data" / "tsplib" / "eil51.tsp"
        for label, kind, variant, ants, iterations in CASES:
            if kind == "tsp" and tsp is None:
                print(f"scale: no {PEERS}: skipping {label}")
                continue
            path = str(tsp if kind == "tsp" else grid)
            spec = json.dumps([kind, path, variant, ants, iterations, start, goal])
            runs = []
            for _ in range(args.repeats):
                out = subprocess.run([sys.executable, "-c", CHILD, spec, str(small_tsp)],
                                     capture_output=True, text=True)  # fmt: skip
                if out.returncode:
                    sys.exit(f"scale: {label} failed:\n{out.stderr}")
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            rows.append((label, runs))
            print(label, runs)
    lines = [
        "# Memory and scale", "",
        f"Measured with `python benchmarks/scale.py --repeats {args.repeats}` on "
        f"{platform.node()} ({os.cpu_count()} cores, shared), {time.strftime('%Y-%m-%d')}; "
        "one solve per fresh process after a warm-up solve (compiling not timed); peak "
        "memory is the process's maximum resident set (Python, numpy, numba and the problem "
        "included).", "",
        "| case | wall (median) | peak memory (median) | gap | success |", "|---|---|---|---|---|",
    ]  # fmt: skip
    for label, runs in rows:
        wall = statistics.median(r["wall_s"] for r in runs)
        peak = statistics.median(r["peak_mib"] for r in runs)
        gaps = ", ".join("-" if r["gap"] is None else f"{100 * r['gap']:.2f}%" for r in runs)
        ok = sum(r["success"] for r in runs)
        lines.append(f"| {label} | {wall:.2f} s | {peak:.0f} MiB | {gaps} | {ok}/{len(runs)} |")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "scale.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
