"""acokit's own large-map extensions (plugins/acokit_plugins/scale.py): conformance and rules."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

import acokit
from acokit.grid.walk import SLOT_OF
from acokit.testing import TRAP_MAP, PluginConformance
from acokit_plugins.scale import ProgressHeuristic, Shortcut, shortcut_routes


class TestShortcut(PluginConformance):
    plugin_class = Shortcut


class TestShortcutInPlainPfaco(PluginConformance):
    plugin_class = Shortcut
    params = {"window": 4, "patience": 1}


class TestProgressHeuristic(PluginConformance):
    plugin_class = ProgressHeuristic
    params = {"kappa": 2.0}


def _problem(text: str = TRAP_MAP, start=(0, 0), goal=(11, 9)) -> acokit.GridProblem:
    return acokit.GridProblem(acokit.Grid.from_ascii(text), start, goal)


def test_shortcut_never_lengthens_and_keeps_routes_legal():
    p = _problem()
    colony = acokit.Colony.build(p, acokit.resolve_variant("as", {"beta": 0.0}), 20, 1, seed=3)
    colony.initialize()
    walks = colony.walk()
    p.measure(walks)
    before = walks.lengths.copy()
    shortcut_routes(walks.routes, walks.sizes, walks.success, p.moves, p.width, 48, 12, SLOT_OF)
    p.measure(walks)
    ok = walks.success
    assert ok.any()
    assert (walks.lengths[ok] <= before[ok] + 1e-9).all()
    for k in np.flatnonzero(ok):
        route = walks.routes[k, : walks.sizes[k]]
        assert p.is_legal(route)
        assert len(set(route.tolist())) == route.size  # no loops left
        assert (walks.routes[k, walks.sizes[k] :] == -1).all()
    assert (walks.lengths[ok] < before[ok] - 1e-9).any()  # random walks do get shorter


def test_shortcut_pulls_a_detour_straight_on_an_empty_map():
    p = _problem("." * 8 + "\n" + "\n".join(["." * 8] * 7), (0, 0), (7, 0))
    detour = [p.node(xy) for xy in [(0, 0), (0, 1), (1, 2), (2, 2), (3, 1), (4, 2), (5, 1),
                                     (6, 1), (7, 0)]]  # fmt: skip
    routes = np.full((1, p.n_free), -1, dtype=np.int32)
    routes[0, : len(detour)] = detour
    sizes = np.array([len(detour)], dtype=np.int32)
    shortcut_routes(routes, sizes, np.array([True]), p.moves, p.width, 48, 12, SLOT_OF)
    assert routes[0, : sizes[0]].tolist() == [p.node((x, 0)) for x in range(8)]


def test_shortcut_does_not_cut_corners_or_cross_walls():
    text = "\n".join(["....", ".@@.", "...."])
    p = _problem(text, (0, 0), (3, 2))
    around = [p.node(xy) for xy in [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (3, 2)]]
    routes = np.array([around], dtype=np.int32)
    sizes = np.array([len(around)], dtype=np.int32)
    shortcut_routes(routes, sizes, np.array([True]), p.moves, p.width, 48, 12, SLOT_OF)
    assert p.is_legal(routes[0, : sizes[0]])
    assert p.route_length(routes[0, : sizes[0]]) <= p.route_length(np.array(around))


def test_progress_heuristic_prefers_moves_towards_the_goal_and_kappa_zero_is_the_paper():
    p = _problem()
    colony = acokit.Colony.build(p, acokit.resolve_variant("pfaco-large"), 4, 1, seed=0)
    eta = ProgressHeuristic(kappa=1.0).acokit_heuristic(colony)
    node = p.node((0, 0))
    to_goal = p.euclid_to(p.goal_xy)
    for slot, (dx, dy), cost in ((0, (1, 0), 1.0), (1, (1, 1), np.sqrt(2.0))):
        expected = np.exp(to_goal[node] - to_goal[p.node((dx, dy))]) / cost
        assert np.isclose(eta[node, slot], expected)
    assert eta[node, 1] > eta[node, 0]  # the diagonal makes more progress per unit cost
    paper = ProgressHeuristic(kappa=0.0).acokit_heuristic(colony)
    legal = p.neighbors >= 0
    assert np.allclose(paper[legal], 1.0 / p.costs[legal])
    assert (eta[~legal] == 0).all()


def test_pfaco_large_is_registered_as_an_extension():
    v = acokit.catalogue().get_variant("pfaco-large")
    names = [s.name for s in v.plugins]
    assert "shortcut" in names and "progress-heuristic" in names
    assert "not" in v.source and "paper" in v.source


def test_more_passes_never_lengthen():
    p = _problem()
    colony = acokit.Colony.build(p, acokit.resolve_variant("as", {"beta": 0.0}), 20, 1, seed=5)
    colony.initialize()
    walks = colony.walk()
    one = walks.routes.copy(), walks.sizes.copy()
    shortcut_routes(one[0], one[1], walks.success, p.moves, p.width, 8, 4, SLOT_OF, 1)
    shortcut_routes(walks.routes, walks.sizes, walks.success, p.moves, p.width, 8, 4, SLOT_OF, 3)
    for k in np.flatnonzero(walks.success):
        many = walks.routes[k, : walks.sizes[k]]
        assert p.is_legal(many)
        assert p.route_length(many) <= p.route_length(one[0][k, : one[1][k]]) + 1e-9


def test_pfaco_large_paths_are_legal_and_never_beat_the_optimum_on_random_maps():
    rng = np.random.default_rng(11)
    checked = 0
    for trial in range(12):
        blocked = rng.random((9, 11)) < 0.3
        blocked[0, 0] = blocked[8, 10] = False
        corner = ("strict", "one-side", "any")[trial % 3]
        p = acokit.GridProblem(acokit.Grid.from_array(blocked), (0, 0), (10, 8), corner=corner)
        optimum, _ = acokit.astar(p)
        r = acokit.run(p, "pfaco-large", ants=6, iterations=3, seed=trial)
        if not np.isfinite(optimum):
            assert not r.success
            continue
        checked += 1
        if r.success:
            assert p.is_legal(r.route)
            assert r.length >= optimum - 1e-9
            assert abs(r.length - p.route_length(r.route)) < 1e-9
    assert checked >= 4


def test_line_of_sight_walks_the_octile_line_cell_by_cell():
    from acokit_plugins.scale import _line_is_clear

    def line(a, b, width):  # the documented cells, straight from the formula
        x0, y0, x1, y1 = a % width, a // width, b % width, b // width
        n = max(abs(x1 - x0), abs(y1 - y0))
        return [(y0 + (2 * t * (y1 - y0) + n) // (2 * n)) * width
                + x0 + (2 * t * (x1 - x0) + n) // (2 * n) for t in range(n + 1)]  # fmt: skip

    rng = np.random.default_rng(5)
    for corner in ("strict", "any"):
        p = acokit.GridProblem(acokit.Grid.from_array(rng.random((13, 17)) < 0.25), (0, 0),
                               (16, 12), corner=corner)  # fmt: skip
        free = np.flatnonzero(p.grid.free.reshape(-1))
        for a, b in rng.choice(free, size=(400, 2)):
            if a == b:
                continue
            cells = line(int(a), int(b), p.width)
            expected = all(v in p.neighbors[u] for u, v in pairwise(cells))
            assert _line_is_clear(a, b, p.width, p.moves, SLOT_OF) == expected
