"""One run model for grids and the TSP: experiment specs take TSPLIB files and the bundled
``tsplib`` set, every table, test, figure and verdict reads a TSP store, and grid specs keep
the hashes and seeds their stores were written under."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from cli_runner import run_cli

import acokit
from acokit.experiments import ExperimentSpec, load_dataset, results_table, run_experiment
from acokit.experiments.datasets import DATA_DIR
from acokit.experiments.runner import expand, load_datasets, spec_hash
from acokit.tune.spec import TuneSpec

TSP = Path(__file__).parent / "data" / "tsplib"
TSP_VARIANTS = ["mmas-2opt", "as-2opt", "acs-2opt"]


def _coords(tsp_file: Path) -> dict[int, tuple[float, float]]:
    """City id -> (x, y) of a NODE_COORD_SECTION, read here without acokit."""
    out, inside = {}, False
    for line in tsp_file.read_text().splitlines():
        if line.strip().startswith("NODE_COORD_SECTION"):
            inside = True
        elif line.strip() == "EOF":
            break
        elif inside and line.strip():
            city, x, y = line.split()
            out[int(city)] = (float(x), float(y))
    return out


def _tour(tour_file: Path) -> list[int]:
    ids, inside = [], False
    for line in tour_file.read_text().splitlines():
        if line.strip().startswith("TOUR_SECTION"):
            inside = True
            continue
        if inside:
            for word in line.split():
                if word == "-1":
                    return ids
                ids.append(int(word))
    return ids


def _nint_length(coords: dict[int, tuple[float, float]], tour: list[int]) -> int:
    """TSPLIB EUC_2D: each edge nint(sqrt(dx^2 + dy^2)) = int(d + 0.5), closing edge included."""
    total = 0
    for a, b in zip(tour, tour[1:] + tour[:1], strict=True):
        (xa, ya), (xb, yb) = coords[a], coords[b]
        total += int(math.sqrt((xa - xb) ** 2 + (ya - yb) ** 2) + 0.5)
    return total


def test_each_bundled_optimum_is_the_length_of_the_published_optimal_tour():
    ds = load_dataset("tsplib")
    assert sorted(i.map_name for i in ds.instances) == ["berlin52", "eil51", "kroA100", "st70"]
    for inst in ds.instances:
        coords = _coords(DATA_DIR / "tsplib" / f"{inst.map_name}.tsp")
        tour = _tour(TSP / f"{inst.map_name}.opt.tour")
        assert sorted(tour) == sorted(coords)  # the published tour visits every city once
        assert inst.kind == "tsp" and inst.optimum == _nint_length(coords, tour)
    assert {i.map_name: i.optimum for i in ds.instances} == {
        "eil51": 426,
        "berlin52": 7542,
        "st70": 675,
        "kroA100": 21282,
    }  # TSPLIB's list


def test_a_tsp_spec_runs_and_each_row_is_a_tour_of_its_stated_length():
    spec = ExperimentSpec.create(
        name="t",
        variants=["mmas-2opt", "as-2opt"],
        datasets=[str(TSP / "eil51.tsp")],
        budgets=["3-2"],
        seed=1,
    )
    runs = run_experiment(spec, workers=1)
    coords = _coords(TSP / "eil51.tsp")
    assert len(runs) == 2 and set(runs["variant"]) == {"mmas-2opt", "as-2opt"}
    for _, row in runs.iterrows():
        assert sorted(row["path"]) == list(range(1, 52)) and row["path"][0] == 1
        assert row["length"] == _nint_length(coords, row["path"])
        assert row["optimum"] == 426 and row["gap"] == pytest.approx(row["length"] / 426 - 1)
        assert (row["start_x"], row["goal_x"], row["turns"]) == (-1, -1, 0)


def test_a_variant_is_refused_on_a_kind_of_problem_it_cannot_solve():
    with pytest.raises(
        acokit.ConfigError, match=r"variant 'mmas-2opt': .*'two-opt' works on tsp problems"
    ):
        ExperimentSpec.create(variants=["mmas-2opt"], datasets=["10x10"], budgets=["3-2"])
    with pytest.raises(acokit.ConfigError, match=r"variant 'pfaco': .*grid"):
        ExperimentSpec.create(variants=["pfaco"], datasets=["tsplib"], budgets=["3-2"])


def test_grid_spec_hashes_and_run_seeds_are_those_of_the_stores_already_written():
    """Recorded with acokit before TSP datasets existed (main at 6212793): resuming a grid
    store needs the same spec hash, and every run the same seed."""
    spec = ExperimentSpec.create(
        name="g", variants=["as", "pfaco"], datasets=[{"path": "10x10", "limit": 3}, "instance1"],
        budgets=["5-3", {"ants": 4, "evaluations": 8}], repetitions=2, seed=7)  # fmt: skip
    assert (
        spec_hash(spec, load_datasets(spec))
        == "ee292ae4a897d9c255f3c6f6fd7fe7b49f8b4a9cac3d7cdb15255274eff248c9"
    )
    assert [t.seed for t in expand(spec)][:5] == [
        273300333492601868, 5527397952289022627, 2835200976696959445, 988023087118963737,
        9204232984378170432]  # fmt: skip


def test_tune_digests_are_those_of_the_tunes_already_stored(monkeypatch):
    """Recorded as above: a TSP and a grid tune resume their old stores. (A spec's file paths
    enter its digest as written: relative ones here, from the repository's root.)"""
    monkeypatch.chdir(TSP.parents[2])
    files = {name: f"tests/data/tsplib/{name}.tsp" for name in ("eil51", "st70", "berlin52")}
    tsp = TuneSpec.from_mapping({"base": "mmas-2opt", "train": [files["eil51"], files["st70"]],
                                 "test": [files["berlin52"]], "budget": "5-3", "trials": 4,
                                 "params": [], "first_test": 2})  # fmt: skip
    grid = TuneSpec.from_mapping({"base": "pfaco", "train": [{"path": "10x10", "limit": 3}],
                                  "test": [{"path": "15x15", "limit": 2}], "budget": "5-3",
                                  "trials": 4, "params": [], "first_test": 2})  # fmt: skip
    assert tsp.digest() == "3ebb195283803cf2fccd790e8cfc00be42ee4e99452970136961552a74ebc396"
    assert grid.digest() == "37fce64e50c7e9ec1761d2da564b3c93327db234ba4221dc01e83b88bd8df188"


@pytest.fixture(scope="module")
def tsp_store(tmp_path_factory):
    """Three TSP variants on the four bundled TSPLIB instances, twice each with common random
    numbers (8 paired runs: enough for the paired tests), a tiny budget."""
    store = tmp_path_factory.mktemp("tsp") / "tsp.sqlite"
    spec = ExperimentSpec.create(
        name="tsplib-small", variants=TSP_VARIANTS, datasets=["tsplib"], budgets=["4-2"],
        seed=3, repetitions=2, common_random_numbers=True, claims=[{"who": "mmas-2opt-4-2", "relation": "not-worse",
                         "measure": "AveragePath"}])  # fmt: skip
    run_experiment(spec, store=store, workers=1)
    return store


def _row(text: str, config: str) -> list[str]:
    """The cells of a configuration's row of a Markdown table, bold marks dropped."""
    line = next(x for x in text.splitlines() if x.startswith(f"| {config} |"))
    return [c.strip().strip("*") for c in line.strip("|").split("|")]


def test_the_table_of_a_tsp_store_gives_mean_tour_length_and_gap(tsp_store):
    from acokit.experiments import load_results

    runs = load_results(tsp_store)
    text = results_table(tsp_store)
    assert "| tsplib | 3 | 8 |" in text  # Friedman: 3 configurations, 8 blocks of runs
    assert "is not worse than every other configuration" in text
    optima = {"tsplib:eil51": 426, "tsplib:berlin52": 7542, "tsplib:st70": 675,
              "tsplib:kroA100": 21282}  # fmt: skip
    for variant in TSP_VARIANTS:
        mine = runs[runs["variant"] == variant]
        lengths = mine["length"].tolist()
        gaps = [x / optima[i] - 1 for x, i in zip(lengths, mine["instance"], strict=True)]
        cells = _row(text, f"{variant}-4-2")
        assert len(lengths) == 8
        assert float(cells[1]) == pytest.approx(sum(lengths) / 8, abs=5e-4)  # AveragePath
        assert float(cells[9]) == pytest.approx(100 * sum(gaps) / 8, abs=5e-3)  # Gap(%)


def test_cd_diagram_of_tsplib_instances_shows_the_mean_ranks_of_the_tour_lengths(tsp_store):
    """Ranks per block of paired runs (instance, repetition: common random numbers), ties
    sharing their mean rank, counted here from the stored lengths."""
    from acokit.experiments import load_results
    from acokit.figures.comparison import cd_figure

    runs = load_results(tsp_store)
    ranks = {v: 0.0 for v in TSP_VARIANTS}
    blocks = runs.groupby(["instance", "repetition"])
    for _, block in blocks:
        lengths = dict(zip(block["variant"], block["length"], strict=True))
        for v in TSP_VARIANTS:
            below = sum(lengths[w] < lengths[v] for w in TSP_VARIANTS)
            tied = sum(lengths[w] == lengths[v] for w in TSP_VARIANTS)
            ranks[v] += below + (tied + 1) / 2
    text = " ".join(t.get_text() for ax in cd_figure(runs).axes for t in ax.texts)
    for v in TSP_VARIANTS:
        assert f"({ranks[v] / len(blocks):.2f})" in text


def test_the_ecdf_of_tsplib_runs_ends_at_the_share_of_targets_their_tours_reached(tsp_store):
    """At the last iteration, the fraction of (run, target) pairs met: gap 0 and 5%, counted
    here from each run's final tour length and optimum."""
    from acokit.experiments import anytime, load_results

    runs = load_results(tsp_store)
    curves = anytime.ecdf(runs, [0.0, 0.05])
    for v in TSP_VARIANTS:
        mine = runs[runs["variant"] == v]
        gaps = (mine["length"] / mine["optimum"] - 1).tolist()
        met = sum(g <= 0 for g in gaps) + sum(g <= 0.05 for g in gaps)
        last = curves[curves["config"] == f"{v}-4-2"].sort_values("iteration").iloc[-1]
        assert last["fraction"] == pytest.approx(met / (2 * len(gaps)))


def test_cd_diagram_and_ecdf_of_tsplib_instances(tsp_store, tmp_path, monkeypatch, capsys):
    for kind in ("cd", "ecdf"):
        out = tmp_path / f"{kind}.png"
        code, _, err = run_cli(monkeypatch, capsys, "plot", kind, tsp_store, "--output", out,
                               "--quiet")  # fmt: skip
        assert code == 0, err
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_ioh_export_of_tsplib_instances_gives_their_city_counts(tsp_store, tmp_path, monkeypatch,
                                                               capsys):  # fmt: skip
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", tsp_store, "-o",
                           tmp_path / "ioh")  # fmt: skip
    assert code == 0, err
    dims = {p.stem.rsplit("DIM", 1)[1] for p in (tmp_path / "ioh").rglob("*.dat")}
    assert dims == {"51", "52", "70", "100"}  # eil51, berlin52, st70, kroA100


def test_a_tune_trains_on_the_bundled_tsplib_set():
    from acokit.tune.instances import load_instances

    instances = load_instances(["tsplib"], "train")
    assert {(i.kind, i.map_name, i.optimum) for i in instances} == {
        ("tsp", "eil51", 426), ("tsp", "berlin52", 7542), ("tsp", "st70", 675),
        ("tsp", "kroA100", 21282)}  # fmt: skip
