"""The plugin guide, executed: each package that docs/plugins.md builds from an empty folder is
built from the page's own text, as a reader following it would, and every output the page
shows is compared with the real one.

How the page is read. A code block titled ``PACKAGE/PATH`` (mkdocs-material's ``title="..."``)
is a file the reader creates; blocks titled ``examples/...`` are excerpts of the repository's
example package, checked against it by that package's own tests, and are not read here. The
section (``## ...``) that holds a package's files is its walk-through: its ``bash`` blocks are
the commands, in order, and a ``text`` block right after one is what those commands print,
stdout and stderr together, as a terminal shows them. Its ``text`` block that starts with
``PACKAGE/`` is the folder's tree, which must list exactly the files the page gives.

How it is run. The files go into an empty temporary folder. The scratch environment is a new
venv that sees this environment's packages, acokit and its dependencies, but none of the other
distributions with an ``acokit`` entry point (the repository's example package, installed for
the suite, registers ``epsilon-greedy`` too, as a reader's environment would not). The bash
blocks run one after another in one ``bash -e`` session started in the empty folder (so a
``cd`` carries over, and any failing command fails the test), with the venv's ``bin`` first on
``PATH``.

What the test changes, and why (nothing else):

* ``pip install`` runs with ``--no-deps --no-build-isolation``: offline, with the dependencies and
  the setuptools of this environment instead of downloads;
* the outputs are compared after normalising what honestly varies from run to run and from
  terminal to terminal: the run times (pytest's ``in 1.17s``, ``acokit solve``'s ``0.004 s``) and
  the padding before pytest's ``[100%]`` (it fills the terminal's width), and the progress
  lines ``acokit solve`` writes to stderr every 2 s of a run that takes longer (a first run
  that compiles its walk kernel, a busy machine). The lengths, turns, iterations, test counts,
  listings and error lines are compared exactly (same seed, same result).
"""

from __future__ import annotations

import difflib
import importlib.metadata
import os
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "plugins.md"
#: The packages the guide builds, each with the names its tests can count on.
PACKAGES = ("acokit-heading", "acokit-epsilon")

FENCE = re.compile(r'^```(\w*)(?: title="([^"]*)")?\n(.*?)^```$', re.MULTILINE | re.DOTALL)
MARK = "@@ guide block {} @@"


def sections(text: str) -> list[str]:
    return re.split(r"^(?=## )", text, flags=re.MULTILINE)


def walk_through(package: str) -> dict:
    """The files (path -> text), the tree, the (commands, shown output or None) pairs, and any
    untitled text block that is neither, of the one section that holds ``package``'s files."""
    found = [s for s in sections(GUIDE.read_text()) if f'title="{package}/' in s]
    assert len(found) == 1, f"the files of {package} are spread over {len(found)} sections"
    blocks = list(FENCE.finditer(found[0]))
    files, steps, tree, outputs, loose = {}, [], None, set(), []
    for i, block in enumerate(blocks):
        lang, title, body = block.groups()
        if i in outputs:
            continue
        if title and title.startswith(f"{package}/"):
            path = title.removeprefix(f"{package}/")
            assert path not in files, f"the guide gives {package}/{path} twice"
            files[path] = body
        elif lang == "bash":
            after = blocks[i + 1] if i + 1 < len(blocks) else None
            between = found[0][block.end() : after.start()] if after else ""
            shown = (
                after is not None and after[1] == "text" and not after[2] and not between.strip()
            )
            steps.append((body, after[3] if shown else None))
            outputs |= {i + 1} if shown else set()
        elif lang == "text" and tree is None and body.startswith(f"{package}/\n"):
            tree = body
        elif lang == "text" and not title:
            loose.append(body)
    assert tree is not None, f"the walk-through of {package} shows no tree of its folder"
    return {"files": files, "tree": tree, "steps": steps, "loose": loose}


def tree_paths(tree: str) -> set[str]:
    """The paths a folder tree lists: its indented lines, up to the first run of spaces."""
    return {line.split()[0] for line in tree.splitlines()[1:] if line.strip()}


def normalised(text: str) -> list[str]:
    """Lines, with the run times and pytest's progress padding made uniform and a slow run's
    progress lines left out (see the module)."""
    text = re.sub(r"^\S+: iteration \d+/\d+, best .*\n", "", text, flags=re.MULTILINE)
    text = re.sub(r"\bin \d+(\.\d+)?s( \(\d+:\d\d:\d\d\))?$", "in <t>s", text, flags=re.MULTILINE)
    text = re.sub(r", \d+\.\d+ s, best found", ", <t> s, best found", text)
    text = re.sub(r"^([.sFEx]+) +(\[ *\d+%\])$", r"\1 \2", text, flags=re.MULTILINE)
    return text.rstrip("\n").splitlines()


# --- the scratch environment -------------------------------------------------------------


def other_plugin_packages(site: Path) -> set[str]:
    """Top-level entries of ``site`` that belong to distributions, but acokit, with an
    ``acokit`` entry point (their dist-info, modules, editable .pth files)."""
    names = set()
    for dist in importlib.metadata.distributions():
        if dist.metadata["Name"] == "acokit" or not dist.entry_points.select(group="acokit"):
            continue
        for file in dist.files or []:
            path = Path(dist.locate_file(file)).resolve()
            if path.is_relative_to(site):
                names.add(path.relative_to(site).parts[0])
    return names


def console_script(bin_dir: Path, name: str, module: str, function: str) -> None:
    """The script pip writes for a console entry point, run by the venv's python."""
    script = bin_dir / name
    script.write_text(f"#!{bin_dir / 'python'}\nimport sys\nfrom {module} import {function}\n"
                      f"if __name__ == '__main__':\n    sys.exit({function}())\n")  # fmt: skip
    script.chmod(0o755)


def scratch_environment(root: Path) -> dict[str, str]:
    """A new venv at ``root/venv`` seeing this environment's packages but the other acokit
    plugin packages; the environment variables of a shell with it activated."""
    site = Path(sysconfig.get_paths()["purelib"]).resolve()
    seen = root / "base-site-packages"
    seen.mkdir()
    hidden = other_plugin_packages(site)
    for entry in site.iterdir():
        if entry.name not in hidden:
            (seen / entry.name).symlink_to(entry)
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
    # addsitedir, not a bare path: it also runs the .pth files there (acokit's editable finder).
    Path(purelib, "base-site-packages.pth").write_text(
        f"import site; site.addsitedir({str(seen)!r})\n"
    )
    console_script(venv / "bin", "pip", "pip._internal.cli.main", "main")
    console_script(venv / "bin", "acokit", "acokit.cli", "main")
    env = {k: v for k, v in os.environ.items()
           if k not in {"PYTHONPATH", "PYTHONHOME", "ACOKIT_DEBUG", "PYTEST_ADDOPTS"}}  # fmt: skip
    env.update(VIRTUAL_ENV=str(venv), PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}",
               COLUMNS="80", PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INDEX="1")  # fmt: skip
    return env


# --- following a walk-through ------------------------------------------------------------


def offline(commands: str) -> str:
    return re.sub(r"\bpip install\b", "pip install --no-deps --no-build-isolation", commands)


def start(package: str, root: Path) -> subprocess.Popen:
    """Write the package's files into an empty folder and start the session that runs the
    walk-through's commands, each block after a line that marks it."""
    guide = walk_through(package)
    folder = root / "reader"
    for path, text in guide["files"].items():
        (folder / package / path).parent.mkdir(parents=True, exist_ok=True)
        (folder / package / path).write_text(text)
    env = scratch_environment(root)
    script = "".join(f"echo '{MARK.format(i)}'\n{offline(commands)}\n"
                     for i, (commands, _) in enumerate(guide["steps"]))  # fmt: skip
    return subprocess.Popen(["bash", "-e", "-c", script], cwd=folder, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)  # fmt: skip


def outcome(package: str, session: subprocess.Popen) -> dict:
    """Each step's (commands, shown output, real output or None when the session stopped
    before it), the session's return code, and what it printed before its first step."""
    printed, _ = session.communicate(timeout=600)
    parts = re.split(r"^@@ guide block (\d+) @@\n", printed, flags=re.MULTILINE)
    outputs = dict(zip(map(int, parts[1::2]), parts[2::2], strict=True))
    steps = walk_through(package)["steps"]
    ran = [(commands, shown, outputs.get(i)) for i, (commands, shown) in enumerate(steps)]
    return {"ran": ran, "returncode": session.returncode, "before": parts[0]}


@pytest.fixture(scope="module")
def sessions(tmp_path_factory) -> dict[str, dict]:
    """Every walk-through followed, side by side (own folders, own environments: a 2-core
    machine follows both in about the time of the longer)."""
    started = {}
    try:
        for package in PACKAGES:
            started[package] = start(package, tmp_path_factory.mktemp(package))
        return {package: outcome(package, session) for package, session in started.items()}
    finally:
        for session in started.values():
            if session.poll() is None:
                session.kill()
                session.wait()


@pytest.fixture(params=PACKAGES)
def followed(request, sessions):
    package = request.param
    return package, walk_through(package), sessions[package]


def test_every_package_the_guide_builds_is_followed():
    titles = re.findall(r'^```\w* title="([^"/]+)/', GUIDE.read_text(), flags=re.MULTILINE)
    assert set(titles) - {"examples"} == set(PACKAGES)


def test_the_tree_lists_exactly_the_files_the_guide_gives(followed):
    package, guide, _ = followed
    assert tree_paths(guide["tree"]) == set(guide["files"])


def test_no_output_is_shown_without_its_commands(followed):
    """An untitled text block that follows no bash block would be an output nobody checks."""
    package, guide, _ = followed
    assert not guide["loose"], f"{package}: text blocks after no bash block: {guide['loose']}"


def test_the_walk_through_runs_a_test_suite_and_a_solve(followed):
    """Guard the guard: the page still shows what issue #29 asks to be checked."""
    package, guide, _ = followed
    commands = "\n".join(c for c, _ in guide["steps"])
    assert "pip install -e" in commands and "python -m pytest" in commands
    assert "acokit solve" in commands and "acokit plugins" in commands
    shown = [s for _, s in guide["steps"] if s is not None]
    assert any(" passed in " in s for s in shown) and any("best found in iteration" in s
                                                           for s in shown)  # fmt: skip


def test_every_command_succeeds(followed):
    package, _, session = followed
    ran, returncode, before = session["ran"], session["returncode"], session["before"]
    last = max((i for i, (_, _, out) in enumerate(ran) if out is not None), default=None)
    assert returncode == 0, (
        f"{package}: the guide's commands stopped with status {returncode} in block {last}:\n"
        f"{ran[last][0] if last is not None else before}\n--- it printed:\n"
        f"{ran[last][2] if last is not None else before}"
    )
    assert all(out is not None for _, _, out in ran)


def test_each_shown_output_is_the_real_one(followed):
    package, _, session = followed
    wrong = []
    for commands, expected, real in session["ran"]:
        if expected is None:
            continue
        if real is None:
            wrong.append(f"never ran:\n{commands}")
        elif normalised(expected) != normalised(real):
            diff = difflib.unified_diff(normalised(expected), normalised(real), "the guide",
                                        "the real output", lineterm="")  # fmt: skip
            wrong.append(f"after\n{commands}\n" + "\n".join(diff))
    assert not wrong, f"{package}: " + "\n\n".join(wrong)
