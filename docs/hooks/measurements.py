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
def _rows(name: str) -> list[dict[str, str]]:
    """The rows of the first Markdown table in ``benchmarks/results/NAME.md``, by header."""
    lines = [ln for ln in (RESULTS / f"{name}.md").read_text().splitlines()]
    start = next(i for i, ln in enumerate(lines) if ln.startswith("|"))
    cells = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines[start:]
             if ln.startswith("|")]  # fmt: skip
    header, body = cells[0], [c for c in cells[2:]]
    return [dict(zip(header, row, strict=True)) for row in body]


def _row(name: str, first: str) -> dict[str, str]:
    return next(r for r in _rows(name) if next(iter(r.values())).startswith(first))


def _span(values, digits: int = 1, unit: str = "") -> str:
    """``a-b`` over ``values`` rounded to ``digits`` (one value when they round alike)."""
    low, high = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return (low if low == high else f"{low}-{high}") + unit


def _speed_cases() -> list[dict]:
    return _json("grid")["speed"]["cases"]


def _grid20() -> dict:
    return next(c for c in _speed_cases() if c["map"].startswith("grid20"))


def _large_256() -> list[dict]:
    return [c for c in _json("grid")["scale"]["cases"]
            if c["variant"] == "pfaco-large" and c["side"] == 256]  # fmt: skip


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
    "large_256_maps": lambda: str(len(_large_256())),
    "large_256_s": lambda: _span([c["wall_s_median"] for c in _large_256()], 2, " s"),
    # benchmarks/results/overhead.md (python benchmarks/overhead.py)
    "table1_s": lambda: f"{_row('overhead', 'this tree')['`reproduce table1` s']} s",
    # benchmarks/results/cold_start.md (python benchmarks/cold_start.py)
    "cold_start_s": lambda: f"{_row('cold_start', 'this tree')['cold s (median)']} s",
    "warm_start_s": lambda: f"{_row('cold_start', 'this tree')['warm s (median)']} s",
    # benchmarks/results/construction.md (python benchmarks/construction.py)
    "python_steps": _plain_python,
    "compiled_msteps": lambda: _row("construction", "random-proportional (AS")["M ant-steps/s"],
    # benchmarks/results/tsp_acotsp_main.json, tsp_equal_time.json (benchmarks/tsp_*.py)
    "acotsp_time_ratio": lambda: _span(_acotsp_ratios(), 2, "x"),
    "pr1002_acokit_gap": lambda: _equal_time("acokit mmas-3opt"),
    "pr1002_acotsp_gap": lambda: _equal_time("ACOTSP mmas 3-opt"),
}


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
