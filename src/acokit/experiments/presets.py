"""The paper's experiments as specs: ``table1``, ``table2``, and the PFACO ablation.

The Table I and II presets carry the paper's claims about them (`TABLE1_CLAIMS`,
`TABLE2_CLAIMS`), each quoted or closely paraphrased from pfaco.tex with its section, so that
``acokit reproduce`` prints a verdict on each ([`acokit.experiments.claims`][acokit.experiments.claims]).
Configurations are named as acokit's tables name them: the paper's EliteACO is EAS, MMACO is
MMAS, IHMACO is ``IHMACO(RPS)`` (a re-implementation) and NCAACO ``NCAACO(approx)``.
"""

from __future__ import annotations

from typing import Any

from acokit.experiments.factorial import PFACO
from acokit.experiments.spec import ExperimentSpec

#: Master seed of the shipped presets.
PRESET_SEED = 2025
TABLE1_VARIANTS = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")
TABLE2_VARIANTS = ("as", "eas", "mmas", "ihmaco", "pfaco")
_T1 = "IV-C, Table I"
_T2 = "IV-C, Table II"
#: The paper's claims about Table I (section IV-C, "Results and Discussion").
TABLE1_CLAIMS = (
    {"who": "PFACO-30-20", "relation": "best", "measure": "AveragePath", "section": _T1,
     "quote": "among all compared ACO algorithms, PFACO-30-20 achieves the smallest "
              "AveragePath across all three map scales"},
    {"who": "PFACO-30-20", "relation": "beats", "against": ["A*"], "measure": "AveragePath",
     "dataset": "10x10", "section": _T1,
     "quote": "on the 10x10 map set, PFACO outperforms A* in AveragePath"},
    {"who": "PFACO-30-20", "relation": "beats", "against": ["A*"], "measure": "Turning",
     "dataset": "10x10", "section": _T1,
     "quote": "on the 10x10 map set, PFACO outperforms A* in Turning"},
    {"who": "PFACO-30-20", "relation": "beats", "against": ["A*"], "measure": "Turning",
     "dataset": "20x20", "section": _T1,
     "quote": "on the 20x20 map set, PFACO-30-20's average Turning is 0.44 lower than that "
              "of A*"},
    {"who": "PFACO-30-20", "relation": "lowest-sd", "measure": "SD-P", "section": _T1,
     "quote": "PFACO-30-20 exhibits the smallest SD-P among all compared algorithms"},
    {"who": "PFACO-15-10", "relation": "fastest", "measure": "Time(s)", "section": _T1,
     "quote": "PFACO-15-10 achieves the shortest execution time across all experimental "
              "environments"},
    {"who": "PFACO-15-10", "relation": "lowest-sd", "measure": "SD-T", "section": _T1,
     "quote": "PFACO-15-10 has the smallest SD-T"},
    {"who": "PFACO", "relation": "best", "measure": "PathImprove(%)", "section": _T1,
     "quote": "PFACO exhibits the smallest improvement [PathImprove] while maintaining the "
              "shortest AveragePath"},
    {"who": "PFACO-15-10", "relation": "not-worse", "measure": "AveragePath", "section": _T1,
     "quote": "PFACO-15-10 [does] not exhibit significant disadvantages across all map sizes"},
    {"who": "PFACO-30-20", "relation": "not-worse", "measure": "AveragePath", "section": _T1,
     "quote": "PFACO-30-20 [does] not exhibit significant disadvantages across all map sizes"},
    {"who": "IHMACO(RPS)-15-10", "relation": "success-at-most", "value": 94, "section": _T1,
     "quote": "IHMACO-15-10 succeeds in 94, 84 and 58 % of the instances (10x10, 15x15, "
              "20x20), every other ACO in 100 % (Table I): at most 94 % on every map size"},
    {"who": "IHMACO(RPS)-30-20", "relation": "success-at-most", "value": 93, "section": _T1,
     "quote": "IHMACO-30-20 succeeds in 93, 82 and 53 % of the instances (Table I): at most "
              "93 % on every map size"},
)  # fmt: skip
#: The paper's claims about Table II and Instance 1 (section IV-C).
TABLE2_CLAIMS = (
    {"who": "PFACO-30-20", "relation": "best", "measure": "AveragePath", "section": _T2,
     "quote": "PFACO ... consistently yields the shortest average path length ... across "
              "repeated experiments"},
    {"who": "PFACO-30-20", "relation": "best", "measure": "AveragePath", "section": _T2,
     "untestable": "Best is the minimum over 10 runs, one number per configuration: no test "
                   "compares two minima (the Mean claim above tests the location)",
     "quote": "[PFACO yields] the best path length across repeated experiments"},
    {"who": "PFACO-30-20", "relation": "lowest-sd", "measure": "Std.", "section": _T2,
     "quote": "[PFACO yields the shortest path] with the smallest standard deviation"},
    {"who": "EAS-30-20", "relation": "best", "measure": "Turning", "section": _T2,
     "quote": "PFACO does not achieve the lowest turning count among all algorithms "
              "(ElitACO's 6.0 is the lowest in Table II)"},
    {"who": "PFACO-30-20", "relation": "fastest", "measure": "Time(s)", "section": _T2,
     "quote": "PFACO has the shortest Time (s) on Instance 1 (Table II: 1.322 s)"},
    {"who": "PFACO-30-20", "relation": "best", "section": "IV-C, Fig. 2",
     "untestable": "a reading of Fig. 2's heat maps: the paper names no measure of how "
                   "concentrated a pheromone matrix is",
     "quote": "PFACO exhibits a more concentrated pheromone distribution around the optimal "
              "or near-optimal solutions"},
)  # fmt: skip
#: Printed under the claims of the presets.
RECONSTRUCTED = (
    "The paper's maps are not published: every verdict is on acokit's "
    "reconstruction of its datasets and of Instance 1 (docs/experiments.md)."
)


def table1(**overrides: Any) -> ExperimentSpec:
    """Table I: 3 datasets x 100 instances x 6 variants x budgets 15-10 and 30-20, one run each
    (``repetitions`` to run each instance more often), 120 s cut-off per run, with the paper's
    claims."""
    return _paper_spec({"name": "table1", "variants": list(TABLE1_VARIANTS),
                        "claims": list(TABLE1_CLAIMS)}, overrides)  # fmt: skip


def table2(**overrides: Any) -> ExperimentSpec:
    """Table II: 10 repetitions of AS, EAS, MMAS, IHMACO and PFACO (30-20; the paper does not
    state the budget of this table), plus the A* row, on Instance 1 (acokit's reconstruction
    of the paper's map: optimum 16.83, the paper's A* 19.657)."""
    return _paper_spec({"name": "table2", "variants": list(TABLE2_VARIANTS),
                        "datasets": ["instance1"], "budgets": ["30-20"], "repetitions": 10,
                        "layout": "repetitions", "claims": list(TABLE2_CLAIMS)},
                       overrides)  # fmt: skip


def ablation_variants() -> list[dict[str, Any]]:
    """The 8 compositions of PFACO with each of ADPI, PSPRS, LTOS on or off, as variant tables
    (``base = "pfaco"``, the components removed and their replacements added): ``pfaco``,
    ``pfaco-no-adpi``, ..., ``pfaco-no-adpi-psprs-ltos``. no-ADPI uses uniform-init, no-PSPRS
    all-ants, no-LTOS inverse-length (Q/L deposit, no re-parenting): the cells of
    [`factorial.PFACO`][acokit.experiments.factorial.PFACO]."""
    return PFACO.cells()


def ablation(**overrides: Any) -> ExperimentSpec:
    """PFACO ablation: the 8 on/off compositions on the three paper datasets at 15-10 and
    30-20 (a generic [`Ablation`][acokit.experiments.factorial.Ablation]'s preset)."""
    return _paper_spec({"name": "ablation", "ablation": PFACO.to_dict()}, overrides)


def _paper_spec(data: dict[str, Any], overrides: dict[str, Any]) -> ExperimentSpec:
    """The spec of a preset: the paper's three datasets, budgets 15-10 and 30-20, one run per
    instance, `PRESET_SEED` and a 120 s cut-off, unless ``data`` says otherwise, then the
    user's ``overrides``."""
    paper = {"datasets": ["10x10", "15x15", "20x20"], "budgets": ["15-10", "30-20"],
             "repetitions": 1, "seed": PRESET_SEED, "time_limit": 120.0}  # fmt: skip
    return ExperimentSpec.from_mapping({**paper, **data, **overrides})


PRESETS = {"table1": table1, "table2": table2, "ablation": ablation}


def preset_claims(name: str) -> tuple[dict[str, Any], ...]:
    """The paper's claims of a store made by ``reproduce table1`` / ``table2`` (by its spec's
    name), for the stores written before specs carried claims."""
    if name.startswith("table1"):
        return TABLE1_CLAIMS
    if name.startswith("table2"):
        return TABLE2_CLAIMS
    return ()
