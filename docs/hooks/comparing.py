"""The run behind "Comparing variants" (docs/comparing.md): the PFACO ablation on the bundled
20x20 dataset, its two figures and every number and table the page quotes from it, computed
here with acokit's own functions (what `acokit experiment table`, `ablate` and `plot` report).
The page writes ``{{ c.KEY }}``; docs/hooks/figures.py runs this once per change of acokit
(cached with the figures) and fills the page.
"""

from __future__ import annotations

from pathlib import Path

DATASET, BUDGET = "20x20", "30-20"
ALPHA = 0.05
#: The variant whose ablation is shown and the one without LTOS that the pairing example uses.
BEST, EXAMPLE = "pfaco", "pfaco-no-ltos"
#: The TSP ablation: MMAS with 2-opt and 3-opt each on/off, every run the same CPU time.
TSP_ABLATION = {"base": "mmas-2opt", "factors": {"two": "two-opt", "three": "three-opt"}}
TSP_BUDGET = {"ants": 10, "cpu_s": 0.01}
TSP_REPETITIONS = 3


def run(folder: Path) -> Path:
    """The ablation (8 variants x 100 instances, 800 runs) in a store in ``folder``."""
    from acokit.experiments import ablation, run_experiment

    spec = ablation(datasets=[DATASET], budgets=[BUDGET], name="docs-comparing")
    store = folder / "comparing.sqlite"
    run_experiment(spec, store=store, workers=2)
    return store


def run_tsp(folder: Path) -> Path:
    """The TSP ablation (4 variants x 4 TSPLIB instances x 3 paired repetitions) in a store
    in ``folder``."""
    from acokit.experiments import ExperimentSpec, run_experiment

    spec = ExperimentSpec.create(name="docs-comparing-tsp", ablation=TSP_ABLATION,
                                 datasets=["tsplib"], budgets=[TSP_BUDGET],
                                 repetitions=TSP_REPETITIONS, common_random_numbers=True,
                                 seed=2025)  # fmt: skip
    store = folder / "comparing-tsp.sqlite"
    run_experiment(spec, store=store, workers=1)  # 48 runs of 0.01 CPU s: no pool
    return store


def tsp_numbers(store: Path) -> dict[str, str]:
    """The ``{{ c.tsp_* }}`` numbers: the TSP ablation's verdicts and each cell's gap."""
    from acokit.experiments import Ablation, load_results, summarize
    from acokit.experiments.factorial import render_verdicts, verdicts

    runs = load_results(store)
    ablation = Ablation.of(TSP_ABLATION)
    gaps = summarize(runs).set_index("variant")["Gap(%)"].drop("optimum", errors="ignore")
    effects = verdicts(runs, ablation).set_index("term")
    optima = runs.drop_duplicates("instance")["optimum"]
    return {
        "tsp_runs": str(len(runs)),
        "tsp_budget": str(runs["budget"].iloc[0]),
        "tsp_ants": str(TSP_BUDGET["ants"]),
        "tsp_repetitions": str(TSP_REPETITIONS),
        "tsp_blocks": str(int(effects["instances"].iloc[0])),
        "tsp_ratio": f"{optima.max() / optima.min():.0f}",
        "tsp_verdicts": render_verdicts(runs, ablation).split("\n", 2)[2].strip(),
        "tsp_gaps": ", ".join(f"`{v}` {g:.2f}%" for v, g in gaps.sort_values().items()),
        "tsp_two": f"{effects.loc['TWO', 'effect']:+.2f}",
        "tsp_three": f"{effects.loc['THREE', 'effect']:+.2f}",
        "tsp_both": f"{effects.loc['TWO x THREE', 'effect']:+.2f}",
        "tsp_answer": _tsp_answer(effects),
    }


def _tsp_answer(effects) -> str:
    """Which main effects are significant, and what each local search adds with the other
    on: in a 2^2 design that is the main effect plus the interaction."""
    e, p = effects["effect"], effects["p (Wilcoxon, Holm)"]
    shown = {"TWO": "2-opt", "THREE": "3-opt"}
    significant = [shown[t] for t in shown if p[t] <= ALPHA]
    head = (f"{' and '.join(significant)} {'each shorten' if len(significant) > 1 else 'shortens'} "
            f"the tours (Holm p <= {ALPHA:g})" if significant else
            f"no main effect is significant at alpha {ALPHA:g}")  # fmt: skip
    both = e["TWO x THREE"]
    return (
        f"{head}; with 3-opt on, 2-opt changes the gap by {e['TWO'] + both:+.2f} points, "
        f"and with 2-opt on, 3-opt by {e['THREE'] + both:+.2f}"
    )


def figures(store: Path) -> dict:
    """The CD diagram and ECDF of "Comparing variants", and the Table I columns of the same
    runs that "Reading the tables" shows."""
    from acokit.experiments import load_results
    from acokit.figures import ablation, comparison

    runs = load_results(store)
    return {"cd-ablation-20x20": comparison.cd_figure(runs),
            "ecdf-ablation-20x20": comparison.ecdf_figure(runs),
            "table-ablation-20x20": ablation.ablation_figure(
                runs, title="The 20x20 ablation: Gap(%) and Time(s) of each configuration")}  # fmt: skip


def numbers(store: Path) -> dict[str, str]:
    """Every ``{{ c.KEY }}`` of the page, as text."""
    from acokit.experiments import (
        PFACO,
        friedman_summary,
        instance_matrix,
        load_results,
        summarize,
    )
    from acokit.experiments.factorial import render_verdicts, verdicts
    from acokit.experiments.ranks import critical_difference, rank_test
    from acokit.experiments.rendering import render_friedman
    from acokit.experiments.stats import posthoc
    from acokit.figures import comparison

    runs = load_results(store)
    names = comparison.display_labels(runs)
    table = summarize(runs, paper=True).set_index("variant")
    optima = runs.drop_duplicates("instance")["optimum"]
    best, example = table.loc[BEST], table.loc[EXAMPLE]
    matrix = instance_matrix(runs)
    holm = posthoc(matrix)
    nemenyi = rank_test(matrix, "nemenyi", ALPHA)
    dunn = rank_test(matrix, "bonferroni-dunn", ALPHA)
    ranks = nemenyi.ranks.sort_values()
    effects = verdicts(runs, PFACO).set_index("term")["effect"]
    mains = effects[[t for t in effects.index if " x " not in t]].sort_values()
    pair = effects[[t for t in effects.index if " x " in t]].idxmax()
    out = {
        "runs": f"{len(runs):,}",
        "instances": str(len(optima)),
        "optimum_min": f"{optima.min():g}",
        "optimum_max": f"{optima.max():.1f}",
        "optimum_sd": f"{optima.std():.1f}",
        "example": f"`{names[_config(matrix, EXAMPLE)]}`",
        "best": f"`{names[_config(matrix, BEST)]}`",
        "example_longer": f"{example['AveragePath'] - best['AveragePath']:.3f}",
        "example_gap": f"{example['Gap(%)'] - best['Gap(%)']:.1f}%",
        "example_unpaired_p": f"{example['p (Mann-Whitney, paper)']:.3f}",
        "example_paired_p": _p(example["p (Wilcoxon, Holm)"]),
        "friedman": render_friedman(friedman_summary(runs)).split("\n", 2)[2].strip(),
        "verdicts": render_verdicts(runs, PFACO).split("\n", 2)[2].strip(),
        "holm_groups": _holm_groups(ranks, holm, names),
        "nemenyi_cd": f"{nemenyi.cd:.3f}",
        "k": str(len(ranks)),
        "nemenyi_groups": _rank_groups(ranks, nemenyi.cd, names),
        "table1_cd": f"{critical_difference(12, len(optima), ALPHA):.3f}",
        "dunn_cd": f"{dunn.cd:.3f}",
        "dunn_band": f"[{ranks[dunn.control] - dunn.cd:.2f}, {ranks[dunn.control] + dunn.cd:.2f}]",
        "dunn_within": _listed(
            [
                names[c]
                for c in ranks.index
                if c != dunn.control and abs(ranks[c] - ranks[dunn.control]) < dunn.cd
            ]
        ),  # fmt: skip
        "mains": ", ".join(f"{t} {-v:.2f}" for t, v in mains.items()),
        "largest": mains.index[0],
        "pair_first": pair.split(" x ")[0],
        "pair_second": pair.split(" x ")[1],
        "pair_value": f"{effects[pair]:.3f}",
        "disagree": _disagreement(table, ranks, nemenyi.cd, names, matrix),
    }
    return {**out, **tsp_numbers(run_tsp(store.parent))}


def _config(matrix, variant: str) -> str:
    return next(c for c in matrix.columns if c.lower().startswith(f"{variant}-"))


def _p(p: float) -> str:
    return f"{p:.1e}" if p < 1e-3 else f"{p:.2g}"


def _listed(items: list[str]) -> str:
    shown = [f"`{i}`" for i in items]
    return " and ".join(shown) if len(shown) < 3 else ", ".join(shown[:-1]) + " and " + shown[-1]


def _groups(order: list[str], together) -> list[list[str]]:
    """Maximal runs of neighbours in ``order`` every two of which are ``together``."""
    out: list[list[str]] = []
    for i in range(len(order)):
        j = i
        while j + 1 < len(order) and all(together(a, order[j + 1]) for a in order[i : j + 1]):
            j += 1
        if j > i and not (out and order[j] in out[-1]):
            out.append(order[i : j + 1])
    return out


def _holm_groups(ranks, holm, names) -> str:
    groups = _groups(list(ranks.index), lambda a, b: holm.loc[a, b] > ALPHA)
    parts = []
    for g in groups:
        smallest = min(holm.loc[a, b] for a in g for b in g if a < b)
        parts.append(f"{_listed([names[c] for c in g])} (mean ranks "
                     f"{', '.join(f'{ranks[c]:.2f}' for c in g)}; smallest Holm p between them "
                     f"{_p(smallest)})")  # fmt: skip
    inside = {(a, b) for g in groups for a in g for b in g}
    others = sum(1 for a in ranks.index for b in ranks.index
                 if a < b and (a, b) not in inside and not holm.loc[a, b] <= ALPHA)  # fmt: skip
    rest = ("Every other pair differs significantly." if others == 0 else
            f"{others} other pairs do not differ significantly either.")  # fmt: skip
    return "; ".join(parts) + ". " + rest


def _rank_groups(ranks, cd: float, names) -> str:
    groups = _groups(list(ranks.index), lambda a, b: abs(ranks[a] - ranks[b]) < cd)
    alone = [c for c in ranks.index if not any(c in g for g in groups)]
    text = f"{len(groups)} groups: " + "; ".join(
        f"{_listed([names[c] for c in g])} ({ranks[g[0]]:.2f} to {ranks[g[-1]]:.2f})"
        for g in groups
    )
    if alone:
        text += (
            "; "
            + _listed([names[c] for c in alone])
            + " "
            + ("stands alone" if len(alone) == 1 else "stand alone")
        )
    return text


def _disagreement(table, ranks, cd: float, names, matrix) -> str:
    """Which configuration Holm's pairwise tests separate from the best while the rank tests
    keep it within CD (the page's example of the tests answering differently)."""
    best = _config(matrix, BEST)
    found = [v for v in table.index if v not in ("A*", BEST)
             and table.loc[v, "p (Wilcoxon, Holm)"] <= ALPHA
             and abs(ranks[_config(matrix, v)] - ranks[best]) < cd]  # fmt: skip
    if not found:
        return "In this run the pairwise tests and the rank tests separate the same configurations."
    v = found[0]
    return (
        f"Holm's pairwise tests separate `{names[_config(matrix, v)]}` from "
        f"`{names[best]}` (p = {_p(table.loc[v, 'p (Wilcoxon, Holm)'])} in the table), while "
        "Nemenyi and Bonferroni-Dunn keep it within CD."
    )
