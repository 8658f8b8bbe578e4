"""A/B test of the grid walk kernel: this checkout's against a candidate, on real inputs.

    python benchmarks/kernel_ab.py                      # the kernel against itself (noise floor)
    python benchmarks/kernel_ab.py /tmp/my_walk.py      # a modified copy of grid/walk.py
    python benchmarks/kernel_ab.py /tmp/my_walk.py --scale   # the scale maps (up to 256x256)

It records every walk-kernel call of 30-ant, 20-iteration solves (PFACO, or ``--variant``) on the
speed (or scale) maps of ``grid.py`` (inputs and generator state), replays each call through
both kernels, refuses the candidate unless every output, the pheromone after the call (the ACS
local update edits it) and the generator's next draw are identical, then times them call by call
in alternation (thread CPU time) and prints the median throughput and ratio per map. The
candidate is a module file defining ``walk_colony`` with the signature of
``acokit.grid.walk.walk_colony`` (copy walk.py and edit it; drop ``cache=True`` there).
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
import acokit.grid.problem as grid_problem
from acokit.grid import walk

sys.path.insert(0, str(Path(__file__).parent))
from grid import scale_cases, speed_cases  # noqa: E402


def record(cases: list[tuple], variant: str) -> dict[str, list[tuple]]:
    """Per map: (arguments, generator state) of each kernel call of one solve."""
    calls: list[tuple] = []
    original = grid_problem.walk_colony

    def recording(*args):
        *inputs, rng, width = args
        inputs[1] = inputs[1].copy()  # tau: the ACS local update would edit it in place
        calls.append(((*inputs, width), copy.deepcopy(rng.bit_generator.state)))
        return original(*args)

    grid_problem.walk_colony = recording
    try:
        out = {}
        for name, path, start, goal, _ in cases:
            calls.clear()
            acokit.solve(acokit.read_map(path), start, goal, variant, seed=2, reference=False)
            out[name.split()[0]] = list(calls)
        return out
    finally:
        grid_problem.walk_colony = original


def replay(kernel, call) -> tuple[int, tuple, float]:
    """Thread CPU ns of one call, its outputs (and tau after it) and the generator's next draw."""
    (*inputs, width), state = call
    inputs[1] = inputs[1].copy()
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state
    t0 = time.thread_time_ns()
    out = kernel(*inputs, rng, width)
    return time.thread_time_ns() - t0, (*out, inputs[1]), rng.random()


def same(a: tuple, b: tuple) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a[1], b[1], strict=True)) and a[2] == b[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidate", nargs="?", help="module file defining walk_colony")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--scale", action="store_true", help="the scale maps instead of the speed maps")
    ap.add_argument("--variant", default="pfaco", help="whose kernel calls to record (acs: local update)")
    a = ap.parse_args()
    kernels = {"checkout": walk.walk_colony}
    if a.candidate:
        spec = importlib.util.spec_from_file_location("candidate", a.candidate)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        kernels["candidate"] = module.walk_colony
    else:
        kernels["again"] = walk.walk_colony
    recorded = record(scale_cases() if a.scale else speed_cases(), a.variant)
    for name, calls in recorded.items():  # compiles the candidate, then checks every output
        for call in calls:
            reference = replay(kernels["checkout"], call)
            for label, kernel in kernels.items():
                if not same(reference, replay(kernel, call)):
                    print(f"{label} differs from the checkout's kernel on {name}: refused")
                    return 1
    print(f"outputs identical on all {sum(map(len, recorded.values()))} recorded calls; "
          f"median of {a.repeats} repeats, thread CPU time")  # fmt: skip
    for name, calls in recorded.items():
        rates: dict[str, list[float]] = {label: [] for label in kernels}
        for _ in range(a.repeats):
            ns = dict.fromkeys(kernels, 0)
            steps = 0
            for call in calls:  # alternate call by call, so both see the same machine
                for label, kernel in kernels.items():
                    t, out, _ = replay(kernel, call)
                    ns[label] += t
                steps += int(out[3])
            for label in kernels:
                rates[label].append(steps / ns[label] * 1e3)
        base = rates["checkout"]
        cells = [f"{label} {statistics.median(r):.1f} M ant-steps/s "
                 f"({statistics.median(x / y for x, y in zip(r, base, strict=True)):.3f}x)"
                 for label, r in rates.items()]  # fmt: skip
        print(f"  {name:12s} " + ", ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
