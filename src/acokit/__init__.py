"""acokit: build, run and compare Ant Colony Optimization variants from plugins."""

from acokit import (
    codecache,  # first: it tells numba where acokit's compiled code is kept
    construction,
    sampling,
    tsp,  # noqa: E402  (after the engine: tsp builds on it)
    validators,
)
from acokit._version import __version__
from acokit.catalogue import Registry, catalogue
from acokit.colony import Colony
from acokit.construction import PROPORTIONAL, Rule, Steps, WalkPart
from acokit.errors import AcokitError, ConfigError, MapError, PluginError
from acokit.grid import Grid, GridProblem, Scenario, astar, read_map, read_scenarios
from acokit.kernels import TransitionFactors
from acokit.plugin import Plugin, hookimpl
from acokit.solving import Result, resolve_variant, run, solve
from acokit.variant import PluginSpec, Variant
from acokit.walks import Selection, Solution, Walks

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
    "PROPORTIONAL",
    "Registry",
    "Result",
    "Rule",
    "Scenario",
    "Selection",
    "Solution",
    "Steps",
    "TransitionFactors",
    "Variant",
    "WalkPart",
    "__version__",
    "Walks",
    "astar",
    "catalogue",
    "codecache",
    "construction",
    "hookimpl",
    "read_map",
    "read_scenarios",
    "resolve_variant",
    "run",
    "sampling",
    "solve",
    "tsp",
    "validators",
]
