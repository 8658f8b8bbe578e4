"""``acokit experiment run|table|runs|ioh|datasets``, ``acokit reproduce table1|table2``,
``acokit ablate``."""

from __future__ import annotations

import functools
import time

import click

from acokit.catalogue import catalogue
from acokit.cli.args import path_inputs
from acokit.cli.plot import _figure_file
from acokit.outputs import check_folder, check_output, write_output

FORMATS = ("markdown", "latex", "csv")


def where_options(func):
    """--workers, --scheduler / --local-dask: where runs go (experiments, ablations, tunes)."""

    @click.option(
        "--workers",
        type=click.IntRange(min=1),
        default=None,
        help="Local worker processes [default: all cores].",
    )
    @click.option(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        default=None,
        help="Run on this Dask distributed scheduler.",
    )
    @click.option(
        "--local-dask",
        type=click.IntRange(min=1),
        default=None,
        metavar="N",
        help="Run on a local Dask cluster of N worker processes.",
    )
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        if kwargs.get("scheduler") is not None and kwargs.get("local_dask") is not None:
            raise click.UsageError("give --scheduler or --local-dask, not both")
        return func(*args, **kwargs)

    return wrapper


def _execution_options(func):
    """--store, --workers, --scheduler / --local-dask, --quiet, --format."""

    @click.option(
        "--store",
        type=click.Path(dir_okay=False),
        default=None,
        help="SQLite results file; finished runs in it are skipped "
        "[default: NAME.sqlite in the current directory].",
    )
    @where_options
    @click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
    @click.option(
        "--format",
        "fmt",
        type=click.Choice(FORMATS),
        default="markdown",
        show_default=True,
        help="Format of the table printed at the end.",
    )
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        return func(*args, **kwargs)

    return wrapper


def _run_and_print(spec, store, workers, scheduler, local_dask, quiet, fmt, paper=False,
                   claims_note="") -> None:  # fmt: skip
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import report, run_experiment

    store = store or f"{spec.name}.sqlite"
    t0 = time.perf_counter()
    new: list[dict] = []
    runs = run_experiment(spec, store=store, workers=workers, scheduler=scheduler,
                          local_dask=local_dask, progress=not quiet,
                          on_result=new.append)  # fmt: skip
    wall = time.perf_counter() - t0
    click.echo(report(runs, None, fmt, spec.layout, paper=paper, ablation=spec.ablation,
                      claims=spec.claims, claims_note=claims_note), nl=False)  # fmt: skip
    if not quiet:
        click.echo(f"acokit: {len(runs)} runs in {store} ({len(new)} new, "
                   f"{len(runs) - len(new)} already done); {wall:.1f} s", err=True)  # fmt: skip


@click.group()
def experiment():
    """Run experiment specs and render their tables."""


@experiment.command("run", short_help="Run (or resume) an experiment spec.")
@click.argument("spec_file", metavar="SPEC", type=click.Path(dir_okay=False))
@_execution_options
def run_cmd(spec_file, store, workers, scheduler, local_dask, quiet, fmt):
    """Run (or resume) the experiment of SPEC (a TOML file) and print its table.

    Each finished run is committed to the store at once; run the same command again after an
    interruption and only the missing runs are done.
    """
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import ExperimentSpec

    spec = ExperimentSpec.from_toml(spec_file)
    _run_and_print(spec, store, workers, scheduler, local_dask, quiet, fmt)


@experiment.command("table", short_help="Render the table of a results store.")
@click.argument("results", metavar="SPEC_OR_STORE", type=click.Path(dir_okay=False))
@click.option("--store", type=click.Path(dir_okay=False), default=None,
              help="With a SPEC: its results store [default: NAME.sqlite in the current "
                   "directory].")  # fmt: skip
@click.option(
    "--format",
    "fmt",
    type=click.Choice(FORMATS),
    default="markdown",
    show_default=True,
    help="Table format.",
)
@click.option(
    "--layout",
    type=click.Choice(("metrics", "repetitions")),
    default=None,
    help="Table I metrics or Table II repetitions [default: the spec's].",
)
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write to this file instead of stdout.",
)
@click.option("--paper/--no-paper", default=None,
              help="Add the paper's unpaired Mann-Whitney p-value [default: for the reproduce "
                   "stores].")  # fmt: skip
@click.option("--verdicts/--no-verdicts", default=None,
              help="Add the ablation's main effects and interactions [default: for ablate "
                   "stores].")  # fmt: skip
@click.option(
    "--claims",
    "only_claims",
    is_flag=True,
    help="Print only the claims and their verdicts (any format, CSV too).",
)
def table_cmd(results, store, fmt, layout, output, paper, verdicts, only_claims):
    """Render the table of a results store (Markdown, LaTeX or CSV): the metrics, paired
    comparisons against the best configuration, the Friedman test, and the verdict on each
    claim of its spec ([[claims]]; the paper's for the reproduce stores).

    SPEC_OR_STORE is a store, or an experiment spec (TOML) whose store is read: its claims
    are then the spec file's, so claims added after the runs get verdicts without a rerun."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import results_table

    claims, source = None, results
    if results.endswith(".toml"):
        claims, source = _spec_store(results, store)
    elif store is not None:
        raise click.UsageError("--store goes with a SPEC; give the store itself instead")
    inputs = [results, source]
    if output:
        check_output(output, inputs)
    text = results_table(source, fmt, layout, paper=paper, ablation=verdicts, claims=claims,
                         only_claims=only_claims)  # fmt: skip
    if output:
        write_output(output, text, inputs)  # never over the store or the spec
    else:
        click.echo(text, nl=False)


def _spec_store(spec_file: str, store: str | None):
    """The claims of a spec file and the path of its store, refused when the store holds
    another spec's runs (claims do not change a spec's hash: adding them keeps the store)."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import ExperimentSpec, Store
    from acokit.experiments.runner import load_datasets, spec_hash
    from acokit.experiments.store import StoreError

    spec = ExperimentSpec.from_toml(spec_file)
    path = store or f"{spec.name}.sqlite"
    with Store.read(path) as s:
        held = s.meta().get("spec_hash", "")
    if held != spec_hash(spec, load_datasets(spec)):
        raise StoreError(f"results store {path} holds the runs of another experiment spec "
                         f"than {spec_file}; give its own with --store")  # fmt: skip
    return spec.claims, path


@experiment.command("runs", short_help="Export every run of a store as CSV.")
@click.argument("results", metavar="RESULTS", type=click.Path(dir_okay=False))
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write the CSV to this file instead of stdout.",
)
def runs_cmd(results, output):
    """Export every run of a results store as CSV (one row per run; ``path`` and
    ``history_best`` are JSON lists, null where no path was known yet)."""
    import json

    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import load_results
    from acokit.experiments.store import _jsonable

    if output:
        check_output(output, [results])
    df = load_results(results)
    for col in ("path", "history_best", "history_cpu_s", "history_evaluations"):
        df[col] = [json.dumps(_jsonable(v)) for v in df[col]]
    text = df.to_csv(index=False)
    if output:
        write_output(output, text, inputs=[results])  # never over the store
    else:
        click.echo(text, nl=False)


@experiment.command("ioh", short_help="Export histories for IOHanalyzer and iohinspector.")
@click.argument("results", metavar="RESULTS", type=click.Path(dir_okay=False))
@click.option(
    "--output",
    "-o",
    required=True,
    type=click.Path(),
    help="Folder to write (one sub-folder per configuration).",
)
def ioh_cmd(results, output):
    """Export the best-so-far histories of a results store in IOHexperimenter's format (JSON
    metadata and .dat files, as ioh's Analyzer logger writes them): load the folder with
    iohinspector's DataManager.add_folder, or zip it for IOHanalyzer. One function per
    dataset; f(x) is the best-so-far gap to the optimum, minimised; evaluations are ant
    walks."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import load_results
    from acokit.experiments.anytime import write_ioh

    check_folder(output)
    files = write_ioh(load_results(results), output, inputs=[results])
    click.echo(f"wrote {len(files)} files under {output}", err=True)


@experiment.command("datasets")
def datasets_cmd():
    """List the built-in datasets."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import builtin_datasets, load_dataset

    for name, path in builtin_datasets().items():
        ds = load_dataset(name)
        if ds.instances[0].kind == "tsp":
            click.echo(f"{name:<10} {len(ds):>3} TSPLIB instances (known optima)  {path}")
            continue
        maps = len({i.map_name for i in ds.instances})
        click.echo(f"{name:<10} {maps:>3} maps {len(ds):>4} instances  {path}")


@click.group()
def reproduce():
    """Reproduce the PFACO paper's tables."""


def _limit_option(func):
    return click.option(
        "--limit",
        type=click.IntRange(min=1),
        default=None,
        help="Only the first N instances of each dataset.",
    )(func)


def _time_limit_option(func):
    return click.option(
        "--time-limit",
        type=float,
        default=120.0,
        show_default=True,
        help="Seconds per run; a run with no path by then fails.",
    )(func)


def _t_suffix(time_limit: float) -> str:
    """Default store names differ when the time limit does (a store belongs to one spec)."""
    return "" if time_limit == 120.0 else f"-t{time_limit:g}"


def _crn_option(func):
    return click.option("--common-random-numbers", "crn", is_flag=True,
                        help="Give every algorithm the same seed on each instance and "
                             "repetition; the paired tests then pair runs.")(func)  # fmt: skip


@reproduce.command("table1", short_help="Table I: 3 datasets x 6 algorithms.")
@_execution_options
@_limit_option
@_time_limit_option
@click.option("--repetitions", type=click.IntRange(min=1), default=1, show_default=True,
              help="Runs of each algorithm on each instance (SD-rep, the run-to-run spread, "
                   "beside the paper's SD-P).")  # fmt: skip
@_crn_option
def table1_cmd(store, workers, scheduler, local_dask, quiet, fmt, limit, time_limit,
               repetitions, crn):  # fmt: skip
    """Table I: 3 datasets x 100 instances x {AS, EAS, MMAS, NCAACO, IHMACO, PFACO} x
    {15-10, 30-20}, with the A* row, then the paper's claims about it and their verdicts."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import table1
    from acokit.experiments.presets import RECONSTRUCTED

    name = (
        "table1"
        + (f"-limit{limit}" if limit else "")
        + _t_suffix(time_limit)
        + (f"-r{repetitions}" if repetitions != 1 else "")
        + ("-crn" if crn else "")
    )
    spec = table1(time_limit=time_limit, name=name, repetitions=repetitions,
                  common_random_numbers=crn, **({"limit": limit} if limit else {}))  # fmt: skip
    _run_and_print(spec, store, workers, scheduler, local_dask, quiet, fmt, paper=True,
                   claims_note=RECONSTRUCTED)  # fmt: skip


@reproduce.command("table2", short_help="Table II: Instance 1 (reconstructed), 10 repetitions.")
@_execution_options
@_time_limit_option
@click.option(
    "--repetitions",
    type=click.IntRange(min=1),
    default=10,
    show_default=True,
    help="Runs of each algorithm on Instance 1 (a reconstruction).",
)
@_crn_option
def table2_cmd(store, workers, scheduler, local_dask, quiet, fmt, time_limit, repetitions, crn):
    """Table II: 10 repetitions of AS, EAS, MMAS, IHMACO, PFACO, with A*, on Instance 1, then
    the paper's claims about it and their verdicts.

    Instance 1 is acokit's reconstruction of the paper's map from its text (the map is not
    published): its optimum is 16.83, where the paper's A* reports 19.657."""
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import table2
    from acokit.experiments.presets import RECONSTRUCTED

    name = (
        "table2"
        + (f"-r{repetitions}" if repetitions != 10 else "")
        + _t_suffix(time_limit)
        + ("-crn" if crn else "")
    )
    spec = table2(time_limit=time_limit, repetitions=repetitions, name=name,
                  common_random_numbers=crn)  # fmt: skip
    _run_and_print(spec, store, workers, scheduler, local_dask, quiet, fmt, paper=True,
                   claims_note=RECONSTRUCTED)  # fmt: skip


def _plot_file(ctx, param, value):

    return None if value is None else _figure_file(ctx, param, value)


@click.command(short_help="Factorial ablation (PFACO's by default), or an ablation path.")
@_execution_options
@_limit_option
@_time_limit_option
@click.option(
    "--dataset",
    "datasets",
    multiple=True,
    default=("10x10", "15x15", "20x20"),
    show_default=True,
    help="Dataset name or path (repeatable).",
)
@click.option("--budget", "budgets", multiple=True, default=("15-10", "30-20"),
              show_default=True,
              help="ANTS-ITERATIONS, or a budget label such as 10-cpu0.2s or 10-200evals "
                   "(repeatable).")  # fmt: skip
@click.option(
    "--repetitions",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Runs of each variant on each instance and budget.",
)
@click.option(
    "--from",
    "source",
    metavar="VARIANT",
    default=None,
    help="Ablation path: the source configuration (a variant name or TOML file).",
)
@click.option(
    "--to",
    "target",
    metavar="VARIANT",
    default=None,
    help="Ablation path: the target configuration (a variant name or TOML file).",
)
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    default=None,
    callback=_plot_file,
    help="Ablation path: also draw the path to this PNG, SVG or PDF file.",
)
@click.option("--seed", type=click.IntRange(min=0), default=None,
              help="The master seed of the runs [default: 0 for a path, 2025 for a factorial "
                   "ablation].")  # fmt: skip
@click.option(
    "--base",
    metavar="VARIANT",
    default=None,
    help="Factorial ablation of this variant (with --factor) [default: PFACO's].",
)
@click.option("--factor", "factors", multiple=True, metavar="NAME=ON/OFF",
              help="A factor of --base: plugin ON when on, OFF in its place when off "
                   "(NAME=ON alone adds or removes ON). Repeatable.")  # fmt: skip
@_crn_option
def ablate(store, workers, scheduler, local_dask, quiet, fmt, limit, time_limit, datasets,
           budgets, repetitions, source, target, plot, seed, base, factors, crn):  # fmt: skip
    """A full 2^k factorial ablation: every on/off combination of the factors of a variant,
    each a plugin added or removed or one plugin swapped for another (--base V --factor
    NAME=ON/OFF ...; grid datasets, the tsplib set or .tsp files). By default PFACO's: ADPI,
    PSPRS and LTOS on/off, 8 variants (off = uniform-init, all-ants, inverse-length without
    re-parenting). Prints the table with paired tests, the Friedman test, and each factor's
    main effect and two-way interactions with CIs and p-values (in path length; on the TSP in
    gap to the optimum, %).

    With --from A --to B: the ablation path from A to B (irace-style). Each step applies the
    one remaining difference (a role's plugin, an extra plugin, a parameter) that gives the
    lowest mean gap on the instances of --dataset (grid datasets or .tsp files), each run
    --repetitions times, at one --budget, until B is reached; prints the path as a table,
    and draws it with --plot."""
    if (source is None) != (target is None):
        raise click.UsageError("an ablation path needs both --from and --to")
    if plot is not None and source is None:
        raise click.UsageError("--plot draws an ablation path: give --from and --to")
    if (base is None) != (not factors):
        raise click.UsageError("a factorial ablation of a variant needs --base and --factor")
    if source is not None:
        if base is not None or crn:
            raise click.UsageError("give --from/--to (a path) or a factorial ablation "
                                   "(--base/--factor, --common-random-numbers), not both")  # fmt: skip
        default = tuple(budgets) == ("15-10", "30-20")
        _ablation_path(source, target, datasets, "15-10" if default else budgets, limit,
                       time_limit, 0 if seed is None else seed, plot, repetitions, workers,
                       scheduler, local_dask, quiet)  # fmt: skip
        return
    # pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.experiments import Budget, ablation

    factorial = {} if base is None else {"ablation": {"base": base, "factors": list(factors)}}
    spec = ablation(time_limit=time_limit, datasets=list(datasets),
                    budgets=[Budget.from_label(b) for b in budgets],
                    repetitions=repetitions, limit=limit, common_random_numbers=crn, **factorial,
                    **({} if seed is None else {"seed": seed}))  # fmt: skip
    if limit or tuple(datasets) != ("10x10", "15x15", "20x20") or repetitions != 1 \
            or tuple(budgets) != ("15-10", "30-20") or base is not None or seed is not None \
            or crn:  # fmt: skip
        import attrs

        # pandas and scipy load here, when the command runs: not at every `acokit` start
        from acokit.experiments.runner import load_datasets, spec_hash

        spec = attrs.evolve(spec, name=f"ablation-{spec_hash(spec, load_datasets(spec))[:8]}")
    _run_and_print(spec, store, workers, scheduler, local_dask, quiet, fmt)


def _ablation_path(source, target, datasets, budgets, limit, time_limit, seed, plot, repetitions,
                   workers, scheduler, local_dask, quiet) -> None:  # fmt: skip
    # optuna, pandas, scipy, matplotlib load here, when the command runs: not at every start
    from acokit.figures.style import save
    from acokit.tune import ablation_path
    from acokit.tune.ablation import path_figure, path_markdown
    from acokit.tune.instances import budget_of, load_instances
    from acokit.tune.spec import _variant

    if isinstance(budgets, tuple) and len(budgets) != 1:
        raise click.UsageError("an ablation path runs at one --budget")
    inputs = [*path_inputs(click.get_current_context(), "plot"), *datasets, source, target]
    if plot is not None:
        check_output(plot, inputs)  # before the runs, not after them
    budget, seconds = budget_of(budgets if isinstance(budgets, str) else budgets[0], "--budget")
    a, b = (_variant(v, catalogue(), k, None) for v, k in ((source, "--from"), (target, "--to")))
    entries = [d if d.endswith(".tsp") else {"path": d, **({"limit": limit} if limit else {})}
               for d in datasets]  # fmt: skip
    instances = load_instances(entries, "--dataset")
    say = None if quiet else (lambda line: click.echo(f"acokit: {line}", err=True))
    path = ablation_path(a, b, instances, budget, seed, seconds or time_limit, progress=say,
                         repetitions=repetitions, workers=workers, scheduler=scheduler,
                         local_dask=local_dask)  # fmt: skip
    click.echo(path_markdown(path, len(instances), budget.label, repetitions), nl=False)
    if plot is not None:
        save(path_figure(path, f"Ablation path {a.name} -> {b.name}, {len(instances)} instances, "
                               f"budget {budget.label}"), plot, inputs=inputs)  # fmt: skip


COMMANDS = [experiment, reproduce, ablate]
