"""Where acokit keeps compiled code, and when a cached copy may be reused.

Two kinds of compiled code are cached on disk:

* acokit's own numba functions (``@njit(cache=True)`` in ``acokit`` and ``acokit_plugins``);
* the composed walk kernels (`acokit.construction.compose`), one module per composition.

Both live under one folder, [`root`][acokit.codecache.root]: ``$ACOKIT_CACHE_DIR``, else
``$XDG_CACHE_HOME/acokit`` or ``~/.cache/acokit``, created private (0700) and refused when
another user owns it or others may write to it. When it cannot be used, compiled code goes to a
private temporary folder of this process, removed at exit, with one warning line: acokit still
runs, compiling afresh in every process. Nothing is ever written beside acokit's sources.

Freshness. numba's cache checks only the stamp of the file that defines a function, not of
the functions it calls in other modules, so acokit keys its code on everything it executes:

* a composed kernel's module is named by [`code_digest`][acokit.codecache.code_digest] of every
  function, module and frozen global value its step functions and kernel template reach, found
  through their code at run time (a plugin's helpers in other modules and packages included);
* acokit's own functions are stamped with [`package_stamp`][acokit.codecache.package_stamp]:
  every module of ``acokit`` and ``acokit_plugins``.

Each module counts by its syntax tree without docstrings, so an edit to a comment or a
docstring compiles nothing anew. The versions of Python, numpy, numba and llvmlite are part of
both keys; numba adds the CPU to its own.
"""

from __future__ import annotations

import ast
import atexit
import functools
import hashlib
import importlib.util
import json
import os
import shutil
import stat
import sys
import tempfile
import threading
import types
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import llvmlite
import numba
import numpy as np
from numba.core import caching

#: Packages whose code counts by the versions in `VERSIONS`, not by their source.
_VERSIONED = frozenset({"numpy", "numba", "llvmlite", *sys.stdlib_module_names})
#: What else decides compiled code.
VERSIONS = f"python {sys.version} numpy {np.__version__} numba {numba.__version__} " \
    f"llvmlite {llvmlite.__version__}"  # fmt: skip
#: acokit's own packages (their modules stamp acokit's own cached functions).
OWN_PACKAGES = ("acokit", "acokit_plugins")

_lock = threading.RLock()


def warn(message: str) -> None:
    """One warning line on stderr (a cache problem is the user's to know, not a reason to stop)."""
    print(f"acokit: warning: {message}", file=sys.stderr)


def configured_root() -> Path:
    """The cache folder asked for: ``$ACOKIT_CACHE_DIR``, else the user cache directory."""
    env = os.environ.get("ACOKIT_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "acokit"


@functools.cache
def root() -> Path:
    """The cache folder this process uses (see the module's text); the same for its life.

    Returns:
        The folder, made if missing; a private temporary one for this process when the
            configured folder is unusable (with a warning).
    """
    wanted = configured_root()
    why = _unusable(wanted)
    if why is None:
        return wanted
    private = Path(tempfile.mkdtemp(prefix="acokit-cache-"))  # 0700, a name nobody can guess
    atexit.register(shutil.rmtree, private, ignore_errors=True)
    warn(f"cache folder {wanted} {why}; compiling in a private temporary folder for this "
         "process (set ACOKIT_CACHE_DIR to a writable folder)")  # fmt: skip
    return private


def _unusable(folder: Path) -> str | None:
    """Why ``folder`` cannot hold compiled code (None: it can), creating it private if absent."""
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        info = folder.stat()
        if hasattr(os, "getuid") and info.st_uid != os.getuid():
            return "belongs to another user"
        if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            return "is writable by other users"
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        return f"cannot be written ({exc.strerror or exc})"
    return None


def kernels_dir() -> Path:
    """Where the composed kernels' modules are written (numba's copies in its __pycache__)."""
    return root() / "kernels"


# --- module sources, normalised -------------------------------------------------------------


def source_digest(path: str | os.PathLike) -> str:
    """Hash of a module's syntax tree without docstrings (comments and layout never reach
    the tree): what an edit that cannot change the code leaves alone. Memoised by the hash of
    the file's bytes, in memory and in the cache folder, so a process parses only edited files.

    Args:
        path: a Python source file.

    Returns:
        A hex digest, the same for every edit of only docstrings, comments or layout.
    """
    data = Path(path).read_bytes()
    raw = hashlib.sha256(data).hexdigest()
    memo = _memo()
    found = memo.get(raw)
    if found is None:
        try:
            tree = ast.parse(data)
        except (SyntaxError, ValueError):  # not Python we can parse: its bytes are its code
            found = raw
        else:
            found = hashlib.sha256(ast.dump(_without_docstrings(tree)).encode()).hexdigest()
        with _lock:
            memo[raw] = found
            _memo_dirty.set()
    return found


def _without_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
            and body and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str)
        ):  # fmt: skip
            node.body = body[1:] or [ast.Pass()]
    return tree


_memo_dirty = threading.Event()


def _memo_path() -> Path:
    return root() / f"sources-{sys.implementation.cache_tag}.json"


@functools.cache
def _memo() -> dict[str, str]:
    atexit.register(_save_memo)
    try:
        loaded = json.loads(_memo_path().read_text())
    except (OSError, ValueError):
        return {}
    return {k: v for k, v in loaded.items() if isinstance(k, str) and isinstance(v, str)} \
        if isinstance(loaded, dict) else {}  # fmt: skip


def _save_memo() -> None:
    if not _memo_dirty.is_set():
        return
    try:
        with tempfile.NamedTemporaryFile("w", dir=root(), suffix=".tmp", delete=False) as out:
            json.dump(_memo(), out)
        os.replace(out.name, _memo_path())  # atomic; a lost race only costs a parse
    except OSError:
        pass


# --- what a composed kernel executes --------------------------------------------------------


def code_digest(objects: Iterable[Any], text: str = "") -> str:
    """Hash of ``text`` and of everything ``objects`` (functions, numba dispatchers,
    intrinsics, modules, classes) execute: their modules' sources, and recursively every
    function, module and frozen value their code names (globals, closures, defaults),
    across modules and packages; numpy, numba and the standard library by their versions.

    Args:
        objects: what the compiled code runs (step functions, a kernel template module...).
        text: the generated source, if any.

    Returns:
        A hex digest; equal digests mean the same code runs.
    """
    h = hashlib.sha256(text.encode())
    h.update(VERSIONS.encode())
    for line in sorted(_reach(objects)):
        h.update(line.encode() + b"\n")
    return h.hexdigest()[:24]


def _reach(objects: Iterable[Any]) -> set[str]:
    seen: set[int] = set()
    out: set[str] = set()
    todo = list(objects)
    while todo:
        obj = _unwrap(todo.pop())
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        if isinstance(obj, types.ModuleType):
            _module(obj, out)
            if _tracked(obj.__name__):  # a module given or named whole: what it defines
                todo.extend(v for v in vars(obj).values() if _defined_in(v, obj.__name__))
        elif isinstance(obj, types.FunctionType):
            if _tracked(obj.__module__):
                g = obj.__globals__  # the defining module's namespace, whatever sys.modules says
                if not _source(g.get("__name__", obj.__module__), g.get("__file__"), out):
                    out.add(f"code {obj.__module__}.{obj.__qualname__} {_code_hash(obj.__code__)}")
                todo.extend(_named(obj))
        elif isinstance(obj, type):
            module = sys.modules.get(obj.__module__)
            if module is not None:
                _module(module, out)
            out.add(f"class {obj.__module__}.{obj.__qualname__}")
        else:
            out.add(f"value {_value(obj)}")
    return out


def _defined_in(value: Any, module_name: str) -> bool:
    value = _unwrap(value)
    return isinstance(value, types.FunctionType | type) and value.__module__ == module_name


def _unwrap(obj: Any) -> Any:
    """The Python function behind a numba dispatcher or intrinsic."""
    for attr in ("py_func", "_defn"):
        inner = getattr(obj, attr, None)
        if isinstance(inner, types.FunctionType):
            return inner
    return obj


def _tracked(module_name: str) -> bool:
    return module_name.partition(".")[0] not in _VERSIONED


def _module(module: types.ModuleType, out: set[str]) -> bool:
    return _source(module.__name__, getattr(module, "__file__", None), out)


def _source(name: str, path: str | None, out: set[str]) -> bool:
    """Add a tracked module's source; False where it has no source file (made at run time:
    then its functions count by their bytecode)."""
    if not _tracked(name):
        return True
    if path and path.endswith(".py") and os.path.exists(path):
        out.add(f"module {name} {source_digest(path)}")
        return True
    out.add(f"module {name}")
    return False


def _code_hash(code: types.CodeType) -> str:
    """Bytecode and constants (nested code too), not line numbers: a function's own code."""
    h = hashlib.sha256(code.co_code)
    for const in code.co_consts:
        h.update(_code_hash(const).encode() if isinstance(const, types.CodeType)
                 else repr(const).encode())  # fmt: skip
    h.update(" ".join(code.co_names).encode())
    return h.hexdigest()


def _names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return names


def _named(f: types.FunctionType) -> list[Any]:
    """What ``f``'s code can reach: the globals it names (for a module, also the attributes of
    it that the code names), its closure cells and its defaults."""
    names = _names(f.__code__)
    found: list[Any] = []
    g = f.__globals__
    for name in names:
        if name in g:
            value = g[name]
            found.append(value)
            if isinstance(value, types.ModuleType) and _tracked(value.__name__):
                found.extend(getattr(value, n) for n in names if hasattr(value, n))
    for cell in f.__closure__ or ():
        try:
            found.append(cell.cell_contents)
        except ValueError:  # an empty cell
            pass
    found.extend(f.__defaults__ or ())
    return found


def _value(obj: Any) -> str:
    """A frozen global as numba sees it: arrays by their bytes, plain values by repr."""
    if isinstance(obj, np.ndarray):
        digest = hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest()
        return f"array {obj.dtype} {obj.shape} {digest}"
    if obj is None or isinstance(obj, bool | int | float | complex | str | bytes | np.generic):
        return f"{type(obj).__name__} {obj!r}"
    if isinstance(obj, tuple) and len(obj) < 64:
        return "tuple (" + ", ".join(_value(v) for v in obj) + ")"
    return f"object {type(obj).__module__}.{type(obj).__qualname__}"


# --- acokit's own numba functions -----------------------------------------------------------


@functools.cache
def _own_dirs() -> tuple[str, ...]:
    dirs: list[str] = []
    for name in OWN_PACKAGES:
        spec = importlib.util.find_spec(name) if name not in sys.modules else None
        paths = getattr(sys.modules.get(name), "__path__", None) or (
            spec.submodule_search_locations if spec else None
        )
        dirs.extend(os.path.realpath(p) for p in paths or ())
    return tuple(dirs)


@functools.cache
def package_stamp() -> str:
    """Hash of every module of acokit's own packages (by `source_digest`) and `VERSIONS`:
    acokit's own cached functions call one another across modules, so one edit anywhere in
    them makes every one compile anew.

    Returns:
        A hex digest.
    """
    h = hashlib.sha256(VERSIONS.encode())
    for folder in _own_dirs():
        for path in sorted(Path(folder).rglob("*.py")):
            h.update(f"{path.relative_to(folder)} {source_digest(path)}\n".encode())
    return h.hexdigest()


def is_own(path: str) -> bool:
    """Whether a source file belongs to acokit's own packages."""
    real = os.path.realpath(path)
    return any(real.startswith(d + os.sep) for d in _own_dirs())


class OwnCodeLocator(caching._CacheLocator):
    """numba's cache locator for acokit's own functions: cached under `root` (never beside
    the sources, which may be read-only), stamped with `package_stamp`.

    Args:
        py_func: the function numba compiles.
        py_file: its source file.
    """

    def __init__(self, py_func: Any, py_file: str) -> None:
        self._path = os.path.join(
            root(), "numba", self.get_suitable_cache_subpath(os.path.realpath(py_file))
        )

    def ensure_cache_path(self) -> None:
        os.makedirs(self._path, mode=0o700, exist_ok=True)

    def get_cache_path(self) -> str:
        return self._path

    def get_source_stamp(self) -> str:
        return package_stamp()

    def get_disambiguator(self) -> str:
        return ""  # not the line number: a line added above must not orphan the cache

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> OwnCodeLocator | None:
        if not is_own(py_file):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def install() -> None:
    """Put `OwnCodeLocator` first in numba's list (before any acokit module compiles)."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # type: ignore[attr-defined]  # older numba
    if OwnCodeLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, OwnCodeLocator)


install()
