"""The CLI as a reference: help on every option, summaries not cut off, aligned tables, JSON
listings, one plugin's page with parameter ranges that match what the validators do, and
shell completion of variant and plugin names."""

from __future__ import annotations

import json
import re

import attrs
import click
import pytest
from click.testing import CliRunner

from acokit.catalogue import catalogue
from acokit.cli import cli
from acokit.cli.listing import complete_plugin, complete_variant
from acokit.errors import ConfigError
from acokit.validators import rule_of

REG = catalogue()


def commands(cmd=cli, path=("acokit",)):
    yield path, cmd
    for name, sub in getattr(cmd, "commands", {}).items():
        yield from commands(sub, (*path, name))


def invoke(*args: str) -> str:
    result = CliRunner().invoke(cli, list(args), terminal_width=80)
    assert result.exit_code == 0, result.output
    return result.output


@pytest.mark.parametrize(("path", "cmd"), list(commands()), ids=lambda x: " ".join(x)
                         if isinstance(x, tuple) else "")  # fmt: skip
def test_every_option_has_help(path, cmd):
    missing = [p.opts[0] for p in cmd.params if isinstance(p, click.Option) and not p.help]
    assert not missing, f"{' '.join(path)}: options without help: {missing}"


def test_no_command_summary_is_cut_off():
    for path, cmd in list(commands())[1:]:
        summary = cmd.get_short_help_str(limit=45)  # click's default limit, the tightest
        assert not summary.endswith("..."), f"{' '.join(path)}: {summary!r}"
    for path, cmd in commands():
        if isinstance(cmd, click.Group):
            listed = invoke(*path[1:], "--help").split("Commands:\n", 1)[1]
            assert "..." not in listed, listed


def starts(line: str, cells: list[str]) -> list[int]:
    """Where each cell begins in the line, found left to right."""
    out, pos = [], 0
    for cell in cells:
        pos = line.index(cell, pos)
        out.append(pos)
        pos += len(cell)
    return out


def assert_aligned(lines: list[str], rows: list[list[str]]) -> None:
    assert len(lines) == len(rows)
    full = [c for c, r in enumerate(rows[0]) if all(row[c] for row in rows)]  # empty: no start
    columns = {
        tuple(starts(line, row)[c] for c in full) for line, row in zip(lines, rows, strict=True)
    }
    assert len(columns) == 1, f"column starts differ between rows: {sorted(columns)[:3]}"
    for line, row in zip(lines, rows, strict=True):
        at = starts(line, row)
        for c in range(1, len(row)):
            assert at[c] >= at[c - 1] + len(row[c - 1]) + 2, line  # two spaces at least


def test_plugins_table_columns_line_up():
    lines = invoke("plugins").splitlines()
    rows = [[n, ", ".join(sorted(i.cls.claims)) or "-", i.origin, i.cls.summary]
            for n, i in sorted(REG.plugins.items())]  # fmt: skip
    assert_aligned(lines, rows)


@pytest.mark.parametrize("verbose", [False, True])
def test_variants_table_columns_line_up(verbose):
    lines = [x for x in invoke("variants", *["-v"] * verbose).splitlines() if not x.startswith(" ")]
    rows = [[n, v.description + (" [approximation]" if v.approximation else "")]
            for n, v in sorted(REG.variants.items())]  # fmt: skip
    assert_aligned(lines, rows)


def test_variants_json():
    data = json.loads(invoke("variants", "--json"))
    assert [v["name"] for v in data] == sorted(REG.variants)
    pfaco = next(v for v in data if v["name"] == "pfaco")
    assert [p["name"] for p in pfaco["plugins"]] == REG.variants["pfaco"].names()
    assert pfaco["source"].startswith("Liu et al.") and pfaco["approximation"] is False
    assert pfaco["problems"] == ["grid"]  # ADPI, LTOS and PSPRS are grid-only
    evaporation = next(p for p in pfaco["plugins"] if p["name"] == "evaporation")
    assert evaporation["params"] == {"rho": 0.2}  # the paper's rho
    assert next(v for v in data if v["name"] == "ncaaco")["approximation"] is True


def test_plugins_json():
    data = json.loads(invoke("plugins", "--json"))
    assert [p["name"] for p in data] == sorted(REG.plugins)
    by_name = {p["name"]: p for p in data}
    adpi = by_name["adpi"]
    assert adpi["roles"] == ["initial_pheromone"] and adpi["hooks"] == ["acokit_initial_pheromone"]
    assert adpi["problems"] == ["grid"] and adpi["origin"].startswith("acokit ")
    assert "pfaco" in adpi["variants"] and adpi["source"]
    evaporation = {p["name"]: p for p in by_name["evaporation"]["parameters"]}
    assert evaporation["rho"] == {
        "name": "rho",
        "default": 0.2,
        "range": "(0, 1)",
        "search": "[0.01, 0.99]",
    }
    assert by_name["line-of-sight"]["origin"].startswith("acokit-example-plugin")
    assert json.loads(invoke("plugins", "ltos", "--json")) == by_name["ltos"]


def test_one_plugin_page():
    out = invoke("plugins", "ltos")
    assert out.startswith("ltos: ")
    for line in ("roles:     deposit_amount", "problems:  grid",
                 "hooks:     acokit_deposit_amount, acokit_walk_steps"):  # fmt: skip
        assert f"\n  {line}\n" in out
    assert "source:    Liu et al." in out
    params = out.split("TUNED: what acokit tune searches):\n", 1)[1].splitlines()
    rows = [
        ["NAME", "DEFAULT", "VALID", "TUNED"],
        ["Q", "2.0", "> 0", "[0.1, 10] log"],
        ["depth", "2", "whole number >= 1", "[1, 4] whole"],
        ["turn_weight", "1.0", "> 0", "[0.1, 5] log"],
        ["reparent", "True", "true or false", "-"],
    ]
    assert_aligned(params, rows)


def test_an_unknown_plugin_is_one_line_naming_the_installed(monkeypatch, capsys):
    import sys

    from acokit.cli import main

    monkeypatch.setattr(sys, "argv", ["acokit", "plugins", "no-such"])
    with pytest.raises(SystemExit) as exit_:
        main()
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.count("\n") == 1
    assert "unknown plugin 'no-such'; installed plugins: " in err and "adpi" in err


# --- the ranges shown are the rules the validators apply -------------------------------------

_NUMBER = re.compile(r"^(?:whole number )?(>=|>) (\S+)$|^([(\[])(\S+), (\S+)([)\]])$")


def _probes(rule: str) -> list[tuple[float, bool]]:
    """Values at and just beyond the edges of a rule as ``acokit plugins`` prints it, each with
    whether the rule admits it (parsed from the text, independently of acokit)."""
    m = _NUMBER.match(rule.removesuffix(" or None"))
    if m is None:
        return []
    if m.group(1):
        low, whole = float(m.group(2)), rule.startswith("whole")
        step = 1 if whole else 1e-9
        return [(low, m.group(1) == ">="), (low + step, True), (low - step, False)]
    low, high = float(m.group(4)), float(m.group(5))
    return [
        (low, m.group(3) == "["),
        (high, m.group(6) == "]"),
        ((low + high) / 2, True),
        (low - 1e-9, False),
        (high + 1e-9, False),
    ]


def _params():
    for name, info in sorted(REG.plugins.items()):
        for field in attrs.fields(info.cls):
            if field.init and rule_of(field.validator):
                yield name, field


@pytest.mark.parametrize(("plugin", "field"), list(_params()),
                         ids=lambda x: x if isinstance(x, str) else x.name)  # fmt: skip
def test_a_shown_range_is_the_rule_applied(plugin, field):
    cls, rule = REG.plugin_class(plugin), rule_of(field.validator)
    probes = _probes(rule)
    if rule.endswith("or None"):
        probes.append((None, True))
    if rule.startswith("one of "):
        probes += [(c, True) for c in rule.removeprefix("one of ").split(", ")] + [("zz", False)]
    if rule == "true or false":
        probes += [(True, True), (False, True), (1, False)]
    assert probes, f"no probe for the rule {rule!r} of {plugin}.{field.name}"
    for value, admitted in probes:
        if isinstance(value, float) and rule.startswith("whole"):
            value = int(value)
        try:
            field.validator(cls, field, value)  # the field's own rule (not cross-field ones)
            ok = True
        except ConfigError:
            ok = False
        assert ok == admitted, f"{plugin}.{field.name} = {value!r} under {rule!r}"


# --- shell completion ---------------------------------------------------------------------------


def test_completion_offers_matching_variant_and_plugin_names():
    assert [c.value for c in complete_variant(None, None, "pfaco-no-")] == sorted(
        n for n in REG.variants if n.startswith("pfaco-no-"))  # fmt: skip
    mmas = ["as," + n for n in sorted(REG.variants) if n.startswith("mma")]
    assert "as,mmas" in mmas and [c.value for c in complete_variant(None, None, "as,mma")] == mmas
    toml = complete_variant(None, None, "my-variant.to")
    assert [(c.value, c.type) for c in toml] == [("my-variant.to", "file")]
    assert [c.value for c in complete_plugin(None, None, "ad")] == ["adaptive-q0", "adpi"]
    assert complete_plugin(None, None, "no-such") == []


def _complete(words: str) -> list[str]:
    """What bash would be offered for the last word, through click's completion protocol."""
    parts = words.split(" ")
    env = {
        "_ACOKIT_COMPLETE": "bash_complete",
        "COMP_WORDS": words,
        "COMP_CWORD": str(len(parts) - 1),
    }
    out = CliRunner().invoke(cli, prog_name="acokit", env=env).output
    return [line.split(",", 1)[1] for line in out.splitlines()]


def test_completion_through_the_shell_protocol():
    assert _complete("acokit solve m.map --variant pfaco-no-a") == ["pfaco-no-adpi"]
    assert _complete("acokit plot pheromone m.map --variant as,ea") == [
        "as," + n for n in sorted(REG.variants) if n.startswith("ea")
    ]
    assert _complete("acokit plugins ltos") == ["ltos", "ltos-post-walk"]
    script = CliRunner().invoke(cli, prog_name="acokit", env={"_ACOKIT_COMPLETE": "bash_source"})
    assert "_acokit_completion" in script.output
