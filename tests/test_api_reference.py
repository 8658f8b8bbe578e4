"""The API reference, as griffe reads it and as the site shows it.

Every object the docs render (each ``::: name`` directive of ``docs/*.md`` and the members it
pulls in) has a docstring griffe's Google parser takes without a warning; each public callable
documents exactly its parameters, what it returns and what it raises itself; each class
documents its fields; every ``acokit.X`` name the guide uses has an entry. The directives are
built once, alone (the guide's pages and the Figures hook left out, so the build takes seconds),
with mkdocs.yml's mkdocstrings options, and the HTML is checked for what a docstring can turn
into by mistake: emphasis made from ``A*``, blockquotes made from ``>>>`` lines, one section
split over two tables.
"""

from __future__ import annotations

import ast
import importlib
import logging
import os
import re
import subprocess
import sys
import textwrap
from html.parser import HTMLParser
from pathlib import Path

import pytest
import yaml

try:
    import griffe
except ImportError:  # one clear line, never a skip (a skipped test is one that did not run)
    pytest.fail("tests/test_api_reference.py needs griffe and mkdocs: pip install -e '.[docs]'",
                pytrace=False)  # fmt: skip

pytestmark = pytest.mark.timeout(120)

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONFIG = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
HANDLER = CONFIG["plugins"][1]["mkdocstrings"]["handlers"]["python"]
#: The parser's options as the site uses them, with unknown parameters reported (a documented
#: parameter the signature does not have).
PARSER_OPTIONS = {**HANDLER["options"].get("docstring_options", {}), "warn_unknown_params": True}

#: The five names issue #29 found missing, written in the guide without the ``acokit.`` prefix.
GUIDE_NAMES = ["acokit.PROPORTIONAL", "acokit.hookimpl", "acokit.Walks.solution",
               "acokit.testing.PluginConformance.is_legal", "acokit.GridProblem.goal_xy"]  # fmt: skip
#: ``acokit.X`` strings of the guide that are not Python names: a shell completion file, and the
#: names of user attributes of optuna trials (``tuning.md``).
NOT_NAMES = {"acokit.fish", "acokit.frace", "acokit.variant"}
SECTIONS = griffe.DocstringSectionKind


def directives() -> list[str]:
    """Each ``::: name`` block of the docs with its indented options, as written."""
    pattern = re.compile(r"^::: .*\n(?:[ \t]+.*\n|\n(?=[ \t]))*", flags=re.MULTILINE)
    return [
        m.group(0) for page in sorted(DOCS.glob("*.md")) for m in pattern.finditer(page.read_text())
    ]


@pytest.fixture(scope="module")
def html(tmp_path_factory) -> str:
    """The rendered directives: one page, built with the site's mkdocstrings options."""
    tmp = tmp_path_factory.mktemp("reference")
    (tmp / "docs").mkdir()
    (tmp / "docs" / "index.md").write_text("# Reference\n\n" + "\n".join(directives()))
    config = {
        key: value for key, value in CONFIG.items() if key not in {"hooks", "nav", "extra_css"}
    }
    config |= {"docs_dir": str(tmp / "docs"), "site_dir": str(tmp / "site"), "strict": False,
               "validation": {"links": {"not_found": "info", "anchors": "info"}}}  # fmt: skip
    handler = {**HANDLER, "paths": [str(ROOT / p) for p in HANDLER["paths"]]}
    config["plugins"] = [{"mkdocstrings": {**CONFIG["plugins"][1]["mkdocstrings"],
                                           "handlers": {"python": handler}}}]  # fmt: skip
    (tmp / "mkdocs.yml").write_text(yaml.safe_dump(config))
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "-f", str(tmp / "mkdocs.yml")],
        cwd=ROOT, capture_output=True, text=True, timeout=110,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    warnings = [line for line in done.stderr.splitlines() if line.startswith("WARNING")]
    assert not warnings, "\n".join(warnings)
    return (tmp / "site" / "index.html").read_text()


@pytest.fixture(scope="module")
def entries(html) -> list[str]:
    """The ids of the reference's entries (one heading per object), in page order."""
    return re.findall(r'<h\d id="([^"]+)" class="doc doc-heading', html)


@pytest.fixture(scope="module")
def package():
    loader = griffe.GriffeLoader(
        search_paths=[str(ROOT / p) for p in HANDLER["paths"]],
        extensions=griffe.load_extensions(),
        docstring_parser=None,
    )  # fmt: skip
    pkg = loader.load("acokit")
    loader.resolve_aliases(external=False, implicit=False)
    return pkg


@pytest.fixture(scope="module")
def rendered(package, entries) -> dict:
    """Each object of the reference, by entry id, as griffe reads it (aliases followed)."""
    out = {}
    for entry in entries:
        obj = package.modules_collection[entry]
        out[entry] = obj.final_target if obj.is_alias else obj
    return out


class Warnings(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


def sections(obj) -> tuple[list, list[str]]:
    """The docstring's sections and the parser's warnings on it."""
    if obj.docstring is None:
        return [], []
    handler = Warnings()
    log = logging.getLogger("griffe")
    log.addHandler(handler)
    try:
        parsed = griffe.parse_google(obj.docstring, **PARSER_OPTIONS)
    finally:
        log.removeHandler(handler)
    return parsed, handler.messages


def of_kind(parsed: list, kind) -> list:
    return [item for s in parsed if s.kind is kind for item in s.value]


def is_callable(obj) -> bool:
    return obj.is_function and not ({"property", "cached_property"} & obj.labels)


def signature_names(obj) -> list[str]:
    """The parameters a caller passes, as a docstring names them (``*args``, ``**kwargs``)."""
    names = []
    bound = obj.is_class or (obj.parent.is_class and "staticmethod" not in obj.labels)
    for i, p in enumerate(obj.parameters):
        if i == 0 and bound and p.name in {"self", "cls"}:
            continue
        star = {"var_positional": "*", "var_keyword": "**"}.get(p.kind.name, "")
        names.append(star + p.name)
    return names


def body_of(obj) -> ast.AST | None:
    """The function's own AST (nested functions and classes left out), or None without source."""
    try:
        tree = ast.parse(textwrap.dedent(obj.source))
    except (SyntaxError, ValueError, OSError):
        return None
    return tree.body[0] if tree.body else None


def own_nodes(node: ast.AST):
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        yield child
        yield from own_nodes(child)


def returns_a_value(obj) -> bool:
    annotation = str(obj.returns) if obj.returns is not None else None
    if annotation is not None:
        return annotation not in {"None", "NoReturn", "Never"}
    body = body_of(obj)
    return body is not None and any(
        isinstance(n, ast.Return) and n.value is not None
        and not (isinstance(n.value, ast.Constant) and n.value.value is None)
        for n in own_nodes(body)
    )  # fmt: skip


def raised_here(obj) -> set[str]:
    """The exception classes the function's own body raises by name (re-raises left out)."""
    body = body_of(obj)
    if body is None:
        return set()
    out = set()
    for node in own_nodes(body):
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            name = exc.attr if isinstance(exc, ast.Attribute) else getattr(exc, "id", "")
            if name[:1].isupper():
                out.add(name)
    return out


def external_interface(cls, name: str) -> bool:
    """Whether ``name`` implements a method of a base class from another package (numba's
    cache locator, optuna's pruner): documented there."""
    runtime = importlib.import_module(cls.module.path)
    for part in cls.path[len(cls.module.path) + 1 :].split("."):
        runtime = getattr(runtime, part)
    return any(name in vars(base) for base in runtime.__mro__[1:]
               if not base.__module__.startswith("acokit"))  # fmt: skip


def test_every_public_method_of_a_rendered_class_has_an_entry(rendered):
    """A method without a docstring is left out of the page without a word."""
    missing = [f"{entry}.{name}" for entry, obj in rendered.items() if obj.is_class
               for name, member in obj.members.items()
               if not name.startswith("_") and not member.is_alias and member.is_function
               and member.docstring is None and not external_interface(obj, name)]  # fmt: skip
    assert not missing, "public methods with no docstring, so no entry:\n" + "\n".join(missing)


def set_in(cls) -> set[str]:
    """The names a class's methods assign on ``self`` (griffe skips ``self.a, self.b = ...``)."""
    tree = body_of(cls)
    if tree is None:
        return set()
    return {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and isinstance(n.ctx, ast.Store) and getattr(n.value, "id", "") == "self"}  # fmt: skip


def test_the_reference_renders_each_directive(entries):
    names = [block.split()[1] for block in directives()]
    assert len(entries) > len(names) > 50
    missing = [
        name for name in names if name not in entries and f"{name}." not in " ".join(entries)
    ]
    assert not missing, f"directives that render nothing: {missing}"


def test_every_docstring_parses_without_a_warning(rendered):
    problems = [f"{entry}: {message}" for entry, obj in rendered.items()
                for message in sections(obj)[1]]  # fmt: skip
    assert not problems, "griffe's Google parser warns:\n" + "\n".join(problems)


def test_no_section_twice(rendered):
    """A second ``Returns:`` (or ``Args:``...) makes a second table; a docstring has one."""
    problems = []
    for entry, obj in rendered.items():
        kinds = [s.kind for s in sections(obj)[0] if s.kind is not SECTIONS.text]
        problems += [f"{entry}: {k.value} twice" for k in set(kinds) if kinds.count(k) > 1]
    assert not problems, "\n".join(problems)


def test_every_callable_documents_exactly_its_parameters(rendered):
    problems = []
    for entry, obj in rendered.items():
        if not is_callable(obj):
            continue
        wanted = signature_names(obj)
        documented = [p.name for p in of_kind(sections(obj)[0], SECTIONS.parameters)]
        bare = [n.lstrip("*") for n in wanted]
        if [n.lstrip("*") for n in documented] != bare:
            problems.append(f"{entry}{tuple(wanted)}: Parameters {tuple(documented) or 'missing'}")
    assert not problems, "callables whose Parameters differ from the signature:\n" + "\n".join(
        problems
    )


def test_every_callable_that_returns_a_value_says_what_in_one_item(rendered):
    """One Returns item, unless the annotation is a tuple with an item per element."""
    problems = []
    for entry, obj in rendered.items():
        if not is_callable(obj) or obj.name == "__init__":
            continue
        parsed = sections(obj)[0]
        items = of_kind(parsed, SECTIONS.returns) + of_kind(parsed, SECTIONS.yields)
        if not returns_a_value(obj):
            if items:
                problems.append(f"{entry}: a Returns section, but it returns nothing")
            continue
        annotation = str(obj.returns)
        elements = annotation.count(",") + 1 if annotation.startswith("tuple[") else 1
        if not items:
            problems.append(f"{entry}: no Returns section")
        elif len(items) not in {1, elements}:
            problems.append(f"{entry}: Returns split into {len(items)} items (continuation lines "
                            "must be indented)")  # fmt: skip
    assert not problems, "\n".join(problems)


def test_every_callable_names_what_it_raises(rendered):
    """The exceptions a body raises itself are in its Raises section (by class name)."""
    problems = []
    for entry, obj in rendered.items():
        if not obj.is_function:
            continue
        raised = raised_here(obj)
        documented = {str(e.annotation).rsplit(".", 1)[-1] for e in
                      of_kind(sections(obj)[0], SECTIONS.raises)}  # fmt: skip
        if raised - documented:
            problems.append(f"{entry}: raises {sorted(raised - documented)} without saying so")
    assert not problems, "\n".join(problems)


def test_every_class_documents_its_fields(rendered, entries):
    """Each constructor parameter of a class is in its Attributes or Parameters table (or is
    an entry of its own), and each name of those tables is a real field: no two packed in one."""
    problems = []
    for entry, obj in rendered.items():
        if not obj.is_class:
            continue
        parsed = sections(obj)[0]
        if "__init__" in obj.members and obj.members["__init__"].docstring:
            parsed = parsed + sections(obj.members["__init__"])[0]
        table = [a.name for kind in (SECTIONS.attributes, SECTIONS.parameters)
                 for a in of_kind(parsed, kind)]  # fmt: skip
        wanted = {n.lstrip("*") for n in signature_names(obj)}
        missing = [n for n in wanted if n not in table and f"{entry}.{n}" not in entries]
        unknown = [n for n in table if n not in wanted | set(obj.all_members) | set_in(obj)]
        rows = of_kind(parsed, SECTIONS.attributes)
        untyped = [a.name for a in rows if a.annotation is None]
        names = wanted | set(obj.all_members) | set_in(obj)
        packed = [
            a.name
            for a in rows + of_kind(parsed, SECTIONS.parameters)
            if {w for w in re.findall(r"(?:^|[;,.]\s)\s*(\w+): ", a.description)} & names
        ]
        if untyped:
            problems.append(f"{entry}: attributes {untyped} have no type")
        if packed:
            problems.append(f"{entry}: rows {packed} describe another field too (one per row)")
        if missing:
            problems.append(f"{entry}: fields {missing} are in no table and have no entry")
        if unknown:
            problems.append(f"{entry}: table rows {unknown} are no field or member")
    assert not problems, "\n".join(problems)


def test_every_example_runs(rendered, monkeypatch, capsys):
    """The code blocks under the Examples section of each rendered function and class run as
    printed, from the repository (tests/test_docs.py also runs those of solve, Variant and
    solve_tsp). A module's example is a workflow on the reader's own files (a spec TOML)."""
    monkeypatch.chdir(ROOT)
    ran = 0
    for entry, obj in rendered.items():
        if obj.is_module or obj.docstring is None or "Examples:\n" not in obj.docstring.value:
            continue
        examples = obj.docstring.value.split("Examples:\n", 1)[1]
        for block in re.findall(r"```python\n(.*?)```", examples, flags=re.DOTALL):
            exec(compile(textwrap.dedent(block), f"<{entry} example>", "exec"), {})
            ran += 1
    assert ran >= 4
    assert capsys.readouterr().out.strip()


def guide_names() -> list[str]:
    """Every ``acokit.X`` the pages write (private names left out), and :data:`GUIDE_NAMES`."""
    found = set()
    for page in DOCS.glob("*.md"):
        found |= set(re.findall(r"\bacokit(?:\.[A-Za-z_]\w*)+", page.read_text()))
    public = {n for n in found if not any(part.startswith("_") for part in n.split("."))}
    return sorted((public - NOT_NAMES) | set(GUIDE_NAMES))


def has_entry(package, rendered: dict, name: str) -> bool:
    """Whether ``name`` has an entry: under the name or the path of what it names
    (``acokit.solve`` is ``acokit.solving.solve``); a module whose members are rendered; a row
    of the Attributes table of a rendered class or module (``GridProblem.goal_xy``, set in
    ``__init__``; ``construction.BACKTRACK``, one of two names of one assignment); a method of
    a value that has an entry (``PROPORTIONAL.replace``)."""
    parent, _, last = name.rpartition(".")
    try:
        obj = package.modules_collection[name]
        target = obj.final_target if obj.is_alias else obj
    except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        target = None
    if target is not None:
        if {name, obj.path, target.path, target.canonical_path} & set(rendered):
            return True
        if target.is_module and any(e.startswith(f"{target.path}.") for e in rendered):
            return True
    try:
        owner = package.modules_collection[parent]
        owner = owner.final_target if owner.is_alias else owner
    except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return False
    if owner.is_attribute and has_entry(package, rendered, parent):
        return True
    return any(
        (entry == parent or entry.startswith(f"{parent}.") or other.path == owner.path)
        and last in {a.name for a in of_kind(sections(other)[0], SECTIONS.attributes)}
        for entry, other in rendered.items()
    )  # fmt: skip


def test_every_name_the_guide_uses_has_an_entry(package, rendered):
    missing = [name for name in guide_names() if not has_entry(package, rendered, name)]
    assert not missing, "names the guide uses with no entry in the API reference:\n" + "\n".join(
        missing
    )


class Contents(HTMLParser):
    """The reference's docstring bodies: each emphasis with the text just before it, each
    blockquote, and the section titles of each body in order."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.text = ""
        self.emphasis: list[tuple[str, str]] = []
        self.blockquotes = 0
        self.titles: list[list[str]] = []
        self._em: list[str] | None = None
        self._title: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        classes = dict(attrs).get("class") or ""
        if tag in {"br", "img", "hr", "input", "meta", "link"}:
            return
        self.stack.append(tag)
        if tag == "div" and "doc-contents" in classes.split():
            self.titles.append([])
        if tag == "em":
            self._em = [self.text[-20:]]
        if tag == "blockquote" and "blockquote" in self.stack[:-1]:
            self.blockquotes += 1
        if tag == "span" and "doc-section-title" in classes:
            self._title = []

    def handle_endtag(self, tag):
        while self.stack and self.stack.pop() != tag:
            pass
        if tag == "em" and self._em is not None:
            self.emphasis.append((self._em[0], "".join(self._em[1:])))
            self._em = None
        if tag == "span" and self._title is not None:
            if self.titles:
                self.titles[-1].append("".join(self._title).strip())
            self._title = None

    def handle_data(self, data):
        self.text += data
        if self._em is not None:
            self._em.append(data)
        if self._title is not None:
            self._title.append(data)


@pytest.fixture(scope="module")
def contents(html) -> Contents:
    parser = Contents()
    parser.feed(html.split('<article class="md-content__inner', 1)[1])
    return parser


def test_no_emphasis_made_from_a_star(contents):
    """``A* search ... x*y`` makes ``A<em> search ... x</em>``: an emphasis that opens inside a
    word or starts or ends with a space."""
    bad = [f"...{before}<em>{inner}</em>" for before, inner in contents.emphasis
           if (before[-1:].isalnum() or inner[:1].isspace() or inner[-1:].isspace())]  # fmt: skip
    assert not bad, "emphasis made by stray asterisks:\n" + "\n".join(bad)


def test_no_blockquote_in_a_blockquote(contents, html):
    """``>>>`` lines outside an Examples section render as nested blockquotes."""
    assert contents.blockquotes == 0, f"{contents.blockquotes} nested blockquotes"
    assert "&gt;&gt;&gt;" not in re.sub(r"<pre.*?</pre>", "", html, flags=re.DOTALL)


def test_each_section_is_one_table(contents):
    titles = [t for body in contents.titles for t in body]
    assert titles, "no section titles found: has the theme's markup changed?"
    split = [body for body in contents.titles if len(body) != len(set(body))]
    assert not split, f"sections shown as two tables: {split}"
