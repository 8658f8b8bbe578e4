"""What the user guide shows a command printing is what it prints: each `acokit solve` block of
the pages below is run and its output compared with the text block the page shows for it (the
plugin guide's walk-throughs have their own test, tests/test_guide_executed.py). Only the run
time, which differs on every run, is compared by its form."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from cli_runner import run_cli

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("getting-started.md", "solving.md", "index.md")
BLOCK = re.compile(r"```(\w*)[^\n]*\n(.*?)```", re.S)
TIME = re.compile(r"\b\d+\.\d{3} s\b")


def shown_runs() -> list[tuple[str, str, str]]:
    """(page, command, shown output): the last `acokit solve` of a bash block, and the first
    text block after it (before the next bash block)."""
    out = []
    for page in PAGES:
        blocks = BLOCK.findall((ROOT / "docs" / page).read_text())
        for i, (lang, body) in enumerate(blocks):
            command = body.replace("\\\n", " ")
            if lang != "bash" or "acokit solve" not in command:
                continue
            after = next(((lg, b) for lg, b in blocks[i + 1 :] if lg in ("text", "bash")), None)
            if after and after[0] == "text":
                solve = "acokit solve" + command.rsplit("acokit solve", 1)[1].split("\n")[0]
                out.append((page, solve, after[1]))
    return out


RUNS = shown_runs()


def test_the_pages_show_their_solves():
    assert {page for page, _, _ in RUNS} >= {"getting-started.md", "solving.md"}
    assert len(RUNS) >= 3


@pytest.mark.parametrize(("page", "command", "shown"), RUNS, ids=[c for _, c, _ in RUNS])
def test_a_shown_output_is_the_real_one(page, command, shown, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    code, out, err = run_cli(monkeypatch, capsys, *shlex.split(command)[1:])
    real = (out + err).strip()
    assert TIME.sub("T s", real) == TIME.sub("T s", shown.strip()), f"{page}: {command}"
    assert code in (0, 2)
