"""The composition matrix: every built-in initializer x transition rule x refinement x
deposit rule either runs and returns legal paths, or is refused at assembly saying why."""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest

import acokit
from acokit.grid import Grid, GridProblem, astar

#: 8 x 6 with a U-shaped trap between start and goal: ants dead-end, paths detour.
MAP = """\
........
..@@@@..
.....@..
.@...@..
.@@@@@..
........"""

INITIALIZERS = [
    "uniform-init", "inverse-distance-init", "length-estimate-init", "ncaaco-init",
    "iaco-sfla-init", "msaaco-init", "ihmaco-init", "adpi",
]  # fmt: skip

TRANSITIONS = {
    "as": ["random-proportional"],
    "as-kill": [("random-proportional", {"dead_end": "kill"})],
    "acs": ["pseudo-random-proportional"],
    "adaptive-q0": ["adaptive-q0"],
    "ihmaco": ["ihmaco-transition", "ihmaco-direction", "ihmaco-turn"],
}

REFINEMENTS = {"none": [], "ltos": ["ltos"], "penalise": ["dead-end-penalty"]}

#: Deposit rules: evaporation + selection (+ bounds), and the deposit amount they use
#: unless a refinement brings its own (LTOS's Q/(L+Turn)).
DEPOSITS = {
    "as": (["evaporation", "all-ants"], "inverse-length"),
    "eas": (["evaporation", "elitist"], "inverse-length"),
    "asrank": (["evaporation", "rank-based"], "inverse-length"),
    "mmas": (["evaporation", "mmas-deposit", "mmas-bounds"], "inverse-length"),
    "acs": (["acs-global-update"], "inverse-length"),
    "bwas": (["evaporation", "best-worst"], "inverse-length"),
    "psprs": (["evaporation", "psprs"], "inverse-length"),
    "ihmaco": (["ihmaco-evaporation", "all-ants"], "ihmaco-fitness"),
}


def plugins_of(init, transition, refinement, deposit) -> list:
    kept, amount = DEPOSITS[deposit]
    brings_amount = refinement == "ltos"
    # A deposit rule tied to its own amount (IHMACO's fitness) keeps it: with LTOS that is
    # two deposit amounts, which assembly must refuse.
    own_amount = [] if brings_amount and amount == "inverse-length" else [amount]
    return [init, "edge-heuristic", *TRANSITIONS[transition], *REFINEMENTS[refinement],
            *kept, *own_amount]  # fmt: skip


def conflicts(plugins: list) -> list[str]:
    """Roles claimed by more than one plugin of the list."""
    reg = acokit.catalogue()
    names = [p if isinstance(p, str) else p[0] for p in plugins]
    counts = Counter(role for n in names for role in reg.plugin_class(n).claims)
    return sorted(role for role, count in counts.items() if count > 1)


@pytest.fixture(scope="module")
def problem():
    p = GridProblem(Grid.from_ascii(MAP), (0, 0), (7, 5))
    return p, astar(p)[0]


def check_run(problem, optimum, plugins, label) -> list[str]:
    result = acokit.run(problem, plugins, ants=5, iterations=3, seed=7)
    errors = []
    if not (np.isfinite(result.pheromone).all() and (result.pheromone >= 0).all()):
        errors.append(f"{label}: pheromone not finite and >= 0")
    if result.success:
        if not problem.is_legal(result.route):
            errors.append(f"{label}: illegal route")
        if result.length < optimum - 1e-9:
            errors.append(f"{label}: shorter than A*")
    elif "kill" not in label:
        errors.append(f"{label}: no path although backtracking ants always reach the goal")
    return errors


def check_refusal(problem, plugins, roles, label) -> list[str]:
    with pytest.raises(acokit.ConfigError) as refused:
        acokit.run(problem, plugins, ants=5, iterations=3, seed=7)
    message = str(refused.value)
    if not any(f"both claim role '{r}'" in message for r in roles) or "keep one" not in message:
        return [f"{label}: unclear refusal: {message}"]
    return []


@pytest.mark.parametrize("init, transition", list(itertools.product(INITIALIZERS, TRANSITIONS)))
def test_every_composition_runs_legally_or_is_refused_clearly(problem, init, transition):
    p, optimum = problem
    errors, ran = [], 0
    for refinement, deposit in itertools.product(REFINEMENTS, DEPOSITS):
        plugins = plugins_of(init, transition, refinement, deposit)
        label = f"{init} + {transition} + {refinement} + {deposit}"
        roles = conflicts(plugins)
        if roles:
            errors += check_refusal(p, plugins, roles, label)
        else:
            errors += check_run(p, optimum, plugins, label)
            ran += 1
    assert not errors, "\n".join(errors)
    assert ran == len(REFINEMENTS) * len(DEPOSITS) - 1  # only LTOS + IHMACO's fitness clash


@pytest.mark.parametrize("first, second", list(itertools.combinations(DEPOSITS, 2)))
def test_two_deposit_rules_in_one_variant_are_refused_naming_both(problem, first, second):
    p, _ = problem
    plugins = ["uniform-init", "edge-heuristic", "random-proportional"]
    for name in (first, second):
        kept, amount = DEPOSITS[name]
        plugins += [n for n in [*kept, amount] if n not in plugins]
    roles = conflicts(plugins)
    assert roles, f"{first} + {second} share no role"
    with pytest.raises(acokit.ConfigError, match="both claim role") as refused:
        acokit.run(p, plugins, ants=3, iterations=1, seed=0)
    message = str(refused.value)
    names = [n for n in plugins if isinstance(n, str)]
    clashing = [n for n in names if acokit.catalogue().plugin_class(n).claims & set(roles)]
    assert sum(f"'{n}'" in message for n in clashing) >= 2, message


def test_a_variant_without_a_deposit_rule_is_refused_with_what_exists(problem):
    p, _ = problem
    with pytest.raises(acokit.ConfigError, match="no plugin for role 'deposit_selection'") as e:
        acokit.run(p, ["uniform-init", "edge-heuristic", "random-proportional", "evaporation",
                       "inverse-length"], ants=3, iterations=1)  # fmt: skip
    for offered in ("elitist", "rank-based", "mmas-deposit", "best-worst", "acs-global-update"):
        assert offered in str(e.value)
