"""Figures at publication standard by default: each default is checked on a real Figure
(its artists, and its pixels where the claim is about what a reader sees), against values
computed here by hand, by scipy or by the test's own Dijkstra."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import legibility
import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.text import Text
from oracle import dijkstra, read_free
from scipy import stats

import acokit
from acokit import paper, recording
from acokit.experiments.datasets import INSTANCE1
from acokit.figures import ablation, convergence, maps, pheromone, style
from acokit.grid import GridProblem

START, GOAL = (0, 0), (9, 9)
INSTANCE1_MAP = Path(__file__).resolve().parents[1] / "examples" / "maps" / "instance1.map"
PAPER_NAMES = ["AS", "EliteACO", "MMACO", "NCAACO (approx.)", "IHMACO", "PFACO"]


@pytest.fixture(scope="module")
def grid() -> acokit.Grid:
    return acokit.Grid.from_ascii(INSTANCE1, name="instance1")


@pytest.fixture(scope="module")
def runs(grid) -> dict[str, list[acokit.Result]]:
    return recording.run_variants(grid, START, GOAL, list(paper.PAPER_VARIANTS), ants=10,
                                 iterations=6, seed=0, repetitions=2)  # fmt: skip


@pytest.fixture(scope="module")
def finals(runs) -> dict[str, acokit.Result]:
    return {name: rs[0] for name, rs in runs.items()}


def heat_images(fig):
    return [im for ax in fig.axes for im in ax.get_images() if im.get_gid() == "pheromone"]


def colorbars(fig):
    return [ax for ax in fig.axes if ax.get_gid() == "colorbar"]


def srgb_lightness(rgb: np.ndarray) -> np.ndarray:
    """CIE L* of sRGB colours (D65), from the standard's formulas."""
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    y = linear @ np.array([0.2126, 0.7152, 0.0722])
    f = np.where(y > (6 / 29) ** 3, np.cbrt(y), y / (3 * (6 / 29) ** 2) + 4 / 29)
    return 116 * f - 16


def drawn(fig) -> np.ndarray:
    """The figure rendered by Agg as greyscale (ITU-R 601 luma), rows top to bottom."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3].astype(float)
    return rgb @ np.array([0.299, 0.587, 0.114])


# ----------------------------------------------------------------------- colour


@pytest.mark.parametrize("name", style.UNIFORM_CMAPS)
def test_offered_colormaps_rise_evenly_in_lightness(name):
    import matplotlib as mpl

    lightness = srgb_lightness(mpl.colormaps[name](np.linspace(0, 1, 256))[:, :3])
    steps = np.diff(lightness)
    assert (steps > 0).all()  # monotonic: order of values = order of lightness
    assert steps.std() / steps.mean() < 0.35  # and nearly even (jet fails both)


def test_jet_is_not_perceptually_uniform():
    import matplotlib as mpl

    assert not (
        np.diff(srgb_lightness(mpl.colormaps["jet"](np.linspace(0, 1, 256))[:, :3])) > 0
    ).all()


def test_heat_maps_default_to_viridis(grid, finals):
    figures = [pheromone.pheromone_figure(grid, START, GOAL, finals),
               pheromone.initial_pheromone_figure(grid, START, GOAL, ["uniform-init", "adpi"])]  # fmt: skip
    for fig in figures:
        assert {im.get_cmap().name for im in heat_images(fig)} == {"viridis"}
    with pytest.raises(acokit.ConfigError, match="cmap"):
        pheromone.pheromone_figure(grid, START, GOAL, finals, cmap="no-such-map")


def test_obstacles_stay_distinct_in_greyscale(grid, finals):
    """Rendered in greyscale, an obstacle cell is textured (its hatch), a free heat-map cell
    is flat, whatever its value: lightness alone could not tell a dark cell from a wall."""
    fig = pheromone.pheromone_figure(grid, START, GOAL, {"pfaco": finals["pfaco"]}, size="column")
    (hatch,) = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "obstacle-hatch"][:1]
    grey = drawn(fig)
    heat_ax = heat_images(fig)[0].axes
    on_path = {tuple(p) for p in np.asarray(finals["pfaco"].path)}
    spreads = {True: [], False: []}
    for y in range(grid.height):
        for x in range(grid.width):
            if (x, y) in on_path or (x, y) in (START, GOAL):
                continue
            cx, cy = heat_ax.transData.transform((x, y))
            row, col = grey.shape[0] - int(round(cy)), int(round(cx))
            block = grey[row - 3 : row + 4, col - 3 : col + 4]
            spreads[bool(grid.free[y, x])].append(block.std())
    assert min(spreads[False]) > 15  # every wall shows its hatch
    assert np.median(spreads[True]) < 1.0  # free cells are flat colour
    # the hatch covers exactly the blocked cells
    centres = hatch.get_path().vertices.reshape(-1, 5, 2)[:, :4].mean(axis=1)
    assert sorted(map(tuple, centres.astype(int))) == sorted(
        (x, y) for y, x in zip(*np.nonzero(~grid.free), strict=True))  # fmt: skip


# ----------------------------------------------------------------------- names


def test_titles_use_the_papers_algorithm_names(grid, finals):
    fig = pheromone.pheromone_figure(grid, START, GOAL, finals)
    tops = [ax.get_title().splitlines()[0] for ax in fig.axes if ax.get_title()]
    assert tops == PAPER_NAMES
    assert paper.display_name("pfaco-no-adpi-no-ltos") == "PFACO w/o ADPI, LTOS"
    assert paper.display_name("my-variant") == "my-variant"
    fig = convergence.convergence_figure({"eas": [finals["eas"]], "mmas": [finals["mmas"]]})
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[:2] == ["EliteACO", "MMACO"]


# ----------------------------------------------------------------------- sizes and fonts


def all_figures(grid, runs, finals, size):
    table = pd.DataFrame({"variant": ["pfaco", "as"] * 3, "gap": [0, 0.1] * 3,
                          "time_s": [1.0, 2.0] * 3})  # fmt: skip
    return {
        "path": maps.path_figure(grid, finals["pfaco"], START, GOAL, size=size),
        "pheromone": pheromone.pheromone_figure(grid, START, GOAL, finals, size=size),
        "convergence": convergence.convergence_figure(runs, size=size),
        "init": pheromone.initial_pheromone_figure(grid, START, GOAL, size=size),
        "ablation": ablation.ablation_figure(table, size=size),
    }


@pytest.mark.parametrize("size,width", [("column", 3.5), ("page", 7.16)])
def test_size_presets_set_the_width_and_fonts_stay_readable(grid, runs, finals, size, width):
    for name, fig in all_figures(grid, runs, finals, size).items():
        assert fig.get_size_inches()[0] == pytest.approx(width), name
        FigureCanvasAgg(fig).draw()  # ticks are made when drawn
        sizes = {t.get_fontsize() for t in fig.findobj(Text) if t.get_text() and t.get_visible()}
        assert sizes and min(sizes) >= 6 and max(sizes) <= 9, (name, sizes)
        height = fig.get_size_inches()[1]
        assert 1.0 < height < 9.0, (name, height)


def test_default_sizes_follow_the_paper(grid, runs, finals):
    """Fig. 2 spans both columns, Fig. 3 fills one column (pfaco.tex: figure*, linewidth)."""
    assert pheromone.pheromone_figure(grid, START, GOAL, finals).get_size_inches()[0] == 7.16
    assert pheromone.initial_pheromone_figure(grid, START, GOAL).get_size_inches()[0] == 3.5
    assert convergence.convergence_figure(runs).get_size_inches()[0] == 3.5


@pytest.mark.parametrize("bad", ["a4", 0, -3.5, float("nan"), 100, True])
def test_bad_size_is_refused(grid, finals, bad):
    with pytest.raises(acokit.ConfigError, match="'size' must be one of column, page"):
        maps.path_figure(grid, finals["pfaco"], START, GOAL, size=bad)


# ----------------------------------------------------------------------- colour bars


def test_shared_colorbar_puts_every_panel_on_one_labelled_scale_by_default(grid, finals):
    problem = GridProblem(grid, START, GOAL)
    for fig in (pheromone.pheromone_figure(grid, START, GOAL, finals),
                pheromone.pheromone_figure(grid, START, GOAL, finals, colorbar="shared"),
                pheromone.pheromone_figure(grid, START, GOAL, finals, size="column")):  # fmt: skip
        (bar,) = colorbars(fig)
        assert bar.get_ylabel() == "pheromone (max into cell)"
        # the largest pheromone on a legal move into a free cell, over every run
        top = max(res.pheromone[problem.neighbors >= 0].max() for res in finals.values())
        images = heat_images(fig)
        assert len(images) == len(finals)
        assert all(im.get_clim() == pytest.approx((0.0, top)) for im in images)


def test_each_panel_has_its_own_colorbar_as_an_option(grid, finals):
    fig = pheromone.pheromone_figure(grid, START, GOAL, finals, colorbar="each")
    bars = colorbars(fig)
    assert len(bars) == len(finals)
    assert bars[-1].get_ylabel() == "pheromone (max into cell)"
    for im in heat_images(fig):
        assert im.get_clim()[1] == pytest.approx(np.nanmax(im.get_array()))
    with pytest.raises(acokit.ConfigError, match="'colorbar' must be each or shared"):
        pheromone.pheromone_figure(grid, START, GOAL, finals, colorbar="both")
    # six colour bars do not fit a column: refused in one line, two panels do fit
    with pytest.raises(acokit.ConfigError, match="^a colour bar per panel does not fit 6 "
                       "panels at 3.5 in: use the shared colour bar, or size page"):  # fmt: skip
        pheromone.pheromone_figure(grid, START, GOAL, finals, colorbar="each", size="column")
    two = {k: finals[k] for k in ("as", "pfaco")}
    fig = pheromone.pheromone_figure(grid, START, GOAL, two, colorbar="each", size="column")
    assert len(colorbars(fig)) == 2 and legibility.problems(fig) == []


def test_init_figure_has_one_colorbar_for_all_panels(grid):
    fig = pheromone.initial_pheromone_figure(grid, START, GOAL)
    (bar,) = colorbars(fig)
    assert bar.get_ylabel() == "initial pheromone / max"
    assert {im.get_clim() for im in heat_images(fig)} == {(0.0, 1.0)}


# ----------------------------------------------------------------------- convergence


def test_convergence_marks_the_optimum_of_the_instance(grid, runs):
    exact = dijkstra(read_free(INSTANCE1_MAP), START, GOAL)
    assert exact == pytest.approx(16.828427, abs=1e-6)  # the reconstruction's optimum
    fig = convergence.convergence_figure(runs)
    optimum = [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == "optimum"]
    assert len(optimum) == 2  # in both panels
    assert all(np.allclose(line.get_ydata(), exact) for line in optimum)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "optimum (16.83)" in legend
    assert "band: min-max over 2 runs" in legend
    fig = convergence.convergence_figure(runs, optimum=False)
    assert not [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "optimum"]


def band(fig, gid: str) -> np.ndarray:
    (poly,) = [c for ax in fig.axes for c in ax.collections
               if isinstance(c, PolyCollection) and c.get_gid() == gid]  # fmt: skip
    return poly.get_paths()[0].vertices


def test_bands_are_clipped_at_zero_and_say_what_they_are():
    # gaps of four runs: mean 10, population SD 17.32, so mean - SD would be -7.32
    gaps = [0.0, 0.0, 0.0, 40.0]
    rows = [{"variant": "pfaco", "history_best": [g, g], "optimum": 1.0,
             "instance": f"i{k}"} for k, g in enumerate(gaps)]  # fmt: skip
    frame = pd.DataFrame(rows)
    frame["history_best"] = [[1 + g / 100] * 2 for g in gaps]  # lengths, gap g % each
    fig = convergence.convergence_figure(frame, spread="std")
    ys = band(fig, "band:history_best:pfaco")[:, 1]
    sd = np.std(gaps)
    assert sd == pytest.approx(17.3205, abs=1e-4)
    assert ys.min() == pytest.approx(0.0, abs=1e-9)  # clipped, not 10 - 17.32
    assert ys.max() == pytest.approx(10.0 + sd)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "band: mean ± 1 SD over 4 runs" in legend and "optimum (gap 0)" in legend


def test_coinciding_lines_stay_distinct():
    same = [SimpleNamespace(history_best=np.array([5.0, 4.0, 4.0, 3.0] * 3), optimum=3.0)]
    fig = convergence.convergence_figure({"as": same, "eas": same, "mmas": same, "pfaco": same})
    lines = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() != "optimum"]
    assert len(lines) == 4
    assert all(np.array_equal(ln.get_ydata(), lines[0].get_ydata()) for ln in lines)
    assert len({ln.get_marker() for ln in lines}) == 4
    assert len({ln.get_linestyle() for ln in lines}) == 4  # dash patterns, not only colours
    # the markers are staggered, so that every line shows its marker where they overlap
    assert len({str(ln.get_markevery()) for ln in lines}) == 4


# ----------------------------------------------------------------------- initial pheromone


def test_init_panels_are_the_papers_in_its_order_with_approximations_marked(grid):
    fig = pheromone.initial_pheromone_figure(grid, START, GOAL)
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert [t.splitlines()[0] for t in titles] == [
        "(a) constant", "(b) inverse distance", "(c) NCAACO", "(d) IACO-SFLA", "(e) MsAACO",
        "(f) ADPI"]  # fmt: skip
    marked = ["(approx.)" in t for t in titles]
    assert marked == [False, True, True, True, True, False]
    reg = acokit.catalogue()
    for name, mark in zip(paper.PAPER_INITS, marked, strict=True):
        says = reg.plugin_class(name).source.lower()
        # the plugin's own source agrees: an approximation, or a formula read from prose
        assert mark == (says.startswith("approximation") or "read from" in says), name


# ----------------------------------------------------------------------- ablation


def test_ablation_intervals_are_t_intervals_of_the_mean():
    gaps = [0.01, 0.02, 0.03, 0.06]  # in %: 1, 2, 3, 6; mean 3, s = sqrt(14 / 3)
    times = [1.0, 1.5, 2.0, 3.5]
    frame = pd.DataFrame({"variant": "pfaco", "dataset": "10x10", "budget": "30-20",
                          "gap": gaps, "time_s": times})  # fmt: skip
    frame = pd.concat([frame, frame.assign(variant="as", gap=[0.1] * 4)], ignore_index=True)
    table = ablation.ablation_table(frame)
    half = 3.182446305284263 * math.sqrt(14 / 3) / 2  # t(0.975, 3) s / sqrt(n), by hand
    assert table.loc["pfaco", "gap_ci_low"] == pytest.approx(3 - half)
    assert table.loc["pfaco", "gap_ci_high"] == pytest.approx(3 + half)
    low, high = stats.t.interval(0.95, 3, loc=np.mean(times), scale=stats.sem(times))
    assert (table.loc["pfaco", "time_ci_low"], table.loc["pfaco", "time_ci_high"]) == (
        pytest.approx(low), pytest.approx(high))  # fmt: skip
    assert table.loc["as", "gap_ci_low"] == table.loc["as", "gap_ci_high"] == pytest.approx(10)
    assert table.loc["pfaco", "gap_n"] == 4
    fig = ablation.ablation_figure(frame)
    title = fig.get_suptitle()
    for words in ("10x10", "30-20 (ants-iterations)", "n = 4 runs per variant",
                  "95% t interval of the mean"):  # fmt: skip
        assert words in title
    gap_ax = fig.axes[1]
    assert "95% CI" in gap_ax.get_xlabel() and "SD" not in gap_ax.get_xlabel()
    (caps,) = [c for c in gap_ax.collections if c.get_gid() == "gap_ci"]
    segments = {tuple(np.round(s[:, 0], 9)) for s in caps.get_segments()}
    # PFACO's interval, its lower end drawn at 0 (a gap is not negative)
    assert (0.0, round(3 + half, 9)) in segments


def test_ablation_interval_of_one_run_is_not_drawn():
    frame = pd.DataFrame({"variant": ["pfaco"], "gap": [0.05], "time_s": [1.0]})
    table = ablation.ablation_table(frame)
    assert np.isnan(table.loc["pfaco", "gap_ci_low"])
    fig = ablation.ablation_figure(frame)
    assert "n = 1" in fig.get_suptitle() and "not recorded" in fig.get_suptitle()
    with pytest.raises(acokit.ConfigError, match="confidence"):
        ablation.ablation_table(frame, confidence=95)


# ----------------------------------------------------------------------- the CLI and the docs


def test_cli_size_and_shared_colorbar(tmp_path, monkeypatch, capsys):
    from cli_runner import run_cli
    from PIL import Image

    out = tmp_path / "fig2.png"
    code, _, err = run_cli(monkeypatch, capsys, "plot", "pheromone", INSTANCE1_MAP, "--start",
                           "0,0", "--goal", "9,9", "--ants", "4", "--iterations", "2",
                           "--variant", "as,pfaco", "--colorbar", "shared", "--size", "column",
                           "--title", "Instance 1 (reconstruction)", "-q", "-o", out)  # fmt: skip
    assert code == 0, err
    with Image.open(out) as image:  # 3.5 in at the default 300 dpi
        assert image.size[0] == 1050 and image.info["dpi"][0] == pytest.approx(300, abs=0.1)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "init", INSTANCE1_MAP, "--start", "0,0",
                           "--goal", "9,9", "--size", "a4", "-o", tmp_path / "x.png")  # fmt: skip
    assert code == 2 and "Traceback" not in err
    assert "must be column or page or a width in inches in [1, 30]: 'a4'" in err
    assert not (tmp_path / "x.png").exists()


def test_every_image_on_the_figures_page_is_drawn_by_the_docs_hook():
    import importlib.util
    import re

    root = INSTANCE1_MAP.parents[2]
    spec = importlib.util.spec_from_file_location("figures_hook",
                                                  root / "docs" / "hooks" / "figures.py")  # fmt: skip
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    page = (root / "docs" / "figures.md").read_text()
    shown = re.findall(r"!\[[^\]]*\]\(img/figures/([\w-]+)\.png\)", page)
    assert sorted(shown) == sorted(hook.FIGURE_NAMES)
    assert "docs/hooks/figures.py" in (root / "mkdocs.yml").read_text()
