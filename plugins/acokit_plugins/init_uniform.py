"""Uniform initial pheromone: the same constant on every move."""

import attrs
import numpy as np

import acokit
from acokit_plugins import parameters


@attrs.define(kw_only=True)
class UniformInit(acokit.Plugin):
    """``tau0_ij = tau0`` on every move.

    Source: Ant System (Dorigo, Maniezzo, Colorni 1996), which leaves the constant open.
    """

    name = "uniform-init"
    claims = frozenset({"initial_pheromone"})
    summary = "the same initial pheromone tau0 on every move"
    source = "Dorigo et al. 1996 (constant left open; 1 here)"

    tau0: float = parameters.initial_tau0()

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        return np.full((p.n_nodes, p.n_slots), self.tau0)


PLUGINS = [UniformInit]
