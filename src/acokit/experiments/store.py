"""The results store: one SQLite file (WAL mode), one row per finished run.

A run's row is keyed by ``(variant, instance, seed, budget)`` and committed as soon as the run
finishes, so an interrupted sweep (Ctrl-C, kill -9, power loss) loses at most the runs in
flight. The ``meta`` table records the hash of the spec that made the store and the acokit
version; opening the store for another spec or version is refused, never mixed.

A user's files come first: reading a store (``experiment table``, ``experiment runs``) opens it
read-only and never writes a byte; an SQLite file that is not an acokit store is refused before
anything touches it; and no output is written over a store (`acokit.outputs`).
Several processes may run the same spec on one store at once: the ``claims``
table says which runs are under way and by whom
([`Store.claim`][acokit.experiments.store.Store.claim]), and the ``owners`` table holds each
one's heartbeat, so they share the work and take over the runs of one that died, also from
another host name or container (`acokit.experiments.liveness`). A value acokit never writes (a
store edited by hand) is refused on reading, naming its table, column and row.
"""

from __future__ import annotations

import contextlib
import json
import math
import sqlite3
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from acokit.errors import AcokitError
from acokit.experiments.liveness import Heartbeat, alive, owner

#: The columns of a run row, in DataFrame order (plotting code reads these names).
RUN_COLUMNS = (
    "task", "variant", "dataset", "instance", "map", "start_x", "start_y", "goal_x", "goal_y",
    "budget", "ants", "iterations", "repetition", "seed", "success", "length", "turns",
    "time_s", "optimum", "gap", "convergence_iteration", "iterations_run", "timed_out",
    "reason", "path", "history_best",
    "cpu_s", "evaluations", "ant_steps", "history_cpu_s", "history_evaluations",
)  # fmt: skip
#: Columns added after the first stores were written: a store without them still opens (read:
#: NaN and empty histories; resumed: the columns are added, the new rows fill them).
ADDED_COLUMNS = ("cpu_s", "evaluations", "ant_steps", "history_cpu_s", "history_evaluations")
REFERENCE_COLUMNS = ("dataset", "instance", "map", "optimum", "turns", "time_s")
_INT = {"task", "start_x", "start_y", "goal_x", "goal_y", "ants", "iterations", "repetition",
        "seed", "turns", "convergence_iteration", "iterations_run"}  # fmt: skip
#: Whole numbers that a store made before they were recorded lacks (NaN there: float).
_COUNT = {"evaluations", "ant_steps"}
_BOOL = {"success", "timed_out"}
_JSON = {"path", "history_best", "history_cpu_s", "history_evaluations"}
_TEXT = {"variant", "dataset", "instance", "map", "budget", "reason"}


#: Tables (and their columns) that make an SQLite file an acokit store.
_SCHEMA = {"meta": ("key", "value"), "runs": RUN_COLUMNS, "reference": REFERENCE_COLUMNS}
#: What a file needs to be an acokit store (of any acokit version that wrote one).
_REQUIRED = {**_SCHEMA, "runs": tuple(c for c in RUN_COLUMNS if c not in ADDED_COLUMNS)}
_KEY = ("variant", "instance", "seed", "budget")
#: What [`Store.claim`][acokit.experiments.store.Store.claim] found.
CLAIMED, DONE, BUSY = "claimed", "done", "busy"


class StoreError(AcokitError):
    """A results store belongs to another spec or acokit version, or is not a store."""


def _sqltype(col: str) -> str:
    if col in _INT or col in _BOOL or col in _COUNT:
        return "INTEGER"
    if col in _JSON or col in _TEXT:
        return "TEXT"
    return "REAL"


class ReferenceColumns(dict):
    """The A* rows of a store, column name -> values, as a runs frame's ``attrs["reference"]``.

    pandas deep-copies ``attrs`` into the result of every operation on a frame; these
    columns are never changed after the store is read, so a copy is the table itself (a
    report makes many frames of one runs table, and each would copy every reference row).
    """

    def __deepcopy__(self, memo: dict) -> ReferenceColumns:
        return self


class Store:
    """A results store file (``":memory:"`` for none). Use
    [`open`][acokit.experiments.store.Store.open] or
    [`read`][acokit.experiments.store.Store.read].

    Args:
        conn: the open SQLite connection.
        path: the file's path, for messages.
    """

    def __init__(self, conn: sqlite3.Connection, path: str) -> None:
        self.conn, self.path = conn, path
        self._heartbeat: Heartbeat | None = None
        #: The run columns this file has (a store of an earlier acokit lacks `ADDED_COLUMNS`).
        self.columns = tuple(RUN_COLUMNS)

    @classmethod
    def _connect(cls, path: str | Path) -> sqlite3.Connection:
        try:  # autocommit: transactions are explicit (BEGIN IMMEDIATE where it matters)
            conn = sqlite3.connect(str(path), timeout=30.0, isolation_level=None)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"results store {path} cannot be opened as an SQLite file: "
                             f"{exc}") from None  # fmt: skip
        return conn

    @classmethod
    def open(cls, path: str | Path, spec_hash: str, version: str, spec_json: str) -> Store:
        """Open (or create) the store of one experiment; refuse another's, and refuse an
        SQLite file that is not an acokit store without writing to it.

        Args:
            path: the SQLite file.
            spec_hash: the experiment's hash (of its spec and datasets; `runner.spec_hash`).
            version: acokit's version, recorded.
            spec_json: the spec, recorded.

        Returns:
            The open store.

        Raises:
            StoreError: the file is not an acokit store, or holds another experiment.
        """
        if str(path) != ":memory:" and Path(path).is_file() and Path(path).stat().st_size:
            with contextlib.closing(_connect_read_only(Path(path))) as probe:
                if _tables(probe, path):  # an SQLite file with tables: must be a store
                    _check_schema(probe, path)
        conn = cls._connect(path)
        try:
            with _immediate(conn):  # one process creates the tables and the meta rows
                for table, columns in {**_SCHEMA, **_SHARING}.items():
                    typed = _columns_sql(table, columns)
                    conn.execute(f"CREATE TABLE IF NOT EXISTS {table} ({typed})")
                have = {r[1] for r in conn.execute("PRAGMA table_info('runs')")}
                for col in ADDED_COLUMNS:  # a store of an earlier acokit, resumed
                    if col not in have:
                        conn.execute(f"ALTER TABLE runs ADD COLUMN {col} {_sqltype(col)}")
                meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
                if not meta:
                    conn.executemany("INSERT INTO meta VALUES (?, ?)", [
                        ("spec_hash", spec_hash), ("acokit_version", version), ("spec", spec_json),
                    ])  # fmt: skip
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise StoreError(f"results store {path} is not an acokit store: {exc}") from None
        if meta:
            if meta.get("spec_hash") != spec_hash:
                conn.close()
                name = _spec_name(meta.get("spec"))
                raise StoreError(
                    f"results store {path} was made by another experiment spec ('{name}', hash "
                    f"{str(meta.get('spec_hash'))[:12]}; this spec's hash is {spec_hash[:12]}); "
                    f"use another --store file or remove this one"
                )
            if meta.get("acokit_version") != version:
                conn.close()
                raise StoreError(
                    f"results store {path} was made by acokit {meta.get('acokit_version')}, "
                    f"this is acokit {version}; use another --store file or remove this one"
                )
        return cls(conn, str(path))

    @classmethod
    def read(cls, path: str | Path) -> Store:
        """Open an existing store for reading its results (any spec), read-only: the file is
        never written, not even its header.

        Args:
            path: the SQLite file.

        Returns:
            The store, read-only.

        Raises:
            StoreError: the file is missing, empty or not an acokit store.
        """
        path = Path(path)
        if not path.is_file():
            raise StoreError(f"results store not found: {path}")
        if path.stat().st_size == 0:
            raise StoreError(f"results store {path} is empty (0 bytes), not an acokit store")
        conn = _connect_read_only(path)
        try:
            _check_schema(conn, path)
        except StoreError:
            conn.close()
            raise
        store = cls(conn, str(path))
        have = _tables(conn, path)["runs"]
        store.columns = tuple(c for c in RUN_COLUMNS if c in have)
        return store

    def _query(self, sql: str, *args: Any) -> list[tuple]:
        """All rows of one query; a damaged file is one StoreError, not sqlite's exception."""
        try:
            return self.conn.execute(sql, *args).fetchall()
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"results store {self.path} cannot be read: {exc}") from None

    def meta(self) -> dict[str, str]:
        """The store's metadata: spec hash, acokit version, spec.

        Returns:
            ``{key: value}``.
        """
        return dict(self._query("SELECT key, value FROM meta"))

    def spec(self) -> dict[str, Any]:
        """The spec the store was made for, as recorded.

        Returns:
            The spec's JSON data (empty when none is recorded).

        Raises:
            StoreError: the recorded spec is not JSON.
        """
        try:
            spec = json.loads(self.meta().get("spec") or "{}")
        except json.JSONDecodeError:
            raise StoreError(f"results store {self.path}: its spec (in meta) is not JSON") from None
        return spec if isinstance(spec, dict) else {}

    def done(self) -> set[tuple[str, str, int, str]]:
        """Keys ``(variant, instance, seed, budget)`` of the finished runs.

        Returns:
            The keys.
        """
        return {tuple(r) for r in self._query(f"SELECT {', '.join(_KEY)} FROM runs")}

    def add(self, row: Mapping[str, Any]) -> None:
        """Write one finished run and release its claim, in one commit.

        Args:
            row: the run's columns (`RUN_COLUMNS`).
        """
        self.add_all([row])

    def add_all(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Write finished runs and release their claims, in one commit (a batch of runs
        costs one transaction, not one each).

        Args:
            rows: the runs' columns.
        """
        marks = ", ".join("?" for _ in RUN_COLUMNS)
        with _immediate(self.conn):
            self.conn.executemany(
                f"INSERT OR REPLACE INTO runs VALUES ({marks})",
                [[_to_sql(c, r.get(c)) for c in RUN_COLUMNS] for r in rows],
            )
            self.conn.executemany(f"DELETE FROM claims WHERE {_WHERE_KEY}",
                                  [[_to_sql(c, r.get(c)) for c in _KEY] for r in rows])  # fmt: skip

    def claim(self, key: tuple[str, str, int, str]) -> str:
        """Claim the run ``key`` for this process: `CLAIMED`, or `DONE` when it is
        finished, or `BUSY` when a live process holds it (a dead one's claim is taken
        over: its run is redone here).

        Args:
            key: the run's ``(variant, instance, seed, budget)``.

        Returns:
            `CLAIMED`, `DONE` or `BUSY`.
        """
        return self.claim_all([key])[0]

    def claim_all(self, keys: Sequence[tuple[str, str, int, str]]) -> list[str]:
        """[`claim`][acokit.experiments.store.Store.claim] each key, in one commit (with this
        process's heartbeat, which a thread keeps fresh from the first claim on).

        Args:
            keys: the runs' keys.

        Returns:
            One answer per key, as ``claim``'s.
        """
        with _immediate(self.conn):
            self.conn.execute("INSERT OR REPLACE INTO owners VALUES (?, ?)", (owner(), time.time()))
            states = [self._claim(key) for key in keys]
        if self._heartbeat is None and self.path != ":memory:":
            self._heartbeat = Heartbeat(self._beat)
        return states

    def _claim(self, key: tuple[str, str, int, str]) -> str:
        if self.conn.execute(f"SELECT 1 FROM runs WHERE {_WHERE_KEY}", key).fetchone():
            return DONE
        held = self.conn.execute(f"SELECT c.owner, o.beat FROM claims c LEFT JOIN owners o "
                                 f"ON o.owner = c.owner WHERE {_WHERE_KEY}", key).fetchone()  # fmt: skip
        if held is not None and held[0] != owner() and alive(*held):
            return BUSY
        self.conn.execute("INSERT OR REPLACE INTO claims VALUES (?, ?, ?, ?, ?)", (*key, owner()))
        return CLAIMED

    def _beat(self) -> None:
        """Refresh this process's heartbeat (in the heartbeat thread: a connection of its own)."""
        with contextlib.closing(self._connect(self.path)) as conn, _immediate(conn):
            conn.execute("UPDATE owners SET beat = ? WHERE owner = ?", (time.time(), owner()))

    def release_claims(self) -> None:
        """Drop this process's claims on runs it did not finish (an interrupted sweep) and its
        heartbeat. Best effort: a claim left behind is taken over once this process has exited."""
        self._stop_heartbeat()
        with contextlib.suppress(sqlite3.Error), _immediate(self.conn):
            self.conn.execute("DELETE FROM claims WHERE owner = ?", (owner(),))
            self.conn.execute("DELETE FROM owners WHERE owner = ?", (owner(),))

    def _stop_heartbeat(self) -> None:
        if self._heartbeat is not None:
            self._heartbeat.stop()
            self._heartbeat = None

    def add_references(self, rows: Iterable[Mapping[str, Any]]) -> None:
        """Write (or replace) ``A*`` reference rows, in one commit.

        Args:
            rows: one mapping per instance (`REFERENCE_COLUMNS`).
        """
        marks = ", ".join("?" for _ in REFERENCE_COLUMNS)
        with _immediate(self.conn):
            self.conn.executemany(
                f"INSERT OR REPLACE INTO reference VALUES ({marks})",
                [[_to_sql(c, r.get(c)) for c in REFERENCE_COLUMNS] for r in rows],
            )

    def references(self) -> pd.DataFrame:
        """The ``A*`` reference rows.

        Returns:
            One row per instance.

        Raises:
            StoreError: a malformed value.
        """
        rows = self._query(f"SELECT {', '.join(REFERENCE_COLUMNS)} FROM reference")
        self._check_values("reference", REFERENCE_COLUMNS)
        return pd.DataFrame(rows, columns=list(REFERENCE_COLUMNS))

    def _check_values(self, table: str, columns: Sequence[str]) -> None:
        """Refuse a value acokit never writes (a store edited by hand): text in a number
        column, NULL where a value is due, a number beyond int64 or float, JSON that is no
        list. SQLite checks every column in one scan, so that reading stays fast; the elements
        of the JSON lists are checked as they are decoded (`frame_from_rows`)."""
        checks = [(col, *_bad_value_sql(f"t.{col}", col)) for col in columns]
        which = " ".join(f"WHEN {bad} THEN {i}" for i, (_, bad, _) in enumerate(checks))
        found = self._query(f"SELECT t.rowid, CASE {which} END FROM {table} AS t WHERE "
                            f"{' OR '.join(f'({bad})' for _, bad, _ in checks)} LIMIT 1")  # fmt: skip
        if found:
            rowid, i = found[0]
            col, _, what = checks[i]
            value = self._query(f"SELECT {col} FROM {table} WHERE rowid = ?", (rowid,))[0][0]
            raise self._bad_value(f"table '{table}', column '{col}', row {rowid}", value, what)

    def _bad_value(self, where: str, value: Any, what: str) -> StoreError:
        shown = repr(value) if len(repr(value)) <= 60 else f"{repr(value)[:57]}..."
        return StoreError(f"results store {self.path}: {where}: {shown} is not {what} (edited "
                          "by hand, or damaged?)")  # fmt: skip

    def frame(self) -> pd.DataFrame:
        """Every run, one row each, in task order.

        Returns:
            The runs.

        Raises:
            StoreError: a malformed run.
        """
        rows = self._query(f"SELECT {', '.join(self.columns)} FROM runs ORDER BY task")
        self._check_values("runs", self.columns)  # after: a damaged file is SQLite's error
        try:
            frame = frame_from_rows([dict(zip(self.columns, r, strict=True)) for r in rows],
                                    sql=True)  # fmt: skip
        except _BadList as exc:
            raise self._bad_value(f"table 'runs', column '{exc.col}'", exc.value,
                                  _JSON_WHAT[exc.col]) from None  # fmt: skip
        except (ValueError, TypeError) as exc:  # a value of the wrong kind in a column
            raise StoreError(f"results store {self.path} holds a malformed run: {exc}") from None
        frame.attrs["reference"] = ReferenceColumns(self.references().to_dict("list"))
        return frame

    def close(self) -> None:
        """Stop the heartbeat thread and close the connection."""
        self._stop_heartbeat()
        self.conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_CLAIM_COLUMNS = (*_KEY, "owner")
#: Tables that let several processes share a store's runs: who holds which run, and each
#: holder's heartbeat (`acokit.experiments.liveness`).
_SHARING = {"claims": _CLAIM_COLUMNS, "owners": ("owner", "beat")}
_WHERE_KEY = " AND ".join(f"{c} = ?" for c in _KEY)


@contextlib.contextmanager
def _immediate(conn: sqlite3.Connection) -> Iterator[None]:
    """A write transaction that takes the lock at once (so check-then-write is atomic). An
    interrupt (Ctrl-C) at any point leaves no transaction open: the connection stays usable."""
    if conn.in_transaction:  # left open by an interrupt that came between two statements
        conn.execute("ROLLBACK")
    try:
        conn.execute("BEGIN IMMEDIATE")
        yield
        conn.execute("COMMIT")
    except BaseException:
        if conn.in_transaction:
            conn.execute("ROLLBACK")
        raise


def _connect_read_only(path: Path) -> sqlite3.Connection:
    """A connection that cannot write the file (SQLite's URI ``mode=ro``). A store at rest (no
    ``-wal`` file: no process has it open) is read as immutable, so that reading creates no
    ``-wal``/``-shm`` files beside it either; a store in use is read through them."""
    query = "mode=ro" if Path(f"{path}-wal").exists() else "mode=ro&immutable=1"
    try:
        return sqlite3.connect(f"{path.resolve().as_uri()}?{query}", uri=True, timeout=30.0)
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"results store {path} cannot be opened: {exc}") from None


def _tables(conn: sqlite3.Connection, path: str | Path) -> dict[str, set[str]]:
    """Each table of the file and its columns."""
    try:
        names = [r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {t: {r[1] for r in conn.execute(f"PRAGMA table_info('{t}')")} for t in names
                if "'" not in t}  # fmt: skip
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"results store {path} is not an SQLite file or is damaged: "
                         f"{exc}") from None  # fmt: skip


def _check_schema(conn: sqlite3.Connection, path: str | Path) -> None:
    """Raise StoreError unless the file has acokit's tables with acokit's columns."""
    tables = _tables(conn, path)
    for table, columns in _REQUIRED.items():
        if table not in tables:
            found = ", ".join(sorted(tables)) or "none"
            raise StoreError(f"results store {path} is not an acokit store: no '{table}' table "
                             f"(tables: {found})")  # fmt: skip
        missing = [c for c in columns if c not in tables[table]]
        if missing:
            raise StoreError(f"results store {path} is not an acokit store: table '{table}' "
                             f"lacks column(s) {', '.join(missing[:5])}")  # fmt: skip


def _columns_sql(table: str, columns: tuple[str, ...]) -> str:
    if table == "meta":
        return "key TEXT PRIMARY KEY, value TEXT"
    if table == "owners":
        return "owner TEXT PRIMARY KEY, beat REAL"
    key = {"runs": _KEY, "claims": _KEY, "reference": ("dataset", "instance")}[table]
    typed = ", ".join(f"{c} {'TEXT' if c == 'owner' else _sqltype(c)}" for c in columns)
    return f"{typed}, PRIMARY KEY ({', '.join(key)})"


_NUMBER = "typeof({c}) NOT IN ('integer', 'real'{null}) OR abs({c}) > 1.7976931348623157e308"
#: What each JSON column holds: a list of ...
_JSON_WHAT = {"path": "a JSON list of [x, y] cells or of TSP city ids", "history_best": "a JSON list of numbers",
              "history_cpu_s": "a JSON list of numbers",
              "history_evaluations": "a JSON list of whole numbers"}  # fmt: skip


class _BadList(ValueError):
    """A JSON list column holds something acokit never writes there."""

    def __init__(self, col: str, value: Any) -> None:
        super().__init__(col, value)
        self.col, self.value = col, value


def _is_number(x: Any) -> bool:
    return x is None or type(x) in (int, float)  # None: NaN (JSON has none); not a bool


def _is_cell(x: Any) -> bool:
    return type(x) is list and len(x) == 2 and type(x[0]) is int and type(x[1]) is int


def _is_whole(x: Any) -> bool:
    return type(x) is int


def _json_list(col: str, text: Any) -> list:
    """The list a JSON column's text holds ([] for none: a store without the column), each
    element checked (a store edited by hand)."""
    items = json.loads(text) if isinstance(text, str) and text else []
    ok = {"path": _is_cell, "history_evaluations": _is_whole}.get(col, _is_number)
    if not isinstance(items, list):
        raise _BadList(col, text)
    if not all(map(ok, items)) and not (col == "path" and all(map(_is_whole, items))):
        raise _BadList(col, text)  # a path is grid cells or a tour's city ids
    return items


def _bad_value_sql(c: str, col: str) -> tuple[str, str]:
    """An SQL condition true for a value of column `col` (named `c` in the query) that acokit
    never writes, and what the column holds instead."""
    null = col in ADDED_COLUMNS  # NULL in rows written before the column was added
    if col in _JSON:  # one test a WHEN: SQLite evaluates those in order (json_type needs JSON)
        return (f"CASE WHEN {c} IS NULL THEN {int(not null)} WHEN typeof({c}) != 'text' THEN 1 "
                f"WHEN NOT json_valid({c}) THEN 1 ELSE json_type({c}) != 'array' END",
                _JSON_WHAT[col])  # fmt: skip
    if col in _BOOL:
        return f"typeof({c}) != 'integer' OR {c} NOT IN (0, 1)", "0 or 1"
    types = "'integer', 'null'" if null else "'integer'"
    if col in _INT or col in _COUNT:
        return f"typeof({c}) NOT IN ({types})", "a whole number"
    if col in _TEXT:
        return f"typeof({c}) != 'text'", "text"
    return _NUMBER.format(c=c, null=", 'null'"), "a finite number or NULL"


def _spec_name(spec_json: str | None) -> str:
    try:
        return str(json.loads(spec_json or "{}").get("name", "?"))
    except (json.JSONDecodeError, AttributeError):
        return "?"


def _to_sql(col: str, value: Any) -> Any:
    if col in _JSON:
        return json.dumps(_jsonable(value))
    if col in _BOOL:
        return int(bool(value))
    if col in _INT or col in _COUNT:
        return None if value is None else int(value)
    if col in _TEXT:
        return "" if value is None else str(value)
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _jsonable(value: Any) -> Any:
    if value is None:
        return []
    out: list[Any] = []
    for v in value:
        if isinstance(v, list | tuple):
            out.append([int(u) for u in v])
        elif isinstance(v, int) and not isinstance(v, bool):  # counts stay whole numbers
            out.append(v)
        else:
            f = float(v)
            out.append(f if math.isfinite(f) else None)
    return out


def frame_from_rows(rows: list[dict[str, Any]], sql: bool = False) -> pd.DataFrame:
    """The runs DataFrame (columns `RUN_COLUMNS`): ``length`` is inf and ``gap`` NaN where
    a run failed; ``history_best`` is a list of floats (NaN before the first success)."""
    df = pd.DataFrame(rows, columns=list(RUN_COLUMNS))
    if sql:
        df["path"] = [_json_list("path", v) for v in df["path"]]
        for col in ("history_best", "history_cpu_s"):  # not a string: a store without it
            df[col] = [[math.nan if x is None else x for x in _json_list(col, v)]
                       for v in df[col]]  # fmt: skip
        df["history_evaluations"] = [_json_list("history_evaluations", v)
                                     for v in df["history_evaluations"]]  # fmt: skip
    else:
        for col in ("history_cpu_s", "history_evaluations"):  # rows of an earlier acokit
            df[col] = [[] if v is None or (isinstance(v, float) and math.isnan(v)) else v
                       for v in df[col]]  # fmt: skip
    for col in _BOOL:
        df[col] = df[col].astype(bool)
    for col in _INT:
        df[col] = df[col].astype("int64")
    for col in ("length", "time_s", "optimum", "gap", "cpu_s"):
        df[col] = df[col].astype("float64")
    for col in _COUNT:  # whole numbers, NaN where a store predates them
        df[col] = df[col].astype("float64" if df[col].isna().any() else "int64")
    df.loc[~df["success"], "length"] = math.inf
    return df.reset_index(drop=True)
