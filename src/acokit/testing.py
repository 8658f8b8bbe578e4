"""Test helpers for plugin authors (also a pytest plugin, registered as ``acokit``).

Subclass [`PluginConformance`][acokit.testing.PluginConformance] in your tests and set
``plugin_class``:

```python
from acokit.testing import PluginConformance

class TestMyInit(PluginConformance):
    plugin_class = MyInit
    base_variant = "pfaco"      # the plugin replaces whatever claims the same roles
```

Every built-in plugin's tests subclass it too.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import pytest

import acokit
from acokit.grid import Grid, GridProblem, astar

#: A 12x10 map with a C-trap, walls and a gap: small, but dead ends and detours happen.
TRAP_MAP = """\
............
.....@@@@...
.........@..
..@......@..
..@..@@@.@..
..@..@...@..
..@..@@@@@..
..@.........
..@@@@@@....
............"""


class PluginConformance:
    """Checks every strategy plugin must pass. Set ``plugin_class`` in the subclass.

    Attributes:
        plugin_class: the plugin under test.
        base_variant: the variant it is inserted into (roles it claims are replaced).
        params: parameters for the plugin in the run tests.
        ants: ants of the run tests.
        iterations: iterations of the run tests.
        expect_success: the run test requires a solution (set False for plugins that may
            end every walk unsuccessfully, e.g. ones that kill ants at dead ends).
    """

    plugin_class: ClassVar[type[acokit.Plugin]]
    base_variant: ClassVar[str] = "pfaco"
    params: ClassVar[dict[str, Any]] = {}
    ants: ClassVar[int] = 8
    iterations: ClassVar[int] = 4
    expect_success: ClassVar[bool] = True

    def make_problem(self, seed: int = 0) -> Any:
        """The problem the run tests solve; override for non-grid plugins.

        Args:
            seed: the run's seed, for a problem drawn at random.

        Returns:
            A problem (the default: a 12x10 grid with a C-trap, `TRAP_MAP`).
        """
        return GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))

    def reference_length(self, problem: Any) -> float:
        """A lower bound on any solution's length (the exact optimum for grids).

        Args:
            problem: a problem of `make_problem`.

        Returns:
            The bound; no solution may be shorter.
        """
        return astar(problem)[0]

    def is_legal(self, problem: Any, route: np.ndarray) -> bool:
        """Whether ``route`` is a legal solution of ``problem``; override for problems whose
        ``is_legal`` says something else.

        Args:
            problem: a problem of `make_problem`.
            route: a solution's route, node ids.

        Returns:
            ``problem.is_legal(route)``.
        """
        return problem.is_legal(route)

    def variant(self) -> acokit.Variant:
        """The variant the run tests run: ``base_variant`` with the plugin and ``params`` inserted.

        Returns:
            The variant.
        """
        base = acokit.catalogue().get_variant(self.base_variant)
        return base.with_plugin((self.plugin_class.name, self.params))

    def run(self, seed: int = 0) -> acokit.Result:
        """One run of [`variant`][acokit.testing.PluginConformance.variant] on
        [`make_problem`][acokit.testing.PluginConformance.make_problem], ``ants`` by
        ``iterations``.

        Args:
            seed: the run's seed.

        Returns:
            The run's result.
        """
        problem = self.make_problem()
        return acokit.run(problem, self.variant(), self.ants, self.iterations, seed)

    def test_declares_itself(self) -> None:
        """The class has a name and a one-line summary, and passes
        [`Plugin.check`][acokit.Plugin.check].
        """
        cls = self.plugin_class
        assert isinstance(cls.name, str) and cls.name
        assert cls.summary, f"plugin '{cls.name}' needs a one-line summary"
        cls.check()

    def test_is_installed_under_its_name(self) -> None:
        """The catalogue finds the class under its name (its entry point is installed)."""
        assert acokit.catalogue().plugin_class(self.plugin_class.name) is self.plugin_class

    def test_defaults_build(self) -> None:
        """``from_params({})`` builds it with its defaults."""
        plugin = self.plugin_class.from_params({})
        assert plugin.params() == self.plugin_class.defaults()

    def test_unknown_parameter_is_refused(self) -> None:
        """An unknown parameter is refused with a [`ConfigError`][acokit.ConfigError]."""
        with pytest.raises(acokit.ConfigError, match="no parameter"):
            self.plugin_class.from_params({"no_such_parameter": 1})

    def test_runs_and_returns_legal_solutions(self) -> None:
        """A run succeeds (unless ``expect_success`` is False) with a legal route no shorter than
        the reference length, and leaves finite, non-negative pheromone.
        """
        problem = self.make_problem()
        result = acokit.run(problem, self.variant(), self.ants, self.iterations, seed=1)
        assert result.success or not self.expect_success, result.reason
        if result.success:
            assert self.is_legal(problem, result.route)
            assert result.length >= self.reference_length(problem) - 1e-9
        assert np.isfinite(result.pheromone).all()
        assert (result.pheromone >= 0).all()

    def test_same_seed_same_result(self) -> None:
        """Two runs of one seed give the same route, pheromone and history."""
        a, b = self.run(seed=3), self.run(seed=3)
        assert np.array_equal(a.route, b.route)
        assert np.array_equal(a.pheromone, b.pheromone)
        assert np.array_equal(a.history_best, b.history_best, equal_nan=True)
