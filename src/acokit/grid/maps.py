"""Grid maps and scenarios: Moving AI ``.map``/``.scen`` files, ASCII text, numpy arrays.

Conventions (fixed): a point is ``(x, y)`` with x = column, y = row, ``(0, 0)`` the first row
of the file. ``Grid.free[y, x]`` is True on a passable cell.
"""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import numpy as np

from acokit.errors import MapError

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW#")
MAX_SIDE = 8192
MAX_CELLS = 1 << 24


@attrs.frozen(eq=False)
class Grid:
    """A rectangular map of free and blocked cells."""

    free: np.ndarray
    name: str = "grid"

    def __attrs_post_init__(self) -> None:
        free = np.asarray(self.free)
        if free.ndim != 2:
            raise MapError(f"map '{self.name}' must be 2-D: got {free.ndim} dimensions")
        h, w = free.shape
        if h < 1 or w < 1 or h > MAX_SIDE or w > MAX_SIDE or h * w > MAX_CELLS:
            raise MapError(
                f"map '{self.name}' size must be 1..{MAX_SIDE} per side and at most "
                f"{MAX_CELLS} cells: {w}x{h}"
            )
        object.__setattr__(self, "free", np.ascontiguousarray(free, dtype=bool))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Grid) and np.array_equal(self.free, other.free)

    __hash__ = None  # type: ignore[assignment]

    @property
    def width(self) -> int:
        return self.free.shape[1]

    @property
    def height(self) -> int:
        return self.free.shape[0]

    def is_free(self, point: tuple[int, int]) -> bool:
        x, y = point
        return 0 <= x < self.width and 0 <= y < self.height and bool(self.free[y, x])

    def check_point(self, what: str, point: tuple[int, int]) -> None:
        """Raise MapError unless ``point`` is inside the map on a free cell."""
        x, y = point
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise MapError(
                f"{what} ({x}, {y}) is outside map '{self.name}' "
                f"(x in 0..{self.width - 1}, y in 0..{self.height - 1})"
            )
        if not self.free[y, x]:
            raise MapError(f"{what} ({x}, {y}) is on an obstacle of map '{self.name}'")

    @classmethod
    def from_array(cls, blocked: np.ndarray, name: str = "array") -> Grid:
        """From an array whose truthy cells are obstacles (occupancy-grid convention)."""
        arr = np.asarray(blocked)
        if arr.dtype.kind not in "biuf":
            raise MapError(f"map array '{name}' must be boolean or numeric: dtype {arr.dtype}")
        if arr.dtype.kind == "f" and not np.isfinite(arr).all():
            raise MapError(f"map array '{name}' must not contain NaN or inf")
        return cls(free=arr == 0, name=name)

    @classmethod
    def from_ascii(cls, text: str, name: str = "ascii") -> Grid:
        """From rows of characters: ``. G S`` passable, ``@ O T W #`` blocked."""
        rows = [line.rstrip("\r") for line in text.strip("\n").split("\n")]
        return cls(free=_parse_rows(rows, name, first_line=1), name=name)

    def to_ascii(self) -> str:
        return "\n".join("".join("." if c else "@" for c in row) for row in self.free)

    def to_movingai(self) -> str:
        return f"type octile\nheight {self.height}\nwidth {self.width}\nmap\n{self.to_ascii()}\n"


def _parse_rows(rows: list[str], name: str, first_line: int) -> np.ndarray:
    if not rows or not rows[0]:
        raise MapError(f"map '{name}' has no rows")
    width = len(rows[0])
    if width > MAX_SIDE or len(rows) > MAX_SIDE or width * len(rows) > MAX_CELLS:
        raise MapError(f"map '{name}' size must be 1..{MAX_SIDE} per side and at most "
                       f"{MAX_CELLS} cells: {width}x{len(rows)}")  # fmt: skip
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapError(
                f"map '{name}' line {first_line + i} has {len(row)} cells, expected {width}"
            )
        bad = set(row) - PASSABLE - BLOCKED
        if bad:
            raise MapError(
                f"map '{name}' line {first_line + i} has unknown character {sorted(bad)[0]!r} "
                f"(passable: . G S; blocked: @ O T W #)"
            )
    cells = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(len(rows), width)
    return np.isin(cells, np.frombuffer("".join(sorted(PASSABLE)).encode(), dtype=np.uint8))


def _read_text(path: Path, what: str) -> str:
    """The file as text: UTF-8, a leading byte-order mark dropped (editors on Windows write
    one); a missing, unreadable or undecodable file is one MapError."""
    try:
        return path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise MapError(f"{what} file not found: {path}") from None
    except IsADirectoryError:
        raise MapError(f"{what} path is a directory, not a file: {path}") from None
    except OSError as exc:
        raise MapError(f"{what} file {path} cannot be read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise MapError(f"{what} file {path} is not UTF-8 text (byte {exc.start}): "
                       f"{exc.reason}") from None  # fmt: skip
    except ValueError as exc:  # a NUL byte in the name
        raise MapError(f"{what} file name {str(path)!r} cannot be used: {exc}") from None


def read_map(path: str | Path) -> Grid:
    """Read a Moving AI ``.map`` file; a file without the header is read as ASCII rows."""
    path = Path(path)
    text = _read_text(path, "map")
    lines = text.split("\n")
    if not lines[0].startswith("type"):
        return Grid.from_ascii(text, name=path.name)
    return Grid(free=_parse_movingai(lines, path.name), name=path.name)


def _parse_movingai(lines: list[str], name: str) -> np.ndarray:
    header: dict[str, str] = {}
    for line in lines[:4]:
        key, _, value = line.strip().partition(" ")
        header[key] = value.strip()
        if key == "map":
            break
    if list(header) != ["type", "height", "width", "map"]:
        raise MapError(
            f"map '{name}' header must be 'type', 'height H', 'width W', 'map': got {list(header)}"
        )
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapError(
            f"map '{name}' height and width must be whole numbers: "
            f"{header['height']!r}, {header['width']!r}"
        ) from None
    if height < 1 or width < 1 or height > MAX_SIDE or width > MAX_SIDE:
        raise MapError(f"map '{name}' size must be 1..{MAX_SIDE} per side: {width}x{height}")
    rows = [line.rstrip("\r") for line in lines[4:]]
    while rows and not rows[-1]:
        rows.pop()
    if len(rows) != height:
        raise MapError(f"map '{name}' has {len(rows)} rows, header says height {height}")
    free = _parse_rows(rows, name, first_line=5)
    if free.shape[1] != width:
        raise MapError(f"map '{name}' rows have {free.shape[1]} cells, header says width {width}")
    return free


@attrs.frozen
class Scenario:
    """One line of a Moving AI ``.scen`` file."""

    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    bucket: int = 0


def read_scenarios(path: str | Path) -> list[Scenario]:
    """Read a Moving AI ``.scen`` file (``version 1`` then tab-separated lines)."""
    path = Path(path)
    lines = _read_text(path, "scenario").splitlines()
    if not lines or not lines[0].startswith("version"):
        raise MapError(f"scenario file {path} must start with a 'version' line")
    scenarios = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != 9:
            raise MapError(f"scenario file {path} line {number} has {len(fields)} fields, expected 9")
        try:
            b, w, h, sx, sy, gx, gy = (int(f) for f in fields[:1] + fields[2:8])
            opt = float(fields[8])
        except ValueError:
            raise MapError(f"scenario file {path} line {number} has a non-numeric field") from None
        if not (math.isfinite(opt) and opt >= 0):
            raise MapError(f"scenario file {path} line {number}: optimal length must be a "
                           f"finite number >= 0: {fields[8]!r}")  # fmt: skip
        scenarios.append(Scenario(fields[1], w, h, (sx, sy), (gx, gy), opt, b))
    return scenarios
