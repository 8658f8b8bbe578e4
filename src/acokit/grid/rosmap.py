"""ROS occupancy-grid maps: map_server YAML + image (ROS 1 map_server and ROS 2
nav2_map_server read the same files), and plain PGM/PNG images, as acokit grids.

A YAML map names its ``image`` (relative to the YAML file's folder unless absolute) and gives
``resolution`` (metres per pixel), ``origin`` ``[x, y, yaw]`` (the world pose of the lower-left
corner of the lower-left pixel), ``negate``, ``occupied_thresh``, ``free_thresh`` and
optionally ``mode`` (``trinary`` by default, ``scale``, ``raw``). Pixels are read as
nav2_map_server's ``map_io.cpp`` reads them:

- a pixel's shade is the mean of its red, green and blue values over 255 (greyscale: its
  value; 16-bit images over 65535); in ``trinary`` mode an alpha channel is averaged in too;
- its occupancy probability is ``p = 1 - shade`` (``negate``: ``p = shade``);
- ``trinary``: ``p > occupied_thresh`` occupied (100), ``p < free_thresh`` free (0), else
  unknown (-1);
- ``scale``: a pixel that is not fully opaque is unknown; otherwise as trinary, but between
  the thresholds the value is ``rint(100 * (p - free) / (occupied - free))``;
- ``raw``: the value is ``round(255 * shade)``, the pixel value itself, 0..100, unknown above
  100 (``negate`` is not applied, as in nav2).

acokit plans on cells that are free or blocked, so it classes every cell by its occupancy
probability with the YAML's thresholds, in every mode: **occupied** when ``p >
occupied_thresh``, **free** when ``p < free_thresh``, **unknown** otherwise and wherever ROS
says unknown (``raw``: ``p = value / 100``). Occupied cells are obstacles; unknown cells are
blocked as read, and `acokit.Grid.for_robot` makes them free on request (nav2's planners plan
through unknown space by default, ``allow_unknown: true``). The image's first row is the
top of the map: image row ``r`` is acokit row ``y = r`` and ROS map row ``height - 1 - r``.

A plain image without YAML is read with ROS 1 map_server's thresholds for that case
(``occupied_thresh`` 0.65, ``free_thresh`` 0.196, no negate, trinary) and has no resolution:
points on it are cells.
"""

from __future__ import annotations

import io
import math
import warnings
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from acokit.errors import MapError
from acokit.grid.maps import MAX_CELLS, MAX_SIDE, Frame, Grid, _read_text
from acokit.limits import read_file

MODES = ("trinary", "scale", "raw")
YAML_SUFFIXES = (".yaml", ".yml")
IMAGE_SUFFIXES = (".pgm", ".png", ".ppm", ".pnm", ".bmp")
#: ROS 1 map_server's settings for an image given without YAML (its deprecated usage).
IMAGE_DEFAULTS = {"occupied_thresh": 0.65, "free_thresh": 0.196}
#: Keys every map_server YAML must have (``mode`` is optional, trinary by default).
REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
OCCUPIED, FREE, UNKNOWN = 100, 0, -1
_EIGHT_BIT = ("L", "LA", "RGB", "RGBA")
_SIXTEEN_BIT = ("I;16", "I;16L", "I;16B", "I")


@attrs.frozen(eq=False)
class Occupancy:
    """A map as map_server publishes it, with acokit's classes of its cells.

    Attributes:
        values: ``(height, width)`` int8, the ``nav_msgs/OccupancyGrid`` value of each cell
            (-1 unknown, 0..100), in the image's row order (row 0 = the image's top row).
        occupied: ``(height, width)`` bool, cells that are obstacles.
        unknown: ``(height, width)`` bool, cells of unknown occupancy.
        name: the map's file name.
        frame: resolution and origin (None for a plain image).
    """

    values: np.ndarray
    occupied: np.ndarray
    unknown: np.ndarray
    name: str
    frame: Frame | None = None

    def grid(self) -> Grid:
        """The acokit grid: free cells free, occupied and unknown cells blocked."""
        return Grid(free=~self.occupied & ~self.unknown, name=self.name, frame=self.frame,
                    unknown=self.unknown if self.unknown.any() else None)  # fmt: skip

    def ros_data(self) -> np.ndarray:
        """``values`` flattened as ``OccupancyGrid.data``: row-major from the bottom row."""
        return np.flipud(self.values).ravel()


def read_occupancy(path: str | Path) -> Occupancy:
    """A ROS map_server ``.yaml`` map or a plain image, by the file's suffix."""
    path = Path(path)
    if path.suffix.lower() in YAML_SUFFIXES:
        return read_ros_map(path)
    return read_image(path)


def read_ros_map(path: str | Path) -> Occupancy:
    """Read a map_server YAML file and the image it names, as map_server does.

    Args:
        path: the ``.yaml`` file.

    Returns:
        The map's cells and frame (`Occupancy.grid` makes the acokit grid).

    Raises:
        MapError: a key map_server needs is missing or wrong, or the image is missing,
            unreadable or too large.
    """
    path = Path(path)
    doc = _load_yaml(path)
    where = f"map file {path}"
    missing = [key for key in REQUIRED_KEYS if key not in doc]
    if missing:
        raise MapError(f"{where} lacks the key '{missing[0]}' (a map_server YAML needs "
                       f"{', '.join(REQUIRED_KEYS)})")  # fmt: skip
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise MapError(f"{where}: 'image' must be a file name: {image!r}")
    image_path = Path(image) if Path(image).is_absolute() else path.parent / image
    if not image_path.is_file():
        raise MapError(f"{where}: 'image' names {image_path}, which is not a file")
    frame = Frame(_number(doc, "resolution", where), _origin(doc["origin"], where))
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise MapError(f"{where}: 'mode' must be one of {', '.join(MODES)}: {mode!r}")
    occupied_thresh, free_thresh = _thresholds(doc, where)
    return _classify(image_path, path.name, frame, occupied_thresh, free_thresh,
                     _negate(doc["negate"], where), mode)  # fmt: skip


def read_image(
    path: str | Path,
    occupied_thresh: float = IMAGE_DEFAULTS["occupied_thresh"],
    free_thresh: float = IMAGE_DEFAULTS["free_thresh"],
    negate: bool = False,
    mode: str = "trinary",
    frame: Frame | None = None,
) -> Occupancy:
    """Read a plain image as a map, with the thresholds, negate and mode a YAML would give
    (defaults: ROS 1 map_server's for an image without YAML); ``frame`` places it in metres.

    Args:
        path: a ``.pgm``, ``.png``, ``.ppm``, ``.pnm`` or ``.bmp`` image.
        occupied_thresh: the occupancy above which a cell is occupied, in [0, 1].
        free_thresh: the occupancy below which a cell is free, in [0, 1].
        negate: whether white means occupied.
        mode: ``"trinary"``, ``"scale"`` or ``"raw"``, as map_server's.
        frame: the resolution and origin, or None for a map in cells.

    Returns:
        The map's cells and frame.

    Raises:
        MapError: an unknown ``mode``, or an image that is missing, unreadable or too large.
    """
    path = Path(path)
    where = f"map image {path}"
    if mode not in MODES:
        raise MapError(f"{where}: 'mode' must be one of {', '.join(MODES)}: {mode!r}")
    doc = {"occupied_thresh": occupied_thresh, "free_thresh": free_thresh}
    occupied_thresh, free_thresh = _thresholds(doc, where)
    return _classify(path, path.name, frame, occupied_thresh, free_thresh, bool(negate), mode)


# --------------------------------------------------------------------------- YAML keys


def _load_yaml(path: Path) -> dict[str, Any]:
    import yaml

    text = _read_text(path, "map")
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        reason = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MapError(f"map file {path} is not valid YAML{line}: {reason}") from None
    if not isinstance(doc, dict):
        raise MapError(f"map file {path} must be a YAML mapping of map_server keys "
                       f"({', '.join(REQUIRED_KEYS)}): got {type(doc).__name__}")  # fmt: skip
    return doc


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _number(doc: dict[str, Any], key: str, where: str) -> float:
    value = doc[key]
    if not _is_number(value) or value <= 0:
        raise MapError(f"{where}: '{key}' must be a number of metres per pixel > 0: {value!r}")
    return float(value)


def _origin(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 3 or not all(map(_is_number, value)):
        raise MapError(f"{where}: 'origin' must be [x, y, yaw], three numbers: {value!r}")
    if abs(value[2]) > 1e-9:  # ROS rotates the map by the yaw; acokit's cells stay axis-aligned
        raise MapError(f"{where}: 'origin' yaw must be 0 (rotated maps are not supported): "
                       f"{value[2]!r}")  # fmt: skip
    return float(value[0]), float(value[1])


def _thresholds(doc: dict[str, Any], where: str) -> tuple[float, float]:
    for key in ("occupied_thresh", "free_thresh"):
        value = doc[key]
        if not _is_number(value) or not 0 <= value <= 1:
            raise MapError(f"{where}: '{key}' must be a probability in [0, 1]: {value!r}")
    occupied, free = float(doc["occupied_thresh"]), float(doc["free_thresh"])
    if free > occupied:
        raise MapError(f"{where}: 'free_thresh' must be <= 'occupied_thresh': "
                       f"{free!r} > {occupied!r}")  # fmt: skip
    return occupied, free


def _negate(value: Any, where: str) -> bool:
    if isinstance(value, bool) or isinstance(value, int):  # nav2 reads an int, then a bool
        return bool(value)
    raise MapError(f"{where}: 'negate' must be 0 or 1 (or true/false): {value!r}")


# --------------------------------------------------------------------------- pixels


def _classify(image_path: Path, name: str, frame: Frame | None, occupied_thresh: float,
              free_thresh: float, negate: bool, mode: str) -> Occupancy:  # fmt: skip
    rgb, alpha = _shades(image_path)
    if mode == "raw":
        value = np.floor(rgb * 255 + 0.5)  # std::round of nav2 (no ties: means of thirds)
        known = value <= 100
        p = value / 100
        values = np.where(known, value, UNKNOWN)
        occupied = known & (p > occupied_thresh)
        unknown = ~known | ((p >= free_thresh) & (p <= occupied_thresh))
    else:
        shade = rgb if alpha is None or mode == "scale" else (3 * rgb + alpha) / 4
        p = shade if negate else 1.0 - shade
        occupied, free = p > occupied_thresh, p < free_thresh
        unknown = ~occupied & ~free
        if mode == "scale":
            span = max(occupied_thresh - free_thresh, 1e-12)
            between = np.rint((p - free_thresh) / span * 100)
        else:
            between = np.full(p.shape, UNKNOWN)
        values = np.where(occupied, OCCUPIED, np.where(free, FREE, between))
        if mode == "scale" and alpha is not None:  # any transparency: unknown
            transparent = alpha < 1
            values = np.where(transparent, UNKNOWN, values)
            occupied &= ~transparent
            unknown |= transparent
    return Occupancy(values.astype(np.int8), occupied, unknown, name, frame)


def _shades(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """The image's mean of red, green and blue in [0, 1] per pixel, and its alpha in [0, 1]
    (None without an alpha channel)."""
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():  # the size is checked here, before any pixel is read
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(read_file(path, "map image", MapError))) as image:
                _check_size(image.size, path)
                pixels, mode = _pixels(image, path)
    except UnidentifiedImageError:
        raise MapError(f"map image {path} is not an image Pillow can read") from None
    except Image.DecompressionBombError:
        raise MapError(f"map image {path} is too large: at most {MAX_SIDE} pixels a side and "
                       f"{MAX_CELLS} pixels") from None  # fmt: skip
    except MapError:
        raise
    except (OSError, ValueError, SyntaxError, EOFError) as exc:  # Pillow's truncated headers
        raise MapError(f"map image {path} cannot be read: {_one_line(exc)}") from None
    if mode in _SIXTEEN_BIT:
        if pixels.min() < 0 or pixels.max() > 65535:
            raise MapError(f"map image {path} has pixel values outside 0..65535 (mode {mode})")
        return pixels / 65535.0, None
    pixels = pixels / 255.0
    if pixels.ndim == 2:
        return pixels, None
    if mode == "LA":  # grey stands for red, green and blue alike
        return pixels[..., 0], pixels[..., 1]
    alpha = pixels[..., 3] if mode == "RGBA" else None
    return pixels[..., :3].sum(axis=2) / 3, alpha


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _check_size(size: tuple[int, int], path: Path) -> None:
    w, h = size
    if w < 1 or h < 1 or w > MAX_SIDE or h > MAX_SIDE or w * h > MAX_CELLS:
        raise MapError(f"map image {path} is {w}x{h} pixels: a map must have 1..{MAX_SIDE} "
                       f"pixels a side and at most {MAX_CELLS} pixels")  # fmt: skip


def _pixels(image: Any, path: Path) -> tuple[np.ndarray, str]:
    """The pixels as an array in one of the modes `_shades` knows, and that mode."""
    mode = image.mode
    if mode == "1":
        image, mode = image.convert("L"), "L"
    elif mode in ("P", "PA"):
        mode = "RGBA" if mode == "PA" or "transparency" in image.info else "RGB"
        image = image.convert(mode)
    if mode not in _EIGHT_BIT + _SIXTEEN_BIT:
        raise MapError(f"map image {path} has pixel mode {mode!r}: a map image must be greyscale, "
                       f"RGB or a palette, 8 or 16 bits, with or without alpha")  # fmt: skip
    return np.asarray(image).astype(np.int64), mode
