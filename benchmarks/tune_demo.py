"""Demonstration of `acokit tune`: tune on small instances, test on held-out larger ones.

Two studies, each written to `benchmarks/results/tune_<study>.md` with its tuned variant
TOML, its ablation-path figure and its optuna store (`tune_<study>.sqlite`, which
optuna-dashboard opens; git ignores it, so it stays on the machine that ran the study):

- `grid`: the PFACO family on the bundled 10x10 and 15x15 sets (200 instances) at 15-10,
  tested on the 100 held-out 20x20 instances against `pfaco` and `mmas`.
- `grid-core`: the same without extras (no `shortcut`, acokit's line-of-sight extension):
  what the PFACO family's own plugins and parameters give.
- `tsp-cpu`: the `tsp` study at equal CPU time per run (10 ants, 0.05 CPU seconds) instead of
  equal iterations.
- `tsp`: the MMAS + 2-opt family on eil51, berlin52, st70 and kroA100 (10 seeds each) at
  10 ants x 25 iterations (see `TSP` for why not ACOTSP's 30 x 100), tested on d198, lin318,
  att532, pcb442, rat783 and pcb1173 against `mmas-2opt`. The test instances come from the ACOTSP source archive in `../shared/peers`
  (unpacked into a scratch folder, with TSPLIB's published optima beside them); with no such
  archive the TSP study is skipped.

Each study also walks the ablation path from the default variant to the tuned one on the
training instances. Run from the repository root:

    python benchmarks/tune_demo.py grid grid-core tsp tsp-cpu [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import tomli_w

from acokit.figures.style import save
from acokit.tune import TuneSpec, ablation_path, trials_table, tune, variant_toml
from acokit.tune.ablation import path_figure, path_markdown

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
PEERS = ROOT.parent / "shared" / "peers" / "ACOTSPQAP-17c40f4.tar.gz"
TSP_TRAIN = ["eil51", "berlin52", "st70", "kroA100"]
TSP_TEST = ["d198", "lin318", "att532", "pcb442", "rat783", "pcb1173"]

GRID = {
    "name": "grid", "base": "pfaco", "train": ["10x10", "15x15"], "test": ["20x20"],
    "budget": "15-10", "trials": 150, "seed": 2026, "test_repetitions": 3,
    "compare": ["pfaco", "mmas"], "extras": ["shortcut"],
    "roles": {
        "initial_pheromone": ["adpi", "uniform-init", "inverse-distance-init"],
        "heuristic": ["edge-heuristic", "goal-heuristic", "progress-heuristic"],
        "construction": ["random-proportional", "pseudo-random-proportional", "heterogeneous"],
        "deposit_selection": ["psprs", "all-ants", "elitist", "rank-based", "mmas-deposit"],
    },
}  # fmt: skip

#: The same without extras: the PFACO family's own plugins and parameters only.
GRID_CORE = {**{k: v for k, v in GRID.items() if k != "extras"}, "name": "grid-core"}

#: At ACOTSP's own budget (30 ants x 100 iterations) MMAS + 2-opt solves all four training
#: instances on nearly every run (50 of 60 trials at a 0.00% mean gap in a first try), which
#: leaves a tuner nothing to tell configurations apart by; 10 ants x 25 iterations does not.
TSP = {
    "name": "tsp", "base": "mmas-2opt", "budget": "10-25", "trials": 100, "seed": 2026,
    "train_repetitions": 10, "test_repetitions": 5, "compare": ["mmas-2opt"],
    "roles": {"construction": ["random-proportional", "pseudo-random-proportional"]},
}  # fmt: skip


#: The same at equal CPU time: every run, tuned candidate or reference, gets 0.05 CPU seconds
#: (the run's own thread) with 10 ants, so a configuration whose local search costs more gets
#: fewer iterations (mmas-2opt at 10-25 takes 0.01-0.13 CPU s on these instances, the tuned
#: Or-opt configuration of the `tsp` study 3-4x that).
TSP_CPU = {**TSP, "name": "tsp-cpu", "budget": {"ants": 10, "cpu_s": 0.05}}


def tsp_files(scratch: Path) -> tuple[list[str], list[str]] | None:
    """Training files from tests/data; test files unpacked from the ACOTSP archive."""
    if not PEERS.is_file():
        return None
    with tarfile.open(PEERS) as tar:
        for name in TSP_TEST:
            member = tar.getmember(f"ACOTSPQAP/tsp/{name}.tsp")
            member.name = f"{name}.tsp"
            tar.extract(member, scratch, filter="data")
    bundled = ROOT / "tests" / "data" / "tsplib"
    shutil.copy(bundled / "bestSolutions.txt", scratch)  # TSPLIB's published optima
    return (
        [str(bundled / f"{n}.tsp") for n in TSP_TRAIN],
        [str(scratch / f"{n}.tsp") for n in TSP_TEST],
    )


def study(data: dict, workers: int | None) -> str:
    name = data["name"]
    store = RESULTS / f"tune_{name}.sqlite"
    store.unlink(missing_ok=True)
    spec = TuneSpec.from_mapping(data)
    t0 = time.perf_counter()
    result = tune(spec, store, best=RESULTS / f"tune_{name}-best.toml", workers=workers,
                  progress=True)  # fmt: skip
    wall = time.perf_counter() - t0
    t1 = time.perf_counter()
    path = ablation_path(spec.compare[0], result.best, list(spec.train), spec.budget, spec.seed,
                         spec.time_limit, repetitions=spec.train_repetitions,
                         workers=workers)  # fmt: skip
    ablation_wall = time.perf_counter() - t1
    seeds = f" x {spec.train_repetitions} seeds" if spec.train_repetitions > 1 else ""
    save(path_figure(path, f"Ablation path {spec.compare[0].name} -> tuned ({name}), "
                           f"{len(spec.train)} training instances{seeds}, budget "
                           f"{spec.budget.label}"),
         RESULTS / f"tune_{name}-ablation.png")  # fmt: skip
    return "\n".join([
        f"## Study `{name}`", "",
        f"Tuning: {wall:.0f} s wall with {workers or os.cpu_count()} workers (tune and test "
        f"set together); ablation path: {ablation_wall:.0f} s.", "",
        "The spec:", "", "```toml", tomli_w.dumps(data).strip(), "```", "",
        trials_table(result.study).strip(), "",
        "The tuned configuration (`acokit solve --variant "
        f"benchmarks/results/tune_{name}-best.toml`):", "",
        "```toml", variant_toml(result.best).strip(), "```", "",
        path_markdown(path, len(spec.train), spec.budget.label, spec.train_repetitions).strip(),
        "",
        f"![ablation path](tune_{name}-ablation.png)", "",
    ])  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", nargs="+", choices=("grid", "grid-core", "tsp", "tsp-cpu"))
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    RESULTS.mkdir(exist_ok=True)
    for name in args.studies:
        data = dict({"grid": GRID, "grid-core": GRID_CORE, "tsp": TSP, "tsp-cpu": TSP_CPU}[name])
        with tempfile.TemporaryDirectory() as scratch:
            if name.startswith("tsp"):
                files = tsp_files(Path(scratch))
                if files is None:
                    print(f"tune_demo: no {PEERS}: the TSP study needs its test instances")
                    continue
                data["train"], data["test"] = files
            text = study(data, args.workers)
        header = (f"# `acokit tune` demonstration: {name}\n\nMeasured with `python "
                  f"benchmarks/tune_demo.py {name}` on {platform.node()} ({os.cpu_count()} "
                  f"cores, Python {sys.version.split()[0]}), {time.strftime('%Y-%m-%d')}; the "
                  f"machine is shared, so times are indicative.\n\n")  # fmt: skip
        (RESULTS / f"tune_{name}.md").write_text(header + text)
        print(header + text)


if __name__ == "__main__":
    main()
