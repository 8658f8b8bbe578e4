"""acokit: build, run and compare Ant Colony Optimization variants from plugins."""

from acokit.catalogue import Registry, catalogue
from acokit.colony import Colony, Solution, Walks
from acokit.errors import AcokitError, ConfigError, MapError, PluginError
from acokit.grid import Grid, GridProblem, Scenario, astar, read_map, read_scenarios
from acokit.kernels import TransitionFactors, TransitionRule
from acokit.plugin import Plugin, hookimpl
from acokit.solve import Result, resolve_variant, run, solve
from acokit.variant import PluginSpec, Variant

__version__ = "0.1.0"

from acokit import tsp  # noqa: E402  (after the engine: tsp builds on it)

__all__ = [
    "AcokitError",
    "Colony",
    "ConfigError",
    "Grid",
    "GridProblem",
    "MapError",
    "Plugin",
    "PluginError",
    "PluginSpec",
    "Registry",
    "Result",
    "Scenario",
    "Solution",
    "TransitionFactors",
    "TransitionRule",
    "Variant",
    "Walks",
    "astar",
    "catalogue",
    "hookimpl",
    "read_map",
    "read_scenarios",
    "resolve_variant",
    "run",
    "solve",
    "tsp",
]
