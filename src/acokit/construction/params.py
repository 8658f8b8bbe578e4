"""The classes of the ``P`` a step function receives: one named tuple of floats per set of
parameter names, created on demand (and so found again by name when numba loads a kernel
from its cache in a new process).

A named tuple, not a numpy record: numba passes it by value, so a parameter read inside the
walk's loop is a loop-invariant value, and a branch on it (``if P.xi > 0.0``) is hoisted out
of the loop. Read through a record's pointer, the same branch stays inside the loop.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

_PREFIX = "P_"


def class_name(fields: tuple[str, ...]) -> str:
    """An unambiguous name for the fields: ``P_5alpha_2q0``."""
    return _PREFIX + "_".join(f"{len(f)}{f}" for f in fields)


def _fields(name: str) -> tuple[str, ...]:
    rest, fields = name[len(_PREFIX) :], []
    while rest:
        digits = len(rest) - len(rest.lstrip("0123456789"))
        size = int(rest[:digits])
        fields.append(rest[digits : digits + size])
        rest = rest[digits + size + 1 :]
    return tuple(fields)


def __getattr__(name: str) -> Any:
    if not name.startswith(_PREFIX):
        raise AttributeError(name)
    cls = namedtuple(name, _fields(name))  # type: ignore[misc]  # its name is made at run time
    cls.__module__ = __name__
    globals()[name] = cls
    return cls
