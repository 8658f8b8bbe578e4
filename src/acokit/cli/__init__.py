"""The ``acokit`` command line. Each module of this package contributes ``COMMANDS``.

A user's mistake (any [`acokit.AcokitError`][acokit.AcokitError]) prints one line on stderr and
exits 2; never a traceback, unless asked for with ``acokit --debug`` or ``ACOKIT_DEBUG=1`` (then
the whole chain, down to a plugin's own error and the generated kernel's lines).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
import traceback

import click

from acokit.errors import AcokitError

_debug = False


def _set_debug(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    global _debug
    _debug = _debug or value


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="acokit")
@click.option("--debug", is_flag=True, expose_value=False, is_eager=True, callback=_set_debug,
              help="On an error, print the whole traceback (also: ACOKIT_DEBUG=1).")  # fmt: skip
def cli() -> None:
    """Build, run and compare Ant Colony Optimization variants."""


for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    for _command in getattr(importlib.import_module(f"{__name__}.{_info.name}"), "COMMANDS", ()):
        cli.add_command(_command)


def main() -> None:
    """Entry point: run the CLI, turning acokit errors into one line on stderr."""
    global _debug
    _debug = False
    try:
        cli.main(standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("acokit: interrupted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"acokit: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except AcokitError as exc:
        if _debug or os.environ.get("ACOKIT_DEBUG", "") not in ("", "0"):
            traceback.print_exception(exc)
        click.echo(f"acokit: error: {exc}", err=True)
        sys.exit(2)
    except MemoryError:
        click.echo("acokit: error: out of memory: use fewer ants or a smaller map", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        click.echo("acokit: interrupted", err=True)
        sys.exit(130)
