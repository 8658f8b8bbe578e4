"""Click callbacks and helpers that the commands share (a module of no command)."""

from __future__ import annotations

import tomllib

import click

from acokit.errors import ConfigError
from acokit.limits import loads_toml


def parse_point(ctx: click.Context, param: click.Parameter, value: str | None):
    """Click callback: ``"X,Y"`` -> ``(x, y)``."""
    if value is None:
        return None
    try:
        x, y = (int(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"must be X,Y with whole numbers: {value!r}") from None
    return x, y


def path_inputs(ctx: click.Context, *skip: str) -> list[str]:
    """The files a command was given (its `click.Path` parameters but `skip`, its outputs),
    which `acokit.outputs` never writes over."""
    out = []
    for param in ctx.command.params:
        value = ctx.params.get(param.name)
        if isinstance(param.type, click.Path) and param.name not in skip and value is not None:
            out += [str(v) for v in value] if isinstance(value, tuple | list) else [str(value)]
    return out


def parse_params(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]) -> dict:
    """Click callback: ``("rho=0.3", "ltos.depth=1")`` -> ``{"rho": 0.3, "ltos.depth": 1}``."""
    out = {}
    for item in values:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise click.BadParameter(f"must be KEY=VALUE: {item!r}")
        try:
            out[key] = loads_toml(f"v = {raw}", f"--param {key}", ConfigError)["v"]
        except tomllib.TOMLDecodeError:
            out[key] = raw
    return out
