"""Whether the process that holds a run's claim or a tune still runs, across host names and
containers.

A holder is named by a token ``WHERE:PID:START``: where it runs (host name, the kernel's boot id
and the PID namespace: the processes that share these see each other's pids), its pid and its
start time (so that a reused pid is not mistaken for it). A holder from here is alive while that
process runs, which psutil answers at once, also right after a ``kill -9``. A holder from
elsewhere (another container on a shared volume, the same container restarted under a new host
name) cannot be looked up: it is alive while its heartbeat, a time stamp it refreshes from a
thread (`Heartbeat`), is younger than `stale_s` seconds. So a killed sweep or tune is taken over
from anywhere, and a live one is respected from anywhere.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path

#: For tests: where this process says it runs (as a process in another container would).
HOST_ENV = "ACOKIT_HOST_ID"
#: Seconds without a heartbeat after which a holder from elsewhere counts as dead.
STALE_ENV = "ACOKIT_STALE_S"
STALE_S = 30.0
#: Heartbeats per `stale_s`: a holder is taken for dead only after this many missed beats.
BEATS_PER_STALE = 10


def stale_s() -> float:
    """``$ACOKIT_STALE_S`` if it is a positive number, else `STALE_S`."""
    try:
        seconds = float(os.environ.get(STALE_ENV, STALE_S))
    except ValueError:
        return STALE_S
    return seconds if math.isfinite(seconds) and seconds > 0 else STALE_S


def where() -> str:
    """Where this process runs (``$ACOKIT_HOST_ID`` for tests)."""
    return os.environ.get(HOST_ENV) or _where()


@functools.cache
def _where() -> str:
    parts = [socket.gethostname().replace(":", "_")]
    with contextlib.suppress(OSError):
        parts.append(Path("/proc/sys/kernel/random/boot_id").read_text().strip()[:8])
    with contextlib.suppress(OSError):
        parts.append(str(os.stat("/proc/self/ns/pid").st_ino))
    return "/".join(parts)


@functools.cache
def _token(place: str, pid: int) -> str:
    import psutil

    return f"{place}:{pid}:{psutil.Process(pid).create_time():.3f}"


def owner(pid: int | None = None) -> str:
    """The token of this process (or of process ``pid`` here)."""
    return _token(where(), os.getpid() if pid is None else pid)


def alive(token: str, beat: float | None) -> bool:
    """Whether the holder ``token``, whose last heartbeat was at ``beat`` (a `time.time()`;
    None: none recorded), still runs."""
    import psutil

    try:
        place, pid, started = token.rsplit(":", 2)
    except ValueError:
        return False
    if place == where():
        try:
            return f"{psutil.Process(int(pid)).create_time():.3f}" == started
        except (psutil.Error, ValueError):
            return False
    return beat is not None and time.time() - float(beat) < stale_s()


class Heartbeat:
    """Calls ``beat`` every `stale_s` / `BEATS_PER_STALE` seconds from a daemon thread until
    `stop`. The holder writes its first beat itself, with its claim or lock. A beat that fails
    (a store locked for long) is tried again at the next one; only a holder silent for all of
    `stale_s` counts as dead, and then its runs are redone, never lost."""

    def __init__(self, beat: Callable[[], None]) -> None:
        self._beat, self._stop = beat, threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="acokit-heartbeat")
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(stale_s() / BEATS_PER_STALE):
            with contextlib.suppress(Exception):
                self._beat()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
