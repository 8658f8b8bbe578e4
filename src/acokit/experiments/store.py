"""The results store: one SQLite file (WAL mode), one row per finished run.

A run's row is keyed by ``(variant, instance, seed, budget)`` and committed as soon as the run
finishes, so an interrupted sweep (Ctrl-C, kill -9, power loss) loses at most the runs in
flight. The ``meta`` table records the hash of the spec that made the store and the acokit
version; opening the store for another spec or version is refused, never mixed.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from acokit.errors import AcokitError

#: The columns of a run row, in DataFrame order (plotting code reads these names).
RUN_COLUMNS = (
    "task", "variant", "dataset", "instance", "map", "start_x", "start_y", "goal_x", "goal_y",
    "budget", "ants", "iterations", "repetition", "seed", "success", "length", "turns",
    "time_s", "optimum", "gap", "convergence_iteration", "iterations_run", "timed_out",
    "reason", "path", "history_best",
)  # fmt: skip
REFERENCE_COLUMNS = ("dataset", "instance", "map", "optimum", "turns", "time_s")
_INT = {"task", "start_x", "start_y", "goal_x", "goal_y", "ants", "iterations", "repetition",
        "seed", "turns", "convergence_iteration", "iterations_run"}  # fmt: skip
_BOOL = {"success", "timed_out"}
_JSON = {"path", "history_best"}
_TEXT = {"variant", "dataset", "instance", "map", "budget", "reason"}


class StoreError(AcokitError):
    """A results store belongs to another spec or acokit version, or is not a store."""


def _sqltype(col: str) -> str:
    if col in _INT or col in _BOOL:
        return "INTEGER"
    if col in _JSON or col in _TEXT:
        return "TEXT"
    return "REAL"


class Store:
    """A results store file (``":memory:"`` for none). Use :meth:`open` or :meth:`read`."""

    def __init__(self, conn: sqlite3.Connection, path: str) -> None:
        self.conn, self.path = conn, path

    @classmethod
    def _connect(cls, path: str | Path) -> sqlite3.Connection:
        try:
            conn = sqlite3.connect(str(path), timeout=30.0)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"results store {path} is not an SQLite file: {exc}") from None
        return conn

    @classmethod
    def open(cls, path: str | Path, spec_hash: str, version: str, spec_json: str) -> Store:
        """Open (or create) the store of one experiment; refuse another's."""
        conn = cls._connect(path)
        try:
            cols = ", ".join(f"{c} {_sqltype(c)}" for c in RUN_COLUMNS)
            refs = ", ".join(f"{c} {_sqltype(c)}" for c in REFERENCE_COLUMNS)
            with conn:
                conn.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
                conn.execute(f"CREATE TABLE IF NOT EXISTS runs ({cols}, "
                             "PRIMARY KEY (variant, instance, seed, budget))")  # fmt: skip
                conn.execute(f"CREATE TABLE IF NOT EXISTS reference ({refs}, "
                             "PRIMARY KEY (dataset, instance))")  # fmt: skip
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
                name = json.loads(meta.get("spec", "{}")).get("name", "?")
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
        """Open an existing store for reading its results (any spec)."""
        path = Path(path)
        if not path.is_file():
            raise StoreError(f"results store not found: {path}")
        conn = cls._connect(path)
        try:
            tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master")}
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise StoreError(f"results store {path} is not an SQLite file: {exc}") from None
        if not {"meta", "runs"} <= tables:
            conn.close()
            raise StoreError(f"results store {path} is not an acokit store (no runs table)")
        return cls(conn, str(path))

    def meta(self) -> dict[str, str]:
        return dict(self.conn.execute("SELECT key, value FROM meta").fetchall())

    def spec(self) -> dict[str, Any]:
        return json.loads(self.meta().get("spec", "{}"))

    def done(self) -> set[tuple[str, str, int, str]]:
        """Keys ``(variant, instance, seed, budget)`` of the finished runs."""
        rows = self.conn.execute("SELECT variant, instance, seed, budget FROM runs")
        return {tuple(r) for r in rows}

    def add(self, row: Mapping[str, Any]) -> None:
        """Write one finished run and commit it."""
        values = [_to_sql(c, row.get(c)) for c in RUN_COLUMNS]
        marks = ", ".join("?" for _ in RUN_COLUMNS)
        with self.conn:
            self.conn.execute(f"INSERT OR REPLACE INTO runs VALUES ({marks})", values)

    def add_references(self, rows: Iterable[Mapping[str, Any]]) -> None:
        marks = ", ".join("?" for _ in REFERENCE_COLUMNS)
        with self.conn:
            self.conn.executemany(
                f"INSERT OR REPLACE INTO reference VALUES ({marks})",
                [[_to_sql(c, r.get(c)) for c in REFERENCE_COLUMNS] for r in rows],
            )

    def references(self) -> pd.DataFrame:
        rows = self.conn.execute(f"SELECT {', '.join(REFERENCE_COLUMNS)} FROM reference")
        return pd.DataFrame(rows.fetchall(), columns=list(REFERENCE_COLUMNS))

    def frame(self) -> pd.DataFrame:
        """Every run, one row each, in task order."""
        rows = self.conn.execute(f"SELECT {', '.join(RUN_COLUMNS)} FROM runs ORDER BY task")
        frame = frame_from_rows([dict(zip(RUN_COLUMNS, r, strict=True)) for r in rows], sql=True)
        frame.attrs["reference"] = self.references().to_dict("list")
        return frame

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _to_sql(col: str, value: Any) -> Any:
    if col in _JSON:
        return json.dumps(_jsonable(value))
    if col in _BOOL:
        return int(bool(value))
    if col in _INT:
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
    out = []
    for v in value:
        if isinstance(v, list | tuple):
            out.append([int(u) for u in v])
        else:
            f = float(v)
            out.append(f if math.isfinite(f) else None)
    return out


def frame_from_rows(rows: list[dict[str, Any]], sql: bool = False) -> pd.DataFrame:
    """The runs DataFrame (columns :data:`RUN_COLUMNS`): ``length`` is inf and ``gap`` NaN where
    a run failed; ``history_best`` is a list of floats (NaN before the first success)."""
    df = pd.DataFrame(rows, columns=list(RUN_COLUMNS))
    if sql:
        df["path"] = [json.loads(v) if v else [] for v in df["path"]]
        df["history_best"] = [
            [math.nan if x is None else x for x in json.loads(v)] if v else [] for v in df["history_best"]
        ]  # fmt: skip
    for col in _BOOL:
        df[col] = df[col].astype(bool)
    for col in _INT:
        df[col] = df[col].astype("int64")
    for col in ("length", "time_s", "optimum", "gap"):
        df[col] = df[col].astype("float64")
    df.loc[~df["success"], "length"] = math.inf
    return df.reset_index(drop=True)
