"""docs/guarantees.md names, for each promise, the tests that check it: every one must exist,
so that renaming or deleting a test cannot silently drop a promise's check."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "guarantees.md"


def defined_tests(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    return {
        n.name for n in tree.body if isinstance(n, ast.FunctionDef) and n.name.startswith("test_")
    }


def cited() -> list[tuple[str, str]]:
    return re.findall(r"`(tests/[\w/]+\.py)::(\w+)`", PAGE.read_text())


def test_the_page_cites_tests_in_every_row():
    rows = [ln for ln in PAGE.read_text().splitlines() if ln.startswith("| ") and "---" not in ln]
    promises = [r for r in rows if not r.startswith("| Situation")]
    assert len(promises) >= 40
    assert all("`tests/" in r for r in promises), [r for r in promises if "`tests/" not in r]


def test_every_cited_test_exists():
    found: dict[str, set[str]] = {}
    missing = []
    for file, name in cited():
        path = ROOT / file
        if file not in found:
            found[file] = defined_tests(path) if path.is_file() else set()
        if name not in found[file]:
            missing.append(f"{file}::{name}")
    assert cited() and missing == []
