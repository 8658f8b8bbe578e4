"""mkdocs hook: draw the Figures page's images during the build, from real acokit runs.

Every image on ``figures.md`` comes from a small, fast run through the public API
(``acokit.solve``, ``acokit.figures``, ``acokit.figures.comparison``, ``acokit.experiments``) on
the bundled reconstruction of Instance 1 and on the 10x10 dataset (and, for "Solving maps", on
the bundled ROS map ``tests/data/rosmaps/tb3_sandbox.yaml``), and is added to the site as
a generated file under ``img/figures/``, so nothing is committed and the images always show
what the current code draws. Registered in ``mkdocs.yml`` under ``hooks:``.

It also makes the run behind "Comparing variants" (docs/hooks/comparing.py): its two figures
and the numbers and tables that page quotes as ``{{ c.KEY }}``.

Drawing takes most of a build (about 30 s), so the PNGs and the page's numbers are cached under
``.cache/docs-figures/`` by a hash of everything that can change them (`inputs_key`): a build
with nothing changed reads them back, and any edit of acokit's code, the bundled plugins,
these hooks or the maps draws anew.
"""

from __future__ import annotations

import hashlib
import importlib.util
import io
import json
import logging
import os
import re
import shutil
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # mkdocs is imported when the hook runs, so tests can read this file without
    from mkdocs.structure.files import Files

log = logging.getLogger("mkdocs.hooks.figures")
ROOT = Path(__file__).resolve().parents[2]
MAP = ROOT / "examples" / "maps" / "instance1.map"
START, GOAL = (0, 0), (9, 9)
WHERE = "Instance 1 (reconstruction)"
#: The ROS map of "Solving maps": robot radius and a start and goal in metres (map frame).
ROS_MAP = ROOT / "tests" / "data" / "rosmaps" / "tb3_sandbox.yaml"
ROS_START, ROS_GOAL, ROS_INFLATE = (-2.0, -0.5), (2.0, 0.5), 0.15
DPI = 120  # about the width the site shows them at; use PDF or 300 dpi for print
CACHE = ROOT / ".cache" / "docs-figures"
#: What the figures are drawn from besides acokit's code: the maps, the ROS map's image and
#: the benchmark results drawn.
DATA = (MAP, ROS_MAP, ROS_MAP.with_suffix(".pgm"), ROOT / "benchmarks" / "results" / "racing.md")
#: The libraries whose output is in the pixels.
LIBRARIES = ("numpy", "numba", "scipy", "matplotlib", "pandas", "pluggy", "attrs")


#: The numbers "Comparing variants" quotes, set by `on_files` for `on_page_markdown`.
QUOTED: dict[str, str] = {}
PLACEHOLDER = re.compile(r"\{\{\s*c\.([a-z0-9_]+)\s*\}\}")
NUMBERS_FILE = "comparing.json"


def on_files(files: Files, config) -> Files:
    """Add the figures as generated PNGs; keep the hooks themselves out of the site."""
    from mkdocs.structure.files import File

    for file in [f for f in files if f.src_uri.startswith("hooks/")]:
        files.remove(file)
    pngs, numbers = figure_pngs()
    for name, png in pngs.items():
        files.append(File.generated(config, f"img/figures/{name}.png", content=png))
    QUOTED.clear()
    QUOTED.update(numbers)
    return files


def on_page_markdown(markdown: str, page, config, files) -> str:
    """Fill "Comparing variants"'s ``{{ c.KEY }}`` with the numbers of its run."""

    def value(match: re.Match) -> str:
        if match.group(1) not in QUOTED:
            raise KeyError(f"{page.file.src_uri} quotes {{{{ c.{match.group(1)} }}}}, which "
                           "docs/hooks/comparing.py does not compute")  # fmt: skip
        return QUOTED[match.group(1)]

    return PLACEHOLDER.sub(value, markdown)


def figure_pngs(cache: Path = CACHE) -> tuple[dict[str, bytes], dict[str, str]]:
    """Every figure as PNG bytes, and the numbers of "Comparing variants": read from ``cache``
    when made from the same inputs before, else made and saved there (the folder of an older
    key is removed)."""
    names = FIGURE_NAMES + SOLVING_FIGURE_NAMES + COMPARING_FIGURE_NAMES + RESULTS_FIGURE_NAMES
    folder = cache / inputs_key()
    files = [f"{name}.png" for name in names] + [NUMBERS_FILE]
    if all((folder / f).is_file() for f in files):
        log.info("figures: %d images from the cache (%s)", len(names), folder.name[:12])
        numbers = json.loads((folder / NUMBERS_FILE).read_text())
        return {name: (folder / f"{name}.png").read_bytes() for name in names}, numbers
    began = time.perf_counter()
    figures, numbers = draw_comparing()
    pngs = {}
    for name, fig in {**draw(), **draw_solving(), **figures, **draw_results()}.items():
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI)
        pngs[name] = buffer.getvalue()
    log.info("figures: drew %d images in %.1f s", len(pngs), time.perf_counter() - began)
    _store(cache, folder, {**{f"{n}.png": png for n, png in pngs.items()},
                           NUMBERS_FILE: json.dumps(numbers).encode()})  # fmt: skip
    return pngs, numbers


def inputs_key() -> str:
    """A hash of what the figures depend on: every file of acokit's package, of the bundled
    plugins and of the example plugin package (code and package data), the docs hooks, the
    maps and results drawn, the DPI, the Python and library versions, and the installed
    acokit plugin packages (they can change a variant)."""
    digest = hashlib.sha256(f"{DPI} {sys.version}".encode())
    for name in LIBRARIES:
        digest.update(f"{name} {metadata.version(name)}\n".encode())
    for ep in sorted(metadata.entry_points(group="acokit"), key=lambda e: (e.name, e.value)):
        version = ep.dist.version if ep.dist else "?"
        digest.update(f"plugin {ep.name} {ep.value} {version}\n".encode())
    trees = (
        ROOT / "src" / "acokit",
        ROOT / "plugins" / "acokit_plugins",
        ROOT / "examples" / "acokit-example-plugin" / "src",
    )
    files = [p for tree in trees for p in sorted(tree.rglob("*")) if _counts(p)]
    hooks = sorted(Path(__file__).resolve().parent.glob("*.py"))  # comparing.py among them
    for path in [*files, *hooks, *DATA]:
        digest.update(f"{path.relative_to(ROOT)}\n".encode())
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def _counts(path: Path) -> bool:
    """Source and data files, not bytecode nor pip's install records (rewritten on install)."""
    return (
        path.is_file()
        and "__pycache__" not in path.parts
        and path.suffix != ".pyc"
        and not any(part.endswith(".egg-info") for part in path.parts)
    )


def _store(cache: Path, folder: Path, contents: dict[str, bytes]) -> None:
    """Write the files into a temporary folder renamed into place (a build stopped half way
    leaves no half-filled entry); older entries are removed. A cache that cannot be written
    only costs the next build its time."""
    try:
        cache.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=cache, prefix=".tmp-"))
        for name, data in contents.items():
            (tmp / name).write_bytes(data)
        for old in cache.iterdir():
            if old.is_dir() and old.name != tmp.name:
                shutil.rmtree(old, ignore_errors=True)
        os.replace(tmp, folder)
    except OSError as exc:
        log.warning("figures: cache not written (%s)", exc)


# No CD diagram: its Wilcoxon tests take seconds on ties; "Comparing variants" shows one.
FIGURE_NAMES = ("fig1-map", "path", "fig2-pheromone", "fig2-pheromone-each",
                "fig3-initial-pheromone", "fig4-convergence", "ablation", "ecdf", "tour")  # fmt: skip
#: The images of "Solving maps" (solving.md).
SOLVING_FIGURE_NAMES = ("robot-map",)
#: The images of "Comparing variants" (comparing.md).
COMPARING_FIGURE_NAMES = ("cd-ablation-20x20", "ecdf-ablation-20x20", "table-ablation-20x20")
#: The images drawn from benchmarks/results/ (tuning.md's racing study) and with the example
#: plugin package (plugins.md).
RESULTS_FIGURE_NAMES = ("racing", "plugin-inits")


def draw() -> dict:
    """Each figure of the page, from runs small enough for every docs build (about 1 s of
    solving; drawing and saving take the rest)."""
    import numpy as np

    import acokit
    from acokit import paper, recording
    from acokit.experiments import load_results
    from acokit.figures import ablation, comparison, convergence, maps, pheromone
    from acokit.figures.tour import tour_figure
    from acokit.tsp import TSPProblem, solve_tsp

    grid = acokit.read_map(MAP)
    budget = "30 ants, 20 iterations"
    recorder = recording.WalkRecorder(iteration=0)
    best = acokit.solve(grid, START, GOAL, "pfaco", 30, 20, seed=0, on_iteration=recorder)
    runs = recording.run_variants(grid, START, GOAL, list(paper.PAPER_VARIANTS), 30, 20,
                                 seed=0, repetitions=5)  # fmt: skip
    first = {name: results[0] for name, results in runs.items()}
    folder = tempfile.TemporaryDirectory(prefix="acokit-docs-")
    store = _ablation_store(Path(folder.name))
    cities = np.random.default_rng(1).random((40, 2)) * 100
    problem = TSPProblem.from_coords(cities, candidates=10)
    tour = solve_tsp(problem, variant="acs-2opt", ants=10, iterations=20, seed=0)
    figures = {
        "fig1-map": maps.map_figure(grid, START, GOAL),
        "path": maps.path_figure(grid, best, START, GOAL, walks=recorder),
        "fig2-pheromone": pheromone.pheromone_figure(grid, START, GOAL, first),
        "fig2-pheromone-each": pheromone.pheromone_figure(grid, START, GOAL, first,
                                                         colorbar="each"),
        "fig3-initial-pheromone": pheromone.initial_pheromone_figure(grid, START, GOAL),
        "fig4-convergence": convergence.convergence_figure(runs, title=f"{WHERE}, {budget}"),
        "ablation": ablation.ablation_figure(load_results(store)),
        "ecdf": comparison.ecdf_figure(load_results(store)),
        "tour": tour_figure(problem, tour, title=f"ACS + 2-opt on 40 random cities: "
                                                          f"length {tour.length:.0f}"),
    }  # fmt: skip
    folder.cleanup()
    assert tuple(figures) == FIGURE_NAMES
    return figures


def draw_solving() -> dict:
    """The figure of "Solving maps": the bundled ROS map, inflated, and PFACO's path in metres
    (30 ants, 20 iterations: about 0.5 s of solving)."""
    import acokit
    from acokit.figures import maps

    ros_map = acokit.read_map(ROS_MAP)
    robot = acokit.solve(ros_map, ROS_START, ROS_GOAL, units="m", inflate=ROS_INFLATE, seed=0)
    figures = {"robot-map": maps.robot_map_figure(ros_map, robot, ROS_START, ROS_GOAL,
                                                      inflate=ROS_INFLATE)}  # fmt: skip
    assert tuple(figures) == SOLVING_FIGURE_NAMES
    return figures


def _ablation_store(folder: Path) -> Path:
    """A real ablation experiment (8 PFACO variants, 10 maps of the 10x10 set, 15-10) in a
    results store in ``folder``."""
    from acokit.experiments import ablation, run_experiment

    spec = ablation(datasets=["10x10"], budgets=["15-10"], limit=10, name="docs-ablation")
    run_experiment(spec, store=folder / "ablation.sqlite", workers=1)
    return folder / "ablation.sqlite"


def _sibling(name: str):
    """The docs hook module ``name``.py beside this one (hooks are files, not a package)."""
    spec = importlib.util.spec_from_file_location(f"docs_{name}", Path(__file__).with_name(
        f"{name}.py"))  # fmt: skip
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def draw_results() -> dict:
    """The racing study of "Tuning variants", drawn from benchmarks/results/racing.md (the
    numbers the page quotes, read by docs/hooks/measurements.py)."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    from acokit.figures import style

    m = _sibling("measurements")
    with mpl.rc_context(style.STYLE):
        fig = Figure(figsize=(style.figure_width("page"), 2.9), layout="constrained")
        axes = fig.subplots(1, 2, sharey=True)
        for ax, shape in zip(axes, ("continuous", "saturated"), strict=True):
            for k, (rule, column, label) in enumerate([
                ("wilcoxon", m.EQUAL, "Wilcoxon: equal ones eliminated"),
                ("f-race", m.EQUAL, "F-race: equal ones eliminated"),
                ("wilcoxon", m.KEPT, "Wilcoxon: planted better kept"),
                ("f-race", m.KEPT, "F-race: planted better kept"),
            ]):  # fmt: skip
                color, dashes, marker = style.line_style(k)
                counts = [r["instances"] for r in m._rows("racing") if r["rule"] == rule
                          and r["shape"] == shape]  # fmt: skip
                ax.plot([int(c) for c in counts], m._racing(rule, column, shape), color=color,
                        linestyle=dashes, marker=marker, label=label)  # fmt: skip
            ax.set_xscale("log")
            ax.set_xticks([10, 40, 200], ["10", "40", "200"])
            ax.minorticks_off()
            ax.set_xlabel("instances in the race")
            ax.set_title(f"{shape} costs")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel("share of races (%)")
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    return {"racing": fig, "plugin-inits": _plugin_inits()}


def _plugin_inits():
    """The example package's corridor-init beside uniform-init and ADPI, as the plugin guide's
    `acokit plot init` command draws it (the docs build needs the example installed)."""
    import acokit
    from acokit.figures import pheromone

    if "corridor-init" not in acokit.catalogue().plugins:
        raise RuntimeError("the docs build draws the example plugin package's corridor-init: "
                           "pip install -e examples/acokit-example-plugin")  # fmt: skip
    return pheromone.initial_pheromone_figure(
        MAP, START, GOAL, ["uniform-init", "corridor-init", "adpi"]
    )


def draw_comparing() -> tuple[dict, dict[str, str]]:
    """The figures and numbers of "Comparing variants", from its run (docs/hooks/comparing.py;
    800 runs, a few seconds on two cores)."""
    comparing = _sibling("comparing")
    with tempfile.TemporaryDirectory(prefix="acokit-docs-") as folder:
        store = comparing.run(Path(folder))
        figures = comparing.figures(store)
        assert tuple(figures) == COMPARING_FIGURE_NAMES
        return figures, comparing.numbers(store)
