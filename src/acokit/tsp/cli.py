"""What ``acokit solve FILE.tsp`` prints (the command itself lives in `acokit.cli.solve`)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from acokit.tsp.problem import TSPProblem
from acokit.tsp.solve import DEFAULT_VARIANT, result_dict, solve_tsp, summary


def solve_tsp_command(
    path: str,
    variant: str | None,
    ants: int,
    iterations: int,
    seed: int,
    params: Mapping[str, Any],
    time_limit: float | None,
    optimum: float | None,
    as_json: bool,
) -> tuple[str, bool]:
    """Solve the instance at ``path``; one JSON object or one summary line, and whether a
    tour was found."""
    problem = TSPProblem(path)
    result = solve_tsp(
        problem,
        variant=variant or DEFAULT_VARIANT,
        ants=ants,
        iterations=iterations,
        seed=seed,
        params=params,
        optimum=optimum,
        time_limit=time_limit,
    )
    text = json.dumps(result_dict(result, problem)) if as_json else summary(result, problem)
    return text, result.success
