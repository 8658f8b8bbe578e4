"""Shared fixtures: the small data files the tests read, bundled in ``tests/data``.

``tests/data`` is a copy of the parts of ``../shared/data`` the tests use (see its README for
sources and licences), so a fresh clone runs every test; ``../shared/data`` stays for the
benchmarks. The fixture keeps its old name, ``shared_data``, so that tests written against the
shared folder read the bundled copy unchanged.
"""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    assert DATA.is_dir(), f"bundled test data missing: {DATA}"
    return DATA
