"""mkdocs hook: every measured number the docs quote, from the benchmark results that measured it.

A page writes ``{{ n.KEY }}`` where it quotes a measurement; the build replaces it with
`NUMBERS[KEY]` computed from ``benchmarks/results/`` (the JSON a benchmark wrote, or the
Markdown table it printed), so re-running a benchmark updates every page that quotes it and no
two pages can disagree. An unknown key fails the build. README.md, which GitHub and PyPI show
as written, quotes the same values literally; ``tests/test_measurements.py`` checks that it says
exactly what this module computes. Run ``python docs/hooks/measurements.py`` to print them all.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "benchmarks" / "results"
PLACEHOLDER = re.compile(r"\{\{\s*n\.([a-z0-9_]+)\s*\}\}")


@functools.cache
def _json(name: str) -> dict:
    return json.loads((RESULTS / f"{name}.json").read_text())


@functools.cache
def _tables(name: str) -> tuple[tuple[str, ...], ...]:
    """Each Markdown table of ``benchmarks/results/NAME.md``, as its lines."""
    tables, current = [], []
    for line in (RESULTS / f"{name}.md").read_text().splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(tuple(current))
            current = []
    return tuple(tables)


def _rows(name: str, index: int = 0) -> list[dict[str, str]]:
    """The rows of the ``index``-th table of ``benchmarks/results/NAME.md``, by header."""
    cells = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in _tables(name)[index]]
    return [dict(zip(cells[0], row, strict=True)) for row in cells[2:]]


def _row(name: str, first: str, index: int = 0) -> dict[str, str]:
    return next(r for r in _rows(name, index) if next(iter(r.values())).startswith(first))


def _ltos(dataset: str, column: str) -> str:
    """A cell of the mean-gap table of benchmarks/results/ltos.md (benchmarks/ltos_finding.toml)."""
    return _row("ltos", dataset)[column]


def _ltos_p(dataset: str) -> str:
    """AS + ltos against PFACO (Wilcoxon, Holm) in the whole table of ``dataset``."""
    index = next(i for i, t in enumerate(_tables("ltos")) if t[0].startswith(f"| {dataset} |"))
    return _row("ltos", "as+ltos", index)["p (Wilcoxon, Holm)"].strip("*")


def _span(values, digits: int = 1, unit: str = "") -> str:
    """``a-b`` over ``values`` rounded to ``digits`` (one value when they round alike)."""
    low, high = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return (low if low == high else f"{low}-{high}") + unit


def _speed_cases() -> list[dict]:
    return _json("grid")["speed"]["cases"]


def _grid20() -> dict:
    return next(c for c in _speed_cases() if c["map"].startswith("grid20"))


def _large_256(variant: str = "pfaco-large") -> list[dict]:
    return [c for c in _json("grid")["scale"]["cases"]
            if c["variant"] == variant and c["side"] == 256]  # fmt: skip


def _plain_python() -> str:
    text = (RESULTS / "construction.md").read_text()
    return re.search(r"default rule: ([\d,]+) ant-steps/s", text).group(1)


def _acotsp_ratios() -> list[float]:
    """Per instance, acokit mmas-2opt's median time over ACOTSP's, both without loading."""
    out = []
    for inst in _json("tsp_acotsp_main")["instances"].values():
        solvers = inst["solvers"]
        out.append(solvers["acokit mmas-2opt"]["median_time_s"]
                   / solvers["acotsp mmas 2-opt"]["median_time_s"])  # fmt: skip
    return out


def _equal_time(solver: str) -> str:
    return f"{100 * _json('tsp_equal_time')['solvers'][solver]['median_gap']:+.2f}%"


def _table(name: str, first_header: str) -> list[dict[str, str]]:
    """The rows of the table of ``benchmarks/results/NAME.md`` whose first header cell is
    ``first_header``."""
    index = next(i for i, t in enumerate(_tables(name))
                 if t[0].strip("| ").split(" |")[0] == first_header)  # fmt: skip
    return _rows(name, index)


def _percent(cell: str) -> float:
    """``45.8% (44.0-47.6)`` or ``82%`` as 45.8 or 82.0."""
    return float(cell.split("%")[0])


def _racing(rule: str, column: str, shape: str | None = None, instances: str | None = None,
            skip: tuple[str, str] | None = None) -> list[float]:  # fmt: skip
    """A column of benchmarks/results/racing.md (python benchmarks/racing_aa.py) over the rows
    of one racing rule, optionally one cost shape and instance count, or all but one."""
    return [_percent(r[column]) for r in _rows("racing") if r["rule"] == rule
            and shape in (None, r["shape"]) and instances in (None, r["instances"])
            and (r["shape"], r["instances"]) != skip]  # fmt: skip


EQUAL, KEPT, WORSE, RUNS = ("A/A: equal challengers eliminated", "planted better kept",
                            "planted worse eliminated", "A/A: runs per challenger")  # fmt: skip
SATURATED_10 = ("saturated", "10")


def _racing_table() -> str:
    """racing.md's rows side by side per rule, as the Tuning page shows them."""
    lines = [
        "| costs | instances | equal ones eliminated: wilcoxon | f-race | planted better "
        "kept: wilcoxon | f-race | planted worse eliminated: wilcoxon | f-race | runs per "
        "equal one: wilcoxon | f-race |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    rows = _rows("racing")
    for r in (r for r in rows if r["rule"] == "wilcoxon"):
        f = next(x for x in rows if x["rule"] == "f-race" and x["shape"] == r["shape"]
                 and x["instances"] == r["instances"])  # fmt: skip
        cells = [r["shape"], r["instances"]] + [
            row[c].split(" (")[0] for c in (EQUAL, KEPT, WORSE, RUNS) for row in (r, f)
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _selectivity(rule: str, skip=SATURATED_10, only=None) -> list[float]:
    worse = _racing(rule, WORSE, *(only or (None, None)), skip=None if only else skip)
    equal = _racing(rule, EQUAL, *(only or (None, None)), skip=None if only else skip)
    return [w / e for w, e in zip(worse, equal, strict=True)]


def _real_tune(rule: str) -> dict[str, str]:
    return next(r for r in _table("racing", "rule") if r["rule"] == rule)


def _study(name: str, configuration: str, column: str = "mean gap") -> str:
    return next(r for r in _table(f"tune_{name}", "configuration")
                if r["configuration"] == configuration)[column].rstrip(" *")  # fmt: skip


def _step(name: str, step: int, column: str) -> str:
    return next(r for r in _table(f"tune_{name}", "step") if r["step"] == str(step))[column]


def _tune_wall(name: str) -> str:
    text = (RESULTS / f"tune_{name}.md").read_text()
    return re.search(r"Tuning: (\d+) s wall", text).group(1) + " s"


#: Every quoted measurement, by key: what it is is in its source, named in the function.
NUMBERS: dict[str, Callable[[], str]] = {
    # benchmarks/results/grid.json (python benchmarks/grid.py)
    "grid20_ms": lambda: f"{1000 * _grid20()['wall_s_median']:.1f} ms",
    "grid20_kernel_ms": lambda: f"{1000 * _grid20()['kernel_s_median']:.1f} ms",
    "kernel_msteps": lambda: _span([c["msteps_per_s_kernel"] for c in _speed_cases()]),
    "peer_s": lambda: _span([r["time_s"] for r in _json("grid")["peer"]["peer"]["runs"]], 2, " s"),
    "peer_speedup": lambda: f"{_json('grid')['peer']['speedup_median']:.0f}x",
    "peer_gap": lambda: f"{100 * _json('grid')['peer']['peer_gap_median']:+.0f}%",
    "large_256_gap": lambda: _span([100 * c["gap_median"] for c in _large_256()], 0, "%"),
    "pfaco_256_gap": lambda: _span([100 * c["gap_median"] for c in _large_256("pfaco")], 0, "%"),
    "large_256_maps": lambda: str(len(_large_256())),
    "large_256_s": lambda: _span([c["wall_s_median"] for c in _large_256()], 2, " s"),
    # benchmarks/results/ltos.md (acokit experiment run benchmarks/ltos_finding.toml)
    "ltos_table": lambda: "\n".join(_tables("ltos")[0]),
    "ltos_as_gap_20x20": lambda: _ltos("20x20", "AS") + "%",
    "ltos_gap_20x20": lambda: _ltos("20x20", "AS + ltos") + "%",
    "ltos_pfaco_gap_20x20": lambda: _ltos("20x20", "PFACO") + "%",
    "ltos_share_20x20": lambda: _ltos("20x20", "AS + ltos's share of PFACO's gain over AS"),
    "ltos_share_range": lambda: _span(
        [float(r["AS + ltos's share of PFACO's gain over AS"].rstrip("%")) for r in _rows("ltos")],
        0,
        "%",
    ),
    "ltos_p_10x10": lambda: _ltos_p("10x10"),
    "ltos_p_15x15": lambda: _ltos_p("15x15"),
    # benchmarks/results/racing.md (python benchmarks/racing_aa.py)
    "racing_table": _racing_table,
    "wilcoxon_equal": lambda: _span(_racing("wilcoxon", EQUAL), 0, "%"),
    "fixed_equal": lambda: _span(_racing("wilcoxon, one fixed incumbent", EQUAL), 0, "%"),
    "wilcoxon_loses": lambda: _span([100 - v for v in _racing("wilcoxon", KEPT)], 0, "%"),
    "wilcoxon_kept": lambda: _span(_racing("wilcoxon", KEPT), 0, "%"),
    "frace_kept": lambda: _span(_racing("f-race", KEPT), 1, "%"),
    "frace_selectivity": lambda: _span(_selectivity("f-race"), 1),
    "wilcoxon_selectivity": lambda: _span(_selectivity("wilcoxon"), 1),
    "selectivity_saturated_10": lambda: " and ".join(
        f"{_selectivity(rule, only=SATURATED_10)[0]:.1f}" for rule in ("f-race", "wilcoxon")
    ),
    "wilcoxon_equal_continuous_small": lambda: _span(
        _racing("wilcoxon", EQUAL, "continuous", "10")
        + _racing("wilcoxon", EQUAL, "continuous", "40"),
        0,
        "%",
    ),  # fmt: skip
    "frace_equal_10": lambda: f"{_racing('f-race', EQUAL, 'continuous', '10')[0]:.0f}%",
    "frace_equal_200": lambda: f"{_racing('f-race', EQUAL, 'continuous', '200')[0]:.0f}%",
    "frace_runs": lambda: _span(_racing("f-race", RUNS), 0, "%"),
    "wilcoxon_runs": lambda: _span(_racing("wilcoxon", RUNS), 0, "%"),
    "real_best_train": lambda: _real_tune("f-race")["best train"],
    "real_pruned_frace": lambda: _real_tune("f-race")["pruned"],
    "real_pruned_wilcoxon": lambda: _real_tune("wilcoxon")["pruned"],
    "real_runs_frace": lambda: f"{int(_real_tune('f-race')['runs']):,}",
    "real_runs_wilcoxon": lambda: f"{int(_real_tune('wilcoxon')['runs']):,}",
    "real_test_frace": lambda: _real_tune("f-race")["tuned test"],
    "real_test_wilcoxon": lambda: _real_tune("wilcoxon")["tuned test"],
    "real_test_pfaco": lambda: _real_tune("f-race")["pfaco test"],
    "real_p": lambda: _real_tune("f-race")["p"],
    # benchmarks/results/tune_*.md (the tune studies of benchmarks/tune_*.toml)
    "grid_tuned": lambda: _study("grid", "grid-best") + "%",
    "grid_core_tuned": lambda: _study("grid-core", "grid-core-best") + "%",
    "grid_reference": lambda: _study("grid", "pfaco") + "%",
    "grid_core_reference": lambda: _study("grid-core", "pfaco") + "%",
    "grid_p": lambda: _study("grid", "pfaco", "p (Holm)"),
    "grid_core_p": lambda: _study("grid-core", "pfaco", "p (Holm)"),
    "tsp_tuned": lambda: _study("tsp", "tsp-best") + "%",
    "tsp_reference": lambda: _study("tsp", "mmas-2opt") + "%",
    "tsp_p": lambda: _study("tsp", "mmas-2opt", "p (Holm)"),
    "tsp_cpu_tuned": lambda: _study("tsp-cpu", "tsp-cpu-best") + "%",
    "tsp_cpu_reference": lambda: _study("tsp-cpu", "mmas-2opt") + "%",
    "tsp_cpu_p": lambda: _study("tsp-cpu", "mmas-2opt", "p (Holm)"),
    "tsp_cpu_wall": lambda: _tune_wall("tsp-cpu"),
    "grid_wall": lambda: _tune_wall("grid"),
    "grid_core_wall": lambda: _tune_wall("grid-core"),
    "tsp_wall": lambda: _tune_wall("tsp"),
    "grid_step0": lambda: _step("grid", 0, "mean gap"),
    "grid_step1": lambda: _step("grid", 1, "mean gap"),
    "tsp_step0": lambda: _step("tsp", 0, "mean gap"),
    "tsp_step1": lambda: _step("tsp", 1, "mean gap"),
    "tsp_step1_p": lambda: _step("tsp", 1, "p vs previous"),
    # benchmarks/results/overhead.md (python benchmarks/overhead.py)
    "table1_s": lambda: f"{_row('overhead', 'this tree')['`reproduce table1` s']} s",
    # benchmarks/results/cold_start.md (python benchmarks/cold_start.py)
    "cold_start_s": lambda: f"{_row('cold_start', 'this tree')['cold s (median)']} s",
    "warm_start_s": lambda: f"{_row('cold_start', 'this tree')['warm s (median)']} s",
    # benchmarks/results/construction.md (python benchmarks/construction.py)
    "python_steps": _plain_python,
    "compiled_msteps": lambda: _row("construction", "random-proportional (AS")["M ant-steps/s"],
    "epsilon_msteps": lambda: _row("construction", "epsilon-greedy")["M ant-steps/s"],
    "epsilon_vs_default": lambda: _row("construction", "epsilon-greedy")["vs default"],
    "compile_cold": lambda: _span(
        [float(r["compile cold (s)"]) for r in _rows("construction")], 0, " s"
    ),  # fmt: skip
    "compile_cached": lambda: _span(
        [float(r["cached (s)"]) for r in _rows("construction")], 1, " s"
    ),  # fmt: skip
    # benchmarks/results/tsp_acotsp_main.json, tsp_equal_time.json (benchmarks/tsp_*.py)
    "acotsp_time_ratio": lambda: _span(_acotsp_ratios(), 2, "x"),
    "pr1002_acokit_gap": lambda: _equal_time("acokit mmas-3opt"),
    "pr1002_acotsp_gap": lambda: _equal_time("ACOTSP mmas 3-opt"),
}


#: The keys README.md's Speed section quotes (tests/test_measurements.py checks it says them).
README = ("grid20_ms", "grid20_kernel_ms", "peer_s", "peer_gap", "peer_speedup", "kernel_msteps",
          "large_256_gap", "large_256_s", "table1_s", "compiled_msteps", "python_steps",
          "cold_start_s", "warm_start_s", "acotsp_time_ratio", "pr1002_acokit_gap",
          "pr1002_acotsp_gap")  # fmt: skip


def value(key: str) -> str:
    if key not in NUMBERS:
        raise KeyError(f"docs quote {{{{ n.{key} }}}}, which docs/hooks/measurements.py does not "
                       f"define; defined: {', '.join(NUMBERS)}")  # fmt: skip
    return NUMBERS[key]()


def fill(markdown: str) -> str:
    """``markdown`` with every ``{{ n.KEY }}`` replaced by its value."""
    return PLACEHOLDER.sub(lambda m: value(m.group(1)), markdown)


def on_page_markdown(markdown: str, page, config, files) -> str:
    return fill(markdown)


if __name__ == "__main__":
    for key in NUMBERS:
        print(f"{key:20} {value(key)}")
