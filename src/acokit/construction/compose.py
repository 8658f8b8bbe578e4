"""Compose one walk kernel per combination of plugins' step functions, compiled once per machine.

A problem's kernel is plain Python written against the step points of
:mod:`acokit.construction.points` (the grid's in :mod:`acokit.grid.walk`). For a composition
(the construction rule's :class:`Steps` and those of any walk extensions, in variant
order), :func:`kernel` writes one module: the kernel's source, preceded by small functions
that call each contributor's step function at each point. The module is named by a hash of
its text and of the source of every step function's module, and lives in a cache folder
(``ACOKIT_CACHE_DIR``, else ``~/.cache/acokit``), so numba's own file cache finds the
compiled kernel in every later process and run: a composition compiles once per machine.

The same text, run as plain Python with the plain-Python step functions, is the prototyping
path (``python=True``): slow, but it needs no compiler and gives the same walks.
"""

from __future__ import annotations

import hashlib
import inspect
import importlib.util
import os
import sys
import tempfile
import textwrap
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher

import acokit
from acokit.construction import points
from acokit.construction.params import params_class
from acokit.construction.parts import POINTS, SHARED_POINTS, Steps
from acokit.errors import AcokitError, PluginError

#: Arguments of each point after ``(ctx, P, A)``.
SIGNATURES = {
    "prepare": (),
    "begin": ("k",),
    "weight": ("k", "node", "prev", "s"),
    "choose": ("k", "weights", "cum", "total"),
    "moved": ("k", "node", "slot", "target"),
    "dead_end": ("k",),
    "end": ("k",),
}
#: What a rule point returns when the rule leaves it out (only dead_end may be left out).
_DEFAULTS = {"dead_end": "BACKTRACK"}

_BINDINGS: dict[str, dict[str, Any]] = {}
_KERNELS: dict[tuple, Callable] = {}


def cache_dir() -> Path:
    """Where composed kernels (and numba's compiled copies of them) are kept."""
    root = os.environ.get("ACOKIT_CACHE_DIR")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "acokit"


def bindings(key: str) -> dict[str, Any]:
    """The step functions a generated module binds (it calls this when imported)."""
    return _BINDINGS[key]


def kernel(template: types.ModuleType, parts: list[Steps], python: bool = False) -> Callable:
    """The walk kernel of ``template`` (the last function of its ``KERNEL``) composed with
    ``parts`` (the rule's first).

    Compiled (numba, cached on disk) unless ``python``: then the same source runs as plain
    Python, each step function as plain Python (a numba function's ``py_func``).
    """
    key = (template.__name__, tuple(map(id, parts)), python)
    found = _KERNELS.get(key)
    if found is None:
        found = _KERNELS[key] = _build(template, parts, python)
    return found


def _build(template: types.ModuleType, parts: list[Steps], python: bool) -> Callable:
    text, names = _source(template, parts)
    functions = {name: _plain(f) if python else _compiled(f) for name, f in names.items()}
    digest = _digest(text, names.values())
    key = f"{template.__name__.replace('.', '_')}_{digest}"
    _BINDINGS[key + ("_py" if python else "")] = {
        **functions,
        "U": int if python else np.uintp,
        "SEQUENTIAL": parts[0].sequential,
        "COMPILE": not python,
    }
    text = text.replace("__KEY__", key + ("_py" if python else ""))
    if python:
        namespace: dict[str, Any] = {"__name__": f"acokit_walk_{key}_py"}
        exec(compile(text, f"<acokit walk {key}, plain Python>", "exec"), namespace)
        return namespace[template.KERNEL[-1].__name__]
    return getattr(_import(key, text), template.KERNEL[-1].__name__)


def _source(template: types.ModuleType, parts: list[Steps]) -> tuple[str, dict[str, Callable]]:
    """The composed module's text and the step functions it binds, by their bound names."""
    names: dict[str, Callable] = {}
    composites = []
    for point in POINTS:
        args = ", ".join(SIGNATURES[point])
        head = f"def {point}_(ctx, Ps, As{', ' if args else ''}{args}):"
        calls = []
        for i, part in enumerate(parts):
            f = getattr(part, point)
            if f is None or (i > 0 and point not in SHARED_POINTS):
                continue
            names[f"{point}{i}"] = f
            calls.append(f"{point}{i}(ctx, Ps[{i}], As[{i}]{', ' if args else ''}{args})")
        if point in SHARED_POINTS:
            body = calls or ["pass"]
        else:
            body = [f"return {calls[0]}" if calls else f"return {_DEFAULTS[point]}"]
        composites.append("\n    ".join([head, *body]))
    kernel_source = "\n\n".join(textwrap.dedent(inspect.getsource(f)) for f in template.KERNEL)
    used = sorted({n for f in template.KERNEL for n in f.__code__.co_names} & set(vars(template)))
    own = {f.__name__ for f in template.KERNEL} | {"np", "njit", "SEQUENTIAL"}
    imports = sorted(n for n in used if n not in vars(points) and n not in own)
    bound = [*names, "U", "SEQUENTIAL"]
    jitted = [f"{p}_" for p in POINTS] + [f.__name__ for f in template.KERNEL[:-1]]
    entry = template.KERNEL[-1].__name__
    text = "\n".join([
        f'"""acokit walk kernel: {template.__name__}.{entry} composed with '
        f'{", ".join(_label(f) for f in names.values())} (generated; do not edit)."""',
        "",
        "import numpy as np",
        "from numba import njit",
        "",
        "from acokit.construction.compose import bindings",
        "from acokit.construction.points import BACKTRACK, KILL",
        f"from {template.__name__} import {', '.join(imports)}",
        "",
        '_b = bindings("__KEY__")',
        *[f'{n} = _b["{n}"]' for n in bound],
        "",
        "",
        "\n\n\n".join(composites),
        "",
        "",
        kernel_source,
        "",
        'if _b["COMPILE"]:',
        *[f'    {n} = njit(inline="always")({n})' for n in jitted],
        f"    {entry} = njit(cache=True, nogil=True)({entry})",
        "",
    ])  # fmt: skip
    return text, names


def _label(f: Callable) -> str:
    f = getattr(f, "py_func", f)
    return f"{f.__module__}.{f.__qualname__}"


def _plain(f: Callable) -> Callable:
    return getattr(f, "py_func", f)


def _compiled(f: Callable) -> Callable:
    return f if isinstance(f, CPUDispatcher) else njit(inline="always")(f)


def _digest(text: str, functions) -> str:
    """Hash of the composed text, of every step function's module source (helpers in the
    same module count), and of the versions that decide the compiled code."""
    h = hashlib.sha256(text.encode())
    h.update(f"{acokit.__version__} {numba.__version__} {sys.version}".encode())
    for f in functions:
        py = _plain(f)
        h.update(_label(py).encode())
        try:
            h.update(inspect.getsource(inspect.getmodule(py)).encode())
        except (OSError, TypeError):  # defined where no source file is (a REPL): its code
            h.update(py.__code__.co_code + repr(py.__code__.co_consts).encode())
    return h.hexdigest()[:20]


def _import(key: str, text: str) -> types.ModuleType:
    """Import the composed module from the cache folder, writing it there first if needed."""
    name = f"acokit_walk_{key}"
    if name in sys.modules:
        return sys.modules[name]
    path = _write(name, text)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache re-imports it by name when it loads
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def _write(name: str, text: str) -> Path:
    """The module's file; written once, atomically (a rewrite would make numba's cache
    stale, so a file that is already there is never touched)."""
    for folder in (cache_dir() / "kernels", Path(tempfile.gettempdir()) / f"acokit-{os.getuid()}"):
        path = folder / f"{name}.py"
        if path.exists():
            return path
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
            with os.fdopen(fd, "w") as out:
                out.write(text)
            try:
                os.link(tmp, path)  # fails if another process wrote it first: keep theirs
            except FileExistsError:
                pass
            finally:
                os.unlink(tmp)
            return path
        except OSError:
            continue
    raise OSError("no writable folder for acokit's compiled kernels (set ACOKIT_CACHE_DIR)")


def _params(values: dict[str, float]) -> tuple:
    """``P``: a named tuple of floats (see acokit.construction.params)."""
    return params_class(tuple(values) or ("_",))(*(values.values() or (0.0,)))


def _ant_state(fields: tuple[str, ...], n_ants: int) -> np.recarray:
    return np.rec.array(np.zeros(n_ants, dtype=_dtype(fields or ("_",))))


_DTYPES: dict[tuple[str, ...], np.dtype] = {}


def _dtype(fields: tuple[str, ...]) -> np.dtype:
    found = _DTYPES.get(fields)
    if found is None:
        found = _DTYPES[fields] = np.dtype([(f, np.float64) for f in fields], align=True)
    return found


def walk(template: types.ModuleType, parts: list, n_ants: int, *args: Any) -> tuple[Any, dict]:
    """Run ``template``'s walk composed with ``parts`` (WalkParts, the rule's first) on
    ``args``; returns the kernel's outputs and each part's per-ant state by plugin name.

    Raises:
        PluginError: a step function broke its contract (a negative or non-finite weight, an
            illegal choice) or raised; the message names the plugin.
    """
    steps = [p.steps for p in parts]
    run = kernel(template, steps, python=any(s.python for s in steps))
    Ps = tuple(_params({k: float(v) for k, v in p.params.items()}) for p in parts)
    As = tuple(_ant_state(s.ant_fields, n_ants) for s in steps)
    try:
        out = run(*args, Ps, As)
    except AcokitError:
        raise
    except ValueError as exc:
        point, _, what = str(exc).partition(": ")
        if point in ("weight", "choose"):
            raise PluginError(f"construction rule '{parts[0].plugin}' {point} step: {what}") from None
        raise
    except Exception as exc:
        names = ", ".join(p.plugin for p in parts)
        raise PluginError(
            f"a walk step of {names} raised {type(exc).__name__}: {exc}"
        ) from exc
    return out, {p.plugin: A for p, A in zip(parts, As, strict=True) if p.steps.ant_fields}
