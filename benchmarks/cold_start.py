"""Cold start of ``acokit solve`` (issue #16, item 4), one command:

    python benchmarks/cold_start.py [--runs 3] [--baseline REF] [--solves 30]

Times the README's first command, ``acokit solve examples/maps/grid20.map --start 0,0 --goal
19,19``, wall-clock from process start to exit:

* cold: a fresh process with empty caches (``ACOKIT_CACHE_DIR`` and ``NUMBA_CACHE_DIR`` new
  temporary folders, so no composed kernel and no numba cache file exists: the first solve
  after installing);
* warm: the same command again with those caches filled.

It also times the run itself (PFACO-30-20 on grid20, ``acokit.solve(..., reference=False)``,
per solve in a warm process), since a shorter compile must not cost run time.

With ``--baseline REF`` (a git ref of this repository) the same measurements run on that
commit's ``src`` and ``plugins`` (extracted to a temporary folder and put first on
``PYTHONPATH``), interleaved run by run with the working tree, so that both see the same load on
this shared machine. Both trees' bytecode is compiled first (an installed package has its
``.pyc`` files). Writes ``benchmarks/results/cold_start.md``; medians throughout.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
COMMAND = ["solve", "examples/maps/grid20.map", "--start", "0,0", "--goal", "19,19"]
ACOKIT = Path(sys.executable).with_name("acokit")  # the console script the README runs

# Per-solve time of PFACO-30-20 in a warm process (printed as one number, in ms).
RUN_TIME = """
import statistics, time, acokit
grid = acokit.read_map("examples/maps/grid20.map")
acokit.solve(grid, (0, 0), (19, 19), reference=False)  # compile or load the kernels
times = []
for seed in range({solves}):
    t0 = time.perf_counter()
    acokit.solve(grid, (0, 0), (19, 19), variant="pfaco", ants=30, iterations=20, seed=seed,
                 reference=False)
    times.append(time.perf_counter() - t0)
print(statistics.median(times) * 1e3)
"""


def extract(ref: str, into: Path) -> Path:
    """``ref``'s src and plugins, unpacked under ``into``."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", ref, "src", "plugins"],
                             check=True, capture_output=True).stdout  # fmt: skip
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into


def trees_to_compare(baseline: str | None, scratch: Path) -> dict[str, Path | None]:
    """The trees a benchmark runs side by side: ``baseline``'s src and plugins extracted
    under ``scratch`` (when given), then this working tree (None)."""
    trees: dict[str, Path | None] = {}
    if baseline:
        trees[f"baseline ({baseline})"] = extract(baseline, Path(tempfile.mkdtemp(dir=scratch)))
    trees["this tree"] = None
    return trees


def environment(tree: Path | None, caches: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["ACOKIT_CACHE_DIR"] = str(caches / "acokit")
    env["NUMBA_CACHE_DIR"] = str(caches / "numba")
    env.pop("PYTHONPATH", None)
    if tree is not None:  # before the editable install's finder
        env["PYTHONPATH"] = f"{tree / 'src'}{os.pathsep}{tree / 'plugins'}"
    return env


def timed(args: list[str], env: dict[str, str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({done.returncode}):\n{done.stderr}")
    return wall, done.stdout.strip()


def untimed(line: str) -> str:
    """The command's line without the run's time, which varies."""
    return re.sub(r"[0-9.]+ s, ", "", line)


def measure(tree: Path | None, scratch: Path, solves: int) -> tuple[float, float, float, str]:
    """Cold and warm wall seconds of the command, then ms per solve in a warm process (the
    same caches), and what the command printed."""
    caches = Path(tempfile.mkdtemp(dir=scratch))
    env = environment(tree, caches)
    try:
        cold, out = timed([str(ACOKIT), *COMMAND], env)
        warm, again = timed([str(ACOKIT), *COMMAND], env)
        if untimed(again) != untimed(out):
            sys.exit(f"the warm run printed something else:\n{out}\n{again}")
        _, ms = timed([sys.executable, "-c", RUN_TIME.format(solves=solves)], env)
    finally:
        shutil.rmtree(caches)
    return cold, warm, float(ms.splitlines()[-1]), out


def provenance(load: list) -> str:
    """The results file's line on how it was made: the command, the machine, the load."""
    command = " ".join([f"python benchmarks/{Path(sys.argv[0]).name}", *sys.argv[1:]])
    return (f"Command: `{command}`. Machine: {machine()}; load average "
            f"{[round(x, 2) for x in load[0]]} at the start, {[round(x, 2) for x in load[1]]} at "
            "the end.")  # fmt: skip


def write(out: Path, text: str) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"wrote {out}")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import numpy

    return (f"{cpu}, {os.cpu_count()} cores shared with other jobs; Python "
            f"{platform.python_version()}, numpy {numpy.__version__}, numba {numba.__version__}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="cold (and warm) runs per tree")
    parser.add_argument("--solves", type=int, default=30, help="solves per run-time measurement")
    parser.add_argument("--baseline", help="git ref to compare with, side by side")
    parser.add_argument("--out", type=Path, default=RESULTS / "cold_start.md")
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="acokit-cold-"))
    try:
        trees = trees_to_compare(args.baseline, scratch)
        for tree in trees.values():
            where = tree if tree is not None else ROOT
            subprocess.run([sys.executable, "-m", "compileall", "-q", str(where / "src"),
                            str(where / "plugins")], check=True)  # fmt: skip
        load = [os.getloadavg()]
        cold: dict[str, list[float]] = {name: [] for name in trees}
        warm: dict[str, list[float]] = {name: [] for name in trees}
        ms: dict[str, list[float]] = {name: [] for name in trees}
        outputs: dict[str, str] = {}
        for i in range(args.runs):  # interleaved: both trees see the same load
            for name, tree in trees.items():
                c, w, m, outputs[name] = measure(tree, scratch, args.solves)
                cold[name].append(c)
                warm[name].append(w)
                ms[name].append(m)
                print(f"run {i + 1} {name}: cold {c:.2f} s, warm {w:.2f} s, "
                      f"{ms[name][-1]:.1f} ms/solve", flush=True)  # fmt: skip
        load.append(os.getloadavg())
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if len({untimed(o) for o in outputs.values()}) > 1:
        print("note: the trees printed different results:", *outputs.values(), sep="\n")
    rows = [
        f"| {name} | {statistics.median(cold[name]):.2f} | {statistics.median(warm[name]):.2f} | "
        f"{statistics.median(ms[name]):.1f} | "
        f"{', '.join(f'{c:.1f}' for c in cold[name])} | {', '.join(f'{m:.1f}' for m in ms[name])} |"
        for name in trees
    ]  # fmt: skip
    table = [
        "| tree | cold s (median) | warm s (median) | run ms / solve (median) | cold runs s | "
        "run ms / solve per run |",
        "|---|---:|---:|---:|---:|---:|",
        *rows,
    ]
    print("\n".join(table))
    text = "\n".join([
        "# Cold start of `acokit solve` (issue #16, item 4)",
        "",
        provenance(load),
        "",
        f"`acokit {' '.join(COMMAND)}`, wall-clock from process start to exit: cold = "
        "empty `ACOKIT_CACHE_DIR` and `NUMBA_CACHE_DIR` (the first solve after installing), "
        "warm = the same command again. Run = one PFACO-30-20 solve on grid20 in a warm "
        f"process (`acokit.solve(..., reference=False)`, median of {args.solves} seeds). "
        f"{args.runs} runs per tree, interleaved.",
        "",
        *table,
        "",
        f"Output: `{next(iter(outputs.values()))}`"
        + ("" if len({untimed(o) for o in outputs.values()}) == 1 else " (the trees differ: see the log)"),
        "",
    ])  # fmt: skip
    write(args.out, text)


if __name__ == "__main__":
    main()
