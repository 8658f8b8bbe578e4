"""A new initial-pheromone strategy: a corridor along the start-goal segment."""

import attrs
import numpy as np

import acokit
from acokit.ranges import Float
from acokit.validators import non_negative, positive


def segment_distance(xy: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> np.ndarray:
    """Euclidean distance of each point of ``xy`` (n, 2) to the segment a-b."""
    a_, b_ = np.asarray(a, float), np.asarray(b, float)
    ab = b_ - a_
    denom = float(ab @ ab)
    t = np.zeros(len(xy)) if denom == 0 else np.clip((xy - a_) @ ab / denom, 0.0, 1.0)
    return np.hypot(*(xy - (a_ + t[:, None] * ab)).T)


@attrs.define(kw_only=True)
class CorridorInit(acokit.Plugin):
    """``tau0_ij = tau0 * (floor + exp(-d(j, SE)^2 / (2 sigma^2)))`` on every legal move.

    ``d(j, SE)`` is the distance of the move's target cell centre to the start-goal segment:
    a Gaussian corridor of width ``sigma`` cells along the straight line, never below
    ``tau0 * floor`` elsewhere so that detours stay possible. 0 on missing moves.
    """

    name = "corridor-init"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = "Gaussian corridor of pheromone along the start-goal segment (example package)"
    source = "acokit-example-plugin"

    tau0: float = attrs.field(default=1.0, validator=positive)
    sigma: float = attrs.field(default=2.0, validator=positive,
        metadata={"range": Float(0.5, 8.0, log=True)})
    floor: float = attrs.field(default=0.1, validator=non_negative,
        metadata={"range": Float(0.0, 1.0)})

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        d = segment_distance(p.xy(np.arange(p.n_nodes)).astype(float), p.start_xy, p.goal_xy)
        cell = self.tau0 * (self.floor + np.exp(-(d**2) / (2 * self.sigma**2)))
        target = np.where(p.neighbors >= 0, p.neighbors, 0)
        return np.where(p.neighbors >= 0, cell[target], 0.0)
