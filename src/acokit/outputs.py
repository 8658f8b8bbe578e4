"""Every file acokit writes (tables, CSV, figures, IOH exports, a tune's best variant) goes
through one rule, here:

- it replaces nothing but a regular file: a device node, FIFO, socket or folder is refused in
  one line (found with ``stat``, never opened: a FIFO cannot block the command);
- it never replaces one of the command's inputs (compared through symlinks and hard links, an
  input's SQLite ``-wal``, ``-shm`` and ``-journal`` files included), any SQLite file (a store)
  or an existing TOML file (a spec or a variant; acokit's only TOML output, a tune's best
  configuration, may replace its own earlier self: see ``may_replace``);
- a symlink is written through: the file it names is replaced and the link stays a link;
- a regular file is replaced atomically (a temporary file in the same folder, then a rename),
  keeping its permission bits; a new file gets the umask's, as a shell's ``>`` gives;
- no folder is made for an output file: a missing or read-only folder is one line, and
  `check_output` finds it before a long run starts (commands call it first, then write).
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import stat
from collections.abc import Callable, Iterable
from pathlib import Path

from acokit.errors import AcokitError, ConfigError

_SQLITE_MAGIC = b"SQLite format 3\x00"
#: An SQLite input's own files: writing over its journal or WAL destroys it as surely.
_SIDE_FILES = ("", "-wal", "-shm", "-journal")
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"), (stat.S_ISREG, "a regular file"))  # fmt: skip


#: A name that default output paths are built from (``NAME.sqlite``, ``NAME-best.toml``): a
#: plain file name in the current folder on any system, never hidden, never a path.
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9._-]{0,199}")


class OutputError(AcokitError):
    """An output would replace what acokit never replaces, or cannot be written."""


def check_name(name: object, what: str) -> str:
    """Refuse a `name` that default output files are named after unless it is plain: 1-200
    letters, digits, ``-``, ``_`` and ``.``, not starting with ``.``.

    Raises:
        ConfigError: naming `what` and the value.
    """
    if not isinstance(name, str) or not _PLAIN_NAME.fullmatch(name):
        raise ConfigError(f"{what} must be a plain file name (it names the default output files "
                          "in the current folder): 1-200 letters, digits, '-', '_' or '.', not "
                          f"starting with '.': {name!r}")  # fmt: skip
    return name


def check_output(output: str | Path, inputs: Iterable[str | Path] = (),
                 may_replace: Callable[[Path], None] | None = None) -> Path:  # fmt: skip
    """Refuse, in one line, an output file that breaks the module's rule; return the file a
    write replaces (`output`, or the file its symlinks name). Writes nothing.

    Args:
        output: the output file as the user named it.
        inputs: the command's input files (spec, store, map...).
        may_replace: called with an existing TOML output; returns when it may be replaced
            (a tune's own earlier best), raises `OutputError` otherwise. Without it every
            existing TOML file is refused.

    Raises:
        OutputError: naming the output and the rule.
    """
    out = Path(output)
    real = Path(os.path.realpath(out))
    st = _stat(out, real)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise OutputError(f"refusing to write {out}: it is {_kind(st)}, not a regular file; "
                          "choose another output file")  # fmt: skip
    for src in inputs:
        if _is_input(real, st, Path(src)):
            raise OutputError(f"refusing to write the output over the input {src}: {out} is "
                              "that file or one of its SQLite files; choose another output "
                              "file")  # fmt: skip
    if st is not None:
        if is_sqlite(real):
            raise OutputError(f"refusing to overwrite {out}: it is an SQLite file (a results or "
                              "tune store?); choose another output file")  # fmt: skip
        if real.suffix.lower() == ".toml":
            if may_replace is None:
                raise OutputError(f"refusing to overwrite {out}: it is a TOML file (a spec or "
                                  "a variant?); choose another output file")  # fmt: skip
            may_replace(real)
        if not os.access(real, os.W_OK):
            raise OutputError(f"cannot write {out}: it is read-only")
    _probe(out, real.parent)
    return real


def check_folder(output: str | Path) -> Path:
    """Refuse an output folder that is not a folder, or where nothing can be written (a missing
    folder's parent must exist: it is made there); return the folder, symlinks resolved."""
    out = Path(output)
    real = Path(os.path.realpath(out))
    st = _stat(out, real)
    if st is not None and not stat.S_ISDIR(st.st_mode):
        raise OutputError(f"refusing to write into {out}: it is {_kind(st)}, not a folder; "
                          "choose another output folder")  # fmt: skip
    _probe(out, real if st is not None else real.parent)
    return real


def make_folder(folder: Path) -> None:
    """Make `folder` (and the folders above it) inside an output folder."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot make the folder {folder}: {exc.strerror or exc}") from None


def replace_output(output: str | Path, write: Callable[[Path], None],
                   inputs: Iterable[str | Path] = (),
                   may_replace: Callable[[Path], None] | None = None) -> Path:  # fmt: skip
    """`check_output`, then ``write(tmp)`` into a new temporary file beside the target and
    rename it over the target: a failed write (an error, a kill) leaves the old file as it
    was. Returns the file replaced. Exceptions of `write` other than `OSError` pass through,
    the temporary file removed."""
    out = Path(output)
    real = check_output(out, inputs, may_replace)
    tmp = real.with_name(_temporary_name())
    try:
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))  # umask applies
        write(tmp)
        if real.exists():
            os.chmod(tmp, stat.S_IMODE(os.stat(real).st_mode))
        fd = os.open(tmp, os.O_RDONLY)
        try:  # on disk before the rename: a power cut leaves the old file or the new one
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, real)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
        raise
    return real


def write_output(output: str | Path, text: str, inputs: Iterable[str | Path] = (),
                 may_replace: Callable[[Path], None] | None = None) -> Path:  # fmt: skip
    """Write `text` (UTF-8) to `output` by `replace_output`'s rule."""

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return replace_output(output, write, inputs, may_replace)


def _temporary_name() -> str:
    """A hidden, unique name, short whatever the output's (a name has at most 255 bytes)."""
    return f".acokit-{os.getpid()}-{secrets.token_hex(4)}.tmp"


def _stat(out: Path, real: Path) -> os.stat_result | None:
    """The target's status (None when it does not exist), without opening it."""
    try:
        return os.stat(real)
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputError(f"cannot write {out}: it is a loop of symlinks") from None
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None


def _kind(st: os.stat_result) -> str:
    return next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")


def _is_input(real: Path, st: os.stat_result | None, src: Path) -> bool:
    """Whether writing `real` would replace `src` or one of its SQLite files."""
    bases = {str(src), os.path.realpath(src)}
    for side in _SIDE_FILES:
        for base in bases:
            name = f"{base}{side}"
            if os.path.realpath(name) == str(real):
                return True
            try:
                other = os.stat(name)
            except OSError:
                continue
            if st is not None and (other.st_dev, other.st_ino) == (st.st_dev, st.st_ino):
                return True  # a hard link
    return False


def is_sqlite(path: Path) -> bool:
    """Whether a regular file starts with SQLite's header (only regular files get here)."""
    try:
        with path.open("rb") as f:
            return f.read(len(_SQLITE_MAGIC)) == _SQLITE_MAGIC
    except OSError:
        return False


def _probe(out: Path, folder: Path) -> None:
    """Create and remove a file in `folder`: the surest test that the write will work (as
    root, permission bits say yes where a read-only or immutable folder says no)."""
    probe = folder / _temporary_name()
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        os.unlink(probe)
    except OSError as exc:  # a missing folder, a file where a folder goes, read-only...
        raise OutputError(f"cannot write {out}: {exc.strerror or exc} (folder {folder})") from None
