"""Ant System's pheromone update: evaporation, every ant deposits, Q / L."""

import attrs
import numpy as np

import acokit
from acokit_plugins import parameters


@attrs.define(kw_only=True)
class Evaporation(acokit.Plugin):
    """``tau <- (1 - rho) * tau`` on every move, once per iteration (rho = evaporation rate)."""

    name = "evaporation"
    claims = frozenset({"evaporation"})
    summary = "tau <- (1 - rho) tau on every move"
    source = "Dorigo et al. 1996; PFACO paper eq. (1)"

    rho: float = parameters.rho()

    @acokit.hookimpl
    def acokit_evaporate(self, colony):
        colony.tau *= 1.0 - self.rho
        return True


@attrs.define(kw_only=True)
class AllAnts(acokit.Plugin):
    """Every successful walk of the iteration deposits once (Ant System, ant-cycle)."""

    name = "all-ants"
    claims = frozenset({"deposit_selection"})
    summary = "every successful ant of the iteration deposits"
    source = "Dorigo et al. 1996"

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        return acokit.Selection(np.flatnonzero(walks.success))


@attrs.define(kw_only=True)
class InverseLength(acokit.Plugin):
    """Each selected solution lays ``Q / L`` on each of its edges (PFACO paper eq. 2)."""

    name = "inverse-length"
    claims = frozenset({"deposit_amount"})
    summary = "deposit Q / L per edge"
    source = "Dorigo et al. 1996; PFACO paper eq. (2)"

    Q: float = parameters.deposit_q()

    @acokit.hookimpl
    def acokit_deposit_amount(self, colony, lengths, turns):
        return self.Q / np.maximum(lengths, 1e-12)


PLUGINS = [Evaporation, AllAnts, InverseLength]
