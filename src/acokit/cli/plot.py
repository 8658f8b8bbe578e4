"""``acokit plot ...``: the figures of `acokit.figures` from the command line.

Every subcommand writes one file, PNG, SVG or PDF by the suffix of ``--output``, at a journal
width chosen by ``--size`` (``column`` 3.5 in, ``page`` 7.16 in). Commands that solve print
one progress line per finished run on stderr; ``--quiet`` silences them. Figure numbers are
the PFACO paper's: Fig. 2 paths and final pheromone, Fig. 3 initial pheromone, Fig. 4
convergence.
"""

from __future__ import annotations

import functools
import io
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

import acokit
from acokit import recording
from acokit.catalogue import catalogue
from acokit.cli.args import parse_point, path_inputs
from acokit.cli.listing import complete_variant
from acokit.errors import ConfigError
from acokit.limits import MAX_ITERATIONS, read_file
from acokit.outputs import check_output
from acokit.paper import PAPER_VARIANTS
from acokit.progress import IterationProgress
from acokit.tsp import DEFAULT_VARIANT, TSPProblem, solve_tsp

# Each command imports what it draws with (the figures, the experiments, pandas) when it runs:
# `acokit` loads every command module when it starts, and `acokit solve` must start quickly.


def _point(ctx, param, value):
    return parse_point(ctx, param, value)


def _instance(func: Callable) -> Callable:
    """MAP, --start, --goal, --corner."""
    for deco in reversed([
        click.argument("map_file", metavar="MAP", type=click.Path(dir_okay=False)),
        click.option("--start", callback=_point, required=True, help="Start point X,Y."),
        click.option("--goal", callback=_point, required=True, help="Goal point X,Y."),
        click.option("--corner", default="strict", show_default=True,
                     type=click.Choice(acokit.grid.CORNER_POLICIES), help="Diagonal move rule."),
    ]):  # fmt: skip
        func = deco(func)
    return func


def _budget(func: Callable) -> Callable:
    """--ants, --iterations, --seed."""
    for deco in reversed([
        click.option("--ants", default=30, show_default=True, type=int, help="Ants (M)."),
        click.option("--iterations", default=20, show_default=True,
                     type=click.IntRange(1, MAX_ITERATIONS), help="Iterations (K)."),
        click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
                     help="Seed (repetition r uses seed + r)."),
    ]):  # fmt: skip
        func = deco(func)
    return func


def _reduction(func: Callable) -> Callable:
    """--reduce, --direction: how a cell's value is made of its edges' pheromone."""
    for deco in reversed([
        click.option("--reduce", default="max", show_default=True,
                     type=click.Choice(["max", "sum", "mean"]), help="Edge pheromone -> cell value."),
        click.option("--direction", default="in", show_default=True,
                     type=click.Choice(["in", "out"]),
                     help="Reduce over moves into the cell or out of it."),
    ]):  # fmt: skip
        func = deco(func)
    return func


def _figure_file(ctx, param, value: str) -> str:
    """Click callback: refuse an unknown figure format before any solve starts."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures.style import FORMATS

    if value.rpartition(".")[2].lower() not in FORMATS or "." not in value:
        raise click.BadParameter(f"must end in {', '.join('.' + f for f in FORMATS)}: {value!r}")
    return value


def _size(default: str) -> Callable[[Callable], Callable]:
    """--size: a journal width preset (or a width in inches)."""

    def parse(ctx, param, value: str) -> str | float:
        # matplotlib loads here, when the command runs: not at every `acokit` start
        from acokit.figures.style import SIZES

        if value in SIZES:
            return value
        try:
            inches = float(value)
        except ValueError:
            inches = math.nan
        if not (math.isfinite(inches) and 1.0 <= inches <= 30.0):
            raise click.BadParameter(f"must be {' or '.join(SIZES)} or a width in inches "
                                     f"in [1, 30]: {value!r}")  # fmt: skip
        return inches

    return click.option("--size", default=default, show_default=True, callback=parse,
                        metavar="column|page|INCHES",
                        help="Figure width: one column (3.5 in), a page's two columns "
                             "(7.16 in) or inches; fonts stay 7-8 pt.")  # fmt: skip


def _title(ctx, param, value: str | None) -> str | None:
    """Click callback: a title matplotlib cannot draw is refused before any solve starts."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures.style import check_mathtext

    return check_mathtext(value, "--title")


def _variants_option(what: str) -> Callable[[Callable], Callable]:
    """--variant, repeatable, each a name or names joined by commas."""
    return click.option(
        "--variant",
        "variant_names",
        multiple=True,
        metavar="NAME[,NAME...]",
        shell_complete=complete_variant,
        help=f"{what} (default: the paper's six that are installed).",
    )


def _title_option(func: Callable, text: str = "Figure title, e.g. the map and budget "
                  "[default: none; a caption says it].") -> Callable:  # fmt: skip
    return click.option("--title", default=None, callback=_title, help=text)(func)


def _output(func: Callable) -> Callable:
    """--output, --quiet; the output is checked (`acokit.outputs`) before the command runs."""

    @functools.wraps(func)
    def checked(*args, **kwargs):
        check_output(kwargs["output"], path_inputs(click.get_current_context(), "output"))
        return func(*args, **kwargs)

    checked = click.option("--quiet", "-q", is_flag=True,
                           help="No progress lines on stderr.")(checked)  # fmt: skip
    return click.option("--output", "-o", required=True, type=click.Path(dir_okay=False),
                        callback=_figure_file, help="Figure file: .png, .svg or .pdf.")(checked)  # fmt: skip


#: --dpi's range: below 50 a PNG is unreadable, above 2400 it is only large.
DPI_RANGE = (50, 2400)


def _output_options(func: Callable) -> Callable:
    """--dpi (and --output, --quiet through `_output`)."""
    return click.option("--dpi", default=300, show_default=True, type=click.IntRange(*DPI_RANGE),
                        help="Resolution of a PNG, in dots per inch (PDF and SVG are vector; "
                             "their heat maps keep one pixel per cell).")(_output(func))  # fmt: skip


def _cmap(ctx, param, value: str) -> str:
    """Click callback: a matplotlib colormap, or one line naming the close ones."""
    import difflib

    import matplotlib as mpl

    if value in mpl.colormaps:
        return value
    close = difflib.get_close_matches(value, list(mpl.colormaps), n=3)
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures.style import UNIFORM_CMAPS

    hint = f"did you mean {', '.join(close)}?" if close else \
        f"perceptually uniform: {', '.join(UNIFORM_CMAPS)}"  # fmt: skip
    raise click.BadParameter(f"{value!r} is not a matplotlib colormap; {hint}")


def _cmap_option(func: Callable) -> Callable:
    return click.option("--cmap", default="viridis", show_default=True, callback=_cmap,
                        metavar="NAME", help="Colormap of the heat maps (any matplotlib "
                        "colormap; viridis, cividis, plasma, inferno and magma are "
                        "perceptually uniform).")(func)  # fmt: skip


def _progress(quiet: bool) -> Callable[[str], None] | None:
    return None if quiet else functools.partial(click.echo, err=True)


def read_runs(path: str | Path) -> Any:
    """The runs table of RESULTS: a runs ``.csv`` file, or else an experiment results store.

    Args:
        path: the file.

    Returns:
        The runs as a pandas DataFrame, one row per run.

    Raises:
        ConfigError: a missing, too large or unreadable CSV file.
        StoreError: a file that is no results store.
    """
    path = Path(path)
    if path.suffix.lower() != ".csv":
        from acokit.experiments import load_results  # pandas and the runner: only for a store

        return load_results(path)
    import pandas as pd  # a heavy import, for the commands that read results only

    if not path.exists():
        raise ConfigError(f"results file not found: {path}")
    try:
        return pd.read_csv(io.BytesIO(read_file(path, "results", ConfigError)))
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        reason = next((line for line in str(exc).splitlines() if line.strip()), type(exc).__name__)
        raise ConfigError(f"runs CSV {path} cannot be read: {reason}") from None


def _from_results(path: str, figure: Callable[..., Any], **options: Any) -> Any:
    """``figure`` of the runs that RESULTS holds; an error in those runs names the file."""
    runs = read_runs(path)
    try:
        return figure(runs, **options)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _write(fig: Any, output: str, quiet: bool, dpi: int = 300) -> None:
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import style

    path = style.save(fig, output, dpi=dpi,
                         inputs=path_inputs(click.get_current_context(), "output"))  # fmt: skip
    if not quiet:
        click.echo(f"wrote {path}", err=True)


def _variants(names: tuple[str, ...]) -> list[str]:
    """The names given (comma lists allowed), or the paper's Fig. 2 variants installed."""
    out = [n for item in names for n in item.split(",") if n]
    if out:
        return out
    known = catalogue().variants
    return [v for v in PAPER_VARIANTS if v in known]


@click.group(short_help="Draw figures of runs and results.")
def plot() -> None:
    """Draw figures: paths, pheromone maps, convergence, initial pheromone, ablations."""


@plot.command(name="map", short_help="The map itself, start and goal marked (Fig. 1).")
@click.argument("map_file", metavar="MAP", type=click.Path(dir_okay=False))
@click.option("--start", callback=_point, default=None, help="Mark this start point X,Y.")
@click.option("--goal", callback=_point, default=None, help="Mark this goal point X,Y.")
@_title_option
@_size("column")
@_output_options
def map_(map_file, start, goal, title, size, output, quiet, dpi):
    """The map: obstacles dark and hatched, free cells white, the cell grid, and the start
    and goal when given: the paper's Fig. 1 (an example map of the dataset)."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import maps

    fig = maps.map_figure(acokit.read_map(map_file), start, goal, title=title, size=size)
    _write(fig, output, quiet, dpi)


@plot.command(short_help="The best path of one run on its map.")
@_instance
@_budget
@click.option(
    "--variant",
    default="pfaco",
    show_default=True,
    shell_complete=complete_variant,
    help="Variant name or TOML file.",
)
@click.option(
    "--walks",
    "walks_of",
    type=click.IntRange(min=1),
    default=None,
    metavar="K",
    help="Also draw every ant's walk of iteration K (1 = first).",
)
@_size("column")
@_output_options
def path(map_file, start, goal, corner, ants, iterations, seed, variant, walks_of, size, output,
         quiet, dpi):  # fmt: skip
    """The map with the best path of one run, start and goal marked."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import maps

    if walks_of is not None and walks_of > iterations:
        raise click.BadParameter(f"iteration {walks_of} > --iterations {iterations}",
                                 param_hint="--walks")  # fmt: skip
    recorder = recording.WalkRecorder(walks_of - 1) if walks_of else None
    progress = _progress(quiet)
    ticker = progress and IterationProgress(progress, f"{variant} seed {seed}")
    grid = acokit.read_map(map_file)
    result = acokit.solve(grid, start, goal, variant, ants, iterations, seed, corner=corner,
                          on_iteration=recording.chain(recorder, ticker))  # fmt: skip
    if progress:
        progress(f"{result.variant} seed {seed}: "
                 f"{f'{result.length:.3f}' if result.success else 'no path'}")  # fmt: skip
    fig = maps.path_figure(grid, result, start, goal, walks=recorder, size=size)
    _write(fig, output, quiet, dpi)


@plot.command(short_help="Paths and final pheromone of variants (Fig. 2).")
@_instance
@_budget
@_variants_option("Variants side by side")
@_reduction
@click.option("--normalise", is_flag=True, help="Divide each panel by its maximum.")
@click.option("--colorbar", default="shared", show_default=True,
              type=click.Choice(["shared", "each"]),
              help="One scale shared by all panels, so that pheromone levels compare between "
                   "algorithms, or a colour bar per panel, each scaled to its own maximum "
                   "(at column width only for up to two variants).")  # fmt: skip
@_cmap_option
@_size("page")
@_title_option
@_output_options
def pheromone(map_file, start, goal, corner, ants, iterations, seed, variant_names, reduce,
              direction, normalise, colorbar, cmap, size, title, output, quiet, dpi):  # fmt: skip
    """Paths (top) and final pheromone heat maps (bottom) of several variants: the paper's
    Fig. 2."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import pheromone

    grid = acokit.read_map(map_file)
    runs = recording.run_variants(grid, start, goal, _variants(variant_names), ants, iterations,
                                 seed, 1, corner, _progress(quiet))  # fmt: skip
    results = {name: rs[0] for name, rs in runs.items()}
    fig = pheromone.pheromone_figure(grid, start, goal, results, corner=corner, reduce=reduce,
                                    direction=direction, normalise=normalise,
                                    colorbar=colorbar, cmap=cmap, size=size,
                                    title=title)  # fmt: skip
    _write(fig, output, quiet, dpi)


@plot.command(short_help="Length per iteration over runs (Fig. 4).")
@_instance
@_budget
@_variants_option("Variants to compare")
@click.option(
    "--repetitions",
    "-r",
    default=10,
    show_default=True,
    type=click.IntRange(min=1),
    help="Runs per variant, seeds seed..seed+r-1.",
)
@click.option(
    "--spread",
    default="minmax",
    show_default=True,
    type=click.Choice(["minmax", "std"]),
    help="Band over repetitions: min-max, or mean +- 1 SD (clipped at 0).",
)
@_size("column")
@_title_option
@_output_options
def convergence(map_file, start, goal, corner, ants, iterations, seed, variant_names,
                repetitions, spread, size, title, output, quiet, dpi):  # fmt: skip
    """Best-so-far and mean path length per iteration, mean and band over runs, with the
    optimum: the paper's Fig. 4."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import convergence

    grid = acokit.read_map(map_file)
    runs = recording.run_variants(grid, start, goal, _variants(variant_names), ants, iterations,
                                 seed, repetitions, corner, _progress(quiet))  # fmt: skip
    _write(convergence.convergence_figure(runs, spread=spread, size=size, title=title), output,
           quiet, dpi)  # fmt: skip


@plot.command(short_help="A TSP instance's best tour.")
@click.argument("tsp_file", metavar="FILE.tsp", type=click.Path(dir_okay=False, exists=True))
@click.option(
    "--variant",
    default=None,
    shell_complete=complete_variant,
    help="Variant name or TOML file [default: the TSP's].",
)
@click.option("--ants", default=30, show_default=True, type=int, help="Ants (M).")
@click.option("--iterations", default=100, show_default=True, type=int, help="Iterations (K).")
@click.option(
    "--seed",
    default=0,
    show_default=True,
    type=click.IntRange(min=0),
    help="Seed of the run's random numbers.",
)
@click.option("--optimal-tour", type=click.Path(dir_okay=False, exists=True), default=None,
              help="Draw this .opt.tour dashed beneath [default: NAME.opt.tour beside the "
                   "file, if any].")  # fmt: skip
@_size("column")
@_output_options
def tour(tsp_file, variant, ants, iterations, seed, optimal_tour, size, output, quiet, dpi):
    """A TSP instance's best tour (TSPLIB .tsp file), optionally over the optimal one."""
    from pathlib import Path

    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import tour

    problem = TSPProblem(tsp_file)
    progress = _progress(quiet)
    name = variant or DEFAULT_VARIANT
    ticker = progress and IterationProgress(progress, f"{name} seed {seed}")
    result = solve_tsp(problem, variant=name, ants=ants, iterations=iterations, seed=seed,
                       on_iteration=ticker)  # fmt: skip
    if progress:
        progress(f"{result.variant} seed {seed}: {result.length:g}")
    beside = Path(tsp_file).with_suffix(".opt.tour")
    optimal = optimal_tour or (beside if beside.is_file() else None)
    _write(tour.tour_figure(problem, result, optimal=optimal, size=size), output, quiet, dpi)


@plot.command(short_help="Best-so-far per iteration from a store.")
@click.argument("results", type=click.Path(dir_okay=False, exists=True))
@click.option("--budget", default=None, help="Only the runs of this budget, e.g. 30-20.")
@click.option("--instance", default=None, help="Only the runs of this instance.")
@click.option(
    "--spread",
    default="minmax",
    show_default=True,
    type=click.Choice(["minmax", "std"]),
    help="Band over runs: min-max, or mean +- 1 SD (clipped at 0).",
)
@click.option("--relative/--absolute", default=None,
              help="Gap to each instance's optimum (%) or raw length [default: gap when the "
                   "runs span several instances].")  # fmt: skip
@functools.partial(_title_option, text="Figure title.")
@_size("column")
@_output_options
def history(results, budget, instance, spread, relative, title, size, output, quiet, dpi):
    """Best-so-far length (or gap) per iteration of each variant, from RESULTS (an experiment
    store or CSV with a history_best column): mean and spread over its runs."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import convergence

    fig = _from_results(
        results,
        convergence.convergence_figure,
        spread=spread,
        title=title,
        budget=budget,
        instance=instance,
        relative=relative,
        size=size,
    )
    _write(fig, output, quiet, dpi)


@plot.command(name="init", short_help="Initial pheromone of each strategy (Fig. 3).")
@_instance
@click.option("--strategy", "strategies", multiple=True, metavar="NAME[,NAME...]",
              help="Initial-pheromone plugins or variants (default: the paper's six, "
                   "uniform-init ... adpi, those installed).")  # fmt: skip
@_reduction
@_cmap_option
@_size("column")
@_title_option
@_output_options
def init_(map_file, start, goal, corner, strategies, reduce, direction, cmap, size, title, output,
          quiet, dpi):  # fmt: skip
    """Initial pheromone of each strategy, normalised to [0, 1]: the paper's Fig. 3, panels
    (a)-(f) in its order, reconstructed strategies marked (approx.)."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import pheromone

    names = [n for item in strategies for n in item.split(",") if n] or None
    fig = pheromone.initial_pheromone_figure(acokit.read_map(map_file), start, goal, names,
                                            corner=corner, reduce=reduce,
                                            direction=direction, cmap=cmap, size=size,
                                            title=title)  # fmt: skip
    _write(fig, output, quiet, dpi)


@plot.command(short_help="Ablation factors on/off vs gap and time.")
@click.argument("results", type=click.Path(dir_okay=False, exists=True))
@functools.partial(_title_option, text="Figure title.")
@click.option("--budget", default=None, help="Only the runs of this budget, e.g. 30-20.")
@click.option("--dataset", default=None, help="Only the runs of this dataset, e.g. 10x10.")
@click.option("--confidence", default=0.95, show_default=True,
              type=click.FloatRange(0, 1, min_open=True, max_open=True),
              help="Level of the t intervals of the means.")  # fmt: skip
@_size("page")
@_output_options
def ablation(results, title, budget, dataset, confidence, size, output, quiet, dpi):
    """Each factor on/off vs mean gap and time with t confidence intervals, from RESULTS (CSV
    or an experiment store); the title names dataset, budget and n. The factors are those of
    the store's factorial ablation (`acokit ablate --factor`, a spec's [ablation]), else
    PFACO's components (ADPI, PSPRS, LTOS)."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import ablation

    fig = _from_results(results, ablation.ablation_figure, title=title, budget=budget,
                        dataset=dataset, confidence=confidence, size=size,
                        design=_ablation_design(results))  # fmt: skip
    _write(fig, output, quiet, dpi)


def _ablation_design(path: str) -> Any:
    """The factors on in each cell of the factorial ablation that a store's spec records
    (variant labels x factors); None for a CSV file or a store of no recorded factors."""
    if Path(path).suffix.lower() == ".csv":
        return None
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import Ablation, Store

    with Store.read(path) as store:
        factors = store.spec().get("ablation")
    return None if factors is None else Ablation.of(factors).design()


def _targets(ctx, param, value: str) -> tuple[float, ...]:
    """Click callback: ``"0.1,0.05,0"`` -> target gaps (fractions of the optimum)."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments.anytime import check_targets

    try:
        gaps = [float(v) for v in value.split(",") if v.strip()]
    except ValueError:
        raise click.BadParameter(f"must be gaps like 0.1,0.01,0: {value!r}") from None
    try:
        return check_targets(gaps)
    except ConfigError as exc:
        raise click.BadParameter(str(exc)) from None


@plot.command(short_help="Critical-difference diagram from a store.")
@click.argument("results", type=click.Path(dir_okay=False, exists=True))
@click.option("--dataset", default=None, help="Only this dataset [default: all instances].")
@click.option("--budget", default=None, help="Only this budget, e.g. 30-20 [default: all].")
@click.option("--alpha", default=0.05, show_default=True, type=click.FloatRange(0, 1,
              min_open=True, max_open=True), help="Significance level of the bars.")  # fmt: skip
@click.option("--method", default="holm", show_default=True,
              type=click.Choice(["holm", "nemenyi", "bonferroni-dunn"]),
              help="Post-hoc test: pairwise Wilcoxon-Holm, Nemenyi's critical difference "
                   "(all pairs) or Bonferroni-Dunn's (against --control).")  # fmt: skip
@click.option("--control", default=None, metavar="NAME",
              help="Bonferroni-Dunn's control: a configuration (PFACO-30-20) or a variant "
                   "run at one budget [default: the best mean rank].")  # fmt: skip
@functools.partial(_title_option, text="Figure title.")
@_size("page")
@_output_options
def cd(results, dataset, budget, alpha, method, control, title, size, output, quiet, dpi):
    """Critical-difference diagram from RESULTS (an experiment store or its runs CSV): mean
    rank per instance of each configuration, with the Friedman test in the title. Bars join
    those not significantly different by pairwise Wilcoxon signed-rank tests with Holm's
    correction (--method holm), or whose mean ranks are less than Nemenyi's critical
    difference apart (nemenyi, CD bar drawn); bonferroni-dunn draws the interval control
    +/- CD."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import comparison

    if control is not None and method != "bonferroni-dunn":
        raise click.BadParameter("only with --method bonferroni-dunn", param_hint="--control")
    fig = _from_results(
        results,
        comparison.cd_figure,
        dataset=dataset,
        budget=budget,
        alpha=alpha,
        title=title,
        size=size,
        method=method,
        control=control,
    )
    _write(fig, output, quiet, dpi)


@plot.command(short_help="Anytime performance (ECDF) from a store.")
@click.argument("results", type=click.Path(dir_okay=False, exists=True))
@click.option(
    "--targets",
    default="0.2,0.1,0.05,0.02,0.01,0",
    show_default=True,
    callback=_targets,
    help="Target gaps to the optimum (0.01 = 1%).",
)
@click.option("--dataset", default=None, help="Only this dataset.")
@click.option("--budget", default=None, help="Only this budget, e.g. 30-20.")
@click.option("--over", "x", type=click.Choice(("iterations", "evaluations", "cpu")),
              default="iterations", show_default=True,
              help="The x axis: iterations, evaluations (ant walks: fair between colony sizes) "
                   "or the runs' CPU seconds.")  # fmt: skip
@functools.partial(_title_option, text="Figure title.")
@_size("page")
@_output_options
def ecdf(results, targets, dataset, budget, x, title, size, output, quiet, dpi):
    """Anytime performance from RESULTS' best-so-far histories: the ECDF of (run, target)
    pairs reached per iteration (or evaluation, or CPU second: --over), and the expected
    running time per target in the same unit. Over iterations a larger colony is charged no
    more per iteration than a smaller one; --over evaluations or cpu compares them fairly."""
    # matplotlib loads here, when the command runs: not at every `acokit` start
    from acokit.figures import comparison

    fig = _from_results(
        results,
        comparison.ecdf_figure,
        targets=targets,
        dataset=dataset,
        budget=budget,
        title=title,
        size=size,
        x=x,
    )
    _write(fig, output, quiet, dpi)


COMMANDS = [plot]
