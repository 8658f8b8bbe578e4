"""The example package's own tests: acokit's conformance checks, plus each strategy's promise."""

import numpy as np
import pytest
from acokit_example import CorridorInit, LineOfSight
from acokit_example.corridor import segment_distance
from acokit_example.line_of_sight import shortcut_routes

import acokit
from acokit.grid import Grid, GridProblem, astar
from acokit.testing import TRAP_MAP, PluginConformance


class TestLineOfSight(PluginConformance):
    plugin_class = LineOfSight
    base_variant = "as"


class TestLineOfSightInPFACO(PluginConformance):
    plugin_class = LineOfSight
    params = {"max_span": 4}  # noqa: RUF012 (PluginConformance reads it)


class TestCorridorInit(PluginConformance):
    plugin_class = CorridorInit


def test_registered_through_the_entry_point():
    reg = acokit.catalogue()
    assert reg.plugins["line-of-sight"].origin.startswith("acokit-example-plugin")
    assert "line-of-sight" in reg.get_variant("pfaco-los").names()


def test_shortcuts_keep_routes_legal_and_never_longer():
    problem = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))
    variant = acokit.catalogue().get_variant("as")  # no refinement: long, wiggly walks
    colony = acokit.Colony.build(problem, variant, 20, 1, seed=5)
    colony.initialize()
    walks = colony.step()  # the variant has no post-walk: these are the walks as built
    before = walks.lengths.copy()
    originals = [walks.routes[k, : walks.sizes[k]].copy() for k in range(20)]
    taken = shortcut_routes(walks.routes, walks.sizes, walks.success, problem.neighbors,
                            problem.width, 12)
    problem.measure(walks)
    assert taken > 0
    optimum = astar(problem)[0]
    for k in range(20):
        route = walks.routes[k, : walks.sizes[k]]
        assert (walks.routes[k, walks.sizes[k]:] == -1).all()
        if walks.success[k]:
            assert problem.is_legal(route)
            assert len(set(route.tolist())) == route.size  # no cell twice
            assert walks.lengths[k] <= before[k] + 1e-9
            assert walks.lengths[k] >= optimum - 1e-9
        else:
            assert np.array_equal(route, originals[k])  # failed walks are left alone


def test_corridor_peaks_on_the_segment():
    xy = np.array([[0.0, 0.0], [5.0, 5.0], [5.0, 0.0], [12.0, 12.0]])
    d = segment_distance(xy, (0, 0), (10, 10))
    assert d[:2] == pytest.approx([0, 0])
    assert d[2] == pytest.approx(np.hypot(2.5, 2.5))
    assert d[3] == pytest.approx(np.hypot(2, 2))
