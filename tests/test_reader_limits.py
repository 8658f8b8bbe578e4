"""Limits on every reader and every count (issue 24, cases 6, 7, 8 and 11): a FIFO, a device
node, a huge or deeply nested file, a count past its bound, a plugin that raises or exits, and
the smaller reader mistakes all end in one line naming the limit or the rule, never a hang, a
traceback or silently wrong output."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from cli_runner import run_cli

import acokit
from acokit import limits
from acokit.cli.plot import read_runs
from acokit.errors import AcokitError, MapError
from acokit.experiments import ExperimentSpec
from acokit.grid import read_map, read_scenarios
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
    ("runs csv", "r.csv", read_runs),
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


# --------------------------------------------------------------------- 7. time and counts


def open_map(path: Path, side: int) -> Path:
    path.write_text("\n".join("." * side for _ in range(side)) + "\n")
    return path


def test_a_colony_too_large_for_memory_is_one_line_before_anything_runs(monkeypatch, capsys,
                                                                        tmp_path):  # fmt: skip
    grid = open_map(tmp_path / "m.map", 64)
    t0 = time.monotonic()
    code, _, err = run_cli(monkeypatch, capsys, "solve", grid, "--start", "0,0", "--goal", "63,63",
                           "--ants", 500000, "--iterations", 1, "--time-limit", 1)  # fmt: skip
    one_line_error(code, err, "MAX_ANT_CELLS", "500000 x 4096")
    assert time.monotonic() - t0 < 10


def test_the_untimed_warm_up_runs_a_small_colony_not_the_whole_one(monkeypatch):
    """The warm-up used to run one iteration with every ant, outside the time limit."""
    from acokit import colony

    built = []
    real = colony.Colony.build.__func__

    def spy(cls, problem, variant, ants, *args, **kwargs):
        built.append(ants)
        return real(cls, problem, variant, ants, *args, **kwargs)

    monkeypatch.setattr(colony, "_WARM", set())
    monkeypatch.setattr(colony.Colony, "build", classmethod(spy))
    free = np.ones((8, 8), dtype=bool)
    r = acokit.solve(~free, (0, 0), (7, 7), ants=500, iterations=1, time_limit=5)
    assert built == [500, colony.WARM_UP_ANTS] and r.iterations_run == 1


def test_astar_does_not_copy_the_whole_neighbour_table(tmp_path):
    """The reference A* turned the (cells, 8) table into Python lists: 10 GB on 4096x4096."""
    import tracemalloc

    from acokit.grid import Grid, GridProblem, astar

    side = 512
    problem = GridProblem(Grid(np.ones((side, side), dtype=bool)), (0, 0), (side - 1, side - 1))
    tracemalloc.start()
    try:
        length, route = astar(problem)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert route is not None and len(route) == side
    assert length == pytest.approx((side - 1) * 2**0.5)
    assert peak < 8 * side * side  # the lists took 50 bytes a cell and more; rows read: ~0


SPEC = ('name = "big"\nvariants = ["as"]\ndatasets = [{{ name = "d", path = "10x10", '
        'limit = 1{inst} }}]\nbudgets = ["5-3"]\n{reps}\n')  # fmt: skip


@pytest.mark.parametrize(("inst", "reps", "limit"), [
    ("", "repetitions = 1000000000", "MAX_REPETITIONS = 10000"),
    (", instances = 1000000000", "", "MAX_INSTANCES_PER_MAP = 100000"),
])  # fmt: skip
def test_counts_past_their_limit_are_one_line(monkeypatch, capsys, tmp_path, inst, reps, limit):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.format(inst=inst, reps=reps))
    monkeypatch.chdir(tmp_path)
    t0 = time.monotonic()
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "run", spec)
    one_line_error(code, err, limit, "1000000000")
    assert time.monotonic() - t0 < 20 and not list(tmp_path.glob("*.sqlite"))


@pytest.mark.parametrize("key", ["train_repetitions", "test_repetitions"])
def test_tune_repetitions_past_the_limit_are_one_line(tmp_path, key):
    spec = tmp_path / "t.toml"
    spec.write_text(f'base = "as"\ntrain = ["10x10"]\nbudget = "5-3"\ntrials = 2\n'
                    f"{key} = 1000000000\n")  # fmt: skip
    refused(TuneSpec.from_toml, spec, key, "MAX_REPETITIONS")


# --------------------------------------------------------------------- 8. tracebacks


@pytest.mark.parametrize("value", ["9223372036854775808", "99999999999999999999999"])
def test_max_steps_above_int64_is_one_line(monkeypatch, capsys, tmp_path, value):
    grid = open_map(tmp_path / "m.map", 4)
    code, _, err = run_cli(monkeypatch, capsys, "solve", grid, "--start", "0,0", "--goal", "3,3",
                           "--param", f"max_steps={value}")  # fmt: skip
    one_line_error(code, err, "'max_steps'", "MAX_INT")
    assert len(err) < 300


BAD_PLUGINS = {
    "raises": "import acokit\n@acokit.hookimpl\ndef acokit_register(registry):\n"
              "    raise RuntimeError('boom')\n",
    "exits-in-register": "import acokit, sys\n@acokit.hookimpl\n"
                         "def acokit_register(registry):\n    sys.exit(0)\n",
    "exits-at-import": "import sys\nsys.exit(0)\n",
}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(BAD_PLUGINS))
def test_a_plugin_that_raises_or_exits_is_refused_and_other_commands_work(tmp_path, kind):
    """A real installed distribution (a .dist-info with an ``acokit`` entry point on the
    subprocess's path), whose ``acokit_register`` raises, or which calls ``sys.exit(0)``."""
    site = tmp_path / "site"
    info = site / "badplugin-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: badplugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[acokit]\nbad = badplugin_mod\n")
    (site / "badplugin_mod.py").write_text(BAD_PLUGINS[kind])
    grid = open_map(tmp_path / "m.map", 4)
    env = {**os.environ, "PYTHONPATH": str(site)}
    for args, out in (
        (["variants"], "pfaco"),
        (["solve", str(grid), "--start", "0,0", "--goal", "3,3"], "length"),
    ):
        done = subprocess.run([sys.executable, "-m", "acokit", *args], capture_output=True,
                              text=True, env=env, timeout=120)  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert out in done.stdout
        warnings = [line for line in done.stderr.splitlines() if "badplugin" in line]
        assert len(warnings) == 1 and warnings[0].startswith("acokit: warning: "), done.stderr
        assert "Traceback" not in done.stderr


# --------------------------------------------------------------------- 11. smaller reader cases


@pytest.mark.parametrize("fmt", ["FULL_MATRIX", "UPPER_ROW", "LOWER_DIAG_ROW", "UPPER_DIAG_ROW"])
def test_an_explicit_tsplib_file_is_refused_with_an_accurate_message(monkeypatch, capsys,
                                                                     tmp_path, fmt):  # fmt: skip
    path = tmp_path / "ex4.tsp"
    path.write_text(
        f"NAME : ex4\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        f"EDGE_WEIGHT_FORMAT : {fmt}\nEDGE_WEIGHT_SECTION\n1 2 3\n4 5\n6\nEOF\n"
    )
    code, _, err = run_cli(monkeypatch, capsys, "solve", path)
    one_line_error(code, err, "EXPLICIT", fmt, "not supported", "EUC_2D")


def test_a_byte_order_mark_is_accepted_in_tsp_and_toml_files(tmp_path):
    bom = b"\xef\xbb\xbf"
    (tmp_path / "t.tsp").write_bytes(bom + TSP.encode())
    assert read_tsp(tmp_path / "t.tsp").name == "t"
    (tmp_path / "v.toml").write_bytes(bom + b'base = "as"\n')
    assert (
        Variant.from_toml(tmp_path / "v.toml").plugins
        == Variant.from_toml(_write(tmp_path / "plain.toml", 'base = "as"\n')).plugins
    )


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def dataset(root: Path, scen_lines: list[str], rows=("....", ".@@.", "....")) -> Path:
    (root / "maps").mkdir(parents=True, exist_ok=True)
    (root / "scen").mkdir(exist_ok=True)
    (root / "maps" / "m.map").write_text(
        f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n"
    )
    (root / "scen" / "m.scen").write_text("version 1\n" + "".join(f"{s}\n" for s in scen_lines))
    return root


GOOD = "0\tm.map\t4\t3\t0\t0\t3\t2\t3.82842712"


@pytest.mark.parametrize(("line", "needle"), [
    ("0\tm.map\t4\t3\t1\t1\t3\t2\t3.8", "start (1, 1) is on an obstacle"),
    ("0\tm.map\t9\t9\t0\t0\t3\t2\t3.8", "is 4x3, the scenario says 9x9"),
    ("0\tm.map\t4\t3\t0\t0\t3\t2", "has 8 fields"),
])  # fmt: skip
def test_a_spec_refused_for_a_scenario_creates_no_store_and_the_fixed_spec_runs(
        monkeypatch, capsys, tmp_path, line, needle):  # fmt: skip
    data = dataset(tmp_path / "d", [GOOD, line])
    spec = _write(tmp_path / "s.toml", f'name = "s"\nvariants = ["as"]\ndatasets = '
                  f'[{{ name = "d", path = "{data}" }}]\nbudgets = ["3-2"]\n')  # fmt: skip
    monkeypatch.chdir(tmp_path)
    store = tmp_path / "s.sqlite"
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "run", spec, "--store", store)
    one_line_error(code, err, needle)
    assert not store.exists()
    dataset(data, [GOOD])
    code, out, err = run_cli(monkeypatch, capsys, "experiment", "run", spec, "--store", store)
    assert code == 0, err
    assert store.exists()


def test_an_empty_scenario_file_is_one_line(tmp_path):
    for text in ("version 1\n", "version 1\n\n\n"):
        refused(read_scenarios, _write(tmp_path / "e.scen", text), "no scenario lines")


@pytest.mark.parametrize("value", ["0", "-5", "0.0"])
def test_an_optimum_of_zero_or_below_in_best_solutions_is_one_line(monkeypatch, capsys,
                                                                   tmp_path, value):  # fmt: skip
    _write(tmp_path / "t.tsp", TSP)
    _write(tmp_path / "bestSolutions.txt", f"t : {value}\n")
    code, out, err = run_cli(monkeypatch, capsys, "solve", tmp_path / "t.tsp", "--iterations", 2)
    one_line_error(code, err, "optimum of t must be a finite number > 0", value)
    assert "inf" not in out


def test_zero_ants_with_an_unreachable_goal_is_the_ants_error(monkeypatch, capsys, tmp_path):
    grid = _write(tmp_path / "m.map", "....\n@@@@\n....\n")
    code, _, err = run_cli(monkeypatch, capsys, "solve", grid, "--start", "0,0", "--goal", "0,2",
                           "--ants", 0)  # fmt: skip
    one_line_error(code, err, "'ants' must be a whole number >= 1: 0")


@pytest.mark.parametrize("label", ["a\\nb", "a\\rb", "x\\u0000", "tab\\tbed"])
def test_a_variant_label_with_a_control_character_is_refused(tmp_path, label):
    spec = _write(tmp_path / "s.toml", f'variants = [{{ name = "{label}", base = "as" }}]\n'
                  'datasets = ["10x10"]\nbudgets = ["3-2"]\n')  # fmt: skip
    refused(ExperimentSpec.from_toml, spec, "control characters")


def test_a_pipe_in_a_label_stays_in_its_markdown_cell(monkeypatch, capsys, tmp_path):
    spec = _write(tmp_path / "s.toml", 'name = "p"\nvariants = [{ name = "a|b", base = "as" }, '
                  '"as"]\ndatasets = [{ name = "d|x", path = "10x10", limit = 1 }]\n'
                  'budgets = ["3-2"]\n')  # fmt: skip
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "run", spec, "--store", "p.sqlite")
    assert code == 0, err
    code, text, err = run_cli(monkeypatch, capsys, "experiment", "table", "p.sqlite")
    assert code == 0, err
    tables = [[line for line in block.splitlines() if line.startswith("|")]
              for block in text.split("\n\n")]  # fmt: skip
    tables = [t for t in tables if t]
    assert len(tables[0]) == 5, text  # header, rule, A*, two variants: no row injected
    for table in tables:  # each row as many cells as its header
        assert len({line.replace("\\|", "").count("|") for line in table}) == 1, text
    assert "a\\|b" in text and "d\\|x" in text


def test_a_truncated_image_header_is_one_line(tmp_path):
    """Found by the fuzz test: Pillow raises ValueError on a PPM/PGM header cut short."""
    path = tmp_path / "i.pgm"
    for data in (b"P1", b"P5\n3", b"P5\n3 2\n"):
        path.write_bytes(data)
        refused(read_map, path, "cannot be read")
