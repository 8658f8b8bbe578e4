"""F-race, as irace races (Birattari et al. 2002; López-Ibáñez et al. 2016, Sec. 3.3-3.4).

The candidates of a race run on the same instances in the same order (and with the same run
seeds: common random numbers). After the `first_test`-th instance, and then after every
`each_test` instances, an elimination test looks at the surviving candidates' costs on the
instances all of them have:

- three or more survivors: Friedman's test; if it rejects at `alpha`, Conover's post-hoc
  comparison with the best-ranked candidate keeps those whose rank sum is within the critical
  difference of the best (Conover 1999, pp. 369-371, as irace's `aux2.friedman`);
- two survivors: a paired Wilcoxon signed-rank test at `alpha` (R's `wilcox.test`, exact below
  50 non-zero differences without ties, else the normal approximation with continuity
  correction); when one is at least as good on every instance the other goes without a test,
  as in irace's `aux_friedman`.

Elitism: a candidate that survived an earlier race (an elite) brings its costs along and is
not eliminated while the race has not yet reached every instance it had been evaluated on,
that is, before the newcomers have been evaluated on all of them. The test still runs, and
still eliminates newcomers.

One deliberate difference from irace: two survivors tied on every instance both stay (irace
drops the second one). Nothing tells them apart, and on saturated training sets (many
configurations at a 0.00% gap everywhere) the column order would otherwise decide.
"""

from __future__ import annotations

import functools

import attrs
import numpy as np
from scipy import special


def rank_rows(costs: np.ndarray) -> np.ndarray:
    """Each row's costs ranked among the row (1 = lowest), ties sharing their mean rank.
    (scipy's rankdata gives the same, with a per-call cost that dominates a race's small
    rows.)"""
    costs = np.asarray(costs, dtype=float)
    less = (costs[:, None, :] < costs[:, :, None]).sum(axis=2)
    same = (costs[:, None, :] == costs[:, :, None]).sum(axis=2)
    return less + (same + 1) / 2


def _tie_term(values: np.ndarray) -> float:
    """The sum over groups of tied values of t^3 - t (rows ranked apart if 2-D)."""
    v = np.atleast_2d(values)
    same = (v[:, None, :] == v[:, :, None]).sum(axis=2)
    return float(np.sum(same**2 - 1))  # each of a group's t entries counts t^2 - 1


def friedman(costs: np.ndarray, ranks: np.ndarray | None = None
             ) -> tuple[float, float, np.ndarray]:  # fmt: skip
    """Friedman's chi-squared over an instances x candidates matrix, with the tie correction
    (irace's and R's `friedman.test`): the statistic, its p-value and the rank sums. The
    p-value is NaN when every instance ties every candidate (nothing to rank by)."""
    n, k = costs.shape
    r = rank_rows(costs) if ranks is None else ranks
    rank_sums = r.sum(axis=0)
    denominator = n * k * (k + 1) - _tie_term(r) / (k - 1)
    if denominator <= 1e-9 * n * k * (k + 1):
        return float("nan"), float("nan"), rank_sums
    statistic = 12 * float(np.sum((rank_sums - n * (k + 1) / 2) ** 2)) / denominator
    return statistic, float(special.chdtrc(k - 1, statistic)), rank_sums


def conover_difference(costs: np.ndarray, alpha: float, ranks: np.ndarray | None = None
                       ) -> float:  # fmt: skip
    """Conover's critical difference of rank sums: two candidates whose rank sums differ by
    more are different at `alpha` (two-sided t with (n-1)(k-1) degrees of freedom)."""
    n, k = costs.shape
    r = rank_rows(costs) if ranks is None else ranks
    rank_sums = r.sum(axis=0)
    df = (n - 1) * (k - 1)
    spread = 2 * (n * float(np.sum(r**2)) - float(np.sum(rank_sums**2))) / df
    return float(special.stdtrit(df, 1 - alpha / 2)) * float(np.sqrt(max(spread, 0.0)))


@functools.lru_cache(maxsize=64)
def _signed_rank_counts(n: int) -> np.ndarray:
    """How many of the 2^n sign patterns give each signed-rank sum 0..n(n+1)/2 (exact in
    float64 up to n = 53)."""
    counts = np.zeros(n * (n + 1) // 2 + 1)
    counts[0] = 1.0
    for rank in range(1, n + 1):
        counts[rank:] = counts[rank:] + counts[:-rank].copy()
    return counts


def signed_rank_p(d: np.ndarray, alternative: str = "two-sided", zero_method: str = "wilcox",
                  correction: bool = False, exact: bool | None = None) -> float:  # fmt: skip
    """The p-value of the Wilcoxon signed-rank test of the differences `d` (H1: `d` is
    shifted above 0 for `alternative="greater"`), as scipy's `wilcoxon` computes it, without
    its per-call overhead (a race tests after every instance). `zero_method`:
    "wilcox" drops zeros, "zsplit" ranks them and splits their ranks between the signs.
    `exact` (None: below 50 differences without zeros or ties) uses the exact null
    distribution; otherwise the normal approximation with the tie correction, and with a
    continuity correction if `correction`."""
    d = np.asarray(d, dtype=float)
    has_zeros = bool(np.any(d == 0))
    if zero_method == "wilcox":
        d = d[d != 0]
    n = len(d)
    if n == 0:
        return 1.0
    _, inverse, counts = np.unique(np.abs(d), return_inverse=True, return_counts=True)
    ranks = (np.cumsum(counts) - (counts - 1) / 2)[inverse]  # mean ranks of tied |d|
    t_plus = float(ranks[d > 0].sum() + ranks[d == 0].sum() / 2)
    ties = float(np.sum(counts**3 - counts))
    if exact is None:
        exact = n < 50 and not has_zeros and ties == 0
    if exact:
        counts = _signed_rank_counts(n)
        total = 2.0**n
        t = int(round(t_plus))
        upper = float(counts[t:].sum()) / total  # P(T+ >= t)
        if alternative == "greater":
            return upper
        lower = float(counts[: t + 1].sum()) / total  # P(T+ <= t)
        return min(1.0, 2 * min(upper, lower))
    mean = n * (n + 1) / 4
    sd = np.sqrt(n * (n + 1) * (2 * n + 1) / 24 - ties / 48)
    if sd == 0:
        return 1.0
    diff = t_plus - mean
    if alternative == "greater":
        z = (diff - (0.5 if correction else 0.0)) / sd
        return float(special.ndtr(-z))
    z = (abs(diff) - (0.5 if correction else 0.0)) / sd
    return min(1.0, float(2 * special.ndtr(-z)))


def wilcoxon_p(d: np.ndarray) -> float:
    """Two-sided p-value of R's paired `wilcox.test` on the differences `d`, as irace calls it:
    zeros dropped; exact below 50 differences when there were no zeros and no ties, else the
    normal approximation with continuity correction."""
    return signed_rank_p(d, "two-sided", "wilcox", correction=True)


def pseudo_median(d: np.ndarray) -> float:
    """Hodges-Lehmann estimate: the median of the Walsh averages of the non-zero differences
    (what irace reads the direction of a significant Wilcoxon test from)."""
    d = d[d != 0]
    i, j = np.triu_indices(len(d))
    return float(np.median((d[i] + d[j]) / 2))


def eliminate(costs: np.ndarray, alpha: float) -> np.ndarray:
    """One elimination test over the candidates (columns) of `costs` (instances x candidates,
    every candidate on every instance): which are kept."""
    costs = np.asarray(costs, dtype=float)
    n, k = costs.shape
    if k == 2:
        return _two(costs, alpha)
    ranks = rank_rows(costs)
    return _friedman_keep(n, k, ranks.sum(axis=0), float(np.sum(ranks**2)), _tie_term(ranks),
                          alpha)  # fmt: skip


def _two(costs: np.ndarray, alpha: float) -> np.ndarray:
    """irace's test of two survivors: the one at least as good on every instance stays, else a
    paired Wilcoxon test, the worse one read from the pseudo-median."""
    keep = np.ones(2, dtype=bool)
    if len(costs) < 2:
        return keep
    d = costs[:, 0] - costs[:, 1]
    if np.all(d == 0):
        return keep  # tied everywhere: see the module's docstring
    if np.all(d <= 0):
        worse = 1
    elif np.all(d >= 0):
        worse = 0
    elif wilcoxon_p(d) < alpha:
        worse = 1 if pseudo_median(d) <= 0 else 0
    else:
        return keep
    keep[worse] = False
    return keep


def _friedman_keep(n: int, k: int, rank_sums: np.ndarray, sum_r2: float, ties: float,
                   alpha: float) -> np.ndarray:  # fmt: skip
    """Friedman's test from its sums (rank sums, sum of squared ranks, tie term) and, if it
    rejects at `alpha`, Conover's comparison with the best: which candidates are kept."""
    keep = np.ones(k, dtype=bool)
    denominator = n * k * (k + 1) - ties / (k - 1)
    if n < 2 or k < 2 or denominator <= 1e-9 * n * k * (k + 1):
        return keep  # every instance ties every candidate: nothing to rank by
    statistic = 12 * float(np.sum((rank_sums - n * (k + 1) / 2) ** 2)) / denominator
    if not special.chdtrc(k - 1, statistic) < alpha:
        return keep
    df = (n - 1) * (k - 1)
    spread = 2 * (n * sum_r2 - float(np.sum(rank_sums**2))) / df
    critical = float(special.stdtrit(df, 1 - alpha / 2)) * float(np.sqrt(max(spread, 0.0)))
    return rank_sums - rank_sums.min() <= critical


def tests_at(step: int, first_test: int, each_test: int) -> bool:
    """Whether the race tests after its `step`-th instance (1-based), as irace does."""
    return step >= first_test and step % each_test == 0


@attrs.define
class Race:
    """The survivors of one race, step by step. `seen[j]` is how many of the race's first
    instances candidate j had been evaluated on before the race (an elite's count; 0 for a
    newcomer): it cannot be eliminated before the race has passed them.

    The survivors' ranks are kept row by row between tests (and recomputed when someone is
    eliminated), so that a test costs little more than ranking the new instances."""

    seen: list[int]
    first_test: int = 5
    each_test: int = 1
    alpha: float = 0.05
    alive: np.ndarray = attrs.field(init=False)
    eliminated_at: list[int | None] = attrs.field(init=False)
    _cols: np.ndarray | None = attrs.field(init=False, default=None)
    _rows: int = attrs.field(init=False, default=0)
    _sums: tuple = attrs.field(init=False, default=())

    def __attrs_post_init__(self) -> None:
        self.alive = np.ones(len(self.seen), dtype=bool)
        self.eliminated_at = [None] * len(self.seen)

    def step(self, step: int, costs: np.ndarray) -> list[int]:
        """After the race's `step`-th instance: `costs` holds every candidate's costs on (at
        least) the first `step` instances; columns of eliminated ones are ignored. Returns the
        candidates eliminated now."""
        which = np.flatnonzero(self.alive)
        if len(which) < 2 or not tests_at(step, self.first_test, self.each_test):
            return []
        costs = np.asarray(costs, dtype=float)
        if len(which) == 2:
            keep = _two(costs[:step, which], self.alpha)
        else:
            keep = _friedman_keep(step, len(which), *self._fold(costs, which, step), self.alpha)
        out = [int(j) for j, kept in zip(which, keep, strict=True)
               if not kept and self.seen[j] <= step]  # fmt: skip
        for j in out:
            self.alive[j] = False
            self.eliminated_at[j] = step
        return out

    def _fold(self, costs: np.ndarray, which: np.ndarray,
              step: int) -> tuple[np.ndarray, float, float]:  # fmt: skip
        """The survivors' rank sums, sum of squared ranks and tie term over `step` rows."""
        if self._cols is None or not np.array_equal(self._cols, which) or self._rows > step:
            self._cols, self._rows = which, 0
            self._sums = (np.zeros(len(which)), 0.0, 0.0)
        if self._rows < step:
            r = rank_rows(costs[self._rows : step, which])
            rank_sums, sum_r2, ties = self._sums
            self._sums = (rank_sums + r.sum(axis=0), sum_r2 + float(np.sum(r**2)),
                          ties + _tie_term(r))  # fmt: skip
            self._rows = step
        return self._sums


def simulate(costs: np.ndarray, seen: list[int] | None = None, first_test: int = 5,
             each_test: int = 1, alpha: float = 0.05) -> Race:  # fmt: skip
    """A whole race over the instances (rows) of `costs`: the survivors and when the others
    went."""
    race = Race(list(seen) if seen is not None else [0] * costs.shape[1], first_test, each_test,
                alpha)  # fmt: skip
    for step in range(1, costs.shape[0] + 1):
        race.step(step, costs)
    return race
