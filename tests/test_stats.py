"""Statistics that see real effects (issue #12): each method is checked on data with a known
answer (a planted effect it must find, A/A comparisons it must not flag), against scipy,
statsmodels, scikit-posthocs or published values, and against values computed by hand."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli
from scipy import stats as sps

from acokit.experiments import (
    PFACO,
    ablation_variants,
    anytime,
    factorial,
    friedman_summary,
    instance_matrix,
    render,
    run_experiment,
    stats,
    summarize,
)  # fmt: skip
from acokit.experiments.metrics import DIFF, PAIRED_P, PAPER_P
from acokit.experiments.reporting import report

RNG = np.random.default_rng(12)


def runs_frame(lengths: dict[str, np.ndarray], optima: np.ndarray, dataset: str = "d",
               budget: str = "30-20") -> pd.DataFrame:  # fmt: skip
    """A runs DataFrame: lengths[variant] is (instances x repetitions)."""
    rows = []
    for v, a in lengths.items():
        for i, reps in enumerate(np.atleast_2d(a.T).T):
            for r, length in enumerate(np.atleast_1d(reps)):
                ok = math.isfinite(length)
                rows.append({"variant": v, "dataset": dataset, "instance": f"i{i:03d}",
                             "budget": budget, "repetition": r, "success": ok,
                             "length": length, "turns": 1, "time_s": 0.01,
                             "optimum": optima[i], "gap": length / optima[i] - 1 if ok else
                             math.nan, "convergence_iteration": 1})  # fmt: skip
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------- hand / published


def test_a12_against_hand_computed_values():
    # x > y in 2 of 9 pairs (3 > 2, 3 > 2), equal in 2 (2 = 2 twice): (2 + 1) / 9
    assert stats.a12([1, 2, 3], [2, 2, 4]) == pytest.approx(3 / 9)
    assert stats.a12([5, 6], [1, 2]) == 1.0
    assert stats.a12([1, 2], [5, 6]) == 0.0
    assert stats.a12([3, 3], [3, 3]) == 0.5
    # failed runs (inf) count as longer than any path
    assert stats.a12([math.inf], [7.0]) == 1.0
    assert math.isnan(stats.a12([], [1.0]))


def test_paired_a12_is_the_mean_over_instances_of_a12_over_repetitions():
    idx = [f"i{k}" for k in range(6) for _ in range(2)]
    x = pd.Series([1, 2, 5, 5, 3, 4, 9, 9, 1, 1, 2, 8], index=idx, dtype=float)
    y = pd.Series([2, 2, 4, 4, 3, 4, 1, 1, 1, 1, 3, 3], index=idx, dtype=float)
    # per instance, by hand: i0 (1,2)v(2,2): none greater, 2 ties -> 1/4; i1: 1; i2 (3,4)v
    # (3,4): 4>3, ties 3=3, 4=4 -> (1 + 1)/4; i3: 1; i4: 0.5; i5 (2,8)v(3,3): 2 of 4 -> 0.5
    hand = np.mean([0.25, 1.0, 0.5, 1.0, 0.5, 0.5])
    assert stats.compare(x, y).a12 == pytest.approx(hand)


def test_paired_a12_with_one_run_per_instance_counts_wins_and_ties_by_hand():
    idx = [f"i{k}" for k in range(6)]
    x = pd.Series([1.0, 3.0, 2.0, math.inf, math.inf, 5.0], index=idx)
    y = pd.Series([1.0 + 1e-12, 4.0, math.inf, math.inf, 3.0, 2.0], index=idx)
    # x longer than y? i0 tie (within 1e-9), i1 no, i2 no (y failed), i3 tie (both failed),
    # i4 yes (x failed), i5 yes -> (0.5 + 0 + 0 + 0.5 + 1 + 1) / 6
    assert stats.compare(x, y[::-1]).a12 == pytest.approx(3 / 6)  # aligned by instance


def test_comparisons_on_threads_equal_one_comparison_at_a_time(monkeypatch):
    rng = np.random.default_rng(3)
    idx = [f"i{k}" for k in range(30)]
    base = pd.Series(rng.integers(10, 20, 30).astype(float), index=idx)
    pairs = [(base + rng.integers(-2, 3, 30), base) for _ in range(5)]
    pairs.append((base.iloc[:3], base.iloc[:3]))  # too few pairs: n/a, no bootstrap
    one_by_one = [stats.compare(x, y) for x, y in pairs]
    monkeypatch.setattr(stats.os, "cpu_count", lambda: 4)  # threads even on one core
    assert repr(stats.compare_all(pairs)) == repr(one_by_one)  # repr: nan equals nan
    assert one_by_one[-1].note.startswith("n/a") and not math.isnan(one_by_one[0].ci[0])


def test_holm_against_hand_computed_and_statsmodels():
    # sorted 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> monotone 0.06
    assert stats.holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    out = stats.holm([0.2, math.nan, 0.01])  # NaN: not in the family
    assert out[0] == pytest.approx(0.2) and math.isnan(out[1]) and out[2] == pytest.approx(0.02)
    assert stats.holm([0.6, 0.9]).max() <= 1.0
    from statsmodels.stats.multitest import multipletests

    p = RNG.uniform(0, 0.2, size=40)
    assert stats.holm(p) == pytest.approx(multipletests(p, method="holm")[1])


def test_iman_davenport_against_demsar_2006():
    # Demsar (JMLR 2006), section 3.2.2: k = 4 classifiers, N = 14 data sets, chi2_F = 9.28
    # gives F_F = 3.69 with (3, 39) degrees of freedom.
    f, p = stats.iman_davenport(9.28, 14, 4)
    assert f == pytest.approx(3.69, abs=0.005)
    assert p == pytest.approx(sps.f.sf(f, 3, 39))
    assert p < 0.05  # "the critical value of F(3, 39) for alpha = 0.05 is 2.85"
    assert sps.f.isf(0.05, 3, 39) == pytest.approx(2.85, abs=0.005)


def test_friedman_and_mean_ranks_against_scipy_and_hand_ranks():
    m = pd.DataFrame({"a": [1.0, 2.0, 1.0, 3.0, 1.0, 2.0], "b": [2.0, 1.0, 2.0, 2.0, 2.0, 1.0],
                      "c": [3.0, 3.0, 3.0, 1.0, 3.0, 3.0]})  # fmt: skip
    # ranks by hand: a 1,2,1,3,1,2 -> 10/6; b 2,1,2,2,2,1 -> 10/6; c 3,3,3,1,3,3 -> 16/6
    assert stats.mean_ranks(m).to_numpy() == pytest.approx([10 / 6, 10 / 6, 16 / 6])
    r = stats.friedman(m)
    chi2, p = sps.friedmanchisquare(m.a, m.b, m.c)
    # chi2 by hand: 12 N / (k (k+1)) * (sum R^2 - k (k+1)^2 / 4) = 3 * (52/9*... )
    ranks = np.array([10, 10, 16]) / 6
    hand = 12 * 6 / (3 * 4) * (np.sum(ranks**2) - 3 * 16 / 4)
    assert r.chi2 == pytest.approx(chi2) == pytest.approx(hand)
    assert r.p_chi2 == pytest.approx(p)
    assert r.df == (2, 10)


def test_wilcoxon_agrees_with_scipy_on_fixed_differences():
    d = np.array([1.5, -0.5, 2.0, 0.0, 3.5, 1.0, -1.0, 2.5, 0.0, 4.0])
    x = pd.Series(10 + d, index=[f"i{k}" for k in range(10)])
    y = pd.Series(np.full(10, 10.0), index=x.index)
    got = stats.compare(x, y)
    want = sps.wilcoxon(d, zero_method="pratt", alternative="two-sided")
    assert got.p == pytest.approx(want.pvalue)
    assert got.pairs == 10 and got.diff == pytest.approx(np.median(d))


def test_posthoc_agrees_with_scikit_posthocs():
    import scikit_posthocs as sp

    m = pd.DataFrame(RNG.normal(size=(30, 4)) + [0, 0.3, 0.8, 0.1], columns=list("abcd"))
    ours = stats.posthoc(m)
    theirs = sp.posthoc_wilcoxon(m.melt(var_name="g", value_name="v").assign(
        block=np.tile(np.arange(30), 4)).sort_values(["g", "block"]), val_col="v",
        group_col="g", zero_method="pratt", p_adjust="holm")  # fmt: skip
    assert ours.to_numpy() == pytest.approx(theirs.loc[list("abcd"), list("abcd")].to_numpy())


# ----------------------------------------------------------------------------- known answers


def planted(shift: float, n: int = 100, reps: int = 1, seed: int = 0):
    """100 instances of very different lengths; B is A lengthened by ``shift`` (0.01 = 1%)
    plus run noise of about 0.5%."""
    rng = np.random.default_rng(seed)
    optima = rng.uniform(10, 120, size=n)
    a = optima[:, None] * (1 + np.abs(rng.normal(0, 0.005, size=(n, reps))))
    b = optima[:, None] * (1 + shift + np.abs(rng.normal(0, 0.005, size=(n, reps))))
    return runs_frame({"a": a, "b": b}, optima)


def test_a_planted_one_percent_shift_is_found_paired_but_not_unpaired():
    runs = planted(0.01)
    t = summarize(runs, paper=True).set_index("variant")
    assert t.loc["b", PAIRED_P] < 1e-3
    assert t.loc["b", PAPER_P] > 0.05  # the paper's unpaired test does not see it
    assert t.loc["b", "A12"] > 0.9
    a, b = (runs[runs.variant == v].length.to_numpy() for v in ("a", "b"))
    lo, hi = t.loc["b", "CI low"], t.loc["b", "CI high"]
    assert lo <= np.median(b - a) <= hi and lo > 0


def test_a_a_comparisons_keep_the_false_positive_rate_after_holm():
    """200 A/A tables of 4 configurations drawn from one distribution (continuous and tied
    lengths): the share of tables with any Holm-corrected p < 0.05 stays <= 0.06."""
    flagged = 0
    for rep in range(200):
        rng = np.random.default_rng(1000 + rep)
        optima = rng.uniform(10, 60, size=20)
        lengths = {}
        for v in "abcd":
            if rep % 2:  # grid-like: optimum + a whole number of 0.586 detours, many ties
                extra = rng.poisson(1.0, size=(20, 2)) * (2 - math.sqrt(2))
            else:
                extra = rng.gamma(2.0, 0.3, size=(20, 2))
            lengths[v] = optima[:, None] + extra
        t = summarize(runs_frame(lengths, optima))
        p = t.loc[t.config != "A*", PAIRED_P].dropna()  # A* is shorter: a true difference
        flagged += bool((p < 0.05).any())
    assert flagged / 200 <= 0.06


def test_posthoc_a_a_family_wise_error_after_holm():
    flagged = 0
    for rep in range(200):
        m = pd.DataFrame(np.random.default_rng(rep).normal(size=(15, 5)))
        p = stats.posthoc(m).to_numpy()[np.triu_indices(5, 1)]
        flagged += bool((p < 0.05).any())
    assert flagged / 200 <= 0.06


def test_bootstrap_ci_is_seeded_and_reproducible():
    runs = planted(0.02, n=40, seed=3)
    one, two = summarize(runs), summarize(runs)
    assert one["CI low"].equals(two["CI low"]) and one["CI high"].equals(two["CI high"])


def test_factorial_effects_recover_planted_main_effects_and_interaction():
    """y = base + a*ADPI + b*PSPRS + d*ADPI*PSPRS + noise (0/1 codes): the main effect of
    ADPI is a + d/2, of PSPRS b + d/2, of LTOS 0; the ADPI x PSPRS interaction d/2."""
    rng = np.random.default_rng(7)
    n, a, b, d = 60, -1.0, -0.5, 0.3
    base = rng.uniform(10, 80, size=n)
    lengths = {}
    from acokit.paper import components_of

    for v in (x["name"] for x in ablation_variants()):
        on = components_of(v)
        mean = base + a * on["adpi"] + b * on["psprs"] + d * on["adpi"] * on["psprs"]
        lengths[v] = (mean + rng.normal(0, 0.2, size=n))[:, None]
    verdicts = factorial.verdicts(runs_frame(lengths, base), PFACO).set_index("term")
    expect = {"ADPI": a + d / 2, "PSPRS": b + d / 2, "LTOS": 0.0, "ADPI x PSPRS": d / 2,
              "ADPI x LTOS": 0.0, "PSPRS x LTOS": 0.0}  # fmt: skip
    # the per-instance contrast has SD 0.2 * sqrt(1/2): the mean's SE is 0.018 over 60
    for term, value in expect.items():
        row = verdicts.loc[term]
        assert row["effect"] == pytest.approx(value, abs=4 * 0.2 * math.sqrt(0.5 / n)), term
        assert row["CI low"] < row["effect"] < row["CI high"]
        assert row["CI high"] - row["CI low"] == pytest.approx(2 * 1.96 * 0.2 * math.sqrt(
            0.5 / n), rel=0.3)  # fmt: skip
    for term in ("ADPI", "PSPRS", "ADPI x PSPRS"):
        assert verdicts.loc[term, PAIRED_P] < 1e-3
    md = render(summarize(runs_frame(lengths, base)), "markdown")
    assert "pfaco-no-adpi" in md


# ----------------------------------------------------------------------------- bad input


def test_too_few_pairs_all_zero_and_different_instances_say_why():
    idx = [f"i{k}" for k in range(3)]
    x = pd.Series([1.0, 2, 3], index=idx)
    r = stats.compare(x, x + 1)
    assert r.note == "n/a: 3 pairs" and math.isnan(r.p)
    same = pd.Series(np.arange(8.0), index=[f"i{k}" for k in range(8)])
    r = stats.compare(same, same.copy())
    assert r.note == "n/a: all 8 differences zero" and math.isnan(r.p) and r.a12 == 0.5
    other = pd.Series(np.arange(8.0), index=[f"j{k}" for k in range(8)])
    r = stats.compare(same, other)
    assert r.note.startswith("n/a: different instances (0 shared") and math.isnan(r.p)
    assert stats.friedman(pd.DataFrame({"a": [1.0] * 8, "b": [2.0] * 8})).note.startswith("n/a")


def test_table_cells_say_why_never_crash():
    optima = np.array([10.0, 12.0, 15.0])
    runs = runs_frame({"a": optima[:, None] + 1, "b": optima[:, None] + 2}, optima)
    t = summarize(runs)
    md = render(t, "markdown")
    assert "n/a: 3 pairs" in md
    assert "| n/a: 2 configurations (Friedman needs 3) |" in report(runs)
    three = runs_frame({v: optima[:, None] + k for k, v in enumerate("abc")}, optima)
    assert friedman_summary(three).at[0, "note"] == "n/a: 3 instances"
    # failures on one side are longer than any path; both failed is a tie
    optima = np.arange(10.0, 18.0)
    a = optima[:, None] + 0.0
    b = optima[:, None] + 1.0
    b[0, 0] = math.inf
    a[1, 0] = b[1, 0] = math.inf
    t = summarize(runs_frame({"a": a, "b": b}, optima)).set_index("variant")
    assert t.loc["b", "A12"] == 1.0 - 0.5 / 8  # instance 1: both failed, a tie
    assert t.loc["b", PAIRED_P] < 0.05
    csv = render(summarize(runs_frame({"a": a, "b": b}, optima)), "csv")
    assert "note" in pd.read_csv(io.StringIO(csv)).columns
    tex = render(t.reset_index(), "latex")
    assert r"\begin{tabular}" in tex


def test_matrix_with_missing_instances_is_not_tested():
    optima = np.arange(10.0, 20.0)
    runs = runs_frame({"a": optima[:, None], "b": optima[:, None] + 1, "c": optima[:, None]},
                      optima)  # fmt: skip
    runs = runs[~((runs.variant == "c") & (runs.instance == "i000"))]
    assert stats.friedman(instance_matrix(runs, "d")).note.startswith("n/a: configurations")
    t = summarize(runs).set_index("variant")
    assert t.loc["c", "note"].startswith("n/a: different instances (9 shared")


# ----------------------------------------------------------------------------- anytime


def anytime_runs() -> pd.DataFrame:
    return pd.DataFrame({
        "variant": ["x", "x", "y"], "budget": ["2-4"] * 3, "dataset": ["d"] * 3,
        "instance": ["i0", "i1", "i0"], "ants": [2] * 3, "iterations": [4] * 3,
        "iterations_run": [4, 4, 4], "optimum": [10.0, 20.0, 10.0],
        "history_best": [[math.nan, 12.0, 11.0, 10.0], [30.0, 30.0, 25.0, 25.0],
                         [10.0, 10.0, 10.0, 10.0]],
    })  # fmt: skip


def test_hitting_times_ecdf_and_ert_against_hand_computed():
    runs = anytime_runs()
    # gaps: run 0 -, .2, .1, 0; run 1 .5, .5, .25, .25; run 2 0, 0, 0, 0
    t = anytime.hitting_times(runs, (0.1, 0.0))
    assert t.tolist() == [[3, 4], [math.inf, math.inf], [1, 1]]
    e = anytime.ecdf(runs, (0.1, 0.0)).set_index(["config", "iteration"])["fraction"]
    assert [e["x-2-4", i] for i in (1, 2, 3, 4)] == [0, 0, 0.25, 0.5]
    assert e["y-2-4", 1] == 1.0
    ert = anytime.ert(runs, (0.1, 0.0, 0.3)).set_index(["config", "target"])
    # target 0.1: run 0 hits at 3, run 1 spends 4 and misses: (3 + 4) / 1
    assert ert.loc[("x-2-4", 0.1), "ERT"] == 7.0
    assert ert.loc[("x-2-4", 0.3), "ERT"] == (2 + 3) / 2
    assert ert.loc[("y-2-4", 0.0), "ERT"] == 1.0
    with pytest.raises(Exception, match="target gaps"):
        anytime.ert(runs, (-0.1,))


# ----------------------------------------------------------------------------- real runs, CLI


@pytest.fixture(scope="module")
def ablation_store(tmp_path_factory):
    from acokit.experiments import ablation

    path = tmp_path_factory.mktemp("abl") / "ablation.sqlite"
    spec = ablation(datasets=["10x10"], budgets=["5-3"], limit=8, name="ablation-tiny")
    run_experiment(spec, store=path, workers=1)
    return path


def _cli(monkeypatch, capsys, *args) -> tuple[str, str]:
    code, out, err = run_cli(monkeypatch, capsys, *args)
    assert code == 0, err
    return out, err


def test_experiment_table_of_a_real_ablation(ablation_store, monkeypatch, capsys):
    out, _ = _cli(monkeypatch, capsys, "experiment", "table", ablation_store)
    assert f"| {PAIRED_P} | A12 | {DIFF} |" in out
    assert "Friedman test over all configurations" in out
    assert "| 10x10 | 5-3 | LTOS |" in out  # ablation verdicts: the store's spec is ablation
    assert PAPER_P not in out
    out, _ = _cli(monkeypatch, capsys, "experiment", "table", ablation_store, "--paper",
                  "--no-verdicts")  # fmt: skip
    assert PAPER_P in out and "LTOS |" not in out


def test_plot_cd_and_ecdf_from_a_real_store(ablation_store, tmp_path, monkeypatch, capsys):
    from matplotlib.figure import Figure

    from acokit.figures import comparison

    for kind in ("cd", "ecdf"):
        png = tmp_path / f"{kind}.png"
        _cli(monkeypatch, capsys, "plot", kind, ablation_store, "-o", png, "-q")
        assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"
    from acokit.experiments import load_results

    runs = load_results(ablation_store)
    fig = comparison.cd_figure(runs)
    assert isinstance(fig, Figure)
    ranks = stats.mean_ranks(instance_matrix(runs))
    texts = {t.get_text() for ax in fig.axes for t in ax.texts}
    shown = comparison.display_labels(runs)  # the figure names them as the paper does
    assert shown["pfaco-no-adpi-5-3"] == "PFACO w/o ADPI-5-3"
    for name, rank in ranks.items():
        name = shown[name]
        assert f"{name} ({rank:.2f})" in texts or f"({rank:.2f}) {name}" in texts
    fig = comparison.ecdf_figure(load_results(ablation_store), targets=(0.1, 0.0))
    curves = anytime.ecdf(load_results(ablation_store), (0.1, 0.0))
    line = next(ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "PFACO-5-3")
    want = curves[curves.config == "PFACO-5-3"]["fraction"].to_numpy()
    assert np.asarray(line.get_ydata(), float) == pytest.approx(want)


def test_ecdf_from_the_runs_csv_equals_the_store(ablation_store, tmp_path, monkeypatch, capsys):
    from acokit.cli.plot import read_runs as read_any
    from acokit.experiments import load_results

    csv = tmp_path / "runs.csv"
    _cli(monkeypatch, capsys, "experiment", "runs", ablation_store, "-o", csv)
    from_csv = anytime.ecdf(read_any(csv), (0.1, 0.0))
    from_store = anytime.ecdf(load_results(ablation_store), (0.1, 0.0))
    pd.testing.assert_frame_equal(from_csv, from_store)


@pytest.fixture
def runs_csv(ablation_store, tmp_path, monkeypatch, capsys):
    csv = tmp_path / "runs.csv"
    _cli(monkeypatch, capsys, "experiment", "runs", ablation_store, "-o", csv)
    return pd.read_csv(csv)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda r: r.drop(columns="history_best"), "need the runs' history_best column(s)"),
        (lambda r: r.assign(history_best="[1, oops"), "history_best must be a JSON list"),
        (lambda r: r.assign(history_best='{"a": 1}'), "history_best must be a list of numbers"),
        (lambda r: r.assign(history_best='["x"]'), "history_best must be a list of numbers"),
        (lambda r: r.assign(history_best="[]"), "no run recorded an iteration"),
        (lambda r: r.iloc[:0], "no runs"),
    ],
    ids=["no-column", "bad-json", "not-a-list", "not-numbers", "empty-histories", "no-rows"],
)
def test_plot_ecdf_of_a_malformed_runs_csv_is_one_line(runs_csv, edit, message, tmp_path,
                                                        monkeypatch, capsys):  # fmt: skip
    csv = tmp_path / "edited.csv"
    edit(runs_csv).to_csv(csv, index=False)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "ecdf", csv, "-o", tmp_path / "f.png")
    assert code == 2 and err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "f.png").exists()


def test_plot_ecdf_when_no_run_reaches_any_target_draws_empty_curves(runs_csv, tmp_path,
                                                                     monkeypatch, capsys):  # fmt: skip
    """Every history is 'no path yet' (null): every ECDF is 0 and there is no ERT to draw on a
    log axis; the figure says so instead of failing ("Data cannot be log-scaled")."""
    csv = tmp_path / "never.csv"
    nulls = runs_csv["history_best"].map(lambda h: json.dumps([None] * len(json.loads(h))))
    runs_csv.assign(history_best=nulls).to_csv(csv, index=False)
    png = tmp_path / "f.png"
    _cli(monkeypatch, capsys, "plot", "ecdf", csv, "-o", png, "-q")
    assert png.read_bytes()[:4] == b"\x89PNG"
    from acokit.cli.plot import read_runs as read_any
    from acokit.figures import comparison

    fig = comparison.ecdf_figure(read_any(csv))
    ys = [ln.get_ydata() for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()]
    assert ys and all(np.all(np.asarray(y, float) == 0) for y in ys)
    texts = {t.get_text() for ax in fig.axes for t in ax.texts}
    assert "no run reached\nany target" in texts


def test_cli_ioh_export_and_bad_input(ablation_store, tmp_path, monkeypatch, capsys):
    _cli(monkeypatch, capsys, "experiment", "ioh", ablation_store, "-o", tmp_path / "ioh")
    metas = sorted((tmp_path / "ioh").rglob("*.json"))  # tests/test_ioh.py loads them
    assert len(metas) == 8 and '"dimension": 100' in metas[0].read_text()
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", ablation_store, "-o",
                           tmp_path / "x.png", "--dataset", "nope")  # fmt: skip
    assert code == 2
    assert err.count("\n") == 1 and "no runs with dataset 'nope'; datasets: 10x10" in err


# ----------------------------------------------------------------------------- invariants

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

lengths_st = st.lists(st.floats(1, 100, allow_nan=False), min_size=1, max_size=12)


@given(lengths_st, lengths_st)
def test_a12_is_antisymmetric_and_bounded(x, y):
    a = stats.a12(x, y)
    assert 0 <= a <= 1 and a + stats.a12(y, x) == pytest.approx(1)


@given(st.lists(st.floats(0, 1, allow_nan=False), min_size=1, max_size=30))
def test_holm_is_monotone_bounded_and_never_below_raw(p):
    adj = stats.holm(p)
    assert np.all(adj >= np.asarray(p) - 1e-12) and np.all(adj <= 1)
    order = np.argsort(p, kind="stable")
    assert np.all(np.diff(adj[order]) >= -1e-12)  # the order of the raw p-values is kept


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(1, 50), st.floats(-3, 3)), min_size=6, max_size=25))
def test_swapping_the_two_sides_mirrors_the_comparison(pairs):
    idx = [f"i{k}" for k in range(len(pairs))]
    x = pd.Series([a for a, _ in pairs], index=idx)
    y = pd.Series([a + d for a, d in pairs], index=idx)
    xy, yx = stats.compare(x, y), stats.compare(y, x)
    assert xy.note == yx.note
    assert xy.a12 == pytest.approx(1 - yx.a12)
    assert xy.diff == pytest.approx(-yx.diff, abs=1e-9)
    if not xy.note:
        assert xy.p == pytest.approx(yx.p) and 0 < xy.p <= 1


def test_reproduce_table1_keeps_the_papers_column_labelled(tmp_path, monkeypatch, capsys):
    out, _ = _cli(monkeypatch, capsys, "reproduce", "table1", "--limit", "2", "--store",
                  tmp_path / "t1.sqlite", "--workers", "1", "-q")  # fmt: skip
    head = out.splitlines()[0]
    assert "| p (Mann-Whitney, paper) |" in head and f"| {PAIRED_P} |" in head
    assert "n/a: 2 pairs" in out  # two instances: nothing to pair with confidence


def test_instance_medians_of_one_run_per_instance_are_the_runs_themselves():
    import pandas as pd

    from acokit.experiments.stats import instance_medians

    runs = pd.Series([3.0, 1.0, float("inf"), 2.0], index=["i10", "i2", "i3", "i1"])
    expected = runs.groupby(level=0, sort=True).median()
    pd.testing.assert_series_equal(instance_medians(runs), expected)
    twice = pd.concat([runs, runs + 1.0])
    assert instance_medians(twice)["i10"] == 3.5
