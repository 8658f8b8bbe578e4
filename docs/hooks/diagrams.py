"""mkdocs hook: draw the Architecture and Hook reference pipelines as SVG during the build.

Each diagram is described below as boxes of text (a phase's name, then its lines, with
`backticks` for code; code starting with ``acokit_`` is a hook and drawn as one) stacked top to
bottom, inside frames for loops and groups, and written out as an SVG whose text is real
``<text>`` (searchable, scalable, read by screen readers with the ``<title>`` and ``<desc>``).
The files are added to the site as generated files under ``img/diagrams/``, so nothing drawn is
committed. Drawing them takes a few milliseconds; there is no cache. Registered in ``mkdocs.yml``
under ``hooks:``.
"""

from __future__ import annotations

from html import escape
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:  # mkdocs is imported when the hook runs, so tests can read this file without
    from mkdocs.structure.files import Files

#: Drawing width (px; the site shows it at the content column's width, 688 px at 1280 px).
WIDTH = 680
FONT = 13  # px
LINE = 18  # px between baselines
PAD = 8  # px inside a box, above and below its lines
GAP = 22  # px between two boxes (room for the arrow)
LABEL_W = 170  # px of a box's first column (its name)
INDENT = 14  # px between a frame and what it holds
SANS = "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, 'DejaVu Sans', sans-serif"
MONO = "'DejaVu Sans Mono', Menlo, Consolas, 'Liberation Mono', monospace"
#: Widths per character as a fraction of the font size, generous for the fonts above, used to
#: refuse a line that would not fit its box (it would be clipped in some browser).
SANS_EM, MONO_EM = 0.55, 0.602
COLOURS = {
    "engine": ("#ffffff", "#9e9e9e"),  # fill, stroke
    "compiled": ("#e3f2fd", "#1565c0"),
    "frame": ("#fafafa", "#bdbdbd"),
}
HOOK_COLOUR, CODE_COLOUR, TEXT_COLOUR = "#bf360c", "#37474f", "#212121"


class Box(NamedTuple):
    """One step: its name (``label``, markup as in ``lines``) and its lines of description."""

    label: str
    lines: tuple[str, ...]
    kind: str = "engine"  # or "compiled": runs inside the compiled walk kernel


class Frame(NamedTuple):
    """Boxes drawn inside one outline with a heading; ``loop`` adds an arrow back to the top;
    ``arrows`` joins the boxes it holds top to bottom (else they are alternatives)."""

    heading: str
    children: tuple
    loop: bool = False
    arrows: bool = True


# fmt: off
#: docs/architecture.md, "One run" (and docs/hooks.md, "The order of one run").
ONE_RUN = (
    Box("`acokit.solve(...)`", (
        "resolve the variant → `Colony.build`: fresh plugin instances,",
        "roles checked (one per role, none twice), the hooks of",
        "exactly the variant's plugins, one `np.random.Generator`",
    )),
    Box("`Colony.initialize`", (
        "`acokit_initial_pheromone` → tau, `acokit_heuristic` → eta,",
        "`acokit_initialize` (every plugin); once per run",
    )),
    Frame("for each of K iterations (each phase once per iteration):", (
        Box("construction", (
            "`acokit_construction` (the rule's step functions and P),",
            "`acokit_walk_steps` (other plugins' steps inside the walk),",
            "`acokit_transition_factors` (products of edge / turn factors)",
        )),
        Box("the walk kernel", (
            "`problem.construct`: ONE compiled kernel (the problem's walk",
            "kernel), composed of those step functions, builds all M walks",
            "(tabu, backtracking or kill at dead ends, step limit)",
        ), kind="compiled"),
        Box("post-walk", (
            "`acokit_post_walk` (every plugin, in variant order); then every",
            "route is checked legal, naming the plugins that shaped it",
        )),
        Box("measure", ("`problem.measure`: lengths, turns; `colony.best` updated",)),
        Box("deposit", (
            "`acokit_evaporate`, `acokit_deposit_selection`,",
            "`acokit_deposit_amount`; the engine adds amount × weight on",
            "every edge of each selected solution; `acokit_after_deposit`",
            "(every plugin)",
        )),
    ), loop=True),
)

#: docs/architecture.md, "The construction role": what makes and runs the walk kernel.
CONSTRUCTION = (
    Frame("per iteration, in the construction phase:", (
        Box("`acokit_construction`", (
            "→ `WalkPart(rule, Steps(weight, choose, dead_end, ...),`",
            "`P, beta, max_steps)`: the rule (the role's one plugin)",
        )),
        Box("`acokit_walk_steps`", (
            "→ `WalkPart(plugin, Steps(begin, moved, end, ...), P)`:",
            "any number, or None (refused: a second weight / choice /",
            "dead-end, sequential outside the rule)",
        )),
    ), arrows=False),
    Box("`problem.construct`", ("→ `compose.walk(template, parts, ...)`",)),
    Frame("`compose.kernel`: one kernel per combination of Steps objects, in variant order", (
        Box("generated module", (
            "the template's source (`acokit.grid.walk.walk` or",
            "`acokit.tsp.kernels._tour_step/tours`) plus, per step point,",
            "a function calling each contributor's step in order",
        )),
        Box("file", (
            "`$ACOKIT_CACHE_DIR/kernels/acokit_walk_<template>_<hash>.py`,",
            "hash of the text and of all the code it reaches",
            "(`acokit.codecache`); written once, atomically",
        )),
        Box("numba", (
            "`njit(cache=True)`: compiled once per machine, loaded by every",
            "later process, run and worker; points inlined into the loop",
        ), kind="compiled"),
    )),
    Box("the call", (
        "inside the kernel, each part's P is a named tuple of floats and",
        "its A a zeroed record array of its `ant_fields`;",
        "afterwards `walks.ant_state[plugin] = A`",
    ), kind="compiled"),
)
# fmt: on

DIAGRAMS = {
    "one-run": ("One run of a colony", ONE_RUN),
    "construction": ("The construction role: how the walk kernel is made and run", CONSTRUCTION),
}


def on_files(files: Files, config) -> Files:
    """Add every diagram as a generated SVG under ``img/diagrams/``."""
    from mkdocs.structure.files import File

    for name, svg in diagram_svgs().items():
        files.append(File.generated(config, f"img/diagrams/{name}.svg", content=svg))
    return files


def diagram_svgs() -> dict[str, str]:
    return {name: svg(title, nodes) for name, (title, nodes) in DIAGRAMS.items()}


def segments(markup: str) -> list[tuple[str, str]]:
    """``"a `b` c"`` as ``[("a ", "text"), ("b", "code"), (" c", "text")]`` (``hook`` for
    code naming an ``acokit_`` hook)."""
    out = []
    for i, part in enumerate(markup.split("`")):
        if part:
            kind = "text" if i % 2 == 0 else ("hook" if part.startswith("acokit_") else "code")
            out.append((part, kind))
    return out


def plain(markup: str) -> str:
    return markup.replace("`", "")


def text_width(markup: str, size: float = FONT) -> float:
    return sum(len(t) * size * (SANS_EM if kind == "text" else MONO_EM)
               for t, kind in segments(markup))  # fmt: skip


def text_element(x: float, y: float, markup: str, bold: bool = False) -> str:
    spans = []
    for part, kind in segments(markup):
        if kind == "text":
            spans.append(f'<tspan fill="{TEXT_COLOUR}">{escape(part)}</tspan>')
        else:
            colour = HOOK_COLOUR if kind == "hook" else CODE_COLOUR
            spans.append(f'<tspan font-family="{escape(MONO)}" fill="{colour}">'
                         f"{escape(part)}</tspan>")  # fmt: skip
    weight = ' font-weight="bold"' if bold else ""
    return f'<text x="{x:g}" y="{y:g}"{weight} xml:space="preserve">{"".join(spans)}</text>'


def box_height(box: Box) -> float:
    return 2 * PAD + max(len(box.lines), 1) * LINE


def node_height(node) -> float:
    if isinstance(node, Box):
        return box_height(node)
    return LINE + PAD + stack_height(node.children, node.arrows) + INDENT


def stack_height(nodes, arrows: bool = True) -> float:
    gap = GAP if arrows else PAD
    return sum(node_height(n) for n in nodes) + gap * (len(nodes) - 1)


def arrow(x: float, y0: float, y1: float) -> str:
    return (f'<line x1="{x:g}" y1="{y0:g}" x2="{x:g}" y2="{y1 - 6:g}" stroke="#616161" '
            f'stroke-width="1.5"/><path d="M{x - 4:g},{y1 - 7:g} L{x + 4:g},{y1 - 7:g} '
            f'L{x:g},{y1:g} Z" fill="#616161"/>')  # fmt: skip


def draw_box(box: Box, x: float, y: float, w: float) -> list[str]:
    fill, stroke = COLOURS[box.kind]
    out = [f'<rect x="{x:g}" y="{y:g}" width="{w:g}" height="{box_height(box):g}" rx="5" '
           f'fill="{fill}" stroke="{stroke}" stroke-width="1.2"/>']  # fmt: skip
    base = y + PAD + FONT
    label_room, text_room = LABEL_W - 16, w - LABEL_W - 10
    for markup, room in [(box.label, label_room), *[(line, text_room) for line in box.lines]]:
        if text_width(markup) > room:
            raise ValueError(f"diagram line too long for its box ({text_width(markup):.0f} px > "
                             f"{room:.0f} px): {plain(markup)!r}")  # fmt: skip
    out.append(text_element(x + 10, base, box.label, bold=True))
    for i, line in enumerate(box.lines):
        out.append(text_element(x + LABEL_W, base + i * LINE, line))
    return out


def draw_stack(nodes, x: float, y: float, w: float, arrows: bool = True) -> list[str]:
    out = []
    for i, node in enumerate(nodes):
        if i:
            if arrows:
                out.append(arrow(x + 40, y, y + GAP))
            y += GAP if arrows else PAD
        if isinstance(node, Box):
            out += draw_box(node, x, y, w)
        else:
            out += draw_frame(node, x, y, w)
        y += node_height(node)
    return out


def draw_frame(frame: Frame, x: float, y: float, w: float) -> list[str]:
    fill, stroke = COLOURS["frame"]
    height = node_height(frame)
    inner_w = w - 2 * INDENT - (18 if frame.loop else 0)
    if text_width(frame.heading) > w - 20:
        raise ValueError(f"diagram heading too long: {plain(frame.heading)!r}")
    out = [f'<rect x="{x:g}" y="{y:g}" width="{w:g}" height="{height:g}" rx="8" fill="{fill}" '
           f'stroke="{stroke}" stroke-width="1.2" stroke-dasharray="5 3"/>',
           text_element(x + 10, y + PAD + FONT - 2, frame.heading, bold=True)]  # fmt: skip
    top = y + LINE + PAD
    out += draw_stack(frame.children, x + INDENT, top, inner_w, frame.arrows)
    if frame.loop:  # from the bottom of the last box back to the top of the first
        right = x + INDENT + inner_w
        rail = right + 10
        last_mid = top + stack_height(frame.children) - box_height(frame.children[-1]) / 2
        first_mid = top + box_height(frame.children[0]) / 2
        out.append(f'<path d="M{right:g},{last_mid:g} H{rail:g} V{first_mid:g} H{right + 7:g}" '
                   f'fill="none" stroke="#616161" stroke-width="1.5"/>'
                   f'<path d="M{right + 7:g},{first_mid - 4:g} L{right + 7:g},{first_mid + 4:g} '
                   f'L{right:g},{first_mid:g} Z" fill="#616161"/>')  # fmt: skip
    return out


def legend(y: float) -> tuple[list[str], float]:
    """What the colours mean, in a row under the diagram (two if it does not fit)."""
    items = [("engine", "the engine (Python)"),
             ("compiled", "compiled code: per ant and per step"),
             (None, "`acokit_...`: a hook, its plugins called in Python")]  # fmt: skip
    out, x = [], 0.0
    for kind, label in items:
        width = (28 if kind else 0) + text_width(label)
        if x and x + width > WIDTH:
            x, y = 0.0, y + LINE + 4
        if kind:
            fill, stroke = COLOURS[kind]
            out.append(f'<rect x="{x + 1:g}" y="{y:g}" width="22" height="14" rx="3" '
                       f'fill="{fill}" stroke="{stroke}" stroke-width="1.2"/>')  # fmt: skip
        out.append(text_element(x + (28 if kind else 0), y + 11.5, label))
        x += width + 24
    return out, y + 16


def svg(title: str, nodes) -> str:
    """The diagram of ``nodes`` as a standalone SVG document."""
    body = draw_stack(nodes, 1, 1, WIDTH - 2)
    keys, height = legend(stack_height(nodes) + 12)
    desc = " ".join(describe(nodes))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height + 2:g}" '
            f'viewBox="0 0 {WIDTH} {height + 2:g}" font-family="{escape(SANS)}" '
            f'font-size="{FONT}" role="img" aria-labelledby="title desc">'
            f'<title id="title">{escape(title)}</title><desc id="desc">{escape(desc)}</desc>'
            f'<rect width="100%" height="100%" fill="#ffffff"/>'
            + "".join(body + keys) + "</svg>\n")  # fmt: skip


def describe(nodes) -> list[str]:
    """The diagram's text in reading order (its ``<desc>``)."""
    out = []
    for node in nodes:
        if isinstance(node, Box):
            out.append(f"{plain(node.label)}: {plain(' '.join(node.lines))}.")
        else:
            out.append(plain(node.heading) + (" (repeated)" if node.loop else ""))
            out += describe(node.children)
    return out
