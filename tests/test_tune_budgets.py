"""Tune specs take the experiments' budget kinds: a run budgeted in evaluations, ant-steps or
CPU seconds stops where an experiment's run with the same budget would."""

from __future__ import annotations

import pytest

import acokit
from acokit.experiments import Budget
from acokit.tune.instances import Run, budget_of, evaluate, load_instances


def test_budget_tables_parse_as_in_experiments():
    assert budget_of({"ants": 4, "evaluations": 8}) == (Budget(4, evaluations=8), None)
    assert budget_of({"ants": 4, "cpu_s": 0.5}) == (Budget(4, cpu_s=0.5), None)
    assert budget_of("15-10") == (Budget(15, 10), None)
    assert budget_of({"ants": 15, "seconds": 0.5})[1] == 0.5  # wall seconds, as before
    with pytest.raises(acokit.ConfigError, match="tune spec key 'budget'"):
        budget_of({"ants": 4, "evals": 8})


@pytest.mark.parametrize("limit", [{"evaluations": 8}, {"ant_steps": 1}])
def test_an_evaluation_budget_ends_the_run_as_the_same_iterations_would(limit):
    """4 ants and 8 evaluations are 2 iterations; 1 ant-step ends the run after its first
    iteration (every walk makes at least one step): the same route as 4-2 and 4-1 runs."""
    (inst, *_) = load_instances([{"path": "10x10", "limit": 1}], "train")
    variant = acokit.catalogue().get_variant("as")
    got = evaluate(Run(variant.plugins, inst, Budget(4, **limit), 7, None, 1.0))
    iterations = 2 if "evaluations" in limit else 1
    want = acokit.run(inst.problem(), variant, 4, iterations, seed=7)
    assert got["length"] == pytest.approx(float(want.length), abs=0)


def test_a_cpu_budget_stops_a_run_that_iterations_would_not():
    (inst, *_) = load_instances([{"path": "20x20", "limit": 1}], "train")
    variant = acokit.catalogue().get_variant("as")
    got = evaluate(Run(variant.plugins, inst, Budget(30, cpu_s=0.05), 1, None, 1.0))
    assert got["time_s"] < 5.0  # a 100000-iteration cap that the CPU budget ends far earlier
