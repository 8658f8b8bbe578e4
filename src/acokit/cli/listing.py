"""``acokit variants`` and ``acokit plugins``: what is installed, as aligned tables or JSON;
and the shell-completion callbacks that offer variant and plugin names."""

from __future__ import annotations

import contextlib
import io
import json
from collections.abc import Iterable, Sequence
from typing import Any

import attrs
import click
from click.shell_completion import CompletionItem

from acokit.catalogue import Registry, catalogue
from acokit.errors import AcokitError
from acokit.ranges import range_of
from acokit.validators import rule_of


def table(rows: Iterable[Sequence[str]]) -> list[str]:
    """Rows as lines whose columns start at the same positions (the last one unpadded)."""
    rows = [list(map(str, r)) for r in rows]
    if not rows:
        return []
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]) - 1)]
    return ["  ".join([*(c.ljust(w) for c, w in zip(r, widths, strict=False)), r[-1]]).rstrip()
            for r in rows]  # fmt: skip


def _dumps(data: Any) -> str:
    return json.dumps(data, indent=2, default=repr)  # a callable default shows as its repr


# --------------------------------------------------------------------------- shell completion


def _names(kind: str) -> list[str]:
    """Installed variant or plugin names; none when the catalogue cannot load. Completing
    prints nothing into the shell: neither a traceback nor a refused package's warning line
    (the catalogue leaves a broken package out, and the next command says why)."""
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            return sorted(getattr(catalogue(), kind))
    except AcokitError:
        return []


def complete_variant(ctx: click.Context, param: click.Parameter, incomplete: str):
    """Complete a variant name (after the last comma of ``as,mm``); with no name matching,
    a file name (a variant TOML file)."""
    head, comma, last = incomplete.rpartition(",")
    found = [CompletionItem(head + comma + n) for n in _names("variants") if n.startswith(last)]
    return found or [CompletionItem(incomplete, type="file")]


def complete_plugin(ctx: click.Context, param: click.Parameter, incomplete: str):
    """Complete an installed plugin's name."""
    return [CompletionItem(n) for n in _names("plugins") if n.startswith(incomplete)]


# --------------------------------------------------------------------------- acokit variants


def _variant_problems(reg: Registry, names: Iterable[str]) -> list[str] | None:
    """Problem kinds every plugin of the variant works on (None: any problem)."""
    declared = [reg.plugin_class(n).problems for n in names]
    kinds = [set(k) for k in declared if k is not None]
    return sorted(set.intersection(*kinds)) if kinds else None


def _variant_dict(reg: Registry, name: str) -> dict[str, Any]:
    v = reg.variants[name]
    plugins = []
    for spec in v.plugins:
        cls = reg.plugin_class(spec.name)
        values = {**cls.defaults(), **spec.kwargs}
        plugins.append({"name": spec.name, "params": {k: values[k] for k in cls.parameter_names()}})
    return {"name": name, "description": v.description, "source": v.source,
            "approximation": v.approximation, "plugins": plugins,
            "problems": _variant_problems(reg, v.names())}  # fmt: skip


@click.command(short_help="List the named variants.")
@click.option("--verbose", "-v", is_flag=True, help="Show each variant's plugins and parameters.")
@click.option("--json", "as_json", is_flag=True,
              help="Print a JSON list: name, description, source, plugins with every parameter "
                   "value, problems.")  # fmt: skip
def variants(verbose, as_json):
    """List the named variants: name, description, [approximation] where it is not the
    published algorithm."""
    reg = catalogue()
    names = sorted(reg.variants)
    if as_json:
        click.echo(_dumps([_variant_dict(reg, n) for n in names]))
        return
    rows = [(n, reg.variants[n].description + (" [approximation]" if reg.variants[n].approximation
                                                 else "")) for n in names]  # fmt: skip
    for (name, _), line in zip(rows, table(rows), strict=True):
        click.echo(line)
        if verbose:
            for plugin in _variant_dict(reg, name)["plugins"]:
                shown = ", ".join(f"{k}={v!r}" for k, v in plugin["params"].items())
                click.echo(f"    {plugin['name']}({shown})")
            if reg.variants[name].source:
                click.echo(f"    source: {reg.variants[name].source}")


# --------------------------------------------------------------------------- acokit plugins


def _default(field: attrs.Attribute) -> Any:
    """A field's default value; of an ``attrs.Factory`` (not taking self), the value it makes."""
    factory = getattr(field.default, "factory", None)
    if callable(factory) and not getattr(field.default, "takes_self", True):
        return factory()
    return field.default


def _hooks(cls: type) -> list[str]:
    """The phase hooks the plugin implements (methods marked ``@acokit.hookimpl``)."""
    return sorted(n for n in dir(cls) if n.startswith("acokit_")
                  and hasattr(getattr(cls, n), "acokit_impl"))  # fmt: skip


def _plugin_dict(reg: Registry, name: str) -> dict[str, Any]:
    info = reg.plugins[name]
    cls = info.cls
    params = [{"name": a.name, "default": _default(a), "range": rule_of(a.validator) or None,
               "search": None if range_of(a) is None else str(range_of(a))}
              for a in attrs.fields(cls) if a.init]  # fmt: skip
    return {
        "name": name,
        "roles": sorted(cls.claims),
        "problems": None if cls.problems is None else sorted(cls.problems),
        "hooks": _hooks(cls),
        "parameters": params,
        "summary": cls.summary,
        "source": cls.source,
        "origin": info.origin,
        "variants": sorted(v for v, var in reg.variants.items() if name in var.names()),
    }


def _plugin_page(data: dict[str, Any]) -> list[str]:
    """One plugin, as ``acokit plugins NAME`` prints it."""
    fields = [
        ("roles", ", ".join(data["roles"]) or "- (adds work; fills no role)"),
        ("problems", ", ".join(data["problems"] or ["any"])),
        ("hooks", ", ".join(data["hooks"])),
        ("source", data["source"] or "-"),
        ("origin", data["origin"]),
        ("variants", ", ".join(data["variants"]) or "-"),
    ]
    lines = [f"{data['name']}: {data['summary']}" if data["summary"] else data["name"]]
    lines += [f"  {line}" for line in table((f"{k}:", v) for k, v in fields)]
    if not data["parameters"]:
        return [*lines, "  parameters: (none)"]
    params = [(p["name"], repr(p["default"]), p["range"] or "-", p["search"] or "-")
              for p in data["parameters"]]  # fmt: skip
    lines.append("  parameters (VALID: what the plugin accepts; TUNED: what acokit tune searches):")
    header = ("NAME", "DEFAULT", "VALID", "TUNED")
    return lines + [f"    {line}" for line in table([header, *params])]


def _refused_lines(reg: Registry) -> list[str]:
    """The packages the catalogue left out, each with its error, after the plugins' table."""
    if not reg.refused:
        return []
    rows = [(r.package, f"entry point '{r.entry_point}': {r.error}") for r in reg.refused]
    return ["", "not loaded (their plugins and variants are left out):",
            *(f"  {line}" for line in table(rows))]  # fmt: skip


@click.command(short_help="List installed plugins, or show one.")
@click.argument("name", required=False, shell_complete=complete_plugin)
@click.option("--json", "as_json", is_flag=True,
              help="Print JSON: name, roles, problems, hooks, parameters (default, range), "
                   "source, origin; packages that failed to load are on stderr.")  # fmt: skip
def plugins(name, as_json):
    """List installed strategy plugins: their roles, where each came from and a summary,
    then any package that failed to load, with its error.
    With NAME, show that plugin's roles, hooks, parameters (defaults and ranges) and source."""
    reg = catalogue()
    if name is not None:
        reg.plugin_class(name)  # an unknown name: one line listing the installed ones
        data = _plugin_dict(reg, name)
        click.echo(_dumps(data) if as_json else "\n".join(_plugin_page(data)))
        return
    names = sorted(reg.plugins)
    if as_json:
        click.echo(_dumps([_plugin_dict(reg, n) for n in names]))
        return
    rows = [(n, ", ".join(sorted(reg.plugins[n].cls.claims)) or "-", reg.plugins[n].origin,
             reg.plugins[n].cls.summary) for n in names]  # fmt: skip
    for line in [*table(rows), *_refused_lines(reg)]:
        click.echo(line)


COMMANDS = [variants, plugins]
