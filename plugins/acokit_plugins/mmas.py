"""MAX-MIN Ant System (Stuetzle & Hoos 2000): one depositor per iteration, trail limits,
re-initialisation or trail smoothing on stagnation.

Two plugins, each switchable on its own: ``mmas-deposit`` (who deposits) and
``mmas-bounds`` (limits and restarts). Both are problem-generic: they use only
``problem.neighbors``, ``problem.edges_of`` and the length estimate of
`acokit_plugins.estimates`.
"""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.ranges import Choice, Float, Int
from acokit.validators import in_range, non_negative, one_of, optional, positive, positive_int
from acokit_plugins import parameters
from acokit_plugins.estimates import length_estimate


def tau_max_of(Q: float, rho: float, length: float) -> float:
    """``Q / (rho L)``, the stationary pheromone of an edge that ``L`` reinforces each time."""
    return Q / (rho * length)


def tau_min_of(tau_max: float, p_best: float, n: int, avg: float) -> float:
    """MMAS eq. 11: ``tau_max (1 - p_dec) / ((avg - 1) p_dec)``, ``p_dec = p_best^(1/n)``.

    ``n`` decisions per solution, ``avg`` options per decision; clamped to ``tau_max`` (also
    when ``avg <= 1``: a single option per decision needs no lower limit below tau_max).
    """
    p_dec = p_best ** (1.0 / max(n, 1))
    if avg <= 1.0:
        return tau_max
    return min(tau_max, tau_max * (1.0 - p_dec) / ((avg - 1.0) * p_dec))


def options_along(neighbors: np.ndarray, route: np.ndarray) -> float:
    """Mean number of moves an ant had at each decision of ``route``: moves of each node
    to nodes not yet on the route (the ant's tabu list when it did not backtrack)."""
    route = np.asarray(route, dtype=np.int64)
    if route.size < 2:
        return 1.0
    position = np.full(neighbors.shape[0], np.iinfo(np.int64).max)
    position[route] = np.arange(route.size)
    targets = neighbors[route[:-1]]
    later = position[np.maximum(targets, 0)] > np.arange(route.size - 1)[:, None]
    return float(((targets >= 0) & later).sum(axis=1).mean())


def branching_factor(tau: np.ndarray, existing: np.ndarray, lam: float, per_node: int = 1) -> float:
    """Mean lambda-branching factor over nodes whose moves carry different pheromone.

    Per node: the number of moves with ``tau > min + lam (max - min)``, over ``per_node``,
    the dominant moves a converged colony has at a node: 1 where pheromone is directed (a
    grid path leaves each of its cells by one move), 2 where it is symmetric (a tour
    reinforces both of a city's edges; ACOTSP's ``node_branching`` divides by 2n for
    this). Nodes whose moves are all equal (never reinforced) are left out; 1.0 means
    converged; inf when no node is differentiated. Args: ``(N, S)`` arrays.
    """
    rows = existing.any(axis=1)
    tau, existing = tau[rows], existing[rows]
    lo = np.where(existing, tau, np.inf).min(axis=1)
    hi = np.where(existing, tau, -np.inf).max(axis=1)
    differentiated = hi > lo
    if not differentiated.any():
        return float("inf")
    cutoff = (lo + lam * (hi - lo))[:, None]
    counts = (existing & (tau > cutoff)).sum(axis=1)
    return float(counts[differentiated].mean()) / per_node


@attrs.define(kw_only=True)
class MMASDeposit(acokit.Plugin):
    """One solution deposits per iteration: the iteration-best, but every ``u_gb``-th
    iteration the restart-best (best since the last restart of ``mmas-bounds``, or the
    best so far when the variant never restarts).

    ``schedule = "fixed"``: u_gb as given (ACOTSP without local search: 25).
    ``schedule = "ls"``: ACOTSP's schedule with local search, u_gb = 25, 5, 3, 2, 1 as the
    run ages since the last restart (< 25, < 75, < 125, < 250 iterations, later), and with
    u_gb = 1 the best so far deposits once the restart-best is 50 iterations old.
    Iterations count from 1 here, as in ACOTSP.
    """

    name = "mmas-deposit"
    claims = frozenset({"deposit_selection"})
    summary = "MMAS: iteration-best deposits, restart-best every u_gb-th iteration"
    source = "Stuetzle & Hoos 2000, FGCS 16(8); ACOTSP mmas_update"

    u_gb: int = attrs.field(default=25, validator=positive_int, metadata={"range": Int(1, 50)})
    schedule: str = attrs.field(default="fixed", validator=one_of("fixed", "ls"))
    restart_best: acokit.Solution | None = attrs.field(init=False, default=None)
    _found_at: int = attrs.field(init=False, default=0)
    _restarts_seen: int = attrs.field(init=False, default=0)

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        self._forget_on_restart(colony)
        if colony.iteration_best is not None and colony.iteration_best.better_than(
            self.restart_best
        ):
            self.restart_best, self._found_at = colony.iteration_best, colony.iteration
        chosen = self._choose(colony)
        return [] if chosen is None else [(chosen, 1.0)]

    def _forget_on_restart(self, colony) -> None:
        bounds = colony.plugins.get("mmas-bounds")
        restarts = len(bounds.restarts) if bounds is not None else 0
        if restarts > self._restarts_seen:
            self._restarts_seen, self.restart_best = restarts, None

    def _choose(self, colony):
        t = colony.iteration + 1
        u_gb = self.u_gb if self.schedule == "fixed" else self._ls_u_gb(colony)
        if t % u_gb:
            return colony.iteration_best
        if u_gb == 1 and colony.iteration - self._found_at > 50:
            return colony.best
        return self.restart_best

    def _ls_u_gb(self, colony) -> int:
        bounds = colony.plugins.get("mmas-bounds")
        since = colony.iteration - (bounds.restarts[-1] if bounds and bounds.restarts else 0)
        for limit, u in ((25, 25), (75, 5), (125, 3), (250, 2)):
            if since < limit:
                return u
        return 1


@attrs.define(kw_only=True)
class MMASBounds(acokit.Plugin):
    """Trail limits ``tau_min <= tau <= tau_max`` after every deposit, plus restarts.

    ``tau_max = Q / (rho L_bs)``, recomputed whenever the best-so-far length ``L_bs``
    improves (before any success: ``L_hat``, the length estimate). ``tau_min`` by MMAS
    eq. 11 with ``p_best``; grid adaptation (a guess, ACO_VARIANTS.md 2.4): ``n`` = moves
    of the best route and ``avg`` = mean options per decision observed along it, instead
    of the TSP's n cities and n/2. ``avg`` may be fixed, and ``tau_min_ratio`` replaces the
    formula by ``tau_max * ratio`` (grid codes use 1/100 or 1/500).

    Stagnation (ACOTSP): every ``check_every`` iterations, if the lambda-branching factor is
    below ``branching_limit`` and the restart-best has not improved for more than
    ``stagnation`` iterations, ``restart = "reinit"`` resets every move to ``tau_max``;
    ``"smooth"`` applies pheromone trail smoothing ``tau += delta (tau_max - tau)``;
    ``"off"`` never restarts. ACOTSP's constants (100, 1.00001, 250) never fire within the
    paper's 10-20 iterations: lower them to study restarts.
    """

    name = "mmas-bounds"
    summary = "MMAS trail limits tau_min..tau_max (tau_max = Q/(rho L_bs)), restart or PTS"
    source = "Stuetzle & Hoos 2000, FGCS 16(8); ACOTSP; grid adaptation of tau_min is ours"

    Q: float = parameters.deposit_q()
    rho: float = parameters.rho(log=True)
    p_best: float = attrs.field(
        default=0.05, validator=in_range(0, 1), metadata={"range": Float(0.001, 0.5, log=True)}
    )
    avg: float | None = attrs.field(default=None, validator=optional(positive))
    tau_min_ratio: float | None = attrs.field(
        default=None, validator=optional(in_range(0, 1, high_open=False))
    )
    restart: str = attrs.field(
        default="reinit",
        validator=one_of("reinit", "smooth", "off"),
        metadata={"range": Choice(("reinit", "smooth", "off"))},
    )
    check_every: int = attrs.field(default=100, validator=positive_int)
    branching_limit: float = attrs.field(default=1.00001, validator=non_negative)
    stagnation: int = attrs.field(default=250, validator=non_negative)
    lam: float = attrs.field(default=0.05, validator=in_range(0, 1))
    delta: float = attrs.field(default=0.5, validator=in_range(0, 1, high_open=False))
    tau_max: float = attrs.field(init=False, default=0.0)
    tau_min: float = attrs.field(init=False, default=0.0)
    restarts: list = attrs.field(init=False, factory=list)
    _bounded_by: acokit.Solution | None = attrs.field(init=False, default=None)
    _restart_best: acokit.Solution | None = attrs.field(init=False, default=None)
    _improved_at: int = attrs.field(init=False, default=0)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        p = colony.problem
        length, moves = length_estimate(p)
        existing = p.neighbors >= 0
        options = existing.sum(axis=1)
        avg = float(options[options > 0].mean()) - 1.0 if existing.any() else 1.0
        self._set_limits(length, moves, avg)

    @acokit.hookimpl
    def acokit_after_deposit(self, colony, walks):
        if colony.best is not None and colony.best is not self._bounded_by:
            self._bounded_by = colony.best
            route = colony.best.route
            observed = options_along(colony.problem.neighbors, route)
            self._set_limits(colony.best.length, route.size - 1, observed)
        self._track_restart_best(colony)
        self.clip(colony)
        if self._stagnated(colony):
            self.restart_trails(colony)

    def _set_limits(self, length: float, moves: int, observed_avg: float) -> None:
        self.tau_max = tau_max_of(self.Q, self.rho, max(length, 1e-12))
        if self.tau_min_ratio is not None:
            self.tau_min = self.tau_max * self.tau_min_ratio
        else:
            avg = observed_avg if self.avg is None else self.avg
            self.tau_min = tau_min_of(self.tau_max, self.p_best, moves, avg)

    def clip(self, colony) -> None:
        """Clip every existing move's pheromone into ``[tau_min, tau_max]``."""
        existing = colony.problem.neighbors >= 0  # in place: no copies of the masked values
        np.clip(colony.tau, self.tau_min, self.tau_max, out=colony.tau, where=existing)

    def _track_restart_best(self, colony) -> None:
        if colony.iteration_best is not None and colony.iteration_best.better_than(
            self._restart_best
        ):
            self._restart_best, self._improved_at = colony.iteration_best, colony.iteration

    def _stagnated(self, colony) -> bool:
        if self.restart == "off" or (colony.iteration + 1) % self.check_every:
            return False
        if colony.iteration - self._improved_at <= self.stagnation:
            return False
        existing = colony.problem.neighbors >= 0
        per_node = 2 if colony.problem.kind == "tsp" else 1  # symmetric pheromone
        return branching_factor(colony.tau, existing, self.lam, per_node) < self.branching_limit

    def restart_trails(self, colony) -> None:
        """Re-initialise (``reinit``) or smooth (``smooth``) every move towards tau_max."""
        existing = colony.problem.neighbors >= 0
        if self.restart == "reinit":
            colony.tau[existing] = self.tau_max
        else:
            colony.tau[existing] += self.delta * (self.tau_max - colony.tau[existing])
        self.restarts.append(colony.iteration)
        self._restart_best, self._improved_at = None, colony.iteration


PLUGINS = [MMASDeposit, MMASBounds]
