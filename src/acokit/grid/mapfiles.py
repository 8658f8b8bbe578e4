"""Map and scenario files: a ROS map_server ``.yaml`` or a plain image (through
`acokit.grid.rosmap`), a Moving AI ``.map`` or ASCII rows, and Moving AI ``.scen`` scenarios.
"""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import numpy as np

from acokit.errors import MapError
from acokit.grid import rosmap
from acokit.grid.maps import MAX_SIDE, Grid, _parse_rows, _read_text


def read_map(path: str | Path) -> Grid:
    """Read a map file: a ROS map_server ``.yaml`` (with its image) or a plain ``.pgm``/``.png``
    image (`acokit.grid.rosmap`), else a Moving AI ``.map`` file; a text file without the
    Moving AI header is read as ASCII rows.

    Args:
        path: the map file.

    Returns:
        The grid, named after the file.

    Raises:
        MapError: the file is missing, too large or not a map of a known format.
    """
    path = Path(path)
    if path.suffix.lower() in rosmap.YAML_SUFFIXES + rosmap.IMAGE_SUFFIXES:
        return rosmap.read_occupancy(path).grid()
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
    """Read a Moving AI ``.scen`` file (``version 1`` then tab-separated lines).

    Args:
        path: the ``.scen`` file.

    Returns:
        One scenario per line, in file order.

    Raises:
        MapError: no ``version`` line, a line without 9 fields or with a non-numeric field or
            a negative optimal length, or no scenario line.
    """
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
            raise MapError(
                f"scenario file {path} line {number} has {len(fields)} fields, expected 9"
            )
        try:
            b, w, h, sx, sy, gx, gy = (int(f) for f in fields[:1] + fields[2:8])
            opt = float(fields[8])
        except ValueError:
            raise MapError(f"scenario file {path} line {number} has a non-numeric field") from None
        if not (math.isfinite(opt) and opt >= 0):
            raise MapError(f"scenario file {path} line {number}: optimal length must be a "
                           f"finite number >= 0: {fields[8]!r}")  # fmt: skip
        scenarios.append(Scenario(fields[1], w, h, (sx, sy), (gx, gy), opt, b))
    if not scenarios:  # would be an experiment of 0 runs, reported as done
        raise MapError(f"scenario file {path} has no scenario lines after its 'version' line")
    return scenarios
