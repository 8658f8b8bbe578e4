"""The paper's experiments as specs: ``table1``, ``table2``, and the PFACO ablation."""

from __future__ import annotations

import itertools
from typing import Any

from acokit.experiments.spec import ExperimentSpec

#: Master seed of the shipped presets.
PRESET_SEED = 2025
TABLE1_VARIANTS = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")
TABLE2_VARIANTS = ("as", "eas", "mmas", "ihmaco", "pfaco")
#: PFACO components and what replaces each when it is switched off.
ABLATION = (("adpi", "uniform-init"), ("psprs", "all-ants"), ("ltos", "inverse-length"))


def table1(**overrides: Any) -> ExperimentSpec:
    """Table I: 3 datasets x 100 instances x 6 variants x budgets 15-10 and 30-20, one run each,
    120 s cut-off per run."""
    data = {"name": "table1", "variants": list(TABLE1_VARIANTS),
            "datasets": ["10x10", "15x15", "20x20"], "budgets": ["15-10", "30-20"],
            "repetitions": 1, "seed": PRESET_SEED, "time_limit": 120.0}  # fmt: skip
    return ExperimentSpec.from_mapping({**data, **overrides})


def table2(**overrides: Any) -> ExperimentSpec:
    """Table II: 10 repetitions of AS, EAS, MMAS, IHMACO and PFACO (30-20; the paper does not
    state the budget of this table), plus the A* row, on Instance 1 (acokit's reconstruction
    of the paper's map: optimum 16.83, the paper's A* 19.657)."""
    data = {"name": "table2", "variants": list(TABLE2_VARIANTS), "datasets": ["instance1"],
            "budgets": ["30-20"], "repetitions": 10, "seed": PRESET_SEED, "time_limit": 120.0,
            "layout": "repetitions"}  # fmt: skip
    return ExperimentSpec.from_mapping({**data, **overrides})


def ablation_variants() -> list[dict[str, Any]]:
    """The 8 compositions of PFACO with each of ADPI, PSPRS, LTOS on or off, as variant tables
    (``base = "pfaco"``, the components removed and their replacements added): ``pfaco``, ``pfaco-no-adpi``, ...,
    ``pfaco-no-adpi-psprs-ltos``. no-ADPI uses uniform-init, no-PSPRS all-ants, no-LTOS
    inverse-length (Q/L deposit, no re-parenting)."""
    out = []
    masks = sorted(itertools.product((False, True), repeat=len(ABLATION)), key=sum)
    for mask in masks:
        off = [name for (name, _), o in zip(ABLATION, mask, strict=True) if o]
        label = "pfaco" + ("-no-" + "-".join(off) if off else "")
        add = [rep for (_, rep), o in zip(ABLATION, mask, strict=True) if o]
        out.append({"name": label, "base": "pfaco", "remove": off, "add": add} if add else
                   {"name": label, "base": "pfaco"})  # fmt: skip
    return out


def ablation(**overrides: Any) -> ExperimentSpec:
    """PFACO ablation: the 8 on/off compositions on the three paper datasets at 15-10 and
    30-20."""
    data = {"name": "ablation", "variants": ablation_variants(),
            "datasets": ["10x10", "15x15", "20x20"], "budgets": ["15-10", "30-20"],
            "repetitions": 1, "seed": PRESET_SEED, "time_limit": 120.0}  # fmt: skip
    return ExperimentSpec.from_mapping({**data, **overrides})


PRESETS = {"table1": table1, "table2": table2, "ablation": ablation}
