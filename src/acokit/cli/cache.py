"""``acokit cache``: the composed walk kernels and acokit's compiled code on disk (see
`acokit.codecache`): list them, show one's generated source, clear or prune them."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import click

from acokit import codecache
from acokit.cli.listing import table
from acokit.errors import ConfigError


def _kernels() -> list[dict]:
    """One row per composed kernel: its name, what it composes, its size with numba's
    compiled copies, and when a process last used it."""
    folder = codecache.kernels_dir()
    rows = []
    for module in sorted(folder.glob("acokit_walk_*.py")):
        name = module.stem
        note = module.with_suffix(".json")
        try:
            about = json.loads(note.read_text())
        except (OSError, ValueError):
            about = {}
        compiled = list((folder / "__pycache__").glob(f"{name}.*"))
        used = note if note.exists() else module
        rows.append({
            "key": name.rsplit("_", 1)[-1],
            "name": name,
            "template": about.get("template", "?"),
            "plugins": about.get("plugins", []),
            "steps": about.get("steps", []),
            "bytes": sum(p.stat().st_size for p in [module, *compiled]),
            "last_used": used.stat().st_mtime,
            "files": [str(module), *(str(p) for p in (note, *compiled) if p.exists())],
        })  # fmt: skip
    return rows


def _find(key: str) -> dict:
    found = [r for r in _kernels() if r["key"].startswith(key) or r["name"] == key]
    if len(found) != 1:
        known = ", ".join(r["key"][:10] for r in _kernels()) or "none"
        how = "no composed kernel" if not found else f"{len(found)} composed kernels"
        raise ConfigError(f"{how} match key {key!r} (known: {known}; see acokit cache list)")
    return found[0]


def _size(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB"):
        if n < 1024 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return ""


def _age(seconds: float) -> str:
    for unit, size in (("d", 86400), ("h", 3600), ("min", 60)):
        if seconds >= size:
            return f"{seconds / size:.0f} {unit} ago"
    return "just now"


@click.group("cache")
def cache() -> None:
    """List, show or clear compiled kernels.

    Composed kernels and acokit's own compiled code are kept in $ACOKIT_CACHE_DIR (default
    ~/.cache/acokit); a kernel compiles again after any edit that can change what it runs.
    """


@cache.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def list_(as_json: bool) -> None:
    """List the composed kernels.

    Each with its key, the plugins it composes, its size and when it was last used."""
    rows = _kernels()
    if as_json:
        click.echo(json.dumps({"folder": str(codecache.root()), "kernels": rows}, indent=2))
        return
    click.echo(f"{len(rows)} composed kernel(s) in {codecache.kernels_dir()}")
    now = time.time()
    lines = [("key", "template", "plugins", "size", "last used")] + [
        (r["key"][:10], r["template"].rsplit(".", 1)[-1], ", ".join(r["plugins"]) or "?",
         _size(r["bytes"]), _age(now - r["last_used"]))
        for r in sorted(rows, key=lambda r: -r["last_used"])
    ]  # fmt: skip
    for line in table(lines):
        click.echo(line)


@cache.command("show")
@click.argument("key")
def show(key: str) -> None:
    """Print a composed kernel's source.

    KEY is a prefix of its key (``acokit cache list``)."""
    click.echo(Path(_find(key)["files"][0]).read_text(), nl=False)


@cache.command("clear")
def clear() -> None:
    """Remove all compiled code.

    Every composed kernel and acokit's own compiled functions: all compile anew."""
    root = codecache.root()
    gone = 0
    for sub in ("kernels", "numba"):
        folder = root / sub
        if folder.is_dir():
            gone += sum(1 for p in folder.rglob("*") if p.is_file())
            shutil.rmtree(folder)
    for memo in root.glob("sources-*.json"):
        memo.unlink()
        gone += 1
    click.echo(f"removed {gone} file(s) from {root}")


@cache.command("prune")
@click.option("--days", type=click.FloatRange(min=0), default=30.0, show_default=True,
              help="Remove the kernels no process has used for this many days.")  # fmt: skip
def prune(days: float) -> None:
    """Remove kernels unused for DAYS days."""
    cutoff = time.time() - days * 86400
    old = [r for r in _kernels() if r["last_used"] < cutoff]
    for row in old:
        for path in row["files"]:
            Path(path).unlink(missing_ok=True)
    click.echo(f"removed {len(old)} composed kernel(s) unused for {days:g} days")


COMMANDS = [cache]
