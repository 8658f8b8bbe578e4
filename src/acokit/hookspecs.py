"""Every hook of acokit, with its contract.

Two plugin managers use these specs:

* the **catalogue** (one per process) calls `acokit_register` on every module found
  in the ``acokit`` entry-point group, so that built-in and third-party packages declare
  their strategy plugins and named variants the same way (its spec lives in
  `acokit.catalogue`, which calls it);
* a **colony** (one per run) holds exactly the plugins of its variant and calls the phase
  hooks below, each with the colony as a [`ColonyView`][acokit.problem.ColonyView].  Phases run in this order:

```text
initialize     acokit_initial_pheromone, acokit_heuristic, acokit_initialize   once per run
for each iteration:
  construction acokit_construction, acokit_walk_steps,
               acokit_transition_factors                                once per iteration
               then the problem's walk kernel, composed with the plugins'
               compiled step functions, builds all M walks
  post-walk    acokit_post_walk                                         once per iteration
  deposit      acokit_evaporate, acokit_deposit_selection,
               acokit_deposit_amount, acokit_after_deposit              once per iteration
```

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

from acokit.catalogue import acokit_register

if TYPE_CHECKING:
    import numpy as np

    from acokit.construction import WalkPart
    from acokit.kernels import TransitionFactors
    from acokit.problem import ColonyView
    from acokit.walks import Selection, Solution, Walks

hookspec = pluggy.HookspecMarker("acokit")


@hookspec(firstresult=True)
def acokit_initial_pheromone(colony: ColonyView) -> np.ndarray:
    """Role ``initial_pheromone``: the pheromone before the first iteration.

    Called once per run, before `acokit_heuristic`.

    Returns:
        float64 array ``(n_nodes, n_slots)``, finite and ``>= 0``; entries of missing moves
        are ignored.
    """


@hookspec(firstresult=True)
def acokit_heuristic(colony: ColonyView) -> np.ndarray:
    """Role ``heuristic``: the desirability ``eta`` of every move.

    Called once per run, after `acokit_initial_pheromone`.

    Returns:
        float64 array ``(n_nodes, n_slots)``, finite and ``> 0`` on existing moves.
    """


@hookspec
def acokit_initialize(colony: ColonyView) -> None:
    """Per-run set-up of any plugin (caches, elite lists, bounds).

    Called once per run after ``colony.tau`` and ``colony.eta`` are set; may modify
    ``colony.tau`` in place.
    """


@hookspec(firstresult=True)
def acokit_construction(colony: ColonyView) -> WalkPart:
    """Role ``construction``: the rule every ant follows at every step of its walk.

    Called once per iteration, before the walks (usually through [`acokit.Rule`][acokit.Rule]).

    Returns:
        an [`acokit.WalkPart`][acokit.WalkPart]: the rule's compiled step functions (``steps``: the
        weight of each candidate move, the choice among them, what happens at a dead end,
        optionally per-ant state, steps at the start and end of a walk and after each move),
        this iteration's ``params`` (read as ``P.name`` in the steps), the heuristic's
        exponent ``beta`` and the step limit ``max_steps``.
    """


@hookspec
def acokit_walk_steps(colony: ColonyView) -> WalkPart | None:
    """Steps of any number of plugins inside every walk, beside the construction rule's.

    Called once per iteration, before the walks. A plugin's steps may run when an ant
    starts (``begin``), after each move (``moved``: LTOS re-parents there), when an ant's
    walk ends (``end``) and once per call (``prepare``), in variant order after the rule's;
    they may keep per-ant state. The weight, choice and dead-end steps are the rule's alone.

    Returns:
        an [`acokit.WalkPart`][acokit.WalkPart], or None to add nothing this iteration.
    """


@hookspec
def acokit_transition_factors(colony: ColonyView) -> TransitionFactors | None:
    """Multiplicative factors on the transition weight, from any number of plugins.

    Called once per iteration, before the walks. The walk's step functions see the product
    of every edge factor in ``ctx.eta_beta = eta**beta * prod(edge)`` and of every turn
    factor in ``ctx.turn``; the standard rule's weight of move ``s`` from node ``i`` after a
    move in slot ``p`` is ``tau[i, s]**alpha * eta_beta[i, s] * turn[p, s]``.

    Returns:
        a [`acokit.TransitionFactors`][acokit.TransitionFactors] with ``edge``
        (``(n_nodes, n_slots)``) and/or ``turn`` (``(n_slots + 1, n_slots)``, row
        ``n_slots`` for the first move), or None.
    """


@hookspec
def acokit_post_walk(colony: ColonyView, walks: Walks) -> None:
    """Refine this iteration's walks in place (re-parenting, loop removal, local search).

    Called once per iteration on all walks, in the order the variant lists the plugins.
    Implementations edit ``walks.routes`` / ``walks.sizes`` and keep every route legal;
    lengths and turns are recomputed by the engine afterwards.
    """


@hookspec(firstresult=True)
def acokit_evaporate(colony: ColonyView) -> None:
    """Role ``evaporation``: evaporate ``colony.tau`` in place.

    Called once per iteration after the walks are measured and before deposits.
    Return anything but None (e.g. True) to mark the call as handled.
    """


@hookspec(firstresult=True)
def acokit_deposit_selection(
    colony: ColonyView, walks: Walks
) -> Selection | list[tuple[Solution, float]]:
    """Role ``deposit_selection``: which solutions deposit, each with a weight.

    Called once per iteration, after `acokit_evaporate`. ``colony.best`` is already
    updated with this iteration's walks.

    Returns:
        a [`Selection`][acokit.Selection]: walks of this iteration by index with their
        weights, then kept solutions with theirs; or a list of ``(solution, weight)``. A
        solution may appear several times (copies).
    """


@hookspec(firstresult=True)
def acokit_deposit_amount(colony: ColonyView, lengths: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """Role ``deposit_amount``: pheromone laid per edge by each selected solution.

    Called once per iteration with the selected solutions' lengths ``(n,)`` float64 and
    turn counts ``(n,)`` int64.

    Returns:
        float64 array ``(n,)``; the engine multiplies it by the selection weights and adds it
        to every edge of each solution (``colony.problem.edges_of``).
    """


@hookspec
def acokit_after_deposit(colony: ColonyView, walks: Walks) -> None:
    """After-deposit work of any plugin: bounds (MMAS), restarts, mutation, penalties.

    Called once per iteration, last. May modify ``colony.tau`` in place.
    """


def _names() -> list[str]:
    return [name for name in globals() if name.startswith("acokit_")]


PHASE_HOOKS: tuple[str, ...] = tuple(n for n in _names() if n != "acokit_register")

__all__ = ["acokit_register", *PHASE_HOOKS]
