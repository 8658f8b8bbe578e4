"""The walk's ``ctx`` as each problem declares it, and the fields a step function reads.

A problem's walk kernel hands every step function one named tuple, its walk context. The
problem declares it once: each field of the named tuple is annotated with its type, an
[`Array`][acokit.construction.context.Array] (dtype and shape) or a
[`Scalar`][acokit.construction.context.Scalar], and the problem class exposes it as
``walk_context`` (a [`WalkContext`][acokit.construction.context.WalkContext], which adds a
short name such as ``"grid walk"``).

When a variant is composed the engine reads, from each step function's source, which fields
it reads ([`reads`][acokit.construction.context.reads]), and refuses in one line a part that
reads a field the problem's context does not have. Without the check the same mistake
surfaced as numba's typing error from inside the compiler, after seconds of compiling.
"""

from __future__ import annotations

import ast
import builtins
import functools
import inspect
import linecache
import textwrap
import typing
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import attrs


@attrs.frozen
class Array:
    """An array field of a walk context: its numpy dtype name and its shape, one symbol or
    number per axis (``N`` nodes, ``S`` slots per node, ``M`` ants, ``L`` the route capacity;
    an expression such as ``"N + 2 * pad"`` names other fields)."""

    dtype: str
    shape: tuple[str | int, ...] = attrs.field(converter=tuple)

    def __str__(self) -> str:
        axes = ", ".join(map(str, self.shape)) + ("," if len(self.shape) == 1 else "")
        return f"({axes}) {self.dtype}"


@attrs.frozen
class Scalar:
    """A number field of a walk context (the compiled kernel sees it as ``dtype``)."""

    dtype: str

    def __str__(self) -> str:
        return self.dtype


@attrs.frozen(eq=False)
class WalkContext:
    """What a problem's walk kernel offers its step functions as ``ctx``.

    Attributes:
        name: a short name for messages (``"grid walk"``, ``"tsp walk"``).
        type: the named tuple class the kernel builds.
        fields: each field's declared type, in the tuple's order.
    """

    name: str
    type: builtins.type
    fields: Mapping[str, Array | Scalar]

    @classmethod
    def declared(cls, name: str, tuple_type: Any) -> WalkContext:
        """The context a named tuple declares: every field annotated
        ``Annotated[..., Array(...)]`` or ``Annotated[..., Scalar(...)]``.

        Args:
            name: a short name for messages (``"grid walk"``).
            tuple_type: the named tuple class.

        Returns:
            The context, with a field type per field.

        Raises:
            TypeError: a field has no such annotation (a declaration bug, found at import).
        """
        hints = typing.get_type_hints(tuple_type, include_extras=True)
        fields: dict[str, Array | Scalar] = {}
        for field in tuple_type._fields:
            found = [m for m in getattr(hints.get(field), "__metadata__", ())
                     if isinstance(m, Array | Scalar)]  # fmt: skip
            if len(found) != 1:
                raise TypeError(f"{tuple_type.__name__}.{field} is not annotated with one "
                                "acokit Array or Scalar")  # fmt: skip
            fields[field] = found[0]
        return cls(name, tuple_type, MappingProxyType(fields))

    def __str__(self) -> str:
        return self.name


def reads(function: Callable) -> frozenset[str]:
    """The ``ctx`` fields a step function reads, found statically from its source.

    Counted: attribute accesses on its first parameter, or on a name bound to it
    (``c = ctx``), and ``getattr(ctx, "name")``; and, recursively, what a function it passes
    ``ctx`` to reads through the matching parameter, when its globals (or closure) name
    that function (a numba function: its ``py_func``). Nothing is counted for what cannot be
    resolved (a function without readable source, a callee that is no Python function):
    the check then lets it through and the compiler still refuses what is missing. Cached
    per function.

    Args:
        function: a step function (plain or numba-compiled).

    Returns:
        The field names.
    """
    return _reads(_python(function), 0, ())[0]


_CACHE: dict[tuple[Callable, int | str], frozenset[str]] = {}


def _python(f: Any) -> Any:
    return getattr(f, "py_func", f)


def _reads(py: Any, which: int | str, active: tuple) -> tuple[frozenset[str], bool]:
    """``(fields, complete)`` read through parameter ``which`` (position or name) of ``py``;
    not complete when a recursive call was cut short (then not cached, but at the top)."""
    key = (py, which)
    found = _CACHE.get(key)
    if found is not None:
        return found, True
    if key in active:  # recursion: its reads are being counted further up
        return frozenset(), False
    fields, complete = _scan(py, which, (*active, key))
    if complete or not active:
        _CACHE[key] = fields
    return fields, complete


def _scan(py: Any, which: int | str, active: tuple) -> tuple[frozenset[str], bool]:
    syntax = _syntax(py)
    if syntax is None:
        return frozenset(), True
    if isinstance(which, int):
        if which >= len(syntax.params):
            return frozenset(), True
        which = syntax.params[which]
    elif which not in syntax.params and which not in syntax.keywords:
        return frozenset(), True
    names = _aliases(syntax.bindings, which)
    fields = {attr for base, attr in syntax.attributes if base in names}
    complete = True
    for call in syntax.calls:
        passed: list[int | str] = []
        for i, a in enumerate(call.args):
            if isinstance(a, ast.Starred):
                break  # positions unknown from here on
            if _is(a, names):
                passed.append(i)
        passed += [kw.arg for kw in call.keywords if kw.arg and _is(kw.value, names)]
        if not passed:
            continue
        callee = _resolve(call.func, py)
        if callee is getattr:
            text = call.args[1] if len(call.args) > 1 else None
            if isinstance(text, ast.Constant) and isinstance(text.value, str):
                fields.add(text.value)
            continue
        if not inspect.isfunction(callee):
            continue  # a builtin, a class, a numba intrinsic: nothing known to read
        for at in passed:
            more, done = _reads(callee, at, active)
            fields |= more
            complete &= done
    return frozenset(fields), complete


def _is(value: ast.AST, names: set[str]) -> bool:
    return isinstance(value, ast.Name) and value.id in names


class _Syntax(typing.NamedTuple):
    """What `_scan` needs of a function's syntax tree, gathered in one walk."""

    params: list[str]  # positional, in order
    keywords: list[str]  # keyword-only
    attributes: list[tuple[str, str]]  # (name, attribute) of every name.attribute
    calls: list[ast.Call]
    bindings: list[tuple[str, str]]  # (target, value) of every assignment name = name


@functools.lru_cache(maxsize=512)
def _syntax(py: Any) -> _Syntax | None:
    """The parts of ``py``'s definition `_scan` reads; None where its source cannot be read."""
    if not inspect.isfunction(py):
        return None
    code = py.__code__
    # Its lines from linecache, up to the last line its code (nested code included) spans:
    # inspect.getsource maps every loaded module to its file on its first call and tokenizes
    # the function, most of the first check's milliseconds.
    lines = linecache.getlines(code.co_filename, py.__globals__)
    if not lines:
        return None
    try:
        text = "".join(lines[code.co_firstlineno - 1 : _last_line(code)])
        tree = ast.parse(textwrap.dedent(text))
    except SyntaxError:  # a lambda inside a longer expression, say
        return None
    nodes = list(ast.walk(tree))
    found = next((n for n in nodes if isinstance(n, _FUNCTION_NODES) and _defines(n, py.__name__)),
                 None)  # fmt: skip
    if found is None:
        return None
    if found is not tree.body[0]:
        nodes = list(ast.walk(found))
    args = found.args
    syntax = _Syntax([a.arg for a in (*args.posonlyargs, *args.args)],
                     [a.arg for a in args.kwonlyargs], [], [], [])  # fmt: skip
    for n in nodes:
        if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name):
            if not n.attr.startswith("_"):  # _replace, _fields: the tuple's own, no field
                syntax.attributes.append((n.value.id, n.attr))
        elif isinstance(n, ast.Call):
            syntax.calls.append(n)
        elif isinstance(n, ast.Assign):
            for target in n.targets:
                syntax.bindings.extend(_pairs(target, n.value))
        elif isinstance(n, ast.AnnAssign | ast.NamedExpr) and n.value is not None:
            syntax.bindings.extend(_pairs(n.target, n.value))
    return syntax


_FUNCTION_NODES = (ast.Lambda, ast.FunctionDef, ast.AsyncFunctionDef)


def _defines(node: ast.AST, name: str) -> bool:
    if isinstance(node, ast.Lambda):
        return name == "<lambda>"
    return isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name == name


def _last_line(code: Any) -> int:
    ends = [end for _, end, _, _ in code.co_positions() if end is not None]
    ends += [_last_line(c) for c in code.co_consts if hasattr(c, "co_positions")]
    return max(ends, default=code.co_firstlineno)


def _aliases(bindings: list[tuple[str, str]], name: str) -> set[str]:
    """``name`` and every local name bound to it (``c = ctx``, ``a, c = x, ctx``, walrus)."""
    names = {name}
    grown = True
    while grown:
        grown = False
        for target, value in bindings:
            if value in names and target not in names:
                names.add(target)
                grown = True
    return names


def _pairs(target: ast.AST, value: ast.AST) -> list[tuple[str, str]]:
    """The (name, name) bindings of an assignment ``target = value``."""
    if isinstance(target, ast.Tuple | ast.List) and isinstance(value, ast.Tuple | ast.List):
        if len(target.elts) == len(value.elts):
            return [p for t, v in zip(target.elts, value.elts, strict=True) for p in _pairs(t, v)]
        return []
    if isinstance(target, ast.Name) and isinstance(value, ast.Name):
        return [(target.id, value.id)]
    return []


def _resolve(func: ast.AST, py: Any) -> Any:
    """The object a call's function expression names in ``py``'s closure, globals or
    builtins (``helper``, ``module.helper``), the callee's ``py_func`` for a numba function;
    None when it cannot be told."""
    chain: list[str] = []
    while isinstance(func, ast.Attribute):
        chain.append(func.attr)
        func = func.value
    if not isinstance(func, ast.Name):
        return None
    closure = dict(zip(py.__code__.co_freevars, py.__closure__ or (), strict=True))
    try:
        if func.id in closure:
            obj = closure[func.id].cell_contents
        elif func.id in py.__globals__:
            obj = py.__globals__[func.id]
        else:
            obj = getattr(builtins, func.id)
        for attr in reversed(chain):
            obj = getattr(obj, attr)
    except Exception:  # an empty cell, a missing name, an attribute that raises
        return None
    return _python(obj)


def lacking(steps: Any, context: WalkContext) -> tuple[str, ...]:
    """The fields that the step functions of ``steps`` read and ``context`` does not offer,
    sorted. A composition whose values change every iteration (``ihmaco-transition``'s q0) is
    checked every iteration, with the same ``Steps``: found again by identity first, which is
    cheaper than hashing the ``Steps`` for a cache by value."""
    key = (id(steps), id(context))
    hit = _LACKING.get(key)
    if hit is not None and hit[0] is steps and hit[1] is context:
        return hit[2]
    found = _lacking(steps, context)
    if len(_LACKING) >= 256:  # a plugin that builds new Steps every iteration: stay small
        _LACKING.clear()
    _LACKING[key] = (steps, context, found)  # holding both keeps their ids unique
    return found


_LACKING: dict[tuple[int, int], tuple[Any, WalkContext, tuple[str, ...]]] = {}


@functools.lru_cache(maxsize=1024)
def _lacking(steps: Any, context: WalkContext) -> tuple[str, ...]:
    read: set[str] = set()
    for function in steps.supplied().values():
        read |= reads(function)
    return tuple(sorted(read - context.fields.keys()))
