"""Text a reader can read: every text of a drawn figure (tick labels, axis labels, titles,
legend entries, annotations, colour-bar labels) inside the canvas and clear of every other.

The figure is drawn by Agg (``fig.canvas.draw()``) and each text's box is its
``get_window_extent`` in display pixels; only texts that are drawn count (visible, not empty,
tick labels of ticks in view, axes switched on).
"""

from __future__ import annotations

from itertools import combinations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.text import Text

#: Two boxes may touch by this many pixels (anti-aliasing, rounding of font metrics).
TOLERANCE = 1.0


def _axis_texts(ax) -> list[tuple[str, Text]]:
    out: list[tuple[str, Text]] = []
    if not ax.axison:
        return out
    for axis in (ax.xaxis, ax.yaxis):
        if not axis.get_visible():
            continue
        out += [("axis label", axis.label), ("offset", axis.get_offset_text())]
        for tick in axis._update_ticks():  # only the ticks in view are drawn
            for label, on in ((tick.label1, tick.label1.get_visible()),
                              (tick.label2, tick.label2.get_visible())):  # fmt: skip
                if on:
                    out.append(("tick", label))
    return out


def drawn_texts(fig) -> list[tuple[str, Text]]:
    """``(kind, Text)`` of every text the figure draws."""
    if fig.canvas is None or not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    texts: list[tuple[str, Text]] = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        texts += [("title", t) for t in (ax.title, ax._left_title, ax._right_title)]
        texts += _axis_texts(ax)
        texts += [("text", t) for t in ax.texts]
        legend = ax.get_legend()
        if legend is not None:
            texts += [("legend", t) for t in (*legend.get_texts(), legend.get_title())]
    for legend in fig.legends:
        texts += [("legend", t) for t in (*legend.get_texts(), legend.get_title())]
    for name in ("_suptitle", "_supxlabel", "_supylabel"):
        if getattr(fig, name, None) is not None:
            texts.append(("figure title", getattr(fig, name)))
    texts += [("figure text", t) for t in fig.texts]
    seen: set[int] = set()
    out = []
    for kind, text in texts:  # a suptitle is also one of fig.texts
        if id(text) not in seen and text.get_visible() and text.get_text().strip():
            seen.add(id(text))
            out.append((kind, text))
    return out


def problems(fig) -> list[str]:
    """What is wrong: a text outside the canvas, or two texts overlapping; [] when legible."""
    texts = drawn_texts(fig)
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    boxes = [(k, t, t.get_window_extent(renderer)) for k, t in texts]
    out = []
    for kind, text, box in boxes:
        if (box.x0 < canvas.x0 - TOLERANCE or box.y0 < canvas.y0 - TOLERANCE
                or box.x1 > canvas.x1 + TOLERANCE or box.y1 > canvas.y1 + TOLERANCE):  # fmt: skip
            out.append(f"{kind} {text.get_text()!r} leaves the canvas: {box.bounds} "
                       f"not in {canvas.bounds}")  # fmt: skip
    for (k1, t1, b1), (k2, t2, b2) in combinations(boxes, 2):
        w = min(b1.x1, b2.x1) - max(b1.x0, b2.x0)
        h = min(b1.y1, b2.y1) - max(b1.y0, b2.y0)
        if w > TOLERANCE and h > TOLERANCE:
            out.append(f"{k1} {t1.get_text()!r} overlaps {k2} {t2.get_text()!r} "
                       f"({w:.1f} x {h:.1f} px)")  # fmt: skip
    return out
