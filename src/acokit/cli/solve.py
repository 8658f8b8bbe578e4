"""``acokit solve`` (``acokit variants`` and ``acokit plugins``: `acokit.cli.listing`)."""

from __future__ import annotations

import json
import math
import sys
from functools import partial

import click

import acokit
from acokit.cli.args import parse_params
from acokit.cli.listing import complete_variant
from acokit.grid import rosmap
from acokit.limits import MAX_ITERATIONS
from acokit.progress import IterationProgress
from acokit.tsp.cli import solve_tsp_command

#: Exit status of ``acokit solve`` when it finds no path (the result is printed all the same).
EXIT_NO_PATH = 1


def _point(ctx, param, value):
    """Kept as text: whether X,Y are metres or cells depends on the map, read later."""
    if value is not None and value.count(",") != 1:
        raise click.BadParameter(f"must be X,Y: {value!r}")
    return value


def _threshold(ctx, param, value):
    """``OCC`` or ``OCC,FREE`` -> (occupied_thresh, free_thresh); one value is both."""
    if value is None:
        return None
    try:
        numbers = [float(v) for v in value.split(",")]
    except ValueError:
        numbers = []
    if len(numbers) not in (1, 2):
        raise click.BadParameter(f"must be OCC or OCC,FREE (probabilities): {value!r}")
    return numbers[0], numbers[-1]


def _iterations(ctx, param, value):
    if not 1 <= value <= MAX_ITERATIONS:
        raise click.BadParameter(f"'iterations' must be a whole number in 1..{MAX_ITERATIONS}: "
                                 f"{value}")  # fmt: skip
    return value


def _params(ctx, param, value):
    return parse_params(ctx, param, value)


@click.command(short_help="Plan a path on a grid map, or a TSP tour.")
@click.argument("map_file", metavar="MAP", type=click.Path(dir_okay=False))
@click.option(
    "--start",
    callback=_point,
    help="Start X,Y: metres in the map frame on a map with a resolution (ROS YAML), "
    "else the cell column,row; grid maps only.",
)
@click.option("--goal", callback=_point, help="Goal X,Y, as --start.")
@click.option(
    "--cells",
    is_flag=True,
    help="--start, --goal and --inflate in cells (column,row from the image's top) "
    "on a map with a resolution too.",
)
@click.option(
    "--inflate",
    type=float,
    default=0.0,
    metavar="R",
    help="Robot radius: block every cell within R of an obstacle (metres on a map "
    "with a resolution, else cells).",
)
@click.option(
    "--unknown",
    type=click.Choice(acokit.grid.UNKNOWN_POLICIES),
    default="blocked",
    show_default=True,
    help="Cells of unknown occupancy (a SLAM map's grey).",
)
@click.option(
    "--threshold",
    callback=_threshold,
    metavar="OCC[,FREE]",
    help="Plain PGM/PNG image: occupancy thresholds [default: 0.65,0.196].",
)
@click.option(
    "--variant",
    default=None,
    shell_complete=complete_variant,
    help="Variant name or TOML file [default: pfaco; mmas-2opt for a .tsp file].",
)
@click.option("--ants", default=30, show_default=True, type=int, help="Ants per iteration (M).")
@click.option(
    "--iterations",
    default=20,
    show_default=True,
    type=int,
    callback=_iterations,
    help=f"Iterations (K), at most {MAX_ITERATIONS}.",
)
@click.option(
    "--seed",
    default=0,
    show_default=True,
    type=click.IntRange(min=0),
    help="Seed of the run's random numbers.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    callback=_params,
    metavar="KEY=VALUE",
    help="Override a parameter: 'rho=0.3' (every plugin that has it), 'ltos.depth=1'.",
)
@click.option(
    "--corner",
    default="strict",
    show_default=True,
    type=click.Choice(acokit.grid.CORNER_POLICIES),
    help="Diagonal move rule.",
)
@click.option("--time-limit", type=float, default=None, help="Seconds before the run stops.")
@click.option(
    "--optimum",
    type=float,
    default=None,
    help="Known optimal tour length of a .tsp file (default: FILE.opt.tour beside it).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--quiet", "-q", is_flag=True, help="No progress lines on stderr during long runs.")
def solve(map_file, start, goal, cells, inflate, unknown, threshold, variant, ants, iterations,
          seed, params, corner, time_limit, optimum, as_json, quiet):  # fmt: skip
    """Plan a path on MAP (Moving AI .map, ASCII rows, ROS map_server .yaml, .pgm/.png
    image) from --start to --goal, or find a short tour of a TSPLIB .tsp file.

    \b
    Exit status (as grep's, for scripts):
      0  a path (or tour) was found;
      1  no path was found: the goal is unreachable, or no ant reached it
         (the result is still printed, with its reason);
      2  a mistake in the command or its input (one line on stderr).
    """
    if map_file.lower().endswith(".tsp"):
        if start is not None or goal is not None:
            raise click.UsageError("--start/--goal apply to grid maps, not to a .tsp file")
        if cells or inflate or unknown != "blocked" or threshold:
            raise click.UsageError("--cells, --inflate, --unknown and --threshold apply to "
                                   "grid maps, not to a .tsp file")  # fmt: skip
        text, found = solve_tsp_command(
            map_file, variant=variant, ants=ants, iterations=iterations, seed=seed,
            params=params, time_limit=time_limit, optimum=optimum, as_json=as_json,
        )  # fmt: skip
        click.echo(text)
        if not found:
            sys.exit(EXIT_NO_PATH)
        return
    if start is None or goal is None:
        raise click.UsageError(f"a grid map needs --start X,Y and --goal X,Y: {map_file}")
    if optimum is not None:
        raise click.UsageError("--optimum applies to .tsp files; a grid's optimum comes from A*")
    grid = _read_grid(map_file, threshold)
    metres = grid.frame is not None and not cells
    start, goal = _coords("--start", start, metres), _coords("--goal", goal, metres)
    variant = variant or "pfaco"
    ticker = None if quiet else IterationProgress(partial(click.echo, err=True), f"{variant}")
    result = acokit.solve(
        grid, start, goal, variant=variant, ants=ants, iterations=iterations, seed=seed,
        params=params, corner=corner, time_limit=time_limit, on_iteration=ticker,
        units="m" if metres else "cells", inflate=inflate, unknown=unknown,
    )  # fmt: skip
    click.echo(json.dumps(result.to_dict()) if as_json else _summary(result, start, goal, metres))
    if not result.success:
        sys.exit(EXIT_NO_PATH)


def _read_grid(map_file: str, threshold: tuple[float, float] | None) -> acokit.Grid:
    if threshold is None:
        return acokit.read_map(map_file)
    if not map_file.lower().endswith(rosmap.IMAGE_SUFFIXES):
        raise click.UsageError("--threshold applies to a plain .pgm/.png image; a ROS .yaml map "
                               "gives occupied_thresh and free_thresh itself")  # fmt: skip
    return rosmap.read_image(map_file, *threshold).grid()


def _coords(option: str, text: str, metres: bool) -> tuple:
    """X,Y as metres (two finite numbers) or as a cell (two whole numbers)."""
    try:
        x, y = (float(v) if metres else int(v) for v in text.split(","))
    except ValueError:
        kind = "numbers (metres)" if metres else "whole numbers (a cell; metres need a ROS map)"
        raise click.BadParameter(f"must be X,Y with {kind}: {text!r}", param_hint=option) from None
    if metres and not (math.isfinite(x) and math.isfinite(y)):
        raise click.BadParameter(f"must be finite metres X,Y: {text!r}", param_hint=option)
    return x, y


def _summary(r: acokit.Result, start, goal, metres: bool = False) -> str:
    if metres and r.path:
        cells = f" (cells {tuple(r.path[0])} -> {tuple(r.path[-1])})"
        head = f"{r.variant}: ({start[0]:g}, {start[1]:g}) -> ({goal[0]:g}, {goal[1]:g}) m{cells}"
    else:
        head = f"{r.variant}: {start} -> {goal}" + (" m" if metres else "")
    if not r.success:
        return f"{head}: no path ({r.reason}); {r.time_s:.3f} s"
    return (
        f"{head}: length {_length(r)}{_gap(r)}, {r.turns} turns, {len(r.path)} cells, "
        f"{r.time_s:.3f} s, best found in iteration {r.convergence_iteration + 1}"
    )


def _length(r: acokit.Result) -> str:
    if r.resolution is None:
        return f"{r.length:.3f}"
    return f"{r.length_m:.3f} m = {r.length:.3f} cells"


def _gap(r: acokit.Result) -> str:
    if r.gap is None:
        return ""
    length_m, optimum_m = r.length_m, r.optimum_m
    if length_m is None or optimum_m is None:  # no resolution: in cells
        return f", optimum {r.optimum:.3f} (gap {100 * r.gap:+.2f}%)"
    extra = length_m - optimum_m
    return f", optimum {optimum_m:.3f} m (gap {100 * r.gap:+.2f}%, {extra:+.3f} m)"


COMMANDS = [solve]
