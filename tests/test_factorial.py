"""Generic 2^k factorial ablations: factors of any variant (a plugin added or removed, or
swapped), on grids and on the TSP, with PFACO's ablation as the preset it always was."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli

import acokit
from acokit.experiments import Ablation, ExperimentSpec, load_results
from acokit.experiments.factorial import verdicts
from acokit.experiments.presets import ablation, ablation_variants
from acokit.experiments.runner import load_datasets, spec_hash

TSP = Path(__file__).parent / "data" / "tsplib"
EXAMPLE = Ablation.of({"base": "pfaco", "factors": {"eps": "epsilon-greedy/random-proportional",
                                                     "los": "line-of-sight"}})  # fmt: skip


def test_the_pfaco_preset_is_the_ablation_it_was():
    """The variants written out by hand before ablations were generic, and the preset's spec
    hash as recorded then (main at 6212793): old ablation stores resume."""
    off = {"adpi": "uniform-init", "psprs": "all-ants", "ltos": "inverse-length"}
    want = []
    for k in range(4):
        for dropped in itertools.combinations(["adpi", "psprs", "ltos"], k):
            want.append((f"pfaco-no-{'-'.join(dropped)}" if dropped else "pfaco", list(dropped),
                         [off[c] for c in dropped]))  # fmt: skip
    got = [(v["name"], v.get("remove", []), v.get("add", [])) for v in ablation_variants()]
    assert sorted(got) == sorted(want) and got[0][0] == "pfaco"
    spec = ablation(limit=2)
    assert (
        spec_hash(spec, load_datasets(spec))
        == "a6bf3a673e363c25128ddf9230dd3b8a449d3ea3ad68dac55a8e6b4a81b72f0e"
    )


def test_cells_of_a_variant_built_from_the_example_package():
    spec = ExperimentSpec.create(ablation=EXAMPLE.to_dict(), datasets=["instance1"],
                                 budgets=["4-2"])  # fmt: skip
    pfaco = ["adpi", "edge-heuristic", "random-proportional", "ltos", "psprs", "evaporation"]
    no_rp = [p for p in pfaco if p != "random-proportional"]
    assert {v.label: v.variant.names() for v in spec.variants} == {
        "pfaco+eps+los": [*no_rp, "epsilon-greedy", "line-of-sight"],
        "pfaco+eps": [*no_rp, "epsilon-greedy"],
        "pfaco+los": [*pfaco, "line-of-sight"],
        "pfaco": pfaco,
    }
    assert json.loads(spec.to_json())["ablation"] == EXAMPLE.to_dict()


def _frame(effects: dict[str, float], cells: pd.DataFrame, blocks: int, tsp: bool) -> pd.DataFrame:
    """Runs whose measure (length, or gap in % on the TSP) is a block's base plus the planted
    effect of each factor that is on (0/1 codes)."""
    rng = np.random.default_rng(5)
    base = rng.uniform(5, 50, size=blocks)
    rows = []
    for label, on in cells.iterrows():
        y = base + sum(v for f, v in effects.items() if on[f]) + rng.normal(0, 0.1, blocks)
        for i in range(blocks):
            optimum = 100.0 + i
            length = optimum * (1 + y[i] / 100) if tsp else y[i]
            rows.append({"variant": label, "dataset": "d", "instance": f"i{i}", "budget": "4-2",
                         "repetition": 0, "seed": i, "length": length, "optimum": optimum,
                         "start_x": -1 if tsp else 0})  # fmt: skip
    return pd.DataFrame(rows)


@pytest.mark.parametrize("tsp", [False, True])
def test_verdicts_recover_planted_main_effects(tsp):
    """A factor that adds 2 (length or gap points) has a main effect of 2, one that adds
    nothing of 0, and no interaction: on the TSP in gap to the optimum, from the lengths."""
    cells = EXAMPLE.design()
    table = verdicts(_frame({"eps": 2.0, "los": 0.0}, cells, 12, tsp), EXAMPLE).set_index("term")
    assert table.loc["EPS", "effect"] == pytest.approx(2.0, abs=0.15)
    assert table.loc["LOS", "effect"] == pytest.approx(0.0, abs=0.15)
    assert table.loc["EPS x LOS", "effect"] == pytest.approx(0.0, abs=0.15)
    assert table.loc["EPS", "p (Wilcoxon, Holm)"] < 0.01


def test_a_tsp_ablation_from_the_command_line(tmp_path, monkeypatch, capsys):
    """Local search on eil51: 2-opt and 3-opt on/off in MMAS, 6 paired runs each; every main
    effect is recomputed here from the stored tours' lengths."""
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(monkeypatch, capsys, "ablate", "--base", "mmas-2opt",
                             "--factor", "two=two-opt", "--factor", "three=three-opt",
                             "--dataset", TSP / "eil51.tsp", "--budget", "3-2",
                             "--repetitions", "6", "--common-random-numbers", "--workers", "1",
                             "-q", "--store", "abl.sqlite")  # fmt: skip
    assert code == 0, err
    assert "(gap to the optimum in %)" in out
    runs = load_results(tmp_path / "abl.sqlite")
    assert sorted(set(runs["variant"])) == ["mmas-2opt", "mmas-2opt+three", "mmas-2opt-no-two",
                                            "mmas-2opt-no-two+three"]  # fmt: skip
    gap = runs.assign(y=100 * (runs["length"] / 426 - 1)).pivot_table(
        index="repetition", columns="variant", values="y"
    )
    two = gap[["mmas-2opt", "mmas-2opt+three"]].mean(axis=1) - gap[
        ["mmas-2opt-no-two", "mmas-2opt-no-two+three"]
    ].mean(axis=1)
    three = gap[["mmas-2opt+three", "mmas-2opt-no-two+three"]].mean(axis=1) - gap[
        ["mmas-2opt", "mmas-2opt-no-two"]
    ].mean(axis=1)
    for term, contrast in (("TWO", two), ("THREE", three)):
        row = next(x for x in out.splitlines() if f"| {term} |" in x)
        assert row.split("|")[4].split()[0] == f"{contrast.mean():+.3f}"
    # the chart draws the store's own factors (an SVG keeps each marker set's gid as its id)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "ablation", "abl.sqlite", "-q",
                           "-o", "abl.svg")  # fmt: skip
    assert code == 0, err
    svg = (tmp_path / "abl.svg").read_text()
    assert all(f'id="{s}:{f}"' in svg for s in ("on", "off") for f in ("two", "three"))
    assert "adpi" not in svg


def test_an_ablation_spec_file_runs_and_its_store_keeps_the_factors(tmp_path):
    (tmp_path / "abl.toml").write_text(
        'datasets = ["instance1"]\nbudgets = ["4-2"]\nrepetitions = 6\n'
        'common_random_numbers = true\n\n[ablation]\nbase = "pfaco"\n'
        'factors = { eps = "epsilon-greedy/random-proportional", los = "line-of-sight" }\n'
    )
    spec = ExperimentSpec.from_toml(tmp_path / "abl.toml")
    acokit.experiments.run_experiment(spec, store=tmp_path / "abl.sqlite", workers=1)
    text = acokit.experiments.results_table(tmp_path / "abl.sqlite")
    assert "Ablation: main effects and two-way interactions (path length)" in text
    assert all(f"| {t} |" in text for t in ("EPS", "LOS", "EPS x LOS"))


@pytest.mark.parametrize(("args", "message"), [
    (["--base", "pfaco"], "needs --base and --factor"),
    (["--factor", "a=adpi/uniform-init"], "needs --base and --factor"),
    (["--base", "pfaco", "--factor", "a"], "a factor is NAME=ON_PLUGIN/OFF_PLUGIN: 'a'"),
    (["--base", "pfaco", "--factor", "a=no-such/uniform-init"], "no-such"),
    (["--base", "pfaco", "--factor", "a=adpi/adpi"], "factor 'a' swaps 'adpi' for itself"),
    (["--base", "pfaco", "--factor", "a=adpi", "--factor", "b=adpi/uniform-init"],
     "plugin 'adpi' is in two factors"),
])  # fmt: skip
def test_bad_factors_are_refused_in_one_line(args, message, monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(monkeypatch, capsys, "ablate", *args, "--dataset", "instance1", "-q")
    assert code != 0 and message in err and "Traceback" not in err


def test_a_spec_gives_variants_or_an_ablation_not_both():
    with pytest.raises(acokit.ConfigError, match="'variants' or 'ablation'"):
        ExperimentSpec.create(variants=["as"], ablation=EXAMPLE.to_dict(), datasets=["instance1"],
                              budgets=["4-2"])  # fmt: skip
