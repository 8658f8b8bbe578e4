"""Initial-pheromone strategies of the PFACO paper's Fig. 3 (besides uniform-init and adpi).

Fig. 3 compares (a) a constant, (b) inverse distance, (c) NCAACO's, (d) IACO-SFLA's,
(e) MsAACO's initialisation and (f) ADPI. The rules of (c), (d) and (e) were not available
(see reference/ACO_VARIANTS.md, section 4): the plugins for them implement the closest rule
that *is* sourced and say so in their names' summaries ("approximation"). IHMACO's own
directional rule, which is sourced from code, is here too.

All rules are written over cell centres with Euclidean distances ``d``; ``r(x)`` is the
start-goal ratio ``d(S, E) / (d(S, x) + d(x, E))``, 1 on the segment S-E and smaller away
from it. Missing moves get 0.
"""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.ranges import Float
from acokit.validators import one_of, positive
from acokit_plugins import parameters


def move_targets(p) -> np.ndarray:
    """(N, 8) target node of every move, 0 where the move does not exist (masked later)."""
    return np.where(p.neighbors >= 0, p.neighbors, 0)


def start_goal_ratio(p) -> np.ndarray:
    """(N,) ``r(x) = d(S, E) / (d(S, x) + d(x, E))``; 0 when start == goal."""
    to_start, to_goal = p.euclid_to(p.start_xy), p.euclid_to(p.goal_xy)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = to_goal[p.start] / (to_start + to_goal)
    return np.nan_to_num(ratio, nan=0.0, posinf=0.0)


def node_to_edges(p, values: np.ndarray, mapping: str) -> np.ndarray:
    """(N, 8) edge values from node values: ``tail`` = value of the move's source cell i,
    ``head`` = value of its target cell j; 0 on missing moves."""
    edge = values[move_targets(p)] if mapping == "head" else np.repeat(values[:, None], 8, axis=1)
    return np.where(p.neighbors >= 0, edge, 0.0)


def ihmaco_directional(p, tau0: float) -> np.ndarray:
    """(N, 8) ``a_ij * (r(i) + r(j)) * tau0``, ``a_ij = 1`` if the move nears the goal, else 0.5."""
    ratio, to_goal = start_goal_ratio(p), p.euclid_to(p.goal_xy)
    target = move_targets(p)
    a = np.where(to_goal[target] < to_goal[:, None], 1.0, 0.5)
    return np.where(p.neighbors >= 0, a * (ratio[:, None] + ratio[target]) * tau0, 0.0)


@attrs.define(kw_only=True)
class InverseDistanceInit(acokit.Plugin):
    """Fig. 3(b): ``tau0_ij = tau0 / max(d(j, E), min_distance)``.

    The paper names this "inverse-distance-based (eta_ij)" and says it gives "a vague
    directional bias toward the goal", which fits the goal-distance form, not ``1/d_ij``
    (which is 1 or 1/sqrt(2) on a grid and has no direction). The formula is therefore a
    reading of the paper, not a quoted rule. ``min_distance`` (0.5, half a cell) keeps the
    move into the goal finite: it gets ``2 * tau0``.
    """

    name = "inverse-distance-init"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = "tau0 / d(j, goal): inverse goal distance of the move's target (Fig. 3b)"
    source = "PFACO paper, Fig. 3(b) (formula read from its description)"

    tau0: float = parameters.initial_tau0()
    min_distance: float = attrs.field(default=0.5, validator=positive)

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        to_goal = np.maximum(p.euclid_to(p.goal_xy), self.min_distance)
        return node_to_edges(p, self.tau0 / to_goal, "head")


@attrs.define(kw_only=True)
class MsaacoInit(acokit.Plugin):
    """Fig. 3(e), APPROXIMATION: MAACO's ratio rule ``tau(i) = tau0 * r(i)`` stands in for
    MsAACO's unknown rule.

    Unknown: MsAACO's (Cui et al., KBS 288, 2024) initialisation. Used instead: the node
    rule of MAACO (Wu et al., ESWA 215, 2023, same research group), taken from the public
    re-implementation ``robot-path-simulation/rps/aco/maaco.py`` [CODE]. There the node value
    of i is copied to every out-move of i (``mapping = "tail"``, the default), which leaves
    the first choice at each cell unbiased; ``mapping = "head"`` puts it on moves into i.
    """

    name = "msaaco-init"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = "APPROXIMATION of MsAACO's init: MAACO ratio tau0*d(S,E)/(d(S,i)+d(i,E)) (Fig. 3e)"
    source = "approximation: MAACO rule (Wu et al. 2023) via rps/aco/maaco.py; MsAACO's is unknown"

    tau0: float = parameters.initial_tau0()
    mapping: str = attrs.field(default="tail", validator=one_of("tail", "head"))

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        return node_to_edges(p, self.tau0 * start_goal_ratio(p), self.mapping)


@attrs.define(kw_only=True)
class NcaacoInit(acokit.Plugin):
    """Fig. 3(c), APPROXIMATION of NCAACO's "unequal" initial pheromone:
    ``tau0_ij = tau0 * r(j) ** focus``.

    Unknown: NCAACO's (Luo et al., NCA 2020) rule; the paper could not be read. Known only
    from the PFACO paper's Fig. 3 discussion: NCAACO's distribution is highest along the
    direct start-goal path and covers a narrower region than panel (d). The ratio rule of
    MAACO [CODE] raised to ``focus`` (2, a guess that narrows it) and put on moves into j
    is our stand-in; every constant is exposed.
    """

    name = "ncaaco-init"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = (
        "APPROXIMATION of NCAACO's init: tau0 * ratio(j)^focus, focused on segment S-E (Fig. 3c)"
    )
    source = "approximation (NCAACO, Luo et al. 2020, unread): sharpened MAACO ratio rule"

    tau0: float = parameters.initial_tau0()
    focus: float = attrs.field(
        default=2.0, validator=positive, metadata={"range": Float(0.5, 8.0, log=True)}
    )

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        return node_to_edges(p, self.tau0 * start_goal_ratio(p) ** self.focus, "head")


@attrs.define(kw_only=True)
class IhmacoInit(acokit.Plugin):
    """IHMACO's adaptive initial pheromone: ``tau0_ij = a_ij * (r(i) + r(j)) * tau0``.

    ``a_ij = 1`` when the move approaches the goal (``d(j, E) < d(i, E)``), else 0.5.
    Source: code only, ``robot-path-simulation/rps/aco/ihmaco.py`` ``init_pher`` [CODE];
    fidelity to the IHMACO paper (Liu et al., KBS 271, 2023) is unverified.
    """

    name = "ihmaco-init"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = "IHMACO's directional init a_ij*(ratio(i)+ratio(j))*tau0 (code-derived)"
    source = "IHMACO (Liu et al., KBS 271, 2023) as in rps/aco/ihmaco.py [code-derived]"

    tau0: float = parameters.initial_tau0()

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        return ihmaco_directional(colony.problem, self.tau0)


@attrs.define(kw_only=True)
class IacoSflaInit(IhmacoInit):
    """Fig. 3(d), APPROXIMATION of IACO-SFLA's initial pheromone: IHMACO's directional rule.

    Unknown: IACO-SFLA's (Pu et al. 2024) rule; nothing about it could be read. The PFACO
    paper's own text calls panel (d) "IHMACO" and says it covers a broader region than
    NCAACO's, so the sourced IHMACO rule (``ihmaco-init``, [CODE]) is used, scaled by ``tau0``.
    """

    name = "iaco-sfla-init"
    summary = "APPROXIMATION of IACO-SFLA's init: IHMACO's directional rule (Fig. 3d)"
    source = "approximation (IACO-SFLA, Pu et al. 2024, unread): IHMACO rule, rps/aco/ihmaco.py"


#: Plugin names of the paper's Fig. 3 panels (a)-(f), in order.
FIG3_PANELS = (
    "uniform-init", "inverse-distance-init", "ncaaco-init", "iaco-sfla-init", "msaaco-init", "adpi",
)  # fmt: skip

PLUGINS = [InverseDistanceInit, MsaacoInit, NcaacoInit, IhmacoInit, IacoSflaInit]
