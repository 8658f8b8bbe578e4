"""``acokit tune SPEC.toml --store FILE`` and ``acokit tune table FILE``."""

from __future__ import annotations

import time

import click

from acokit.cli.experiment import where_options


class _SpecOrCommand(click.Group):
    """``acokit tune SPEC.toml ...`` runs a tune; ``acokit tune table FILE`` is a command."""

    def resolve_command(self, ctx, args):
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            return "run", self.commands["run"], args
        return super().resolve_command(ctx, args)


@click.group(cls=_SpecOrCommand, short_help="Tune a variant's plugins and parameters (optuna).")
def tune():
    """Tune a variant's plugins and parameters over training instances with optuna, racing
    the configurations with a paired test; then compare the best with reference variants on
    held-out test instances.

    \b
      acokit tune SPEC.toml --store tune.sqlite   run (or resume) a tune
      acokit tune table tune.sqlite               its trials and test-set comparison

    The store is optuna's SQLite storage: `optuna-dashboard sqlite:///tune.sqlite` opens it.
    """


@tune.command("run", short_help="Run (or resume) a tune spec.")
@click.argument("spec", metavar="SPEC.toml", type=click.Path(dir_okay=False))
@click.option("--store", type=click.Path(dir_okay=False), default=None,
              help="optuna SQLite file; a tune killed at any point resumes from it "
                   "[default: NAME.sqlite in the current directory].")  # fmt: skip
@click.option("--best", "best", type=click.Path(dir_okay=False), default=None,
              help="Write the best configuration to this variant TOML "
                   "[default: NAME-best.toml in the current directory].")  # fmt: skip
@where_options
@click.option("--quiet", "-q", is_flag=True, help="No progress bar or summary lines.")
def run_cmd(spec, store, best, workers, scheduler, local_dask, quiet):
    """Run (or resume) the tune of SPEC.toml; print its best trials and the test-set
    comparison, and write the best configuration as a variant TOML. As many trials race at
    once as there are workers."""
    # optuna, pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.tune import TuneSpec, trials_table, tune

    parsed = TuneSpec.from_toml(spec)
    store = store or f"{parsed.name}.sqlite"
    best = best or f"{parsed.name}-best.toml"
    if not quiet:
        click.echo(f"acokit: tuning '{parsed.name}' on {len(parsed.train)} training instances "
                   f"({len(parsed.test)} test) at {parsed.budget.label}; space:", err=True)  # fmt: skip
        for line in parsed.space.describe():
            click.echo(f"  {line}", err=True)
    t0 = time.perf_counter()
    result = tune(parsed, store, best=best, workers=workers, scheduler=scheduler,
                  local_dask=local_dask, progress=not quiet, inputs=[spec])  # fmt: skip
    click.echo(trials_table(result.study), nl=False)
    if not quiet:
        click.echo(f"acokit: best configuration written to {best} (acokit solve --variant "
                   f"{best}); store {store}; {time.perf_counter() - t0:.1f} s", err=True)  # fmt: skip


@tune.command("table", short_help="Show a tune store's trials and test comparison.")
@click.argument("store", metavar="FILE", type=click.Path(dir_okay=False))
@click.option(
    "--top",
    type=click.IntRange(min=1),
    default=10,
    show_default=True,
    help="How many of the best completed trials to list.",
)
def table_cmd(store, top):
    """The tune in FILE: trials complete, pruned and failed, runs, time, its best trials with
    their configurations, and the test-set comparison."""
    # optuna, pandas and scipy load here, when the command runs: not at every `acokit` start
    from acokit.tune import load_study, trials_table

    click.echo(trials_table(load_study(store), top), nl=False)


COMMANDS = [tune]
