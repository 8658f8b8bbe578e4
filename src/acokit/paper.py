"""The PFACO paper's names and constants: its variants, initial-pheromone strategies and
components, the names it prints for them, and which of them acokit reconstructs.
"""

from __future__ import annotations

from acokit.catalogue import catalogue

#: The PFACO components an ablation switches, each by the plugin that implements it.
COMPONENTS = ("adpi", "psprs", "ltos")


#: Paper order of Fig. 2's algorithms; the ones installed are the default of the CLI.
PAPER_VARIANTS = ("as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco")


#: Paper order of Fig. 3's initialisations, panels (a) constant ... (f) ADPI.
PAPER_INITS = ("uniform-init", "inverse-distance-init", "ncaaco-init", "iaco-sfla-init",
               "msaaco-init", "adpi")  # fmt: skip


ALGORITHM_NAMES = {
    "as": "AS", "eas": "EliteACO", "mmas": "MMACO", "ncaaco": "NCAACO", "ihmaco": "IHMACO",
    "pfaco": "PFACO", "acs": "ACS", "asrank": "ASrank", "bwas": "BWAS", "pfaco-large": "PFACO-large",
    "acs-2opt": "ACS + 2-opt", "mmas-2opt": "MMAS + 2-opt", "as-2opt": "AS + 2-opt",
    "uniform-init": "constant", "inverse-distance-init": "inverse distance",
    "ncaaco-init": "NCAACO", "iaco-sfla-init": "IACO-SFLA", "msaaco-init": "MsAACO",
    "ihmaco-init": "IHMACO", "adpi": "ADPI", "psprs": "PSPRS", "ltos": "LTOS",
}  # fmt: skip
"""Display names: the names the PFACO paper prints in its figures and tables (Table I/II, the text
of Fig. 2), and the usual short names of the other algorithms."""


#: Strategies acokit reconstructs from the paper's words although their plugin's source does
#: not start with "approximation": Fig. 3(b)'s formula is read from its description.
RECONSTRUCTED = frozenset({"inverse-distance-init"})


def display_name(name: str) -> str:
    """The name a figure prints for a variant or strategy: the paper's (`ALGORITHM_NAMES`),
    ``"PFACO w/o ADPI"`` for an ablation ``pfaco-no-adpi``, marked ``"(approx.)"`` when acokit
    reconstructs it (a variant flagged `approximation`, a plugin whose source says so).

    Args:
        name: a variant or plugin name; an unknown name is returned unchanged.

    Returns:
        The display name, e.g. ``"EliteACO"`` for ``"eas"``, ``"NCAACO (approx.)"``.
    """
    shown = ALGORITHM_NAMES.get(name)
    if shown is None and name.startswith("pfaco-no-"):
        parts = name.removeprefix("pfaco-no-").replace("-no-", "-").split("-")
        shown = "PFACO w/o " + ", ".join(p.upper() for p in parts)
    shown = shown or name
    return f"{shown} (approx.)" if is_approximation(name) else shown


def is_approximation(name: str) -> bool:
    """Whether acokit's version of a variant or plugin is a reconstruction, not the published
    rule: its variant is flagged `approximation`, its plugin's source starts with
    "approximation", or it is in `RECONSTRUCTED`.

    Args:
        name: a variant or plugin name.

    Returns:
        True for a reconstruction.
    """
    reg = catalogue()
    if name in RECONSTRUCTED:
        return True
    if name in reg.variants:
        return bool(reg.variants[name].approximation)
    if name in reg.plugins:
        return reg.plugin_class(name).source.lower().startswith("approximation")
    return False


def components_of(variant: str) -> dict[str, bool]:
    """Which of ADPI, PSPRS, LTOS a variant uses: from its plugins when it is registered,
    else from its name (``pfaco`` minus each ``-no-X``; another name lists what it has).

    Args:
        variant: a variant name.

    Returns:
        ``{"adpi": bool, "psprs": bool, "ltos": bool}``.
    """
    reg = catalogue()
    if variant in reg.variants:
        names = set(reg.variants[variant].names())
        return {c: c in names for c in COMPONENTS}
    tokens = variant.lower().replace("+", "-").split("-")
    if tokens and tokens[0] == "pfaco":  # pfaco-no-adpi-no-ltos or pfaco-no-adpi-ltos
        off = set(tokens[tokens.index("no") :]) if "no" in tokens else set()
        return {c: c not in off for c in COMPONENTS}
    return {c: c in tokens for c in COMPONENTS}
