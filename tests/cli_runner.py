"""``run_cli``: run ``acokit ARGS...`` in this process, as a user would from a shell."""

from __future__ import annotations

import sys

from acokit.cli import main


def run_cli(monkeypatch, capsys, *args) -> tuple[int, str, str]:
    """``(exit status, stdout, stderr)`` of ``acokit *args``."""
    monkeypatch.setattr(sys, "argv", ["acokit", *map(str, args)])
    code = 0
    try:
        main()
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err
