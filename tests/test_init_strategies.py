"""Initial-pheromone strategies of the PFACO paper's Fig. 3 and IHMACO's."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import acokit
from acokit.colony import Colony
from acokit.grid import Grid, GridProblem
from acokit.testing import PluginConformance
from acokit_plugins.init_strategies import (
    FIG3_PANELS,
    IacoSflaInit,
    IhmacoInit,
    InverseDistanceInit,
    MsaacoInit,
    NcaacoInit,
)

REST = ["edge-heuristic", "random-proportional", "evaporation", "all-ants", "inverse-length"]


class TestInverseDistanceInit(PluginConformance):
    plugin_class = InverseDistanceInit
    base_variant = "as"


class TestMsaacoInit(PluginConformance):
    plugin_class = MsaacoInit
    base_variant = "as"


class TestMsaacoInitHead(PluginConformance):
    plugin_class = MsaacoInit
    base_variant = "as"
    params: ClassVar[dict] = {"mapping": "head"}


class TestNcaacoInit(PluginConformance):
    plugin_class = NcaacoInit
    base_variant = "as"


class TestIhmacoInit(PluginConformance):
    plugin_class = IhmacoInit
    base_variant = "as"


class TestIacoSflaInit(PluginConformance):
    plugin_class = IacoSflaInit
    base_variant = "as"


def initial(problem, init, **params) -> np.ndarray:
    colony = Colony.build(problem, acokit.Variant.compose([(init, params), *REST]), 1, 1, 0)
    colony.initialize()
    return colony.tau


@st.composite
def problems(draw):
    """Small random maps with distinct free start and goal."""
    w, h = draw(st.integers(3, 9)), draw(st.integers(3, 9))
    blocked = np.array(draw(st.lists(st.booleans(), min_size=w * h, max_size=w * h)))
    blocked = blocked.reshape(h, w) & (np.arange(w * h).reshape(h, w) % 3 == 0)
    free = np.argwhere(~blocked)
    i, j = draw(st.lists(st.integers(0, len(free) - 1), min_size=2, max_size=2, unique=True))
    (sy, sx), (gy, gx) = free[i], free[j]
    return GridProblem(Grid.from_array(blocked), (int(sx), int(sy)), (int(gx), int(gy)))


def distances(p):
    return p.euclid_to(p.start_xy), p.euclid_to(p.goal_xy)


def ratio(p):
    to_start, to_goal = distances(p)
    return to_goal[p.start] / (to_start + to_goal)


GRID_INITS = ["inverse-distance-init", "msaaco-init", "ncaaco-init", "ihmaco-init",
              "iaco-sfla-init"]  # fmt: skip


@settings(max_examples=25, deadline=None)
@given(p=problems(), init=st.sampled_from(GRID_INITS))
def test_every_strategy_is_positive_on_moves_and_zero_elsewhere(p, init):
    tau = initial(p, init)
    moves = p.neighbors >= 0
    assert np.isfinite(tau).all()
    assert (tau[~moves] == 0).all()
    assert (tau[moves] > 0).all()


@settings(max_examples=20, deadline=None)
@given(p=problems())
def test_inverse_distance_is_tau0_over_the_target_goal_distance(p):
    tau = initial(p, "inverse-distance-init", tau0=3.0)
    _, to_goal = distances(p)
    moves = np.argwhere(p.neighbors >= 0)
    for i, s in moves:
        j = p.neighbors[i, s]
        assert tau[i, s] == pytest.approx(3.0 / max(to_goal[j], 0.5))


@settings(max_examples=20, deadline=None)
@given(p=problems())
def test_msaaco_approximation_is_maaco_ratio_of_the_source_cell(p):
    tau = initial(p, "msaaco-init", tau0=2.0)
    moves = p.neighbors >= 0
    expected = np.broadcast_to(2.0 * ratio(p)[:, None], tau.shape)
    assert np.allclose(tau[moves], expected[moves])
    assert tau.max() <= 2.0 + 1e-12
    assert tau[p.start][moves[p.start]] == pytest.approx(2.0)  # the start lies on segment S-E


@settings(max_examples=20, deadline=None)
@given(p=problems(), focus=st.floats(1.0, 4.0))
def test_ncaaco_approximation_is_the_head_ratio_sharpened(p, focus):
    tau = initial(p, "ncaaco-init", focus=focus)
    head = initial(p, "msaaco-init", mapping="head")
    moves = p.neighbors >= 0
    assert np.allclose(tau[moves], head[moves] ** focus)
    assert (tau[moves] <= head[moves] + 1e-12).all()


@settings(max_examples=20, deadline=None)
@given(p=problems())
def test_ihmaco_directional_rule_doubles_moves_that_approach_the_goal(p):
    tau = initial(p, "ihmaco-init")
    r = ratio(p)
    _, to_goal = distances(p)
    for i, s in np.argwhere(p.neighbors >= 0):
        j = p.neighbors[i, s]
        a = 1.0 if to_goal[j] < to_goal[i] else 0.5
        assert tau[i, s] == pytest.approx(a * (r[i] + r[j]))
    assert np.array_equal(tau, initial(p, "iaco-sfla-init"))


def test_ncaaco_approximation_is_more_focused_than_the_plain_ratio_after_normalising():
    # Fig. 3 shows each strategy normalised to [0, 1]; r^focus (focus > 1) then lies at or
    # below r everywhere: the same ridge along segment S-E, falling off faster.
    p = GridProblem(Grid.from_ascii("\n".join(["." * 20] * 20)), (0, 0), (19, 19))
    moves = p.neighbors >= 0

    def normalised(tau):
        v = tau[moves]
        return (v - v.min()) / (v.max() - v.min())

    focused = normalised(initial(p, "ncaaco-init"))
    plain = normalised(initial(p, "msaaco-init", mapping="head"))
    assert (focused <= plain + 1e-12).all()
    assert (focused < plain - 1e-3).mean() > 0.5


def test_fig3_panels_are_installed_initial_pheromone_plugins():
    reg = acokit.catalogue()
    assert len(FIG3_PANELS) == 6
    for name in FIG3_PANELS:
        assert reg.plugin_class(name).claims == frozenset({"initial_pheromone"})
    for name in ("ncaaco-init", "iaco-sfla-init", "msaaco-init"):
        cls = reg.plugin_class(name)
        assert "APPROXIMATION" in cls.summary and "approximation" in cls.source
        assert "Unknown" in cls.__doc__


@pytest.mark.parametrize("init", [*FIG3_PANELS, "ihmaco-init", "length-estimate-init"])
@pytest.mark.parametrize("heuristic", ["edge-heuristic", "goal-heuristic"])
def test_every_initializer_runs_with_every_heuristic(init, heuristic):
    from acokit.testing import TRAP_MAP

    p = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    plugins = [init, heuristic, *REST[1:]]
    result = acokit.run(p, plugins, ants=6, iterations=3, seed=0)
    assert result.success and p.is_legal(result.route)
    assert math.isfinite(result.length)


def test_every_initializer_of_the_module_has_a_conformance_subclass():
    import acokit_plugins.init_strategies as module

    tested = {
        obj.plugin_class
        for obj in globals().values()
        if isinstance(obj, type)
        and issubclass(obj, PluginConformance)
        and obj is not PluginConformance
    }
    assert set(module.PLUGINS) <= tested
