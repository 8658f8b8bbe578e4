"""Transition factors (what any plugin multiplies into the walk's weights) and the deposit."""

from __future__ import annotations

import attrs
import numpy as np
from numba import njit

from acokit.errors import ConfigError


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
    edges = np.ascontiguousarray(edges, dtype=np.int64)
    amounts = np.ascontiguousarray(amounts, dtype=np.float64)
    if edges.ndim != 1 or edges.shape != amounts.shape:
        raise ValueError(f"edges {edges.shape} and amounts {amounts.shape} must be 1-d, one length")
    if not (tau.flags.c_contiguous and tau.flags.writeable and tau.dtype == np.float64):
        if edges.size and (edges.min() < 0 or edges.max() >= tau.size):
            raise ValueError(f"edge index out of range [0, {tau.size})")
        tau += np.bincount(edges, weights=amounts, minlength=tau.size).reshape(tau.shape)
        return
    flat = tau.reshape(-1)
    # Same sums as ``flat += np.bincount(edges, amounts)`` (each edge's amounts added in order,
    # then once to tau), touching only the deposited edges instead of all n_nodes x n_slots.
    _deposit_sparse(flat, edges, amounts, np.zeros(flat.size))


@njit(cache=True, nogil=True)
def _deposit_sparse(flat, edges, amounts, scratch):
    # per edge: sum its amounts in order of appearance (as np.bincount does), then add once
    for i in range(edges.size):
        if edges[i] < 0 or edges[i] >= flat.size:
            raise ValueError("edge index out of range")
    for i in range(edges.size):
        scratch[edges[i]] += amounts[i]
    for i in range(edges.size):
        e = edges[i]
        v = scratch[e]
        if v != 0.0:  # adding 0.0 changes nothing; a repeated edge was added already
            flat[e] += v
            scratch[e] = 0.0
