"""Every hook of acokit, with its contract.

Two plugin managers use these specs:

* the **catalogue** (one per process) calls :func:`acokit_register` on every module found
  in the ``acokit`` entry-point group, so that built-in and third-party packages declare
  their strategy plugins and named variants the same way;
* a **colony** (one per run) holds exactly the plugins of its variant and calls the phase
  hooks below.  Phases run in this order::

      initialize   acokit_initial_pheromone, acokit_heuristic, acokit_initialize   once per run
      for each iteration:
        transition acokit_transition_rule, acokit_transition_factors          once per iteration
        (the problem's walk kernel builds all M walks from those tables)
        post-walk  acokit_post_walk                                           once per iteration
        deposit    acokit_evaporate, acokit_deposit_selection,
                   acokit_deposit_amount, acokit_after_deposit                once per iteration

Hooks are called per phase on whole-colony arrays, never per ant or per step. Arrays over
edges have shape ``(n_nodes, n_slots)``: row ``i`` is node ``i``, column ``s`` its ``s``-th
candidate move (``problem.neighbors[i, s]``, ``-1`` where there is none).

Decision hooks (``firstresult``) have exactly one implementer in a colony: the assembly step
refuses a variant in which two plugins claim the same role, so the first result is the only
one.  Collecting hooks may have any number of implementers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    import numpy as np

    from acokit.catalogue import Registry
    from acokit.colony import Colony, Solution, Walks
    from acokit.kernels import TransitionFactors, TransitionRule

hookspec = pluggy.HookspecMarker("acokit")


@hookspec
def acokit_register(registry: Registry) -> None:
    """Declare strategy plugins and named variants.

    Called once per process on every module of the ``acokit`` entry-point group.

    Args:
        registry: call ``registry.plugin(PluginClass)`` for each strategy plugin class and
            ``registry.variant(name, plugins=[...], description=..., source=...)`` for each
            named composition.
    """


@hookspec(firstresult=True)
def acokit_initial_pheromone(colony: Colony) -> np.ndarray:
    """Role ``initial_pheromone``: the pheromone before the first iteration.

    Called once per run, before :func:`acokit_heuristic`.

    Returns:
        float64 array ``(n_nodes, n_slots)``, finite and ``>= 0``; entries of missing moves
        are ignored.
    """


@hookspec(firstresult=True)
def acokit_heuristic(colony: Colony) -> np.ndarray:
    """Role ``heuristic``: the desirability ``eta`` of every move.

    Called once per run, after :func:`acokit_initial_pheromone`.

    Returns:
        float64 array ``(n_nodes, n_slots)``, finite and ``> 0`` on existing moves.
    """


@hookspec
def acokit_initialize(colony: Colony) -> None:
    """Per-run set-up of any plugin (caches, elite lists, bounds).

    Called once per run after ``colony.tau`` and ``colony.eta`` are set; may modify
    ``colony.tau`` in place.
    """


@hookspec(firstresult=True)
def acokit_transition_rule(colony: Colony) -> TransitionRule:
    """Role ``transition_rule``: how the walk kernel samples moves this iteration.

    Called once per iteration, before the walks.

    Returns:
        a :class:`acokit.TransitionRule` (``alpha``, ``beta``, ``q0`` exploitation
        probability, ACS-style local update ``xi``/``tau0``, dead-end policy, step limit).
    """


@hookspec
def acokit_transition_factors(colony: Colony) -> TransitionFactors | None:
    """Multiplicative factors on the transition weight, from any number of plugins.

    Called once per iteration, before the walks. The kernel's weight of move ``s`` from node
    ``i`` after a move in slot ``p`` is
    ``tau[i, s]**alpha * eta[i, s]**beta * prod(edge)[i, s] * prod(turn)[p, s]``.

    Returns:
        a :class:`acokit.TransitionFactors` with ``edge`` (``(n_nodes, n_slots)``) and/or
        ``turn`` (``(n_slots + 1, n_slots)``, row ``n_slots`` for the first move), or None.
    """


@hookspec
def acokit_post_walk(colony: Colony, walks: Walks) -> None:
    """Refine this iteration's walks in place (re-parenting, loop removal, local search).

    Called once per iteration on all walks, in the order the variant lists the plugins.
    Implementations edit ``walks.routes`` / ``walks.sizes`` and keep every route legal;
    lengths and turns are recomputed by the engine afterwards.
    """


@hookspec(firstresult=True)
def acokit_evaporate(colony: Colony) -> None:
    """Role ``evaporation``: evaporate ``colony.tau`` in place.

    Called once per iteration after the walks are measured and before deposits.
    Return anything but None (e.g. True) to mark the call as handled.
    """


@hookspec(firstresult=True)
def acokit_deposit_selection(colony: Colony, walks: Walks) -> list[tuple[Solution, float]]:
    """Role ``deposit_selection``: which solutions deposit, each with a weight.

    Called once per iteration, after :func:`acokit_evaporate`. ``colony.best`` is already
    updated with this iteration's walks.

    Returns:
        list of ``(solution, weight)``; a solution may appear several times (copies).
    """


@hookspec(firstresult=True)
def acokit_deposit_amount(
    colony: Colony, lengths: np.ndarray, turns: np.ndarray
) -> np.ndarray:
    """Role ``deposit_amount``: pheromone laid per edge by each selected solution.

    Called once per iteration with the selected solutions' lengths ``(n,)`` float64 and
    turn counts ``(n,)`` int64.

    Returns:
        float64 array ``(n,)``; the engine multiplies it by the selection weights and adds it
        to every edge of each solution (``colony.problem.edges_of``).
    """


@hookspec
def acokit_after_deposit(colony: Colony, walks: Walks) -> None:
    """After-deposit work of any plugin: bounds (MMAS), restarts, mutation, penalties.

    Called once per iteration, last. May modify ``colony.tau`` in place.
    """


def _names() -> list[str]:
    return [name for name in globals() if name.startswith("acokit_")]


PHASE_HOOKS: tuple[str, ...] = tuple(n for n in _names() if n != "acokit_register")

