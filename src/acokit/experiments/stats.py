"""Paired statistics for comparing configurations that ran on the same instances.

Path lengths differ far more between instances than between algorithms, so every comparison
here is **paired by instance**: per (configuration, instance) the median over repetitions (a
failed run counts as longer than any path), then one difference per instance.

- [`compare`][acokit.experiments.stats.compare]: two-sided Wilcoxon signed-rank test of the
  per-instance differences (``scipy.stats.wilcoxon``, ``zero_method="pratt"``: instances where
  both configurations give the same length stay in the ranking, then their ranks are dropped --
  Pratt 1959; with grid paths many instances tie at the optimum, and the "wilcox" rule, which
  discards them before ranking, throws that information away), the Vargha-Delaney A12 effect
  size, and the median paired difference with a seeded percentile-bootstrap 95% CI
  (``scipy.stats.bootstrap``).
- [`holm`][acokit.experiments.stats.holm]: Holm's step-down correction over a family of
  p-values. scipy has none; statsmodels' ``multipletests`` has, but it is only an indirect
  dependency (through scikit-posthocs) and the correction is five lines; the tests check ours
  against it.
- [`friedman`][acokit.experiments.stats.friedman]: Friedman's test over k configurations x N
  instances (``scipy.stats.friedmanchisquare``) with the Iman-Davenport F correction, and mean
  ranks.
- [`posthoc`][acokit.experiments.stats.posthoc]: pairwise Wilcoxon signed-rank tests with Holm's
  correction, as aeon and Benavoli et al. (JMLR 2016) recommend: unlike Nemenyi's mean-rank
  test, whether A and B differ does not depend on which other configurations are in the table.
  scikit-posthocs' ``posthoc_wilcoxon`` computes the same (the tests check it); ours shares the
  tables' rules for failures, float-noise ties and n/a pairs. autorank was looked at too: it
  runs its own choice of tests (for non-normal data Friedman then Nemenyi) on its own data
  layout.
- [`factorial_effects`][acokit.experiments.stats.factorial_effects]: main effects and two-way
  interactions of a 2^k on/off design (the PFACO ablation) from per-instance contrasts, each
  with a bootstrap CI and a Wilcoxon p.

A test needs at least `MIN_PAIRS` paired instances (with 5 or fewer the two-sided
Wilcoxon test cannot reach p < 0.05) on the same instance set, and some non-zero difference;
otherwise the result carries a ``note`` such as ``"n/a: 3 pairs"`` and NaN numbers, never a
made-up p-value.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import attrs
import numpy as np
import numpy.typing as npt
import pandas as pd
from scipy import stats

ZERO_METHOD = "pratt"
MIN_PAIRS = 6
ALPHA = 0.05
BOOTSTRAP_RESAMPLES = 4999
#: The bootstrap CIs are seeded so that a table renders the same twice.
BOOTSTRAP_SEED = 20250101


@attrs.frozen
class Paired:
    """One paired comparison of configuration X against configuration Y.

    ``diff`` is the median over instances of ``X - Y`` (per-instance medians over
    repetitions), ``ci`` its bootstrap 95% CI; ``a12`` the probability that X gives a longer
    path than Y on an instance (ties count half); ``p`` the raw two-sided Wilcoxon p-value
    (correct a family of them with [`holm`][acokit.experiments.stats.holm]). ``note`` says why a
    test was not done.
    """

    pairs: int
    p: float = math.nan
    a12: float = math.nan
    diff: float = math.nan
    ci: tuple[float, float] = (math.nan, math.nan)
    note: str = ""


def a12(x: npt.ArrayLike, y: npt.ArrayLike) -> float:
    """Vargha-Delaney A12 = P(X > Y) + P(X = Y) / 2 over all pairs of one x and one y
    (lengths within 1e-9 are equal: the same path summed in another order).

    Args:
        x: X's values.
        y: Y's values.

    Returns:
        A12 in [0, 1]; 0.5: no difference.
    """
    xs, ys = np.asarray(x, float), np.asarray(y, float)
    if not len(xs) or not len(ys):
        return math.nan
    with np.errstate(invalid="ignore"):  # inf - inf: both failed, a tie
        d = _snap(np.nan_to_num(xs[:, None] - ys[None, :], nan=0.0, posinf=np.inf,
                                neginf=-np.inf))  # fmt: skip
    return float(((d > 0).sum() + 0.5 * (d == 0).sum()) / d.size)


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (NaN entries are not in the family, stay NaN).

    Args:
        pvalues: raw p-values.

    Returns:
        The adjusted p-values, in the same order.
    """
    p = np.asarray(pvalues, float)
    out = np.full(p.shape, math.nan)
    idx = np.flatnonzero(~np.isnan(p))
    if not len(idx):
        return out
    order = idx[np.argsort(p[idx], kind="stable")]
    m = len(order)
    adjusted = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out[order] = np.minimum(adjusted, 1.0)
    return out


def _rankable(d: np.ndarray) -> np.ndarray:
    """Differences with a failure on one side (+-inf) made finite but larger in size than
    every finite one: the signed-rank test only uses ranks of |d|, which this keeps."""
    finite = np.abs(d[np.isfinite(d)])
    big = 2.0 * (finite.max() if len(finite) else 1.0) + 1.0
    return np.where(np.isinf(d), np.sign(d) * big, d)


def differences(x: pd.Series, y: pd.Series) -> np.ndarray:
    """Per-instance ``x - y`` of two Series indexed by instance (both failed: a tie, 0)."""
    xv, yv = x.to_numpy(float), y.loc[x.index].to_numpy(float)
    both_failed = np.isinf(xv) & np.isinf(yv) & (np.sign(xv) == np.sign(yv))
    with np.errstate(invalid="ignore"):
        return _snap(np.where(both_failed, 0.0, xv - yv))


def _snap(values: np.ndarray) -> np.ndarray:
    """Round away float noise (the same sums of 1 and sqrt 2 in another order), so that
    equal lengths tie exactly: in differences, in ranks, in A12."""
    return np.round(values, 9) + 0.0  # + 0.0 turns -0.0 into 0.0


def instance_medians(lengths: pd.Series) -> pd.Series:
    """Median over repetitions per instance of a Series of run lengths indexed by instance."""
    if lengths.index.is_unique:  # one run per instance: its own median (a report asks ~400x)
        return lengths.astype(np.float64).sort_index()
    return lengths.groupby(level=0, sort=True).median()


def _same_instances(x: pd.Index, y: pd.Index) -> str:
    if set(x) == set(y):
        return ""
    shared = len(set(x) & set(y))
    return f"n/a: different instances ({shared} shared of {len(set(x))} and {len(set(y))})"


def median_with_ci(values: np.ndarray, seed: int = BOOTSTRAP_SEED) -> tuple[float, tuple]:
    """Median and its percentile-bootstrap 95% CI (``scipy.stats.bootstrap``, seeded).

    Infinite differences (a failure on one side) are bootstrapped as finite stand-ins larger
    than every finite one, and every result is the one the infinities would give: a median
    whose middle pair is a failure and a finite difference is that failure (the mean of
    -inf and 1 is -inf; a pair of opposite failures gives 0), and a CI end that the
    percentile interpolates between a stand-in and another value is infinite (the stand-in's
    sign; between two opposite stand-ins the sign of the interpolation). No result depends
    on the stand-ins' size."""
    finite = np.abs(values[np.isfinite(values)])
    limit = finite.max() if len(finite) else 0.0
    r = _rankable(values)

    def back(v: float) -> float:
        return float(np.sign(v) * math.inf) if abs(v) > limit + 1e-12 else float(v)

    if not np.isinf(values).any():  # finite differences: the plain median and bootstrap
        median = back(float(np.median(r)))
        if np.all(r == r[0]):
            return median, (median, median)
        res = stats.bootstrap((r,), np.median, n_resamples=BOOTSTRAP_RESAMPLES,
                              method="percentile", rng=seed)  # fmt: skip
        return median, (back(res.confidence_interval.low), back(res.confidence_interval.high))
    big = float(np.abs(r[np.isinf(values)][0]))  # the stand-in of every failure, +-big

    def median_of(a: np.ndarray, axis: int = -1) -> np.ndarray:
        m = np.median(a, axis=axis)
        n = a.shape[axis]
        if n % 2:  # the middle value itself
            return m
        s = np.sort(a, axis=axis)
        lo, hi = np.take(s, n // 2 - 1, axis=axis), np.take(s, n // 2, axis=axis)
        lo_in, hi_in = np.abs(lo) == big, np.abs(hi) == big
        return np.where(lo_in & ~hi_in, lo, np.where(hi_in & ~lo_in, hi, m))

    def ci_end(v: float, dist: np.ndarray) -> float:
        below, above = dist[dist <= v].max(), dist[dist >= v].min()
        if below != above:  # interpolated between two values of the distribution
            if below == -big and above == big:
                return float(np.sign(v) * math.inf)
            if below == -big:
                return -math.inf
            if above == big:
                return math.inf
        return back(v)

    median = back(float(median_of(r)))
    if np.all(r == r[0]):
        return median, (median, median)
    res = stats.bootstrap((r,), median_of, n_resamples=BOOTSTRAP_RESAMPLES,
                          method="percentile", rng=seed)  # fmt: skip
    dist = res.bootstrap_distribution
    return median, (ci_end(res.confidence_interval.low, dist),
                    ci_end(res.confidence_interval.high, dist))  # fmt: skip


def _paired(x: pd.Series, y: pd.Series) -> tuple[np.ndarray | None, int, str]:
    """Per-instance differences of two run-length Series, or why there are none."""
    mx, my = instance_medians(x), instance_medians(y)
    note = _same_instances(mx.index, my.index)
    if note:
        return None, len(set(mx.index) & set(my.index)), note
    n = len(mx)
    if n < MIN_PAIRS:
        return None, n, f"n/a: {n} pair{'s' * (n != 1)}"
    return differences(mx, my), n, ""


def _wilcoxon(d: np.ndarray) -> tuple[float, str]:
    if not np.any(d != 0):
        return math.nan, f"n/a: all {len(d)} differences zero"
    p = stats.wilcoxon(_rankable(d), zero_method=ZERO_METHOD, alternative="two-sided").pvalue
    return float(p), ""


def _runs_of(lengths: pd.Series) -> dict[str, np.ndarray]:
    """Run lengths per instance."""
    values = lengths.to_numpy(float)
    return {i: values[pos] for i, pos in lengths.groupby(level=0).indices.items()}


def pvalue(x: pd.Series, y: pd.Series) -> float:
    """The raw two-sided Wilcoxon p-value of [`compare`][acokit.experiments.stats.compare], NaN
    where it is n/a."""
    d, _, _ = _paired(x, y)
    return math.nan if d is None else _wilcoxon(d)[0]


def compare(x: pd.Series, y: pd.Series, seed: int = BOOTSTRAP_SEED) -> Paired:
    """Paired comparison of two configurations' run lengths (Series indexed by instance, one
    entry per run; failed runs ``inf``).

    Args:
        x: configuration X's run lengths, indexed by instance.
        y: configuration Y's, the same way.
        seed: the bootstrap's seed.

    Returns:
        The comparison: median difference, Wilcoxon p, A12, CI and counts.
    """
    return compare_all([(x, y)], seed)[0]


def compare_all(pairs: Sequence[tuple[pd.Series, pd.Series]],
                seed: int = BOOTSTRAP_SEED) -> list[Paired]:  # fmt: skip
    """[`compare`][acokit.experiments.stats.compare] of each pair. The bootstrap CIs, most of
    a report's time, run on every core: they are numpy work, which releases the GIL, and
    each is seeded on its own, so the results do not depend on the threads."""
    prepared = [_paired(x, y) for x, y in pairs]
    ds = [d for d, _, _ in prepared if d is not None]
    threads = min(len(ds), os.cpu_count() or 1)
    if threads > 1:
        with ThreadPoolExecutor(threads) as pool:
            cis = iter(list(pool.map(lambda d: median_with_ci(d, seed), ds)))
    else:
        cis = (median_with_ci(d, seed) for d in ds)
    out = []
    for (x, y), (d, n, note) in zip(pairs, prepared, strict=True):
        if d is None:
            out.append(Paired(pairs=n, note=note))
            continue
        if x.index.is_unique and y.index.is_unique:  # one run each: an instance's A12 is 1,
            effect = float(np.mean((d > 0) + 0.5 * (d == 0)))  # 0.5 or 0 by the difference
        else:
            xs, ys = _runs_of(x), _runs_of(y)
            effect = float(np.mean([a12(xs[i], ys[i]) for i in xs]))
        diff, ci = next(cis)
        p, note = _wilcoxon(d)
        out.append(Paired(pairs=n, p=p, a12=effect, diff=diff, ci=ci, note=note))
    return out


# --------------------------------------------------------------------------- Friedman


@attrs.frozen
class Friedman:
    """Friedman's test of k configurations over N instances, with Iman and Davenport's F
    (less conservative than the chi-square form; Demsar, JMLR 2006)."""

    configs: int
    instances: int
    chi2: float = math.nan
    p_chi2: float = math.nan
    f: float = math.nan
    df: tuple[int, int] = (0, 0)
    p: float = math.nan
    ranks: pd.Series = attrs.field(factory=lambda: pd.Series(dtype=float))
    note: str = ""


def iman_davenport(chi2: float, n: int, k: int) -> tuple[float, float]:
    """F statistic and p-value (F with k-1 and (k-1)(n-1) degrees of freedom)."""
    denom = n * (k - 1) - chi2
    if denom <= 0:  # every instance ranks the configurations the same way
        return math.inf, 0.0
    f = (n - 1) * chi2 / denom
    return float(f), float(stats.f.sf(f, k - 1, (k - 1) * (n - 1)))


def mean_ranks(matrix: pd.DataFrame) -> pd.Series:
    """Mean rank of each column over the rows (1 = shortest; ties share the mean rank)."""
    ranks = stats.rankdata(_rankable_matrix(matrix.to_numpy(float)), axis=1)
    return pd.Series(ranks.mean(axis=0), index=matrix.columns)


def _rankable_matrix(a: np.ndarray) -> np.ndarray:
    """Lengths with failures (inf) as a finite stand-in longer than every path: ranks keep."""
    a = _snap(a)
    finite = a[np.isfinite(a)]
    return np.where(np.isinf(a), 2.0 * (finite.max() if len(finite) else 1.0) + 1.0, a)


def friedman(matrix: pd.DataFrame) -> Friedman:
    """Friedman + Iman-Davenport over a (instances x configurations) matrix of per-instance
    medians; rows with a missing value make it ``n/a``.

    Args:
        matrix: ``(instances, configurations)`` per-instance medians.

    Returns:
        The test's statistics and p-values.
    """
    n, k = matrix.shape
    if k < 3:
        return Friedman(k, n, note=f"n/a: {k} configurations (Friedman needs 3)")
    if matrix.isna().any().any():
        return Friedman(k, n, note="n/a: configurations ran on different instances")
    if n < MIN_PAIRS:
        return Friedman(k, n, note=f"n/a: {n} instances")
    a = _rankable_matrix(matrix.to_numpy(float))
    ranks = mean_ranks(matrix)
    if np.all(a == a[:, :1]):
        return Friedman(k, n, ranks=ranks, note=f"n/a: all {k} configurations tie everywhere")
    chi2, p_chi2 = stats.friedmanchisquare(*a.T)
    f, p = iman_davenport(float(chi2), n, k)
    return Friedman(k, n, float(chi2), float(p_chi2), f, (k - 1, (k - 1) * (n - 1)), p, ranks)


def posthoc(matrix: pd.DataFrame) -> pd.DataFrame:
    """Holm-corrected two-sided Wilcoxon signed-rank p-values of every pair of columns of a
    (instances x configurations) matrix; symmetric, 1 on the diagonal, NaN where a pair could
    not be tested (too few instances, all ties).

    Args:
        matrix: ``(instances, configurations)`` per-instance medians.

    Returns:
        ``(configurations, configurations)`` p-values.
    """
    cols = list(matrix.columns)
    pairs = list(itertools.combinations(range(len(cols)), 2))
    raw = [pvalue(matrix.iloc[:, i].dropna(), matrix.iloc[:, j].dropna()) for i, j in pairs]
    adjusted = holm(raw)
    out = pd.DataFrame(np.eye(len(cols)), index=cols, columns=cols)
    for (i, j), p in zip(pairs, adjusted, strict=True):
        out.iat[i, j] = out.iat[j, i] = p
    return out


# --------------------------------------------------------------------------- factorial design


@attrs.frozen
class Effect:
    """A main effect or two-way interaction of a 2^k design, in path length units: the mean
    over instances of the per-instance contrast, its bootstrap 95% CI, the Wilcoxon p-value
    of the contrasts against 0 (raw; Holm-corrected by the caller), the number of instances."""

    term: str
    instances: int
    effect: float = math.nan
    ci: tuple[float, float] = (math.nan, math.nan)
    p: float = math.nan
    note: str = ""


def mean_ci(values: np.ndarray, seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """Percentile-bootstrap 95% CI of the mean, seeded."""
    if np.all(values == values[0]):
        return float(values[0]), float(values[0])
    res = stats.bootstrap((values,), np.mean, n_resamples=BOOTSTRAP_RESAMPLES,
                          method="percentile", rng=seed)  # fmt: skip
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def factorial_effects(matrix: pd.DataFrame, design: pd.DataFrame,
                      seed: int = BOOTSTRAP_SEED) -> list[Effect]:  # fmt: skip
    """Effects of a full 2^k design.

    Args:
        matrix: instances x cells, per-instance median path length of each cell (variant).
        design: cells x factors, True where the factor (component) is on.
        seed: the bootstrap's seed.

    Returns:
        Each main effect, then each two-way interaction.

    With codes s = +1 (on) / -1 (off), a term's per-instance contrast is
    ``mean(y | s_T = +1) - mean(y | s_T = -1)`` where s_T is the factor's code (main effect)
    or the product of two codes (interaction: half the change of one factor's effect when the
    other is switched on; Box, Hunter & Hunter). Negative = shorter paths with the component.
    """
    factors = list(design.columns)
    terms = [(f,) for f in factors] + list(itertools.combinations(factors, 2))
    names = [" x ".join(f.upper() for f in t) for t in terms]
    n = len(matrix)
    codes = np.where(design.loc[matrix.columns].to_numpy(bool), 1.0, -1.0)
    combos = {tuple(row) for row in codes}
    if len(combos) != 2 ** len(factors) or len(matrix.columns) != 2 ** len(factors):
        note = f"n/a: design incomplete ({len(combos)} of {2 ** len(factors)} on/off cells)"
        return [Effect(t, n, note=note) for t in names]
    if matrix.isna().any().any():
        return [Effect(t, n, note="n/a: cells ran on different instances") for t in names]
    if n < MIN_PAIRS:
        return [Effect(t, n, note=f"n/a: {n} instances") for t in names]
    y = matrix.to_numpy(float)
    if np.isinf(y).any():
        return [Effect(t, n, note="n/a: a cell failed on every repetition of an instance")
                for t in names]  # fmt: skip
    out = []
    for term, name in zip(terms, names, strict=True):
        s = np.prod([codes[:, factors.index(f)] for f in term], axis=0)
        contrast = _snap(y[:, s > 0].mean(axis=1) - y[:, s < 0].mean(axis=1))
        effect, ci = float(contrast.mean()), mean_ci(contrast, seed)
        if not np.any(contrast != 0):
            out.append(Effect(name, n, effect, ci, note=f"n/a: all {n} contrasts zero"))
            continue
        p = float(stats.wilcoxon(contrast, zero_method=ZERO_METHOD).pvalue)
        out.append(Effect(name, n, effect, ci, p))
    return out
