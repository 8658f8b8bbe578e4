"""The example third-party package (examples/acokit-example-plugin) is used by name, with no
change to acokit: in ``acokit solve`` (the installed command) and in an experiment.

CI installs every examples/*/pyproject.toml first; elsewhere these tests skip with the reason.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import acokit
from acokit.cli import cli
from acokit.grid import GridProblem
from acokit.testing import PluginConformance

example = pytest.importorskip(
    "acokit_example",
    reason="example plugin not installed: pip install -e examples/acokit-example-plugin",
)

ROOT = Path(__file__).resolve().parents[1]
INSTANCE1 = ROOT / "examples" / "maps" / "instance1.map"
ACOKIT = str(Path(sys.executable).with_name("acokit"))


class TestLineOfSightConformance(PluginConformance):
    plugin_class = example.LineOfSight
    base_variant = "as"


class TestCorridorInitConformance(PluginConformance):
    plugin_class = example.CorridorInit


def test_catalogue_names_the_package_as_origin():
    reg = acokit.catalogue()
    for name in ("line-of-sight", "corridor-init"):
        assert reg.plugins[name].origin.startswith("acokit-example-plugin")
    assert reg.get_variant("pfaco-los").names()[4] == "line-of-sight"


def solve_json(*args: str, installed: bool = False) -> dict:
    argv = [str(INSTANCE1), "--start", "0,0", "--goal", "9,9", "--ants", "10",
            "--iterations", "5", "--json", *args]  # fmt: skip
    if installed:  # a subprocess of the installed command: the entry point as users meet it
        done = subprocess.run([ACOKIT, "solve", *argv], capture_output=True, text=True,
                              timeout=300, check=False)  # fmt: skip
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)
    res = CliRunner().invoke(cli, ["solve", *argv], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def assert_legal(out: dict) -> None:
    problem = GridProblem(acokit.read_map(INSTANCE1), (0, 0), (9, 9))
    assert out["success"] and out["path"][0] == [0, 0] and out["path"][-1] == [9, 9]
    route = np.array([problem.node(tuple(p)) for p in out["path"]])
    assert problem.is_legal(route) and out["gap"] >= 0


def test_installed_cli_solves_with_its_variant():
    out = solve_json("--variant", "pfaco-los", installed=True)
    assert out["variant"] == "pfaco-los"
    assert_legal(out)


def test_cli_lists_it_and_composes_it_in_toml(tmp_path):
    listed = CliRunner().invoke(cli, ["plugins"], catch_exceptions=False).stdout
    line = next(x for x in listed.splitlines() if x.startswith("line-of-sight "))
    assert "acokit-example-plugin" in line
    toml = tmp_path / "as-los.toml"
    toml.write_text('base = "as"\nadd = ["line-of-sight", "corridor-init"]\n'
                    '[params]\nmax_span = 6\n')  # fmt: skip
    assert_legal(solve_json("--variant", str(toml)))


def test_used_in_an_experiment(tmp_path):
    experiments = pytest.importorskip("acokit.experiments", reason="experiments API missing")
    from acokit.figures import ablation

    spec = experiments.ExperimentSpec.from_mapping({
        "name": "example-plugin",
        "variants": ["pfaco", "pfaco-los",
                     {"name": "as-los", "base": "as", "add": ["line-of-sight"]},
                     {"name": "as-corridor", "base": "as", "add": ["corridor-init"]}],
        "datasets": ["instance1"], "budgets": ["8-5"], "repetitions": 2, "seed": 3,
    })  # fmt: skip
    store = tmp_path / "runs.sqlite"
    runs = experiments.run_experiment(spec, store=store, workers=1)
    assert sorted(set(runs["variant"])) == ["as-corridor", "as-los", "pfaco", "pfaco-los"]
    assert len(runs) == 4 * 2 and runs["success"].all()
    assert (runs["gap"] >= 0).all()
    problem = GridProblem(acokit.read_map(INSTANCE1), (0, 0), (9, 9))
    for path in runs["path"]:
        assert problem.is_legal(np.array([problem.node(tuple(p)) for p in path]))
    again = experiments.run_experiment(spec, store=store, workers=1)  # resumes: nothing to do
    assert again[["variant", "seed", "length"]].equals(runs[["variant", "seed", "length"]])
    table = ablation.ablation_table(experiments.load_results(store))
    assert set(table.index) == set(runs["variant"])
    assert table.loc["pfaco-los", ["adpi", "psprs", "ltos"]].tolist() == [True, True, True]
