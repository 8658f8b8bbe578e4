"""Automatic configuration: tune a variant's plugins and parameters over instance sets.

`tune` reads a spec (`acokit.tune.spec`), searches its space (`acokit.tune.space`) with optuna
while racing the configurations (`acokit.tune.race`), then writes the best one as a variant
TOML and compares it with the spec's reference variants on the held-out test instances
(`acokit.tune.report`). `ablation_path` walks from one configuration to another, one change at
a time (`acokit.tune.ablation`).
"""

from __future__ import annotations

import functools
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs

from acokit.outputs import OutputError, check_output, write_output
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
         client: Any = None, progress: bool = False, registry: Any = None,
         inputs: Sequence[str | Path] = ()) -> TuneResult:  # fmt: skip
    """Run (or resume) a tune into the SQLite file `store` (an optuna storage that
    optuna-dashboard opens), write the best configuration to `best` (a variant TOML), and
    compare it with the spec's `compare` variants on the test instances. `best` is checked
    before the tune starts (`acokit.outputs`): never the store, the spec file, another of
    `inputs` or an existing TOML file other than this tune's own earlier best.

    Args:
        spec: a [`TuneSpec`][acokit.tune.TuneSpec] or the path of its TOML file.
        store: the SQLite file of the study; a tune in it is resumed.
        best: where to write the best configuration as a variant TOML, or None.
        workers: local processes for the runs (default: all cores).
        scheduler: address of a Dask scheduler to run on instead.
        local_dask: start a local Dask cluster of this many workers and run on it.
        client: an existing ``distributed.Client`` to run on.
        progress: show a progress bar of the trials on stderr.
        registry: where plugin names are looked up (default: the catalogue).
        inputs: more files ``best`` must not replace.

    Returns:
        The study's best configuration, its cost and the comparison on the test instances.

    Raises:
        ConfigError: the spec is refused, or ``best`` may not be written.
    """
    inputs = [store, *inputs]
    if not isinstance(spec, TuneSpec):
        inputs.append(spec)
        spec = TuneSpec.from_toml(spec, registry)
    own = functools.partial(_own_best, spec)
    if best is not None:  # before tuning: a bad --best is found now, not after every trial
        check_output(best, inputs, may_replace=own)
    where = {"workers": workers, "scheduler": scheduler, "local_dask": local_dask, "client": client}
    study = run_tune(spec, store, progress=progress, **where)
    winner = best_variant(spec, study)
    best_file = None
    if best is not None:
        best_file = Path(best)
        write_output(best_file, variant_toml(winner), inputs, may_replace=own)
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


def _own_best(spec: TuneSpec, path: Path) -> None:
    """Let `path` be replaced only if it is this tune's own best file, as an earlier run of it
    wrote it (its name and description say so): any other TOML file is someone's spec or
    variant, which a tune never overwrites."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8")) if path.stat().st_size < 2**20 \
            else {}  # fmt: skip
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        data = {}
    if data.get("name") != f"{spec.name}-best" or not str(data.get("description", "")).startswith(
            f"tuned by acokit tune '{spec.name}' "):  # fmt: skip
        raise OutputError(f"refusing to overwrite {path}: it is not the best configuration "
                          f"an earlier run of tune '{spec.name}' wrote; remove it or choose "
                          "another --best file")  # fmt: skip
