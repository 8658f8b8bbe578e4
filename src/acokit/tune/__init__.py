"""Automatic configuration: tune a variant's plugins and parameters over instance sets.

`tune` reads a spec (`acokit.tune.spec`), searches its space (`acokit.tune.space`) with optuna
while racing the configurations (`acokit.tune.race`), then writes the best one as a variant
TOML and compares it with the spec's reference variants on the held-out test instances
(`acokit.tune.report`). `ablation_path` walks from one configuration to another, one change at
a time (`acokit.tune.ablation`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import attrs

from acokit.tune.ablation import AblationStep, ablation_path
from acokit.tune.race import ATTR, best_variant, run_tune
from acokit.tune.report import (
    comparison,
    comparison_markdown,
    load_study,
    test_runs,
    trials_table,
    variant_toml,
)
from acokit.tune.space import Space
from acokit.tune.spec import TuneSpec
from acokit.variant import Variant

__all__ = ["AblationStep", "Space", "TuneResult", "TuneSpec", "ablation_path", "load_study",
           "trials_table", "tune", "variant_toml"]  # fmt: skip


@attrs.frozen(eq=False)
class TuneResult:
    """What a tune gives: the optuna study, the best configuration (also written as `best`,
    a variant TOML), and the test-set comparison (None without test instances)."""

    study: Any
    best: Variant
    best_file: Path | None
    test: Any = None
    test_markdown: str = ""


def tune(spec: TuneSpec | str | Path, store: str | Path, best: str | Path | None = None,
         workers: int | None = None, scheduler: str | None = None, local_dask: int | None = None,
         client: Any = None, progress: bool = False, registry: Any = None) -> TuneResult:  # fmt: skip
    """Run (or resume) a tune into the SQLite file `store` (an optuna storage that
    optuna-dashboard opens), write the best configuration to `best` (a variant TOML), and
    compare it with the spec's `compare` variants on the test instances."""
    if not isinstance(spec, TuneSpec):
        spec = TuneSpec.from_toml(spec, registry)
    where = {"workers": workers, "scheduler": scheduler, "local_dask": local_dask, "client": client}
    study = run_tune(spec, store, progress=progress, **where)
    winner = best_variant(spec, study)
    best_file = None
    if best is not None:
        best_file = Path(best)
        best_file.write_text(variant_toml(winner))
    if not spec.test:
        return TuneResult(study, winner, best_file)
    configs = [(winner.name, winner), *[(v.name, v) for v in spec.compare]]
    rows = study.user_attrs.get(f"{ATTR}.test_rows")
    if rows is None or study.user_attrs.get(f"{ATTR}.test_of") != winner.describe():
        rows = test_runs(spec, configs, **where)  # not yet run for this winner
        study.set_user_attr(f"{ATTR}.test_rows", rows)
        study.set_user_attr(f"{ATTR}.test_of", winner.describe())
    table = comparison(rows, winner.name)
    text = comparison_markdown(table, winner.name, len(spec.test), spec.budget.label)
    study.set_user_attr(f"{ATTR}.test", text)
    return TuneResult(study, winner, best_file, table, text)
