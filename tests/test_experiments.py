"""Experiments (issue #4): datasets, specs, metrics, the results store, executors."""

from __future__ import annotations

import filecmp
import math
import sqlite3
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.stats import mannwhitneyu

import acokit
from acokit.experiments import (
    ExperimentSpec,
    Store,
    StoreError,
    ablation_variants,
    builtin_datasets,
    load_dataset,
    render,
    run_experiment,
    run_seed,
    runner,
    summarize,
    summarize_repetitions,
)  # fmt: skip
from acokit.experiments import datasets as dsmod
from acokit.experiments.metrics import PAPER_P
from acokit.experiments.store import RUN_COLUMNS

REQUIRED_COLUMNS = ["variant", "dataset", "instance", "budget", "ants", "iterations", "repetition",
                    "seed", "success", "length", "turns", "time_s", "optimum", "gap",
                    "convergence_iteration"]  # fmt: skip


def small_spec(**kw) -> ExperimentSpec:
    data = {"name": "t", "variants": ["as", "pfaco"], "datasets": ["10x10"],
            "budgets": ["5-3", "8-4"], "limit": 4, "seed": 3, "repetitions": 2}  # fmt: skip
    return ExperimentSpec.from_mapping({**data, **kw})


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    timings = ["time_s", "cpu_s", "history_cpu_s"]  # the machine's, not the results
    return df.drop(columns=timings).sort_values("task").reset_index(drop=True)


# ----------------------------------------------------------------------------- datasets


def test_builtin_datasets_follow_the_paper():
    sets = builtin_datasets()
    assert {"10x10", "15x15", "20x20", "instance1"} <= set(sets)
    for n in (10, 15, 20):
        ds = load_dataset(f"{n}x{n}")
        assert len(ds) == 100
        maps = sorted({i.map_name for i in ds.instances})
        assert len(maps) == 10
        kinds = [m.split("-", 2)[2].removesuffix(".map") for m in maps]
        assert kinds[:6] == ["free", "c-trap", "l-shapes", "u-trap", "walls-with-gaps",
                             "maze-blocks"] and kinds[6:] == ["mixed"] * 4  # fmt: skip
        assert ds.instances[0].grid.free.all()  # map 0 is obstacle-free
        pairs = set()
        for inst in ds.instances:
            assert inst.grid.width == inst.grid.height == n
            assert inst.start != inst.goal
            assert inst.grid.is_free(inst.start) and inst.grid.is_free(inst.goal)
            pairs.add((inst.map_name, inst.start, inst.goal))
        assert len(pairs) == 100
        for inst in ds.instances[::9]:  # the scen optimum is the exact A* length
            opt, _ = acokit.astar(acokit.GridProblem(inst.grid, inst.start, inst.goal))
            assert inst.optimum == pytest.approx(opt, abs=1e-7)
    (inst,) = load_dataset("instance1").instances
    assert (inst.start, inst.goal, inst.grid.width, inst.grid.height) == ((0, 0), (9, 9), 10, 10)


def test_generator_is_deterministic_and_matches_shipped_files(tmp_path):
    dsmod.generate(tmp_path)
    grid_sets = {n: p for n, p in builtin_datasets().items() if not dsmod.is_tsp(p)}
    assert sorted(grid_sets) == ["10x10", "15x15", "20x20", "instance1"]  # tsplib is copied
    for name, path in grid_sets.items():
        cmp = filecmp.dircmp(path / "maps", tmp_path / name / "maps")
        assert not cmp.diff_files and not cmp.left_only and not cmp.right_only
        for scen in (path / "scen").glob("*.scen"):
            assert scen.read_text() == (tmp_path / name / "scen" / scen.name).read_text()


def test_load_movingai_sets_scen_files_and_map_directories(shared_data, tmp_path):
    mai = load_dataset(shared_data / "movingai", limit=40)
    assert len(mai) == 40 and mai.name == "movingai"
    assert len({i.id for i in mai.instances}) == 40
    bug = load_dataset(shared_data / "mpd32" / "scen" / "single_bugtrap.scen")
    assert len(bug) >= 20 and bug.instances[0].grid.width == 32
    (tmp_path / "maps").mkdir()
    for name in ("empty-8-8.map", "empty-16-16.map"):
        (tmp_path / "maps" / name).write_text((shared_data / "movingai/maps" / name).read_text())
    rand = load_dataset(tmp_path / "maps", instances_per_map=3, seed=1)
    assert len(rand) == 6
    again = load_dataset(tmp_path / "maps", instances_per_map=3, seed=1)
    assert [(i.start, i.goal) for i in rand.instances] == [
        (i.start, i.goal) for i in again.instances
    ]
    assert all(i.optimum > 0 for i in rand.instances)


# ----------------------------------------------------------------------------- specs


@pytest.mark.parametrize(
    "patch, words",
    [
        ({"colour": "red"}, ["unknown key 'colour'", "allowed keys", "variants", "budgets"]),
        (
            {"variants": ["as", "no-such-aco"]},
            ["'variants'", "unknown variant 'no-such-aco'", "known variants", "pfaco"],
        ),
        (
            {"datasets": ["nowhere-set"]},
            ["'datasets'", "unknown dataset 'nowhere-set'", "10x10", "15x15"],
        ),
        ({"budgets": ["0-10"]}, ["'budgets'", "'0-10'", ">= 1"]),
        ({"budgets": ["30"]}, ["'budgets'", "ANTS-ITERATIONS"]),
        ({"time_limit": -1}, ["'time_limit'", "> 0", "-1"]),
        ({"repetitions": 0}, ["'repetitions'", ">= 1"]),
        ({"variants": []}, ["'variants'", "non-empty"]),
    ],
)
def test_bad_specs_get_one_clear_error(patch, words):
    with pytest.raises(acokit.ConfigError) as info:
        small_spec(**patch)
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg


def test_spec_from_toml_and_cli_error(tmp_path, capsys, monkeypatch):
    good = tmp_path / "good.toml"
    good.write_text(
        'variants = ["as", {name = "pf3", base = "pfaco", params = {rho = 0.3}}]\n'
        'datasets = ["instance1"]\nbudgets = ["15-10", "30-20"]\nseed = 1\n'
    )
    spec = ExperimentSpec.from_toml(good)
    assert spec.name == "good" and [v.label for v in spec.variants] == ["as", "pf3"]
    assert spec.time_limit == 120.0 and [b.label for b in spec.budgets] == ["15-10", "30-20"]
    bad = tmp_path / "bad.toml"
    bad.write_text('variants = ["not-yet-a-variant"]\ndatasets = ["10x10"]\nbudgets = ["15-10"]\n')
    from acokit.cli import main

    monkeypatch.setattr(sys, "argv", ["acokit", "experiment", "run", str(bad), "--store",
                                      str(tmp_path / "s.sqlite")])  # fmt: skip
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("acokit: error: experiment spec key 'variants'")
    assert "unknown variant 'not-yet-a-variant'" in err[0]
    assert not (tmp_path / "s.sqlite").exists()  # refused before any run


def test_run_seed_is_stable_and_independent_of_budget_and_order():
    s = run_seed(7, "pfaco", "10x10:10x10-00-free:0", 0)
    assert s == run_seed(7, "pfaco", "10x10:10x10-00-free:0", 0)
    assert 0 <= s < 2**63
    others = {run_seed(8, "pfaco", "10x10:10x10-00-free:0", 0),
              run_seed(7, "as", "10x10:10x10-00-free:0", 0),
              run_seed(7, "pfaco", "10x10:10x10-00-free:1", 0),
              run_seed(7, "pfaco", "10x10:10x10-00-free:0", 1)}  # fmt: skip
    assert s not in others and len(others) == 4
    tasks = runner.expand(small_spec())
    by = {}
    for t in tasks:
        by.setdefault((t.variant, t.instance, t.repetition), set()).add(t.seed)
    assert all(len(v) == 1 for v in by.values())  # same stream for both budgets


def test_ablation_has_eight_compositions():
    specs = ExperimentSpec.from_mapping({"variants": ablation_variants(), "datasets": ["instance1"],
                                         "budgets": ["5-2"]}).variants  # fmt: skip
    assert len(specs) == 8 and len({v.variant.describe() for v in specs}) == 8
    by = {v.label: v.variant.names() for v in specs}
    assert "adpi" in by["pfaco"] and "psprs" in by["pfaco"] and "ltos" in by["pfaco"]
    off = by["pfaco-no-adpi-psprs-ltos"]
    assert {"uniform-init", "all-ants", "inverse-length"} <= set(off)
    assert not {"adpi", "psprs", "ltos"} & set(off)
    assert "ltos" not in by["pfaco-no-ltos"] and "inverse-length" in by["pfaco-no-ltos"]


# ----------------------------------------------------------------------------- metrics


def _synthetic() -> pd.DataFrame:
    rows = []
    rng = np.random.default_rng(0)
    for v, base in (("as", 7.0), ("pfaco", 5.0)):
        for budget, shrink in (("15-10", 0.0), ("30-20", 0.5)):
            for i in range(8):
                ok = not (v == "as" and budget == "15-10" and i == 0)
                length = base - shrink + 0.1 * i + rng.random() * 0.01
                rows.append({"variant": v, "dataset": "d", "instance": f"i{i}", "budget": budget,
                             "success": ok, "length": length if ok else math.inf, "turns": i,
                             "time_s": 0.1 + 0.01 * i, "optimum": 4.0,
                             "gap": length / 4 - 1 if ok else math.nan,
                             "convergence_iteration": 2})  # fmt: skip
    return pd.DataFrame(rows)


def test_table1_metrics_follow_the_paper():
    runs = _synthetic()
    ref = pd.DataFrame({"dataset": ["d"] * 8, "instance": [f"i{i}" for i in range(8)],
                        "map": ["m"] * 8, "optimum": [4.0 + i for i in range(8)],
                        "turns": [1] * 8, "time_s": [1e-4] * 8})  # fmt: skip
    t = summarize(runs, ref, paper=True).set_index("config")
    assert list(t.index) == ["A*", "AS-15-10", "PFACO-15-10", "AS-30-20", "PFACO-30-20"]
    as1 = runs[(runs.variant == "as") & (runs.budget == "15-10")]
    ok = as1[as1.success]
    assert t.loc["AS-15-10", "AveragePath"] == pytest.approx(ok.length.mean())  # failures excluded
    assert t.loc["AS-15-10", "SuccessRate(%)"] == pytest.approx(87.5)
    assert t.loc["AS-15-10", "Time(s)"] == pytest.approx(as1.time_s.mean())  # failures included
    assert t.loc["AS-15-10", "SD-P"] == pytest.approx(ok.length.std(ddof=1))
    assert t.loc["AS-15-10", "SD-T"] == pytest.approx(as1.time_s.std(ddof=1))
    ap1, ap2 = t.loc["AS-15-10", "AveragePath"], t.loc["AS-30-20", "AveragePath"]
    assert t.loc["AS-30-20", "PathImprove(%)"] == pytest.approx(100 * (ap1 - ap2) / ap1)
    assert math.isnan(t.loc["AS-15-10", "PathImprove(%)"])
    best = runs[(runs.variant == "pfaco") & (runs.budget == "30-20")].length
    assert math.isnan(t.loc["PFACO-30-20", PAPER_P])  # the best configuration
    p = mannwhitneyu(ok.length, best, alternative="two-sided").pvalue
    assert t.loc["AS-15-10", PAPER_P] == pytest.approx(p)
    assert t.loc["A*", "AveragePath"] == pytest.approx(7.5)
    assert t.loc["A*", PAPER_P] == pytest.approx(
        mannwhitneyu(ref.optimum, best, alternative="two-sided").pvalue
    )
    assert t.loc["AS-15-10", "ConvIter"] == 3.0
    md = render(summarize(runs, ref), "markdown")
    assert "| PFACO-30-20 | **" in md  # best AveragePath in bold
    tex = render(summarize(runs, ref), "latex")
    assert r"\textbf{" in tex and r"\begin{tabular}" in tex and r"\%" in tex
    csv = render(summarize(runs, ref, paper=True), "csv")
    back = pd.read_csv(__import__("io").StringIO(csv))
    assert len(back) == 5 and PAPER_P in back.columns and "**" not in csv
    assert "p (Wilcoxon, Holm)" in back.columns and "note" in back.columns


def test_pvalues_above_alpha_are_bold():
    runs = _synthetic()
    t = summarize(runs, paper=True)
    md = render(t, "markdown")
    for _, row in t.iterrows():
        p = row[PAPER_P]
        if not math.isnan(p) and p > 0.05:
            assert f"**{p:.3f}**" in md


def test_repetition_layout():
    t = summarize_repetitions(_synthetic()).set_index("config")
    pf = _synthetic().query("variant == 'pfaco' and budget == '30-20'").length
    assert t.loc["PFACO-30-20", "Best"] == pytest.approx(pf.min())
    assert t.loc["PFACO-30-20", "Mean"] == pytest.approx(pf.mean())
    assert "Std." in render(summarize_repetitions(_synthetic()), "markdown")


# ----------------------------------------------------------------------------- runs and store


@pytest.fixture(scope="module")
def reference_runs():
    """An uninterrupted in-process sweep of small_spec()."""
    return run_experiment(small_spec(), workers=1)


def test_runs_dataframe(reference_runs):
    df = reference_runs
    assert list(df.columns) == list(RUN_COLUMNS)
    assert set(REQUIRED_COLUMNS) <= set(df.columns)
    assert len(df) == 2 * 4 * 2 * 2 and df["task"].tolist() == list(range(len(df)))
    assert df["success"].all()
    assert (df["length"] >= df["optimum"] - 1e-9).all()
    assert np.allclose(df["gap"], df["length"] / df["optimum"] - 1)
    assert set(df["budget"]) == {"5-3", "8-4"} and set(df["ants"]) == {5, 8}
    row = df.iloc[5]
    inst = {i.id: i for i in load_dataset("10x10", limit=4).instances}[row["instance"]]
    again = acokit.solve(inst.grid, inst.start, inst.goal, variant=row["variant"],
                         ants=int(row["ants"]), iterations=int(row["iterations"]),
                         seed=int(row["seed"]))  # fmt: skip
    assert again.length == row["length"] and again.path == row["path"]


def test_process_pool_and_store_give_identical_results(reference_runs, tmp_path):
    store = tmp_path / "r.sqlite"
    df = run_experiment(small_spec(), store=store, workers=2)
    pd.testing.assert_frame_equal(comparable(df), comparable(reference_runs))
    con = sqlite3.connect(store)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()
    new = []
    again = run_experiment(small_spec(), store=store, workers=2, on_result=new.append)
    assert new == [] and len(again) == len(df)  # everything was done: nothing rerun
    with Store.read(store) as s:
        assert len(s.references()) == 4


def test_real_local_dask_cluster_gives_identical_results(reference_runs):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:  # fmt: skip
        with distributed.Client(cluster) as client:
            df = run_experiment(small_spec(), client=client)
    pd.testing.assert_frame_equal(comparable(df), comparable(reference_runs))


def test_store_of_another_spec_or_version_is_refused(tmp_path, monkeypatch):
    store = tmp_path / "s.sqlite"
    spec = small_spec(variants=["pfaco"], budgets=["4-2"], limit=2, repetitions=1)
    run_experiment(spec, store=store, workers=1)
    with pytest.raises(StoreError, match="another experiment spec"):
        run_experiment(small_spec(variants=["pfaco"], budgets=["4-3"], limit=2, repetitions=1),
                       store=store, workers=1)  # fmt: skip
    monkeypatch.setattr(runner, "acokit_version", lambda: "99.0")
    with pytest.raises(StoreError, match="made by acokit .* this is acokit 99.0"):
        run_experiment(spec, store=store, workers=1)
    (tmp_path / "junk.sqlite").write_text("not a database at all" * 100)
    with pytest.raises(StoreError):
        Store.read(tmp_path / "junk.sqlite").frame()


def test_time_limit_is_enforced():
    spec = small_spec(variants=["as"], budgets=["30-400"], limit=1, repetitions=1,
                      time_limit=0.001)  # fmt: skip
    df = run_experiment(spec, workers=1)
    assert df["timed_out"].all() and (df["iterations_run"] < 400).all()
    assert (df["time_s"] < 2.0).all()


def test_cli_table_formats(reference_runs, tmp_path, capsys, monkeypatch):
    store = tmp_path / "t.sqlite"
    run_experiment(small_spec(), store=store, workers=1)
    from acokit.cli import main

    out = {}
    for fmt in ("markdown", "latex", "csv"):
        monkeypatch.setattr(sys, "argv", ["acokit", "experiment", "table", str(store),
                                          "--format", fmt])  # fmt: skip
        main()
        out[fmt] = capsys.readouterr().out
    assert out["markdown"].startswith("| 10x10 | AveragePath |") and "| A* |" in out["markdown"]
    assert r"\textbf" in out["latex"]
    assert out["csv"].splitlines()[0].startswith("dataset,config,variant,budget,runs,AveragePath")


_CLI = "from acokit.cli import main; import sys; sys.argv = ['acokit', *sys.argv[1:]]; main()"


def _count(store) -> int:
    try:
        con = sqlite3.connect(store, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_kill_9_mid_sweep_then_resume_equals_uninterrupted(tmp_path):
    import os
    import signal
    import subprocess
    import time

    spec_file = tmp_path / "k.toml"
    # enough runs that the rest cannot finish between the tenth and the kill (runs of ~1 ms)
    spec_file.write_text(
        'variants = ["as", "pfaco"]\ndatasets = ["10x10"]\nlimit = 10\n'
        'budgets = ["10-5", "20-10"]\nrepetitions = 20\nseed = 11\n'
    )
    spec = ExperimentSpec.from_toml(spec_file)
    total = 2 * 10 * 2 * 20
    store = tmp_path / "k.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-c", _CLI, "experiment", "run", str(spec_file), "--store", str(store),
         "--workers", "1", "--quiet"],
        start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while _count(store) < 10:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the sweep did not start"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    before = _count(store)
    assert 10 <= before < total, before
    new = []
    resumed = run_experiment(spec, store=store, workers=1, on_result=new.append)
    assert len(new) == total - before and len(resumed) == total
    uninterrupted = run_experiment(spec, workers=1)
    pd.testing.assert_frame_equal(comparable(resumed), comparable(uninterrupted))


def test_ctrl_c_stops_cleanly_and_resumes(tmp_path):
    import os
    import signal
    import subprocess
    import time

    spec_file = tmp_path / "c.toml"
    # enough runs that the rest cannot finish between the fifth and the interrupt
    spec_file.write_text(
        'variants = ["pfaco"]\ndatasets = ["15x15"]\nlimit = 20\n'
        'budgets = ["10-5", "20-10"]\nrepetitions = 15\nseed = 5\n'
    )
    store = tmp_path / "c.sqlite"
    # a terminal delivers SIGINT with the default handler, whatever the test runner inherited
    code = "import signal; signal.signal(signal.SIGINT, signal.default_int_handler); " + _CLI
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "experiment", "run", str(spec_file), "--store", str(store),
         "--workers", "2"],
        start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while _count(store) < 5:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the sweep did not start"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: the whole foreground group
        err = proc.communicate(timeout=60)[1].decode()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert "acokit: interrupted" in err and "Traceback" not in err
    time.sleep(0.5)
    with pytest.raises(ProcessLookupError):  # no worker left behind
        os.killpg(proc.pid, 0)
    before = _count(store)
    assert 5 <= before < 600
    new = []
    resumed = run_experiment(ExperimentSpec.from_toml(spec_file), store=store, workers=1,
                             on_result=new.append)  # fmt: skip
    assert len(new) == 600 - before and len(resumed) == 600


def test_cli_refuses_two_executors(tmp_path, capsys, monkeypatch):
    from acokit.cli import main

    spec = tmp_path / "x.toml"
    spec.write_text('variants = ["as"]\ndatasets = ["instance1"]\nbudgets = ["2-1"]\n')
    monkeypatch.setattr(sys, "argv", ["acokit", "experiment", "run", str(spec), "--scheduler",
                                      "tcp://127.0.0.1:1", "--local-dask", "2"])  # fmt: skip
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code == 2
    assert "--scheduler or --local-dask, not both" in capsys.readouterr().err


def test_spec_paths_are_relative_to_the_spec_file(tmp_path, shared_data, monkeypatch):
    (tmp_path / "study").mkdir()
    (tmp_path / "study" / "maps").mkdir()
    src = shared_data / "movingai" / "maps" / "empty-8-8.map"
    (tmp_path / "study" / "maps" / "e.map").write_text(src.read_text())
    (tmp_path / "study" / "v.toml").write_text('base = "pfaco"\nparams = { rho = 0.3 }\n')
    spec_file = tmp_path / "study" / "s.toml"
    spec_file.write_text(
        'variants = ["v.toml", "as"]\nbudgets = ["5-2"]\n'
        'datasets = [{ name = "mine", path = "maps", instances = 2 }]\n'
    )
    monkeypatch.chdir(tmp_path)
    spec = ExperimentSpec.from_toml(spec_file)
    assert [v.label for v in spec.variants] == ["v", "as"]
    (ds,) = [d.load() for d in spec.datasets]
    assert ds.name == "mine" and len(ds) == 2


def test_the_catalogue_travels_to_a_worker_by_reference_and_a_copy_whole():
    import pickle

    catalogue = acokit.catalogue()
    assert pickle.loads(pickle.dumps(catalogue)) is catalogue
    variant = pickle.loads(pickle.dumps(catalogue.get_variant("pfaco")))
    assert variant.registry is catalogue and variant == catalogue.get_variant("pfaco")
    mine = catalogue.copy()
    back = pickle.loads(pickle.dumps(mine))
    assert back is not catalogue and set(back.plugins) == set(catalogue.plugins)
    assert back.get_variant("pfaco").registry is back


def _run_failing_at_20(task):
    """A stand-in for a run (module level: a pool worker unpickles it): fails on task 20."""
    if task.task == 20:
        raise ValueError("run 20 failed")
    return {"task": task.task, "time_s": 1e-4}


@pytest.mark.parametrize("where", ["pool", "inline"])
def test_a_failed_run_in_a_batch_keeps_the_runs_before_it(tmp_path, where):
    from acokit.experiments import table1
    from acokit.experiments.runner import _Inline, _Pool, _shared_runs, expand
    from acokit.experiments.store import Store

    tasks = expand(table1(limit=2))[:40]
    db = Store.open(tmp_path / "s.sqlite", "h", "v", "{}")
    # one pool worker: batches finish in order; inline: the error is the run's own, not a wrapper
    pool = _Pool(1, _run_failing_at_20) if where == "pool" else _Inline(_run_failing_at_20)
    got = []
    try:
        with pytest.raises(ValueError, match="run 20 failed"):
            for rows in _shared_runs(db, tasks, pool):
                got.extend(row["task"] for row in rows)
    finally:
        pool.close()
        db.close()
    # every run finished before the failure arrives (the later batch may have finished too)
    assert got[:20] == list(range(20)) and 20 not in got


def test_fast_runs_travel_to_pool_workers_in_batches(tmp_path):
    from acokit.experiments import table1
    from acokit.experiments.runner import _Pool, _shared_runs, expand
    from acokit.experiments.store import Store

    tasks = expand(table1(limit=2))[:60]
    db = Store.open(tmp_path / "s.sqlite", "h", "v", "{}")
    pool = _Pool(2, _run_failing_at_20)
    sizes = []
    submit = pool.submit_batch
    pool.submit_batch = lambda batch: (sizes.append(len(batch)), submit(batch))[1]
    try:
        got = sorted(row["task"] for rows in _shared_runs(db, tasks[21:], pool) for row in rows)
    finally:
        pool.close()
        db.close()
    assert got == list(range(21, 60))
    assert sizes[0] == 1 and max(sizes) == pool.max_batch
