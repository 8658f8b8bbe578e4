"""mkdocs hook: draw the Figures page's images during the build, from real acokit runs.

Every image on ``figures.md`` comes from a small, fast run through the public API
(``acokit.solve``, ``acokit.plotting``, ``acokit.stats_plots``, ``acokit.experiments``) on
the bundled reconstruction of Instance 1 and on the 10x10 dataset (and, for "Solving maps", on
the bundled ROS map ``tests/data/rosmaps/tb3_sandbox.yaml``), and is added to the site as
a generated file under ``img/figures/``, so nothing is committed and the images always show
what the current code draws. Registered in ``mkdocs.yml`` under ``hooks:``.
"""

from __future__ import annotations

import io
import logging
import tempfile
import time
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


def on_files(files: Files, config) -> Files:
    """Add the figures as generated PNGs; keep this hook itself out of the site."""
    from mkdocs.structure.files import File

    for file in [f for f in files if f.src_uri.startswith("hooks/")]:
        files.remove(file)
    began = time.perf_counter()
    figures = {**draw(), **draw_solving()}
    for name, fig in figures.items():
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI)
        files.append(File.generated(config, f"img/figures/{name}.png", content=buffer.getvalue()))
    log.info("figures: drew %d images in %.1f s", len(figures), time.perf_counter() - began)
    return files


# No CD diagram: its Wilcoxon tests take seconds on ties; "Comparing variants" shows one.
FIGURE_NAMES = ("fig1-map", "path", "fig2-pheromone", "fig2-pheromone-each",
                "fig3-initial-pheromone", "fig4-convergence", "ablation", "ecdf", "tour")  # fmt: skip
#: The images of "Solving maps" (solving.md).
SOLVING_FIGURE_NAMES = ("robot-map",)


def draw() -> dict:
    """Each figure of the page, from runs small enough for every docs build (about 1 s of
    solving; drawing and saving take the rest)."""
    import numpy as np

    import acokit
    from acokit import plotting, stats_plots
    from acokit.tsp import TSPProblem, solve_tsp

    grid = acokit.read_map(MAP)
    budget = "30 ants, 20 iterations"
    recorder = plotting.WalkRecorder(iteration=0)
    best = acokit.solve(grid, START, GOAL, "pfaco", 30, 20, seed=0, on_iteration=recorder)
    runs = plotting.run_variants(grid, START, GOAL, list(plotting.PAPER_VARIANTS), 30, 20,
                                 seed=0, repetitions=5)  # fmt: skip
    first = {name: results[0] for name, results in runs.items()}
    folder = tempfile.TemporaryDirectory(prefix="acokit-docs-")
    store = _ablation_store(Path(folder.name))
    cities = np.random.default_rng(1).random((40, 2)) * 100
    problem = TSPProblem.from_coords(cities, candidates=10)
    tour = solve_tsp(problem, variant="acs-2opt", ants=10, iterations=20, seed=0)
    figures = {
        "fig1-map": plotting.map_figure(grid, START, GOAL),
        "path": plotting.path_figure(grid, best, START, GOAL, walks=recorder),
        "fig2-pheromone": plotting.pheromone_figure(grid, START, GOAL, first),
        "fig2-pheromone-each": plotting.pheromone_figure(grid, START, GOAL, first,
                                                         colorbar="each"),
        "fig3-initial-pheromone": plotting.initial_pheromone_figure(grid, START, GOAL),
        "fig4-convergence": plotting.convergence_figure(runs, title=f"{WHERE}, {budget}"),
        "ablation": plotting.ablation_figure(store),
        "ecdf": stats_plots.ecdf_figure(store),
        "tour": plotting.tour_figure(problem, tour, title=f"ACS + 2-opt on 40 random cities: "
                                                          f"length {tour.length:.0f}"),
    }  # fmt: skip
    folder.cleanup()
    assert tuple(figures) == FIGURE_NAMES
    return figures


def draw_solving() -> dict:
    """The figure of "Solving maps": the bundled ROS map, inflated, and PFACO's path in metres
    (30 ants, 20 iterations: about 0.5 s of solving)."""
    import acokit
    from acokit import plotting

    ros_map = acokit.read_map(ROS_MAP)
    robot = acokit.solve(ros_map, ROS_START, ROS_GOAL, units="m", inflate=ROS_INFLATE, seed=0)
    figures = {"robot-map": plotting.robot_map_figure(ros_map, robot, ROS_START, ROS_GOAL,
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
