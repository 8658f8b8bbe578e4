"""The walk as a strategy component: construction rules and walk steps from plugins.

A plugin shapes the walk with compiled step functions ([`Steps`][acokit.construction.Steps])
that the engine composes into one kernel per combination and compiles once per machine
(`acokit.construction.compose`). The role ``construction`` (one plugin, usually a
[`Rule`][acokit.construction.Rule]) supplies the weight of each candidate move, the choice among
them and what happens at a dead end; any other plugin may add steps at the start or end of a
walk or after each move (hook ``acokit_walk_steps``), e.g. LTOS's in-walk re-parenting. Each
step point's contract: [`acokit.construction.points`][acokit.construction.points]. Building
blocks: [`acokit.sampling`][acokit.sampling] and
[`acokit.construction.steps`][acokit.construction.steps].
"""

from acokit.construction.context import Array, Scalar, WalkContext, reads
from acokit.construction.parts import Steps, WalkPart
from acokit.construction.points import BACKTRACK, DROPPED, KILL
from acokit.construction.rule import Rule
from acokit.construction.steps import (
    ACS,
    ACS_ALPHA,
    PROPORTIONAL,
    PSEUDO_RANDOM,
    dead_end_policy,
    live_linear_weight,
    live_weight,
    local_update_step,
    pseudo_random_choice,
    roulette_choice,
    standard_steps,
    table_weight,
    tabulate,
    transition,
)

__all__ = [
    "ACS",
    "ACS_ALPHA",
    "Array",
    "BACKTRACK",
    "DROPPED",
    "KILL",
    "PROPORTIONAL",
    "PSEUDO_RANDOM",
    "Rule",
    "Scalar",
    "Steps",
    "WalkContext",
    "WalkPart",
    "dead_end_policy",
    "live_linear_weight",
    "live_weight",
    "local_update_step",
    "pseudo_random_choice",
    "reads",
    "roulette_choice",
    "standard_steps",
    "table_weight",
    "tabulate",
    "transition",
]
