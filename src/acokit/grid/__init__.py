"""Grid path planning: maps (Moving AI, ASCII, arrays, ROS map_server YAML and images),
scenarios, the problem, its walk kernel and the A* reference.

The move tables are public for plugin authors: slot ``s`` moves by ``DIRS[s] = (dx, dy)``
(odd slots diagonal, y downwards), costs ``SLOT_COSTS[s]`` (1 or ``SQRT2``), and
``SLOT_OF[dy + 1, dx + 1]`` is the slot of a unit move.
"""

from acokit.grid.astar import astar, octile
from acokit.grid.mapfiles import Scenario, read_map, read_scenarios
from acokit.grid.maps import UNKNOWN_POLICIES, Frame, Grid
from acokit.grid.problem import CORNER_POLICIES, GridProblem
from acokit.grid.rosmap import Occupancy, read_image, read_occupancy, read_ros_map
from acokit.grid.walk import DIRS, SLOT_COSTS, SLOT_OF, SQRT2, GridWalk

__all__ = [
    "CORNER_POLICIES",
    "DIRS",
    "SLOT_COSTS",
    "SLOT_OF",
    "SQRT2",
    "UNKNOWN_POLICIES",
    "Frame",
    "GridWalk",
    "Grid",
    "GridProblem",
    "Occupancy",
    "Scenario",
    "astar",
    "octile",
    "read_image",
    "read_map",
    "read_occupancy",
    "read_ros_map",
    "read_scenarios",
]
