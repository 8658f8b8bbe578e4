"""Grid maps: the grid, its world frame, and ASCII text rows (the map files are read by
`acokit.grid.mapfiles`).

Conventions (fixed): a point is ``(x, y)`` with x = column, y = row, ``(0, 0)`` the first row
of the file (of an image: its top row). ``Grid.free[y, x]`` is True on a passable cell. A grid
with a `Frame` also lies in a world frame in metres, y up (ROS's map frame); conversions
between world points and cells happen only at the boundary (`Grid.to_cell`, `Grid.to_world`).
"""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import numpy as np

from acokit.errors import ConfigError, MapError
from acokit.limits import read_file

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW#")
MAX_SIDE = 8192
MAX_CELLS = 1 << 24
#: What `Grid.for_robot` does with cells of unknown occupancy (the grey of a SLAM map).
UNKNOWN_POLICIES = ("blocked", "free")
#: Slack on distances measured in cells, so that decimal metres (0.15 m at 0.05 m a cell) land
#: on the cell count they name rather than a hair below it.
EPS = 1e-9


@attrs.frozen
class Frame:
    """Where a grid lies in a world frame (a ROS map's ``map`` frame): ``resolution`` metres
    per cell, ``origin`` the world (x, y) of the lower-left corner of the lower-left cell (the
    first column of the grid's last row). World y grows upwards, grid rows downwards.
    """

    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)

    def __attrs_post_init__(self) -> None:
        res = self.resolution
        if (
            isinstance(res, bool)
            or not isinstance(res, int | float)
            or not (math.isfinite(res) and res > 0)
        ):
            raise MapError(f"'resolution' must be a number of metres per cell > 0: {res!r}")
        ox, oy = self.origin
        if not all(isinstance(v, int | float) and math.isfinite(v) for v in (ox, oy)):
            raise MapError(f"'origin' must be two finite numbers (x, y) in metres: {self.origin!r}")
        object.__setattr__(self, "resolution", float(res))
        object.__setattr__(self, "origin", (float(ox), float(oy)))


@attrs.frozen(eq=False)
class Grid:
    """A rectangular map of free and blocked cells.

    Attributes:
        free: ``(height, width)`` bool, True on a passable cell.
        name: the map's name in messages (its file name when read from one).
        frame: where the cells lie in metres (a ROS map's resolution and origin), or None.
        unknown: ``(height, width)`` bool, cells of unknown occupancy (a SLAM map's grey):
            blocked as read, never obstacles of their own (see `for_robot`); None: no such cells.
        inflated: ``(height, width)`` bool, free cells blocked by `for_robot`'s inflation.
        inflation: the radius `for_robot` inflated obstacles by, in cells (0: none).
    """

    free: np.ndarray
    name: str = "grid"
    frame: Frame | None = None
    unknown: np.ndarray | None = None
    inflated: np.ndarray | None = None
    inflation: float = 0.0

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
        for field in ("unknown", "inflated"):
            mask = getattr(self, field)
            if mask is not None:
                mask = np.ascontiguousarray(mask, dtype=bool)
                if mask.shape != free.shape:
                    raise MapError(f"map '{self.name}' {field} mask must have the map's shape "
                                   f"{free.shape}: {mask.shape}")  # fmt: skip
                object.__setattr__(self, field, mask)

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
        """Whether ``point`` is inside the map on a free cell.

        Args:
            point: ``(x, y)``.

        Returns:
            True for a free cell on the map.
        """
        x, y = point
        return 0 <= x < self.width and 0 <= y < self.height and bool(self.free[y, x])

    def check_point(self, what: str, point: tuple[int, int]) -> None:
        """Raise MapError unless ``point`` is inside the map on a free cell.

        Args:
            what: the point's name in the message (``"start"``, ``"goal"``).
            point: ``(x, y)``.

        Raises:
            MapError: the point is off the map or on a blocked cell.
        """
        x, y = point
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise MapError(
                f"{what} ({x}, {y}) is outside map '{self.name}' "
                f"(x in 0..{self.width - 1}, y in 0..{self.height - 1})"
            )
        if not self.free[y, x]:
            why, hint = self._why_blocked(x, y)
            raise MapError(f"{what} ({x}, {y}){self._where(x, y)} {why} of map "
                           f"'{self.name}'{hint}")  # fmt: skip

    def _where(self, x: int, y: int) -> str:
        if self.frame is None:
            return ""
        wx, wy = self.to_world([(x, y)])[0]
        return f" (cell centre ({wx:g}, {wy:g}) m)"

    def _why_blocked(self, x: int, y: int) -> tuple[str, str]:
        """Why a cell is blocked, and a hint (may be empty), for `check_point`."""
        if self.inflated is not None and self.inflated[y, x]:
            nx, ny = self._nearest_obstacle(x, y)
            return (f"is within the robot radius {self._radius_text()} of the obstacle cell "
                    f"({nx}, {ny})", " (inflated)")  # fmt: skip
        if self.unknown is not None and self.unknown[y, x]:
            return ("is on a cell of unknown occupancy",
                    " (blocked: unknown='free', --unknown free, opens such cells)")  # fmt: skip
        return "is on an obstacle", ""

    def _radius_text(self) -> str:
        if self.frame is None:
            return f"{self.inflation:g} cells"
        return f"{self.inflation * self.frame.resolution:g} m ({self.inflation:g} cells)"

    def occupied(self) -> np.ndarray:
        """``(height, width)`` bool: the obstacles themselves, neither unknown cells nor cells
        blocked only by inflation.

        Returns:
            ``(height, width)`` bool, True on obstacles.
        """
        blocked = ~self.free
        for mask in (self.unknown, self.inflated):
            if mask is not None:
                blocked &= ~mask
        return blocked

    def _nearest_obstacle(self, x: int, y: int) -> tuple[int, int]:
        r = math.ceil(self.inflation + EPS)
        y0, x0 = max(0, y - r), max(0, x - r)
        ys, xs = np.nonzero(self.occupied()[y0 : y + r + 1, x0 : x + r + 1])
        k = int(np.argmin((ys + y0 - y) ** 2 + (xs + x0 - x) ** 2))
        return int(xs[k] + x0), int(ys[k] + y0)

    def for_robot(self, radius: float = 0.0, unknown: str = "blocked") -> Grid:
        """The map a round robot of ``radius`` cells plans on, built from the map as read.

        Cells of unknown occupancy become blocked or free (``unknown``); then every cell whose
        centre lies at a Euclidean distance ``<= radius`` (cells, centre to centre) from the
        centre of an occupied cell is blocked, as a costmap's inflation does for the robot's
        inscribed radius (``scipy.ndimage.distance_transform_edt``). Only occupied cells
        inflate: unknown cells and the map's border do not. A distance within `EPS` of the
        radius counts as inside. Calling it again starts from the map as read, not from the
        last result.

        Args:
            radius: the robot's radius in cells (finite, >= 0).
            unknown: ``"blocked"`` or ``"free"``.

        Returns:
            A new grid; this one is left as it is.

        Raises:
            ConfigError: ``unknown`` is neither, or ``radius`` is negative or not finite.
        """
        if unknown not in UNKNOWN_POLICIES:
            raise ConfigError(f"'unknown' must be one of {', '.join(UNKNOWN_POLICIES)}: "
                              f"{unknown!r}")  # fmt: skip
        if (
            isinstance(radius, bool)
            or not isinstance(radius, int | float)
            or not (math.isfinite(radius) and radius >= 0)
        ):
            raise ConfigError(f"'inflate' must be a finite distance >= 0: {radius!r}")
        occupied = self.occupied()
        unknown_cells = self.unknown if self.unknown is not None else np.zeros_like(occupied)
        free = ~occupied & ~unknown_cells if unknown == "blocked" else ~occupied
        inflated = None
        if radius > 0 and occupied.any():
            from scipy.ndimage import distance_transform_edt

            near = distance_transform_edt(~occupied) <= radius + EPS
            inflated = free & near
            free = free & ~near
        return attrs.evolve(self, free=free, inflated=inflated, inflation=float(radius))

    def to_cell(self, point: tuple[float, float], what: str = "point") -> tuple[int, int]:
        """The cell ``(x, y)`` (column, row from the top) holding the world point ``point``
        (metres, y up): column ``floor((px - ox) / resolution)``, row ``height - 1 -
        floor((py - oy) / resolution)``. A point on a cell edge belongs to the cell to its
        right and above it (within `EPS` cells, for decimal rounding).

        Args:
            point: world ``(x, y)`` in metres.
            what: the point's name in the message.

        Returns:
            The cell ``(x, y)``.

        Raises:
            MapError: the map has no resolution, or the point lies off the map.
        """
        frame = self._frame(what)
        px, py = point
        res, (ox, oy) = frame.resolution, frame.origin
        i = math.floor((px - ox) / res + EPS)
        j = math.floor((py - oy) / res + EPS)
        if not (0 <= i < self.width and 0 <= j < self.height):
            raise MapError(
                f"{what} ({px:g}, {py:g}) m is outside map '{self.name}' (x in "
                f"[{ox:g}, {ox + self.width * res:g}), y in [{oy:g}, {oy + self.height * res:g}) m)"
            )
        return i, self.height - 1 - j

    def to_world(self, cells) -> np.ndarray:
        """``(n, 2)`` world (x, y) in metres of the centres of cells ``(x, y)``:
        ``origin + (x + 0.5, height - y - 0.5) * resolution``.

        Args:
            cells: ``(n, 2)`` cells ``(x, y)``.

        Returns:
            ``(n, 2)`` float64 world points in metres.
        """
        frame = self._frame("a cell")
        xy = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        col, row = xy[:, 0], xy[:, 1]
        res, (ox, oy) = frame.resolution, frame.origin
        return np.stack([ox + (col + 0.5) * res, oy + (self.height - row - 0.5) * res], axis=1)

    def _frame(self, what: str) -> Frame:
        if self.frame is None:
            raise MapError(f"map '{self.name}' has no resolution and origin: {what} must be "
                           f"given in cells")  # fmt: skip
        return self.frame

    @classmethod
    def from_array(cls, blocked: np.ndarray, name: str = "array") -> Grid:
        """From an array whose truthy cells are obstacles (occupancy-grid convention).

        Args:
            blocked: a 2-D bool or numeric array, one entry per cell, row 0 at the top.
            name: the map's name.

        Returns:
            The grid.

        Raises:
            MapError: the array is not 2-D, not boolean or numeric, or holds NaN or inf.
        """
        arr = np.asarray(blocked)
        if arr.dtype.kind not in "biuf":
            raise MapError(f"map array '{name}' must be boolean or numeric: dtype {arr.dtype}")
        if arr.dtype.kind == "f" and not np.isfinite(arr).all():
            raise MapError(f"map array '{name}' must not contain NaN or inf")
        return cls(free=arr == 0, name=name)

    @classmethod
    def from_ascii(cls, text: str, name: str = "ascii") -> Grid:
        """From rows of characters: ``. G S`` passable, ``@ O T W #`` blocked.

        Args:
            text: the rows, one per line, all of one length.
            name: the map's name.

        Returns:
            The grid.

        Raises:
            MapError: no rows, too many cells, rows of different lengths, or an unknown
                character.
        """
        rows = [line.rstrip("\r") for line in text.strip("\n").split("\n")]
        return cls(free=_parse_rows(rows, name, first_line=1), name=name)

    def to_ascii(self) -> str:
        """The map as ASCII rows (the format [`from_ascii`][acokit.Grid.from_ascii] reads).

        Returns:
            One line per row, ``.`` free and ``@`` blocked.
        """
        return "\n".join("".join("." if c else "@" for c in row) for row in self.free)

    def to_movingai(self) -> str:
        """The map as a Moving AI ``.map`` file's text (octile).

        Returns:
            The header and the rows.
        """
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
    one); a missing, unreadable, too large or undecodable file is one MapError."""
    data = read_file(path, what, MapError)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MapError(f"{what} file {path} is not UTF-8 text (byte {exc.start}): "
                       f"{exc.reason}") from None  # fmt: skip
