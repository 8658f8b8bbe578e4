"""Upper bounds on what a run may ask for and what a reader reads, so that a mistyped number
or a strange file ends in one clear error line instead of an allocation failure, a hang or a
run that never ends. `read_file` is the one guarded way acokit reads an input file."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from acokit.errors import AcokitError

#: Most iterations of one run. A run keeps a few float64 values of history per iteration
#: (24 bytes today, 2.4 GB at this bound); longer searches should use a time limit.
MAX_ITERATIONS = 100_000_000
#: Largest whole-number plugin parameter (``max_steps``, ``depth``...): kernels hold them as
#: int64.
MAX_INT = 2**63 - 1
#: Largest input file read (map, scenario, image, TSPLIB, bestSolutions, TOML): a map at
#: the cell limit is 17 MB of text, the largest TSPLIB instance well under this.
MAX_FILE_BYTES = 64 * 1024 * 1024
#: Deepest nesting of tables and arrays in a TOML file or a --param value (specs need 4).
MAX_TOML_DEPTH = 32
#: Most repetitions of an experiment (runs of each variant on each instance and budget) and
#: of a tune's train instances: more is a typo, not a plan (1000 repetitions = 1000 runs).
MAX_REPETITIONS = 10_000
#: Most instances drawn per map of a dataset.
MAX_INSTANCES_PER_MAP = 100_000
#: Most memory the walk kernels may take for one iteration's ants: each ant keeps a visited
#: byte per node and room for a route of int32 nodes and int8 moves, 6 bytes per node.
MAX_WALK_BYTES = 4 * 1024**3
WALK_BYTES_PER_ANT_NODE = 6
#: Largest ants x nodes of a colony, from the two above.
MAX_ANT_CELLS = MAX_WALK_BYTES // WALK_BYTES_PER_ANT_NODE


def read_file(path: str | Path, what: str, error: type[AcokitError],
              limit: int = MAX_FILE_BYTES) -> bytes:  # fmt: skip
    """The bytes of the regular file ``path``, at most ``limit`` of them, or one ``error``
    line naming the file (missing, a folder, not a regular file, too large, unreadable).

    Only regular files are opened (a FIFO would block, ``/dev/zero`` never ends), with
    O_NONBLOCK in case one is swapped in after the check, and the read stops one byte past
    the limit whatever the size the file claims (files of ``/proc`` claim 0).
    """
    path = Path(path)
    try:
        fd = _open_regular(path, what, error, limit)
    except AcokitError:
        raise
    except FileNotFoundError:
        raise error(f"{what} file not found: {path}") from None
    except OSError as exc:
        raise error(f"{what} file {path} cannot be read: {exc.strerror or exc}") from None
    except ValueError as exc:  # a NUL byte in the name
        raise error(f"{what} file name {str(path)!r} cannot be used: {exc}") from None
    try:
        with os.fdopen(fd, "rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise error(f"{what} file {path} cannot be read: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise error(f"{what} file {path} is larger than the limit MAX_FILE_BYTES = {limit} "
                    f"bytes")  # fmt: skip
    return data


def _open_regular(path: Path, what: str, error: type[AcokitError], limit: int) -> int:
    kind = os.stat(path).st_mode
    _check_regular(kind, path, what, error)
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        _check_regular(os.fstat(fd).st_mode, path, what, error)  # swapped since the stat
        size = os.fstat(fd).st_size
    except BaseException:
        os.close(fd)
        raise
    if size > limit:
        os.close(fd)
        raise error(f"{what} file {path} is {size} bytes, over the limit MAX_FILE_BYTES = "
                    f"{limit} bytes")  # fmt: skip
    return fd


def _check_regular(mode: int, path: Path, what: str, error: type[AcokitError]) -> None:
    if stat.S_ISDIR(mode):
        raise error(f"{what} path is a directory, not a file: {path}")
    if not stat.S_ISREG(mode):
        kind = "a FIFO" if stat.S_ISFIFO(mode) else "a device" if stat.S_ISCHR(mode) or \
            stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a file"  # fmt: skip
        raise error(f"{what} file {path} is {kind}, not a regular file: acokit reads only "
                    f"regular files")  # fmt: skip


def check_depth(value: Any, what: str, error: type[AcokitError],
                limit: int = MAX_TOML_DEPTH) -> None:  # fmt: skip
    """Raise ``error`` if tables and arrays nest deeper than ``limit`` in ``value`` (checked
    without recursion, so any depth is safe to check)."""
    for depth in _depths(value):
        if depth > limit:
            raise error(f"{what} nests tables or arrays deeper than the limit MAX_TOML_DEPTH "
                        f"= {limit}")  # fmt: skip


def _depths(value: Any) -> Iterator[int]:
    stack = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, depth + 1) for v in item)
        else:
            continue
        yield depth + 1


def loads_toml(text: str, what: str, error: type[AcokitError]) -> dict[str, Any]:
    """``tomllib.loads`` with the depth limit: a document nested past Python's recursion limit
    is the same one line as one nested past `MAX_TOML_DEPTH` (tomllib's own errors pass)."""
    import tomllib

    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise error(f"{what} nests tables or arrays deeper than the limit MAX_TOML_DEPTH = "
                    f"{MAX_TOML_DEPTH}") from None  # fmt: skip
    check_depth(data, what, error)
    return data
