"""python-motion-planning 1.1.1's ACO on a Moving AI map; runs in the PEER's environment.

Not importable from acokit's environment (the peer's pins clash with ours): benchmarks/grid.py
calls it as ``PEER_PYTHON benchmarks/peer_pmp.py MAP --start X,Y --goal X,Y --seeds 0,1,..``
and reads one JSON object from stdout.

The peer's API (read from its installed source, global_planner/evolutionary_search/aco.py):
``ACO(start, goal, env: Grid, heuristic_type="euclidean", n_ants=50, alpha=1.0, beta=5.0,
rho=0.1, Q=1.0, max_iter=100).plan() -> (cost, path, cost_list)``, with randomness from
Python's ``random`` module. Its ``Grid(x_range, y_range)`` always walls the outer border,
so the map is embedded with a one-cell border and every point shifted by (1, 1). Its
collision rule for diagonals (both side cells must be free) equals Moving AI's, acokit's
default. Only ``n_ants`` and ``max_iter`` are set (to the benchmark's budget); the other
parameters stay the peer's defaults. Timed: ``plan()`` only (its matplotlib ``Plot`` object
is built in the constructor, outside the timer).
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import time


def read_free(path: str) -> list[list[bool]]:
    lines = open(path).read().splitlines()
    height = int(lines[1].split()[1])
    rows = lines[4 : 4 + height]
    return [[c in ".GS" for c in row] for row in rows]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("map")
    ap.add_argument("--start", required=True)
    ap.add_argument("--goal", required=True)
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--ants", type=int, default=30)
    ap.add_argument("--iterations", type=int, default=20)
    a = ap.parse_args()

    from importlib.metadata import version

    import python_motion_planning as pmp

    free = read_free(a.map)
    h, w = len(free), len(free[0])
    sx, sy = (int(v) for v in a.start.split(","))
    gx, gy = (int(v) for v in a.goal.split(","))
    runs = []
    for seed in (int(s) for s in a.seeds.split(",")):
        env = pmp.Grid(w + 2, h + 2)
        obstacles = set(env.obstacles)
        obstacles |= {(x + 1, y + 1) for y in range(h) for x in range(w) if not free[y][x]}
        env.update(obstacles)
        planner = pmp.ACO((sx + 1, sy + 1), (gx + 1, gy + 1), env, n_ants=a.ants,
                          max_iter=a.iterations)  # fmt: skip
        random.seed(seed)
        c0, t0 = time.thread_time(), time.perf_counter()
        cost, path, _ = planner.plan()
        dt, cpu = time.perf_counter() - t0, time.thread_time() - c0
        ok = bool(path)
        length = float(cost) if ok else math.inf
        legal = ok and all(
            max(abs(p[0] - q[0]), abs(p[1] - q[1])) == 1 and q not in obstacles
            for p, q in zip(path[:-1], path[1:], strict=True)
        )
        runs.append({"seed": seed, "time_s": dt, "cpu_s": cpu, "success": ok, "legal": legal,
                     "length": length if ok else None, "nodes": len(path)})  # fmt: skip
    print(json.dumps({"peer": "python-motion-planning", "version": version("python-motion-planning"),
                      "runs": runs}))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
