"""The walk context each problem declares, what step functions read of it, and the check at
composition that refuses a step reading a field the problem's walk does not offer."""

from __future__ import annotations

import numpy as np
import pytest
from cli_runner import run_cli
from numba import njit

import acokit
from acokit.colony import Colony
from acokit.construction import (
    ACS,
    ACS_ALPHA,
    PROPORTIONAL,
    Array,
    Scalar,
    Steps,
    WalkPart,
    context,
    live_weight,
    local_update_step,
    reads,
)
from acokit.construction.parts import check_composition
from acokit.errors import PluginError
from acokit.grid import Grid, GridProblem
from acokit.tsp import TSPProblem, solve_tsp

EIL51 = "tests/data/tsplib/eil51.tsp"
IHMACO_ON_TSP = {"base": "as", "name": "as+ihmaco-transition",
                 "remove": ["random-proportional"], "add": ["ihmaco-transition"]}  # fmt: skip


def _refusal(ctx: acokit.construction.WalkContext, plugin: str, fields: str) -> str:
    return (f"plugin '{plugin}' reads {fields}, which the {ctx.name} does not offer "
            f"(its fields: {', '.join(ctx.fields)})")  # fmt: skip


# --- reads: hand-written step functions -------------------------------------------------------


def _direct(ctx, P, A, k, node, prev, s):
    return ctx.tau[node, s] * ctx.turn[prev, s] * P.alpha


def _helper(k, where):
    return where.goal + k


def _through_helper(ctx, P, A, k):
    _helper(k, ctx)  # positional, not first
    _helper(k, where=ctx)  # by keyword


@njit(inline="always")
def _jit_helper(c, k):
    return c.slots[k, 0] + c.sizes[k]


@njit(inline="always")
def _through_jit_helper(ctx, P, A, k):
    return _jit_helper(ctx, k)


def _alias(ctx, P, A, k):
    c = ctx
    d, _ = c, P
    return d.dist[0, 0] + getattr(ctx, "width") + len(ctx) + ctx._replace(pad=0).pad  # noqa: B009


def _not_ctx(ctx, P, A, k):
    tau = P.tau  # attributes of other parameters, and of names not bound to ctx, are no field
    return tau + A[k].alpha + np.sqrt(2.0)


def _recursive(c, n):
    return c.node_of[0] if n == 0 else _recursive(c, n - 1) + _mutual(c)


def _mutual(c):
    return _recursive(c, 0) + c.last_slot[0]


def _unknown_callee(ctx, P, A, k):
    return _NOT_DEFINED(ctx) + acokit.nothing_here(ctx) + ctx.sizes[k]  # noqa: F821


def test_reads_finds_direct_reads_of_the_first_parameter_only():
    assert reads(_direct) == {"tau", "turn"}
    assert reads(_not_ctx) == frozenset()


def test_reads_follows_calls_that_pass_ctx_by_position_or_keyword():
    assert reads(_through_helper) == {"goal"}


def test_reads_follows_a_numba_helper_through_its_py_func():
    assert reads(_through_jit_helper) == {"slots", "sizes"}
    assert reads(_through_jit_helper.py_func) == {"slots", "sizes"}


def test_reads_follows_names_bound_to_ctx_and_getattr_with_a_constant():
    assert reads(_alias) == {"dist", "width"}  # not _replace: the tuple's own method


def test_reads_ends_on_recursion_and_ignores_what_it_cannot_resolve():
    assert reads(_recursive) == {"node_of", "last_slot"}
    assert reads(_mutual) == {"node_of", "last_slot"}
    assert reads(_unknown_callee) == {"sizes"}
    namespace: dict = {}
    exec("def no_source(ctx, P, A, k):\n    return ctx.slots\n", namespace)
    assert reads(namespace["no_source"]) == frozenset()  # no source: nothing refused
    assert reads(len) == frozenset()


def test_reads_is_cached_per_function(monkeypatch):
    first = reads(_direct)

    def fail(*args):
        raise AssertionError("read the source again")

    monkeypatch.setattr(context, "_scan", fail)
    assert reads(_direct) is first


def test_the_builtin_steps_read_what_they_use():
    assert reads(acokit.construction.tabulate) == {"tau", "eta_beta", "table"}
    assert reads(acokit.construction.table_weight) == {"table", "turn"}
    assert reads(live_weight) == {"tau", "eta_beta", "turn"}
    assert reads(local_update_step) == {"tau", "mirror"}
    assert reads(acokit.construction.roulette_choice) == {"rng"}


# --- the declaration -------------------------------------------------------------------------


GRID = GridProblem(Grid.from_ascii("....\n.@..\n...."), (0, 0), (3, 2))
TSP = TSPProblem.from_coords(np.array([[0, 0], [3, 1], [5, 4], [1, 5], [2, 2], [6, 0]]))
_SEEN: list = []


def _record(ctx, P, A):
    _SEEN.append(ctx)


@pytest.mark.parametrize("problem", [GRID, TSP], ids=["grid", "tsp"])
def test_each_declared_field_is_what_the_kernel_passes(problem):
    declared = problem.walk_context
    assert declared.name == f"{problem.kind} walk" and str(declared) == declared.name
    assert tuple(declared.fields) == declared.type._fields
    for field in declared.fields:  # each field documented in the tuple's docstring
        assert f"\n        {field}: " in declared.type.__doc__
    colony = Colony.build(problem, acokit.catalogue().get_variant("as"), 3, 1, 0)
    colony.initialize()
    recorder = WalkPart("recorder", Steps(prepare=_record, python=True), {"x": 0.0})
    _SEEN.clear()
    problem.construct(colony, [colony.hooks.construction(colony), recorder], None, None)
    (ctx,) = _SEEN
    assert type(ctx) is declared.type
    n_routes = problem.n_free if problem.kind == "grid" else problem.n_nodes
    dims = {"N": problem.n_nodes, "S": problem.n_slots, "M": 3, "L": n_routes, "pad": ctx.pad}
    for field, kind in declared.fields.items():
        value = getattr(ctx, field)
        if isinstance(kind, Scalar):
            assert isinstance(value, int | np.integer), field
            continue
        assert isinstance(kind, Array) and isinstance(value, np.ndarray), field
        assert value.dtype == np.dtype(kind.dtype), (field, value.dtype, kind)
        shape = tuple(d if isinstance(d, int) else eval(d, {}, dims) for d in kind.shape)
        assert value.shape == shape, (field, value.shape, kind)


def test_a_tuple_without_declared_types_is_refused_at_import():
    from typing import NamedTuple

    class Half(NamedTuple):
        tau: np.ndarray

    with pytest.raises(TypeError, match="Half.tau is not annotated"):
        acokit.construction.WalkContext.declared("half walk", Half)


def test_array_and_scalar_print_as_the_docstrings_did():
    assert str(Array("float64", ("N", "S"))) == "(N, S) float64"
    assert str(Array("int32", ("M",))) == "(M,) int32" and str(Scalar("int64")) == "int64"


# --- the check at composition ----------------------------------------------------------------


def test_ihmaco_transition_on_a_tsp_is_refused_in_one_line_by_the_cli(monkeypatch, capsys,
                                                                     tmp_path):  # fmt: skip
    toml = tmp_path / "v.toml"
    toml.write_text('base = "as"\nremove = ["random-proportional"]\nadd = ["ihmaco-transition"]\n')
    code, out, err = run_cli(monkeypatch, capsys, "solve", EIL51, "--variant", toml,
                             "--iterations", 2)  # fmt: skip
    expected = _refusal(TSPProblem.walk_context, "ihmaco-transition", "ctx.slots")
    assert (code, out, err) == (2, "", f"acokit: error: {expected}\n")


def test_ihmaco_transition_on_a_tsp_is_refused_through_the_python_api():
    variant = acokit.Variant.from_mapping(IHMACO_ON_TSP)
    expected = _refusal(TSPProblem.walk_context, "ihmaco-transition", "ctx.slots")
    with pytest.raises(PluginError) as info:
        solve_tsp(EIL51, variant, ants=3, iterations=2)
    assert str(info.value) == expected
    with pytest.raises(PluginError, match=r"reads ctx\.slots, which the tsp walk"):
        acokit.run(TSP, variant, ants=3, iterations=2)


def _reads_goal(ctx, P, A, k):
    A[k].x = ctx.goal + ctx.width


def test_a_walk_step_of_another_plugin_is_refused_too_and_names_every_missing_field():
    rule = WalkPart("random-proportional", PROPORTIONAL)
    part = WalkPart("mine", Steps(begin=_reads_goal, ant_fields=("x",)))
    check_composition(rule, [part], GRID.walk_context)  # the grid has both
    with pytest.raises(PluginError) as info:
        check_composition(rule, [part], TSP.walk_context)
    assert str(info.value) == _refusal(TSP.walk_context, "mine", "ctx.goal, ctx.width")
    check_composition(rule, [part])  # no context (a problem that declares none): no check


def _kinds(variant: acokit.Variant) -> list[str]:
    registry = acokit.catalogue()
    classes = [registry.plugin_class(name) for name in variant.names()]
    return [kind for kind in ("grid", "tsp")
            if all(c.problems is None or kind in c.problems for c in classes)]  # fmt: skip


@pytest.mark.parametrize("name", sorted(acokit.catalogue().variants))
def test_every_builtin_variant_composes_on_the_problems_it_is_for(name):
    variant = acokit.catalogue().get_variant(name)
    kinds = _kinds(variant)
    assert kinds, f"{name} is for no problem"
    for problem in {"grid": GRID, "tsp": TSP}.values():
        if problem.kind not in kinds:
            continue
        colony = Colony.build(problem, variant, 3, 2, 0)
        colony.initialize()
        parts = colony._walk_parts()  # the engine's check, with the problem's context
        for part in parts:
            assert context.lacking(part.steps, problem.walk_context) == (), (name, part.plugin)


# --- the route-rewriting flag ----------------------------------------------------------------


def _shift(ctx, P, A, k, node, slot, target):
    pass


def test_a_moved_step_rewrites_routes_unless_it_says_it_does_not():
    assert not Steps().rewrites_routes and not PROPORTIONAL.rewrites_routes
    assert Steps(moved=_shift).rewrites_routes
    assert not Steps(moved=_shift, rewrites_routes=False).rewrites_routes
    assert not ACS.rewrites_routes and not ACS_ALPHA.rewrites_routes  # the local update
    assert PROPORTIONAL.replace(moved=_shift).rewrites_routes  # a new step: the default again
    assert ACS.replace(moved=_shift).rewrites_routes
    assert not ACS.replace(moved=None).rewrites_routes
    assert not ACS.replace(weight=live_weight).rewrites_routes


def test_the_engine_checks_routes_after_the_plugins_that_say_they_rewrite_them():
    rule = "pseudo-random-proportional"

    def shapers(steps: Steps) -> list[str]:
        colony = Colony.build(GRID, acokit.catalogue().get_variant("acs"), 3, 1, 0)
        return colony._route_shapers([WalkPart(rule, steps)])

    assert shapers(ACS) == []
    assert shapers(ACS.replace(rewrites_routes=True)) == [rule]
    same_function = Steps(weight=live_weight, choose=ACS.choose, moved=local_update_step)
    assert shapers(same_function) == [rule]  # the flag decides, not which function it is
    pfaco = Colony.build(GRID, acokit.catalogue().get_variant("pfaco"), 3, 1, 0)
    pfaco.initialize()
    pfaco._walk_parts()
    assert "ltos" in pfaco._shapers
