"""Figures a publisher accepts as they come out (issue 29, part 6): TrueType fonts in PDF and
text as text in SVG (read back by poppler's ``pdffonts`` and an XML parser), every figure legible
at one column (3.5 in) and at a page (7.16 in) (no two texts overlap, none leaves the canvas:
tests/legibility.py), the paper's names and a colour-blind-safe style in the CD and ECDF figures,
axis units, legends off the data, Fig. 1, --dpi and --cmap, and the note under Fig. 3."""

from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import legibility
import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli

import acokit
from acokit import paper, recording
from acokit.experiments import load_results
from acokit.experiments.datasets import INSTANCE1
from acokit.figures import ablation, comparison, convergence, maps, pheromone, style
from acokit.figures.tour import tour_figure

ROOT = Path(__file__).resolve().parents[1]
INSTANCE1_MAP = ROOT / "examples" / "maps" / "instance1.map"
ROS_MAP = ROOT / "tests" / "data" / "rosmaps" / "tb3_sandbox.yaml"
START, GOAL = (0, 0), (9, 9)
SIZES = ("column", "page")
#: Okabe and Ito's palette (the lines use seven of its eight colours and a mid grey).
OKABE_ITO = {"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7",
             "#000000"}  # fmt: skip


@pytest.fixture(scope="module")
def grid() -> acokit.Grid:
    return acokit.Grid.from_ascii(INSTANCE1, name="instance1")


@pytest.fixture(scope="module")
def runs(grid) -> dict[str, list[acokit.Result]]:
    return recording.run_variants(grid, START, GOAL, list(paper.PAPER_VARIANTS), ants=8,
                                 iterations=5, seed=0, repetitions=2)  # fmt: skip


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    """A real ablation (8 variants, 8 maps of 10x10, budget 5-3) in a results store."""
    from acokit.experiments import ablation, run_experiment

    path = tmp_path_factory.mktemp("publish") / "ablation.sqlite"
    spec = ablation(datasets=["10x10"], budgets=["5-3"], limit=8, name="publish")
    run_experiment(spec, store=path, workers=1)
    return path


def many_configurations(n_variants: int = 8, budgets=("15-10", "30-20")) -> pd.DataFrame:
    """Runs of ``n_variants x len(budgets)`` configurations on 30 instances (16 by default):
    the paper's variants and ablations, lengths with a small effect per configuration."""
    names = ["as", "eas", "mmas", "ncaaco", "ihmaco", "pfaco", "pfaco-no-adpi", "pfaco-no-ltos",
             "pfaco-no-psprs", "pfaco-no-adpi-ltos", "acs", "asrank"][:n_variants]  # fmt: skip
    rng = np.random.default_rng(0)
    configs = [(v, b) for b in budgets for v in names]
    return pd.DataFrame([{"variant": v, "dataset": "10x10", "instance": f"i{i:03d}",
                          "budget": b, "repetition": 0,
                          "length": float(round(rng.uniform(10, 20) + 0.2 * j + rng.normal()))}
                         for i in range(30) for j, (v, b) in enumerate(configs)])  # fmt: skip


def every_figure(kind: str, size: str, grid, runs, store):
    finals = {name: rs[0] for name, rs in runs.items()}
    if kind == "map":
        return maps.map_figure(grid, START, GOAL, size=size)
    if kind == "path":
        recorder = recording.WalkRecorder(0)
        best = acokit.solve(grid, START, GOAL, "pfaco", 8, 3, seed=0, on_iteration=recorder)
        return maps.path_figure(grid, best, START, GOAL, walks=recorder, size=size)
    if kind == "fig2":
        return pheromone.pheromone_figure(grid, START, GOAL, finals, size=size,
                                         title="Instance 1 (reconstruction), 8 ants, 5 "
                                               "iterations")  # fmt: skip
    if kind == "fig2-each":
        if size == "column":  # six colour bars do not fit: refused (test above); two do
            finals = {k: finals[k] for k in ("as", "pfaco")}
        return pheromone.pheromone_figure(grid, START, GOAL, finals, size=size, colorbar="each")
    if kind == "fig3":
        return pheromone.initial_pheromone_figure(grid, START, GOAL, size=size)
    if kind == "fig4":
        return convergence.convergence_figure(runs, size=size, title="Instance 1, 8-5")
    if kind == "history":
        return convergence.convergence_figure(load_results(store), size=size)
    if kind == "ablation":
        return ablation.ablation_figure(load_results(store), size=size)
    if kind == "tour":
        from acokit.tsp import TSPProblem, solve_tsp

        cities = np.random.default_rng(1).random((30, 2)) * 100
        problem = TSPProblem.from_coords(cities, candidates=8)
        tour = solve_tsp(problem, variant="acs-2opt", ants=5, iterations=5, seed=0)
        return tour_figure(problem, tour, optimal=tour.route[::-1], size=size)
    if kind == "cd":
        return comparison.cd_figure(load_results(store), size=size)
    if kind == "cd-16":
        return comparison.cd_figure(many_configurations(), size=size, method="nemenyi")
    if kind == "cd-dunn":
        return comparison.cd_figure(many_configurations(5, ("5-3",)), size=size,
                                     method="bonferroni-dunn")  # fmt: skip
    if kind == "ecdf":
        return comparison.ecdf_figure(load_results(store), size=size)
    if kind == "robot-map":
        if size == "column":  # three panels in a row: refused at a column's width
            return None
        ros = acokit.read_map(ROS_MAP)
        res = acokit.solve(ros, (-2.0, -0.5), (2.0, 0.5), units="m", inflate=0.15, ants=8,
                           iterations=3, seed=0)  # fmt: skip
        return maps.robot_map_figure(ros, res, (-2.0, -0.5), (2.0, 0.5), inflate=0.15,
                                         size=size)  # fmt: skip
    raise AssertionError(kind)


KINDS = ("map", "path", "fig2", "fig2-each", "fig3", "fig4", "history", "ablation", "tour", "cd",
         "cd-16", "cd-dunn", "ecdf", "robot-map")  # fmt: skip


# ----------------------------------------------------------------------- fonts


def pdf_fonts(path: Path) -> list[str]:
    """The font table ``pdffonts`` (poppler-utils) prints: one line per embedded font."""
    assert shutil.which("pdffonts"), "pdffonts (apt-get install poppler-utils) is needed"
    out = subprocess.run(["pdffonts", str(path)], capture_output=True, text=True, check=True)
    return out.stdout.splitlines()[2:]


@pytest.mark.parametrize("kind", ["fig2", "fig3", "cd", "map"])
def test_pdf_embeds_truetype_fonts_and_svg_keeps_text(tmp_path, kind, grid, runs, store):
    fig = every_figure(kind, "page", grid, runs, store)
    style.save(fig, tmp_path / "f.svg")
    root = ET.parse(tmp_path / "f.svg").getroot()
    texts = " ".join("".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text"))
    drawn = [t.get_text() for _, t in legibility.drawn_texts(fig)]
    assert len(drawn) > 5
    for text in drawn:  # every text of the figure is text in the file
        assert all(line in texts for line in text.splitlines()), (text, texts)
    # glyphs drawn as paths would be <use xlink:href="#DejaVuSans-..."> references
    assert not any("DejaVuSans" in (u.get("{http://www.w3.org/1999/xlink}href") or "")
                   for u in root.iter("{http://www.w3.org/2000/svg}use"))  # fmt: skip
    fig.axes[0].set_title(r"$\alpha = 1$, $\beta$")  # mathtext too: its glyphs are fonts
    style.save(fig, tmp_path / "f.pdf")
    fonts = pdf_fonts(tmp_path / "f.pdf")
    assert len(fonts) >= 2, fonts  # DejaVu Sans and its oblique (mathtext's italics)
    assert not [f for f in fonts if "Type 3" in f], fonts
    assert all(re.search(r"\bTrueType\b", f) and " yes " in f for f in fonts), fonts


def test_the_ci_installs_pdffonts():
    assert "poppler-utils" in (ROOT / ".ci" / "run").read_text()


# ----------------------------------------------------------------------- legibility


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("kind", KINDS)
def test_every_figure_is_legible(kind, size, grid, runs, store):
    fig = every_figure(kind, size, grid, runs, store)
    if fig is None:
        return
    assert fig.get_size_inches()[0] == style.SIZES[size]
    assert legibility.problems(fig) == []
    assert len(legibility.drawn_texts(fig)) > 5


def test_a_robot_map_figure_at_a_column_is_refused_in_one_line():
    ros = acokit.read_map(ROS_MAP)
    res = acokit.solve(ros, (-2.0, -0.5), (2.0, 0.5), units="m", ants=4, iterations=1, seed=0)
    with pytest.raises(acokit.ConfigError, match="^the robot map figure's three panels need a "
                       "page's width: size page .7.16 in. or 5 in or more, not 3.5 in$"):  # fmt: skip
        maps.robot_map_figure(ros, res, (-2.0, -0.5), (2.0, 0.5), size="column")


def test_the_legibility_check_finds_overlaps_and_clipped_text():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.5, 2))
    ax = fig.subplots()
    ax.set_xticks(np.arange(0, 1.01, 0.02))  # 51 tick labels on 3.5 in
    ax.text(1.5, 0.5, "outside", transform=ax.transAxes)
    found = legibility.problems(fig)
    assert any("overlaps" in p for p in found)
    assert any("'outside' leaves the canvas" in p for p in found)


def test_fig2_with_a_shared_colour_bar_keeps_its_labels_inside(grid, runs):
    finals = {name: rs[0] for name, rs in runs.items()}
    for size in SIZES:
        fig = pheromone.pheromone_figure(grid, START, GOAL, finals, colorbar="shared", size=size)
        texts = legibility.drawn_texts(fig)
        kinds = {t.get_text() for _, t in texts}
        assert "pheromone (max into cell)" in kinds and "x (cells)" in kinds
        assert legibility.problems(fig) == []
    # at a column, three variants to a row: paths above heat maps, twice
    fig = pheromone.pheromone_figure(grid, START, GOAL, finals, size="column")
    heat = [ax for ax in fig.axes if any(im.get_gid() == "pheromone" for im in ax.get_images())]
    assert len(heat) == 6 and len({round(ax.get_position().y0, 3) for ax in heat}) == 2


# ----------------------------------------------------------------------- names and colours


def test_cd_diagram_uses_display_names_and_never_repeats_a_style(store):
    fig = comparison.cd_figure(many_configurations(12), method="nemenyi")  # 24 configurations
    ax = fig.axes[0]
    elbows = [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("elbow:")]
    assert len(elbows) == 24
    # the dash pattern as drawn (offset, on-off lengths), before scaling by the line width
    styles = [(ln.get_color(), ln.get_linestyle(), str(ln._unscaled_dash_pattern))
              for ln in elbows]  # fmt: skip
    looks = {(c, d) for c, _, d in styles}
    assert len(looks) == 24  # no two configurations drawn alike
    assert {c.upper() for c, _, _ in styles} <= OKABE_ITO | {"#888888"}
    marks = [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("rank:")]
    assert len({(ln.get_color(), ln.get_marker()) for ln in marks}) == 24
    labels = {t.get_text() for t in ax.texts}
    assert any(t.startswith("EliteACO-15-10 (") or t.endswith(") EliteACO-15-10") for t in labels)
    assert any("NCAACO (approx.)-30-20" in t for t in labels)
    assert any("PFACO w/o ADPI-15-10" in t for t in labels)
    assert not any(re.search(r"\bEAS-|MMAS-|NCAACO\(approx\)", t) for t in labels), labels
    # the text colour is the line's: a reader matches them without counting
    for ln in elbows:
        name = ln.get_gid().removeprefix("elbow:")
        (text,) = [t for t in ax.texts if name in t.get_text() and
                   re.fullmatch(rf"(\(\d+\.\d+\) )?{re.escape(name)}( \(\d+\.\d+\))?",
                                t.get_text())]  # fmt: skip
        assert text.get_color() == ln.get_color()
    fig = comparison.cd_figure(load_results(store))
    assert any("PFACO w/o ADPI" in t.get_text() for t in fig.axes[0].texts)


def test_ecdf_uses_display_names(store):
    fig = comparison.ecdf_figure(load_results(store))
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "PFACO-5-3" in legend and "PFACO w/o ADPI, PSPRS, LTOS-5-3" in legend, legend
    assert not any("pfaco-no" in t for t in legend)
    left, right = fig.axes[:2]
    assert left.get_xlabel() == "iteration" and right.get_ylabel() == "ERT (iterations)"


def test_line_styles_differ_in_colour_and_dashes_past_the_palette():
    looks = [style.line_style(k)[:2] for k in range(64)]
    assert len({(c, str(d)) for c, d in looks}) == 64
    assert {c for c, _ in looks} <= OKABE_ITO | {"#888888"}


# ----------------------------------------------------------------------- units and legends


def test_axes_carry_their_units(grid, runs, store):
    fig = every_figure("path", "column", grid, runs, store)
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == ("x (cells)", "y (cells)")
    fig = convergence.convergence_figure(runs)
    assert {ax.get_ylabel() for ax in fig.axes} == {"path length (cells)"}
    assert fig.axes[-1].get_xlabel() == "iteration"
    assert (
        convergence.convergence_figure(load_results(store)).axes[0].get_ylabel()
        == "gap to optimum (%)"
    )
    labels = {ax.get_xlabel() for ax in ablation.ablation_figure(load_results(store)).axes}
    assert any("(%)" in lab for lab in labels) and any("(ms)" in lab or "(s)" in lab
                                                       for lab in labels)  # fmt: skip


def test_path_figure_has_a_legend(grid):
    recorder = recording.WalkRecorder(1)
    best = acokit.solve(grid, START, GOAL, "pfaco", 8, 3, seed=0, on_iteration=recorder)
    fig = maps.path_figure(grid, best, START, GOAL, walks=recorder)
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == [
        "best path (PFACO)",
        "ants' walks of iteration 2",
        "start",
        "goal",
        "obstacle",
    ]
    fig = maps.path_figure(grid, best.path, START, GOAL)
    assert [t.get_text() for t in fig.legends[0].get_texts()][0] == "path"


def test_tour_legend_is_off_the_data(grid, runs, store):
    for size in SIZES:
        fig = every_figure("tour", size, grid, runs, store)
        fig.canvas.draw()
        (legend,) = fig.legends
        assert [t.get_text() for t in legend.get_texts()] == ["optimal", "tour", "city 1"]
        box = legend.get_window_extent()
        assert box.y1 <= fig.axes[0].get_window_extent().y0  # below the axes, not on it


# ----------------------------------------------------------------------- Fig. 1, Fig. 3


def test_map_figure_is_fig_1(grid):
    fig = maps.map_figure(grid, START, GOAL)
    ax = fig.axes[0]
    assert ax.get_title() == "instance1: 10 x 10 cells, 27 blocked"
    (obstacles,) = [im for im in ax.get_images() if im.get_gid() == "obstacles"]
    assert np.array_equal(~np.ma.getmaskarray(obstacles.get_array()), ~grid.free)
    start = next(ln for ln in ax.get_lines() if ln.get_gid() == "start")
    goal = next(ln for ln in ax.get_lines() if ln.get_gid() == "goal")
    assert (start.get_xdata()[0], start.get_ydata()[0]) == START
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == GOAL
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["free", "obstacle", "start",
                                                                  "goal"]  # fmt: skip
    bare = maps.map_figure(grid)
    assert not [ln for ln in bare.axes[0].get_lines() if ln.get_gid() in ("start", "goal")]
    assert not grid.free[2, 1]  # row 2, column 1
    with pytest.raises(acokit.ConfigError, match="^start 1,2 is an obstacle$"):
        maps.map_figure(grid, (1, 2))
    with pytest.raises(acokit.ConfigError, match="^goal 10,0 is outside the 10x10 map$"):
        maps.map_figure(grid, None, (10, 0))


def test_fig3_notes_panels_that_coincide_on_the_map(grid):
    problem = acokit.grid.GridProblem(grid, START, GOAL)
    names = list(paper.PAPER_INITS)
    panels = [pheromone.normalised(pheromone.cell_pheromone(
        problem, recording.initial_pheromone(grid, START, GOAL, n))) for n in names]  # fmt: skip
    same = pheromone.coinciding(panels)
    # computed here by hand: the largest difference over free cells of each pair of panels
    free = grid.free
    by_hand = [(i, j, float(np.abs(panels[i][free] - panels[j][free]).max()))
               for i in range(6) for j in range(i + 1, 6)]  # fmt: skip
    assert same == [(i, j, d) for i, j, d in by_hand if d <= pheromone.COINCIDE]
    assert [(i, j) for i, j, _ in same] == [(3, 5)]  # (d) IACO-SFLA and (f) ADPI
    d = same[0][2]
    fig = pheromone.initial_pheromone_figure(grid, START, GOAL)
    note = fig._supxlabel
    assert note is not None and note.get_gid() == "coincide-note"
    assert f"(d) IACO-SFLA and (f) ADPI, at most {100 * d:.1f}% apart" in note.get_text()
    assert 0 < d < 0.05
    # two strategies that differ everywhere: no note
    fig = pheromone.initial_pheromone_figure(grid, START, GOAL, ["uniform-init", "adpi"])
    assert fig._supxlabel is None
    # a panel against itself coincides exactly
    assert pheromone.coinciding([panels[0], panels[0]]) == [(0, 1, 0.0)]


# ----------------------------------------------------------------------- the CLI


def test_cli_plot_map_dpi_and_cmap(tmp_path, monkeypatch, capsys):
    from PIL import Image

    out = tmp_path / "fig1.png"
    code, _, err = run_cli(monkeypatch, capsys, "plot", "map", INSTANCE1_MAP, "--start", "0,0",
                           "--goal", "9,9", "--dpi", "100", "-o", out)  # fmt: skip
    assert code == 0, err
    with Image.open(out) as image:
        assert image.size[0] == 350 and image.info["dpi"][0] == pytest.approx(100, abs=0.1)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "map", INSTANCE1_MAP, "-o",
                           tmp_path / "bare.pdf", "-q")  # fmt: skip
    assert code == 0, err
    assert not [f for f in pdf_fonts(tmp_path / "bare.pdf") if "Type 3" in f]
    out = tmp_path / "init.png"
    code, _, err = run_cli(monkeypatch, capsys, "plot", "init", INSTANCE1_MAP, "--start", "0,0",
                           "--goal", "9,9", "--cmap", "cividis", "--strategy", "adpi", "-o", out,
                           "-q")  # fmt: skip
    assert code == 0, err
    for args, words in ((["--dpi", "10"], "Invalid value for '--dpi': 10 is not in the range "
                                          "50<=x<=2400"),
                        (["--dpi", "many"], "'many' is not a valid integer"),
                        (["--cmap", "jett"], "'jett' is not a matplotlib colormap; did you mean "
                                             "jet"),
                        (["--cmap", "nothing-like-it"], "perceptually uniform: viridis")):  # fmt: skip
        bad = tmp_path / "bad.png"
        code, _, err = run_cli(monkeypatch, capsys, "plot", "init", INSTANCE1_MAP, "--start",
                               "0,0", "--goal", "9,9", *args, "-o", bad)  # fmt: skip
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err
        assert not bad.exists()
    code, _, err = run_cli(monkeypatch, capsys, "plot", "map", INSTANCE1_MAP, "--start", "1,2",
                           "-o", tmp_path / "x.png")  # fmt: skip
    assert code == 2 and err.strip() == "acokit: error: start 1,2 is an obstacle", err


def test_cli_every_plot_subcommand_takes_dpi():
    from acokit.cli.plot import plot

    for name, command in plot.commands.items():
        params = {p.name for p in command.params}
        assert "dpi" in params, name
        heat = name in ("pheromone", "init")
        assert ("cmap" in params) == heat, name
