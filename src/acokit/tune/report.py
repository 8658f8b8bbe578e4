"""A tune's outputs: the best configuration as a variant TOML, the test-set comparison with
paired statistics, and the table of trials."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from acokit.errors import ConfigError
from acokit.experiments.spec import run_seed
from acokit.experiments.stats import ALPHA, compare, holm
from acokit.tune.instances import Run, registry_for_runs, run_all
from acokit.tune.race import ATTR, read_only_storage, runs_done, study_names
from acokit.tune.spec import TuneSpec
from acokit.variant import Variant


def variant_toml(variant: Variant) -> str:
    """A variant file that `acokit solve --variant FILE` and `Variant.from_toml` read."""
    import tomli_w

    plugins = [p.name if not p.params else {"name": p.name, **p.kwargs} for p in variant.plugins]
    data = {"name": variant.name, "description": variant.description, "plugins": plugins}
    return tomli_w.dumps({k: v for k, v in data.items() if v})


def test_runs(spec: TuneSpec, configs: list[tuple[str, Variant]],
              **where: Any) -> list[dict[str, Any]]:  # fmt: skip
    """Every configuration on every test instance, `test_repetitions` times; a repetition's
    seed is the same for every configuration (paired). `where`: as for `run_all`."""
    registry = registry_for_runs(spec.space.registry)
    keys = [(label, inst, rep) for label, _ in configs for inst in spec.test
            for rep in range(spec.test_repetitions)]  # fmt: skip
    variants = dict(configs)
    runs = [Run(variants[label].plugins, inst, spec.budget, run_seed(spec.seed, "test", inst.id, rep),
                spec.time_limit, spec.failure_cost, registry) for label, inst, rep in keys]  # fmt: skip
    return [{"config": label, "repetition": rep, **{k: v for k, v in row.items() if k != "tag"}}
            for (label, _, rep), row in zip(keys, run_all(runs, **where), strict=True)]  # fmt: skip


def comparison(rows: list[dict[str, Any]], tuned: str) -> pd.DataFrame:
    """Each configuration's test-set gaps, and the tuned one against each other: Wilcoxon
    signed-rank over instances (medians over repetitions), Holm-adjusted over the family,
    and Vargha-Delaney A12 (the probability that the tuned run is longer: < 0.5 favours it)."""
    df = pd.DataFrame(rows)
    gaps = {c: g.set_index("instance")["gap"] for c, g in df.groupby("config", sort=False)}
    out = []
    for label, g in gaps.items():
        finite = g[np.isfinite(g)]
        row = {"config": label, "runs": len(g), "success": float(np.isfinite(g).mean()),
               "mean_gap_pct": 100 * float(finite.mean()) if len(finite) else math.nan,
               "median_gap_pct": 100 * float(g.median())}  # fmt: skip
        if label != tuned:
            p = compare(gaps[tuned], g)
            row.update({"pairs": p.pairs, "p": p.p, "a12": p.a12,
                        "median_diff_pct": 100 * p.diff, "note": p.note})  # fmt: skip
        out.append(row)
    table = pd.DataFrame(out)
    if "p" in table:
        table["p_holm"] = holm(table["p"].to_numpy(float))
    return table


def comparison_markdown(table: pd.DataFrame, tuned: str, n_instances: int, budget: str) -> str:
    lines = [f"Test set: {n_instances} instances, budget {budget}; gaps to the optimum in %. "
             f"p: two-sided Wilcoxon signed-rank of {tuned} against each row over instances, "
             f"Holm-adjusted over the {max(len(table) - 1, 0)} comparisons; median diff: "
             f"median over instances of {tuned}'s gap minus the row's (negative favours "
             f"{tuned}); A12 < 0.5: {tuned}'s runs are shorter more often.", "",
             "| configuration | success | mean gap | median gap | median diff | p (Holm) | A12 |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in table.to_dict("records"):
        if r["config"] == tuned:
            vs = "| (tuned) | | |"
        elif r.get("note"):
            vs = f"| {r['note']} | | |"
        else:
            mark = " *" if r["p_holm"] < ALPHA else ""
            vs = f"| {r['median_diff_pct']:+.2f} | {_p(r['p_holm'])}{mark} | {r['a12']:.2f} |"
        lines.append(f"| {r['config']} | {100 * r['success']:.0f}% | {r['mean_gap_pct']:.2f} "
                     f"| {r['median_gap_pct']:.2f} {vs}")  # fmt: skip
    return "\n".join(lines) + "\n\n* significant at alpha = 0.05 after Holm\n"


def _p(p: float) -> str:
    return "n/a" if not math.isfinite(p) else f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


def load_study(store: str | Path):
    """The (only) acokit study of a tune store, read-only: reading it changes no byte of the
    file (a study loaded so cannot be written to)."""
    import optuna

    if not Path(store).exists():
        raise ConfigError(f"tune store not found: {store}")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    names = study_names(store)
    if len(names) != 1:
        raise ConfigError(f"tune store {store} holds {len(names)} studies; expected one")
    return optuna.load_study(study_name=names[0], storage=read_only_storage(store))


def trials_table(study: Any, top: int = 10) -> str:
    """The tune at a glance: its budget spent, and its best trials with their configurations."""
    import optuna

    states = optuna.trial.TrialState
    trials = study.trials
    count = {s: sum(t.state == s for t in trials) for s in states}
    runs = runs_done(study)
    elapsed = study.user_attrs.get(f"{ATTR}.elapsed_s", 0.0)
    lines = [f"Tune '{study.study_name}': {len(trials)} trials ({count[states.COMPLETE]} complete, "
             f"{count[states.PRUNED]} pruned by the racing test, {count[states.FAIL]} failed, "
             f"{count[states.RUNNING]} running), {runs} runs, {elapsed:.1f} s.", "",
             "| trial | mean gap | instances | configuration |", "|---|---|---|---|"]  # fmt: skip
    complete = sorted(
        (t for t in trials if t.state == states.COMPLETE), key=lambda t: (t.value, t.number)
    )
    for t in complete[:top]:
        config = " + ".join(t.user_attrs.get(f"{ATTR}.variant", []))
        lines.append(
            f"| {t.number} | {100 * t.value:.2f}% | {len(t.intermediate_values)} | {config} |"
        )
    test = study.user_attrs.get(f"{ATTR}.test")
    if test:
        lines += ["", test]
    return "\n".join(lines) + "\n"
