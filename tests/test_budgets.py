"""Fair budgets: runs limited in CPU seconds, evaluations (walks) and ant-steps beside ants x
iterations, in the engine (every executor and the tuner get them) and in experiment specs;
the store records CPU time and evaluations per run and per iteration (old stores still open);
common random numbers give variants the same seeds, and the paired tests then pair runs."""

from __future__ import annotations

import math
import sqlite3
import threading
import time

import numpy as np
import pandas as pd
import pytest

import acokit
from acokit.errors import ConfigError
from acokit.experiments import ExperimentSpec, load_results, run_experiment, stats, summarize
from acokit.experiments.budgets import CPU_BUDGET_ITERATIONS, Budget
from acokit.experiments.metrics import PAIRED_P, common_random_numbers
from acokit.experiments.rendering import render
from acokit.experiments.spec import run_seed
from acokit.experiments.store import ADDED_COLUMNS, RUN_COLUMNS, Store

GRID = acokit.Grid.from_ascii("""
..........
..@@@@@@..
........@.
.@@@@@..@.
.@......@.
.@.@@@@.@.
.@......@.
.@@@@@@@@.
..........
..........
""")
START, GOAL = (0, 0), (9, 9)


def _solve(**kw):
    kw = {"variant": "pfaco", "ants": 10, "iterations": 200, "seed": 4, **kw}
    return acokit.solve(GRID, START, GOAL, **kw)


# ----------------------------------------------------------------------------- the engine


def test_an_evaluation_budget_is_the_same_run_as_its_iterations():
    r = _solve(evaluations=35)  # 10 walks per iteration: the 4th iteration reaches 35
    assert (r.iterations_run, r.evaluations, r.stopped_by) == (4, 40, "evaluations")
    assert len(r.history_best) == len(r.history_cpu_s) == 4
    assert r.history_evaluations.tolist() == [10, 20, 30, 40]
    same = _solve(iterations=4)  # bit for bit the run of 4 iterations, same seed
    assert same.length == r.length and same.path == r.path
    assert np.array_equal(same.history_best, r.history_best, equal_nan=True)
    assert same.stopped_by == "" and same.evaluations == 40


def test_an_ant_step_budget_stops_at_the_end_of_the_iteration_that_reaches_it():
    steps = []
    _solve(iterations=30, on_iteration=lambda colony, walks: steps.append(colony.steps))
    budget = steps[6] - 1  # reached during the 7th iteration
    r = _solve(ant_steps=budget)
    assert r.stopped_by == "ant_steps" and r.iterations_run == 7
    assert r.steps == steps[6] >= budget > steps[5]


def test_a_cpu_budget_stops_at_the_end_of_the_iteration_that_reaches_it():
    r = _solve(iterations=100_000, cpu_s=0.05)
    assert r.stopped_by == "cpu_s" and 1 <= r.iterations_run < 100_000
    cpu = r.history_cpu_s
    assert len(cpu) == r.iterations_run and np.all(np.diff(cpu) >= 0)
    assert cpu[-1] >= 0.05 and (len(cpu) == 1 or cpu[-2] < 0.05)
    assert r.cpu_s >= cpu[-1]
    tiny = _solve(cpu_s=1e-9)
    assert tiny.iterations_run == 1 and tiny.stopped_by == "cpu_s"


def test_iterations_stay_a_cap_and_the_first_budget_reached_ends_the_run():
    r = _solve(iterations=3, evaluations=1000, cpu_s=100.0)
    assert r.iterations_run == 3 and r.stopped_by == "" and len(r.history_best) == 3
    r = _solve(iterations=50, evaluations=20, ant_steps=10**9)
    assert r.iterations_run == 2 and r.stopped_by == "evaluations"


def test_a_run_without_budgets_records_cpu_and_evaluations():
    r = _solve(iterations=5)
    assert r.history_evaluations.tolist() == [10, 20, 30, 40, 50] and r.evaluations == 50
    assert 0 < r.cpu_s and np.all(np.isfinite(r.history_cpu_s))
    d = r.to_dict()
    assert d["evaluations"] == 50 and d["cpu_s"] == r.cpu_s


@pytest.mark.parametrize(
    "kw",
    [
        {"cpu_s": 0},
        {"cpu_s": -1.0},
        {"cpu_s": math.inf},
        {"cpu_s": True},
        {"evaluations": 0},
        {"ant_steps": 2.5},
    ],
)
def test_bad_budgets_are_one_config_error(kw):
    with pytest.raises(ConfigError):
        acokit.run(acokit.GridProblem(GRID, START, GOAL), "pfaco", 5, 5, 0, **kw)


def test_cpu_time_is_the_run_thread_s_alone():
    """A thread spinning beside the run costs the process CPU, not the run: the clock is
    time.thread_time (the walk kernels are single-threaded and run in the caller's thread)."""
    _solve(iterations=2)  # compiled before the clocks start
    stop, spun = threading.Event(), []

    def spin() -> None:
        t0 = time.thread_time()
        while not stop.is_set():
            sum(range(1000))
        spun.append(time.thread_time() - t0)

    spinner = threading.Thread(target=spin)
    p0 = time.process_time()
    spinner.start()
    try:
        r = _solve(iterations=100_000, cpu_s=0.2)
    finally:
        stop.set()
        spinner.join()
    process = time.process_time() - p0
    assert spun[0] > 0.02  # the spinner did run during the run
    assert r.cpu_s < process - 0.5 * spun[0]


# ----------------------------------------------------------------------------- specs


@pytest.mark.parametrize(("value", "label", "words", "cap"), [
    ("30-20", "30-20", "30 ants x 20 iterations", 20),
    ({"ants": 30, "iterations": 20}, "30-20", "30 ants x 20 iterations", 20),
    ({"ants": 30, "cpu_s": 0.5}, "30-cpu0.5s", "30 ants, 0.5 CPU s", CPU_BUDGET_ITERATIONS),
    ({"ants": 30, "evaluations": 600}, "30-600evals", "30 ants, 600 evaluations", 20),
    ({"ants": 30, "evaluations": 601}, "30-601evals", "30 ants, 601 evaluations", 21),
    ({"ants": 15, "ant_steps": 5000}, "15-5000steps", "15 ants, 5000 ant-steps", 334),
    ({"ants": 30, "iterations": 50, "cpu_s": 0.00001}, "30-50-cpu0.00001s",
     "30 ants, 50 iterations, 1e-05 CPU s", 50),
])  # fmt: skip
def test_budget_tables_labels_and_words(value, label, words, cap):
    b = Budget.parse(value)
    assert (b.label, b.describe(), b.max_iterations) == (label, words, cap)
    assert Budget.from_label(b.label) == b


def test_the_old_budget_class_is_unchanged_for_its_own_budgets():
    b = Budget(30, 20)
    assert b == Budget.parse("30-20") == Budget.parse([30, 20]) and b.kind == "iterations"
    assert (b.ants, b.iterations, b.cpu_s, b.evaluations, b.ant_steps) == (30, 20, None, None, None)


@pytest.mark.parametrize(
    "value",
    [
        {"ants": 30},
        {"iterations": 20},
        {"ants": 30, "cpu": 1},
        {"ants": 30, "cpu_s": 0},
        {"ants": 0, "evaluations": 10},
        {"ants": 30, "evaluations": 1.5},
        {"ants": 1, "evaluations": 10**12},
    ],
)
def test_bad_budget_tables_are_refused(value):
    with pytest.raises(ConfigError, match="budgets"):
        Budget.parse(value)


def _spec(**kw) -> ExperimentSpec:
    data = {"name": "b", "variants": ["as", "pfaco"], "datasets": ["10x10"], "limit": 6,
            "budgets": ["5-3"], "seed": 1, "time_limit": 60.0}  # fmt: skip
    return ExperimentSpec.from_mapping({**data, **kw})


def test_specs_of_the_old_keys_keep_their_hash():
    """Stores made before budgets, CRN and claims were keys still belong to their specs."""
    spec = _spec()
    assert "common_random_numbers" not in spec.canonical()
    assert _spec(common_random_numbers=False).canonical() == spec.canonical()
    assert _spec(common_random_numbers=True).canonical() != spec.canonical()
    assert _spec(budgets=[{"ants": 5, "iterations": 3}]).canonical() == spec.canonical()


def test_runs_of_every_budget_kind_are_stored_with_cpu_and_evaluations(tmp_path):
    budgets = ["5-3", {"ants": 5, "evaluations": 12}, {"ants": 5, "cpu_s": 0.002},
               {"ants": 5, "ant_steps": 60}]  # fmt: skip
    store = tmp_path / "b.sqlite"
    runs = run_experiment(_spec(budgets=budgets, limit=3), store=store, workers=1)
    assert list(runs.columns) == list(RUN_COLUMNS)
    again = load_results(store)
    for col in ("cpu_s", "evaluations", "ant_steps", "history_evaluations"):
        assert again[col].tolist() == runs[col].tolist()
    by = {b: g for b, g in runs.groupby("budget")}
    assert set(by) == {"5-3", "5-12evals", "5-cpu0.002s", "5-60steps"}
    assert (by["5-12evals"]["iterations_run"] == 3).all()  # ceil(12 / 5)
    assert (by["5-12evals"]["evaluations"] == 15).all()
    for _, row in runs.iterrows():
        n = row["iterations_run"]
        assert len(row["history_best"]) == len(row["history_cpu_s"]) == n
        assert row["history_evaluations"] == [5 * (k + 1) for k in range(n)]
        assert row["cpu_s"] >= row["history_cpu_s"][-1] > 0
    cpu = by["5-cpu0.002s"]
    assert all(h[-1] >= 0.002 and (len(h) == 1 or h[-2] < 0.002) for h in cpu["history_cpu_s"])
    assert (cpu["iterations"] == CPU_BUDGET_ITERATIONS).all()  # the cap the run was given
    assert (by["5-60steps"]["ant_steps"] >= 60).all()
    table = summarize(runs)
    assert table["budget"].tolist()[:5] == ["", "5-3", "5-3", "5-12evals", "5-12evals"]
    text = render(table, "markdown")
    assert "| AS-5-cpu0.002s |" in text
    assert (
        "Budgets: 5-3 = 5 ants x 3 iterations; 5-12evals = 5 ants, 12 evaluations; "
        "5-60steps = 5 ants, 60 ant-steps; 5-cpu0.002s = 5 ants, 0.002 CPU s."
    ) in text


# ----------------------------------------------------------------------------- old stores


def _strip_added_columns(path) -> None:
    """Make a store look like one of acokit before the CPU and evaluation columns."""
    with sqlite3.connect(path) as conn:
        for col in ADDED_COLUMNS:
            conn.execute(f"ALTER TABLE runs DROP COLUMN {col}")


def test_a_store_made_before_the_new_columns_still_opens_and_resumes(tmp_path):
    store = tmp_path / "old.sqlite"
    spec = _spec(limit=2)
    first = run_experiment(spec, store=store, workers=1)
    _strip_added_columns(store)
    old = load_results(store)  # read-only: the file is not changed
    assert list(old.columns) == list(RUN_COLUMNS) and old["cpu_s"].isna().all()
    assert old["history_cpu_s"].map(len).eq(0).all()
    assert old["length"].tolist() == first["length"].tolist()
    assert not (set(ADDED_COLUMNS) & {r[1] for r in sqlite3.connect(store).execute(
        "PRAGMA table_info('runs')")})  # fmt: skip
    summarize(old)  # the tables need none of the new columns
    resumed = run_experiment(_spec(limit=3), store=tmp_path / "x.sqlite", workers=1)
    with pytest.raises(acokit.experiments.StoreError):  # another spec: refused as before
        run_experiment(_spec(limit=3), store=store, workers=1)
    both = run_experiment(spec, store=store, workers=1)  # same spec: opens, adds the columns
    assert both["length"].tolist() == first["length"].tolist()
    assert len(resumed) == 3 * 2


def test_an_old_store_resumed_gets_the_new_columns_for_its_new_runs(tmp_path):
    store = tmp_path / "old.sqlite"
    spec = _spec(limit=3)
    run_experiment(spec, store=store, workers=1)
    _strip_added_columns(store)
    with sqlite3.connect(store) as conn:  # as if interrupted: 2 runs missing
        conn.execute("DELETE FROM runs WHERE task >= 4")
    runs = run_experiment(spec, store=store, workers=1)
    assert runs["cpu_s"].isna().tolist() == [True] * 4 + [False] * 2
    with Store.read(store) as s:
        assert s.columns == tuple(RUN_COLUMNS)


# ----------------------------------------------------------------------------- common random numbers


def test_common_random_numbers_give_every_variant_the_same_seed():
    assert run_seed(5, "as", "i", 2, common=True) == run_seed(5, "pfaco", "i", 2, common=True)
    assert run_seed(5, "as", "i", 2) != run_seed(5, "pfaco", "i", 2)
    assert run_seed(5, "as", "i", 2, common=True) != run_seed(5, "as", "i", 3, common=True)


def test_an_aa_comparison_with_common_random_numbers_is_exact_ties():
    """Two labels of one composition, same seeds: the same runs, bit for bit."""
    twin = {"name": "pfaco-twin", "base": "pfaco"}
    runs = run_experiment(_spec(variants=["pfaco", twin], common_random_numbers=True,
                                repetitions=2, limit=6), workers=1)  # fmt: skip
    assert common_random_numbers(runs)
    a, b = (runs[runs["variant"] == v].reset_index(drop=True) for v in ("pfaco", "pfaco-twin"))
    for col in ("seed", "length", "path", "history_best", "history_evaluations"):
        assert a[col].tolist() == b[col].tolist()
    table = summarize(runs).set_index("config")
    assert table.loc["pfaco-twin-5-3", "pairs"] == 12  # (instance, repetition) pairs
    assert table.loc["pfaco-twin-5-3", "note"] == "n/a: all 12 differences zero"
    assert table.loc["pfaco-twin-5-3", "A12"] == 0.5
    without = run_experiment(_spec(variants=["pfaco", twin], repetitions=2, limit=6), workers=1)
    assert not common_random_numbers(without)
    assert (without["seed"].to_numpy() != runs["seed"].to_numpy()).any()


def _planted(crn: bool, delta: float, n: int = 20, reps: int = 4) -> pd.DataFrame:
    """Runs whose length is the instance's optimum, plus noise drawn from the run's seed
    (shared under CRN: the runs' common random stream), plus noise of the variant's own,
    plus ``delta`` for variant b."""
    rows = []
    for v, shift in (("a", 0.0), ("b", delta)):
        for i in range(n):
            for r in range(reps):
                seed = run_seed(7, v, f"i{i:02d}", r, common=crn)
                common = np.random.default_rng(seed).normal(0, 1.0)
                own = np.random.default_rng([seed, ord(v)]).normal(0, 0.3)
                length = 10 + i + common + own + shift
                rows.append({"variant": v, "dataset": "d", "instance": f"i{i:02d}",
                             "budget": "5-3", "repetition": r, "seed": seed, "success": True,
                             "length": length, "turns": 1, "time_s": 0.01, "optimum": 10 + i,
                             "gap": length / (10 + i) - 1, "convergence_iteration": 1})  # fmt: skip
    return pd.DataFrame(rows)


def test_common_random_numbers_sharpen_a_planted_effect():
    with_crn, without = _planted(True, 0.25), _planted(False, 0.25)
    assert common_random_numbers(with_crn) and not common_random_numbers(without)
    p = {
        k: summarize(df).set_index("config").loc["b-5-3", PAIRED_P]
        for k, df in (("crn", with_crn), ("independent", without))
    }
    assert p["crn"] < 1e-3 and p["independent"] > 0.05  # same effect, same noise


def test_common_random_numbers_keep_aa_comparisons_at_alpha():
    """A/A under CRN: the pairs are (instance, repetition); false positives stay near 5%."""
    hits = 0
    for k in range(60):
        df = _planted(True, 0.0, n=10, reps=3)
        df["length"] += np.random.default_rng(k).normal(0, 0.3, len(df))  # fresh own noise
        x = df[df.variant == "a"].set_index(
            df[df.variant == "a"].instance + "#" + df[df.variant == "a"].repetition.astype(str)
        )
        y = df[df.variant == "b"].set_index(
            df[df.variant == "b"].instance + "#" + df[df.variant == "b"].repetition.astype(str)
        )
        hits += stats.compare(x["length"], y["length"]).p < 0.05
    assert hits <= 8  # 5% of 60 is 3; binomial 99.9% bound about 9


# ----------------------------------------------------------------------------- anytime curves


def _anytime_runs() -> pd.DataFrame:
    """Two configurations: x (2 ants, 2 runs) and y (4 ants, 1 run), with per-iteration
    cumulative evaluations and CPU seconds."""
    return pd.DataFrame({
        "variant": ["x", "x", "y"], "budget": ["2-4", "2-4", "4-4"], "dataset": ["d"] * 3,
        "instance": ["i0", "i1", "i0"], "ants": [2, 2, 4], "iterations": [4] * 3,
        "iterations_run": [4, 4, 4], "optimum": [10.0, 20.0, 10.0],
        "history_best": [[math.nan, 12.0, 11.0, 10.0], [30.0, 30.0, 25.0, 25.0],
                         [10.0, 10.0, 10.0, 10.0]],
        "history_evaluations": [[2, 4, 6, 8], [2, 4, 6, 8], [4, 8, 12, 16]],
        "history_cpu_s": [[0.1, 0.2, 0.3, 0.4], [0.5, 1.0, 1.5, 2.0], [0.4, 0.8, 1.2, 1.6]],
        "evaluations": [8, 8, 16], "cpu_s": [0.41, 2.01, 1.61],
    })  # fmt: skip


def test_hitting_times_ecdf_and_ert_over_evaluations_and_cpu_by_hand():
    from acokit.experiments import anytime

    runs = _anytime_runs()
    # gaps: run 0 -, .2, .1, 0; run 1 .5, .5, .25, .25; run 2 0, 0, 0, 0
    assert anytime.hitting_times(runs, (0.1, 0.0), "evaluations").tolist() == [
        [6, 8], [math.inf, math.inf], [4, 4]]  # fmt: skip
    assert anytime.hitting_times(runs, (0.1, 0.0), "cpu").tolist() == [
        [0.3, 0.4], [math.inf, math.inf], [0.4, 0.4]]  # fmt: skip
    e = anytime.ecdf(runs, (0.1, 0.0), "evaluations").set_index(["config", "evaluations"])
    e = e["fraction"]
    assert e["x-2-4", 6.0] == 0.25 and e["x-2-4", 8.0] == 0.5 and e["x-2-4", 4.0] == 0
    assert e["y-4-4", 4.0] == 1.0
    assert max(k for _, k in e.index) == 16.0  # up to the most any run spent
    c = anytime.ecdf(runs, (0.1, 0.0), "cpu").set_index(["config", "cpu_s"])["fraction"]
    assert c["x-2-4", 0.3] == 0.25 and c["x-2-4", 2.01] == 0.5
    ert = anytime.ert(runs, (0.1, 0.3), "evaluations").set_index(["config", "target"])
    # target 0.1: run 0 hits at 6 walks, run 1 spends all its 8 and misses: (6 + 8) / 1
    assert ert.loc[("x-2-4", 0.1), "ERT"] == 14.0
    assert ert.loc[("x-2-4", 0.3), "ERT"] == (4 + 6) / 2
    ert = anytime.ert(runs, (0.1,), "cpu").set_index(["config", "target"])
    assert ert.loc[("x-2-4", 0.1), "ERT"] == pytest.approx(0.3 + 2.01)
    # over iterations a run of 4 ants is charged as one of 2: the same ERT of 1
    it = anytime.ert(runs, (0.0,)).set_index("config")["ERT"]
    ev = anytime.ert(runs, (0.0,), "evaluations").set_index("config")["ERT"]
    assert it["y-4-4"] == 1.0 and ev["y-4-4"] == 4.0


def test_anytime_curves_of_an_old_store_over_evaluations_and_cpu():
    from acokit.experiments import anytime

    old = _anytime_runs().drop(columns=["history_evaluations", "history_cpu_s", "evaluations",
                                        "cpu_s"])  # fmt: skip
    new = _anytime_runs()
    assert np.array_equal(
        anytime.hitting_times(old, (0.1,), "evaluations"),
        anytime.hitting_times(new, (0.1,), "evaluations"),
    )  # iteration x ants
    with pytest.raises(ConfigError, match="no CPU time per iteration"):
        anytime.ecdf(old, (0.1,), "cpu")
    with pytest.raises(ConfigError, match="over one of"):
        anytime.ecdf(new, (0.1,), "seconds")


def test_plot_ecdf_over_evaluations_and_cpu_from_a_store(tmp_path, monkeypatch, capsys):
    from cli_runner import run_cli

    from acokit.figures import comparison

    store = tmp_path / "e.sqlite"
    run_experiment(_spec(budgets=["5-3", {"ants": 10, "evaluations": 15}], limit=6),
                   store=store, workers=1)  # fmt: skip
    for over in ("iterations", "evaluations", "cpu"):
        out = tmp_path / f"ecdf-{over}.svg"
        code, _, err = run_cli(monkeypatch, capsys, "plot", "ecdf", store, "--over", over,
                               "-o", out, "--quiet")  # fmt: skip
        assert code == 0, err
        assert out.stat().st_size > 0
    fig = comparison.ecdf_figure(load_results(store), x="evaluations")
    text = fig.get_suptitle()
    assert "over evaluations (ant walks)" in text
    assert "5-3 = 5 ants x 3 iterations; 10-15evals = 10 ants, 15 evaluations" in text
    assert fig.axes[1].get_ylabel() == "ERT (evaluations (ant walks))"
