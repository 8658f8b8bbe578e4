"""Compose one walk kernel per combination of plugins' step functions, compiled once per machine.

A problem's kernel is plain Python written against the step points of
[`acokit.construction.points`][acokit.construction.points] (the grid's in `acokit.grid.walk`).
For a composition (the construction rule's [`Steps`][acokit.Steps] and those of any walk
extensions, in variant order), `kernel` writes one module: the kernel's source, preceded by
small functions that call each contributor's step function at each point. The module is named
by [`code_digest`][acokit.codecache.code_digest] of its text and of everything its step
functions and the kernel template execute (their helpers in other modules and packages
included) and lives in the cache folder ([`acokit.codecache`][acokit.codecache]), so numba's
own file cache finds the compiled kernel in every later process: a composition compiles once
per machine, and again after any edit that can change what it runs.

The same text, run as plain Python with the plain-Python step functions, is the prototyping
path (``python=True``): slow, but it needs no compiler and gives the same walks.
"""

from __future__ import annotations

import ast
import importlib.util
import inspect
import json
import linecache
import os
import sys
import tempfile
import textwrap
import threading
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher

from acokit import codecache
from acokit.construction import arrays, points
from acokit.construction import params as param_classes
from acokit.construction.arrays import ants, borrowed
from acokit.construction.params import class_name
from acokit.construction.parts import POINTS, SHARED_POINTS, Steps
from acokit.construction.report import step_error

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

#: The field of the ``P`` of a part with no parameters (a named tuple needs one).
EMPTY = ("unused",)

_BINDINGS: dict[str, dict[str, Any]] = {}
_KERNELS: dict[tuple, Callable] = {}
# One composition at a time in a process: a module must be whole before another thread may
# import it (Dask workers are threads), and two threads must not compile the same kernel.
_LOCK = threading.RLock()


def bindings(key: str) -> dict[str, Any]:
    """The step functions a generated module binds (it calls this when imported)."""
    return _BINDINGS[key]


def kernel(
    template: types.ModuleType,
    parts: list[Steps],
    params: list[tuple[str, ...]],
    python: bool = False,
    plugins: tuple[str, ...] = (),
) -> Callable:
    """The walk kernel of ``template`` (the last function of its ``KERNEL``) composed with
    ``parts`` (the rule's first), whose ``P`` have the fields ``params``.

    The kernel takes the template's arguments but ``Ps`` and ``As``, plus one float64 array
    of every part's parameter values in order; it returns the template's outputs and each
    part's per-ant state. Compiled (numba, cached on disk) unless ``python``: then the same
    source runs as plain Python, each step function as plain Python (``py_func``).
    ``plugins`` names the contributors, for ``acokit cache list``.
    """
    key = (template.__name__, tuple(parts), tuple(params), python)  # Steps compare by value
    found = _KERNELS.get(key)
    if found is None:
        with _LOCK:
            found = _KERNELS.get(key)
            if found is None:
                found = _KERNELS[key] = _build(template, parts, params, python, plugins)
    return found


def _build(template, parts, params, python: bool, plugins: tuple[str, ...]) -> Callable:
    text, names = _source(template, parts, params)
    functions = {name: _plain(f) if python else _compiled(f) for name, f in names.items()}
    roots = [*names.values(), template, points, arrays, param_classes]
    digest = codecache.code_digest(roots, text)
    key = f"{template.__name__.replace('.', '_')}_{digest}" + ("_py" if python else "")
    _BINDINGS[key] = {
        **functions,
        "ants_": _recarray if python else ants,
        "borrowed": points.borrowed if python else borrowed,
        "U": int if python else np.uintp,
        "COMPILE": not python,
    }
    text = text.replace("__KEY__", key)
    name = f"acokit_walk_{key}"
    if python:  # run from memory, its lines registered so that a traceback shows them
        filename = f"<acokit walk {key}, plain Python>"
        linecache.cache[filename] = (len(text), None, text.splitlines(True), filename)
        namespace: dict[str, Any] = {"__name__": name}
        exec(compile(text, filename, "exec"), namespace)
        return namespace["entry"]
    module = _import(name, text)
    _record(name, template, names, plugins)
    return module.entry


def _source(
    template: types.ModuleType, parts: list[Steps], params: list[tuple[str, ...]]
) -> tuple[str, dict[str, Callable]]:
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
    entry = template.KERNEL[-1]
    kernel_source = "\n\n".join(textwrap.dedent(inspect.getsource(f)) for f in template.KERNEL[:-1])
    used = sorted({n for f in template.KERNEL for n in f.__code__.co_names} & set(vars(template)))
    own = {f.__name__ for f in template.KERNEL} | {"np", "njit", "SEQUENTIAL"}
    imports = sorted(n for n in used if n not in vars(points) and n not in own)
    bound = [*names, "ants_", "borrowed", "U"]
    # Everything that decides the compiled code is spelt out in the text, which names the
    # file: numba's cache keys a kernel on its source and argument types only, not on the
    # values of the globals it froze (two P layouts must not share a file).
    layout = [
        f"SEQUENTIAL = {bool(parts[0].sequential)}",
        *(f"_P{i} = params.{class_name(f or EMPTY)}" for i, f in enumerate(params)),
        *(f"_A{i} = np.dtype({[(f, 'f8') for f in (p.ant_fields or ('_',))]}, align=True)"
          for i, p in enumerate(parts)),
    ]  # fmt: skip
    jitted = [f"{p}_" for p in POINTS] + [f.__name__ for f in template.KERNEL[:-1]]
    text = "\n".join([
        f'"""acokit walk kernel: {template.__name__}.{entry.__name__} composed with '
        f'{", ".join(_label(f) for f in names.values())} (generated; do not edit)."""',
        "",
        "import numpy as np",
        "from numba import njit",
        "",
        "from acokit.construction import params",
        "from acokit.construction.compose import bindings",
        "from acokit.construction.points import BACKTRACK, DROPPED, KILL",
        f"from {template.__name__} import {', '.join(imports)}",
        "",
        '_b = bindings("__KEY__")',
        *[f'{n} = _b["{n}"]' for n in bound],
        *layout,
        "",
        "",
        "\n\n\n".join(composites),
        "",
        "",
        kernel_source,
        "",
        "",
        _entry_source(entry, params),
        "",
        'if _b["COMPILE"]:',
        *[f'    {n} = njit(inline="always")({n})' for n in jitted],
        "    entry = njit(cache=True, nogil=True)(entry)",
        "",
    ])  # fmt: skip
    return text, names


def _entry_source(entry: Callable, params: list[tuple[str, ...]]) -> str:
    """``entry``: the kernel's last function, renamed, taking its arguments but Ps and As plus
    all parameter values in one array (numba's dispatcher unboxes one array cheaply, a tuple
    of named tuples and record arrays dearly, on every call). It builds each P and A first and
    returns what the kernel returns and ``As``. The kernel itself is the compiled entry: a
    wrapper calling it would compile and optimise the whole kernel a second time, on every
    cold start."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(entry)))
    kernel = tree.body[0]
    if not isinstance(kernel, ast.FunctionDef):
        raise TypeError(f"a walk kernel must be a function: {entry!r}")
    ps, at = [], 0
    for i, fields in enumerate(params):
        n = max(len(fields), 1)
        ps.append(f"_P{i}({', '.join(f'values[{at + j}]' for j in range(n))})")
        at += n
    parts = range(len(params))
    prologue = ast.parse("\n".join([
        f"Ps = ({', '.join(ps)},)",
        f"As = ({', '.join(f'ants_(np.zeros(n_ants, dtype=_A{i}))' for i in parts)},)",
    ])).body  # fmt: skip
    for node in ast.walk(kernel):
        if isinstance(node, ast.Return):
            node.value = ast.Tuple([node.value or ast.Constant(None), ast.Name("As")], ast.Load())
    kernel.name = "entry"
    kernel.args.args = [a for a in kernel.args.args if a.arg not in ("Ps", "As")]
    kernel.args.args.append(ast.arg("values"))
    body = kernel.body
    docstring = body[:1] if body and isinstance(body[0], ast.Expr) else []
    kernel.body = [*docstring, *prologue, *body[len(docstring) :]]
    return ast.unparse(ast.fix_missing_locations(tree))


def _label(f: Callable) -> str:
    f = getattr(f, "py_func", f)
    return f"{f.__module__}.{f.__qualname__}"


def _plain(f: Callable) -> Callable:
    return getattr(f, "py_func", f)


def _compiled(f: Callable) -> Callable:
    return f if isinstance(f, CPUDispatcher) else njit(inline="always")(f)


def _import(name: str, text: str) -> types.ModuleType:
    """Import the composed module from the kernels folder, writing it there first if needed
    (under the lock: no other thread sees the module before it is whole)."""
    if name in sys.modules:
        return sys.modules[name]
    path = _write(name, text)
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # a .py path always has a source loader
        raise ImportError(f"cannot import the composed kernel {name} from {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache re-imports it by name when it loads
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def _write(name: str, text: str) -> Path:
    """The module's file, written once and atomically: processes writing the same module at
    once race to link it, and the first wins (their texts are the same). A file already there
    is never touched (a rewrite would make numba's copy look stale)."""
    folder = codecache.kernels_dir()
    path = folder / f"{name}.py"
    if not path.exists():
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as out:
                out.write(text)
            os.link(tmp, path)
        except FileExistsError:
            pass
        finally:
            os.unlink(tmp)
    return path


def _record(name: str, template: types.ModuleType, names: dict, plugins: tuple[str, ...]) -> None:
    """Note the composition beside its module, for ``acokit cache list``; the note's time is
    the kernel's last use."""
    note = codecache.kernels_dir() / f"{name}.json"
    try:
        if note.exists():
            os.utime(note)
            return
        about = {"template": template.__name__, "plugins": list(plugins),
                 "steps": sorted({_label(f) for f in names.values()})}  # fmt: skip
        fd, tmp = tempfile.mkstemp(dir=note.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as out:
            json.dump(about, out)
        os.replace(tmp, note)
    except OSError:  # only the listing misses it
        pass


def _recarray(state: np.ndarray) -> np.recarray:
    return state.view(np.recarray)  # A[k].alpha in plain Python too


def walk(template: types.ModuleType, parts: list, n_ants: int, *args: Any) -> tuple[Any, dict]:
    """Run ``template``'s walk composed with ``parts`` (WalkParts, the rule's first) on
    ``args``; returns the kernel's outputs and each part's per-ant state by plugin name.

    Raises:
        PluginError: a step function broke its contract (a negative or non-finite weight, an
            illegal choice), raised, or does not compile; one line naming the plugin, its
            file and line (the original error is the cause).
    """
    steps = [p.steps for p in parts]
    fields = [tuple(p.params) for p in parts]
    values = np.array([v for p in parts for v in (p.params.values() or (0.0,))], dtype=np.float64)
    try:  # numba compiles at the first call: a step that does not compile fails here too
        run = kernel(template, steps, fields, python=any(s.python for s in steps),
                     plugins=tuple(p.plugin for p in parts))  # fmt: skip
        out, As = run(*args, values)
    except Exception as exc:
        error = step_error(exc, parts, template)
        if error is exc:
            raise
        raise error from exc
    return out, {
        p.plugin: A.view(np.recarray) for p, A in zip(parts, As, strict=True) if p.steps.ant_fields
    }
