"""Grid speed and scale benchmark of acokit (issues #2 "Speed" and #6), one command:

    /work/venv/bin/python benchmarks/grid.py [--quick] [--peer-python PATH] [--skip-peer]

Writes ``benchmarks/results/grid.json`` (every number), ``benchmarks/results/grid.md`` (the
summary) and ``benchmarks/results/cost_growth.png`` (log-log time per solve vs map side).

Sections:
  a. speed: PFACO-30-20 on grid20 and the 49x49 to 65x81 Moving AI maps: time per solve,
     end-to-end ant-steps/s, kernel-only ant-steps/s (time inside the walk kernel), and
     the numba compile cost (cold cache, then with the ``cache=True`` files present);
  b. peer: python-motion-planning 1.1.1 (separate venv) and acokit PFACO on grid20 at
     30 x 20, five seeds, in this same run; per-seed time ratio and path gap;
  c. scale: success, gap and time at 30-20 on rand50, rand100 and the 256x256 maps of
     benchmarks/maps (``make_maps.py``), for ``pfaco`` and acokit's ``pfaco-large``;
  d. memory: peak RSS growth of one solve (a fresh process per point) vs free cells x ants;
  e. cost growth: time per solve vs map side 16..256 (random 20% maps), table and plot.

Timing: wall-clock ``time.perf_counter`` around ``acokit.solve(..., reference=False)`` in a
warm process (maps loaded, kernels compiled), plus thread CPU time beside it; medians. The
machine is shared: the load average is recorded at the start and end of every section.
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
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DATA = ROOT.parent / "shared" / "data"
RESULTS = HERE / "results"
MAPS = HERE / "maps"
sys.path.insert(0, str(HERE))

from make_maps import largest_region  # noqa: E402

import acokit  # noqa: E402
import acokit.grid.problem as grid_problem  # noqa: E402

PEER_PYTHON = "/work/bench-venv-pmp/bin/python"
PEER_BASELINE = {"time_s": 0.32, "gap": 1.0}  # measured here earlier (data/README.md)


def calibration() -> float:
    """ns per dependent float add in a compiled loop (about 4 cycles on an idle core): how
    fast this shared machine ran during the benchmark."""
    from numba import njit

    @njit
    def chain(n):
        x = 1.0
        for _ in range(n):
            x = x + 1e-9
        return x

    chain(10)
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        chain(20_000_000)
        best = min(best, (time.perf_counter() - t0) / 20_000_000 * 1e9)
    return best


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


class KernelTimer:
    """Times every call of the composed walk kernel inside solves (patches compose.walk)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.steps = 0
        self._orig = grid_problem.compose.walk

    def __enter__(self) -> KernelTimer:
        orig = self._orig

        def timed(*args):
            t0 = time.perf_counter()
            out = orig(*args)
            self.seconds += time.perf_counter() - t0
            self.steps += int(out[0][3])
            return out

        grid_problem.compose.walk = timed
        return self

    def __exit__(self, *exc) -> None:
        grid_problem.compose.walk = self._orig


def timed_solve(grid, start, goal, variant="pfaco", ants=30, iterations=20, seed=0,
                time_limit=None):  # fmt: skip
    c0, t0 = time.thread_time(), time.perf_counter()
    with KernelTimer() as kt:
        r = acokit.solve(grid, start, goal, variant=variant, ants=ants, iterations=iterations,
                         seed=seed, reference=False, time_limit=time_limit)  # fmt: skip
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    return r, {"wall_s": wall, "cpu_s": cpu, "kernel_s": kt.seconds, "steps": r.steps,
               "length": r.length if r.success else None, "success": r.success}  # fmt: skip


def summary(rows: list[dict]) -> dict:
    med = lambda k: statistics.median(r[k] for r in rows)  # noqa: E731
    steps = med("steps")
    return {
        "solves": len(rows),
        "wall_s_median": med("wall_s"),
        "cpu_s_median": med("cpu_s"),
        "kernel_s_median": med("kernel_s"),
        "steps_median": steps,
        "msteps_per_s_end_to_end": statistics.median(r["steps"] / r["wall_s"] for r in rows) / 1e6,
        "msteps_per_s_end_to_end_cpu": statistics.median(r["steps"] / r["cpu_s"] for r in rows)
        / 1e6,
        "msteps_per_s_kernel": statistics.median(r["steps"] / r["kernel_s"] for r in rows) / 1e6,
        "kernel_share": statistics.median(r["kernel_s"] / r["wall_s"] for r in rows),
    }


def longest_scenario(scen: Path) -> acokit.Scenario:
    return max(acokit.read_scenarios(scen), key=lambda s: s.optimal_length)


def speed_cases() -> list[tuple[str, Path, tuple, tuple, float]]:
    cases = [("grid20 (20x20)", DATA / "bench" / "grid20.map", (0, 0), (19, 19), 47.31370850)]
    for name, scen in (
        ("arena (49x49)", "arena.map.scen"),
        ("den312d (65x81)", "den312d-random-1.scen"),
    ):
        s = longest_scenario(DATA / "movingai" / "scen" / scen)
        cases.append(
            (name, DATA / "movingai" / "maps" / s.map_name, s.start, s.goal, s.optimal_length)
        )
    cases.append(("rand50 (50x50)", DATA / "bench" / "rand50.map", (0, 0), (49, 49), 79.84062043))
    return cases


def section_speed(seeds: list[int], repeat: int) -> dict:
    out = {"load_start": load(), "cases": []}
    for name, path, start, goal, optimum in speed_cases():
        grid = acokit.read_map(path)
        timed_solve(grid, start, goal, seed=999)  # warm: kernels loaded, catalogue built
        rows = []
        for _ in range(repeat):
            for seed in seeds:
                r, row = timed_solve(grid, start, goal, seed=seed)
                row["gap"] = r.length / optimum - 1 if r.success else None
                rows.append(row)
        out["cases"].append({"map": name, "file": str(path.relative_to(DATA)), "start": start,
                             "goal": goal, "optimum": optimum, **summary(rows),
                             "gap_median": statistics.median(r["gap"] for r in rows if r["gap"] is not None),
                             "runs": rows})  # fmt: skip
        print(f"  speed {name}: {out['cases'][-1]['wall_s_median'] * 1e3:.1f} ms/solve, "
              f"{out['cases'][-1]['msteps_per_s_end_to_end']:.1f} M steps/s end-to-end, "
              f"{out['cases'][-1]['msteps_per_s_kernel']:.1f} M steps/s kernel", flush=True)  # fmt: skip
    out["load_end"] = load()
    return out


COMPILE_PROBE = textwrap.dedent("""
    import json, time
    t0 = time.perf_counter()
    import acokit
    acokit.catalogue()
    t1 = time.perf_counter()
    g = acokit.read_map({map!r})
    r = acokit.solve(g, (0, 0), (19, 19), seed=0, reference=False)
    t2 = time.perf_counter()
    r = acokit.solve(g, (0, 0), (19, 19), seed=0, reference=False)
    t3 = time.perf_counter()
    print(json.dumps({{"import_s": t1 - t0, "first_solve_s": t2 - t1, "warm_solve_s": t3 - t2}}))
""")


def section_compile() -> dict:
    """First solve in a fresh process: with an empty numba cache, then with the cache."""
    code = COMPILE_PROBE.format(map=str(DATA / "bench" / "grid20.map"))
    out = {"load_start": load()}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    for key, proc in (("cold_cache", cold), ("with_cache", warm)):
        try:
            out[key] = json.loads(proc.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            out[key] = {"error": proc.stderr[-2000:]}
    out["load_end"] = load()
    c, w = out["cold_cache"], out["with_cache"]
    if "first_solve_s" in c and "first_solve_s" in w:
        out["compile_s"] = c["first_solve_s"] - c["warm_solve_s"]
        out["cached_load_s"] = w["first_solve_s"] - w["warm_solve_s"]
        print(
            f"  compile: cold {out['compile_s']:.2f} s, cached {out['cached_load_s']:.2f} s",
            flush=True,
        )
    return out


def section_peer(peer_python: str, seeds: list[int]) -> dict:
    path = DATA / "bench" / "grid20.map"
    start, goal, optimum = (0, 0), (19, 19), 47.31370850
    out = {"load_start": load(), "map": "bench/grid20.map", "ants": 30, "iterations": 20,
           "optimum": optimum, "seeds": seeds}  # fmt: skip
    if not Path(peer_python).exists():
        out["skipped"] = f"peer environment {peer_python} not found"
        print(f"  peer: skipped ({out['skipped']})")
        return out
    grid = acokit.read_map(path)
    timed_solve(grid, start, goal, seed=999)
    # Interleaved, seed by seed, so that both see the same load: one peer process per seed
    # (its import is not timed), then acokit on the same seed three times (deterministic:
    # same path each time; the median time is kept).
    peer = {"runs": []}
    ours = []
    for seed in seeds:
        cmd = [peer_python, str(HERE / "peer_pmp.py"), str(path), "--start", "0,0", "--goal",
               "19,19", "--seeds", str(seed), "--ants", "30", "--iterations", "20"]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True)
        try:
            one = json.loads(proc.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            out["skipped"] = f"peer failed: {proc.stderr[-1500:]}"
            return out
        peer["version"] = one["version"]
        peer["runs"] += one["runs"]
        rows = [timed_solve(grid, start, goal, seed=seed) for _ in range(3)]
        r, _ = rows[0]
        row = dict(rows[0][1], wall_s=statistics.median(x[1]["wall_s"] for x in rows),
                   cpu_s=statistics.median(x[1]["cpu_s"] for x in rows),
                   wall_s_all=[x[1]["wall_s"] for x in rows])  # fmt: skip
        row["gap"] = r.length / optimum - 1
        row["legal"] = bool(acokit.GridProblem(grid, start, goal).is_legal(r.route))
        ours.append(row)
    ratios = [p["time_s"] / o["wall_s"] for p, o in zip(peer["runs"], ours, strict=True)]
    out.update(
        {
            "peer": peer,
            "acokit": ours,
            "speedup_per_seed": ratios,
            "speedup_median": statistics.median(ratios),
            "speedup_cpu_per_seed": [
                p["cpu_s"] / o["cpu_s"] for p, o in zip(peer["runs"], ours, strict=True)
            ],
            "acokit_gap_median": statistics.median(o["gap"] for o in ours),
            "acokit_gap_max": max(o["gap"] for o in ours),
            "peer_gap_median": statistics.median(
                (p["length"] / optimum - 1) if p["success"] else math.inf for p in peer["runs"]
            ),
            "peer_time_median": statistics.median(p["time_s"] for p in peer["runs"]),
            "acokit_time_median": statistics.median(o["wall_s"] for o in ours),
            "speedup_cpu_median": statistics.median(
                p["cpu_s"] / o["cpu_s"] for p, o in zip(peer["runs"], ours, strict=True)
            ),
            "load_end": load(),
        }
    )
    print(f"  peer: {out['peer_time_median']:.3f} s vs acokit {out['acokit_time_median'] * 1e3:.1f} ms"
          f" -> {out['speedup_median']:.0f}x; gaps {pct(out['peer_gap_median'], 1)} vs "
          f"{pct(out['acokit_gap_median'])}", flush=True)  # fmt: skip
    return out


def scale_cases() -> list[tuple[str, Path, tuple, tuple, float]]:
    cases = [
        ("rand50", DATA / "bench" / "rand50.map", (0, 0), (49, 49), 79.84062043),
        ("rand100", DATA / "bench" / "rand100.map", (0, 0), (99, 99), 159.92388155),
    ]
    for s in acokit.read_scenarios(MAPS / "scale.scen"):
        cases.append((s.map_name[:-4], MAPS / s.map_name, s.start, s.goal, s.optimal_length))
    return cases


def section_scale(variants: list[str], seeds: list[int], limit: float) -> dict:
    out = {"load_start": load(), "time_limit_s": limit, "ants": 30, "iterations": 20, "cases": []}
    warm = acokit.read_map(DATA / "bench" / "grid20.map")
    for variant in variants:  # untimed: load each variant's kernels (a fresh cache compiles them)
        acokit.solve(warm, (0, 0), (19, 19), variant=variant, iterations=1, reference=False)
    for name, path, start, goal, optimum in scale_cases():
        grid = acokit.read_map(path)
        for variant in variants:
            rows = []
            for seed in seeds:
                r, row = timed_solve(
                    grid, start, goal, variant=variant, seed=seed, time_limit=limit
                )
                row["gap"] = r.length / optimum - 1 if r.success else None
                row["within_limit"] = row["wall_s"] <= limit and r.iterations_run == 20
                row["legal"] = bool(
                    r.success and acokit.GridProblem(grid, start, goal).is_legal(r.route)
                )
                rows.append(row)
            ok = [r for r in rows if r["success"] and r["within_limit"]]
            case = {
                "map": name, "variant": variant, "optimum": optimum, "free_cells": int(grid.free.sum()),
                "side": max(grid.width, grid.height),
                "success_rate": len(ok) / len(rows),
                "gap_median": statistics.median(r["gap"] for r in ok) if ok else None,
                "gap_max": max(r["gap"] for r in ok) if ok else None,
                "wall_s_median": statistics.median(r["wall_s"] for r in rows),
                "wall_s_max": max(r["wall_s"] for r in rows),
                "runs": rows,
            }  # fmt: skip
            out["cases"].append(case)
            gap = "-" if case["gap_median"] is None else f"{case['gap_median']:+.2%}"
            print(f"  scale {name} {variant}: success {case['success_rate']:.0%}, gap {gap}"
                  f" (max {case['gap_max']:+.2%}), {case['wall_s_median']:.2f} s", flush=True)  # fmt: skip
    out["load_end"] = load()
    return out


MEMORY_PROBE = textwrap.dedent("""
    import gc, json, os, threading, time
    import acokit
    page = os.sysconf("SC_PAGE_SIZE")
    def rss():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * page
    warm = acokit.read_map({warm!r})
    acokit.solve(warm, (0, 0), (19, 19), ants=2, iterations=2, seed=0, reference=False)
    g = acokit.read_map({map!r})
    gc.collect()
    base = rss()
    peak = [base]
    done = threading.Event()
    def sample():
        while not done.is_set():
            peak[0] = max(peak[0], rss())
            time.sleep(0.0005)
    t = threading.Thread(target=sample, daemon=True)
    t.start()
    r = acokit.solve(g, {start!r}, {goal!r}, variant={variant!r}, ants={ants}, iterations=20,
                     seed=0, reference=False)
    done.set()
    t.join()
    peak[0] = max(peak[0], rss())
    print(json.dumps({{"base_bytes": base, "peak_bytes": peak[0], "success": r.success}}))
""")


def section_memory(points: list[tuple], variant: str) -> dict:
    """Peak resident memory growth of one solve over the process's resident memory before it.

    One fresh process per point; a thread samples /proc/self/statm every 0.5 ms while the
    solve runs (the walk kernel releases the GIL), and glibc's mmap threshold is pinned to
    64 KiB (MALLOC_MMAP_THRESHOLD_) so that freed arrays leave the resident set at once
    instead of staying in a heap that grew in an earlier iteration. Numba's own allocations
    (the kernel's routes and visited arrays) are invisible to tracemalloc, hence RSS.
    """
    method = (
        "RSS growth during one solve in a fresh process, sampled every 0.5 ms by a thread, "
        "glibc mmap threshold pinned to 64 KiB (numba's allocations are invisible to tracemalloc)"
    )
    out = {"load_start": load(), "variant": variant, "method": method, "points": []}
    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_="65536")
    for name, grid, path, start, goal, ants in points:
        code = MEMORY_PROBE.format(warm=str(DATA / "bench" / "grid20.map"), map=str(path),
                                   start=start, goal=goal, variant=variant, ants=ants)  # fmt: skip
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        try:
            m = json.loads(proc.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            out["points"].append({"map": name, "ants": ants, "error": proc.stderr[-1500:]})
            continue
        free = int(grid.free.sum())
        grow = m["peak_bytes"] - m["base_bytes"]
        out["points"].append({"map": name, "ants": ants, "free_cells": free,
                              "cells": grid.width * grid.height, "peak_growth_bytes": grow,
                              "bytes_per_free_cell_x_ant": grow / (free * ants),
                              "peak_rss_bytes": m["peak_bytes"], "base_rss_bytes": m["base_bytes"]})  # fmt: skip
        p = out["points"][-1]
        print(
            f"  memory {name} M={ants}: +{grow / 2**20:.1f} MiB "
            f"({p['bytes_per_free_cell_x_ant']:.1f} B per free cell x ant)",
            flush=True,
        )
    pts = [p for p in out["points"] if "error" not in p]
    if len(pts) >= 2:
        x = np.log([p["free_cells"] * p["ants"] for p in pts])
        y = np.log([max(p["peak_growth_bytes"], 1) for p in pts])
        out["loglog_slope_vs_free_cells_x_ants"] = float(np.polyfit(x, y, 1)[0])
    same = [p for p in pts if p["map"] == pts[2]["map"]] if len(pts) > 2 else []
    if len({p["ants"] for p in same}) >= 2:  # one map, several colony sizes: the per-ant part
        b, c0 = np.polyfit([p["ants"] * p["free_cells"] for p in same],
                           [p["peak_growth_bytes"] for p in same], 1)  # fmt: skip
        out["per_ant_fit"] = {"map": same[0]["map"], "bytes_per_free_cell_per_ant": float(b),
                              "fixed_bytes": float(c0), "fixed_bytes_per_cell": float(c0) / same[0]["cells"]}  # fmt: skip
    out["load_end"] = load()
    return out


def random_square(side: int) -> acokit.Grid:
    """A random 20% map of the given side whose corners are connected (first seed that works)."""
    for seed in range(1, 100):
        blocked = np.random.default_rng(seed).random((side, side)) < 0.2
        blocked[0, 0] = blocked[side - 1, side - 1] = False
        free = largest_region(~blocked)
        if free[0, 0] and free[side - 1, side - 1]:
            return acokit.Grid.from_array(~free, name=f"random20-{side}")
    raise RuntimeError(f"no connected random map of side {side}")


def section_growth(sides: list[int], variants: list[str], seeds: list[int]) -> dict:
    out = {"load_start": load(), "rows": []}
    warm = random_square(sides[0])
    for variant in variants:  # catalogue built, each variant's kernels loaded
        timed_solve(warm, (0, 0), (sides[0] - 1, sides[0] - 1), variant=variant, seed=999)
    for side in sides:
        grid = random_square(side)
        problem = acokit.GridProblem(grid, (0, 0), (side - 1, side - 1))
        optimum, _ = acokit.astar(problem)
        for variant in variants:
            rows = [timed_solve(grid, (0, 0), (side - 1, side - 1), variant=variant, seed=s)[1]
                    for s in seeds]  # fmt: skip
            row = {"side": side, "variant": variant, "free_cells": int(grid.free.sum()),
                   "optimum": optimum, **summary(rows),
                   "gap_median": statistics.median(r["length"] / optimum - 1 for r in rows if r["success"])}  # fmt: skip
            out["rows"].append(row)
            print(
                f"  growth side {side} {variant}: {row['wall_s_median']:.3f} s, "
                f"{row['steps_median'] / 1e6:.2f} M steps, gap {row['gap_median']:+.1%}",
                flush=True,
            )
    for variant in variants:
        pts = [(r["side"], r["wall_s_median"]) for r in out["rows"] if r["variant"] == variant]
        x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
        out[f"slope_{variant}"] = float(np.polyfit(x, y, 1)[0])
        big = [p for p in pts if p[0] >= 64]
        if len(big) >= 2:
            out[f"slope_from_64_{variant}"] = float(
                np.polyfit(np.log([p[0] for p in big]), np.log([p[1] for p in big]), 1)[0]
            )
    out["load_end"] = load()
    return out


def plot_growth(growth: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for variant in sorted({r["variant"] for r in growth["rows"]}):
        rows = [r for r in growth["rows"] if r["variant"] == variant]
        ax.loglog([r["side"] for r in rows], [r["wall_s_median"] for r in rows], "o-",
                  label=f"{variant} (slope {growth[f'slope_{variant}']:.2f})")  # fmt: skip
    sides = np.array(sorted({r["side"] for r in growth["rows"]}), dtype=float)
    first = min(r["wall_s_median"] for r in growth["rows"] if r["side"] == sides[0])
    ax.loglog(sides, first * (sides / sides[0]) ** 2, "k:", label="~ side^2 (free cells)")
    ax.set_xticks(sides, [str(int(v)) for v in sides])
    ax.minorticks_off()
    ax.set_xlabel("map side (cells), random 20% obstacles, corner to corner")
    ax.set_ylabel("time per solve (s), 30 ants x 20 iterations")
    ax.set_title("acokit: cost growth with map size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def pct(x: float, digits: int = 2) -> str:
    """A gap as a signed percentage; |gap| < 1e-9 (the listed optima are rounded to 8
    decimals) shows as +0.00%."""
    return f"{0.0 if abs(x) < 1e-9 else x:+.{digits}%}"


def _reruns(res: dict) -> dict[tuple[str, str], list[str]]:
    """Sections rerun after the full run, grouped by the command that reran them."""
    groups: dict[tuple[str, str], list[str]] = {}
    for section, run in res.get("rerun", {}).items():
        groups.setdefault((run["command"], run["finished"]), []).append(section)
    return groups


def markdown(res: dict) -> str:
    m = res["machine"]
    lines = [
        "# acokit grid benchmark (issues #2 Speed, #6)",
        "",
        f"Command: `{res['command']}`. Machine: {m['cpu']}, {m['cores']} cores, shared with other "
        f"jobs (load average {res['speed']['load_start']} at the start); Python {m['python']}, "
        f"numpy {m['numpy']}, numba {m['numba']}. Times are wall-clock medians in a warm process; "
        "CPU time is recorded beside them in grid.json. Calibration: a dependent float add took "
        f"{res['calibration_ns_per_dependent_fadd_start']:.2f} ns at the start and "
        f"{res['calibration_ns_per_dependent_fadd_end']:.2f} ns at the end (best of 5; the "
        "latency of one add is a few cycles, so larger means a slower or busier core).",
        *[f"\nRerun later, on their own: sections {', '.join(sorted(ks))} (`{cmd}`, finished "
          f"{done})." for (cmd, done), ks in _reruns(res).items()],
        "",
        "## a. Speed, PFACO-30-20",
        "",
        "| map | ms / solve | ant-steps / solve | M ant-steps/s end-to-end | M ant-steps/s kernel only | kernel share | gap |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]  # fmt: skip
    for c in res["speed"]["cases"]:
        lines.append(
            f"| {c['map']} | {c['wall_s_median'] * 1e3:.1f} | {c['steps_median']:,.0f} | "
            f"{c['msteps_per_s_end_to_end']:.1f} | {c['msteps_per_s_kernel']:.1f} | "
            f"{c['kernel_share']:.0%} | {pct(c['gap_median'])} |"
        )
    comp = res.get("compile", {})
    if "compile_s" in comp:
        lines += ["", f"Numba compile cost (first solve in a fresh process, minus a warm solve): "
                  f"{comp['compile_s']:.2f} s with an empty cache; {comp['cached_load_s']:.2f} s "
                  f"when the `cache=True` files exist. Import + catalogue: "
                  f"{comp['with_cache']['import_s']:.2f} s."]  # fmt: skip
    p = res.get("peer", {})
    lines += ["", "## b. Side by side with python-motion-planning 1.1.1 (grid20, 30 x 20)", ""]
    if "skipped" in p:
        lines.append(f"Skipped: {p['skipped']}")
    else:
        lines += [
            "| seed | peer s | peer gap | acokit ms | acokit gap | speed-up |",
            "|---:|---:|---:|---:|---:|---:|",
        ]
        for pr, ours, ratio in zip(
            p["peer"]["runs"], p["acokit"], p["speedup_per_seed"], strict=True
        ):
            pg = f"{pr['length'] / p['optimum'] - 1:+.1%}" if pr["success"] else "no path"
            lines.append(f"| {pr['seed']} | {pr['time_s']:.3f} | {pg} | {ours['wall_s'] * 1e3:.1f} | "
                         f"{pct(ours['gap'])} | {ratio:.0f}x |")  # fmt: skip
        lines += ["", f"Median speed-up {p['speedup_median']:.0f}x wall-clock, {p['speedup_cpu_median']:.0f}x "
                  "in CPU time (target >= 150x, issue #16; >= 50x, issue #6); runs interleaved "
                  "seed by seed, acokit's time the median of 3 "
                  f"identical runs; acokit gap median "
                  f"{pct(p['acokit_gap_median'])}, max {pct(p['acokit_gap_max'])} (target <= 2%); peer gap "
                  f"median {p['peer_gap_median']:+.1%}."]  # fmt: skip
    s = res["scale"]
    lines += ["", f"## c. Scale at 30-20 ({len(s['cases'][0]['runs'])} seeds, {s['time_limit_s']:.0f} s limit per run)", "",
              "| map | free cells | variant | success | gap median | gap max | s / solve (median, max) "
              "| M ant-steps / solve | M ant-steps/s kernel only |",
              "|---|---:|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    for c in s["cases"]:
        gm = "-" if c["gap_median"] is None else f"{pct(c['gap_median'])}"
        gx = "-" if c["gap_max"] is None else pct(c["gap_max"])
        steps = statistics.median(r["steps"] for r in c["runs"])
        kernel = statistics.median(r["steps"] / r["kernel_s"] for r in c["runs"])
        lines.append(f"| {c['map']} | {c['free_cells']:,} | {c['variant']} | {c['success_rate']:.0%} | "
                     f"{gm} | {gx} | {c['wall_s_median']:.2f}, {c['wall_s_max']:.2f} | "
                     f"{steps / 1e6:.2f} | {kernel / 1e6:.1f} |")  # fmt: skip
    lines += [
        "",
        "`pfaco` is the paper's algorithm; `pfaco-large` is acokit's own extension (goal-progress "
        "heuristic + line-of-sight shortcut post-walk; local and geometric information only).",
        "",
    ]
    mem = res["memory"]
    lines += ["## d. Memory: peak RSS growth of one solve", "",
              "| map | free cells | ants | peak growth MiB | bytes per (free cell x ant) |",
              "|---|---:|---:|---:|---:|"]  # fmt: skip
    for pt in mem["points"]:
        if "error" in pt:
            lines.append(f"| {pt['map']} | - | {pt['ants']} | error | - |")
            continue
        lines.append(f"| {pt['map']} | {pt['free_cells']:,} | {pt['ants']} | "
                     f"{pt['peak_growth_bytes'] / 2**20:.1f} | {pt['bytes_per_free_cell_x_ant']:.1f} |")  # fmt: skip
    if "loglog_slope_vs_free_cells_x_ants" in mem:
        lines += ["", f"Log-log slope of peak growth vs free cells x ants: "
                  f"{mem['loglog_slope_vs_free_cells_x_ants']:.2f} (1 = linear). Method: {mem['method']}."]  # fmt: skip
    fit = mem.get("per_ant_fit")
    if fit:
        lines += ["", f"On {fit['map']} with 10, 30 and 60 ants: peak growth = "
                  f"{fit['fixed_bytes'] / 2**20:.1f} MiB + {fit['bytes_per_free_cell_per_ant']:.1f} B x free cells x ants. "
                  f"The fixed part ({fit['fixed_bytes_per_cell']:.0f} B per cell of the map) is the per-move arrays "
                  "(pheromone, heuristic, costs, move table, the kernel's weight table: n_cells x 8 each); "
                  "the per-ant part is the tabu row (1 B per cell) and the pages of the route buffers "
                  "(int32 cells, int8 slots; n_free long per ant) that the walks actually write."]  # fmt: skip
    g = res["growth"]
    lines += ["", "## e. Cost growth (random 20% maps, corner to corner, 30-20)", "",
              "| side | free cells | variant | s / solve | M ant-steps / solve | gap |", "|---:|---:|---|---:|---:|---:|"]  # fmt: skip
    for r in g["rows"]:
        lines.append(f"| {r['side']} | {r['free_cells']:,} | {r['variant']} | {r['wall_s_median']:.3f} | "
                     f"{r['steps_median'] / 1e6:.2f} | {pct(r['gap_median'], 1)} |")  # fmt: skip
    slopes = ", ".join(f"{k[6:]} {v:.2f}" for k, v in g.items() if k.startswith("slope_"))
    slopes = slopes.replace("from_64_", "sides 64-256 only: ")
    lines += [
        "",
        f"Log-log slope of time vs side: {slopes} (2 = linear in cells). Plot: `cost_growth.png`.",
        "",
    ]
    return "\n".join(lines)


SECTIONS = {"speed", "compile", "peer", "scale", "memory", "growth"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer seeds and points (smoke run)")
    ap.add_argument("--peer-python", default=PEER_PYTHON)
    ap.add_argument("--skip-peer", action="store_true")
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument(
        "--markdown-only",
        action="store_true",
        help="rewrite grid.md from an existing grid.json, run nothing",
    )
    ap.add_argument(
        "--only",
        default=",".join(sorted(SECTIONS)),
        help="comma-separated sections to run (default: all); the others keep "
        "their results in grid.json",
    )
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.markdown_only:
        (out / "grid.md").write_text(markdown(json.loads((out / "grid.json").read_text())))
        return 0
    seeds = [0, 1, 2, 3, 4]
    import numba

    res = {
        "command": "python benchmarks/grid.py" + (" --quick" if a.quick else ""),
        "started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "machine": {
            "cpu": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "numba": numba.__version__,
            "acokit": acokit.__version__,
        },  # fmt: skip
    }
    try:
        res["machine"]["cpu"] = next(
            line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if "model name" in line
        )
    except (OSError, StopIteration):
        pass
    only = set(a.only.split(","))
    res["calibration_ns_per_dependent_fadd_start"] = calibration()
    if "speed" in only:
        print("a. speed", flush=True)
        res["speed"] = section_speed(seeds[:3] if a.quick else seeds, 1 if a.quick else 3)
    if "compile" in only:
        res["compile"] = section_compile()
    if "peer" in only:
        print("b. peer", flush=True)
        res["peer"] = (
            {"skipped": "--skip-peer"} if a.skip_peer else section_peer(a.peer_python, seeds)
        )
    if "scale" in only:
        print("c. scale", flush=True)
        res["scale"] = section_scale(
            ["pfaco", "pfaco-large"], seeds[:2] if a.quick else seeds, 120.0
        )

    def point(name, path, start, goal, ants):
        return (name, acokit.read_map(path), path, start, goal, ants)

    big = [(s.map_name[:-4], MAPS / s.map_name, s.start, s.goal)
           for s in acokit.read_scenarios(MAPS / "scale.scen")]  # fmt: skip
    points = [point("rand50", DATA / "bench" / "rand50.map", (0, 0), (49, 49), 30),
              point("rand100", DATA / "bench" / "rand100.map", (0, 0), (99, 99), 30)]  # fmt: skip
    points += [point(*b, 30) for b in big]
    if not a.quick:
        points += [point(*big[0], 10), point(*big[0], 60)]
    tmp = Path(tempfile.mkdtemp())
    for side in (64, 128):  # the random maps of section e, saved for the probe processes
        grid = random_square(side)
        (tmp / f"random20-{side}.map").write_text(grid.to_movingai())
        points.append(point(f"random20-{side}", tmp / f"random20-{side}.map", (0, 0),
                            (side - 1, side - 1), 30))  # fmt: skip
    if "memory" in only:
        print("d. memory", flush=True)
        res["memory"] = section_memory(points, "pfaco")
    if "growth" in only:
        print("e. cost growth", flush=True)
        sides = [16, 32, 64, 128, 256]
        res["growth"] = section_growth(sides, ["pfaco", "pfaco-large"],
                                       seeds[:1] if a.quick else seeds[:3])  # fmt: skip
        plot_growth(res["growth"], out / "cost_growth.png")
    res["calibration_ns_per_dependent_fadd_end"] = calibration()
    res["finished"] = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    if not only >= SECTIONS and (out / "grid.json").exists():  # keep the sections not rerun
        earlier = json.loads((out / "grid.json").read_text())
        rerun = {k: res[k] for k in SECTIONS & only}
        res = {**earlier, **rerun, "rerun": {**earlier.get("rerun", {}), **{
            k: {"command": f"python benchmarks/grid.py --only {a.only}", "finished": res["finished"]}
            for k in rerun}}}  # fmt: skip
    (out / "grid.json").write_text(json.dumps(res, indent=1, default=float))
    if SECTIONS <= set(res):
        (out / "grid.md").write_text(markdown(res))
    print(f"wrote {out / 'grid.json'}, {out / 'grid.md'}, {out / 'cost_growth.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
