"""``acokit solve`` (``acokit variants`` and ``acokit plugins``: `acokit.cli.listing`)."""

from __future__ import annotations

import json
import sys
from functools import partial

import click

import acokit
from acokit.cli.listing import complete_variant
from acokit.limits import MAX_ITERATIONS
from acokit.progress import IterationProgress

#: Exit status of ``acokit solve`` when it finds no path (the result is printed all the same).
EXIT_NO_PATH = 1


def _point(ctx, param, value):
    from acokit.cli import parse_point

    return parse_point(ctx, param, value)


def _iterations(ctx, param, value):
    if not 1 <= value <= MAX_ITERATIONS:
        raise click.BadParameter(f"'iterations' must be a whole number in 1..{MAX_ITERATIONS}: "
                                 f"{value}")  # fmt: skip
    return value


def _params(ctx, param, value):
    from acokit.cli import parse_params

    return parse_params(ctx, param, value)


@click.command(short_help="Plan a path on a grid map, or a TSP tour.")
@click.argument("map_file", metavar="MAP", type=click.Path(dir_okay=False))
@click.option("--start", callback=_point, help="Start point X,Y (column,row); grid maps only.")
@click.option("--goal", callback=_point, help="Goal point X,Y (column,row); grid maps only.")
@click.option("--variant", default=None, shell_complete=complete_variant,
              help="Variant name or TOML file [default: pfaco; mmas-2opt for a .tsp file].")
@click.option("--ants", default=30, show_default=True, type=int, help="Ants per iteration (M).")
@click.option("--iterations", default=20, show_default=True, type=int, callback=_iterations,
              help=f"Iterations (K), at most {MAX_ITERATIONS}.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of the run's random numbers.")
@click.option("--param", "params", multiple=True, callback=_params, metavar="KEY=VALUE",
              help="Override a parameter: 'rho=0.3' (every plugin that has it), 'ltos.depth=1'.")
@click.option("--corner", default="strict", show_default=True,
              type=click.Choice(acokit.grid.CORNER_POLICIES), help="Diagonal move rule.")
@click.option("--time-limit", type=float, default=None, help="Seconds before the run stops.")
@click.option("--optimum", type=float, default=None,
              help="Known optimal tour length of a .tsp file (default: FILE.opt.tour beside it).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--quiet", "-q", is_flag=True, help="No progress lines on stderr during long runs.")
def solve(map_file, start, goal, variant, ants, iterations, seed, params, corner, time_limit,
          optimum, as_json, quiet):  # fmt: skip
    """Plan a path on MAP (Moving AI .map or ASCII rows) from --start to --goal,
    or find a short tour of a TSPLIB .tsp file.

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
        from acokit.tsp.cli import solve_tsp_command

        click.echo(solve_tsp_command(
            map_file, variant=variant, ants=ants, iterations=iterations, seed=seed,
            params=params, time_limit=time_limit, optimum=optimum, as_json=as_json,
        ))  # fmt: skip
        return
    if start is None or goal is None:
        raise click.UsageError(f"a grid map needs --start X,Y and --goal X,Y: {map_file}")
    if optimum is not None:
        raise click.UsageError("--optimum applies to .tsp files; a grid's optimum comes from A*")
    variant = variant or "pfaco"
    ticker = None if quiet else IterationProgress(partial(click.echo, err=True), f"{variant}")
    result = acokit.solve(
        map_file, start, goal, variant=variant, ants=ants, iterations=iterations, seed=seed,
        params=params, corner=corner, time_limit=time_limit, on_iteration=ticker,
    )  # fmt: skip
    click.echo(json.dumps(result.to_dict()) if as_json else _summary(result, start, goal))
    if not result.success:
        sys.exit(EXIT_NO_PATH)


def _summary(r: acokit.Result, start, goal) -> str:
    head = f"{r.variant}: {start} -> {goal}"
    if not r.success:
        return f"{head}: no path ({r.reason}); {r.time_s:.3f} s"
    gap = f", optimum {r.optimum:.3f} (gap {100 * r.gap:+.2f}%)" if r.gap is not None else ""
    return (
        f"{head}: length {r.length:.3f}{gap}, {r.turns} turns, {len(r.path)} cells, "
        f"{r.time_s:.3f} s, best found in iteration {r.convergence_iteration + 1}"
    )


COMMANDS = [solve]
