"""Claims and their verdicts: "A beats B on dataset D in AveragePath", computed from the runs.

A [`Claim`][acokit.experiments.claims.Claim] names a configuration (``who``), a relation, a
measure and the datasets; [`verdict`][acokit.experiments.claims.verdict] tests it on a store
or a runs DataFrame and returns a [`Verdict`][acokit.experiments.claims.Verdict] whose status
is one of:

- ``confirmed``: every comparison the claim makes is significant in the claimed direction;
- ``refuted``: some comparison is significant the other way;
- ``not significant``: neither (ties, or differences the test cannot tell from chance);
- ``not testable here``: the runs cannot answer it, and ``why`` says why (a configuration or
  a measure that was not run or not recorded, too few instances, a claim with no measure).

Relations (`RELATIONS`):

- ``beats``: ``who`` does better than each configuration of ``against`` in ``measure``;
- ``best``: better than every other configuration of the dataset (all budgets: "among all
  compared algorithms"); ``fastest`` is ``best`` in ``Time(s)``, ``lowest-sd`` is ``best``
  in a spread (``SD-P`` by default, ``SD-T``);
- ``not-worse``: no other configuration (or none of ``against``) is significantly better.
  This is what "no significant disadvantage" claims; it is absence of evidence, not a test
  of equivalence, and the verdict says so;
- ``success-at-least`` / ``success-at-most``: the success rate is at least / at most
  ``value`` percent.

Tests. Location measures (``AveragePath``, ``Turning``, ``Gap(%)``, ``Time(s)``, ``CPU(s)``,
``SuccessRate(%)``) are compared as the tables do
([`acokit.experiments.stats`][acokit.experiments.stats]): two-sided Wilcoxon signed-rank of
the per-instance differences (medians over repetitions; a failed run longer than any path),
or with common random numbers of the per-(instance, repetition) differences, with the
Vargha-Delaney A12. On a dataset of a single instance (Table II) the repetitions are
independent samples: the unpaired Mann-Whitney U test, A12 over all pairs of runs. A spread
(``SD-P``, ``SD-T``, ``SD-rep``) is tested on its run-to-run part: the per-instance standard
deviation over the repetitions, paired by instance (Wilcoxon); on a single instance the
Brown-Forsythe test (``scipy.stats.levene``, median-centred) of the repetitions. With one run
per instance the paper's SD-P, the spread over the instances, is one number per
configuration and mostly the instances' own spread: not testable here. ``PathImprove(%)`` is
tested per instance: each variant's improvement from its smallest to its largest budget of a
kind. Success rates: the exact binomial test (``scipy.stats.binomtest``) against ``value``.
Holm's correction runs over the comparisons of one claim (its datasets x opponents); the
``p`` of a verdict is that of its deciding comparison (the weakest in the claimed direction,
or the strongest against it).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np
import pandas as pd
from scipy import stats as sps

from acokit.errors import ConfigError
from acokit.experiments import stats
from acokit.experiments.metrics import (
    DISPLAY,
    _budget_kind,
    _budget_size,
    _config,
    common_random_numbers,
    is_reference,
    pairing_keys,
    reference_label,
)
from acokit.experiments.rendering import FORMATS, _fmt, _small_table
from acokit.experiments.store import Store

CONFIRMED, REFUTED = "confirmed", "refuted"
NOT_SIGNIFICANT, NOT_TESTABLE = "not significant", "not testable here"
STATUSES = (CONFIRMED, REFUTED, NOT_SIGNIFICANT, NOT_TESTABLE)
RELATIONS = ("beats", "best", "fastest", "lowest-sd", "not-worse", "success-at-least",
             "success-at-most")  # fmt: skip
#: Measures a claim may name: the run column and +1 when bigger is better, -1 when smaller.
LOCATIONS = {"AveragePath": ("length", -1), "Turning": ("turns", -1), "Gap(%)": ("gap", -1),
             "Time(s)": ("time_s", -1), "CPU(s)": ("cpu_s", -1),
             "SuccessRate(%)": ("success", 1)}  # fmt: skip
#: Spreads: the column whose per-instance standard deviation over repetitions is compared.
SPREADS = {"SD-P": "length", "SD-rep": "length", "Std.": "length", "SD-T": "time_s"}
MEASURES = (*LOCATIONS, *SPREADS, "PathImprove(%)")
#: Table II's name for the mean path over the repetitions.
ALIASES = {"Mean": "AveragePath"}
CLAIM_KEYS = ("who", "relation", "measure", "against", "dataset", "budget", "value", "quote",
              "section", "untestable", "alpha")  # fmt: skip
_DEFAULT_MEASURE = {"fastest": "Time(s)", "lowest-sd": "SD-P", "success-at-least":
                    "SuccessRate(%)", "success-at-most": "SuccessRate(%)"}  # fmt: skip


@attrs.frozen
class Claim:
    """A statement about configurations that the runs can test.

    Attributes:
        who: the configuration, named as the tables name it (``PFACO-30-20``, or the
            variant's label and budget, ``pfaco-30-20``); with ``budget`` (or a store of one
            budget) the variant alone (``pfaco``). For ``PathImprove(%)``, a variant.
        relation: one of `RELATIONS`.
        measure: one of `MEASURES` (default ``AveragePath``; ``fastest`` means ``Time(s)``,
            ``lowest-sd`` ``SD-P``, the success relations ``SuccessRate(%)``).
        against: the other configurations (``beats``: required; ``best``, ``not-worse``:
            default every other configuration of the dataset). ``A*`` or ``optimum`` is the
            reference row, on either kind of dataset: A*'s paths on a grid, the published
            optimum of a TSP instance (``AveragePath``, ``Turning``, ``Time(s)``).
        dataset: one dataset, or None for every dataset of the runs.
        budget: the budget of the names without one (``who``, ``against``).
        value: the success rate in percent of the success relations.
        quote: the claim in the source's words (printed instead of a generated sentence).
        section: where the claim is made (``IV-C, Table I``).
        untestable: why the claim cannot be put as a measure at all (it is then reported
            ``not testable here`` with this reason).
        alpha: significance level.
    """

    who: str
    relation: str
    measure: str = attrs.field(
        default=attrs.Factory(
            lambda self: _DEFAULT_MEASURE.get(self.relation, "AveragePath"), takes_self=True
        )
    )
    against: tuple[str, ...] = attrs.field(default=(), converter=tuple)
    dataset: str | None = None
    budget: str | None = None
    value: float | None = None
    quote: str = ""
    section: str = ""
    untestable: str = ""
    alpha: float = stats.ALPHA

    def __attrs_post_init__(self) -> None:  # what from_mapping checks with its key names
        if self.relation not in RELATIONS:
            raise ConfigError(f"a claim's relation must be one of {', '.join(RELATIONS)}: "
                              f"{self.relation!r}")  # fmt: skip
        if self.measure not in MEASURES:
            raise ConfigError(f"a claim's measure must be one of {', '.join(MEASURES)}: "
                              f"{self.measure!r}")  # fmt: skip
        if self.relation == "beats" and not self.against:
            raise ConfigError(f"a 'beats' claim needs 'against': {self.who!r}")
        if self.relation.startswith("success") and self.value is None:
            raise ConfigError(f"a '{self.relation}' claim needs a value in percent")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], where: str = "claims") -> Claim:
        """A claim from a spec's ``[[claims]]`` table; mistakes are one ConfigError.

        Args:
            data: the claim's keys.
            where: the spec key named in messages.

        Returns:
            The claim.

        Raises:
            ConfigError: an unknown or missing key, or a value of the wrong kind.
        """
        if not isinstance(data, Mapping):
            raise ConfigError(f"experiment spec key '{where}': each claim is a table with keys "
                              f"{', '.join(CLAIM_KEYS)}: {data!r}")  # fmt: skip
        unknown = sorted(set(data) - set(CLAIM_KEYS))
        if unknown:
            raise ConfigError(
                f"experiment spec key '{where}': unknown key "
                f"{', '.join(map(repr, unknown))}; allowed: {', '.join(CLAIM_KEYS)}"
            )
        for key in ("who", "relation"):
            if not isinstance(data.get(key), str) or not data.get(key):
                raise ConfigError(f"experiment spec key '{where}': a claim needs '{key}': "
                                  f"{dict(data)!r}")  # fmt: skip
        relation = data["relation"]
        if relation not in RELATIONS:
            raise ConfigError(f"experiment spec key '{where}.relation' must be one of "
                              f"{', '.join(RELATIONS)}: {relation!r}")  # fmt: skip
        measure = data.get("measure", _DEFAULT_MEASURE.get(relation, "AveragePath"))
        measure = ALIASES.get(measure, measure)
        if measure not in MEASURES:
            raise ConfigError(f"experiment spec key '{where}.measure' must be one of "
                              f"{', '.join(MEASURES)}: {measure!r}")  # fmt: skip
        against = data.get("against", ())
        against = (against,) if isinstance(against, str) else tuple(against)
        if not all(isinstance(a, str) and a for a in against):
            raise ConfigError(f"experiment spec key '{where}.against' must be a list of "
                              f"configurations: {data.get('against')!r}")  # fmt: skip
        if relation == "beats" and not against:
            raise ConfigError(f"experiment spec key '{where}': a 'beats' claim needs 'against' "
                              f"(the configurations beaten): {dict(data)!r}")  # fmt: skip
        value = data.get("value")
        if relation.startswith("success"):
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not 0 <= value <= 100
            ):
                raise ConfigError(
                    f"experiment spec key '{where}.value': a '{relation}' claim "
                    f"needs a success rate in percent, 0 to 100: {value!r}"
                )
            if measure != "SuccessRate(%)":
                raise ConfigError(f"experiment spec key '{where}.measure': a '{relation}' "
                                  f"claim is about SuccessRate(%): {measure!r}")  # fmt: skip
        elif value is not None:
            raise ConfigError(f"experiment spec key '{where}.value' is for the success "
                              f"relations only: {value!r}")  # fmt: skip
        alpha = data.get("alpha", stats.ALPHA)
        if isinstance(alpha, bool) or not isinstance(alpha, int | float) or not 0 < alpha < 1:
            raise ConfigError(f"experiment spec key '{where}.alpha' must be a number in (0, 1): "
                              f"{alpha!r}")  # fmt: skip
        text = {k: data.get(k) for k in ("dataset", "budget", "quote", "section", "untestable")}
        for key, v in text.items():
            if v is not None and not isinstance(v, str):
                raise ConfigError(f"experiment spec key '{where}.{key}' must be a string: {v!r}")
        return cls(data["who"], relation, measure, against, text["dataset"], text["budget"],
                   None if value is None else float(value), text["quote"] or "",
                   text["section"] or "", text["untestable"] or "", float(alpha))  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        """The claim's table (keys with their default left out): `from_mapping` reads it.

        Returns:
            The keys and values.
        """
        out = {"who": self.who, "relation": self.relation, "measure": self.measure}
        for key in CLAIM_KEYS[3:]:
            value = getattr(self, key)
            if key == "against":
                value = list(value)
            if value not in (None, "", [], stats.ALPHA):
                out[key] = value
        return out

    def statement(self) -> str:
        """The claim in words: its quote, or a sentence made from its fields.

        Returns:
            One sentence.
        """
        if self.quote:
            return self.quote
        where = f"on {self.dataset}" if self.dataset else "on every dataset"
        others = ", ".join(self.against) or "every other configuration"
        if self.relation.startswith("success"):
            side = "at least" if self.relation.endswith("least") else "at most"
            return f"{self.who} succeeds in {side} {self.value:g}% of runs {where}"
        verb = {
            "beats": f"beats {others} in",
            "best": "has the best",
            "fastest": "has the best",
            "lowest-sd": "has the lowest",
            "not-worse": f"is not worse than {others} in",
        }
        return f"{self.who} {verb[self.relation]} {self.measure} {where}"


@attrs.frozen
class Verdict:
    """What the runs say about a claim.

    Attributes:
        status: one of `STATUSES`.
        p: the Holm-corrected p-value of the deciding comparison (NaN where none).
        effect: its effect size: A12, the probability that ``who`` does better than the other
            on an instance (0.5 = no difference); for spreads on one instance the ratio of
            standard deviations (who / other); for success claims the observed rate (%).
        n: the pairs (instances, or (instance, repetition) with common random numbers), or
            the runs, of the deciding comparison.
        why: the reason, in words (which comparison decided, or what is missing).
        test: the test used.
        effect_name: what ``effect`` is (``A12``, ``SD ratio``, ``rate %``).
        comparisons: every comparison of the claim (dataset, other, p, p_holm, effect, n,
            note), as a DataFrame.
    """

    status: str
    p: float = math.nan
    effect: float = math.nan
    n: int = 0
    why: str = ""
    test: str = ""
    effect_name: str = "A12"
    comparisons: pd.DataFrame = attrs.field(factory=pd.DataFrame, eq=False, repr=False)


def parse_claims(items: Any, spec: Any = None) -> tuple[Claim, ...]:
    """The ``claims`` of a spec: a list of tables; with ``spec``, every configuration and
    dataset a claim names must be one of the spec's."""
    if isinstance(items, Mapping):
        items = [items]
    if not isinstance(items, Sequence) or isinstance(items, str):
        raise ConfigError(f"experiment spec key 'claims' must be a list of tables ([[claims]]): "
                          f"{items!r}")  # fmt: skip
    claims = tuple(c if isinstance(c, Claim) else Claim.from_mapping(c) for c in items)
    if spec is not None:
        pairs = [(v.label, b.label) for v in spec.variants for b in spec.budgets]
        datasets = [d.name for d in spec.datasets]
        for k, claim in enumerate(claims):
            _check_names(claim, pairs, datasets, f"claims[{k}]")
    return claims


def _check_names(claim: Claim, pairs: list[tuple[str, str]], datasets: list[str],
                 where: str) -> None:  # fmt: skip
    if claim.dataset is not None and claim.dataset not in datasets:
        raise ConfigError(f"experiment spec key '{where}.dataset': unknown dataset "
                          f"{claim.dataset!r}; datasets: {', '.join(datasets)}")  # fmt: skip
    if claim.budget is not None and claim.budget not in {b for _, b in pairs}:
        raise ConfigError(f"experiment spec key '{where}.budget': unknown budget "
                          f"{claim.budget!r}; budgets: "
                          f"{', '.join(dict.fromkeys(b for _, b in pairs))}")  # fmt: skip
    names = _names(pairs, claim)
    for name in (claim.who, *claim.against):
        if not is_reference(name) and _resolve(names, name) is None:
            raise ConfigError(f"experiment spec key '{where}': unknown configuration {name!r}; "
                              f"configurations: {', '.join(sorted(set(names)))}")  # fmt: skip


def _names(pairs: Iterable[tuple[str, str]], claim: Claim) -> dict[str, tuple[str, str | None]]:
    """Every name a claim may give a configuration: ``PFACO-30-20``, ``pfaco-30-20`` and,
    with one budget (the claim's, or the only one), ``PFACO`` and ``pfaco``. For
    ``PathImprove(%)`` the variants (budget None)."""
    pairs = list(pairs)
    out: dict[str, tuple[str, str | None]] = {}
    budgets = list(dict.fromkeys(b for _, b in pairs))
    only = claim.budget or (budgets[0] if len(budgets) == 1 else None)
    for v, b in pairs:
        if claim.measure == "PathImprove(%)":  # a variant's, over its budgets
            out[v] = out[DISPLAY.get(v, v)] = out[_config(v, b)] = out[f"{v}-{b}"] = (v, None)
            continue
        out[_config(v, b)] = out[f"{v}-{b}"] = (v, b)
        if b == only:
            out.setdefault(v, (v, b))
            out.setdefault(DISPLAY.get(v, v), (v, b))
    return out


def _resolve(names: dict[str, tuple], name: str) -> tuple | None:
    """The configuration a name gives: exactly, or ignoring case when that is unambiguous."""
    if name in names:
        return names[name]
    folded = {names[k] for k in names if k.casefold() == name.casefold()}
    return folded.pop() if len(folded) == 1 else None


# --------------------------------------------------------------------------- verdicts


def _source(source: Any, reference: pd.DataFrame | None) -> tuple[pd.DataFrame, pd.DataFrame]:
    if isinstance(source, str | Path):
        with Store.read(source) as store:
            runs, reference = store.frame(), store.references()
    else:
        runs = source
    if reference is None and runs.attrs.get("reference"):
        reference = pd.DataFrame(runs.attrs["reference"])
    return runs, reference if reference is not None else pd.DataFrame()


def verdict(source: Any, claim: Claim, reference: pd.DataFrame | None = None) -> Verdict:
    """The verdict on ``claim`` from ``source``: a results store (path) or a runs DataFrame
    (with the ``A*`` rows in ``reference`` or its ``attrs["reference"]``).

    Args:
        source: a results store (path) or a runs DataFrame.
        claim: the claim.
        reference: the ``A*`` rows (default: ``source``'s own).

    Returns:
        The verdict and why.
    """
    return verdicts(source, [claim], reference)[0]


def verdicts(source: Any, claims: Sequence[Claim],
             reference: pd.DataFrame | None = None) -> list[Verdict]:  # fmt: skip
    """[`verdict`][acokit.experiments.claims.verdict] of each claim, reading the source once.

    Args:
        source: a results store (path) or a runs DataFrame.
        claims: the claims.
        reference: the ``A*`` rows (default: ``source``'s own).

    Returns:
        One verdict per claim, in order.
    """
    runs, reference = _source(source, reference)
    ctx = _Context(runs, reference)
    return [ctx.verdict(c) for c in claims]


class _Context:
    """The runs, split once per (dataset, configuration), and the comparisons made so far."""

    def __init__(self, runs: pd.DataFrame, reference: pd.DataFrame) -> None:
        if len(runs):  # plain strings: a store's arrow strings cost more per operation
            runs = runs.assign(instance=np.asarray(runs["instance"].astype(str), dtype=object))
        self.runs, self.reference = runs, reference
        self.crn = common_random_numbers(runs)
        self.datasets = list(dict.fromkeys(runs["dataset"])) if len(runs) else []
        self.groups = {k: g for k, g in runs.groupby(["dataset", "variant", "budget"], sort=False)}
        self.memo: dict[tuple, Any] = {}  # comparisons, and each group's costs and facts

    def _cached(self, key: tuple, make) -> Any:
        if key not in self.memo:
            self.memo[key] = make()
        return self.memo[key]

    def _cost(self, group: tuple, column: str, sign: int, by_instance: bool = False) -> pd.Series:
        """A group's runs as costs (`_oriented`), by instance or by the tests' pairing keys."""
        g = self.groups[group]
        keys = self._cached(("keys", group, by_instance), lambda: g["instance"].to_numpy()
                            if by_instance else pairing_keys(g, self.crn))  # fmt: skip
        return self._cached(("cost", group, column, by_instance),
                            lambda: _oriented(g, column, sign, self.crn, keys))  # fmt: skip

    def _facts(self, group: tuple) -> tuple[int, int]:
        """Instances of a group and the fewest repetitions any of them has."""

        def make() -> tuple[int, int]:
            g = self.groups[group]
            reps = g.groupby("instance")["repetition"].nunique().min() if "repetition" in \
                g.columns else 1  # fmt: skip
            return g["instance"].nunique(), int(reps)

        return self._cached(("facts", group), make)

    def verdict(self, claim: Claim) -> Verdict:
        if claim.untestable:
            return Verdict(NOT_TESTABLE, why=claim.untestable, test="-", effect_name="-")
        if not len(self.runs):
            return Verdict(NOT_TESTABLE, why="no runs", test="-")
        datasets = [claim.dataset] if claim.dataset else self.datasets
        missing = [d for d in datasets if d not in self.datasets]
        if missing:
            return Verdict(NOT_TESTABLE, why=f"no runs on {', '.join(missing)}", test="-")
        if claim.relation.startswith("success"):
            return self._success(claim, datasets)
        comps = []
        for ds in datasets:
            pairs = [(v, b) for (d, v, b) in self.groups if d == ds]
            names = _names(pairs, claim)
            who = _resolve(names, claim.who)
            if who is None:
                return Verdict(NOT_TESTABLE, why=f"no runs of {claim.who} on {ds}", test="-")
            others = self._opponents(claim, names, pairs, who, ds)
            if isinstance(others, str):
                return Verdict(NOT_TESTABLE, why=others, test="-")
            for other in others:
                comps.append({"dataset": ds, "other": self._label(other),
                              **self._compare(claim.measure, ds, who, other)})  # fmt: skip
        if not comps:
            return Verdict(NOT_TESTABLE, why="nothing to compare with", test="-")
        return _decide(claim, pd.DataFrame(comps))

    def _label(self, config: tuple[str, str | None]) -> str:
        v, b = config
        return v if is_reference(v) else DISPLAY.get(v, v) if b is None else _config(v, b)

    def _opponents(self, claim: Claim, names: dict, pairs: list, who: tuple, ds: str):
        if claim.against:
            out = []
            for name in claim.against:
                if is_reference(name):
                    label = reference_label(self.runs[self.runs["dataset"] == ds])
                    if claim.measure not in ("AveragePath", "Turning", "Time(s)"):
                        return f"{label} has no {claim.measure}"
                    if not len(self.reference) or not (self.reference["dataset"] == ds).any():
                        return f"no {label} rows for {ds} in these runs"
                    out.append((label, ""))
                elif (found := _resolve(names, name)) is None:
                    return f"no runs of {name} on {ds}"
                else:
                    out.append(found)
            return out
        if claim.measure == "PathImprove(%)":
            variants = dict.fromkeys(v for v, _ in pairs)
            return [(v, None) for v in variants if v != who[0]]
        return [p for p in dict.fromkeys(names.values()) if p != who and p[1] is not None]

    # ------------------------------------------------------------------ one comparison

    def _compare(self, measure: str, ds: str, who: tuple, other: tuple) -> dict[str, Any]:
        return self._cached((measure, ds, who, other),
                            lambda: self._comparison(measure, ds, who, other))  # fmt: skip

    def _comparison(self, measure: str, ds: str, who: tuple, other: tuple) -> dict[str, Any]:
        if measure == "PathImprove(%)":
            x, y = (self._cached(("improvement", ds, v), lambda v=v: self._improvement(ds, v))
                    for v in (who[0], other[0]))  # fmt: skip
            if isinstance(x, str) or isinstance(y, str):
                return _untested(x if isinstance(x, str) else y)
            return _paired(x, y, "instance")
        gx, x = self.groups[(ds, *who)], (ds, *who)
        if measure in SPREADS:
            return self._spread(measure, ds, gx, other)
        column, sign = LOCATIONS[measure]
        if column not in gx.columns or self._cost(x, column, sign).isna().all():
            return _untested(f"{measure} not recorded in these runs (a store made before "
                             f"acokit recorded {column})")  # fmt: skip
        if is_reference(other[0]):
            return _paired(self._cost(x, column, sign, by_instance=True),
                           self._astar(ds, measure, sign), "instance")  # fmt: skip
        y = (ds, *other)
        if self._facts(x)[0] == 1 and not self.crn:  # Table II: independent repetitions
            return _unpaired(self._cost(x, column, sign).to_numpy(),
                             self._cost(y, column, sign).to_numpy())  # fmt: skip
        unit = "(instance, repetition)" if _per_run(gx, self.crn) else "instance"
        return _paired(self._cost(x, column, sign), self._cost(y, column, sign), unit)

    def _astar(self, ds: str, measure: str, sign: int) -> pd.Series:
        ref = self.reference[(self.reference["dataset"] == ds) & self.reference["optimum"].notna()]
        column = {"AveragePath": "optimum", "Turning": "turns", "Time(s)": "time_s"}[measure]
        return pd.Series(-sign * ref[column].to_numpy(float), index=ref["instance"].astype(str))

    def _spread(self, measure: str, ds: str, gx: pd.DataFrame, other: tuple) -> dict[str, Any]:
        if is_reference(other[0]):
            return _untested(f"{other[0]} has no spread over repetitions")
        gy = self.groups[(ds, *other)]
        column = SPREADS[measure]
        n_inst, reps = self._facts((ds, gx["variant"].iloc[0], gx["budget"].iloc[0]))
        if reps < 2:
            return _untested(
                f"{measure} over instances is one number per configuration, "
                f"mostly the instances' own spread; with 1 run per instance there "
                f"is no run-to-run spread to test (run with --repetitions R, R >= 2)"
            )
        every = column == "time_s"  # a path's spread is over the successful runs only
        if n_inst == 1:
            x = gx[column][gx["success"] | every].to_numpy(float)
            y = gy[column][gy["success"] | every].to_numpy(float)
            if min(len(x), len(y)) < 3:
                return _untested(f"{min(len(x), len(y))} successful runs")
            if _sd(x) == _sd(y) == 0:
                return _untested(f"all {len(x) + len(y)} runs equal")
            with np.errstate(invalid="ignore", divide="ignore"):
                p = float(sps.levene(x, y, center="median").pvalue)
            if math.isnan(p):  # every run at its median: no spread around it to compare
                return _untested("no spread about the medians")
            ratio = _sd(x) / _sd(y) if _sd(y) > 0 else math.inf
            direction = -1 if ratio < 1 else 1 if ratio > 1 else 0
            return {"p": p, "effect": ratio, "n": len(x) + len(y), "note": "",
                    "better": -direction,
                    "test": "Brown-Forsythe test of the runs' spread (scipy levene, median)",
                    "effect_name": "SD ratio"}  # fmt: skip
        sx, sy = _instance_sd(gx, column, every), _instance_sd(gy, column, every)
        shared = sx.index.intersection(sy.index)
        r = _paired(sx.loc[shared], sy.loc[shared], "instance")
        r["test"] = f"Wilcoxon signed-rank of per-instance SDs over {reps} repetitions"
        return r

    def _improvement(self, ds: str, variant: str) -> pd.Series | str:
        """Per instance, 100 (L(a') - L(a'')) / AP(a'): the variant's smallest budget a' and
        its largest a'' of the same kind (per-instance medians over repetitions); their mean
        over instances is the table's PathImprove when every run succeeded."""
        budgets = [b for (d, v, b) in self.groups if d == ds and v == variant]
        if len(budgets) < 2:
            return f"{DISPLAY.get(variant, variant)} ran one budget on {ds}: no PathImprove"
        small = min(budgets, key=_budget_size)
        same = [b for b in budgets if _budget_kind(b) == _budget_kind(small)]
        large = max(same, key=_budget_size)
        if large == small:
            return f"{DISPLAY.get(variant, variant)}: no two budgets of one kind on {ds}"
        gs, gl = self.groups[(ds, variant, small)], self.groups[(ds, variant, large)]
        ap = gs.loc[gs["success"], "length"].mean()
        ms = stats.instance_medians(_oriented(gs, "length", -1))
        ml = stats.instance_medians(_oriented(gl, "length", -1))
        with np.errstate(invalid="ignore"):
            imp = 100 * (ms - ml.loc[ms.index]) / ap
        return imp.fillna(0.0)  # both failed: no change

    # ------------------------------------------------------------------ success rates

    def _success(self, claim: Claim, datasets: list[str]) -> Verdict:
        target = claim.value
        assert target is not None  # a success claim has a rate: Claim refuses one without
        rows = []
        for ds in datasets:
            pairs = [(v, b) for (d, v, b) in self.groups if d == ds]
            who = _resolve(_names(pairs, claim), claim.who)
            if who is None:
                return Verdict(NOT_TESTABLE, why=f"no runs of {claim.who} on {ds}", test="-")
            g = self.groups[(ds, *who)]
            k, n = int(g["success"].sum()), len(g)
            p = float(sps.binomtest(k, n, target / 100).pvalue)
            rate = 100 * k / n
            better = 1 if rate > target else -1 if rate < target else 0
            if claim.relation == "success-at-most":
                better = -better
            rows.append({"dataset": ds, "other": f"{target:g}%", "p": p,
                         "effect": rate, "n": n, "note": "", "better": better,
                         "test": f"exact binomial vs {target:g}%",
                         "effect_name": "rate %"})  # fmt: skip
        return _decide(claim, pd.DataFrame(rows))


def _per_run(g: pd.DataFrame, crn: bool) -> bool:
    return crn and "repetition" in g.columns and g["repetition"].nunique() > 1


def _sd(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else math.nan


def _instance_sd(g: pd.DataFrame, column: str, all_runs: bool) -> pd.Series:
    keep = g if all_runs else g[g["success"]]
    sd = keep.groupby(keep["instance"].astype(str))[column].std(ddof=1).dropna()
    return sd.astype(float)


def _oriented(g: pd.DataFrame, column: str, sign: int, crn: bool = False,
              keys: Any = None) -> pd.Series:  # fmt: skip
    """The measure as a cost (smaller is better), failed runs inf for path measures, indexed
    by what the tests pair on."""
    values = g[column].to_numpy(float)
    if column in ("length", "turns", "gap"):
        values = np.where(g["success"].to_numpy(bool), values, math.inf)
    index = pairing_keys(g, crn) if keys is None else np.asarray(keys)
    return pd.Series(-sign * values, index=index)


def _untested(note: str) -> dict[str, Any]:
    return {"p": math.nan, "effect": math.nan, "n": 0, "note": f"n/a: {note}", "better": 0,
            "test": "-", "effect_name": "A12"}  # fmt: skip


def _paired(x: pd.Series, y: pd.Series, unit: str) -> dict[str, Any]:
    """Wilcoxon signed-rank of the per-key differences of two costs (stats.pvalue), and A12
    as ``who`` doing better: 1 - P(x costs more) (stats.a12 per key, mean over keys)."""
    test = f"Wilcoxon signed-rank, paired by {unit}"
    d: np.ndarray | None
    if x.index.is_unique and x.index.equals(y.index) and len(x) >= stats.MIN_PAIRS:
        d, n, note = stats.differences(x, y), len(x), ""  # what stats._paired gives, sooner
    else:
        d, n, note = stats._paired(x, y)
    if d is None:
        return {**_untested(note.removeprefix("n/a: ")), "n": n, "test": test}
    p, note = stats._wilcoxon(d)
    if x.index.is_unique and y.index.is_unique:
        worse = float(np.mean((d > 0) + 0.5 * (d == 0)))
    else:
        xs, ys = stats._runs_of(x), stats._runs_of(y)
        worse = float(np.mean([stats.a12(xs[i], ys[i]) for i in xs]))
    effect = 1.0 - worse
    better = 1 if effect > 0.5 else -1 if effect < 0.5 else int(-np.sign(np.median(d)))
    return {"p": p, "effect": effect, "n": n, "note": note, "better": better, "test": test,
            "effect_name": "A12"}  # fmt: skip


def _unpaired(x: np.ndarray, y: np.ndarray) -> dict[str, Any]:
    """One instance, independent repetitions: Mann-Whitney U (as the paper), A12 over all
    pairs of runs (who doing better)."""
    test = "Mann-Whitney U over the runs of one instance"
    if min(len(x), len(y)) < stats.MIN_PAIRS:
        return {**_untested(f"{min(len(x), len(y))} runs"), "test": test}
    sx, sy = stats._snap(stats._rankable(x)), stats._snap(stats._rankable(y))
    if np.all(sx == sx[0]) and np.all(sy == sx[0]):
        return {**_untested(f"all {len(x) + len(y)} runs equal"), "n": len(x) + len(y),
                "test": test}  # fmt: skip
    p = float(sps.mannwhitneyu(sx, sy, alternative="two-sided").pvalue)
    effect = 1.0 - stats.a12(x, y)
    return {"p": p, "effect": effect, "n": len(x) + len(y), "note": "",
            "better": 1 if effect > 0.5 else -1 if effect < 0.5 else 0, "test": test,
            "effect_name": "A12"}  # fmt: skip


# --------------------------------------------------------------------------- deciding


def _decide(claim: Claim, comps: pd.DataFrame) -> Verdict:
    comps = comps.assign(p_holm=stats.holm(comps["p"].to_numpy(float)))
    sig = comps["p_holm"] < claim.alpha
    better, worse = sig & (comps["better"] > 0), sig & (comps["better"] < 0)
    tested = comps["p_holm"].notna()
    zero = comps["note"].str.contains("differences zero|runs equal", regex=True)
    untestable = ~tested & ~zero
    test = _test_text(comps)
    family = f" (Holm over {int(tested.sum())})" if tested.sum() > 1 else ""

    def made(status: str, row: pd.Series | None, why: str) -> Verdict:
        if row is None:
            return Verdict(status, why=why, test=test, comparisons=comps)
        return Verdict(status, float(row["p_holm"]), float(row["effect"]), int(row["n"]), why,
                       test + family, str(row["effect_name"]), comps)  # fmt: skip

    if untestable.all():
        notes = "; ".join(dict.fromkeys(n.removeprefix("n/a: ") for n in comps["note"]))
        return made(NOT_TESTABLE, None, notes)
    if worse.any():
        row = comps[worse].sort_values("p_holm").iloc[0]
        why = f"{row['other']} is significantly better on {row['dataset']}"
        if claim.relation.startswith("success"):
            why = (f"{row['effect']:.3g}% of {int(row['n'])} runs succeeded on {row['dataset']}, "
                   f"significantly {'below' if row['effect'] < claim.value else 'above'} "
                   f"{claim.value:g}%")  # fmt: skip
        others = int(worse.sum()) - 1
        more = f" (and {others} more comparison{'s' * (others > 1)})" if others else ""
        return made(REFUTED, row, why + more)
    if claim.relation == "not-worse":  # decided by the comparison nearest a disadvantage
        near = comps[tested & (comps["better"] <= 0)]  # who did not do better
        row = near.sort_values("p_holm").iloc[0] if len(near) else None
        return made(
            CONFIRMED,
            row,
            f"no significant disadvantage in {int(tested.sum())} "
            f"comparisons (absence of evidence, not a test of equivalence)"
            + (f"; untested: {_listing(comps[untestable])}" if untestable.any() else ""),
        )
    if better.all():
        row = comps.sort_values("p_holm").iloc[-1]
        where = f"{row['other']} on {row['dataset']}"
        return made(
            CONFIRMED,
            row,
            f"significant in all {len(comps)} comparisons; the weakest: {where}"
            if len(comps) > 1
            else f"significant against {where}",
        )
    weak = comps[~better].sort_values("p_holm", ascending=False, na_position="last")
    row = weak[weak["p_holm"].notna()].sort_values("p_holm").iloc[-1] if weak["p_holm"].notna(
    ).any() else None  # fmt: skip
    if claim.relation.startswith("success"):
        why = "; ".join(f"{r['effect']:.3g}% of {int(r['n'])} runs on {r['dataset']}"
                        for _, r in weak.iterrows())  # fmt: skip
        if (weak["effect"] == 100).all() and claim.value == 100:
            why += " (every run succeeded: a rate of 100% can be refuted, not confirmed)"
        return made(NOT_SIGNIFICANT, row, why)
    why = f"not significant against {_listing(weak)}"
    if better.any():
        why += f"; significantly better in the other {int(better.sum())}"
    return made(NOT_SIGNIFICANT, row, why)


def _listing(comps: pd.DataFrame, most: int = 3) -> str:
    """``"IHMACO(RPS)-30-20 on 10x10, 15x15 (p 0.61, 0.96)"``: comparisons by opponent, with
    their Holm p-values or why they were not tested."""
    parts = []
    for other, g in comps.groupby("other", sort=False):
        values = [f"p {_fmt(r['p_holm'], 'p (Wilcoxon, Holm)')}" if not math.isnan(r["p_holm"])
                  else r["note"].removeprefix("n/a: ") for _, r in g.iterrows()]  # fmt: skip
        parts.append(f"{other} on {', '.join(g['dataset'])} ({', '.join(values)})")
    more = len(parts) - most
    return "; ".join(parts[:most]) + (f"; and {more} more" if more > 0 else "")


def _test_text(comps: pd.DataFrame) -> str:
    tests = [t for t in dict.fromkeys(comps["test"]) if t != "-"]
    return "; ".join(tests) or "-"


# --------------------------------------------------------------------------- tables

CLAIM_COLUMNS = ("claim", "section", "measure", "test", "p", "effect", "n", "verdict", "why")


def claims_frame(source: Any, claims: Sequence[Claim],
                 reference: pd.DataFrame | None = None) -> pd.DataFrame:  # fmt: skip
    """One row per claim: the claim in words, its section, measure, test, the deciding
    comparison's Holm p, effect and n, the verdict and why.

    Args:
        source: a results store (path) or a runs DataFrame.
        claims: the claims.
        reference: the ``A*`` rows (default: ``source``'s own).

    Returns:
        The table.
    """
    rows = []
    for claim, v in zip(claims, verdicts(source, claims, reference), strict=True):
        rows.append({"claim": claim.statement(), "section": claim.section or "-",
                     "measure": "-" if claim.untestable else claim.measure, "test": v.test, "p": v.p, "effect": v.effect,
                     "effect_name": v.effect_name, "n": v.n, "verdict": v.status,
                     "why": v.why})  # fmt: skip
    return pd.DataFrame(rows, columns=[*CLAIM_COLUMNS[:6], "effect_name", *CLAIM_COLUMNS[6:]])


def render_claims(table: pd.DataFrame, fmt: str = "markdown", note: str = "") -> str:
    """The claims table (Markdown, LaTeX or CSV); ``note`` is printed under it."""
    if fmt not in FORMATS:
        raise ConfigError(f"table format must be one of {', '.join(FORMATS)}: {fmt!r}")

    def cell(row, col):
        if col == "p":
            return _fmt(row["p"], "p (Wilcoxon, Holm)")
        if col == "effect":
            if math.isnan(row["effect"]):
                return "-"
            return f"{row['effect_name']} {row['effect']:.3g}"
        if col == "n":
            return str(int(row["n"])) if row["n"] else "-"
        return str(row[col]).replace("|", "/")

    text = _small_table(table, list(CLAIM_COLUMNS), cell, fmt,
                        "Claims and verdicts (computed from the runs)")  # fmt: skip
    if note and fmt == "markdown":
        text += f"\n{note}\n"
    elif note and fmt == "latex":
        text += f"% {note}\n"
    return text
