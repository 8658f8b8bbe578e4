"""Experiments: datasets, specs, a resumable results store, parallel and distributed sweeps,
and the PFACO paper's Table I metrics and statistics.

Examples:
    Run a spec (the keys are in the Experiments guide), resuming from its store, and print
    the Table I metrics:

    ```python
    from acokit.experiments import ExperimentSpec, render, run_experiment, summarize

    spec = ExperimentSpec.from_toml("experiment.toml")
    runs = run_experiment(spec, store="results.sqlite")  # one row per run
    print(render(summarize(runs), "markdown"))
    ```
"""

from acokit.experiments.claims import (
    Claim,
    Verdict,
    claims_frame,
    parse_claims,
    render_claims,
    verdict,
    verdicts,
)
from acokit.experiments.datasets import Dataset, Instance, builtin_datasets, load_dataset
from acokit.experiments.factorial import PFACO, Ablation, Factor
from acokit.experiments.metrics import (
    friedman_summary,
    instance_matrix,
    summarize,
    summarize_repetitions,
)
from acokit.experiments.presets import (
    RECONSTRUCTED,
    ablation,
    ablation_variants,
    preset_claims,
    table1,
    table2,
)
from acokit.experiments.rendering import render
from acokit.experiments.reporting import report
from acokit.experiments.runner import RunTask, execute, expand, run_experiment
from acokit.experiments.spec import Budget, DatasetRef, ExperimentSpec, VariantRef, run_seed
from acokit.experiments.store import RUN_COLUMNS, Store, StoreError


def load_results(path):
    """The runs DataFrame of a results store file (one row per run, `RUN_COLUMNS`).

    Args:
        path: the store's SQLite file.

    Returns:
        The runs, with the ``A*`` reference rows in ``attrs["reference"]``.

    Raises:
        StoreError: the file is missing, empty or not an acokit store.
    """
    with Store.read(path) as store:
        return store.frame()


def results_table(path, fmt: str = "markdown", layout: str | None = None,
                  paper: bool | None = None, ablation: bool | None = None,
                  claims=None, only_claims: bool = False) -> str:  # fmt: skip
    """Render the tables of a results store
    ([`acokit.experiments.reporting.report`][acokit.experiments.reporting.report]): ``layout``
    "metrics" (Table I) or "repetitions" (Table II), by default the one its spec asks for;
    ``paper`` adds the paper's unpaired Mann-Whitney column (default: for the ``reproduce
    table1`` presets), ``ablation`` the factorial verdicts (default: for an ``ablate`` store).
    ``claims`` (default: the spec's ``[[claims]]``, or the paper's for the ``reproduce``
    stores) adds their verdicts; ``only_claims`` prints the claims table alone (CSV too).

    Args:
        path: the store's SQLite file.
        fmt: ``"markdown"``, ``"latex"`` or ``"csv"``.
        layout: ``"metrics"`` or ``"repetitions"`` (default: the spec's).
        paper: add the paper's Mann-Whitney column.
        ablation: add the factorial verdicts.
        claims: [`Claim`][acokit.experiments.claims.Claim]s to judge (default: the spec's).
        only_claims: print the claims table alone.

    Returns:
        The text, in ``fmt``.

    Raises:
        StoreError: the store holds no finished run, or ``only_claims`` and no claim.
        ConfigError: an unknown ``fmt`` or ``layout``.
    """
    with Store.read(path) as store:
        runs, ref = store.frame(), store.references()
        spec = store.spec()
    if not len(runs):
        raise StoreError(f"results store {path} holds no finished runs yet")
    name = str(spec.get("name", ""))
    paper = name.startswith(("table1", "table2")) if paper is None else paper
    factors = spec.get("ablation")
    ablation = (
        (factors is not None or name.startswith("ablation")) if ablation is None else ablation
    )
    if claims is None:
        claims = parse_claims(spec.get("claims") or preset_claims(name))
    note = RECONSTRUCTED if preset_claims(name) else ""
    if only_claims:
        if not claims:
            raise StoreError(f"results store {path}: its spec states no claims ([[claims]])")
        return render_claims(claims_frame(runs, claims, ref), fmt, note)
    # a store written before ablations were generic is the PFACO one
    design = (Ablation.of(factors) if factors is not None else PFACO) if ablation else None
    return report(runs, ref, fmt, layout or spec.get("layout", "metrics"), paper, design, claims,
                  note)  # fmt: skip


__all__ = [
    "PFACO",
    "RUN_COLUMNS",
    "Ablation",
    "Budget",
    "Claim",
    "Dataset",
    "Factor",
    "DatasetRef",
    "ExperimentSpec",
    "Instance",
    "RunTask",
    "Store",
    "StoreError",
    "VariantRef",
    "Verdict",
    "ablation",
    "ablation_variants",
    "builtin_datasets",
    "claims_frame",
    "execute",
    "expand",
    "friedman_summary",
    "instance_matrix",
    "load_dataset",
    "load_results",
    "render",
    "render_claims",
    "report",
    "results_table",
    "run_experiment",
    "run_seed",
    "summarize",
    "summarize_repetitions",
    "table1",
    "table2",
    "verdict",
    "verdicts",
]
