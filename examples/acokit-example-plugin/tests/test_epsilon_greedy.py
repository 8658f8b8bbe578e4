"""epsilon-greedy: acokit's conformance checks, the distribution of its choices, and its use
by name from a TOML composition on the command line."""

import json
import re
import subprocess
import sys
from collections import namedtuple
from pathlib import Path

import attrs
import numpy as np
import pytest
from acokit_example import EpsilonGreedy
from acokit_example.epsilon_greedy import epsilon_weight
from scipy.stats import binomtest, chisquare

import acokit
from acokit.grid import Grid, GridProblem
from acokit.sampling import rng_pointers
from acokit.testing import TRAP_MAP, PluginConformance

PACKAGE = Path(__file__).resolve().parents[1]
VARIANT_TOML = PACKAGE / "variants" / "pfaco-epsilon.toml"
GRID20 = PACKAGE.parents[0] / "maps" / "grid20.map"

#: A wall west of the start, so that some of its 8 moves are illegal.
OPEN_MAP = """\
.......
.......
..@....
..@....
.......
......."""
START, GOAL = (3, 2), (6, 5)


class TestEpsilonGreedy(PluginConformance):
    plugin_class = EpsilonGreedy
    params = {"epsilon": 0.3}  # noqa: RUF012 (PluginConformance reads it)


class TestEpsilonGreedyInAS(PluginConformance):
    plugin_class = EpsilonGreedy
    base_variant = "as"
    params = {"epsilon": 1.0}  # noqa: RUF012


def test_registered_through_the_entry_point():
    reg = acokit.catalogue()
    assert reg.plugins["epsilon-greedy"].origin.startswith("acokit-example-plugin")
    assert "construction" in EpsilonGreedy.claims


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), "0.1", True])
def test_epsilon_outside_zero_one_is_refused_in_one_line(bad):
    with pytest.raises(acokit.ConfigError, match=r"^'epsilon' of plugin 'epsilon-greedy' must be"):
        EpsilonGreedy.from_params({"epsilon": bad})


# --- the step function alone, on a hand-made walk state --------------------------------

Ctx = namedtuple("Ctx", "table turn rng")
P = namedtuple("P", "epsilon")
TABLE = np.array([[2.0, 0.0, 1.0, 4.0, 0.5]])


def step_weights(epsilon, n_steps, seed, plain=False):
    """The weights of node 0's five slots (after no move: turn row 5) in ``n_steps`` steps
    of ant 0, and the generator's next draw afterwards."""
    generator = np.random.default_rng(seed)
    ctx = Ctx(table=TABLE, turn=np.ones((6, 5)), rng=rng_pointers(generator))
    A = np.rec.array(np.zeros(1, dtype=[("explore", np.float64)]))
    weight = epsilon_weight.py_func if plain else epsilon_weight
    out = np.array([
        [weight(ctx, P(epsilon), A, 0, 0, 5, s) for s in range(5)] for _ in range(n_steps)
    ])  # fmt: skip
    return out, generator.random()


def test_exploring_steps_weigh_every_slot_one_and_toss_one_coin_each():
    weights, after = step_weights(1.0, 3, seed=1)
    assert (weights == 1.0).all()
    draws = np.random.default_rng(1).random(4)
    assert after == draws[3]  # exactly one draw per step


def test_epsilon_zero_gives_the_as_weights_and_draws_nothing():
    weights, after = step_weights(0.0, 3, seed=2)
    assert (weights == TABLE).all()
    assert after == np.random.default_rng(2).random()


def test_steps_explore_with_probability_epsilon():
    weights, _ = step_weights(0.3, 4000, seed=3)
    exploring = (weights == 1.0).all(axis=1)
    assert ((weights == TABLE) | exploring[:, None]).all()  # each step all 1 or all AS
    assert binomtest(int(exploring.sum()), exploring.size, 0.3).pvalue > 1e-3


def test_compiled_and_plain_python_weigh_alike():
    for epsilon in (0.0, 0.4, 1.0):
        compiled, plain = step_weights(epsilon, 300, 4), step_weights(epsilon, 300, 4, plain=True)
        assert np.array_equal(compiled[0], plain[0]) and compiled[1] == plain[1]


# --- in the walk: the first move of many one-step ants ----------------------------------

#: START's legal moves on OPEN_MAP, by hand: the wall takes W and SW, and NW would cut the
#: wall's corner (acokit's default corner rule, "strict"). Targets and AS weights (uniform
#: tau, eta = 1 / d, beta = 3: a diagonal weighs 2 ** -1.5 of a straight move), but the
#: move to (3, 1), whose pheromone the test sets to 0: legal, yet of weight 0.
FIRST_MOVES = {(4, 2): 1.0, (4, 3): 2**-1.5, (3, 3): 1.0, (3, 1): 0.0, (4, 1): 2**-1.5}


def first_move_counts(epsilon, n_ants=20_000, seed=4):
    """How many of ``n_ants`` one-step ants from START take each move of FIRST_MOVES."""
    problem = GridProblem(Grid.from_ascii(OPEN_MAP), START, GOAL)
    legal = problem.neighbors[problem.start]
    assert sorted(legal[legal >= 0]) == sorted(problem.node(xy) for xy in FIRST_MOVES)
    variant = acokit.catalogue().get_variant("as").with_plugin(
        ("epsilon-greedy", {"epsilon": epsilon, "max_steps": 1})
    )
    colony = acokit.Colony.build(problem, variant, n_ants, 1, seed=seed)
    colony.initialize()
    colony.tau[problem.start, legal == problem.node((3, 1))] = 0.0
    firsts = colony.step().routes[:, 1]
    targets = [problem.node(xy) for xy in FIRST_MOVES]
    assert np.isin(firsts, targets).all(), "a first move that is not legal"
    return np.array([(firsts == t).sum() for t in targets])


def proportional():
    w = np.array(list(FIRST_MOVES.values()))
    return w / w.sum()


@pytest.mark.parametrize("epsilon", [1.0, 0.5, 0.0])
def test_first_moves_follow_the_mixture(epsilon):
    """p(move) = epsilon / n_legal + (1 - epsilon) * w / sum(w), chi-square over 20000 ants."""
    counts = first_move_counts(epsilon)
    expected = epsilon / len(FIRST_MOVES) + (1 - epsilon) * proportional()
    seen = expected > 0
    assert (counts[~seen] == 0).all()  # at epsilon 0 the zero-weight move is never taken
    assert chisquare(counts[seen], f_exp=counts.sum() * expected[seen]).pvalue > 1e-3, counts


def test_the_walk_test_tells_uniform_from_proportional():
    """The test above can fail: at epsilon 0 the moves are far from uniform."""
    assert chisquare(first_move_counts(0.0)).pvalue < 1e-9


# --- epsilon = 0 is random-proportional, bit for bit ------------------------------------


def walks_of(variant, iterations=4, seed=7):
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    colony = acokit.Colony.build(problem, variant, 12, iterations, seed=seed)
    colony.initialize()
    out = []
    for iteration in range(iterations):
        colony.iteration = iteration
        walks = colony.step()
        out.append((walks.routes.copy(), walks.sizes.copy(), walks.success.copy()))
    return out, colony.tau.copy()


def same_walks(a, b):
    return all(
        np.array_equal(x, y) for wa, wb in zip(a[0], b[0], strict=True)
        for x, y in zip(wa, wb, strict=True)
    ) and np.array_equal(a[1], b[1])  # fmt: skip


@pytest.mark.parametrize("base", ["pfaco", "as"])
def test_epsilon_zero_walks_like_random_proportional(base):
    reference = acokit.catalogue().get_variant(base)
    assert "random-proportional" in reference.names()
    zero = reference.with_plugin(("epsilon-greedy", {"epsilon": 0.0}))
    assert "random-proportional" not in zero.names()
    assert same_walks(walks_of(reference), walks_of(zero))
    some = reference.with_plugin(("epsilon-greedy", {"epsilon": 0.2}))
    assert not same_walks(walks_of(reference), walks_of(some))  # the comparison can fail


def first_walks(problem, variant, python, seed=11):
    """One iteration's walks (and the generator's next draw) of a fresh colony, the rule's
    steps compiled or run as plain Python."""
    colony = acokit.Colony.build(problem, variant, 8, 1, seed=seed)
    colony.initialize()
    rule, *others = [colony.hooks.construction(colony), *colony.hooks.walk_steps(colony)]
    rule = attrs.evolve(rule, steps=rule.steps.replace(python=python))
    walks = problem.construct(colony, [rule, *others], None, None)  # pfaco has no factors
    return walks.routes, walks.sizes, walks.success, colony.rng.random()


def test_the_plain_python_path_walks_as_the_compiled_one():
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    variant = acokit.catalogue().get_variant("pfaco").with_plugin(
        ("epsilon-greedy", {"epsilon": 0.3})
    )
    compiled, plain = first_walks(problem, variant, False), first_walks(problem, variant, True)
    for a, b in zip(compiled, plain, strict=True):
        assert np.array_equal(a, b)


def tsp_first_slots(epsilon, n_ants=4000):
    """Candidate slot of every ant's first move on a random 30-city TSP (8 candidates)."""
    rng = np.random.default_rng(0)
    problem = acokit.tsp.TSPProblem.from_coords(rng.uniform(0, 100, (30, 2)), candidates=8)
    variant = acokit.catalogue().get_variant("as-2opt").without("two-opt")
    variant = variant.with_plugin(("epsilon-greedy", {"epsilon": epsilon}))
    colony = acokit.Colony.build(problem, variant, n_ants, 1, seed=0)
    colony.initialize()
    routes = colony.step().routes
    for k in range(0, n_ants, 97):
        assert sorted(routes[k].tolist()) == list(range(30))  # tours stay tours
    hits = problem.neighbors[routes[:, 0]] == routes[:, 1:2]
    assert hits.any(axis=1).all()  # the first move is always to an (unvisited) candidate
    return hits.argmax(axis=1)


def test_on_the_tsp_exploring_ants_choose_uniformly_among_candidates():
    """The rule reads only what every problem's walk has: on the TSP, epsilon = 1 spreads
    the first moves evenly over the 8 candidates, epsilon = 0 favours the nearest."""
    uniform = np.bincount(tsp_first_slots(1.0), minlength=8)
    assert chisquare(uniform).pvalue > 1e-3, uniform
    nearest_first = np.bincount(tsp_first_slots(0.0), minlength=8)
    assert chisquare(nearest_first).pvalue < 1e-9 and nearest_first[0] > nearest_first[7]


# --- the TOML composition on the command line -------------------------------------------


def acokit_solve(*args):
    return subprocess.run(
        [sys.executable, "-m", "acokit", "solve", str(GRID20), "--start", "0,0", "--goal",
         "19,19", "--variant", str(VARIANT_TOML), "--ants", "10", "--iterations", "5", *args],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip


def test_the_toml_composition_solves_from_the_command_line():
    done = acokit_solve("--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["variant"] == "pfaco-epsilon" and result["success"]
    problem = GridProblem(acokit.read_map(GRID20), (0, 0), (19, 19))
    assert problem.is_legal(np.array([problem.node(tuple(xy)) for xy in result["path"]]))
    variant = acokit.Variant.from_toml(VARIANT_TOML)
    assert "epsilon-greedy" in variant.names() and "random-proportional" not in variant.names()
    assert dict(variant.plugins[variant.names().index("epsilon-greedy")].params) == {
        "epsilon": 0.05
    }


def test_a_bad_epsilon_on_the_command_line_is_one_line():
    done = acokit_solve("--param", "epsilon=2")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "acokit: error: 'epsilon' of plugin 'epsilon-greedy' must be in [0, 1]: 2"
    ]


# --- the plugin guide shows these files as they are -------------------------------------


def test_the_plugin_guide_shows_the_example_files_as_they_are():
    """Every code block of docs/plugins.md titled with a file of this package is a verbatim
    stretch of that file, and the guide's own package, acokit-epsilon, is built from this
    package's rule and composition, whole (the walk-through must not drift from the code)."""
    guide = PACKAGE.parents[1] / "docs" / "plugins.md"
    if not guide.exists():
        pytest.skip("docs/plugins.md is not beside this package (installed outside acokit's repo)")
    text = guide.read_text()
    blocks = re.findall(r'^```\w+ title="examples/acokit-example-plugin/([^"]+)"\n(.*?)^```$',
                        text, flags=re.MULTILINE | re.DOTALL)  # fmt: skip
    assert {"src/acokit_example/__init__.py", "tests/conftest.py"} <= {p for p, _ in blocks}
    for path, block in blocks:
        assert block in (PACKAGE / path).read_text(), f"docs/plugins.md's copy of {path} differs"
    same = {"src/acokit_epsilon/epsilon_greedy.py": "src/acokit_example/epsilon_greedy.py",
            "variants/pfaco-epsilon.toml": "variants/pfaco-epsilon.toml"}  # fmt: skip
    for shown, path in same.items():
        block = re.search(rf'^```\w+ title="acokit-epsilon/{re.escape(shown)}"\n(.*?)^```$', text,
                          flags=re.MULTILINE | re.DOTALL)  # fmt: skip
        assert block, f"docs/plugins.md does not give acokit-epsilon/{shown}"
        assert block[1] == (PACKAGE / path).read_text(), f"acokit-epsilon/{shown} is not {path}"
