"""The IOH export (``acokit experiment ioh``) loads with iohinspector, the Python reader of
IOHexperimenter's data, and says what the store says: every run's evaluations and best-so-far
gap at every iteration, its budget and its final gap."""

from __future__ import annotations

import json
import math

import iohinspector
import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli

from acokit.experiments import ExperimentSpec, load_results, run_experiment
from acokit.experiments.anytime import write_ioh
from acokit.experiments.metrics import _config


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    # two datasets (two IOH functions of two dimensions), two budgets (one of 1 ant: its
    # first walk is its first iteration), two repetitions (runs of one instance told apart)
    path = tmp_path_factory.mktemp("ioh") / "ioh.sqlite"
    spec = ExperimentSpec.from_mapping({
        "name": "ioh", "variants": ["pfaco", "as"], "budgets": ["4-3", "1-3"],
        "datasets": [{"path": "10x10", "limit": 3}, {"path": "15x15", "limit": 2}],
        "repetitions": 2, "seed": 5,
    })  # fmt: skip
    run_experiment(spec, store=path, workers=1)
    return path


def load(folder) -> tuple[list[dict], pd.DataFrame]:
    """iohinspector's own reader: the runs' metadata and every line it parsed."""
    manager = iohinspector.DataManager()
    manager.add_folder(str(folder))
    lines = manager.load(monotonic=False).to_pandas()
    return manager.overview.to_dicts(), lines


def store_gaps(run: pd.Series) -> np.ndarray:
    """The store's best-so-far gap per iteration (inf before the first path)."""
    h = np.array([math.inf if v is None or math.isnan(v) else v for v in run["history_best"]])
    gap = h / run["optimum"] - 1
    return np.where(np.abs(gap) < 1e-9, 0.0, gap)


def test_iohinspector_loads_every_run_as_the_store_has_it(store, tmp_path):
    runs = load_results(store)
    write_ioh(runs, tmp_path / "ioh")
    meta, lines = load(tmp_path / "ioh")
    assert len(meta) == len(runs) == 40
    # IOH's run key: (algorithm, function, instance), runs of one key in repetition order
    runs = runs.assign(config=[_config(v, b) for v, b in zip(runs.variant, runs.budget,
                                                                strict=True)])  # fmt: skip
    index = {ds: {i: k for k, i in enumerate(dict.fromkeys(g.instance), 1)}
             for ds, g in runs.groupby("dataset", sort=False)}  # fmt: skip
    runs["ioh_instance"] = [index[d][i] for d, i in zip(runs.dataset, runs.instance, strict=True)]
    expected = runs.sort_values(["config", "dataset", "ioh_instance", "repetition"])
    got = sorted(meta, key=lambda m: (m["algorithm_name"], m["function_name"], m["instance"],
                                      m["run_id"]))  # fmt: skip
    assert {(m["function_id"], m["function_name"], m["dimension"]) for m in meta} == {
        (1, "10x10", 100), (2, "15x15", 225)}  # fmt: skip
    checked = 0
    for (_, run), m in zip(expected.iterrows(), got, strict=True):
        assert (m["algorithm_name"], m["function_name"], m["instance"]) == (
            run.config, run.dataset, run.ioh_instance)  # fmt: skip
        assert m["suite"] == "acokit" and f"acokit {run.variant}," in m["algorithm_info"]
        ants, done = int(run.ants), int(run.iterations_run)
        walks = np.asarray(run.history_evaluations)  # walks constructed by each iteration
        # evaluations: ant walks, as the store counted them: ants x iterations done
        assert list(walks) == [ants * it for it in range(1, done + 1)]
        assert m["evals"] == run.evaluations == ants * done
        gaps = store_gaps(run)
        if np.isfinite(gaps[-1]):
            assert m["best_y"] == pytest.approx(gaps[-1], abs=1e-12)
        else:  # never a path: no best value (JSON null)
            assert m["best_y"] is None
        mine = lines[lines.data_id == m["data_id"]].sort_values("evaluations")
        evals, best = mine.evaluations.to_numpy(), mine.raw_y.to_numpy()
        assert evals[0] == 1 and evals[-1] == ants * done and np.all(np.diff(evals) > 0)
        for it in range(1, done + 1):  # best-so-far after each iteration, as stored
            at = best[np.searchsorted(evals, walks[it - 1], side="right") - 1]
            assert at == pytest.approx(gaps[it - 1], abs=1e-12), (run.config, run.instance, it)
            checked += 1
        if ants > 1:  # what the first walk alone found is not stored: IOH hears inf
            assert best[0] == math.inf and evals[1] >= ants
    assert checked == 40 * 3

    # the JSON files are strict JSON (no NaN / Infinity), each run with its repetition
    def refuse(constant):
        raise AssertionError(f"not JSON: {constant}")

    for f in (tmp_path / "ioh").rglob("*.json"):
        data = json.loads(f.read_text(), parse_constant=refuse)
        assert data["maximization"] is False and data["attributes"] == ["evaluations", "raw_y"]
        reps = [r["repetition"] for s in data["scenarios"] for r in s["runs"]]
        assert reps == [0, 1] * (len(reps) // 2)


def test_hand_made_runs_and_a_run_that_never_found_a_path(tmp_path):
    runs = pd.DataFrame({
        "variant": ["x", "x", "x"], "budget": ["2-4"] * 3, "dataset": ["d"] * 3,
        "instance": ["i0", "i1", "i2"], "ants": [2] * 3, "iterations": [4] * 3,
        "iterations_run": [4, 4, 3], "optimum": [10.0, 20.0, 5.0], "repetition": [0, 0, 0],
        "history_best": [[math.nan, 12.0, 11.0, 10.0], [30.0, 30.0, 25.0, 25.0],
                         [math.nan, math.nan, math.nan]],
    })  # fmt: skip
    files = write_ioh(runs, tmp_path, sizes={"i0": 100, "i1": 100, "i2": 100})
    assert sorted(f.relative_to(tmp_path).as_posix() for f in files) == [
        "x-2-4/IOHprofiler_f1_d.json", "x-2-4/data_f1_d/IOHprofiler_f1_DIM100.dat"]  # fmt: skip
    dat = (tmp_path / "x-2-4/data_f1_d/IOHprofiler_f1_DIM100.dat").read_text()
    blocks = [[(int(e), float(y)) for e, y in (line.split() for line in b.splitlines())]
              for b in dat.split("evaluations raw_y\n")[1:]]  # fmt: skip
    # gaps: run 0 -, .2, .1, 0 (a line per improvement, at its iteration's last walk);
    # run 1 .5, .5, .25, .25 (and its last walk); run 2 never found a path (3 iterations)
    assert blocks == [[(1, math.inf), (4, pytest.approx(0.2)), (6, pytest.approx(0.1)),
                       (8, 0.0)],
                      [(1, math.inf), (2, 0.5), (6, 0.25), (8, 0.25)],
                      [(1, math.inf), (6, math.inf)]]  # fmt: skip
    assert dat.count("evaluations raw_y\n") == 3 and "1 Inf\n" in dat  # R and polars read Inf
    meta = json.loads((tmp_path / "x-2-4/IOHprofiler_f1_d.json").read_text())
    assert [r["best"] for r in meta["scenarios"][0]["runs"]] == [
        {"evals": 8, "x": [], "y": 0.0}, {"evals": 6, "x": [], "y": 0.25},
        {"evals": 1, "x": [], "y": None}]  # fmt: skip
    overview, lines = load(tmp_path)
    assert [(m["instance"], m["evals"], m["best_y"]) for m in overview] == [
        (1, 8, 0.0), (2, 8, 0.25), (3, 6, None)]  # fmt: skip
    assert lines.groupby("data_id").size().tolist() == [4, 4, 2]


def test_cli_export_loads(store, tmp_path, monkeypatch, capsys):
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", store, "-o", tmp_path / "o")
    assert code == 0, err
    # 2 variants x 2 budgets = 4 algorithms, each a JSON and a .dat per dataset
    assert "wrote 16 files under" in err
    assert not list((tmp_path / "o").rglob("*.info"))  # the old text format is gone
    overview, _ = load(tmp_path / "o")
    assert len(overview) == 40
