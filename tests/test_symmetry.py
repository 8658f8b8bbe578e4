"""Results must not depend on the map's orientation: the 8 symmetries of the square.

For every grid variant, the mean best length over 16 seeds is compared across the 8 images
of one task under rotations and reflections (of an empty 10x10 map, and of a random map):
an orientation bias (say, a greedy step that takes the first maximum in slot order) shows as
one image whose mean is far from the others'.
"""

from __future__ import annotations

import numpy as np
import pytest

import acokit
from acokit.grid import Grid, GridProblem

SEEDS = range(16)


def images(blocked: np.ndarray, start, goal):
    """The 8 images of (map, start, goal) under the symmetries of the square."""
    h, w = blocked.shape
    out = []
    for flip in (False, True):
        b, s, g = blocked, start, goal
        if flip:  # mirror x
            b = b[:, ::-1]
            s, g = (w - 1 - s[0], s[1]), (w - 1 - g[0], g[1])
        for _ in range(4):
            out.append((b, s, g))
            hh = b.shape[0]  # rotate 90 degrees: (x, y) -> (hh - 1 - y, x)
            b = np.rot90(b, -1)
            s, g = (hh - 1 - s[1], s[0]), (hh - 1 - g[1], g[0])
    return out


def grid_variants():
    problem = GridProblem(Grid.from_ascii("..\n.."), (0, 0), (1, 1))
    names = []
    for name, variant in sorted(acokit.catalogue().variants.items()):
        classes = [acokit.catalogue().plugin_class(p.name) for p in variant.plugins]
        if all(c.problems is None or problem.kind in c.problems for c in classes):
            names.append(name)
    return names


def mean_lengths(variant, blocked, start, goal):
    means = []
    for b, s, g in images(blocked, start, goal):
        grid = Grid.from_array(b)
        lengths = [acokit.solve(grid, s, g, variant, ants=30, iterations=20, seed=seed,
                                reference=False).length for seed in SEEDS]  # fmt: skip
        assert np.isfinite(lengths).all()
        means.append(float(np.mean(lengths)))
    return means


def test_images_are_the_eight_symmetries():
    blocked = np.zeros((3, 4), dtype=bool)
    tasks = {(s, g) for _, s, g in images(blocked, (0, 0), (3, 1))}
    assert len(tasks) == 8


@pytest.mark.parametrize("variant", grid_variants())
def test_mean_length_does_not_depend_on_orientation(variant):
    empty = np.zeros((10, 10), dtype=bool)
    means = mean_lengths(variant, empty, (0, 0), (0, 9))
    assert max(means) / min(means) <= 1.15, means
    rng = np.random.default_rng(5)
    blocked = rng.random((10, 10)) < 0.2
    blocked[1, 1] = blocked[8, 7] = False
    means = mean_lengths(variant, blocked, (1, 1), (7, 8))
    assert max(means) / min(means) <= 1.15, means
