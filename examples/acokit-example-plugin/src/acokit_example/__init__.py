"""acokit-example-plugin: three strategies acokit does not ship, installed with pip.

acokit finds this package through the ``acokit`` entry-point group (see ``pyproject.toml``)
and calls `acokit_register` once per process; nothing in acokit names this package.
"""

import acokit
from acokit_example.corridor import CorridorInit
from acokit_example.epsilon_greedy import EpsilonGreedy
from acokit_example.line_of_sight import LineOfSight

__all__ = ["CorridorInit", "EpsilonGreedy", "LineOfSight", "acokit_register"]


@acokit.hookimpl
def acokit_register(registry: "acokit.Registry") -> None:
    registry.plugin(LineOfSight)
    registry.plugin(CorridorInit)
    registry.plugin(EpsilonGreedy)
    registry.variant(
        "pfaco-los",
        plugins=["adpi", "edge-heuristic", "random-proportional", "ltos",
                 "line-of-sight", "psprs", "evaporation"],
        description="PFACO + line-of-sight shortcuts after LTOS (an example)",
        source="acokit-example-plugin (not a published algorithm)",
    )
