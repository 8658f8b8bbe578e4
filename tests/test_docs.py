"""The documentation keeps up with the code: every hook documented under its exact signature,
every installed variant and plugin named, every page in the site's navigation."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

import acokit
from acokit import hookspecs

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
HOOKS = ["acokit_register", *hookspecs.PHASE_HOOKS]


def signature_text(name: str) -> str:
    """``name(arg: Type, ...) -> Return`` as written in the spec (annotations are strings)."""
    sig = inspect.signature(getattr(hookspecs, name))
    return f"{name}{sig}".replace("'", "")


def one_line(code: str) -> str:
    """A signature the page wraps over several lines (to fit its column) as one line."""
    text = " ".join(code.split())
    return text.replace("( ", "(").replace(" )", ")").replace(",)", ")")


def documented_hooks() -> dict[str, str]:
    """Each ``## acokit_...`` section of docs/hooks.md and the first code block under it, as
    one line."""
    text = (DOCS / "hooks.md").read_text()
    sections = re.split(r"^## ", text, flags=re.MULTILINE)[1:]
    out = {}
    for section in sections:
        title, _, body = section.partition("\n")
        code = re.search(r"```python\n(.*?)\n```", body, flags=re.DOTALL)
        out[title.strip()] = one_line(code.group(1)) if code else ""
    return out


def section(name: str) -> str:
    text = (DOCS / "hooks.md").read_text()
    return text.split(f"## {name}\n", 1)[1].split("\n## ", 1)[0]


def all_docs() -> str:
    return "\n".join(p.read_text() for p in sorted(DOCS.rglob("*.md")))


def test_the_hook_list_is_complete():
    """Guard the guard: every function of hookspecs named acokit_* is a hook we check."""
    specs = [n for n, f in vars(hookspecs).items() if n.startswith("acokit_") and callable(f)]
    assert sorted(specs) == sorted(HOOKS)
    assert all(hasattr(getattr(hookspecs, n), "acokit_spec") for n in HOOKS)


@pytest.mark.parametrize("name", HOOKS)
def test_hook_is_documented_with_its_exact_signature(name):
    documented = documented_hooks()
    assert name in documented, f"docs/hooks.md has no '## {name}' section"
    assert documented[name] == signature_text(name), (
        f"docs/hooks.md shows {documented[name]!r} for {name}; the spec is {signature_text(name)!r}"
    )


@pytest.mark.parametrize("name", HOOKS)
def test_hook_section_says_decision_or_collecting(name):
    first = getattr(hookspecs, name).acokit_spec.get("firstresult", False)
    text = section(name)
    assert ("**Decision hook**" in text) == first, f"{name}: firstresult is {first}"
    assert ("**Collecting hook**" in text) == (not first)
    assert len(text.split()) > 25, f"docs/hooks.md says too little about {name}"


def test_no_section_for_a_hook_that_does_not_exist():
    assert sorted(documented_hooks()) == sorted(HOOKS)


def test_roles_are_documented_with_their_hooks():
    from acokit.plugin import ROLES

    for role, hook in ROLES.items():
        assert f"role `{role}`" in section(hook), f"section {hook} must name role `{role}`"


def test_every_variant_is_documented():
    text = (DOCS / "variants.md").read_text()
    missing = [v for v in acokit.catalogue().variants if f"`{v}`" not in text]
    assert not missing, f"docs/variants.md does not list variants {missing}"


def test_every_plugin_is_documented():
    text = all_docs()
    missing = [p for p in acokit.catalogue().plugins if f"`{p}`" not in text]
    assert not missing, f"docs/ never names plugins {missing}"


def test_every_page_is_in_the_navigation():
    config = (ROOT / "mkdocs.yml").read_text()
    for page in sorted(DOCS.glob("*.md")):
        assert page.name in config, f"{page.name} is not in mkdocs.yml's nav"


def test_every_cli_command_is_documented():
    from acokit.cli import cli

    text = all_docs()
    for name, command in cli.commands.items():
        assert f"acokit {name}" in text, f"docs never show 'acokit {name}'"
        for sub in getattr(command, "commands", {}):
            assert f"acokit {name} {sub}" in text, f"docs never show 'acokit {name} {sub}'"


def schema_section() -> str:
    text = (DOCS / "variants.md").read_text()
    return text.split("## The variant TOML schema\n", 1)[1].split("\n## ", 1)[0]


def test_the_variant_schema_lists_exactly_the_keys_acokit_takes():
    """The keys of the schema table against those the parser names when it refuses one."""
    documented = re.findall(r"^\| `(\w+)` \|", schema_section(), flags=re.MULTILINE)
    with pytest.raises(acokit.ConfigError, match="allowed: ") as refused:
        acokit.Variant.from_mapping({"no_such_key": 1})
    allowed = str(refused.value).split("allowed: ", 1)[1].split(", ")
    assert sorted(documented) == sorted(allowed)


def test_the_schema_examples_make_the_same_variant():
    import tomllib

    blocks = re.findall(r"```toml\n(.*?)```", schema_section(), flags=re.DOTALL)
    assert len(blocks) == 2
    a, b = (acokit.Variant.from_mapping(tomllib.loads(block)) for block in blocks)
    assert a.plugins == b.plugins
    assert a.description == "pfaco modified: - psprs; + all-ants; rho=0.3"


@pytest.mark.parametrize("obj", [acokit.solve, acokit.Variant, acokit.tsp.solve_tsp],
                         ids=lambda o: o.__qualname__)  # fmt: skip
def test_docstring_examples_run(obj, monkeypatch, capsys):
    """The code blocks of an object's Examples section run as printed, from the repository."""
    doc = inspect.getdoc(obj)
    examples = doc.split("Examples:\n", 1)[1]
    blocks = re.findall(r"```python\n(.*?)```", examples, flags=re.DOTALL)
    assert blocks, f"{obj.__qualname__}: no code block under Examples"
    monkeypatch.chdir(ROOT)
    for block in blocks:
        exec(compile(inspect.cleandoc(block), f"<{obj.__qualname__} example>", "exec"), {})
    assert capsys.readouterr().out.strip()
