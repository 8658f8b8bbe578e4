"""IHMACO (Liu, Wu, Xiao, Li, Xu, Guo, Li; Knowledge-Based Systems 271, 2023, 110540).

CODE-DERIVED: the paper's formulas could not be read. Every rule below comes from the public
re-implementation ``aGVsbG93b3JsZA/robot-path-simulation`` ``rps/aco/ihmaco.py`` (whose
docstring mis-cites MsAACO; its four mechanisms and 11 parameters match IHMACO's abstract).
Fidelity to the paper is unverified. The four mechanisms, each its own plugin:

1. adaptive pheromone concentration setting: ``ihmaco-init`` (in ``init_strategies``);
2. heuristic with directional judgement: ``goal-heuristic`` (eta = 1/d(j, E)) times
   ``ihmaco-direction`` (omega) and ``ihmaco-turn`` (T);
3. improved pseudo-random transfer: ``ihmaco-transition`` (q0 schedule, per-ant shrink);
4. dynamic evaporation rate: ``ihmaco-evaporation``;
plus the deposit ``ihmaco-fitness`` (Q / (w1 L + w2 Turns)) laid by every ant (``all-ants``).

The 11 parameters and where they live: m = 50 ants and NC = 30 iterations (the budget:
``--ants 50 --iterations 30``), T0 = 1 (ihmaco-turn), Q = 2.5 (ihmaco-fitness), alpha = 1,
beta = 7 (ihmaco-transition), rho = 0.2 (ihmaco-evaporation), tau0 = 1 (ihmaco-init),
w1 = 0.5, w2 = 1 (ihmaco-fitness), epsilon_q = 0.1 (ihmaco-transition). RPS counts
iterations from 1; so do these plugins (``t = colony.iteration + 1``).
"""

from __future__ import annotations

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.grid import DIRS, SLOT_OF, SQRT2
from acokit.ranges import Float
from acokit.sampling import pseudo_random
from acokit.validators import in_range, non_negative, positive
from acokit_plugins import parameters


def ihmaco_q0(t: int, n_iterations: int, base: float, gain: float, center: float) -> float:
    """``base + gain (t - center NC)^2 / NC^2``: high at both ends of the run, low near
    ``center``; t counts from 1."""
    return base + gain * (t - center * n_iterations) ** 2 / n_iterations**2


@njit(inline="always")
def _shrink_before(A, k, n_ants, epsilon):
    """The factor RPS has applied to q0 by the time ant k starts: walking the ants in order,
    it counts those that failed or did not improve the iteration-best so far, and once the
    count exceeds half the colony multiplies q0 by epsilon before each further ant."""
    count, factor = 0, 1.0
    best_length, best_turns = np.inf, 0.0
    for j in range(k + 1):
        if count > 0.5 * n_ants:
            factor *= epsilon
        if j == k:
            break
        length = round(A[j].length, 9)
        if A[j].arrived > 0.0 and (
            length < best_length or (length == best_length and A[j].turns < best_turns)
        ):
            best_length, best_turns = length, A[j].turns
        else:
            count += 1
    return factor


@njit(inline="always")
def _begin(ctx, P, A, k):
    A[k].q0 = P.q0 * _shrink_before(A, k, ctx.sizes.shape[0], P.epsilon_q)


@njit(inline="always")
def _choose(ctx, P, A, k, weights, cum, total):
    return pseudo_random(weights, cum, total, A[k].q0, ctx.rng)


@njit(inline="always")
def _end(ctx, P, A, k):
    """Record ant k's outcome (length and turns as the engine measures them)."""
    A[k].arrived = 1.0 if ctx.success[k] else 0.0
    length, turns = 0.0, 0.0
    for i in range(1, ctx.sizes[k]):
        s = ctx.slots[k, i]
        length += SQRT2 if s % 2 else 1.0
        if i > 1 and s != ctx.slots[k, i - 1]:
            turns += 1.0
    A[k].length = length
    A[k].turns = turns


#: IHMACO's steps: the standard weight, a per-ant q0, ants one after another as in RPS.
IHMACO_STEPS = acokit.construction.PSEUDO_RANDOM.replace(
    begin=_begin, choose=_choose, end=_end, ant_fields=("q0", "arrived", "length", "turns"),
    sequential=True,
)  # fmt: skip


@attrs.define(kw_only=True)
class IhmacoTransition(acokit.Rule):
    """IHMACO's improved pseudo-random transfer: exploit (argmax) with probability
    ``q0(t) = q0_base + q0_gain (t - q0_center NC)^2 / NC^2``, else the AS rule.

    As in RPS, the ants of an iteration walk one after another, and q0 is multiplied by
    ``epsilon_q`` before each later ant once more than half of the ants so far failed or
    did not improve the iteration-best (by length, then turns). Each ant's q0 is in
    ``walks.ant_state["ihmaco-transition"].q0``. Defaults: alpha = 1, beta = 3 (paper's
    common setting; IHMACO's own beta is 7).
    """

    name = "ihmaco-transition"
    steps = IHMACO_STEPS
    summary = "IHMACO pseudo-random rule, U-shaped q0(t), per-ant epsilon_q shrink (code-derived)"
    source = "IHMACO (Liu et al., KBS 2023) via rps/aco/ihmaco.py [code-derived]"

    q0_base: float = attrs.field(default=0.1, validator=non_negative)
    q0_gain: float = attrs.field(default=2.0, validator=non_negative)
    q0_center: float = attrs.field(default=0.45, validator=non_negative)
    epsilon_q: float = attrs.field(
        default=0.1, validator=in_range(0, 1, high_open=False), metadata={"range": Float(0.01, 1.0)}
    )

    def q0(self, colony) -> float:
        """This iteration's exploitation probability before any shrink (may exceed 1:
        then every move is greedy, as in RPS)."""
        t = colony.iteration + 1
        return ihmaco_q0(t, colony.n_iterations, self.q0_base, self.q0_gain, self.q0_center)

    def walk_params(self, colony):
        return {**super().walk_params(colony), "q0": self.q0(colony), "epsilon_q": self.epsilon_q}


def direction_steps(slot_headings: np.ndarray, heading: int) -> np.ndarray:
    """Number of 45-degree steps (0..4) between each slot and the ``heading`` slot."""
    diff = np.abs(slot_headings - heading) % 8
    return np.minimum(diff, 8 - diff)


def start_goal_heading(p) -> int | None:
    """Slot of the sign-quantised start -> goal direction; None when start == goal."""
    dx = int(np.sign(p.goal_xy[0] - p.start_xy[0]))
    dy = int(np.sign(p.goal_xy[1] - p.start_xy[1]))
    return None if dx == dy == 0 else int(SLOT_OF[dy + 1, dx + 1])


@attrs.define(kw_only=True)
class IhmacoDirection(acokit.Plugin):
    """Directional judgement ``omega_ij = (5 - Delta_ij) / 15``: Delta = 45-degree steps
    between the move and the sign-quantised start -> goal heading (the same for every
    cell, as in RPS). An edge factor of the transition weight; none when start == goal."""

    name = "ihmaco-direction"
    problems = frozenset({"grid"})
    summary = "IHMACO direction factor (5 - Delta)/15 towards the start->goal heading"
    source = "IHMACO (Liu et al., KBS 2023) via rps/aco/ihmaco.py omega [code-derived]"

    _factors: acokit.TransitionFactors | None = attrs.field(init=False, default=None)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        p = colony.problem
        heading = start_goal_heading(p)
        if heading is None:
            self._factors = None
            return
        omega = (5.0 - direction_steps(np.arange(len(DIRS)), heading)) / 15.0
        self._factors = acokit.TransitionFactors(edge=np.tile(omega, (p.n_nodes, 1)))

    @acokit.hookimpl
    def acokit_transition_factors(self, colony):
        return self._factors


def keep_heading_table(n_slots: int, same: float, other: float) -> np.ndarray:
    """``(n_slots + 1, n_slots)`` turn table: ``same`` where the move keeps the previous
    slot and on the first move (last row), ``other`` elsewhere."""
    table = np.full((n_slots + 1, n_slots), other)
    table[np.arange(n_slots), np.arange(n_slots)] = same
    table[n_slots] = same
    return table


@attrs.define(kw_only=True)
class IhmacoTurn(acokit.Plugin):
    """Turn factor ``T_ij = 2 T0`` when the move keeps the current heading (or is the
    first move), else ``T0``; a turn-table factor of the transition weight."""

    name = "ihmaco-turn"
    problems = frozenset({"grid"})
    summary = "IHMACO turn factor: 2*T0 to keep the heading, T0 to turn"
    source = "IHMACO (Liu et al., KBS 2023) via rps/aco/ihmaco.py T [code-derived]"

    T0: float = attrs.field(default=1.0, validator=positive)

    @acokit.hookimpl
    def acokit_transition_factors(self, colony):
        n = colony.problem.n_slots
        return acokit.TransitionFactors(turn=keep_heading_table(n, 2.0 * self.T0, self.T0))


@attrs.define(kw_only=True)
class IhmacoFitness(acokit.Plugin):
    """Deposit ``Q / F_k`` per edge with fitness ``F_k = w1 L_k + w2 Turns_k``.

    Defaults Q = 2 (paper's common setting; IHMACO's own is 2.5), w1 = 0.5, w2 = 1 (RPS).
    """

    name = "ihmaco-fitness"
    claims = frozenset({"deposit_amount"})
    summary = "IHMACO deposit Q / (w1 L + w2 Turns)"
    source = "IHMACO (Liu et al., KBS 2023) via rps/aco/ihmaco.py fitness [code-derived]"

    Q: float = parameters.deposit_q()
    w1: float = attrs.field(default=0.5, validator=positive, metadata={"range": Float(0.1, 2.0)})
    w2: float = attrs.field(
        default=1.0, validator=non_negative, metadata={"range": Float(0.0, 2.0)}
    )

    @acokit.hookimpl
    def acokit_deposit_amount(self, colony, lengths, turns):
        return self.Q / np.maximum(self.w1 * lengths + self.w2 * turns, 1e-12)


@attrs.define(kw_only=True)
class IhmacoEvaporation(acokit.Plugin):
    """Dynamic evaporation ``rho(t) = rho (1 + growth t / NC)`` (t from 1; capped at 1),
    applied to every move before the deposit. growth = 0.2 in RPS."""

    name = "ihmaco-evaporation"
    claims = frozenset({"evaporation"})
    summary = "IHMACO evaporation rho(t) = rho (1 + 0.2 t / NC), growing over the run"
    source = "IHMACO (Liu et al., KBS 2023) via rps/aco/ihmaco.py global_update [code-derived]"

    rho: float = parameters.rho()
    growth: float = attrs.field(
        default=0.2, validator=non_negative, metadata={"range": Float(0.0, 1.0)}
    )

    def rate(self, colony) -> float:
        t = colony.iteration + 1
        return min(1.0, self.rho * (1.0 + self.growth * t / colony.n_iterations))

    @acokit.hookimpl
    def acokit_evaporate(self, colony):
        colony.tau *= 1.0 - self.rate(colony)
        return True


PLUGINS = [IhmacoTransition, IhmacoDirection, IhmacoTurn, IhmacoFitness, IhmacoEvaporation]
