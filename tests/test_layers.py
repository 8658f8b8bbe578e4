"""The layers' contracts: the protocol the hooks see of a colony is the colony's own fields, and
`acokit.solve` names one thing, the function."""

from __future__ import annotations

import importlib
import inspect

import attrs
import pytest

import acokit
from acokit.problem import ColonyView


def test_the_colony_view_lists_exactly_the_public_fields_of_the_colony():
    public = {f.name for f in attrs.fields(acokit.Colony) if not f.name.startswith("_")}
    assert set(inspect.get_annotations(ColonyView)) == public


def test_acokit_solve_is_the_function_and_no_module():
    assert inspect.isfunction(acokit.solve)
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("acokit.solve")
