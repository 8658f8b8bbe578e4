"""The look shared by every figure: journal widths (`SIZES`), fonts and text output
(`STYLE`, `TEXT_OUTPUT`), colormaps, line styles, and `save`, which writes PNG, SVG or PDF
by the file's suffix.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure
from matplotlib.typing import RcKeyType

from acokit.errors import ConfigError
from acokit.outputs import replace_output

FORMATS = ("png", "svg", "pdf")


#: Figure widths in inches: one column and two columns of a journal page (IEEE).
SIZES = {"column": 3.5, "page": 7.16}


UNIFORM_CMAPS = ("viridis", "cividis", "plasma", "inferno", "magma")
"""matplotlib's perceptually uniform sequential colormaps; heat maps use the first."""


#: Font sizes (pt) and line widths of every figure: readable when printed at `SIZES`.
STYLE: dict[RcKeyType, Any] = {
    "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "figure.titlesize": 8,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 7,
    "axes.linewidth": 0.6, "lines.linewidth": 1.2, "patch.linewidth": 0.6,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6,
    "xtick.major.size": 2.5, "ytick.major.size": 2.5, "legend.frameon": False,
    "figure.constrained_layout.h_pad": 0.02, "figure.constrained_layout.w_pad": 0.02,
}  # fmt: skip


TEXT_OUTPUT: dict[RcKeyType, Any] = {"pdf.fonttype": 42, "ps.fonttype": 42, "svg.fonttype": "none"}
"""How text is written into a file, applied by [save][acokit.figures.style.save]: TrueType (Type
42) fonts embedded in PDF and PostScript (publishers' checks, IEEE PDF eXpress among them,
reject the Type 3 fonts matplotlib embeds by default) and SVG text kept as text, not paths."""


#: Okabe & Ito's colour-blind-safe palette, paired with line styles and markers so that
#: lines stay apart in greyscale and where they coincide.
LINE_STYLES = (
    ("#0072B2", "-", "o"), ("#D55E00", "--", "s"), ("#009E73", "-.", "^"),
    ("#CC79A7", ":", "D"), ("#E69F00", (0, (5, 1, 1, 1, 1, 1)), "v"),
    ("#56B4E9", (0, (1, 1)), "P"), ("#000000", (0, (3, 1)), "X"),
    ("#888888", (0, (6, 2)), "*"),
)  # fmt: skip


def line_style(k: int) -> tuple[str, Any, str]:
    """Line ``k``'s ``(colour, dashes, marker)``: `LINE_STYLES` in turn; past its end the
    dash pattern and the marker shift against the colour, so that up to 64 lines differ in
    their colour and dash pattern together (lines 0 and 8: one colour, other dashes).

    Args:
        k: the line's index, from 0.

    Returns:
        A colour, a matplotlib dash pattern and a marker.
    """
    n = len(LINE_STYLES)
    color = LINE_STYLES[k % n][0]
    _, dashes, marker = LINE_STYLES[(k + k // n) % n]
    return color, dashes, marker


#: Axis labels of a map: x = column, y = row, in cells (a cell is the unit of length).
CELL_LABELS = ("x (cells)", "y (cells)")


_WIDE = 5.0  # inches: narrower figures (a column) stack or wrap their panels


_NARROW_PANELS = 3  # Fig. 2's variants per row in a narrow figure


def figure_width(size: str | float) -> float:
    """The width in inches of a size preset (`SIZES`: ``"column"``, ``"page"``) or a number.

    Args:
        size: ``"column"`` (3.5 in), ``"page"`` (7.16 in) or inches in [1, 30].

    Returns:
        The width in inches.

    Raises:
        ConfigError: an unknown preset, or a width outside [1, 30].
    """
    if isinstance(size, str):
        if size not in SIZES:
            raise ConfigError(f"'size' must be one of {', '.join(SIZES)} or a width in "
                              f"inches: {size!r}")  # fmt: skip
        return SIZES[size]
    number = isinstance(size, int | float) and not isinstance(size, bool)
    if not (number and math.isfinite(size) and 1.0 <= size <= 30.0):
        raise ConfigError(f"'size' must be one of {', '.join(SIZES)} or a width in inches "
                          f"in [1, 30]: {size!r}")  # fmt: skip
    return float(size)


def _styled(build: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build a figure under `STYLE`; ticks are made lazily, so their sizes are set here too."""

    @functools.wraps(build)
    def styled(*args: Any, **kwargs: Any) -> Figure:
        with mpl.rc_context(STYLE):
            fig = build(*args, **kwargs)
            for ax in fig.axes:
                ax.tick_params(labelsize=STYLE["xtick.labelsize"], width=STYLE["axes.linewidth"],
                               length=STYLE["xtick.major.size"])  # fmt: skip
        return fig

    return styled


def _check_cmap(cmap: str) -> str:
    if cmap not in mpl.colormaps:
        raise ConfigError(f"'cmap' must be a matplotlib colormap, e.g. viridis: {cmap!r}")
    return cmap


def _colorbar(fig: Figure, image: Any, axes: Any, label: str, **kwargs: Any) -> Any:
    bar = fig.colorbar(image, ax=axes, label=label, **kwargs)
    bar.ax.set_gid("colorbar")
    bar.outline.set_linewidth(STYLE["axes.linewidth"])
    return bar


def _outer_labels(axes: np.ndarray, panels: int | None = None) -> None:
    """Tick labels and axis labels only on the left column and the lowest panel of each
    column; with ``panels`` (Fig. 2's variants, two rows each, filled row by row) a column
    whose last block is empty keeps its labels on the block above."""
    n_rows, n_cols = axes.shape
    for (r, c), ax in np.ndenumerate(axes):
        lowest = n_rows - 1
        if panels is not None:  # rows come in pairs: path, pheromone
            lowest = 2 * ((panels - 1 - c) // n_cols) + 1 if c < panels else -1
        if r < lowest:
            ax.tick_params(labelbottom=False)
            ax.set_xlabel("")
        if c > 0:
            ax.tick_params(labelleft=False)
            ax.set_ylabel("")


def save(fig: Figure, path: str | Path, dpi: int = 300,
         inputs: Iterable[str | Path] = ()) -> Path:  # fmt: skip
    """Write ``fig`` as PNG, SVG or PDF, chosen by the suffix, by `acokit.outputs`' rule:
    never over one of ``inputs``, a store or anything but a regular file, atomically, through
    a symlink; the folder must exist. Fonts are embedded as TrueType (Type 42) in a PDF and
    SVG text stays text (`TEXT_OUTPUT`), as publishers require.

    Args:
        fig: the figure.
        path: the file; its suffix (``.png``, ``.svg``, ``.pdf``) picks the format.
        dpi: resolution of a PNG (300, a journal's usual minimum for raster figures).
        inputs: the files the figure was drawn from.

    Returns:
        The path written.

    Raises:
        ConfigError: an unknown suffix, or a text of the figure that is bad mathtext.
        acokit.outputs.OutputError: the file may not or cannot be written.
    """
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ConfigError(
            f"figure file must end in {', '.join('.' + f for f in FORMATS)}: {str(path)!r}"
        )
    try:
        with mpl.rc_context(TEXT_OUTPUT):  # read when the file is written, not when drawn
            replace_output(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi), inputs)
    except ValueError as exc:
        if not _from_mathtext(exc):
            raise
        raise ConfigError(f"cannot draw {path}: a text of the figure (a title, label or name) "
                          f"is not valid mathtext ({_mathtext_reason(exc)}); write \\$ for a "
                          "literal dollar sign") from None  # fmt: skip
    return path


def check_mathtext(text: str | None, what: str = "--title") -> str | None:
    """Refuse a text that matplotlib would read as a formula (between two ``$``) and cannot
    parse: the figure would fail only when drawn, after every run. A literal dollar sign is
    ``\\$``."""
    from matplotlib import cbook
    from matplotlib.font_manager import FontProperties
    from matplotlib.mathtext import MathTextParser

    if text is None or not cbook.is_math_text(text):
        return text
    try:
        MathTextParser("path").parse(text, 72, FontProperties())
    except ValueError as exc:
        raise ConfigError(f"{what} '{text}' is not valid mathtext ({_mathtext_reason(exc)}); "
                          "write \\$ for a literal dollar sign") from None  # fmt: skip
    return text


def _from_mathtext(exc: BaseException) -> bool:
    """Whether the error came from matplotlib's mathtext parser."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is not None and "mathtext" in Path(tb.tb_frame.f_code.co_filename).name


def _mathtext_reason(exc: BaseException) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return lines[-1] if lines else type(exc).__name__
