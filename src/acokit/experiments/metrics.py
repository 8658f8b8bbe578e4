"""Table I metrics and statistics (`acokit.experiments.rendering` renders them as Markdown,
LaTeX or CSV).

Per (dataset, variant, budget), over the runs of that configuration (all instances, all
repetitions), as the PFACO paper defines them (section IV-B):

- ``AveragePath``: mean path length. **Failed runs are excluded** (they have no path); how
  many failed is in ``SuccessRate``. ``Turning``, ``SD-P``, ``Gap`` and ``ConvIter`` are over
  the same successful runs.
- ``Time(s)``: mean wall time of a run (failed ones included: their time was spent).
- ``SD-P``, ``SD-T``: sample standard deviation (ddof=1) of path length and time.
- ``SuccessRate(%)``: 100 x successful runs / runs. A run that reaches the per-run time limit
  without a path is a failure (the paper's 120 s cut-off).
- ``PathImprove(%)``: for each larger budget a'' of a variant, against its smallest budget a',
  ``100 * (AP(a') - AP(a'')) / AP(a')``. This is what the paper's table reports (e.g. AS on
  10x10: (6.157 - 5.766) / 6.157 = 6.35 %, EliteACO 3.17 %, MMACO 3.73 %); eq. (8) as printed
  divides by AP(a'') instead, which would give 6.78 %, 3.28 %, 3.87 %. ``-`` (NaN) on the
  smallest budget.
- ``p (Mann-Whitney, paper)``, only in the paper's tables (``paper=True``: ``acokit reproduce
  table1``): two-sided Mann-Whitney U test (scipy.stats.mannwhitneyu) of the configuration's
  path lengths, unpaired, against those of the ACO configuration with the best AveragePath of
  the dataset (``-`` on that one); p > 0.05 (no significant difference) is set in bold as in
  the paper. The A* row is tested against the same best configuration. Unpaired over
  instances whose optima differ far more than the algorithms do, it misses most real effects.

Paired by instance against the same best configuration
([`acokit.experiments.stats`][acokit.experiments.stats]; per instance the median over
repetitions): ``p (Wilcoxon, Holm)`` two-sided Wilcoxon signed-rank (Pratt's zero handling),
Holm-corrected over every comparison of the table: all datasets, and every pair of
configurations, not only those against the best (the best is chosen from the same data;
correcting only the shown tests let A/A tables through 6-7% of the time); ``A12``
Vargha-Delaney, the probability that the row gives a longer path than the best on an instance
(mean over instances of A12 over the repetitions; 0.5 = no difference); ``median diff [95% CI]``
median over instances of (row - best), seeded bootstrap CI. A cell that cannot be tested says
why (``n/a: 3 pairs``).

Added (not in the paper): ``Gap(%)`` mean relative gap to the exact optimum; ``SD-rep``
mean over instances of the standard deviation of length across repetitions (NaN with one
repetition); ``ConvIter`` mean iteration (1-based) at which the best path was found.

The A* row (one per dataset) comes from the reference planner: mean optimum, turns of its path,
time, over the dataset's instances.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from acokit.errors import ConfigError
from acokit.experiments import stats
from acokit.experiments.budgets import NO_POINT, Budget

PAPER_P = "p (Mann-Whitney, paper)"
PAIRED_P = "p (Wilcoxon, Holm)"
DIFF = "median diff [95% CI]"
#: The numbers behind the paired columns (CSV has them all; ``note`` says why a cell is n/a).
PAIRED_DATA = ("pairs", PAIRED_P, "A12", "median diff", "CI low", "CI high", "note")
PAIRED_SHOWN = (PAIRED_P, "A12", DIFF)
#: SD-rep (run-to-run spread on one instance) sits beside the paper's SD-P (spread over
#: instances, mostly the instances' own): with repetitions the two can be read side by side.
METRICS = ("AveragePath", "Time(s)", "Turning", "SD-P", "SD-rep", "SD-T", "SuccessRate(%)",
           "PathImprove(%)", "Gap(%)", "ConvIter")  # fmt: skip
#: The paper's Table I columns with its p-value (``paper=True``), SD-rep beside SD-P, then
#: acokit's.
PAPER_COLUMNS = (*METRICS[:8], PAPER_P, *METRICS[8:])
COLUMNS = (*METRICS, *PAIRED_SHOWN)
#: For the bold "best ACO value": +1 bigger is better, -1 smaller is better.
BETTER = {
    "AveragePath": -1,
    "Time(s)": -1,
    "Turning": -1,
    "SD-P": -1,
    "SD-T": -1,
    "SuccessRate(%)": 1,
    "PathImprove(%)": -1,
    "Gap(%)": -1,
    "SD-rep": -1,
    "ConvIter": -1,
}
P_COLUMNS = (PAPER_P, PAIRED_P)
REP_COLUMNS = ("Mean", "Best", "Std.", "Turning", "Time(s)", "SuccessRate(%)", "Gap(%)")
REP_BETTER = {"Mean": -1, "Best": -1, "Std.": -1, "Turning": -1, "Time(s)": -1,
              "SuccessRate(%)": 1, "Gap(%)": -1}  # fmt: skip
DISPLAY = {
    "as": "AS",
    "eas": "EAS",
    "asrank": "ASrank",
    "mmas": "MMAS",
    "acs": "ACS",
    "ncaaco": "NCAACO(approx)",
    "ihmaco": "IHMACO(RPS)",
    "bwas": "BWAS",
    "pfaco": "PFACO",
}
ALPHA = 0.05
#: The label of a table's reference row, the optimum of each instance: found by A* on a grid,
#: published for a TSP instance. A claim may name that row by either label.
REFERENCE_LABELS = {"grid": "A*", "tsp": "optimum"}


def is_tour_runs(runs: pd.DataFrame) -> bool:
    """Whether the runs are tours: no start cell (`NO_POINT`; a hand-made table of grid runs
    may have no start column at all)."""
    return "start_x" in runs.columns and bool((runs["start_x"] == NO_POINT[0]).all())


def reference_label(runs: pd.DataFrame) -> str:
    """The reference row's label for these runs (`REFERENCE_LABELS`)."""
    return REFERENCE_LABELS["tsp" if is_tour_runs(runs) else "grid"]


def is_reference(config: str) -> bool:
    """Whether a configuration name is the reference row's (either label)."""
    return config in REFERENCE_LABELS.values()


def _budget(label: str) -> Budget | None:
    try:
        return Budget.from_label(label)
    except ConfigError:
        return None


def _budget_size(label: str) -> tuple:
    """Budgets of one kind by how much they allow (ants x iterations, evaluations, ...), then
    by ants; labels that name no budget (a hand-made runs file) last, by name."""
    b = _budget(label)
    return (0, *b.size()) if b is not None else (1, 0, 0.0, 0, str(label))


def _budget_kind(label: str) -> str:
    b = _budget(label)
    return b.kind if b is not None else str(label)


def budget_caption(labels) -> str:
    """What each budget of a table is, in words: ``"Budgets: 15-10 = 15 ants x 10 iterations;
    30-cpu0.5s = 30 ants, 0.5 CPU s."`` (every table names its budgets' kind)."""
    parts = []
    for label in sorted(dict.fromkeys(x for x in labels if x), key=_budget_size):
        b = _budget(label)
        parts.append(f"{label} = {b.describe()}" if b is not None else str(label))
    return f"Budgets: {'; '.join(parts)}." if parts else ""


def common_random_numbers(runs: pd.DataFrame) -> bool:
    """Whether the runs used common random numbers: two or more variants, every one with the
    same seed on each (dataset, instance, repetition) (the spec key
    ``common_random_numbers``). The paired tests then pair runs, not instance medians."""
    need = {"seed", "repetition", "instance", "variant", "dataset"}
    if not need <= set(runs.columns) or runs["variant"].nunique() < 2:
        return False
    seeds = runs.groupby(["dataset", "instance", "repetition"], sort=False)["seed"].nunique()
    return bool((seeds == 1).all())


def pairing_keys(runs: pd.DataFrame, crn: bool | None = None) -> np.ndarray:
    """What the paired tests pair on, per run: the instance, or with common random numbers
    and repetitions the (instance, repetition), whose runs share their random stream."""
    crn = common_random_numbers(runs) if crn is None else crn
    inst = runs["instance"].astype(str).to_numpy()
    if crn and "repetition" in runs.columns and runs["repetition"].nunique() > 1:
        return np.char.add(np.char.add(inst.astype(str), "#"),
                           runs["repetition"].astype(str).to_numpy().astype(str))  # fmt: skip
    return inst


def _sd(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else math.nan


def _mean(x: np.ndarray) -> float:
    return float(np.mean(x)) if len(x) else math.nan


def summarize(runs: pd.DataFrame, reference: pd.DataFrame | None = None,
              paper: bool = False) -> pd.DataFrame:  # fmt: skip
    """One row per (dataset, configuration) with `METRICS` and `PAIRED_DATA`
    (and the paper's unpaired `PAPER_P` when ``paper``); ``A*`` rows first per dataset.

    Columns ``dataset``, ``config`` (``"PFACO-30-20"``), ``variant``, ``budget``, ``runs``
    come before the metrics.

    Args:
        runs: one row per run (a store's runs).
        reference: the ``A*`` rows (default: ``runs.attrs["reference"]``).
        paper: add the paper's unpaired p-value.

    Returns:
        The table.
    """
    if reference is None and runs.attrs.get("reference"):
        reference = pd.DataFrame(runs.attrs["reference"])
    out: list[dict[str, Any]] = []
    family: list[float] = []  # every raw p-value of the table, for Holm
    crn = common_random_numbers(runs)
    order_ds = list(dict.fromkeys(runs["dataset"]))
    variants = list(dict.fromkeys(runs["variant"]))
    budgets = sorted(dict.fromkeys(runs["budget"]), key=_budget_size)
    for ds in order_ds:
        d = runs[runs["dataset"] == ds]
        rows: list[dict[str, Any]] = []
        for budget in budgets:
            for v in variants:
                g = d[(d["variant"] == v) & (d["budget"] == budget)]
                if not len(g):
                    continue
                ok = g[g["success"]]
                lengths = ok["length"].to_numpy(float)
                by_inst = ok.groupby("instance")["length"]
                spread = by_inst.std(ddof=1).dropna()
                config = f"{DISPLAY.get(v, v)}-{budget}"
                rows.append({
                    "dataset": ds, "config": config, "variant": v, "budget": budget,
                    "runs": len(g), "AveragePath": _mean(lengths),
                    "Time(s)": _mean(g["time_s"].to_numpy(float)),
                    "Turning": _mean(ok["turns"].to_numpy(float)), "SD-P": _sd(lengths),
                    "SD-T": _sd(g["time_s"].to_numpy(float)),
                    "SuccessRate(%)": 100.0 * len(ok) / len(g),
                    "PathImprove(%)": math.nan, PAPER_P: math.nan,
                    "Gap(%)": 100 * _mean(ok["gap"].dropna().to_numpy(float)),
                    "SD-rep": float(spread.mean()) if len(spread) else math.nan,
                    "ConvIter": _mean(ok["convergence_iteration"].to_numpy(float) + 1),
                    "_lengths": lengths, "_by_instance": _by_instance(g),
                    "_by_run": _by_instance(g, crn),
                })  # fmt: skip
        # PathImprove against the variant's smallest budget of the same kind
        for row in rows:
            kind = _budget_kind(row["budget"])
            base = [r for r in rows if r["variant"] == row["variant"]
                    and _budget_kind(r["budget"]) == kind]  # fmt: skip
            smallest = min(base, key=lambda r: _budget_size(r["budget"]))
            if smallest is not row and smallest["AveragePath"] > 0:
                row["PathImprove(%)"] = (
                    100 * (smallest["AveragePath"] - row["AveragePath"]) / smallest["AveragePath"]
                )
        ranked = [r for r in rows if not math.isnan(r["AveragePath"])]
        best = min(ranked, key=lambda r: r["AveragePath"]) if ranked else None
        astar_row = _astar_row(ds, reference, d)
        all_rows = ([astar_row] if astar_row else []) + rows
        for row in all_rows:
            row.update(dict.fromkeys(PAIRED_DATA, math.nan), note="")
        if best is not None:
            _compare_with_best(best, [row for row in all_rows if row is not best], family)
        family += _unshown_pairs(rows, best)
        for row in all_rows:
            row.pop("_lengths", None)
            row.pop("_by_instance", None)
            row.pop("_by_run", None)
        out.extend(all_rows)
    cols = ["dataset", "config", "variant", "budget", "runs", *METRICS, *PAIRED_DATA]
    if paper:
        cols.insert(cols.index("Gap(%)"), PAPER_P)
    adjusted = stats.holm(family)
    for row in out:
        if "_family" in row:
            row[PAIRED_P] = float(adjusted[row.pop("_family")])
    return pd.DataFrame(out, columns=cols)


def _compare_with_best(best: dict[str, Any], against: list[dict[str, Any]],
                       family: list[float]) -> None:  # fmt: skip
    """Each row's paired comparison with the best (and the paper's unpaired p), its raw
    p-value added to ``family``."""
    # the reference has one length per instance: against it, the best's per-instance medians
    results = stats.compare_all([
        (r["_by_instance"], best["_by_instance"]) if is_reference(r["config"]) else
        (r["_by_run"], best["_by_run"]) for r in against])  # fmt: skip
    for row, result in zip(against, results, strict=True):
        x, y = row["_lengths"], best["_lengths"]
        if len(x) and len(y):
            row[PAPER_P] = float(mannwhitneyu(x, y, alternative="two-sided").pvalue)
        _paired_cells(row, result)
        row["_family"] = len(family)
        family.append(row[PAIRED_P])


def _unshown_pairs(rows: list[dict[str, Any]], best: dict[str, Any] | None) -> list[float]:
    """Raw p-values of every other pair of ACO configurations of a dataset. The best one is
    picked from the same data, so testing only against it under-counts the family: in A/A
    simulations its Holm-corrected false-positive rate was 6-7% at alpha 0.05. Holm over all
    pairs controls it whichever pair is then shown."""
    if best is None:
        return []
    others = [r for r in rows if r is not best]
    return [stats.pvalue(a["_by_run"], b["_by_run"])
            for k, a in enumerate(others) for b in others[k + 1:]]  # fmt: skip


def _by_instance(g: pd.DataFrame, crn: bool = False, column: str = "length") -> pd.Series:
    """Run lengths (failed runs inf) indexed by what the paired tests pair on: the instance,
    or with common random numbers (``crn``) the (instance, repetition)."""
    return pd.Series(g[column].to_numpy(float), index=pairing_keys(g, crn))


def _paired_cells(row: dict[str, Any], result: stats.Paired) -> None:
    row.update({"pairs": result.pairs, PAIRED_P: result.p, "A12": result.a12,
                "median diff": result.diff, "CI low": result.ci[0], "CI high": result.ci[1],
                "note": result.note})  # fmt: skip


def _astar_row(ds: str, reference: pd.DataFrame | None, d: pd.DataFrame) -> dict[str, Any] | None:
    if reference is not None and len(reference):
        ref = reference[reference["dataset"] == ds]
        ref = ref[ref["optimum"].notna()]
        lengths = ref["optimum"].to_numpy(float)
        times = ref["time_s"].to_numpy(float)
        turns = ref["turns"].to_numpy(float)
        names = ref["instance"].astype(str).to_numpy()
    else:  # no reference table: the optimum column of the runs
        inst = d.drop_duplicates("instance")
        inst = inst[inst["optimum"].notna() & np.isfinite(inst["optimum"].astype(float))]
        lengths = inst["optimum"].to_numpy(float)
        names = inst["instance"].astype(str).to_numpy()
        times = turns = np.array([])
    if not len(lengths):
        return None
    label = reference_label(d)
    return {
        "dataset": ds, "config": label, "variant": label, "budget": "", "runs": len(lengths),
        "AveragePath": _mean(lengths), "Time(s)": _mean(times), "Turning": _mean(turns),
        "SD-P": _sd(lengths), "SD-T": _sd(times), "SuccessRate(%)": 100.0,
        "PathImprove(%)": math.nan, PAPER_P: math.nan, "Gap(%)": 0.0, "SD-rep": math.nan,
        "ConvIter": math.nan, "_lengths": lengths, "_by_instance": pd.Series(lengths, index=names),
        "_by_run": None,
    }  # fmt: skip


def summarize_repetitions(
    runs: pd.DataFrame, reference: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Table II layout: per (dataset, configuration), path length Mean / Best / Std. over the
    repetitions (and instances), mean Turning and Time(s), SuccessRate(%) and Gap(%).

    Args:
        runs: one row per run (a store's runs).
        reference: the ``A*`` rows (default: ``runs.attrs["reference"]``).

    Returns:
        The table.
    """
    if reference is None and runs.attrs.get("reference"):
        reference = pd.DataFrame(runs.attrs["reference"])
    out = []
    budgets = sorted(dict.fromkeys(runs["budget"]), key=_budget_size)
    for ds in dict.fromkeys(runs["dataset"]):
        d = runs[runs["dataset"] == ds]
        if reference is not None and len(reference):
            ref = reference[(reference["dataset"] == ds) & reference["optimum"].notna()]
            if len(ref):
                o = ref["optimum"].to_numpy(float)
                label = reference_label(d)
                out.append({"dataset": ds, "config": label, "variant": label, "budget": "",
                            "runs": len(o), "Mean": _mean(o), "Best": float(o.min()),
                            "Std.": float(np.std(o, ddof=1)) if len(o) > 1 else 0.0,
                            "Turning": _mean(ref["turns"].to_numpy(float)),
                            "Time(s)": _mean(ref["time_s"].to_numpy(float)),
                            "SuccessRate(%)": 100.0, "Gap(%)": 0.0})  # fmt: skip
        multi = len(budgets) > 1
        for budget in budgets:
            for v in dict.fromkeys(runs["variant"]):
                g = d[(d["variant"] == v) & (d["budget"] == budget)]
                if not len(g):
                    continue
                ok = g[g["success"]]
                lengths = ok["length"].to_numpy(float)
                name = DISPLAY.get(v, v)
                out.append({
                    "dataset": ds, "config": f"{name}-{budget}" if multi else name, "variant": v,
                    "budget": budget, "runs": len(g), "Mean": _mean(lengths),
                    "Best": float(lengths.min()) if len(lengths) else math.nan,
                    "Std.": _sd(lengths), "Turning": _mean(ok["turns"].to_numpy(float)),
                    "Time(s)": _mean(g["time_s"].to_numpy(float)),
                    "SuccessRate(%)": 100.0 * len(ok) / len(g),
                    "Gap(%)": 100 * _mean(ok["gap"].dropna().to_numpy(float)),
                })  # fmt: skip
    cols = ["dataset", "config", "variant", "budget", "runs", *REP_COLUMNS]
    return pd.DataFrame(out, columns=cols)


# --------------------------------------------------------------------------- rendering


# --------------------------------------------------------------------------- across configurations


def _config(variant: str, budget: str) -> str:
    return f"{DISPLAY.get(variant, variant)}-{budget}"


def instance_matrix(runs: pd.DataFrame, dataset: str | None = None,
                    budget: str | None = None) -> pd.DataFrame:  # fmt: skip
    """Instances x configurations of one dataset (None: all, instances of every dataset as
    rows) and optionally one budget: per instance the median path length over repetitions
    (failed runs inf); NaN where a configuration did not run an instance. Columns are named
    as the table's rows (``PFACO-30-20``). With common random numbers and repetitions, the
    rows are (instance, repetition) pairs: runs that shared their random stream."""
    d = runs if dataset is None else runs[runs["dataset"] == dataset]
    if budget is not None:
        d = d[d["budget"] == budget]
    if not len(d):
        have = ", ".join(map(str, dict.fromkeys(runs["dataset"]))) or "(none)"
        raise ConfigError(f"no runs of dataset {dataset or 'any'!r}" +
                          (f" with budget {budget!r}" if budget else "") +
                          f"; datasets: {have}, budgets: "
                          f"{', '.join(map(str, dict.fromkeys(runs['budget'])))}")  # fmt: skip
    keys = pairing_keys(d, common_random_numbers(runs))  # with CRN: blocks are runs
    d = d.assign(config=[_config(v, b) for v, b in zip(d["variant"], d["budget"], strict=True)],
                 instance=d["dataset"].astype(str).to_numpy() + "|" + keys)  # fmt: skip
    m = d.groupby(["instance", "config"], sort=False)["length"].median().unstack("config")
    return m[list(dict.fromkeys(d["config"]))]


FRIEDMAN_COLUMNS = ("dataset", "configurations", "instances", "chi2", "F (Iman-Davenport)",
                    "df", "p (Iman-Davenport)", "note")  # fmt: skip


def friedman_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per dataset, Friedman's test over all its configurations (every variant and budget),
    with the Iman-Davenport F; ``note`` says why a dataset was not tested.

    Args:
        runs: one row per run (a store's runs).

    Returns:
        One row per dataset.
    """
    rows = []
    for ds in dict.fromkeys(runs["dataset"]):
        r = stats.friedman(instance_matrix(runs, ds))
        rows.append({"dataset": ds, "configurations": r.configs, "instances": r.instances,
                     "chi2": r.chi2, "F (Iman-Davenport)": r.f, "df": f"{r.df[0]}, {r.df[1]}",
                     "p (Iman-Davenport)": r.p, "note": r.note})  # fmt: skip
    return pd.DataFrame(rows, columns=list(FRIEDMAN_COLUMNS))
