"""One source for every measured number the docs and README quote: docs/hooks/measurements.py
computes each from benchmarks/results/, the docs build fills the pages with it, and README.md
must say the same values."""

from __future__ import annotations

import ast
import importlib.util
import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def measurements():
    spec = importlib.util.spec_from_file_location("measurements_under_test",
                                                  ROOT / "docs" / "hooks" / "measurements.py")  # fmt: skip
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _flat(text: str) -> str:
    return " ".join(text.split())


def test_every_placeholder_on_every_page_is_defined_and_filled(measurements):
    used = set()
    for page in sorted((ROOT / "docs").glob("*.md")):
        text = page.read_text()
        used |= set(measurements.PLACEHOLDER.findall(text))
        assert measurements.PLACEHOLDER.search(measurements.fill(text)) is None, page.name
    assert used and used <= set(measurements.NUMBERS)


def test_an_unknown_key_fails_with_the_defined_ones_named(measurements):
    with pytest.raises(KeyError, match=r"n\.nope.*defined: grid20_ms"):
        measurements.fill("takes {{ n.nope }}")


def test_the_readme_quotes_exactly_the_measured_values(measurements):
    readme = (ROOT / "README.md").read_text()
    speed = _flat(readme[readme.index("## Speed") : readme.index("## Documentation")])
    missing = {key: measurements.value(key) for key in measurements.README
               if measurements.value(key) not in speed}  # fmt: skip
    assert missing == {}, f"README's Speed section does not say {missing}"


def test_a_rerun_benchmark_changes_the_quoted_value(measurements, tmp_path, monkeypatch):
    results = tmp_path / "results"
    shutil.copytree(ROOT / "benchmarks" / "results", results)
    monkeypatch.setattr(measurements, "RESULTS", results)
    for cached in (measurements._json, measurements._tables):
        cached.cache_clear()
    text = (results / "overhead.md").read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| this tree"))
    cells = row.split("|")
    cells[-2] = " 12.3 "  # the `reproduce table1` column, the last one
    (results / "overhead.md").write_text(text.replace(row, "|".join(cells)))
    assert measurements.fill("takes {{ n.table1_s }}") == "takes 12.3 s"
    (results / "construction.md").write_text(
        re.sub(r"default rule: [\d,]+ ant-steps/s", "default rule: 1,234 ant-steps/s",
               (results / "construction.md").read_text()))  # fmt: skip
    assert measurements.value("python_steps") == "1,234"


def test_the_readme_python_example_prints_what_its_comment_says():
    import acokit

    readme = (ROOT / "README.md").read_text()
    line = next(ln for ln in readme.splitlines() if ln.startswith("print(result.path[:3])"))
    shown = ast.literal_eval(line.split("#", 1)[1].split(":")[0].strip())
    result = acokit.solve(ROOT / "examples/maps/grid20.map",
                          start=(0, 0), goal=(19, 19), variant="pfaco", ants=30, iterations=20,
                          seed=0)  # fmt: skip
    assert result.path[:3] == shown


def test_every_number_comparing_quotes_is_computed_by_its_run(tmp_path):
    """docs/hooks/comparing.py's numbers on a small ablation (the page's run is the 20x20 one):
    every ``{{ c.KEY }}`` of the page is among them, and the tables are acokit's own."""
    from acokit.experiments import ablation, run_experiment

    spec = importlib.util.spec_from_file_location("comparing_under_test",
                                                  ROOT / "docs" / "hooks" / "comparing.py")  # fmt: skip
    comparing = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(comparing)
    store = tmp_path / "small.sqlite"
    run_experiment(ablation(datasets=["10x10"], budgets=["5-3"], limit=8, name="small"),
                   store=store, workers=1)  # fmt: skip
    numbers = comparing.numbers(store)
    page = (ROOT / "docs" / "comparing.md").read_text()
    quoted = set(re.findall(r"\{\{\s*c\.([a-z0-9_]+)\s*\}\}", page))
    assert quoted and quoted <= set(numbers)
    assert numbers["runs"] == "64" and numbers["instances"] == "8"
    assert numbers["verdicts"].startswith("| dataset | budget | term |")
