"""What the transition phase hands to a problem's walk kernel, and generic array kernels."""

from __future__ import annotations

import math

import attrs
import numpy as np

from acokit.errors import ConfigError

DEAD_END_POLICIES = ("backtrack", "kill")


def _check(name: str, ok: bool, rule: str, value: object) -> None:
    if not ok:
        raise ConfigError(f"transition rule '{name}' must be {rule}: {value!r}")


@attrs.frozen
class TransitionRule:
    """How the walk kernel samples every ant's next move during one iteration.

    Attributes:
        alpha, beta: exponents of pheromone and heuristic.
        q0: probability of taking the best move outright (ACS pseudo-random rule); 0 = AS.
        xi: ACS local update ``tau <- (1 - xi) * tau + xi * tau0_local`` on each move; 0 = off.
        tau0_local: target of the local update.
        dead_end: ``"backtrack"`` (pop the dead cell, keep it tabu, choose again) or
            ``"kill"`` (the walk ends unsuccessfully).
        max_steps: step limit per walk (moves plus backtracks); None = the problem's default.
    """

    alpha: float = 1.0
    beta: float = 3.0
    q0: float = 0.0
    xi: float = 0.0
    tau0_local: float = 0.0
    dead_end: str = "backtrack"
    max_steps: int | None = None

    def __attrs_post_init__(self) -> None:
        for name in ("alpha", "beta", "q0", "xi", "tau0_local"):
            v = getattr(self, name)
            _check(name, isinstance(v, int | float) and math.isfinite(v), "finite", v)
        _check("q0", 0 <= self.q0 <= 1, "in [0, 1]", self.q0)
        _check("xi", 0 <= self.xi < 1, "in [0, 1)", self.xi)
        _check("dead_end", self.dead_end in DEAD_END_POLICIES, "backtrack or kill", self.dead_end)
        _check("max_steps", self.max_steps is None or self.max_steps >= 1, ">= 1", self.max_steps)


@attrs.frozen
class TransitionFactors:
    """Multiplicative transition factors from one plugin (see ``acokit_transition_factors``).

    Attributes:
        edge: ``(n_nodes, n_slots)`` factor per move, or None.
        turn: ``(n_slots + 1, n_slots)`` factor per (previous slot, next slot), row
            ``n_slots`` used for the first move; or None. Only problems with headings use it.
    """

    edge: np.ndarray | None = None
    turn: np.ndarray | None = None


def combine_factors(
    factors: list[TransitionFactors], n_nodes: int, n_slots: int
) -> tuple[np.ndarray | None, np.ndarray]:
    """Product of all edge factors (None when there are none) and of all turn factors."""
    edge = None
    turn = np.ones((n_slots + 1, n_slots))
    for f in factors:
        if f.edge is not None:
            edge = f.edge.astype(np.float64) if edge is None else edge * f.edge
        if f.turn is not None:
            turn = turn * f.turn
    if edge is not None and edge.shape != (n_nodes, n_slots):
        raise ConfigError(f"edge factor must have shape {(n_nodes, n_slots)}: {edge.shape}")
    return edge, turn


def deposit(tau: np.ndarray, edges: np.ndarray, amounts: np.ndarray) -> None:
    """Add ``amounts[k]`` to ``tau.flat[edges[k]]`` for every k, repeated edges summed."""
    flat = tau.reshape(-1)
    flat += np.bincount(edges, weights=amounts, minlength=flat.size)
