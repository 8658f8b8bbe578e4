"""Shared fixtures: the small data files the tests read, bundled in ``tests/data``.

``tests/data`` is a copy of the parts of ``../shared/data`` the tests use (see its README for
sources and licences), so a fresh clone runs every test; ``../shared/data`` stays for the
benchmarks. The fixture keeps its old name, ``shared_data``, so that tests written against the
shared folder read the bundled copy unchanged.
"""

from pathlib import Path

import pytest

#: acokit's pytest plugin is opt-in (no pytest11 entry point: pytest in an environment with acokit
#: installed does not import it). Loaded here so that pytest rewrites the asserts of
#: PluginConformance, which every built-in plugin's tests subclass: a failing check shows its
#: values, not a bare AssertionError.
pytest_plugins = ["acokit.testing"]

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    assert DATA.is_dir(), f"bundled test data missing: {DATA}"
    return DATA
