"""Critical differences (Nemenyi, Bonferroni-Dunn) of the CD diagram: q values against
Demsar's published table, CDs and mean ranks against autorank and scikit-posthocs on the same
data, a planted effect that must clear the CD, A/A nulls that must not, and the figure."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli

from acokit.errors import ConfigError
from acokit.experiments import ranks, stats
from acokit.figures import comparison

# Demsar (JMLR 2006) Table 5, k = 2..10: (a) Nemenyi, (b) Bonferroni-Dunn
DEMSAR_NEMENYI = {
    0.05: [1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164],
    0.10: [1.645, 2.052, 2.291, 2.459, 2.589, 2.693, 2.780, 2.855, 2.920],
}
DEMSAR_DUNN = {
    0.05: [1.960, 2.241, 2.394, 2.498, 2.576, 2.638, 2.690, 2.724, 2.773],
    0.10: [1.645, 1.960, 2.128, 2.241, 2.326, 2.394, 2.450, 2.498, 2.539],
}


@pytest.mark.parametrize("alpha", [0.05, 0.10])
def test_q_alpha_against_demsars_table_5(alpha):
    for k, published in zip(range(2, 11), DEMSAR_NEMENYI[alpha], strict=True):
        # the table is rounded from other quadratures: 2.3437 printed 2.343, 2.9483 2.949
        assert ranks.q_alpha(k, alpha, "nemenyi") == pytest.approx(published, abs=1e-3)
    for k, published in zip(range(2, 11), DEMSAR_DUNN[alpha], strict=True):
        q = ranks.q_alpha(k, alpha, "bonferroni-dunn")
        if (alpha, k) == (0.05, 9):
            # Table 5b prints 2.724, a misprint: z(1 - 0.05 / 16) = 2.7344 (its own alpha = 0.10
            # row is z(1 - 0.10 / 16) = 2.498 at k = 9, as computed)
            assert published == 2.724 and q == pytest.approx(2.7344, abs=1e-4)
            continue
        assert q == pytest.approx(published, abs=1e-3)


def test_the_issues_critical_differences():
    # the 8-variant ablation and Table I's 12 configurations, 100 instances each
    assert ranks.critical_difference(8, 100) == pytest.approx(1.050, abs=5e-4)
    assert ranks.critical_difference(12, 100) == pytest.approx(1.666, abs=5e-4)
    # Demsar's worked example: 4 classifiers on 14 data sets, Nemenyi's CD = 1.25
    assert ranks.critical_difference(4, 14) == pytest.approx(1.25, abs=5e-3)
    with pytest.raises(ConfigError, match="k >= 2"):
        ranks.q_alpha(1)
    with pytest.raises(ConfigError, match="one of holm, nemenyi, bonferroni-dunn"):
        ranks.q_alpha(3, 0.05, "tukey")


def lengths(n: int, shifts: list[float], seed: int, noise: float = 1.0,
            rounded: bool = True) -> pd.DataFrame:  # fmt: skip
    """(instances x configurations): a per-instance base length (instances differ far more
    than configurations, as grid paths do) plus noise plus each configuration's shift."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(10, 30, n)[:, None]
    m = base + rng.normal(0, noise, (n, len(shifts))) + np.asarray(shifts)
    m = np.round(m) if rounded else m  # rounded: ties, as discrete path lengths give
    return pd.DataFrame(m, columns=[f"c{j}" for j in range(len(shifts))])


@pytest.mark.parametrize("seed", [4, 5])
def test_ranks_and_cd_agree_with_autorank(seed):
    from autorank import autorank

    m = lengths(40, [0, 0.3, 0.6, 1.0, 1.5, 2.0], seed)
    ours = ranks.rank_test(m, "nemenyi", 0.05)
    theirs = autorank(m, alpha=0.05, order="ascending", force_mode="nonparametric")
    assert (theirs.omnibus, theirs.posthoc) == ("friedman", "nemenyi")
    pd.testing.assert_series_equal(ours.ranks, theirs.rankdf["meanrank"].loc[m.columns],
                                   check_names=False)  # fmt: skip
    # autorank takes q from statsmodels' qsturng, an interpolated table: agreement to 1e-4
    assert ours.cd == pytest.approx(theirs.cd, rel=1e-4)
    assert stats.mean_ranks(m).equals(ours.ranks)


def test_nemenyi_verdicts_agree_with_scikit_posthocs():
    import scikit_posthocs as sp

    for seed in range(3):
        m = lengths(40, [0, 0.3, 0.6, 1.0, 1.5, 2.0], seed)
        ours = ranks.rank_test(m, "nemenyi", 0.05)
        p = sp.posthoc_nemenyi_friedman(m.to_numpy()).to_numpy()
        r = ours.ranks.to_numpy()
        gap = np.abs(r[:, None] - r[None, :])
        clear = np.abs(gap - ours.cd) > 0.02  # away from the boundary, where quadratures differ
        assert np.array_equal((p < 0.05)[clear], ours.different.to_numpy()[clear])


def test_a_planted_better_configuration_clears_the_cd():
    # c0 is 6 shorter on every instance; the other five are one algorithm (their A/A rate is
    # the next test's), so c0 must clear the CD in every experiment, not by luck in one
    for seed in range(10):
        m = lengths(60, [-6, 0, 0, 0, 0, 0], seed)
        nem = ranks.rank_test(m, "nemenyi")
        assert nem.ranks["c0"] == 1.0
        assert nem.ranks.drop("c0").min() - 1.0 > nem.cd  # separated by more than CD
        assert nem.different.loc["c0"].drop("c0").all()
        bd = ranks.rank_test(m, "bonferroni-dunn")  # control: the best mean rank
        assert bd.control == "c0" and bd.different.loc["c0"].drop("c0").all()
        assert bd.cd < nem.cd  # k - 1 comparisons, not k (k - 1) / 2
    # against another control, only its row and column are tested
    bd = ranks.rank_test(m, "bonferroni-dunn", control="c3")
    assert bd.different.loc["c3", "c0"] and bd.different.loc["c0", "c3"]
    assert not bd.different.drop(index="c3", columns="c3").to_numpy().any()


def test_a_a_nulls_stay_within_the_cd():
    # literally identical configurations: every rank is (k + 1) / 2
    m = lengths(30, [0, 0, 0, 0], seed=2)
    same = pd.DataFrame({c: m["c0"] for c in "abcd"})
    t = ranks.rank_test(same)
    assert (t.ranks == 2.5).all() and not t.different.to_numpy().any()
    # the same algorithm four times (independent runs): the family-wise rate of any pair
    # flagged stays near alpha over 400 A/A experiments (2.5 standard errors above 0.05)
    cd = {m: ranks.critical_difference(5, 30, 0.05, m) for m in ranks.CD_METHODS[1:]}
    flagged = {m: 0 for m in cd}
    sims = 400
    for seed in range(sims):
        r = stats.mean_ranks(lengths(30, [0] * 5, 100 + seed, rounded=False)).to_numpy()
        flagged["nemenyi"] += bool(r.max() - r.min() >= cd["nemenyi"])
        flagged["bonferroni-dunn"] += bool(np.abs(r[1:] - r[0]).max() >= cd["bonferroni-dunn"])
    for method, count in flagged.items():
        assert count / sims <= 0.05 + 2.5 * math.sqrt(0.05 * 0.95 / sims), method
    assert flagged["nemenyi"] > 0  # not a test that can never reject


def runs_frame(m: pd.DataFrame) -> pd.DataFrame:
    """A runs table (one run per configuration and instance) with these lengths."""
    return pd.DataFrame([{"variant": c, "dataset": "d", "instance": f"i{i:03d}",
                          "budget": "5-3", "repetition": 0, "length": float(v)}
                         for c in m.columns for i, v in enumerate(m[c])])  # fmt: skip


def _texts(fig) -> set[str]:
    return {t.get_text() for ax in fig.axes for t in ax.texts}


def test_nemenyi_figure_draws_the_cd_bar_and_the_groups():
    m = lengths(60, [-3, 0, 0.1, 0.2, 2.5], seed=3)
    fig = comparison.cd_figure(runs_frame(m), method="nemenyi")
    test = ranks.rank_test(m, "nemenyi")
    ax = fig.axes[0]
    assert f"CD = {test.cd:.3f}" in _texts(fig)
    bar = next(a for a in ax.get_children() if a.get_gid() == "cd-bar")
    assert np.ptp(bar.get_xdata()) == pytest.approx(test.cd)
    assert ax.get_xlim() == (1, 5)
    # one group bar: c1, c2, c3 (ranks within CD); c0 and c4 alone
    bars = [ln for ln in ax.get_lines() if ln.get_gid() == "group"]
    spans = sorted(tuple(sorted(ln.get_xdata())) for ln in bars)
    r = test.ranks
    assert spans == [tuple(sorted(r[["c1", "c2", "c3"]]))]
    for name, rank in r.items():
        assert f"{name}-5-3 ({rank:.2f})" in _texts(fig) or f"({rank:.2f}) {name}-5-3" in \
            _texts(fig)  # fmt: skip


def test_bonferroni_dunn_figure_draws_the_control_interval():
    m = lengths(60, [-3, 0, 0.1, 0.2, 2.5], seed=3)
    fig = comparison.cd_figure(runs_frame(m), method="bonferroni-dunn", control="c2")
    test = ranks.rank_test(m.set_axis([f"{c}-5-3" for c in m.columns], axis=1),
                                 "bonferroni-dunn", control="c2-5-3")  # fmt: skip
    ax = fig.axes[0]
    band = next(ln for ln in ax.get_lines() if ln.get_gid() == "control-interval")
    rc = test.ranks["c2-5-3"]
    assert list(band.get_xdata()) == pytest.approx([max(1, rc - test.cd), min(5, rc + test.cd)])
    assert f"CD = {test.cd:.3f}" in _texts(fig)
    bold = [t.get_text() for t in ax.texts if t.get_fontweight() == "bold"]
    assert len(bold) == 1 and "c2-5-3" in bold[0]
    assert "c2-5-3" in fig._suptitle.get_text()
    with pytest.raises(ConfigError, match="no configuration 'nope'; configurations: c0-5-3"):
        comparison.cd_figure(runs_frame(m), method="bonferroni-dunn", control="nope")
    # the label in any case, variant-budget, or the variant when it ran one budget
    two = pd.concat([runs_frame(m), runs_frame(m + 1).assign(budget="9-9")])
    for name in ("C2-5-3", "c2-5-3"):
        fig = comparison.cd_figure(two, method="bonferroni-dunn", control=name)
        assert "control c2-5-3 +/- CD" in fig._suptitle.get_text()
    with pytest.raises(ConfigError, match="control 'c2' is c2-5-3 or c2-9-9: name one"):
        comparison.cd_figure(two, method="bonferroni-dunn", control="c2")
    with pytest.raises(ConfigError, match="a control is for --method bonferroni-dunn"):
        comparison.cd_figure(runs_frame(m), method="nemenyi", control="c2")


def test_cli_plot_cd_methods(tmp_path, monkeypatch, capsys):
    csv = tmp_path / "runs.csv"
    runs_frame(lengths(30, [-3, 0, 0, 1], seed=6)).to_csv(csv, index=False)
    for method in ("holm", "nemenyi", "bonferroni-dunn"):
        png = tmp_path / f"{method}.png"
        code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", csv, "--method", method,
                               "-o", png, "-q")  # fmt: skip
        assert code == 0, err
        assert png.read_bytes()[:4] == b"\x89PNG"
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", csv, "--method", "bonferroni-dunn",
                           "--control", "c3", "--alpha", "0.1", "-o", tmp_path / "c.png",
                           "-q")  # fmt: skip
    assert code == 0, err
    for args, words in ((["--control", "c3"], "only with --method bonferroni-dunn"),
                        (["--method", "bonferroni-dunn", "--control", "x"], "no configuration"),
                        (["--method", "tukey"], "'tukey' is not one of")):  # fmt: skip
        code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", csv, *args, "-o",
                               tmp_path / "x.png")  # fmt: skip
        assert code == 2 and words in err, err
