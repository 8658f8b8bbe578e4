"""Limits on every reader and every count (issue 24, cases 6, 7, 8 and 11): a FIFO, a device
node, a huge or deeply nested file, a count past its bound, a plugin that raises or exits, and
the smaller reader mistakes all end in one line naming the limit or the rule, never a hang, a
traceback or silently wrong output."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from cli_runner import run_cli

import acokit
from acokit import limits
from acokit.errors import AcokitError, ConfigError, MapError
from acokit.experiments import ExperimentSpec
from acokit.grid import read_map, read_scenarios
from acokit.plotting import load_results
from acokit.tsp.solve import known_optimum
from acokit.tsp.tsplib import read_tour, read_tsp
from acokit.tune.spec import TuneSpec
from acokit.variant import Variant

pytestmark = pytest.mark.timeout(120)


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("acokit: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


def _best_solutions(path: Path):
    (path.parent / "t.tsp").write_text(TSP)
    return known_optimum(acokit.tsp.TSPProblem(path.parent / "t.tsp"))


TSP = ("NAME : t\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n"
       "1 0 0\n2 3 0\n3 3 4\n4 0 4\nEOF\n")  # fmt: skip
#: Every reader of a user's file: (name, the file's name, how acokit reads it).
READERS = [
    ("moving-ai map", "m.map", read_map),
    ("ascii map", "m.txt", read_map),
    ("ros yaml", "m.yaml", read_map),
    ("pgm image", "m.pgm", read_map),
    ("scenario", "s.scen", read_scenarios),
    ("tsplib", "t.tsp", read_tsp),
    ("tour", "t.opt.tour", read_tour),
    ("variant", "v.toml", Variant.from_toml),
    ("experiment spec", "e.toml", ExperimentSpec.from_toml),
    ("tune spec", "u.toml", TuneSpec.from_toml),
    ("runs csv", "r.csv", load_results),
]
IDS = [r[0] for r in READERS]
#: ... and the one read only when it is a regular file (the optimum beside a .tsp file).
ALL = [*READERS, ("bestSolutions", "bestSolutions.txt", _best_solutions)]


def refused(read, path: Path, *needles: str) -> str:
    t0 = time.monotonic()
    with pytest.raises(AcokitError) as info:
        read(path)
    assert time.monotonic() - t0 < 10
    message = str(info.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, message
    return message


# --------------------------------------------------------------------- 6. reader limits


@pytest.mark.timeout(30)
@pytest.mark.parametrize(("what", "name", "read"), READERS, ids=IDS)
def test_a_fifo_is_refused_without_blocking(tmp_path, what, name, read):
    path = tmp_path / name
    os.mkfifo(path)
    refused(read, path, "FIFO", "regular file", str(path))


@pytest.mark.timeout(30)
@pytest.mark.parametrize(("what", "name", "read"), READERS, ids=IDS)
def test_a_device_node_such_as_dev_zero_is_refused(tmp_path, what, name, read):
    if os.geteuid() != 0:
        pytest.skip("mknod of a character device needs root")
    path = tmp_path / name
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 5))  # the null device's twin: /dev/zero
    refused(read, path, "device", "regular file")


@pytest.mark.parametrize(("what", "name", "read"), ALL, ids=[r[0] for r in ALL])
def test_a_file_over_the_byte_limit_is_refused_before_it_is_read(tmp_path, what, name, read):
    path = tmp_path / name
    with open(path, "wb") as f:  # sparse: no disk space, nothing to read before the check
        f.truncate(limits.MAX_FILE_BYTES + 1)
    refused(read, path, "MAX_FILE_BYTES", str(limits.MAX_FILE_BYTES))


@pytest.mark.timeout(30)
def test_a_fifo_named_bestsolutions_is_not_read(tmp_path):
    os.mkfifo(tmp_path / "bestSolutions.txt")
    assert _best_solutions(tmp_path / "bestSolutions.txt") == (None, "")


def test_a_file_that_grows_past_the_limit_after_the_stat_is_cut_at_the_limit(tmp_path):
    """The read itself is bounded: a file claiming a small size (as /proc's claim 0) is read
    to one byte past the limit, then refused."""
    path = tmp_path / "m.map"
    path.write_bytes(b"." * 100)
    with pytest.raises(MapError, match="MAX_FILE_BYTES = 50"):
        limits.read_file(path, "map", MapError, limit=50)
    assert limits.read_file(path, "map", MapError, limit=100) == b"." * 100


DEEP = "[" * 600 + "]" * 600


@pytest.mark.parametrize(("name", "read"), [("v.toml", Variant.from_toml),
                                            ("e.toml", ExperimentSpec.from_toml),
                                            ("u.toml", TuneSpec.from_toml)])  # fmt: skip
@pytest.mark.parametrize("depth", [33, 600, 5000])
def test_toml_nested_deeper_than_the_limit_is_one_line(tmp_path, name, read, depth):
    path = tmp_path / name
    path.write_text(f'base = "pfaco"\nx = {"[" * depth}{"]" * depth}\n')
    refused(read, path, "MAX_TOML_DEPTH = 32", str(path))
    path.write_text('base = "pfaco"\nx = ' + "{a = " * depth + "1" + "}" * depth + "\n")
    refused(read, path, "MAX_TOML_DEPTH")


def test_a_deeply_nested_param_value_is_one_line(monkeypatch, capsys, tmp_path):
    grid = tmp_path / "m.map"
    grid.write_text("....\n....\n")
    code, _, err = run_cli(monkeypatch, capsys, "solve", grid, "--start", "0,0", "--goal", "3,1",
                           "--param", f"rho={DEEP}")  # fmt: skip
    one_line_error(code, err, "--param rho", "MAX_TOML_DEPTH")


def test_a_fifo_map_on_the_command_line_is_one_line(monkeypatch, capsys, tmp_path):
    os.mkfifo(tmp_path / "m.map")
    code, _, err = run_cli(monkeypatch, capsys, "solve", tmp_path / "m.map", "--start", "0,0",
                           "--goal", "1,1")  # fmt: skip
    one_line_error(code, err, "is a FIFO, not a regular file")


def test_every_limit_lives_in_the_limits_module():
    for name in ("MAX_FILE_BYTES", "MAX_TOML_DEPTH", "MAX_REPETITIONS", "MAX_INSTANCES_PER_MAP",
                 "MAX_WALK_BYTES", "MAX_ITERATIONS"):  # fmt: skip
        assert isinstance(getattr(limits, name), int)
