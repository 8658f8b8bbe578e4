"""Experiments: datasets, specs, a resumable results store, parallel and distributed sweeps,
and the PFACO paper's Table I metrics and statistics.

Example:
    >>> from acokit.experiments import ExperimentSpec, run_experiment, summarize, render
    >>> spec = ExperimentSpec.from_toml("experiment.toml")
    >>> runs = run_experiment(spec, store="results.sqlite")   # one row per run
    >>> print(render(summarize(runs), "markdown"))
"""

from acokit.experiments.datasets import Dataset, Instance, builtin_datasets, load_dataset
from acokit.experiments.metrics import render, summarize, summarize_repetitions
from acokit.experiments.presets import ablation, ablation_variants, table1, table2
from acokit.experiments.runner import RunTask, execute, expand, run_experiment
from acokit.experiments.spec import Budget, DatasetRef, ExperimentSpec, VariantRef, run_seed
from acokit.experiments.store import RUN_COLUMNS, Store, StoreError


def load_results(path):
    """The runs DataFrame of a results store file (one row per run, :data:`RUN_COLUMNS`)."""
    with Store.read(path) as store:
        return store.frame()


def results_table(path, fmt: str = "markdown", layout: str | None = None) -> str:
    """Render the table of a results store: ``layout`` "metrics" (Table I) or "repetitions"
    (Table II); by default the one its spec asks for."""
    with Store.read(path) as store:
        runs, ref = store.frame(), store.references()
        layout = layout or store.spec().get("layout", "metrics")
    if not len(runs):
        raise StoreError(f"results store {path} holds no finished runs yet")
    table = summarize_repetitions(runs, ref) if layout == "repetitions" else summarize(runs, ref)
    return render(table, fmt)


__all__ = [
    "RUN_COLUMNS", "Budget", "Dataset", "DatasetRef", "ExperimentSpec", "Instance", "RunTask",
    "Store", "StoreError", "VariantRef", "ablation", "ablation_variants", "builtin_datasets",
    "execute", "expand", "load_dataset", "load_results", "render", "results_table",
    "run_experiment", "run_seed", "summarize", "summarize_repetitions", "table1", "table2",
]
