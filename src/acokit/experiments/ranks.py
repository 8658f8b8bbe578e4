"""Rank tests behind the critical-difference diagrams: Nemenyi's and Bonferroni-Dunn's
critical differences (q from scipy's studentized range and normal quantiles, not a table)
and `rank_test` over a runs matrix.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import attrs
import numpy as np
import pandas as pd

from acokit.errors import ConfigError
from acokit.experiments import stats

#: The CD diagram's post-hoc tests.
CD_METHODS = ("holm", "nemenyi", "bonferroni-dunn")


def _check_method(method: str) -> str:
    if method not in CD_METHODS:
        raise ConfigError(f"CD method must be one of {', '.join(CD_METHODS)}: {method!r}")
    return method


@functools.lru_cache(maxsize=256)  # the studentized range quantile integrates numerically
def q_alpha(k: int, alpha: float = stats.ALPHA, method: str = "nemenyi") -> float:
    """Demsar's (JMLR 2006, Table 5) critical value for k configurations at level alpha.

    Nemenyi: the studentized range quantile with infinite degrees of freedom over sqrt(2);
    Bonferroni-Dunn: the two-sided normal quantile at alpha / (k - 1), the k - 1 comparisons
    with the control. Computed by scipy, so any k and alpha work, not only the table's.
    """
    from scipy import stats as sps

    method = _check_method(method)
    if method == "holm":
        raise ConfigError("Holm's pairwise tests have no critical difference")
    if not (isinstance(k, int | np.integer) and k >= 2):
        raise ConfigError(f"a critical difference needs k >= 2 configurations: {k!r}")
    if not 0 < alpha < 1:
        raise ConfigError(f"alpha must be in (0, 1): {alpha!r}")
    if method == "nemenyi":
        return float(sps.studentized_range.ppf(1 - alpha, int(k), math.inf) / math.sqrt(2))
    return float(sps.norm.ppf(1 - alpha / (2 * (int(k) - 1))))


def critical_difference(k: int, n: int, alpha: float = stats.ALPHA,
                        method: str = "nemenyi") -> float:  # fmt: skip
    """CD = q_alpha sqrt(k (k + 1) / (6 N)): two mean ranks over N instances that differ by
    at least CD differ significantly (Demsar 2006, section 3.2.2)."""
    if not n >= 1:
        raise ConfigError(f"a critical difference needs N >= 1 instances: {n!r}")
    return q_alpha(k, alpha, method) * math.sqrt(k * (k + 1) / (6 * n))


@attrs.frozen
class RankTest:
    """Nemenyi's or Bonferroni-Dunn's test of mean ranks over ``instances`` instances.

    ``different`` is True where two configurations' mean ranks differ by ``cd`` or more;
    for Bonferroni-Dunn only the control's row and column are tested (the rest False).
    """

    method: str
    alpha: float
    instances: int
    q: float
    cd: float
    ranks: pd.Series
    different: pd.DataFrame
    control: str | None = None


def _control(columns: Sequence[str], control: str,
             aliases: dict[str, set[str]] | None = None) -> str:  # fmt: skip
    """A configuration by its label (``PFACO-30-20``, any case) or an alias of it (the
    variant and budget ``pfaco-30-20``, or the variant ``pfaco`` when it ran one budget)."""
    found = {c for c in columns if c.lower() == control.lower()}
    found = found or (aliases or {}).get(control.lower(), set()) & set(columns)
    if len(found) == 1:
        return found.pop()
    if found:
        raise ConfigError(f"control {control!r} is {' or '.join(sorted(found))}: name one")
    raise ConfigError(f"no configuration {control!r}; configurations: {', '.join(columns)}")


def rank_test(matrix: pd.DataFrame, method: str = "nemenyi", alpha: float = stats.ALPHA,
              control: str | None = None,
              aliases: dict[str, set[str]] | None = None) -> RankTest:  # fmt: skip
    """Nemenyi (all pairs) or Bonferroni-Dunn (each against ``control``, by default the best
    mean rank) over an (instances x configurations) matrix of per-instance medians.
    ``aliases`` maps other names of a configuration (lower case) to its column.

    Args:
        matrix: ``(instances, configurations)`` per-instance medians.
        method: ``"nemenyi"`` or ``"bonferroni-dunn"``.
        alpha: the significance level.
        control: Bonferroni-Dunn's control configuration (default: the best mean rank).
        aliases: ``{column: {other names}}``, lower case, for ``control``.

    Returns:
        The mean ranks, the critical difference and which pairs differ.

    Raises:
        ConfigError: another ``method``, configurations not all on the same instances, or a
            ``control`` with Nemenyi's.
    """
    if _check_method(method) == "holm":
        raise ConfigError("rank_test is Nemenyi's or Bonferroni-Dunn's; Holm: stats.posthoc")
    if matrix.isna().any().any():
        raise ConfigError("a critical difference needs every configuration on the same "
                          "instances")  # fmt: skip
    n, k = matrix.shape
    ranks = stats.mean_ranks(matrix)
    q = q_alpha(k, alpha, method)
    cd = q * math.sqrt(k * (k + 1) / (6 * n))
    r = ranks.to_numpy()
    different = np.abs(r[:, None] - r[None, :]) >= cd
    if method == "bonferroni-dunn":
        columns = list(matrix.columns)
        control = _control(columns, control, aliases) if control else ranks.idxmin()
        keep = np.zeros_like(different)
        c = list(matrix.columns).index(control)
        keep[c, :] = keep[:, c] = True
        different &= keep
    elif control is not None:
        raise ConfigError("a control is for --method bonferroni-dunn")
    return RankTest(method, alpha, n, q, cd, ranks,
                    pd.DataFrame(different, index=matrix.columns, columns=matrix.columns),
                    control)  # fmt: skip
