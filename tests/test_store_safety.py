"""Stores and schedulers under hand edits, foreign files, kill -9 and other host names (#24).

A store is written only by the command that owns it, after checking what the file is; readers
change no byte of it; a sweep or tune killed on one host name (a container) resumes on another,
while a live one elsewhere keeps its runs; Dask connections and the wait for workers are bounded.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
from cli_runner import run_cli
from test_hardening import LONG, digest, one_line_error, rows_in, spec_file, wait_for

from acokit.experiments import Store

pytestmark = pytest.mark.timeout(180)

TUNE = """\
name = "safe"
base = "pfaco"
train = [{{ path = "10x10", limit = 6 }}]
budget = "10-5"
trials = {trials}
seed = 3
racing = "{racing}"
params = ["adpi.gain", "evaporation.rho"]
"""
EXPERIMENT = {"name": "tiny", "variants": ["as"], "datasets": ["10x10"], "budgets": ["10-30"],
              "limit": 4, "repetitions": 2, "seed": 1}  # fmt: skip


def tune_spec(folder: Path, racing: str = "f-race", trials: int = 4) -> Path:
    path = folder / "safe.toml"
    path.write_text(TUNE.format(racing=racing, trials=trials))
    return path


def acokit_proc(*args, cwd: Path, host: str | None = None, stale: float | None = None,
                output=subprocess.PIPE) -> subprocess.Popen:  # fmt: skip
    """``acokit ARGS`` as a process of its own, saying it runs on host ``host`` (as a process
    in another container would) and counting a silent process dead after ``stale`` seconds."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    if host is not None:
        env["ACOKIT_HOST_ID"] = host
    if stale is not None:
        env["ACOKIT_STALE_S"] = str(stale)
    return subprocess.Popen([sys.executable, "-m", "acokit", *map(str, args)], cwd=cwd, env=env,
                            stdout=output, stderr=output, text=True)  # fmt: skip


def finish(proc: subprocess.Popen, timeout: float = 150) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, out or "", err or ""


def sqlite_file(path: Path, *sql: str) -> Path:
    with contextlib.closing(sqlite3.connect(path)) as db:
        for statement in sql:
            db.execute(statement)
        db.commit()
    return path


def trials_of(store: Path) -> list:
    from acokit.tune import load_study

    return [(t.number, t.state, t.params, t.intermediate_values, t.value)
            for t in load_study(store).trials]  # fmt: skip


@pytest.fixture(scope="module")
def tune_store(tmp_path_factory) -> Path:
    """A finished tune's store (4 trials)."""
    folder = tmp_path_factory.mktemp("tune")
    proc = acokit_proc("tune", tune_spec(folder), "--store", "safe.sqlite", "--workers", "1",
                       "-q", cwd=folder)  # fmt: skip
    code, _, err = finish(proc)
    assert code == 0, err
    return folder / "safe.sqlite"


@pytest.fixture(scope="module")
def experiment_store(tmp_path_factory) -> Path:
    from acokit.experiments import run_experiment

    folder = tmp_path_factory.mktemp("experiment")
    run_experiment(spec_file(folder, EXPERIMENT), store=folder / "tiny.sqlite", workers=1)
    return folder / "tiny.sqlite"


def not_a_tune_store(kind: str, folder: Path, experiment_store: Path, tune_store: Path) -> Path:
    """A file `acokit tune --store` must refuse, of one kind."""
    path = folder / f"{kind}.sqlite"
    if kind == "experiment-store":
        shutil.copy(experiment_store, path)
    elif kind == "foreign-sqlite":
        sqlite_file(path, "CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)",
                    "INSERT INTO notes (text) VALUES ('keep me')")  # fmt: skip
    elif kind == "empty-file":
        path.touch()
    elif kind == "text-file":
        path.write_text("my notes, not a database\n")
    elif kind == "another-tune":  # an optuna store of another spec (another study name)
        shutil.copy(tune_store, path)
        with contextlib.closing(sqlite3.connect(path)) as db:
            db.execute("UPDATE studies SET study_name = 'other'")
            db.commit()
    elif kind == "plain-optuna":  # a study of the tune's name that acokit did not make
        storage = optuna.storages.RDBStorage(f"sqlite:///{path}")
        optuna.create_study(storage=storage, study_name="safe").optimize(
            lambda trial: trial.suggest_float("x", 0, 1), n_trials=1)  # fmt: skip
        storage.engine.dispose()
    elif kind == "same-name-other-spec":  # the same study name, another spec
        shutil.copy(tune_store, path)
        with contextlib.closing(sqlite3.connect(path)) as db:
            db.execute("UPDATE study_user_attributes SET value_json = '\"0\"' "
                       "WHERE key = 'acokit.digest'")  # fmt: skip
            db.commit()
    return path


BAD_TUNE_STORES = {"experiment-store": "is an acokit experiment store",
                   "foreign-sqlite": "tables: notes", "empty-file": "empty (0 bytes)",
                   "text-file": "not an SQLite file", "another-tune": "holds study 'other'",
                   "plain-optuna": "that acokit tune did not make",
                   "same-name-other-spec": "of another spec"}  # fmt: skip


# ----------------------------------------------------- 3. stores opened only by their owner


@pytest.mark.parametrize("kind", sorted(BAD_TUNE_STORES))
def test_tune_refuses_a_store_that_is_not_its_own_and_leaves_it_unchanged(
    kind, tmp_path, monkeypatch, capsys, experiment_store, tune_store
):
    path = not_a_tune_store(kind, tmp_path, experiment_store, tune_store)
    spec = tune_spec(tmp_path)
    before, files = digest(path), sorted(p.name for p in tmp_path.iterdir())
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(monkeypatch, capsys, "tune", spec, "--store", path, "-q")
    one_line_error(code, err, path.name, BAD_TUNE_STORES[kind])
    assert digest(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == files  # no -wal, -shm or best file


def test_tune_refuses_a_store_that_is_not_a_file(tmp_path, monkeypatch, capsys):
    fifo = tmp_path / "fifo.sqlite"
    os.mkfifo(fifo)
    code, _, err = run_cli(monkeypatch, capsys, "tune", tune_spec(tmp_path), "--store", fifo, "-q")
    one_line_error(code, err, "fifo.sqlite", "not a regular file")
    assert fifo.is_fifo()


@pytest.mark.parametrize("kind", sorted(set(BAD_TUNE_STORES) - {"same-name-other-spec"}))
def test_tune_table_refuses_what_is_not_a_tune_store_unchanged(
    kind, tmp_path, monkeypatch, capsys, experiment_store, tune_store
):
    path = not_a_tune_store(kind, tmp_path, experiment_store, tune_store)
    before = digest(path)
    code, out, err = run_cli(monkeypatch, capsys, "tune", "table", path)
    if kind in ("another-tune", "plain-optuna"):  # a tune store all the same: shown
        assert code == 0 and "Tune '" in out, err
    else:
        one_line_error(code, err, path.name)
    assert digest(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def test_reading_a_tune_store_changes_no_byte(tmp_path, monkeypatch, capsys, tune_store):
    copy = tmp_path / "copy.sqlite"
    shutil.copy(tune_store, copy)
    before = digest(copy)
    code, out, err = run_cli(monkeypatch, capsys, "tune", "table", copy)
    assert code == 0 and "Tune 'safe': 4 trials" in out, err
    assert digest(copy) == before
    assert [p.name for p in tmp_path.iterdir()] == ["copy.sqlite"]


def test_plotting_a_store_changes_no_byte(tmp_path, monkeypatch, capsys, experiment_store):
    copy = tmp_path / "copy.sqlite"
    shutil.copy(experiment_store, copy)
    before = digest(copy)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "ecdf", copy, "-o", tmp_path / "f.svg")
    assert code == 0, err
    assert digest(copy) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.sqlite", "f.svg"]


# ------------------------------------------------ 4. kill -9, other host names, two at once


KILL_AFTER_ASK = """\
import os, signal
from acokit.tune import TuneSpec
from acokit.tune.race import _sampler, open_study

spec = TuneSpec.from_toml("safe.toml")
study = open_study(spec, "cut.sqlite")
study.sampler = _sampler(spec, 0)
study.ask()  # the trial exists; its parameters are not chosen yet
os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.parametrize("racing", ["f-race", "wilcoxon"])
def test_a_tune_killed_between_creating_a_trial_and_choosing_it_resumes(tmp_path, racing):
    tune_spec(tmp_path, racing)
    whole = acokit_proc("tune", "safe.toml", "--store", "whole.sqlite", "--workers", "1", "-q",
                        cwd=tmp_path)  # fmt: skip
    assert finish(whole)[0] == 0
    killed = subprocess.run([sys.executable, "-c", KILL_AFTER_ASK], cwd=tmp_path,
                            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})  # fmt: skip
    assert killed.returncode == -signal.SIGKILL
    [half] = trials_of(tmp_path / "cut.sqlite")
    assert half[1] == optuna.trial.TrialState.RUNNING and not half[2]  # no parameters yet
    code, _, err = finish(acokit_proc("tune", "safe.toml", "--store", "cut.sqlite", "--workers",
                                      "1", "-q", cwd=tmp_path))  # fmt: skip
    assert code == 0, err
    assert trials_of(tmp_path / "cut.sqlite") == trials_of(tmp_path / "whole.sqlite")


def claims_of(store: Path) -> set[str]:
    with contextlib.closing(sqlite3.connect(f"file:{store}?mode=ro", uri=True)) as db:
        return {owner for (owner,) in db.execute("SELECT owner FROM claims")}


def test_a_sweep_killed_in_one_container_resumes_in_another(tmp_path):
    spec = spec_file(tmp_path, LONG)
    store = tmp_path / "long.sqlite"
    first = acokit_proc("experiment", "run", spec, "--workers", "1", "--store", store, "-q",
                        cwd=tmp_path, host="container-a", stale=3, output=subprocess.DEVNULL)  # fmt: skip
    try:
        wait_for(lambda: rows_in(store) >= 1, 90, "the first sweep's first run")
        os.kill(first.pid, signal.SIGKILL)
    finally:
        first.kill()
        first.wait()
    assert claims_of(store) and all(o.startswith("container-a:") for o in claims_of(store))
    t0 = time.monotonic()
    second = acokit_proc("experiment", "run", spec, "--workers", "1", "--store", store, "-q",
                         cwd=tmp_path, host="container-b", stale=3)  # fmt: skip
    code, _, err = finish(second, 150)
    assert code == 0, err
    assert rows_in(store) == 2 * 30 * 2 and not claims_of(store)
    assert time.monotonic() - t0 < 120


def test_a_live_sweep_in_another_container_keeps_its_runs(tmp_path):
    """Two sweeps from two host names, each silent for at most 2 s counted dead: the live one
    keeps beating, so none of its runs is taken over (each run is done once)."""
    spec = spec_file(tmp_path, LONG)
    store = tmp_path / "long.sqlite"
    args = ("experiment", "run", spec, "--workers", "1", "--store", store, "--format", "csv")
    first = acokit_proc(*args, cwd=tmp_path, host="container-a", stale=2)
    wait_for(lambda: rows_in(store) >= 1, 90, "the first sweep's first run")
    second = acokit_proc(*args, cwd=tmp_path, host="container-b", stale=2)
    outs = [finish(p) for p in (first, second)]
    assert [code for code, _, _ in outs] == [0, 0], outs
    new = [int(err.split("(")[1].split(" new")[0]) for _, _, err in outs]
    assert sum(new) == 2 * 30 * 2 and min(new) > 0, f"runs done by each sweep: {new}"


def test_a_tune_is_refused_while_live_in_another_container_and_resumed_once_dead(tmp_path):
    spec = tune_spec(tmp_path, trials=500)  # far more than it has time for here
    args = ("tune", "safe.toml", "--store", "s.sqlite", "--workers", "1", "-q")
    first = acokit_proc(*args, cwd=tmp_path, host="container-a", stale=3,
                        output=subprocess.DEVNULL)  # fmt: skip
    try:
        wait_for(lambda: _trials_in(tmp_path / "s.sqlite") >= 2, 90, "the first tune's trials")
        time.sleep(4)  # longer than the 3 s of silence that would count it dead
        code, _, err = finish(acokit_proc(*args, cwd=tmp_path, host="container-b", stale=3))
        one_line_error(code, err, "s.sqlite", "is being tuned by another process")
        assert first.poll() is None  # still tuning
        os.kill(first.pid, signal.SIGKILL)
    finally:
        first.kill()
        first.wait()
    # Seen from another container, the killed tune is dead only once its heartbeat is older
    # than ACOKIT_STALE_S (3 s): a resume within that window is refused, as it must be.
    time.sleep(4)
    left = _trials_in(tmp_path / "s.sqlite")
    spec.write_text(spec.read_text().replace("trials = 500", f"trials = {left + 2}"))
    code, _, err = finish(acokit_proc(*args, cwd=tmp_path, host="container-b", stale=3))
    assert code == 0, err
    assert len(trials_of(tmp_path / "s.sqlite")) >= left + 2


def _trials_in(store: Path) -> int:
    try:
        with contextlib.closing(sqlite3.connect(f"file:{store}?mode=ro", uri=True)) as db:
            return db.execute("SELECT count(*) FROM trials").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_two_tunes_started_together_on_a_new_store(tmp_path):
    """Both start at once: one tunes, the other tunes after it or says the store is busy;
    never sqlalchemy's "table already exists"."""
    tune_spec(tmp_path)
    whole = acokit_proc("tune", "safe.toml", "--store", "whole.sqlite", "--workers", "1", "-q",
                        cwd=tmp_path)  # fmt: skip
    assert finish(whole)[0] == 0
    for attempt in range(3):
        store = f"s{attempt}.sqlite"
        procs = [acokit_proc("tune", "safe.toml", "--store", store, "--workers", "1", "-q",
                             cwd=tmp_path) for _ in range(2)]  # fmt: skip
        outs = [finish(p) for p in procs]
        assert any(code == 0 for code, _, _ in outs), outs
        for code, _, err in outs:
            if code != 0:
                one_line_error(code, err, store, "is being tuned by another process")
        assert trials_of(tmp_path / store) == trials_of(tmp_path / "whole.sqlite")


# ------------------------------------------------------------------- 5. Dask, bounded


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def server(*command: str):
    """A server process on a free loopback port: yields its port once it listens."""
    port = free_port()
    proc = subprocess.Popen([c.format(port=port) for c in command], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip

    def listening() -> bool:
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", port)) == 0

    try:
        wait_for(listening, 60, f"{command[0]} on port {port}")
        yield port
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.timeout(90)
@pytest.mark.parametrize("command", ["experiment", "tune"])
def test_a_scheduler_that_is_not_dask_fails_in_bounded_time(command, tmp_path, monkeypatch,
                                                           capsys):  # fmt: skip
    spec = spec_file(tmp_path, EXPERIMENT) if command == "experiment" else tune_spec(tmp_path)
    monkeypatch.chdir(tmp_path)
    http = [sys.executable, "-m", "http.server", "--bind", "127.0.0.1", "{port}"]
    with server(*http) as port:
        t0 = time.monotonic()
        args = ["run", spec] if command == "experiment" else [spec]
        code, _, err = run_cli(monkeypatch, capsys, command, *args, "--scheduler",
                               f"tcp://127.0.0.1:{port}", "-q")  # fmt: skip
        elapsed = time.monotonic() - t0
    one_line_error(code, err, f"tcp://127.0.0.1:{port}", "not a Dask scheduler")
    assert elapsed < 40


@pytest.mark.timeout(120)
def test_a_scheduler_without_workers_is_reported_after_a_bounded_wait(tmp_path, monkeypatch,
                                                                       capsys):  # fmt: skip
    import acokit.experiments.runner as runner

    monkeypatch.setattr(runner, "WORKER_WAIT_S", 3.0)
    spec = spec_file(tmp_path, EXPERIMENT)
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
            "--port", "{port}", "--no-dashboard"]  # fmt: skip
    with server(*dask) as port:
        t0 = time.monotonic()
        code, _, err = run_cli(monkeypatch, capsys, "experiment", "run", spec, "--store",
                               tmp_path / "s.sqlite", "--scheduler", f"tcp://127.0.0.1:{port}",
                               "-q")  # fmt: skip
        elapsed = time.monotonic() - t0
    one_line_error(code, err, f"tcp://127.0.0.1:{port}", "no workers")
    assert 3 <= elapsed < 40


# ------------------------------------------------------------ 8. hand-edited store values


EDITS = [  # column, SQL value, what the message shows
    ("length", "'abc'", "'abc'"), ("gap", "'x'", "'x'"), ("seed", "NULL", "None"),
    ("task", "1e300", "1e+300"), ("task", "2.5", "2.5"), ("ants", "99999999999999999999", "1e+20"),
    ("success", "'yes'", "'yes'"), ("success", "7", "7"), ("time_s", "1e999", "inf"),
    ("variant", "NULL", "None"), ("budget", "NULL", "None"), ("history_best", "'[\"a\"]'", "'[\"a\"]'"),
    ("history_best", "'{\"a\": 1}'", "'{\"a\": 1}'"), ("history_best", "'[1,'", "'[1,'"),
    ("history_best", "'[[1]]'", "'[[1]]'"), ("path", "'7'", "'7'"),
    ("path", "'[[\"a\", 1]]'", "'[[\"a\", 1]]'"), ("evaluations", "'x'", "'x'"),
]  # fmt: skip


@pytest.mark.parametrize(("column", "value", "shown"), EDITS)
def test_a_hand_edited_store_value_is_one_line_naming_it(column, value, shown, tmp_path,
                                                         monkeypatch, capsys, experiment_store):  # fmt: skip
    path = tmp_path / "edited.sqlite"
    shutil.copy(experiment_store, path)
    sqlite_file(path, f"UPDATE runs SET {column} = {value} WHERE task = 1")
    for args in (("experiment", "table", path), ("plot", "ecdf", path, "-o", tmp_path / "f.svg")):
        code, _, err = run_cli(monkeypatch, capsys, *args)
        one_line_error(code, err, "edited.sqlite", f"table 'runs', column '{column}'", shown)
    assert not (tmp_path / "f.svg").exists()


def test_a_hand_edited_reference_value_is_one_line_naming_it(tmp_path, monkeypatch, capsys,
                                                             experiment_store):  # fmt: skip
    path = tmp_path / "edited.sqlite"
    shutil.copy(experiment_store, path)
    sqlite_file(path, "UPDATE reference SET optimum = 'far'")
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", path)
    one_line_error(code, err, "edited.sqlite", "table 'reference', column 'optimum'", "'far'")


def test_the_unedited_store_reads_back_as_written(experiment_store):
    with Store.read(experiment_store) as s:
        df = s.frame()
    assert len(df) == 8 and df["success"].all() and df["history_best"].map(len).min() > 0
