"""The construction role's costs: walk throughput per rule, the plain-Python path, compile time.

    python benchmarks/construction.py            # about 2-3 minutes; writes results/construction.md

For each composition, on ``data/bench/grid20.map`` (30 ants, the walks of a 20-iteration
solve, recorded and replayed, so that every rule walks on the same pheromone):

* walk throughput (M ant-steps/s, thread CPU time, median of repeats) and its ratio to the
  standard rule's, measured call by call in alternation;
* the plain-Python path (``Steps(python=True)``) of the standard rule, ant-steps/s;
* compile time of the composition, cold (an empty ``ACOKIT_CACHE_DIR``, a fresh process)
  and cached (a second fresh process on the same folder): the first solve's wall time.
"""

from __future__ import annotations

import copy
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import attrs
import numpy as np

import acokit
from acokit.grid import GridProblem

HERE = Path(__file__).parent
DATA = HERE.parents[1] / "shared" / "data" / "bench"
MAP = DATA / "grid20.map"
RULES = {  # label: (variant, extra plugin replacing the rule, or None)
    "random-proportional (AS, default)": ("as", None),
    "pseudo-random-proportional (ACS)": ("acs", None),
    "epsilon-greedy (example package)": ("as", ("epsilon-greedy", {"epsilon": 0.1})),
    "heterogeneous": ("as", "heterogeneous"),
    "look-ahead": ("as", "look-ahead"),
    "ihmaco-transition (sequential ants)": ("ihmaco", None),
    "random-proportional + ltos (PFACO)": ("pfaco", None),
}


def variant_of(name: str, extra) -> acokit.Variant:
    variant = acokit.catalogue().get_variant(name)
    return variant.with_plugin(extra) if extra else variant


def record(variant: acokit.Variant) -> list[tuple]:
    """(problem, walk arguments, generator state) of every walk of one solve."""
    calls = []
    original = GridProblem.walk

    def recording(self, parts, tau, eta, eta_beta, turn, n_ants, rng, stop=None):
        calls.append((self, parts, tau.copy(), eta, eta_beta, turn, n_ants,
                      copy.deepcopy(rng.bit_generator.state)))  # fmt: skip
        return original(self, parts, tau, eta, eta_beta, turn, n_ants, rng, stop)

    GridProblem.walk = recording
    try:
        acokit.solve(MAP, (0, 0), (19, 19), variant, ants=30, iterations=20, seed=2,
                     reference=False)  # fmt: skip
    finally:
        GridProblem.walk = original
    return calls[1:]  # the first is the warm-up's


def replay(call, python: bool = False) -> tuple[int, int]:
    """Thread CPU ns and ant-steps of one recorded walk."""
    problem, parts, tau, eta, eta_beta, turn, n_ants, state = call
    if python:
        parts = [attrs.evolve(p, steps=p.steps.replace(python=True)) for p in parts]
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state
    tau = tau.copy()
    t0 = time.thread_time_ns()
    out, _ = problem.walk(parts, tau, eta, eta_beta, turn, n_ants, rng)
    return time.thread_time_ns() - t0, int(out[3])


def throughput(recorded: dict[str, list], repeats: int) -> dict[str, list[float]]:
    """M ant-steps/s per rule per repeat, the rules taking turns within each repeat."""
    rates: dict[str, list[float]] = {label: [] for label in recorded}
    for calls in recorded.values():  # compile (or load) each kernel first
        replay(calls[0])
    for _ in range(repeats):
        for label, calls in recorded.items():
            ns = steps = 0
            for call in calls:
                t, n = replay(call)
                ns, steps = ns + t, steps + n
            rates[label].append(steps / ns * 1e3)
    return rates


COMPILE = """
import time, acokit
t = time.perf_counter()
acokit.solve({map!r}, (0, 0), (19, 19), {variant}, ants=30, iterations=1, reference=False)
print(time.perf_counter() - t)
"""


def compile_times(label: str, name: str, extra) -> tuple[float, float]:
    """Wall seconds of a fresh process's first solve: empty kernel cache, then warm cache."""
    variant = repr(name) if extra is None else (
        f"acokit.catalogue().get_variant({name!r}).with_plugin({extra!r})"
    )  # fmt: skip
    code = COMPILE.format(map=str(MAP), variant=variant)
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "ACOKIT_CACHE_DIR": cache}
        times = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=env, check=True)  # fmt: skip
            times.append(float(out.stdout.split()[-1]))
    return times[0], times[1]


def main() -> int:
    if not MAP.exists():
        print(f"benchmark data {MAP} not present")
        return 1
    recorded = {label: record(variant_of(n, e)) for label, (n, e) in RULES.items()}
    rates = throughput(recorded, repeats=9)
    base = rates[next(iter(RULES))]
    default_calls = recorded[next(iter(RULES))][:4]
    ns = steps = 0
    for call in default_calls:
        t, n = replay(call, python=True)
        ns, steps = ns + t, steps + n
    python_rate = steps / ns * 1e9
    lines = [
        "# The construction role: walk throughput, the plain-Python path, compile time",
        "",
        f"`python benchmarks/construction.py` on {MAP.name} (30 ants, the walks of a 20-iteration "
        "solve replayed), this 2-core machine, thread CPU time, median of 9 repeats; the rules "
        "take turns within each repeat.",
        "",
        "| rule | M ant-steps/s | vs default | compile cold (s) | cached (s) |",
        "|---|---|---|---|---|",
    ]
    for label, (name, extra) in RULES.items():
        cold, warm = compile_times(label, name, extra)
        ratio = statistics.median(x / y for x, y in zip(rates[label], base, strict=True))
        lines.append(f"| {label} | {statistics.median(rates[label]):.1f} | {ratio:.2f}x | "
                     f"{cold:.1f} | {warm:.2f} |")  # fmt: skip
        print(lines[-1], flush=True)
    lines += [
        "",
        f"Plain-Python path (`Steps(python=True)`) of the default rule: {python_rate:,.0f} "
        f"ant-steps/s ({python_rate / (statistics.median(base) * 1e6):.1e} of the compiled "
        "walk); same walks bit for bit (tests/test_construction.py).",
        "",
        "Compile times are the wall time of a fresh process's first 30-ant, 1-iteration solve "
        "(imports excluded, the throwaway warm-up iteration included): cold with an empty "
        "kernel cache, cached on a second process with the same cache folder.",
    ]
    out = HERE / "results" / "construction.md"
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines[-4:]))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
