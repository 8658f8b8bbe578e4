"""The symmetric travelling salesman problem (TSPLIB) on acokit's generic engine.

```python
from acokit.tsp import solve_tsp

r = solve_tsp("tests/data/tsplib/eil51.tsp", variant="mmas-2opt", ants=30, iterations=100)
print(r.length, r.gap, r.path[:5])  # path: TSPLIB city ids from city 1
```

Variants made for the TSP: ``mmas-2opt`` (the default), ``acs-2opt``, ``as-2opt``; every
generic variant (``as``, ``eas``, ``asrank``, ``mmas``, ``acs``, ``bwas`` and their
``-classic`` forms) runs too. ``params={"or_opt": True}`` adds Or-opt to the local search.
See `acokit.tsp.problem` for how candidate lists map the TSP onto ``(n, k)`` arrays.
"""

from acokit.tsp.problem import DEFAULT_CANDIDATES, TSPProblem
from acokit.tsp.solve import DEFAULT_VARIANT, known_optimum, load_problem, solve_tsp
from acokit.tsp.tsplib import (
    EDGE_WEIGHT_TYPES,
    Instance,
    distance_matrix,
    read_tour,
    read_tsp,
    tour_length,
)

__all__ = [
    "DEFAULT_CANDIDATES",
    "DEFAULT_VARIANT",
    "EDGE_WEIGHT_TYPES",
    "Instance",
    "TSPProblem",
    "distance_matrix",
    "known_optimum",
    "load_problem",
    "read_tour",
    "read_tsp",
    "solve_tsp",
    "tour_length",
]
