"""The plugin guide's four-file package works as printed: its code blocks are written into an
empty folder, pip installs the package (entry point included), and its conformance tests, the
`acokit plugins` listing and the TOML variant run in fresh processes that find the plugin only
through that installation."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "plugins.md"
PACKAGE = "acokit-heading"
FILES = {"pyproject.toml", "src/acokit_heading/__init__.py", "variants/pfaco-heading.toml",
         "tests/test_heading.py", "instance1.map"}  # fmt: skip (the map: to try it on)


def guide_files() -> dict[str, str]:
    """The guide's code blocks titled ``acokit-heading/PATH``, by PATH."""
    blocks = re.findall(rf'^```\w+ title="{PACKAGE}/([^"]+)"\n(.*?)^```$', GUIDE.read_text(),
                        flags=re.MULTILINE | re.DOTALL)  # fmt: skip
    files = dict(blocks)
    assert len(files) == len(blocks), "a file of the package is shown twice"
    return files


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """The package folder and the environment of a process that has it installed."""
    root = tmp_path_factory.mktemp("guide")
    package = root / PACKAGE
    for path, text in guide_files().items():
        (package / path).parent.mkdir(parents=True, exist_ok=True)
        (package / path).write_text(text)
    site = root / "site"
    # --target: a real installation (dist-info with the entry point) that leaves this
    # environment alone; --no-build-isolation: build with this environment's setuptools,
    # offline.
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "--target", str(site), str(package)],
        check=True, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(site),
                                                                     os.environ.get("PYTHONPATH")]))}
    return package, env


def run(args: list[str], package: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=package, env=env, capture_output=True,
                          text=True, timeout=240)  # fmt: skip


def test_the_guide_shows_every_file_of_the_package():
    assert set(guide_files()) == FILES


def test_its_conformance_tests_pass(installed):
    package, env = installed
    done = run(["-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], package, env)
    assert done.returncode == 0, done.stdout + done.stderr
    assert re.search(r"\b1[0-9] passed\b", done.stdout), done.stdout  # 2 x 6 inherited + 3
    assert "skipped" not in done.stdout, done.stdout


def test_acokit_finds_the_plugin_through_the_entry_point(installed):
    package, env = installed
    done = run(["-m", "acokit", "plugins", "heading-init"], package, env)
    assert done.returncode == 0, done.stderr
    assert "acokit-heading 0.1.0" in done.stdout
    assert "bias" in done.stdout and "acokit_initial_pheromone" in done.stdout


def test_the_variant_file_runs(installed):
    package, env = installed
    instance1 = ROOT / "examples" / "maps" / "instance1.map"
    solve = ["-m", "acokit", "solve", str(instance1), "--start", "0,0", "--goal", "9,9",
             "--variant", "variants/pfaco-heading.toml"]  # fmt: skip
    done = run(solve, package, env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("pfaco-heading: (0, 0) -> (9, 9): length"), done.stdout
    bad = run([*solve, "--param", "bias=1.5"], package, env)
    assert bad.returncode == 2
    error = bad.stderr.strip()
    assert error == "acokit: error: 'bias' of plugin 'heading-init' must be in [0, 1]: 1.5"
    assert f"\n{error}\n" in GUIDE.read_text(), "the guide quotes another error line"
