"""ACS's global pheromone update: only the best solution's edges evaporate and receive."""

from __future__ import annotations

import attrs

import acokit
from acokit.validators import one_of
from acokit_plugins import parameters


@attrs.define(kw_only=True)
class ACSGlobalUpdate(acokit.Plugin):
    """``tau_ij <- (1 - rho) tau_ij + rho * Delta_ij`` on the edges of one solution only.

    The solution is the best so far (ACS as published; ``target = "iteration-best"`` is the
    variant the authors studied but did not publish). ``Delta_ij`` comes from the variant's
    ``deposit_amount`` plugin (``Q / L`` with ``inverse-length``): this plugin evaporates
    those edges and selects the solution with weight ``rho``. No other edge evaporates.
    Generic: works on any problem through ``problem.edges_of``.
    """

    name = "acs-global-update"
    claims = frozenset({"evaporation", "deposit_selection"})
    summary = "ACS global update: (1-rho) tau + rho Q/L on the best-so-far edges only"
    source = "Dorigo & Gambardella 1997, IEEE TEC 1(1); ACOTSP global_acs_pheromone_update"

    rho: float = parameters.rho()
    target: str = attrs.field(
        default="best-so-far", validator=one_of("best-so-far", "iteration-best")
    )

    def _solution(self, colony):
        return colony.best if self.target == "best-so-far" else colony.iteration_best

    @acokit.hookimpl
    def acokit_evaporate(self, colony):
        solution = self._solution(colony)
        if solution is not None:
            colony.tau.reshape(-1)[colony.problem.edges_of(solution.route)] *= 1.0 - self.rho
        return True

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        solution = self._solution(colony)
        return [] if solution is None else [(solution, self.rho)]


PLUGINS = [ACSGlobalUpdate]
