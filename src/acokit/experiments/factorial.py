"""Full 2^k factorial ablations of any variant, grid or TSP: each factor is a plugin added
or removed, or one plugin swapped for another, and every on/off combination is a variant of
the experiment.

```toml
[ablation]
base = "pfaco"

[ablation.factors]
adpi = "adpi/uniform-init"
psprs = "psprs/all-ants"
ltos = "ltos/inverse-length"
```

A factor ``NAME = "ON/OFF"`` runs ``ON`` when on and ``OFF`` in its place when off;
``NAME = "ON"`` (or ``"ON/-"``) adds or removes ``ON``. A cell starts from the base and
removes what it must not have, then adds what it lacks, factor by factor (so the PFACO
preset's cells are exactly its former hand-written variants). Cells are named after the
base: ``pfaco-no-adpi-ltos`` has ADPI and LTOS off; ``mmas-2opt+3opt`` has a factor on whose
plugin the base lacks.

The verdicts ([`verdicts`][acokit.experiments.factorial.verdicts]) are each factor's main
effect and every two-way interaction, per (dataset, budget): on grids in path length, on the
TSP in gap to the optimum (%), since tour lengths of different instances differ by orders of
magnitude.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np
import pandas as pd

from acokit.catalogue import catalogue
from acokit.errors import ConfigError
from acokit.experiments import stats
from acokit.experiments.metrics import (
    PAIRED_P,
    _budget_size,
    common_random_numbers,
    is_tour_runs,
    pairing_keys,
)
from acokit.experiments.rendering import _fmt, _small_table

#: A factor's name: it becomes part of variant labels and of the verdicts' terms.
_NAME = re.compile(r"^[A-Za-z0-9_]+$")
ABLATION_KEYS = ("base", "factors")
#: Most factors of one ablation (2^k variants).
MAX_FACTORS = 6


@attrs.frozen
class Factor:
    """One factor: ``on`` is the plugin the factor switches on, ``off`` what stands in its
    place when off (None: nothing)."""

    name: str
    on: str
    off: str | None = None

    @classmethod
    def parse(cls, name: str, text: Any, where: str) -> Factor:
        """A factor from its name and text.

        Args:
            name: letters, digits and ``_``.
            text: ``"ON/OFF"`` (a swap), ``"ON/-"`` or ``"ON"`` (ON added or removed).
            where: what an error message names as the factor's place.

        Returns:
            The factor.

        Raises:
            ConfigError: a bad name or text, or a plugin swapped for itself.
        """
        if not isinstance(name, str) or not _NAME.match(name):
            raise ConfigError(f"{where}: a factor's name is letters, digits and '_': {name!r}")
        parts = text.split("/") if isinstance(text, str) else []
        if not 1 <= len(parts) <= 2 or not parts[0].strip():
            raise ConfigError(f"{where}: factor '{name}' must be 'ON_PLUGIN/OFF_PLUGIN', "
                              f"'ON_PLUGIN/-' or 'ON_PLUGIN': {text!r}")  # fmt: skip
        on = parts[0].strip()
        off = parts[1].strip() if len(parts) == 2 else "-"
        if off == on:
            raise ConfigError(f"{where}: factor '{name}' swaps '{on}' for itself")
        return cls(name, on, None if off in ("", "-") else off)

    def text(self) -> str:
        """``"ON/OFF"``, or ``"ON/-"`` without a stand-in.

        Returns:
            The text `parse` reads back.
        """
        return f"{self.on}/{self.off or '-'}"


@attrs.frozen
class Ablation:
    """A base variant (a catalogue name) and its factors."""

    base: str
    factors: tuple[Factor, ...]

    @classmethod
    def of(cls, data: Any, where: str = "experiment spec key 'ablation'") -> Ablation:
        """An ablation from a spec's table.

        Args:
            data: ``{base = NAME, factors = {NAME = "ON/OFF", ...}}`` (factors may also be a
                list of ``"NAME=ON/OFF"`` strings, as the command line gives them), or an
                `Ablation`.
            where: what an error message names as the table's place.

        Returns:
            The ablation.

        Raises:
            ConfigError: a malformed table, more than `MAX_FACTORS` factors, or a plugin in
                two factors.
        """
        if isinstance(data, Ablation):
            return data
        if not isinstance(data, Mapping) or set(data) - set(ABLATION_KEYS) or "base" not in data:
            raise ConfigError(f"{where} must be a table of {', '.join(ABLATION_KEYS)}: {data!r}")
        base, raw = data["base"], data.get("factors")
        if not isinstance(base, str) or not base:
            raise ConfigError(f"{where}.base must be a variant name: {base!r}")
        if isinstance(raw, list | tuple):
            raw = dict(_pair(item, where) for item in raw)
        if not isinstance(raw, Mapping) or not raw:
            raise ConfigError(f"{where}.factors must be a non-empty table of NAME = "
                              f"\"ON_PLUGIN/OFF_PLUGIN\": {raw!r}")  # fmt: skip
        if len(raw) > MAX_FACTORS:
            raise ConfigError(f"{where}.factors: at most {MAX_FACTORS} factors "
                              f"({2 ** MAX_FACTORS} variants): {len(raw)}")  # fmt: skip
        factors = tuple(Factor.parse(k, v, f"{where}.factors") for k, v in raw.items())
        plugins = [p for f in factors for p in (f.on, f.off) if p]
        twice = sorted({p for p in plugins if plugins.count(p) > 1})
        if twice:
            raise ConfigError(f"{where}.factors: plugin '{twice[0]}' is in two factors")
        return cls(base, factors)

    def cells(self, registry: Any = None) -> list[dict[str, Any]]:
        """The 2^k variant tables, fewest factors off first (the base's own cell first).

        Args:
            registry: where the base variant is looked up (default: the catalogue).

        Returns:
            One ``{name, base, remove?, add?}`` table per cell, as a spec's variants are.
        """
        names = set((registry or catalogue()).get_variant(self.base).names())
        masks = sorted(itertools.product((True, False), repeat=len(self.factors)),
                       key=lambda m: sum(not x for x in m))  # fmt: skip
        return [self._cell(mask, names) for mask in masks]

    def _cell(self, mask: tuple[bool, ...], names: set[str]) -> dict[str, Any]:
        remove, add = [], []
        for f, on in zip(self.factors, mask, strict=True):
            want, drop = (f.on, f.off) if on else (f.off, f.on)
            if drop is not None and drop in names:
                remove.append(drop)
            if want is not None and want not in names:
                add.append(want)
        cell: dict[str, Any] = {"name": self.label(mask, names), "base": self.base}
        if remove:
            cell["remove"] = remove
        if add:
            cell["add"] = add
        return cell

    def label(self, mask: tuple[bool, ...], names: set[str]) -> str:
        """A cell's variant label: ``+NAME`` for each factor on whose plugin the base lacks.

        Args:
            mask: each factor on (True) or off.
            names: the base variant's plugin names.

        Returns:
            The base's name, ``-no-`` and the factors off whose plugin it has, ``+NAME``s.
        """
        pairs = list(zip(self.factors, mask, strict=True))
        off = [f.name for f, on in pairs if not on and f.on in names]
        added = [f.name for f, on in pairs if on and f.on not in names]
        return self.base + ("-no-" + "-".join(off) if off else "") + "".join(f"+{a}" for a in added)

    def design(self, registry: Any = None) -> pd.DataFrame:
        """Which factors are on in each cell.

        Args:
            registry: where the base variant is looked up (default: the catalogue).

        Returns:
            Variant labels x factors: True where the factor is on.
        """
        names = set((registry or catalogue()).get_variant(self.base).names())
        masks = list(itertools.product((True, False), repeat=len(self.factors)))
        return pd.DataFrame([list(m) for m in masks], columns=[f.name for f in self.factors],
                            index=[self.label(m, names) for m in masks])  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        """The table `of` reads back.

        Returns:
            ``{base, factors: {NAME: "ON/OFF"}}``.
        """
        return {"base": self.base, "factors": {f.name: f.text() for f in self.factors}}


def _pair(item: Any, where: str) -> tuple[str, str]:
    if not isinstance(item, str) or "=" not in item:
        raise ConfigError(f"{where}: a factor is NAME=ON_PLUGIN/OFF_PLUGIN: {item!r}")
    name, _, text = item.partition("=")
    return name.strip(), text.strip()


#: The PFACO ablation (`acokit ablate` without --base): ADPI, PSPRS, LTOS on/off.
PFACO = Ablation("pfaco", (Factor("adpi", "adpi", "uniform-init"),
                           Factor("psprs", "psprs", "all-ants"),
                           Factor("ltos", "ltos", "inverse-length")))  # fmt: skip

VERDICT_COLUMNS = ("dataset", "budget", "term", "effect", "CI low", "CI high",
                   "p (Wilcoxon, Holm)", "instances", "note")  # fmt: skip


def verdicts(runs: pd.DataFrame, ablation: Ablation) -> pd.DataFrame:
    """Each factor's main effect and the two-way interactions over the 2^k design, per
    (dataset, budget): per instance the median over repetitions of path length (grid) or of
    the gap to the optimum in % (TSP), or with common random numbers each (instance,
    repetition) on its own (runs that shared their random stream); mean per-block contrast
    (negative: the factor shortens), bootstrap 95% CI, Wilcoxon p Holm-corrected over the
    table.

    Args:
        runs: one row per run (a store's runs).
        ablation: the factors, to tell which are on in each variant.

    Returns:
        One row per (dataset, budget, term).
    """
    design, crn = ablation.design(), common_random_numbers(runs)
    rows = []
    for ds in dict.fromkeys(runs["dataset"]):
        for budget in sorted(dict.fromkeys(runs["budget"]), key=_budget_size):
            d = runs[(runs["dataset"] == ds) & (runs["budget"] == budget)]
            if not len(d):
                continue
            d = d.assign(instance=pairing_keys(d, crn), y=_measure(d))
            m = d.groupby(["instance", "variant"], sort=False)["y"].median()
            matrix = m.unstack("variant")[list(dict.fromkeys(d["variant"]))]
            cells = design.reindex(matrix.columns).fillna(False).astype(bool)
            for e in stats.factorial_effects(matrix, cells):
                rows.append({"dataset": ds, "budget": budget, "term": e.term,
                             "effect": e.effect, "CI low": e.ci[0], "CI high": e.ci[1],
                             "p (Wilcoxon, Holm)": e.p, "instances": e.instances,
                             "note": e.note})  # fmt: skip
    table = pd.DataFrame(rows, columns=list(VERDICT_COLUMNS))
    table["p (Wilcoxon, Holm)"] = stats.holm(table["p (Wilcoxon, Holm)"].to_numpy(float))
    return table


def _measure(d: pd.DataFrame) -> np.ndarray:
    """Path length on a grid; on the TSP the gap in %, failed runs inf either way."""
    length = d["length"].to_numpy(float)
    if not is_tour_runs(d):
        return length
    gap = 100 * (length / d["optimum"].to_numpy(float) - 1)
    return np.where(np.isfinite(length), gap, np.inf)


def render_verdicts(runs: pd.DataFrame, ablation: Ablation, fmt: str = "markdown") -> str:
    """The [`verdicts`][acokit.experiments.factorial.verdicts] as a table.

    Args:
        runs: one row per run (a store's runs).
        ablation: the factors.
        fmt: ``"markdown"``, ``"latex"`` or ``"csv"``.

    Returns:
        The table, titled with its measure (path length or gap).
    """
    shown = ["dataset", "budget", "term", "effect [95% CI]", "p (Wilcoxon, Holm)", "instances"]

    def cell(row, col):
        if col == "effect [95% CI]":
            if np.isnan(row["effect"]):
                return "-"
            return f"{row['effect']:+.3f} [{row['CI low']:+.3f}, {row['CI high']:+.3f}]"
        if col == "p (Wilcoxon, Holm)":
            return row["note"] or _fmt(row[col], PAIRED_P)
        return str(row[col])

    unit = "gap to the optimum in %" if is_tour_runs(runs) else "path length"
    return _small_table(
        verdicts(runs, ablation),
        shown,
        cell,
        fmt,
        f"Ablation: main effects and two-way interactions ({unit})",
    )
