"""A/B test of the grid walk: the composed kernel of this checkout against a reference.

    python benchmarks/kernel_ab.py OLD_WALK.py                  # e.g. the walk.py before issue 11
    python benchmarks/kernel_ab.py OLD_WALK.py --variant acs    # ACS: pseudo-random + local update
    python benchmarks/kernel_ab.py OLD_WALK.py --scale          # the scale maps (up to 256x256)

OLD_WALK.py is a module file defining ``walk_colony`` with the signature of
``acokit.grid.walk.walk_colony`` (``git show 2667c98:src/acokit/grid/walk.py > /tmp/old.py``
gives the last kernel before the walk became a plugin role; drop its ``cache=True``). The
script records every walk of 30-ant, 20-iteration solves (``--variant``; default ``as``; a
variant with LTOS runs with ``ltos-post-walk``, which the old kernel can express) on the speed
(or scale) maps of ``grid.py``, replays each through both, refuses to time them unless every
output, the pheromone after the call and the generator's next draw are identical, then times
them call by call in alternation (thread CPU time) and prints the median throughput and ratio.
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import acokit
from acokit.grid import GridProblem

sys.path.insert(0, str(Path(__file__).parent))
from grid import scale_cases, speed_cases  # noqa: E402


def record(cases: list[tuple], variant: acokit.Variant) -> dict[str, list[tuple]]:
    """Per map: (problem, walk arguments, generator state) of each walk of one solve."""
    calls: list[tuple] = []
    original = GridProblem.walk

    def recording(self, parts, tau, eta, eta_beta, turn, n_ants, rng, stop=None):
        state = copy.deepcopy(rng.bit_generator.state)
        calls.append((self, (parts, tau.copy(), eta, eta_beta, turn, n_ants), state))
        return original(self, parts, tau, eta, eta_beta, turn, n_ants, rng, stop)

    GridProblem.walk = recording
    try:
        out = {}
        for name, path, start, goal, _ in cases:
            calls.clear()
            acokit.solve(acokit.read_map(path), start, goal, variant, seed=2, reference=False)
            out[name.split()[0]] = list(calls)
        return out
    finally:
        GridProblem.walk = original


def run_new(problem, inputs, rng):
    parts, tau, eta, eta_beta, turn, n_ants = inputs
    out, _ = problem.walk(parts, tau, eta, eta_beta, turn, n_ants, rng)
    return out


def run_old(kernel):
    def run(problem, inputs, rng):
        parts, tau, eta, eta_beta, turn, n_ants = inputs
        p = dict(parts[0].params)
        turn = np.ones((9, 8)) if turn is None else turn
        return kernel(problem.moves, tau, eta_beta, turn, p["alpha"], p.get("q0", 0.0),
                      p.get("xi", 0.0), p.get("tau0_local", 0.0), problem.start, problem.goal,
                      n_ants, parts[0].max_steps or 2 * problem.n_free + 2, int(p["kill"]),
                      problem.n_free, rng, problem.width)  # fmt: skip

    return run


def replay(run, call) -> tuple[int, tuple, float]:
    """Thread CPU ns of one call, its outputs (and tau after it) and the generator's next draw."""
    problem, (parts, tau, *rest), state = call
    inputs = (parts, tau.copy(), *rest)
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state
    t0 = time.thread_time_ns()
    out = run(problem, inputs, rng)
    return time.thread_time_ns() - t0, (*out, inputs[1]), rng.random()


def same(a: tuple, b: tuple) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a[1], b[1], strict=True)) and a[2] == b[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference", help="module file defining walk_colony (the old kernel)")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--scale", action="store_true", help="the scale maps instead of the speed maps")
    ap.add_argument("--variant", default="as", help="whose walks to record")
    a = ap.parse_args()
    spec = importlib.util.spec_from_file_location("reference", a.reference)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # a walk template composes itself by its module's name
    spec.loader.exec_module(module)
    variant = acokit.catalogue().get_variant(a.variant)
    if "ltos" in variant.names():
        variant = variant.with_plugin("ltos-post-walk")
    kernels = {"reference": run_old(module.walk_colony), "composed": run_new}
    recorded = record(scale_cases() if a.scale else speed_cases(), variant)
    for name, calls in recorded.items():  # compiles both, then checks every output
        for call in calls:
            if not same(replay(kernels["reference"], call), replay(run_new, call)):
                print(f"the composed walk differs from the reference on {name}: refused")
                return 1
    print(f"{variant.describe()}: outputs identical on all {sum(map(len, recorded.values()))} "
          f"recorded calls; median of {a.repeats} repeats, thread CPU time")  # fmt: skip
    for name, calls in recorded.items():
        rates: dict[str, list[float]] = {label: [] for label in kernels}
        for _ in range(a.repeats):
            ns = dict.fromkeys(kernels, 0)
            steps = 0
            for call in calls:  # alternate call by call, so both see the same machine
                for label, run in kernels.items():
                    t, out, _ = replay(run, call)
                    ns[label] += t
                steps += int(out[3])
            for label in kernels:
                rates[label].append(steps / ns[label] * 1e3)
        base = rates["reference"]
        cells = [f"{label} {statistics.median(r):.1f} M ant-steps/s "
                 f"({statistics.median(x / y for x, y in zip(r, base, strict=True)):.3f}x)"
                 for label, r in rates.items()]  # fmt: skip
        print(f"  {name:12s} " + ", ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
