"""Grid path planning: maps, scenarios, the problem, its walk kernel and the A* reference."""

from acokit.grid.astar import astar, octile
from acokit.grid.maps import Grid, Scenario, read_map, read_scenarios
from acokit.grid.problem import CORNER_POLICIES, GridProblem

__all__ = [
    "CORNER_POLICIES",
    "Grid",
    "GridProblem",
    "Scenario",
    "astar",
    "octile",
    "read_map",
    "read_scenarios",
]
