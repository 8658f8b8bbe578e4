"""One error path for walk steps: whatever goes wrong in a plugin's step, compiled or plain
Python, becomes one `PluginError` line naming the plugin, its file and line, and what was
wrong (the original error stays chained as the cause, for ``acokit --debug``)."""

from __future__ import annotations

import ast
import functools
import inspect
import os
import re
import textwrap
import traceback
import types
from collections.abc import Callable, Sequence
from typing import Any

from numba.core.errors import NumbaError

from acokit.construction.parts import POINTS, WalkPart
from acokit.errors import AcokitError, PluginError

_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_FILE_LINE = re.compile(r'File "([^"]+)", line (\d+)')
#: The kernel's own contract checks, by the message's first word: the point they check.
_CONTRACTS = ("weight", "choose")


def step_error(
    exc: BaseException, parts: Sequence[WalkPart], template: types.ModuleType | None = None
) -> BaseException:
    """The one-line error for ``exc``, raised while composing, compiling or running the walk
    of ``parts`` (the construction rule first) over the kernel ``template``; ``exc`` itself
    when it is not a plugin's (an acokit error, or the kernel's own check of its inputs)."""
    if isinstance(exc, AcokitError):
        return exc
    steps = _step_functions(parts)
    if isinstance(exc, NumbaError):
        return _compile_error(exc, steps)
    message = f"{type(exc).__name__}: {_one_line(str(exc))}"
    point, _, what = str(exc).partition(": ")
    if point in _CONTRACTS and isinstance(exc, ValueError):
        f = getattr(parts[0].steps, point)
        return PluginError(f"construction rule '{parts[0].plugin}' {point} step"
                           f"{_where(f)}: {_one_line(what)}")  # fmt: skip
    own = _source_file(template) if template is not None else None
    if own and any(n == type(exc).__name__ and m == str(exc) for n, (_, m) in _raises(own)):
        return exc  # the kernel refusing its inputs: the caller's mistake, not a plugin's
    frame = _step_frame(exc, steps)
    if frame is not None:
        plugin, f, path, line = frame
        return PluginError(f"plugin '{plugin}' walk step {f.__name__} ({_show(path)}:{line}) "
                           f"raised {message}")  # fmt: skip
    found = _raising(exc, steps)
    if found is not None:
        plugin, f, path, line = found
        return PluginError(f"plugin '{plugin}' walk step {f.__name__} ({_show(path)}:{line}) "
                           f"raised {message}")  # fmt: skip
    names = ", ".join(dict.fromkeys(p.plugin for p in parts))
    return PluginError(f"a walk step of {names} raised {message}")


def _step_functions(parts: Sequence[WalkPart]) -> list[tuple[str, Callable]]:
    """(plugin, plain function) of every step of the composition, in variant order."""
    out = []
    for part in parts:
        for point in POINTS:
            f = getattr(part.steps, point)
            if f is not None:
                out.append((part.plugin, getattr(f, "py_func", f)))
    return out


def _compile_error(exc: NumbaError, steps: list[tuple[str, Callable]]) -> PluginError:
    """numba could not compile a step: its first message line, at the innermost place in a
    plugin's own file that numba names."""
    text = _ANSI.sub("", str(exc))
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    skip = ("Failed in ", "During:", "File ", "- Resolution failure")
    at = next((i for i, ln in enumerate(lines) if not ln.startswith(skip)), 0)
    what = " ".join(lines[at : at + 2] if lines and lines[at].endswith(":") else lines[at : at + 1])
    by_file = _by_file(steps)
    places = [(os.path.realpath(p), int(n)) for p, n in _FILE_LINE.findall(text)]
    for path, line in reversed(places):
        if path in by_file:
            plugin, f = by_file[path]
            return PluginError(f"plugin '{plugin}' walk step ({_show(path)}:{line}) does not "
                               f"compile: {_one_line(what)}")  # fmt: skip
    names = ", ".join(dict.fromkeys(p for p, _ in steps))
    place = f" at {_show(places[-1][0])}:{places[-1][1]}" if places else ""
    return PluginError(f"a walk step of {names} does not compile{place}: {_one_line(what)}")


def _step_frame(exc: BaseException, steps: list[tuple[str, Callable]]):
    """On the plain-Python path: the innermost frame in the file of a step function."""
    files = _by_file(steps)
    for frame, line in reversed(list(traceback.walk_tb(exc.__traceback__))):
        path = os.path.realpath(frame.f_code.co_filename)
        if path in files:
            plugin, _ = files[path]
            f = next((g for p, g in steps if p == plugin and g.__code__ is frame.f_code),
                     files[path][1])  # fmt: skip
            return plugin, f, path, line
    return None


def _raising(exc: BaseException, steps: list[tuple[str, Callable]]):
    """Compiled code keeps no traceback: the step (or a helper in its module) whose source
    raises this exception type with this message, when exactly one place does."""
    found = []
    for plugin, f in steps:
        path = _source_file(f)
        for name, line in _raises(path) if path else ():
            if name == type(exc).__name__ and line[1] == str(exc):
                found.append((plugin, f, path, line[0]))
    return found[0] if len({(p, ln) for _, _, p, ln in found}) == 1 else None


@functools.cache
def _raises(path: str) -> tuple[tuple[str, tuple[int, str]], ...]:
    """(exception name, (line, message)) of each ``raise Name("constant")`` in a file."""
    try:
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read())
    except (OSError, SyntaxError, ValueError):
        return ()
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Raise):
            continue
        call = node.exc
        if isinstance(call, ast.Call) and isinstance(call.func, ast.Name):
            args = call.args
            text = args[0].value if args and isinstance(args[0], ast.Constant) else ""
            out.append((call.func.id, (node.lineno, str(text))))
    return tuple(out)


def _by_file(steps: list[tuple[str, Callable]]) -> dict[str, tuple[str, Callable]]:
    """Each source file's first (plugin, step function)."""
    by_file: dict[str, tuple[str, Callable]] = {}
    for plugin, f in steps:
        path = _source_file(f)
        if path:
            by_file.setdefault(path, (plugin, f))
    return by_file


def _source_file(f: Any) -> str | None:
    try:
        path = inspect.getsourcefile(f)
    except TypeError:
        return None
    return os.path.realpath(path) if path else None


def _where(f: Callable | None) -> str:
    if f is None:
        return ""
    f = getattr(f, "py_func", f)
    path = _source_file(f)
    if not isinstance(f, types.FunctionType) or not path:
        return ""
    return f" {f.__name__} ({_show(path)}:{f.__code__.co_firstlineno})"


def _show(path: str) -> str:
    """A path relative to the working folder when it is inside it."""
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def _one_line(text: Any) -> str:
    line = " ".join(str(text).split())
    return textwrap.shorten(line, 300, placeholder=" ...") if len(line) > 300 else line
