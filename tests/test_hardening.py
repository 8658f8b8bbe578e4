"""Inputs that used to break acokit, users' files it used to destroy, orphaned workers and
duplicated work (issue 13). Every bad input ends within seconds with one line and exit 2."""

import hashlib
import json
import math
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import pytest
from cli_runner import run_cli

import acokit
from acokit.errors import ConfigError, MapError
from acokit.experiments import ExperimentSpec, StoreError, run_experiment
from acokit.experiments.store import Store
from acokit.outputs import OutputError, check_output
from acokit.tsp import TSPProblem
from acokit.tsp.solve import solve_tsp
from acokit.tsp.tsplib import read_tsp

pytestmark = pytest.mark.timeout(120)
SQUARE = [(0, 0), (10, 0), (10, 10), (0, 10), (5, 5)]


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("acokit: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


def tsp_file(path: Path, coords, kind="EUC_2D") -> Path:
    lines = [f"NAME : {path.stem}", "TYPE : TSP", f"DIMENSION : {len(coords)}",
             f"EDGE_WEIGHT_TYPE : {kind}", "NODE_COORD_SECTION"]  # fmt: skip
    lines += [f"{i + 1} {x} {y}" for i, (x, y) in enumerate(coords)]
    path.write_text("\n".join([*lines, "EOF", ""]))
    return path


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# --------------------------------------------------------------------- 1. inputs that broke


@pytest.mark.timeout(60)
@pytest.mark.parametrize("variant", [None, "as", "acs-2opt"])
def test_overflowing_tsp_distances_are_one_line_not_a_hang(monkeypatch, capsys, tmp_path, variant):
    path = tsp_file(tmp_path / "big.tsp", [(1e300, 5), *SQUARE[1:]])
    more = ["--variant", variant] if variant else []
    code, _, err = run_cli(monkeypatch, capsys, "solve", path, "--iterations", "3", *more)
    one_line_error(code, err, "big.tsp", "too far apart", "2^53")
    with pytest.raises(MapError, match="too far apart"):
        TSPProblem.from_coords(np.array([(1e300, 5), *SQUARE[1:]], dtype=float))


def test_two_opt_refuses_distances_it_could_loop_on():
    problem = TSPProblem.from_coords(np.array(SQUARE, dtype=float))
    problem.dist[0, 3] = problem.dist[3, 0] = np.inf  # as a hand-made problem might hold
    with pytest.raises(ConfigError, match="two-opt needs finite distances"):
        solve_tsp(problem, variant="mmas-2opt", ants=3, iterations=2)


def test_large_but_exact_coordinates_give_the_hand_computed_tour(tmp_path):
    side = 1e12  # n x the diagonal stays below 2^53: every length is an exact whole number
    path = tsp_file(tmp_path / "wide.tsp", [(0, 0), (side, 0), (side, side), (0, side)])
    r = solve_tsp(path, variant="mmas-2opt", ants=4, iterations=3, seed=0)
    assert r.length == 4 * side
    assert sorted(r.path) == [1, 2, 3, 4]


def test_a_huge_iteration_count_is_one_line(monkeypatch, capsys):
    for n in ("99999999999999999999", "100000001", "0"):
        code, _, err = run_cli(monkeypatch, capsys, "solve", "examples/maps/grid20.map",
                               "--start", "0,0", "--goal", "19,19", "--iterations", n)  # fmt: skip
        one_line_error(code, err, "'iterations' must be a whole number in 1..100000000", n)
    with pytest.raises(ConfigError, match="more than 100000000 iterations"):
        acokit.experiments.Budget.parse("5-99999999999999999999")


def test_a_map_with_a_byte_order_mark_is_read(tmp_path):
    text = "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n...\r\n.@.\r\n"
    (tmp_path / "bom.map").write_bytes(b"\xef\xbb\xbf" + text.encode())
    (tmp_path / "rows.map").write_bytes(b"\xef\xbb\xbf...\n.@.\n")
    for name in ("bom.map", "rows.map"):
        grid = acokit.read_map(tmp_path / name)
        assert grid.free.tolist() == [[True, True, True], [True, False, True]]
    scen = b"\xef\xbb\xbfversion 1\n0\tbom.map\t3\t2\t0\t0\t2\t1\t2.41421356\n"
    (tmp_path / "s.scen").write_bytes(scen)
    assert acokit.read_scenarios(tmp_path / "s.scen")[0].goal == (2, 1)
    (tmp_path / "latin1.map").write_bytes(b"..\xe9\n...\n")
    with pytest.raises(MapError, match="not UTF-8 text"):
        acokit.read_map(tmp_path / "latin1.map")


def test_geo_coordinates_outside_their_ranges_are_refused(tmp_path):
    ok = tsp_file(tmp_path / "ok.tsp", [(38.24, 20.42), (39.57, 26.15), (40.56, 25.32)], "GEO")
    assert read_tsp(ok).distances().max() > 0
    for coords, what in [
        ([(90.5, 0), (0, 0), (1, 1)], "latitude of city 1 must be in -90..90"),
        ([(0, 0), (1, -180.3), (1, 1)], "longitude of city 2 must be in -180..180"),
        ([(0, 0), (1, 1), (-91, 1)], "latitude of city 3"),
    ]:
        with pytest.raises(MapError, match=what):
            read_tsp(tsp_file(tmp_path / "bad.tsp", coords, "GEO"))
    with pytest.raises(MapError, match="GEO latitude"):
        TSPProblem.from_coords(np.array([(95.0, 0), (0, 0), (1, 1)]), "GEO")


def test_no_path_exit_status_is_one_and_documented(monkeypatch, capsys, tmp_path):
    (tmp_path / "split.map").write_text(".@.\n.@.\n")
    code, out, err = run_cli(monkeypatch, capsys, "solve", tmp_path / "split.map",
                             "--start", "0,0", "--goal", "2,1")  # fmt: skip
    assert code == 1 and "no path" in out and err == ""
    code, out, _ = run_cli(monkeypatch, capsys, "solve", "--help")
    assert code == 0 and "1  no path was found" in out and "2  a mistake" in out
    docs = (Path(__file__).parents[1] / "docs" / "solving.md").read_text()
    assert "| 1 | no path was found" in docs


# --------------------------------------------------------------------- 2. users' files


def small_spec(**over):
    data = {"name": "small", "variants": ["as", "pfaco"], "datasets": ["10x10"],
            "budgets": ["5-3"], "limit": 3, "seed": 1, **over}  # fmt: skip
    return ExperimentSpec.create(**data)


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("store") / "small.sqlite"
    run_experiment(small_spec(), store=path, workers=1)
    return path


def test_table_and_runs_never_write_over_the_store(monkeypatch, capsys, store, tmp_path):
    before = digest(store)
    for command in ("table", "runs"):
        for target in (store, Path(os.path.relpath(store)), Path(f"{store}-wal")):
            code, _, err = run_cli(monkeypatch, capsys, "experiment", command, store, "-o", target)
            one_line_error(code, err, "refusing to write the output over the input")
    other = tmp_path / "other.sqlite"
    run_experiment(small_spec(limit=1), store=other, workers=1)
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", store, "-o", other)
    one_line_error(code, err, "refusing to overwrite", "SQLite file")
    code, _, _ = run_cli(monkeypatch, capsys, "experiment", "table", store, "-o", tmp_path / "t.md")
    assert code == 0 and (tmp_path / "t.md").read_text().startswith("| 10x10")
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "runs", store, "-o",
                           tmp_path / "no-such-folder" / "runs.csv")  # fmt: skip
    one_line_error(code, err, "cannot write", "No such file or directory")
    assert not any(p.name.endswith(".tmp") for p in tmp_path.rglob("*"))
    assert digest(store) == before
    with pytest.raises(OutputError, match="input"):
        check_output(store.parent / "." / store.name, [store])


def sqlite_file(path: Path, *statements: str) -> Path:
    """An SQLite file that is not an acokit store, made by running `statements`."""
    con = sqlite3.connect(path)
    for statement in statements:
        con.execute(statement)
    con.commit()
    con.close()
    return path


def test_a_foreign_sqlite_file_is_refused_untouched(tmp_path):
    path = sqlite_file(tmp_path / "mine.sqlite", "CREATE TABLE notes (text TEXT)",
                       "INSERT INTO notes VALUES ('my thesis')")  # fmt: skip
    before, side = digest(path), sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(StoreError, match="not an acokit store: no 'meta' table .tables: notes"):
        run_experiment(small_spec(), store=path, workers=1)
    assert digest(path) == before and sorted(p.name for p in tmp_path.iterdir()) == side
    text = tmp_path / "spec.toml"
    text.write_text('name = "x"\n')
    with pytest.raises(StoreError, match="not an SQLite file"):
        run_experiment(small_spec(), store=text, workers=1)
    assert text.read_text() == 'name = "x"\n'


def test_reading_writes_nothing(monkeypatch, capsys, store, tmp_path):
    empty = tmp_path / "empty.sqlite"
    empty.touch()
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", empty)
    one_line_error(code, err, "empty (0 bytes)")
    assert empty.stat().st_size == 0 and [p.name for p in tmp_path.iterdir()] == ["empty.sqlite"]
    copy = tmp_path / "copy.sqlite"
    copy.write_bytes(store.read_bytes())
    before = digest(copy)
    for command in ("table", "runs"):
        code, _, _ = run_cli(monkeypatch, capsys, "experiment", command, copy)
        assert code == 0
    assert digest(copy) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.sqlite", "empty.sqlite"]


def test_damaged_and_foreign_stores_are_one_line(monkeypatch, capsys, store, tmp_path):
    damaged = tmp_path / "damaged.sqlite"
    data = bytearray(store.read_bytes())
    page = 4096
    for start in range(page + 8, len(data), page):  # every b-tree page header after the first
        data[start : start + 400] = b"\x0d\xff\xff\xff" * 100
    damaged.write_bytes(bytes(data))
    other = sqlite_file(tmp_path / "columns.sqlite", "CREATE TABLE meta (k, v)",
                        "CREATE TABLE runs (x)")  # fmt: skip
    for path, needle in ((damaged, "malformed"), (other, "table 'meta' lacks column(s) key")):
        for command in ("table", "runs"):
            code, _, err = run_cli(monkeypatch, capsys, "experiment", command, path)
            one_line_error(code, err, path.name, needle)


def test_a_spec_name_cannot_leave_the_current_folder(tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    spec = 'name = "../escaped"\nvariants = ["as"]\ndatasets = ["10x10"]\nbudgets = ["5-3"]\n'
    (work / "spec.toml").write_text(spec)
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "run", "spec.toml", "-q")
    one_line_error(code, err, "'name' must be a plain file name", "'../escaped'")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]
    for bad in ("a/b", "..", ".hidden", "c:\\x", ""):
        with pytest.raises(ConfigError, match="plain file name"):
            small_spec(name=bad)


# --------------------------------------------------------------------- 3. processes

#: A sweep long enough (about 5 s in one process here) that a second one joins it mid-way.
LONG = {"name": "long", "variants": ["as", "pfaco"], "datasets": ["20x20"],
        "budgets": ["30-200"], "limit": 30, "repetitions": 2, "seed": 3}  # fmt: skip


def spec_file(folder: Path, data: dict) -> Path:
    def toml(v):
        return json.dumps(v)

    path = folder / f"{data['name']}.toml"
    path.write_text("".join(f"{k} = {toml(v)}\n" for k, v in data.items()))
    return path


def cli(*args, output=subprocess.PIPE) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "acokit", *map(str, args)],
                            stdout=output, stderr=output, text=True)  # fmt: skip


def rows_in(path: Path) -> int:
    if not path.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as con:
            return con.execute("SELECT count(*) FROM runs").fetchone()[0]
    except sqlite3.DatabaseError:
        return 0


def wait_for(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    timings = ["time_s", "cpu_s", "history_cpu_s"]  # the machine's, not the results
    return df.drop(columns=timings).sort_values("task").reset_index(drop=True)


def test_pool_workers_exit_when_their_parent_is_killed(tmp_path):
    spec = spec_file(tmp_path, LONG)
    store = tmp_path / "long.sqlite"
    parent = cli("experiment", "run", spec, "--workers", "2", "--store", store, "-q",
                 output=subprocess.DEVNULL)  # fmt: skip
    workers = []
    try:
        me = psutil.Process(parent.pid)
        wait_for(lambda: len(me.children()) >= 2 and rows_in(store) >= 1, 60, "two busy workers")
        workers = me.children(recursive=True)
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(10)
        gone, alive = psutil.wait_procs(workers, timeout=10)
        alive = [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]
        assert not alive, f"orphaned workers still running: {alive}"
    finally:  # a failed check leaves no process behind
        if parent.poll() is None:
            parent.kill()
        for worker in workers:
            if worker.is_running():  # is_running() also checks the start time: not a reused pid
                worker.kill()
        parent.wait(10)
    # the killed sweep's claims are taken over: resuming finishes every run
    done_before = rows_in(store)
    df = run_experiment(spec, store=store, workers=1)
    assert done_before < len(df) == 2 * 30 * 2 and df["task"].tolist() == list(range(len(df)))


def test_two_sweeps_on_one_store_share_the_runs_and_give_identical_rows(tmp_path):
    spec = spec_file(tmp_path, LONG)
    store = tmp_path / "long.sqlite"
    first = cli("experiment", "run", spec, "--workers", "1", "--store", store, "--format", "csv")
    wait_for(lambda: rows_in(store) >= 1, 60, "the first sweep's first run")
    second = cli("experiment", "run", spec, "--workers", "1", "--store", store, "--format", "csv")
    outs = [p.communicate(timeout=110) for p in (first, second)]
    assert [p.returncode for p in (first, second)] == [0, 0], outs
    new = [int(err.split("(")[1].split(" new")[0]) for _, err in outs]
    total = 2 * 30 * 2
    assert sum(new) == total and min(new) > 0, f"runs done by each sweep: {new}"
    assert outs[0][0] == outs[1][0]  # the same table printed by both
    with Store.read(store) as s:
        shared = s.frame()
        assert s.conn.execute("SELECT count(*) FROM claims").fetchone()[0] == 0
    alone = run_experiment(ExperimentSpec.from_toml(spec), workers=1)
    pd.testing.assert_frame_equal(comparable(shared), comparable(alone))
    assert not math.isnan(shared["length"].iloc[0])


def test_an_error_quoting_a_line_break_is_still_one_line(monkeypatch, capsys):
    assert str(ConfigError("unknown variant 'a\nb'")) == "unknown variant 'a\\nb'"
    code, _, err = run_cli(monkeypatch, capsys, "solve", "examples/maps/grid20.map", "--start",
                           "0,0", "--goal", "19,19", "--variant", "two\nlines")  # fmt: skip
    one_line_error(code, err, "unknown variant 'two\\nlines'")


def test_a_transaction_cut_by_ctrl_c_leaves_the_store_usable(tmp_path):
    """Ctrl-C between BEGIN and the statements after it (seen once in CI): the next write and
    the release of the claims must still work, and an interrupted write is rolled back."""
    db = Store.open(tmp_path / "s.sqlite", "hash", "0", "{}")
    key = ("as", "i:0", 1, "5-3")
    assert db.claim(key) == "claimed"
    db.conn.execute("BEGIN IMMEDIATE")  # what an interrupt right after BEGIN leaves behind
    db.add({"task": 0, "variant": "as", "instance": "i:0", "seed": 1, "budget": "5-3"})
    with pytest.raises(KeyboardInterrupt), acokit.experiments.store._immediate(db.conn):
        db.conn.execute("DELETE FROM runs")
        raise KeyboardInterrupt
    assert db.done() == {key} and not db.conn.in_transaction
    db.conn.execute("BEGIN IMMEDIATE")
    db.release_claims()
    assert db.claim(key) == "done"
    db.close()


def test_claims_in_one_commit_answer_each_run_as_a_claim_of_its_own_would(tmp_path):
    from acokit.experiments.liveness import owner

    db = Store.open(tmp_path / "s.sqlite", "hash", "0", "{}")
    done, busy, dead, free = (("as", f"i:{k}", 1, "5-3") for k in range(4))
    db.add({"task": 0, "variant": "as", "instance": "i:0", "seed": 1, "budget": "5-3"})
    gone = f"{socket.gethostname()}:999999999:0.000"  # no such process on this host
    for key, token in ((busy, owner(os.getppid())), (dead, gone)):
        db.conn.execute("INSERT INTO claims VALUES (?, ?, ?, ?, ?)", (*key, token))
    db.conn.commit()
    assert db.claim_all([done, busy, dead, free]) == ["done", "busy", "claimed", "claimed"]
    held = dict(((i, o) for _, i, _, _, o in db.conn.execute("SELECT * FROM claims")))
    assert held == {"i:1": owner(os.getppid()), "i:2": owner(), "i:3": owner()}
    db.add_all([{"task": k, "variant": "as", "instance": f"i:{k}", "seed": 1, "budget": "5-3"}
                for k in (2, 3)])  # fmt: skip
    assert db.done() == {done, dead, free}
    assert [i for (i,) in db.conn.execute("SELECT instance FROM claims")] == ["i:1"]
    db.close()
