"""The built documentation, as a reader's browser shows it: every page of the site is loaded in
headless chromium (Debian's, driven by playwright) from a local HTTP server, and fails on a
missing image, a broken internal link or anchor, an empty or unrendered mkdocstrings block,
markup left as text, a console error, or a code block wider than the content column at a
1280 px wide window.

Marked ``docs``: deselected by default (``-m "not docs"`` in pyproject.toml), run with
``python -m pytest -q -m docs`` (``.ci/run`` installs chromium and runs it).
"""

from __future__ import annotations

import functools
import http.server
import os
import re
import subprocess
import sys
import threading
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

# The first test also builds the site (the Figures page's images come from real runs).
pytestmark = [pytest.mark.docs, pytest.mark.timeout(900)]

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("ACOKIT_CHROMIUM", "/usr/bin/chromium")
#: Chromium's flags for a sandboxed, offline machine (no GPU, no background requests).
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]  # fmt: skip

#: The window the pages are inspected in: a laptop's, where the content column is ~78 characters.
VIEWPORT = {"width": 1280, "height": 900}

#: What each page reports, computed in the page: broken images, links, ids, doc blocks, text, and
#: each code block whose text is wider than its box (it would scroll sideways).
INSPECT = """async () => {
  const article = document.querySelector("article") || document.body;
  const images = await Promise.all([...document.images].map(async (img) => {
    const probe = new Image();
    probe.src = img.currentSrc || img.src;
    try { await probe.decode(); } catch (e) { return img.getAttribute("src"); }
    return probe.naturalWidth > 0 ? null : img.getAttribute("src");
  }));
  const emptyDocs = [...document.querySelectorAll("div.doc-object")].filter((obj) => {
    const contents = [...obj.children].find((c) => c.classList.contains("doc-contents"));
    const own = contents ? [...contents.children].filter(
      (c) => !c.classList.contains("doc-children") && c.textContent.trim()) : [];
    return own.length === 0;
  }).map((obj) => obj.querySelector(".doc-heading")?.id || "?");
  const walker = document.createTreeWalker(article, NodeFilter.SHOW_TEXT, {
    acceptNode: (n) => n.parentElement.closest("pre, code, script, style")
      ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT });
  const text = [];
  while (walker.nextNode()) text.push(walker.currentNode.textContent);
  return {
    images: images.filter((s) => s !== null),
    links: [...document.querySelectorAll("a[href]")].map((a) => a.href),
    ids: [...document.querySelectorAll("[id]")].map((e) => e.id),
    emptyDocs,
    paragraphs: [...article.querySelectorAll("p")].map((p) => p.textContent.trim()),
    text: text.join(" "),
    wideCode: [...article.querySelectorAll("pre > code")]
      .filter((code) => code.scrollWidth > code.clientWidth + 1)
      .map((code) => ({
        width: code.scrollWidth, box: code.clientWidth,
        longest: code.textContent.split("\\n").reduce((a, b) => (b.length > a.length ? b : a), ""),
      })),
  };
}"""


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Serves the site; remembers every path it answered with an error."""

    errors: list[str]

    def log_message(self, format: str, *args) -> None:  # noqa: A002 (the base's name)
        pass

    def send_error(self, code: int, *args, **kwargs) -> None:
        self.errors.append(f"{code} {self.path}")
        super().send_error(code, *args, **kwargs)


def chromium_or_fail():
    """playwright's sync API, or one clear line saying what is missing (never a skip)."""
    if not Path(CHROMIUM).is_file():
        pytest.fail(f"docs tests need chromium at {CHROMIUM} (apt-get install -y chromium, or set "
                    "ACOKIT_CHROMIUM)", pytrace=False)  # fmt: skip
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("docs tests need playwright (pip install -e '.[docs]')", pytrace=False)
    return sync_playwright


@pytest.fixture(scope="module")
def sync_playwright():
    return chromium_or_fail()


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site as ``mkdocs build --strict`` makes it (a warning fails the build)."""
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=840,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    return out


def file_of(site: Path, url_path: str) -> Path:
    path = site / unquote(url_path).lstrip("/")
    return path / "index.html" if url_path.endswith("/") or path.is_dir() else path


@pytest.fixture(scope="module")
def pages(sync_playwright, site):
    """Per page URL path: what INSPECT found, the console errors and failed requests (the
    browser is looked for first, so that a missing one fails before the build)."""
    handler = type("Handler", (QuietHandler,), {"errors": []})
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(handler, directory=str(site))
    )
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_port}"
    pages = sorted(p.name for p in site.glob("*.html") if p.name != "404.html")
    paths = ["/" if name == "index.html" else f"/{name}" for name in pages]
    found = {}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            for path in paths:
                page = browser.new_page(viewport=VIEWPORT)
                problems: list[str] = []
                page.on("console", lambda m, out=problems: out.append(f"console {m.type}: {m.text}")
                        if m.type == "error" else None)  # fmt: skip
                page.on("pageerror", lambda e, out=problems: out.append(f"page error: {e}"))
                page.on("requestfailed", lambda r, out=problems: out.append(
                    f"request failed: {r.url} ({r.failure})"))  # fmt: skip
                page.on("response", lambda r, out=problems: out.append(
                    f"HTTP {r.status}: {r.url}") if r.status >= 400 else None)  # fmt: skip
                page.goto(base + path, wait_until="load")
                report = page.evaluate(INSPECT)
                page.wait_for_load_state("networkidle")
                report["problems"] = problems
                found[path] = report
                page.close()
            browser.close()
    finally:
        server.shutdown()
        server.server_close()
    return base, found


def test_the_site_has_its_pages(pages):
    _, found = pages
    for page in ("/", "/api.html", "/plugins.html", "/variants.html", "/figures.html"):
        assert page in found, f"the site has no page {page}"


def test_every_link_between_pages_names_a_file(pages, site):
    """Links name NAME.html, never a folder: opened from disk (file://), a folder link shows a
    directory listing instead of the page."""
    base, found = pages
    folders = sorted({link.split("#")[0] for report in found.values() for link in report["links"]
                      if link.startswith(base) and link.split("#")[0].endswith("/")
                      and link.split("#")[0] != base + "/"})  # fmt: skip
    assert folders == [], folders


def test_no_console_error_and_no_failed_request(pages):
    _, found = pages
    bad = {path: r["problems"] for path, r in found.items() if r["problems"]}
    assert not bad, bad


def test_every_image_loads(pages):
    _, found = pages
    bad = {path: r["images"] for path, r in found.items() if r["images"]}
    assert not bad, f"images that do not load: {bad}"


def test_every_internal_link_and_anchor_exists(pages, site):
    base, found = pages
    broken = []
    for path, report in found.items():
        for link in report["links"]:
            if not link.startswith(base):
                continue  # external: not this test's business (the machine may be offline)
            url = urlsplit(link)
            target = url.path
            if not file_of(site, target).is_file():
                broken.append(f"{path} -> {target} (no such file)")
            elif (
                url.fragment
                and target in found
                and unquote(url.fragment) not in found[target]["ids"]
            ):
                broken.append(f"{path} -> {target}#{url.fragment} (no such anchor)")
    assert not broken, "\n".join(broken)


def test_every_mkdocstrings_block_has_content(pages):
    _, found = pages
    empty = {path: r["emptyDocs"] for path, r in found.items() if r["emptyDocs"]}
    assert not empty, f"object headings with no docstring: {empty}"


def test_no_markup_left_as_text(pages):
    """Outside code: no ':::' directive, Sphinx role or '[text][id]' cross-reference left
    unrendered, and no paragraph that is a list Markdown did not see as one."""
    leftovers = re.compile(r":::|:(class|func|mod|meth|attr|data|exc):(\s|`|$)|\]\[[\w.]+\]")
    bad = []
    _, found = pages
    for path, report in found.items():
        for match in leftovers.finditer(report["text"]):
            start = max(match.start() - 40, 0)
            bad.append(f"{path}: ...{report['text'][start : match.end() + 40]}...")
        bad += [f"{path}: paragraph {p[:60]!r}" for p in report["paragraphs"] if p.startswith("- ")]
    assert not bad, "\n".join(bad)


def test_no_code_block_is_wider_than_the_content_column(pages):
    """At a 1280 px wide window no code block scrolls sideways: its longest line fits the
    column (about 78 characters); shown output may wrap (``text`` blocks, extra.css)."""
    _, found = pages
    wide = [f"{path}: {c['width']} px in a {c['box']} px box: {c['longest']!r}"
            for path, report in found.items() for c in report["wideCode"]]  # fmt: skip
    assert not wide, f"{len(wide)} code blocks wider than the column:\n" + "\n".join(wide)


def test_the_pipelines_are_diagrams_with_every_phase_hook(site):
    """Architecture's "One run" and "The construction role" and the Hook reference's order of
    a run are SVG diagrams (docs/hooks/diagrams.py) with alt text, whose text is text: every
    phase hook in the order the engine calls them, and no ASCII pipeline left in a code block."""
    import xml.etree.ElementTree as ET

    from acokit import hookspecs

    def words(name: str) -> str:
        root = ET.parse(site / "img" / "diagrams" / f"{name}.svg").getroot()
        lines = root.iter("{http://www.w3.org/2000/svg}text")
        return "\n".join("".join(text.itertext()) for text in lines)

    one_run, construction = words("one-run"), words("construction")
    where = [one_run.find(hook) for hook in hookspecs.PHASE_HOOKS]
    assert -1 not in where and where == sorted(where), dict(
        zip(hookspecs.PHASE_HOOKS, where, strict=True)
    )
    for name in ("acokit_construction", "acokit_walk_steps", "problem.construct", "numba",
                 "compose.kernel", "walks.ant_state[plugin] = A"):  # fmt: skip
        assert name in construction
    embedded = re.compile(r"!\[((?:[^\[\]]|\[\w+\]){40,})\]\(img/diagrams/([\w-]+)\.svg\)")
    pages = {page: (ROOT / "docs" / page).read_text() for page in ("architecture.md", "hooks.md")}
    assert [m[1] for m in embedded.findall(pages["architecture.md"])] == ["one-run", "construction"]
    assert [m[1] for m in embedded.findall(pages["hooks.md"])] == ["one-run"]
    for page, text in pages.items():
        for alt, name in embedded.findall(text):
            missing = [hook for hook in hookspecs.PHASE_HOOKS if hook not in alt]
            assert name != "one-run" or not missing, f"{page}: the alt text never names {missing}"
        for block in re.findall(r"```text\n(.*?)```", text, flags=re.DOTALL):
            assert "acokit_" not in block, f"{page} still draws a pipeline in a code block"
