"""Pseudo-random-proportional transition rules: ACS's fixed q0 and an iteration-adaptive q0.

With probability ``q0`` an ant takes the move of largest ``tau^alpha eta^beta`` (times any
transition factors; ties broken uniformly at random), otherwise it samples in proportion to
it (the AS rule). The standard steps (`acokit.construction.PROPORTIONAL`) do the
sampling; these plugins only say which ``q0`` (and, for ACS, which local update) holds in
the current iteration.
"""

from __future__ import annotations

import attrs

import acokit
from acokit.ranges import Float
from acokit.validators import in_range, non_negative, optional


def mean_initial_pheromone(colony) -> float:
    """Mean of ``colony.tau`` over existing moves (the tau0 of a constant initialisation)."""
    existing = colony.problem.neighbors >= 0
    return float(colony.tau[existing].mean()) if existing.any() else 0.0


@attrs.define(kw_only=True)
class PseudoRandomProportional(acokit.Rule):
    """ACS's transition: exploit with probability ``q0``, else the AS rule; local update
    ``tau_ij <- (1 - xi) tau_ij + xi tau0_local`` on every move as it is made.

    ``tau0_local`` unset = the mean initial pheromone over existing moves, i.e. ACS's tau0
    when the initialisation is a constant (``length-estimate-init`` with ``form = "n"``).
    The local update also applies to moves later undone by backtracking. Defaults: q0 = 0.9,
    xi = 0.1 (Dorigo & Gambardella 1997; ACOTSP); alpha = 1, beta = 3 (PFACO paper's common
    setting; ACS's own beta is 2).
    """

    name = "pseudo-random-proportional"
    summary = "ACS rule: exploit argmax with prob. q0, else AS rule; local update xi"
    source = "Dorigo & Gambardella 1997, IEEE TEC 1(1); ACOTSP"

    q0: float = attrs.field(
        default=0.9,
        validator=in_range(0, 1, low_open=False, high_open=False),
        metadata={"range": Float(0.0, 1.0)},
    )
    xi: float = attrs.field(
        default=0.1, validator=in_range(0, 1, low_open=False), metadata={"range": Float(0.0, 0.5)}
    )
    tau0_local: float | None = attrs.field(default=None, validator=optional(non_negative))
    _target: float = attrs.field(init=False, default=0.0)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        given = self.tau0_local
        self._target = mean_initial_pheromone(colony) if given is None else float(given)

    def walk_steps(self, colony):
        return acokit.construction.standard_steps(self.q0, self.xi, self.alpha)

    def walk_params(self, colony):
        return {**super().walk_params(colony), "q0": self.q0, "xi": self.xi,
                "tau0_local": self._target}  # fmt: skip


def linear_q0(start: float, end: float, iteration: int, n_iterations: int) -> float:
    """``start`` at the first iteration, ``end`` at the last, linear in between."""
    if n_iterations <= 1:
        return start
    return start + (end - start) * iteration / (n_iterations - 1)


@attrs.define(kw_only=True)
class AdaptiveQ0(acokit.Rule):
    """APPROXIMATION of NCAACO's adaptive pseudo-random transition: q0 goes linearly from
    ``q0_start`` (explore) to ``q0_end`` (exploit) over the run.

    Unknown: NCAACO's (Luo et al., NCA 2020) actual schedule and how it uses the current
    best solution; only the idea (a q0 that adapts with the iteration count) is recalled,
    not read [RECOLL]. The linear schedule and both end points are guesses, all exposed.
    """

    name = "adaptive-q0"
    summary = "APPROXIMATION (NCAACO-style): pseudo-random rule, q0 linear over the run"
    source = "approximation of NCAACO (Luo et al. 2020, unread); schedule is a guess"

    q0_start: float = attrs.field(
        default=0.2, validator=in_range(0, 1, low_open=False, high_open=False)
    )
    q0_end: float = attrs.field(
        default=0.8, validator=in_range(0, 1, low_open=False, high_open=False)
    )

    steps = acokit.construction.PSEUDO_RANDOM

    def walk_params(self, colony):
        q0 = linear_q0(self.q0_start, self.q0_end, colony.iteration, colony.n_iterations)
        return {**super().walk_params(colony), "q0": min(max(q0, 0.0), 1.0)}


PLUGINS = [PseudoRandomProportional, AdaptiveQ0]
