"""Per-solve overhead on small maps (issue #16, item 1), side by side with a baseline commit:

    python benchmarks/overhead.py [--baseline REF] [--runs 3] [--solves 60]

Three measurements, each in a fresh process with warm kernel caches:

* grid20: PFACO-30-20 on ``examples/maps/grid20.map``, ms per solve (median over seeds), the
  walk kernel's share of it, and the per-iteration Python (everything in a solve but the
  kernel) as a multiple of the kernel's time;
* table-I runs: the 12 configurations of Table I (6 variants x budgets 15-10 and 30-20) on the
  first 15 instances of each of its 3 datasets (540 solves), ms per solve (mean) and the
  kernel's share; and PFACO-30-20 alone on the 15 maps of its 20x20 dataset, everything but
  the kernel as a multiple of the kernel (median over maps);
* ``acokit reproduce table1`` (3,600 runs, 2 workers) into a fresh store: wall seconds of the
  whole command, start-up and report included.

With ``--baseline REF`` the same runs use that commit's ``src`` and ``plugins`` (as in
``cold_start.py``), interleaved run by run with the working tree so that both see the same load
on this shared machine. Writes ``benchmarks/results/overhead.md``; medians over runs.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

from cold_start import ACOKIT, environment, provenance, timed, trees_to_compare, write

RESULTS = Path(__file__).resolve().parent / "results"

# Runs in the measured tree; prints one JSON line. The kernel is timed by wrapping the one
# function every grid walk goes through (acokit.construction.compose.walk).
PROBE = """
import json, statistics, time
import acokit
from acokit.experiments.datasets import load_dataset
from acokit.grid import problem as grid_problem

walk = grid_problem.compose.walk
kernel = [0.0]
def timed(*args):
    t0 = time.perf_counter()
    out = walk(*args)
    kernel[0] += time.perf_counter() - t0
    return out
grid_problem.compose.walk = timed

def solve(*args, **kw):
    kernel[0] = 0.0
    t0 = time.perf_counter()
    acokit.solve(*args, reference=False, **kw)
    return time.perf_counter() - t0, kernel[0]

grid = acokit.read_map("examples/maps/grid20.map")
solve(grid, (0, 0), (19, 19))
grid20 = [solve(grid, (0, 0), (19, 19), ants=30, iterations=20, seed=s) for s in range({solves})]
variants = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")
instances = [i for d in ("10x10", "15x15", "20x20") for i in load_dataset(d).instances[:15]]
for v in variants:
    solve(instances[0].grid, instances[0].start, instances[0].goal, variant=v)
table = [solve(i.grid, i.start, i.goal, variant=v, ants=m, iterations=k, seed=n)
         for n, i in enumerate(instances) for v in variants for m, k in ((15, 10), (30, 20))]
pfaco20 = [solve(i.grid, i.start, i.goal, ants=30, iterations=20, seed=n)
           for n, i in enumerate(instances[30:])]  # Table I's 20x20 maps, PFACO-30-20
wall = statistics.median(w for w, _ in grid20)
share = statistics.median(k / w for w, k in grid20)
print(json.dumps({{
    "grid20_ms": wall * 1e3, "grid20_kernel_share": share,
    "grid20_python_per_kernel": statistics.median((w - k) / k for w, k in grid20),
    "table_ms": sum(w for w, _ in table) / len(table) * 1e3,
    "table_kernel_share": sum(k for _, k in table) / sum(w for w, _ in table),
    "pfaco20_python_per_kernel": statistics.median((w - k) / k for w, k in pfaco20),
}}))
"""


def measure(env: dict[str, str], scratch: Path, solves: int) -> dict[str, float]:
    """One run of the three measurements in the tree that ``env`` points at."""
    _, out = timed([sys.executable, "-c", PROBE.format(solves=solves)], env)
    row = json.loads(out.splitlines()[-1])
    store = Path(tempfile.mkdtemp(dir=scratch)) / "table1.sqlite"
    row["table1_s"], _ = timed([str(ACOKIT), "reproduce", "table1", "--store", str(store),
                              "--workers", "2", "--quiet"], env)  # fmt: skip
    shutil.rmtree(store.parent)
    return row


COLUMNS = (
    ("grid20_ms", "grid20 ms / solve", "{:.2f}"),
    ("grid20_kernel_share", "grid20 kernel share", "{:.0%}"),
    ("grid20_python_per_kernel", "grid20 Python / kernel", "{:.2f}"),
    ("table_ms", "table-I runs ms / solve", "{:.2f}"),
    ("table_kernel_share", "table-I kernel share", "{:.0%}"),
    ("pfaco20_python_per_kernel", "Table I 20x20 PFACO-30-20 Python / kernel", "{:.2f}"),
    ("table1_s", "`reproduce table1` s", "{:.1f}"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--solves", type=int, default=60, help="grid20 solves per run")
    parser.add_argument("--baseline", help="git ref to compare with, side by side")
    parser.add_argument("--out", type=Path, default=RESULTS / "overhead.md")
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="acokit-overhead-"))
    try:
        envs = {name: environment(tree, Path(tempfile.mkdtemp(dir=scratch)))
                for name, tree in trees_to_compare(args.baseline, scratch).items()}  # fmt: skip
        load = [os.getloadavg()]
        for env in envs.values():  # compile each tree's kernels once, untimed
            timed([str(ACOKIT), "reproduce", "table1", "--limit", "1", "--store",
                 str(Path(tempfile.mkdtemp(dir=scratch)) / "warm.sqlite"), "--quiet"], env)  # fmt: skip
        rows: dict[str, list[dict]] = {name: [] for name in envs}
        for i in range(args.runs):  # interleaved: both trees see the same load
            for name, env in envs.items():
                rows[name].append(measure(env, scratch, args.solves))
                print(f"run {i + 1} {name}: {rows[name][-1]}", flush=True)
        load.append(os.getloadavg())
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    head = "| tree | " + " | ".join(label for _, label, _ in COLUMNS) + " |"
    table = [head, "|---|" + "---:|" * len(COLUMNS)]
    for name, runs in rows.items():
        cells = [fmt.format(statistics.median(r[key] for r in runs)) for key, _, fmt in COLUMNS]
        table.append(f"| {name} | " + " | ".join(cells) + " |")
    print("\n".join(table))
    text = "\n".join([
        "# Per-solve overhead on small maps (issue #16, item 1)",
        "",
        f"{provenance(load)} Medians of {args.runs} runs per tree, interleaved; see the "
        "script's docstring for what each column measures.",
        "",
        *table,
        "",
        "Every run: " + "; ".join(
            f"{name}: " + ", ".join(f"{r['grid20_ms']:.2f} ms / {r['table1_s']:.1f} s" for r in runs)
            for name, runs in rows.items()
        ) + " (grid20 ms / solve, `reproduce table1` s).",
        "",
    ])  # fmt: skip
    write(args.out, text)


if __name__ == "__main__":
    main()
