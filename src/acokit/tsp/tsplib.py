"""TSPLIB files: symmetric ``.tsp`` instances with coordinates and ``.opt.tour`` tours.

Distances follow the TSPLIB 95 rules exactly (integers, stored as float64):

* ``EUC_2D``: ``nint(sqrt(dx^2 + dy^2))`` with ``nint(x) = (int)(x + 0.5)``;
* ``CEIL_2D``: ``ceil(sqrt(dx^2 + dy^2))``;
* ``ATT`` (pseudo-Euclidean): ``r = sqrt((dx^2 + dy^2) / 10)``, ``t = nint(r)``,
  ``d = t + 1 if t < r else t``;
* ``GEO``: coordinates are ``DDD.MM`` (degrees, minutes); with ``PI = 3.141592`` and
  ``RRR = 6378.388``, ``lat = PI * (deg + 5 * min / 3) / 180`` where ``deg`` is the
  integer part (truncated, as in the TSPLIB FAQ's code and Concorde; the published optima,
  e.g. ulysses16 = 6859, follow it) and ``d = (int)(RRR * acos(0.5 * ((1 + q1) * q2 -
  (1 - q1) * q3)) + 1)``; latitudes (x) must lie in -90..90 degrees and longitudes (y) in
  -180..180 after that conversion.

Every tour length must be an exact whole number in float64, so coordinates are refused when
``n`` times the largest possible distance (the diagonal of their bounding box) reaches
``2^53``: sums of distances stay exact, 2-opt's gains are exact, and no square overflows.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import attrs
import numpy as np

from acokit.errors import MapError
from acokit.limits import read_file

EDGE_WEIGHT_TYPES = ("EUC_2D", "CEIL_2D", "ATT", "GEO")
GEO_PI = 3.141592
GEO_RRR = 6378.388
#: Largest instance read: the full distance matrix takes 8 n^2 bytes (800 MB at this size).
MAX_CITIES = 10_000
#: Tour lengths (sums of n whole-number distances) are exact in float64 below this.
EXACT_LIMIT = 2.0**53
#: (latitude, longitude) bounds of GEO coordinates, in degrees after the DDD.MM conversion.
GEO_BOUNDS = ((-90.0, 90.0), (-180.0, 180.0))
_KEY = re.compile(r"^\s*([A-Z_0-9]+)\s*:\s*(.*?)\s*$")


@attrs.frozen(eq=False)
class Instance:
    """A symmetric TSP instance.

    Attributes:
        name: the instance's NAME (or the file stem).
        edge_weight_type: one of `EDGE_WEIGHT_TYPES`.
        coords: ``(n, 2)`` float64 coordinates of cities 1..n (row i is TSPLIB city i + 1).
        comment: the COMMENT line, if any.
        path: the file it came from, if any.
    """

    name: str
    edge_weight_type: str
    coords: np.ndarray
    comment: str = ""
    path: Path | None = None

    @property
    def n(self) -> int:
        return int(self.coords.shape[0])

    def distances(self) -> np.ndarray:
        """``(n, n)`` float64 TSPLIB distance matrix (whole numbers, zero diagonal)."""
        return distance_matrix(self.coords, self.edge_weight_type, str(self.path or self.name))


def distance_matrix(
    coords: np.ndarray, edge_weight_type: str, where: str = "coordinates"
) -> np.ndarray:
    """``(n, n)`` float64 TSPLIB distances between ``(n, 2)`` coordinates.

    Raises:
        MapError: (naming ``where``) coordinates outside the GEO ranges, or so far apart that
            tour lengths would not be exact (see the module docstring).
    """
    if edge_weight_type not in EDGE_WEIGHT_TYPES:
        raise MapError(
            f"EDGE_WEIGHT_TYPE must be one of {', '.join(EDGE_WEIGHT_TYPES)}: {edge_weight_type!r}"
        )
    coords = np.asarray(coords, dtype=np.float64)
    check_coords(coords, edge_weight_type, where)
    if edge_weight_type == "GEO":
        d = _geo(coords)
    else:
        dx = coords[:, None, 0] - coords[None, :, 0]
        dy = coords[:, None, 1] - coords[None, :, 1]
        squared = dx * dx + dy * dy
        if edge_weight_type == "EUC_2D":
            d = np.floor(np.sqrt(squared) + 0.5)
        elif edge_weight_type == "CEIL_2D":
            d = np.ceil(np.sqrt(squared))
        else:  # ATT
            r = np.sqrt(squared / 10.0)
            t = np.floor(r + 0.5)
            d = np.where(t < r, t + 1.0, t)
    np.fill_diagonal(d, 0.0)
    return d


def check_coords(coords: np.ndarray, edge_weight_type: str, where: str = "coordinates") -> None:
    """Raise MapError unless ``(n, 2)`` coordinates are finite and suit ``edge_weight_type``."""
    if not np.isfinite(coords).all():
        raise MapError(f"{where}: coordinates must be finite numbers")
    if edge_weight_type == "GEO":
        for axis, (name, (low, high)) in enumerate(zip(("latitude", "longitude"), GEO_BOUNDS,
                                                        strict=True)):  # fmt: skip
            degrees = _geo_degrees(coords[:, axis])
            bad = np.flatnonzero((degrees < low) | (degrees > high))
            if bad.size:
                raise MapError(
                    f"{where}: GEO {name} of city {bad[0] + 1} must be in {low:g}..{high:g} "
                    f"degrees (DDD.MM): {coords[bad[0], axis]:g}"
                )
        return
    n = coords.shape[0]
    span = np.ptp(coords, axis=0) if n else np.zeros(2)
    diagonal = math.hypot(float(span[0]), float(span[1]))
    if n * (diagonal + 1.0) >= EXACT_LIMIT:
        raise MapError(
            f"{where}: coordinates too far apart for exact tour lengths: the cities span "
            f"{diagonal:.3g}, and {n} cities x the largest distance must stay below 2^53, "
            f"so at most {EXACT_LIMIT / n - 1:.3g}"
        )


def _geo_degrees(values: np.ndarray) -> np.ndarray:
    """DDD.MM -> degrees, the integer part truncated as TSPLIB does."""
    deg = np.trunc(values)
    return deg + 5.0 * (values - deg) / 3.0


def _geo_radians(values: np.ndarray) -> np.ndarray:
    return GEO_PI * _geo_degrees(values) / 180.0


def _geo(coords: np.ndarray) -> np.ndarray:
    lat, lon = _geo_radians(coords[:, 0]), _geo_radians(coords[:, 1])
    q1 = np.cos(lon[:, None] - lon[None, :])
    q2 = np.cos(lat[:, None] - lat[None, :])
    q3 = np.cos(lat[:, None] + lat[None, :])
    inner = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
    return np.trunc(GEO_RRR * np.arccos(inner) + 1.0)


def tour_length(tour: np.ndarray, dist: np.ndarray) -> float:
    """Length of the closed tour (0-based city ids, ``(n,)``) under ``dist`` ``(n, n)``."""
    tour = np.asarray(tour, dtype=np.int64)
    return float(dist[tour, np.roll(tour, -1)].sum())


def read_tsp(path: str | Path) -> Instance:
    """Read a TSPLIB ``.tsp`` file of TYPE TSP with a NODE_COORD_SECTION.

    Raises:
        MapError: missing file, unsupported type, or a malformed line (named by number).
    """
    path = Path(path)
    lines = _lines(path)
    header, body, start = _header(path, lines, sections=("NODE_COORD_SECTION",))
    kind = (header.get("TYPE", "TSP").split() or [""])[0]
    if kind != "TSP":
        raise MapError(f"{path}: TYPE must be TSP (symmetric), got {kind!r}")
    ewt = header.get("EDGE_WEIGHT_TYPE")
    if ewt == "EXPLICIT":
        raise MapError(f"{path}: EDGE_WEIGHT_TYPE EXPLICIT (a distance matrix, "
                       f"EDGE_WEIGHT_FORMAT {header.get('EDGE_WEIGHT_FORMAT', '?')}) is not "
                       f"supported: acokit reads cities by coordinates, EDGE_WEIGHT_TYPE "
                       f"{', '.join(EDGE_WEIGHT_TYPES)}")  # fmt: skip
    if ewt not in EDGE_WEIGHT_TYPES:
        raise MapError(
            f"{path}: EDGE_WEIGHT_TYPE must be one of {', '.join(EDGE_WEIGHT_TYPES)}, got {ewt!r}"
        )
    n = _dimension(path, header)
    if body != "NODE_COORD_SECTION":
        raise MapError(f"{path}: no NODE_COORD_SECTION" + (f" (got {body})" if body else ""))
    coords = _coords(path, lines, start, n)
    check_coords(coords, ewt, str(path))
    return Instance(
        name=header.get("NAME", path.stem) or path.stem,
        edge_weight_type=ewt,
        coords=coords,
        comment=header.get("COMMENT", ""),
        path=path,
    )


def read_tour(path: str | Path, n: int | None = None) -> np.ndarray:
    """Read a TSPLIB ``.opt.tour`` file: ``(n,)`` int64 0-based city ids in tour order.

    Args:
        n: the instance's number of cities, to check the tour against.

    Raises:
        MapError: malformed file, or the tour is not a permutation of ``1..n``.
    """
    path = Path(path)
    lines = _lines(path)
    header, body, start = _header(path, lines, sections=("TOUR_SECTION",))
    if body != "TOUR_SECTION":
        raise MapError(f"{path}: no TOUR_SECTION" + (f" (got {body})" if body else ""))
    dim = _dimension(path, header) if "DIMENSION" in header else n
    ids: list[int] = []
    for number, line in enumerate(lines[start:], start=start + 1):
        words = line.split()
        if words == ["EOF"] or (words and words[0] == "-1"):
            break
        for word in words:
            if word == "-1":
                break
            try:
                ids.append(int(word))
            except ValueError:
                raise MapError(
                    f"{path} line {number}: city id must be a whole number: {word!r}"
                ) from None
    return _checked_tour(path, np.array(ids, dtype=np.int64), dim if n is None else n)


def _checked_tour(path: Path, ids: np.ndarray, n: int | None) -> np.ndarray:
    n = ids.size if n is None else n
    if ids.size == 0:
        raise MapError(f"{path}: tour is empty")
    if ids.size != n:
        raise MapError(f"{path}: tour has {ids.size} cities, expected {n}")
    if n and (ids.min() < 1 or ids.max() > n or np.unique(ids).size != n):
        raise MapError(f"{path}: tour must visit each city 1..{n} exactly once")
    return ids - 1


def _lines(path: Path) -> list[str]:
    """The file's lines; a UTF-8 byte-order mark (editors on Windows write one) dropped."""
    data = read_file(path, "TSPLIB", MapError)
    lines = data.decode("utf-8-sig", errors="replace").splitlines()
    if not any(line.strip() for line in lines):
        raise MapError(f"{path}: file is empty")
    return lines


def _header(
    path: Path, lines: list[str], sections: tuple[str, ...]
) -> tuple[dict[str, str], str | None, int]:
    """Header keys, the data section met (or None) and the index of its first line."""
    header: dict[str, str] = {}
    for index, line in enumerate(lines):
        text = line.strip()
        if not text:
            continue
        word = text.split()[0].rstrip(":")
        if word in sections or (word.endswith("_SECTION") and word == text.rstrip(":")):
            return header, word, index + 1  # the caller refuses a section it does not read
        if word == "EOF":
            break
        match = _KEY.match(text)
        if not match:
            raise MapError(f"{path} line {index + 1}: expected 'KEY : VALUE', got {text[:60]!r}")
        key, value = match.groups()
        if key.endswith("_SECTION"):
            raise MapError(f"{path} line {index + 1}: unsupported section {key}")
        header[key] = value
    return header, None, len(lines)


def _dimension(path: Path, header: dict[str, str]) -> int:
    raw = header.get("DIMENSION")
    if raw is None:
        raise MapError(f"{path}: no DIMENSION")
    try:
        n = int(raw)
    except ValueError:
        raise MapError(f"{path}: DIMENSION must be a whole number: {raw!r}") from None
    if not 3 <= n <= MAX_CITIES:
        raise MapError(f"{path}: DIMENSION must be in 3..{MAX_CITIES}: {n}")
    return n


def _coords(path: Path, lines: list[str], start: int, n: int) -> np.ndarray:
    coords = np.full((n, 2), np.nan)
    seen = np.zeros(n, dtype=bool)
    for number, line in enumerate(lines[start:], start=start + 1):
        words = line.split()
        if not words:
            continue
        if words[0] == "EOF" or words[0].endswith("_SECTION"):
            break
        city, xy = _coord_line(path, number, words, n)
        if seen[city]:
            raise MapError(f"{path} line {number}: city {city + 1} is listed twice")
        seen[city] = True
        coords[city] = xy
    if not seen.all():
        missing = np.flatnonzero(~seen)[:5] + 1
        raise MapError(
            f"{path}: NODE_COORD_SECTION lacks {int((~seen).sum())} of {n} cities "
            f"(e.g. {', '.join(map(str, missing))})"
        )
    return coords


def _coord_line(path: Path, number: int, words: list[str], n: int) -> tuple[int, tuple]:
    if len(words) != 3:
        raise MapError(f"{path} line {number}: expected 'id x y', got {len(words)} fields")
    try:
        city = int(words[0])
        x, y = float(words[1]), float(words[2])
    except ValueError:
        raise MapError(
            f"{path} line {number}: expected 'id x y' numbers: {' '.join(words)!r}"
        ) from None
    if not 1 <= city <= n:
        raise MapError(f"{path} line {number}: city id must be in 1..{n}: {city}")
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MapError(f"{path} line {number}: coordinates must be finite: {x}, {y}")
    return city - 1, (x, y)
