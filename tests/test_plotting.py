"""Figures must be correct, not only pretty: what is drawn is read back and compared with the
arrays it claims to show."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D

import acokit
from acokit import paper, recording
from acokit.cli import cli
from acokit.experiments.datasets import INSTANCE1
from acokit.figures import ablation, convergence, maps, pheromone, style
from acokit.figures.tour import tour_figure
from acokit.grid import GridProblem
from acokit.progress import IterationProgress

START, GOAL = (0, 0), (9, 9)
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def grid() -> acokit.Grid:
    return acokit.Grid.from_ascii(INSTANCE1, name="instance1")


@pytest.fixture(scope="module")
def problem(grid) -> GridProblem:
    return GridProblem(grid, START, GOAL)


@pytest.fixture(scope="module")
def runs(grid) -> dict[str, list[acokit.Result]]:
    return recording.run_variants(grid, START, GOAL, ["as", "pfaco"], ants=12, iterations=8,
                                 seed=0, repetitions=3)  # fmt: skip


def lines(fig, gid: str) -> list[Line2D]:
    return [a for ax in fig.axes for a in ax.get_lines() if a.get_gid() == gid]


def images(fig, gid: str = "pheromone") -> list[AxesImage]:
    return [a for ax in fig.axes for a in ax.get_images() if a.get_gid() == gid]


def brute_cell_pheromone(problem, tau, reduce, direction) -> np.ndarray:
    """The reduction, written as loops over every legal move."""
    values: dict[int, list[float]] = {c: [] for c in range(problem.n_nodes)}
    for node in range(problem.n_nodes):
        for slot in range(problem.n_slots):
            target = problem.neighbors[node, slot]
            if target >= 0:
                values[target if direction == "in" else node].append(tau[node, slot])
    out = np.full(problem.n_nodes, np.nan)
    for cell, vs in values.items():
        x, y = cell % problem.width, cell // problem.width
        if not problem.grid.free[y, x]:
            continue
        if not vs:
            out[cell] = 0.0
        else:
            out[cell] = {"max": max, "sum": lambda v: float(np.sum(v)),
                         "mean": lambda v: float(np.mean(v))}[reduce](vs)  # fmt: skip
    return out.reshape(problem.height, problem.width)


# ----------------------------------------------------------------------- reductions


@pytest.mark.parametrize("reduce", pheromone.REDUCTIONS)
@pytest.mark.parametrize("direction", pheromone.DIRECTIONS)
def test_cell_pheromone_is_the_documented_reduction(problem, reduce, direction):
    tau = np.random.default_rng(7).random((problem.n_nodes, problem.n_slots))
    tau[problem.neighbors < 0] = 1e6  # entries of missing moves must be ignored
    got = pheromone.cell_pheromone(problem, tau, reduce, direction)
    np.testing.assert_allclose(got, brute_cell_pheromone(problem, tau, reduce, direction),
                               rtol=1e-12, atol=0)  # fmt: skip
    assert np.isnan(got[~problem.grid.free]).all()


@settings(max_examples=40, deadline=None)
@given(
    blocked=arrays(np.bool_, st.tuples(st.integers(1, 6), st.integers(1, 6))),
    seed=st.integers(0, 2**16),
    reduce=st.sampled_from(pheromone.REDUCTIONS),
    direction=st.sampled_from(pheromone.DIRECTIONS),
    corner=st.sampled_from(acokit.grid.CORNER_POLICIES),
)
def test_cell_pheromone_on_any_map(blocked, seed, reduce, direction, corner):
    blocked = blocked.copy()
    blocked[0, 0] = False
    p = GridProblem(acokit.Grid.from_array(blocked), (0, 0), (0, 0), corner=corner)
    tau = np.random.default_rng(seed).random((p.n_nodes, p.n_slots)) * 10
    got = pheromone.cell_pheromone(p, tau, reduce, direction)
    np.testing.assert_allclose(got, brute_cell_pheromone(p, tau, reduce, direction),
                               rtol=1e-12, atol=0)  # fmt: skip
    assert np.array_equal(np.isnan(got), blocked)


def test_cell_pheromone_refuses_bad_arguments(problem):
    tau = np.ones((problem.n_nodes, problem.n_slots))
    with pytest.raises(acokit.ConfigError, match="reduce"):
        pheromone.cell_pheromone(problem, tau, reduce="median")
    with pytest.raises(acokit.ConfigError, match="direction"):
        pheromone.cell_pheromone(problem, tau, direction="up")
    with pytest.raises(acokit.ConfigError, match="shape"):
        pheromone.cell_pheromone(problem, tau[:5])


# ----------------------------------------------------------------------- (a) path


def test_a_walk_recorder_on_a_tsp_run_is_refused_naming_the_kind():
    from acokit.tsp import solve_tsp

    eil51 = Path(__file__).parent / "data" / "tsplib" / "eil51.tsp"
    with pytest.raises(acokit.ConfigError, match="records walks on a grid: problem kind 'tsp'"):
        solve_tsp(eil51, ants=2, iterations=1, on_iteration=recording.WalkRecorder(0))


def test_plotted_path_is_the_result_path(grid):
    recorder = recording.WalkRecorder(iteration=2)
    result = acokit.solve(grid, START, GOAL, "pfaco", ants=10, iterations=5, seed=4,
                          on_iteration=recorder)  # fmt: skip
    fig = maps.path_figure(grid, result, START, GOAL, walks=recorder)
    (best,) = lines(fig, "best-path")
    path = np.asarray(result.path)
    assert np.array_equal(best.get_xdata(), path[:, 0])  # x = column
    assert np.array_equal(best.get_ydata(), path[:, 1])  # y = row
    (start,), (goal,) = lines(fig, "start"), lines(fig, "goal")
    assert (start.get_xdata()[0], start.get_ydata()[0]) == START
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == GOAL
    walks = lines(fig, "walk")
    assert len(walks) == 10 == len(recorder.paths)
    for line, walk in zip(walks, recorder.paths, strict=True):
        assert np.array_equal(np.c_[line.get_xdata(), line.get_ydata()], walk)
        assert tuple(walk[0]) == START
    ok = [w for w, s in zip(recorder.paths, recorder.success, strict=True) if s]
    assert ok and all(tuple(w[-1]) == GOAL for w in ok)
    (obstacles,) = images(fig, "obstacles")
    assert np.array_equal(~np.ma.getmaskarray(obstacles.get_array()), ~grid.free)


def test_path_of_a_failed_run_draws_no_line(grid):
    blocked = np.zeros((4, 4), dtype=bool)
    blocked[:, 2] = True
    result = acokit.solve(blocked, (0, 0), (3, 3), "as", ants=3, iterations=2)
    assert not result.success
    fig = maps.path_figure(acokit.Grid.from_array(blocked), result, (0, 0), (3, 3))
    assert lines(fig, "best-path") == []
    assert "no path" in fig.axes[0].get_title()
    fig = pheromone.pheromone_figure(blocked, (0, 0), (3, 3), [result])
    assert lines(fig, "best-path") == [] and len(images(fig)) == 1


# ----------------------------------------------------------------------- (b) pheromone, Fig. 2


def test_heat_maps_are_the_final_pheromone(grid, problem, runs):
    results = {name: rs[0] for name, rs in runs.items()}
    fig = pheromone.pheromone_figure(grid, START, GOAL, results)
    heats = images(fig)
    assert len(heats) == len(results)
    for image, result in zip(heats, results.values(), strict=True):
        shown = np.ma.filled(image.get_array().astype(float), np.nan)
        expected = brute_cell_pheromone(problem, result.pheromone, "max", "in")
        assert np.array_equal(shown, expected, equal_nan=True)
    n = len(results)
    assert len(lines(fig, "best-path")) == 2 * n  # on the map (top) and on the heat map
    for k, result in enumerate(results.values()):
        for ax in (fig.axes[k], fig.axes[n + k]):  # top row, then bottom row
            (line,) = [a for a in ax.get_lines() if a.get_gid() == "best-path"]
            xy = np.c_[line.get_xdata(), line.get_ydata()]
            assert np.array_equal(xy, np.asarray(result.path))


def test_heat_map_options_and_normalisation(grid, problem, runs):
    result = runs["pfaco"][1]
    fig = pheromone.pheromone_figure(grid, START, GOAL, [result], reduce="sum", direction="out",
                                    normalise=True)  # fmt: skip
    (image,) = images(fig)
    shown = np.ma.filled(image.get_array().astype(float), np.nan)
    expected = brute_cell_pheromone(problem, result.pheromone, "sum", "out")
    np.testing.assert_allclose(shown, expected / np.nanmax(expected), rtol=1e-12)
    assert np.nanmax(shown) == 1.0


# ----------------------------------------------------------------------- (c) convergence, Fig. 4


def test_convergence_lines_are_means_over_repetitions(runs):
    fig = convergence.convergence_figure(runs)
    for name, results in runs.items():
        for field in ("history_best", "history_mean"):
            (line,) = lines(fig, f"{field}:{name}")
            stack = np.array([getattr(r, field) for r in results])
            assert np.allclose(line.get_ydata(), np.nanmean(stack, axis=0), equal_nan=True)
            assert np.array_equal(line.get_xdata(), np.arange(1, stack.shape[1] + 1))
    stats = convergence.convergence_stats(runs["as"], "history_best", "minmax")
    stack = np.array([r.history_best for r in runs["as"]])
    assert np.array_equal(stats["low"], stack.min(axis=0))
    assert np.array_equal(stats["high"], stack.max(axis=0))
    sd = convergence.convergence_stats(runs["as"], "history_best", "std")
    assert np.allclose(sd["high"] - sd["mean"], stack.std(axis=0))


def test_cli_history_reads_stored_runs_as_gaps(tmp_path, grid, runs):
    import json

    rows = [{"variant": name, "instance": f"i{k}", "budget": "12-8", "optimum": r.optimum,
             "history_best": json.dumps([None if np.isnan(v) else v for v in r.history_best])}
            for name, rs in runs.items() for k, r in enumerate(rs)]  # fmt: skip
    csv = tmp_path / "runs.csv"
    pd.DataFrame(rows).to_csv(csv, index=False)
    fig = convergence.convergence_figure(pd.read_csv(csv))  # several instances: gaps, not lengths
    assert fig.axes[0].get_ylabel() == "gap to optimum (%)"
    for name, rs in runs.items():
        (line,) = lines(fig, f"history_best:{name}")
        gaps = np.array([100 * (r.history_best / r.optimum - 1) for r in rs])
        assert np.allclose(line.get_ydata(), np.nanmean(gaps, axis=0), equal_nan=True)
    res = invoke("plot", "history", str(csv), "--absolute", "-o", str(tmp_path / "h.svg"))
    assert res.exit_code == 0 and (tmp_path / "h.svg").stat().st_size > 1000
    with pytest.raises(acokit.ConfigError, match="no runs with budget"):
        convergence.convergence_figure(pd.read_csv(csv), budget="1-1")


def test_long_runs_report_progress_every_few_seconds():
    from types import SimpleNamespace

    ticks = iter(range(100))
    said: list[str] = []
    progress = IterationProgress(said.append, "pfaco seed 0", every_s=3.0,
                                          clock=lambda: float(next(ticks)))  # fmt: skip
    best = SimpleNamespace(length=12.5)
    for i in range(10):
        colony = SimpleNamespace(iteration=i, n_iterations=10, best=None if i < 4 else best)
        progress(colony, None)
    assert said == ["pfaco seed 0: iteration 3/10, best no path yet",
                    "pfaco seed 0: iteration 6/10, best 12.500",
                    "pfaco seed 0: iteration 9/10, best 12.500"]  # fmt: skip
    calls: list[int] = []
    recording.chain(None, lambda c, w: calls.append(1), lambda c, w: calls.append(2))(None, None)
    assert calls == [1, 2]


# ----------------------------------------------------------------------- (d) initial, Fig. 3


def test_initial_pheromone_panels_are_normalised_initialisations(grid, problem):
    assert recording.init_strategies()[0] == "uniform-init"
    assert recording.init_strategies()[-1] == "adpi"
    # the paper's Fig. 3 panels (a)-(f), in its order, are the default
    strategies = ["uniform-init", "inverse-distance-init", "ncaaco-init", "iaco-sfla-init",
                  "msaaco-init", "adpi"]  # fmt: skip
    fig = pheromone.initial_pheromone_figure(grid, START, GOAL)
    heats = images(fig)
    assert len(heats) == len(strategies)
    for image, name in zip(heats, strategies, strict=True):
        variant = acokit.catalogue().get_variant("pfaco").with_plugin(name)
        colony = acokit.Colony.build(problem, variant, 1, 1, 0)
        colony.initialize()
        cells = brute_cell_pheromone(problem, colony.tau, "max", "in")
        shown = np.ma.filled(image.get_array().astype(float), np.nan)
        np.testing.assert_allclose(shown, cells / np.nanmax(cells), rtol=1e-12)
        assert np.nanmin(shown) >= 0 and np.nanmax(shown) == 1.0
        assert image.get_clim() == (0.0, 1.0)
    uniform = np.ma.filled(heats[0].get_array().astype(float), np.nan)
    assert np.all(uniform[grid.free] == 1.0)


def test_initial_pheromone_refuses_a_non_init_plugin(grid):
    with pytest.raises(acokit.ConfigError, match="initial_pheromone"):
        recording.initial_pheromone(grid, START, GOAL, "psprs")


# ----------------------------------------------------------------------- TSP tours


def test_plotted_tour_is_the_result_tour():
    from acokit.tsp import TSPProblem, solve_tsp

    coords = np.random.default_rng(3).random((14, 2)) * 100
    problem = TSPProblem.from_coords(coords, candidates=8)
    result = solve_tsp(problem, variant="as", ants=6, iterations=4, seed=0)
    reference = np.arange(14)
    fig = tour_figure(problem, result, optimal=reference)
    (tour,) = lines(fig, "best-path")
    closed = np.r_[result.route, result.route[:1]]
    assert np.array_equal(np.c_[tour.get_xdata(), tour.get_ydata()], coords[closed])
    (ref,) = lines(fig, "optimal-tour")
    assert np.array_equal(np.c_[ref.get_xdata(), ref.get_ydata()], coords[np.r_[reference, 0]])
    assert sorted(result.route.tolist()) == list(range(14))


def test_cli_tour_draws_the_optimal_tour_beside_the_file(tmp_path, shared_data):
    tsp = shared_data / "tsplib" / "eil51.tsp"
    res = invoke("plot", "tour", str(tsp), "--iterations", "3", "-q", "-o", str(tmp_path / "t.pdf"))
    assert res.exit_code == 0 and res.stderr == ""
    assert (tmp_path / "t.pdf").read_bytes()[:4] == b"%PDF"


# ----------------------------------------------------------------------- (e) ablation


@pytest.fixture(scope="module")
def ablation_results(grid) -> pd.DataFrame:
    """A results DataFrame with the experiments' columns, built from acokit.solve runs."""
    names = ["pfaco", "pfaco-no-adpi", "pfaco-no-psprs", "pfaco-no-ltos", "as"]
    rows = []
    for name, results in recording.run_variants(grid, START, GOAL, names, ants=8, iterations=5,
                                               seed=10, repetitions=3).items():  # fmt: skip
        for rep, r in enumerate(results):
            rows.append(
                {
                    "variant": name,
                    "dataset": "instance1",
                    "instance": "instance1",
                    "budget": "8-5",
                    "ants": 8,
                    "iterations": 5,
                    "repetition": rep,
                    "seed": r.seed,
                    "success": r.success,
                    "length": r.length,
                    "turns": r.turns,
                    "time_s": r.time_s,
                    "optimum": r.optimum,
                    "gap": r.gap,
                    "convergence_iteration": r.convergence_iteration,
                }
            )
    return pd.DataFrame(rows)


def test_ablation_chart_shows_the_table(ablation_results):
    table = ablation.ablation_table(ablation_results)
    expected = ablation_results.groupby("variant")
    assert sorted(table.index) == sorted(expected.groups)
    for name in table.index:
        rows = ablation_results[ablation_results.variant == name]
        assert table.loc[name, "gap_mean"] == pytest.approx(rows.gap.mean() * 100)
        assert table.loc[name, "time_mean"] == pytest.approx(rows.time_s.mean())
    assert table.loc["pfaco", ["adpi", "psprs", "ltos"]].tolist() == [True, True, True]
    assert table.loc["pfaco-no-psprs", ["adpi", "psprs", "ltos"]].tolist() == [True, False, True]
    assert table.loc["as", ["adpi", "psprs", "ltos"]].tolist() == [False, False, False]
    assert list(table["gap_mean"]) == sorted(table["gap_mean"])
    fig = ablation.ablation_figure(ablation_results)
    gap_ax, time_ax = fig.axes[1], fig.axes[2]
    assert np.allclose([b.get_width() for b in gap_ax.patches], table["gap_mean"])
    assert "(ms)" in time_ax.get_xlabel()  # these runs take about a millisecond
    assert np.allclose([b.get_width() for b in time_ax.patches], 1000 * table["time_mean"])
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert labels == [paper.display_name(v) for v in table.index]
    assert "PFACO w/o PSPRS" in labels and "AS" in labels


def test_the_ablation_chart_draws_the_factors_of_a_design(ablation_results):
    """A user's own factors, given as a design (variant x factor, True where on), replace
    PFACO's components: one column of markers per factor, filled where the design says on."""
    runs = ablation_results[ablation_results["variant"] != "as"]
    design = pd.DataFrame(
        {"fast": [True, True, False, False], "wide": [True, False, True, False]},
        index=["pfaco", "pfaco-no-adpi", "pfaco-no-psprs", "pfaco-no-ltos"],
    )
    table = ablation.ablation_table(runs, design=design)
    assert table.attrs["factors"] == ["fast", "wide"] and "adpi" not in table.columns
    fig = ablation.ablation_figure(runs, design=design)
    grid_ax = fig.axes[0]
    assert [t.get_text() for t in grid_ax.get_xticklabels()] == ["FAST", "WIDE"]
    rows = {v: k for k, v in enumerate(table.index)}
    for factor in ("fast", "wide"):
        on = next(c for c in grid_ax.collections if c.get_gid() == f"on:{factor}")
        want = sorted(rows[v] for v in design.index[design[factor]])
        assert sorted(on.get_offsets()[:, 1]) == want
    with pytest.raises(acokit.ConfigError, match="the ablation.s design has no cell as"):
        ablation.ablation_table(ablation_results, design=design)


def test_ablation_components_from_names():
    assert paper.components_of("pfaco-no-adpi-no-ltos") == {
        "adpi": False, "psprs": True, "ltos": False}  # fmt: skip
    assert paper.components_of("pfaco-no-psprs-ltos") == {
        "adpi": True, "psprs": False, "ltos": False}  # fmt: skip
    assert paper.components_of("as+adpi") == {"adpi": True, "psprs": False, "ltos": False}


def test_ablation_filters_by_budget(ablation_results):
    other = ablation_results.assign(budget="99-1", gap=0.5)
    both = pd.concat([ablation_results, other], ignore_index=True)
    table = ablation.ablation_table(both, budget="99-1")
    assert (table["gap_mean"] == 50.0).all() and (table["runs"] == 3).all()
    with pytest.raises(acokit.ConfigError, match="budgets: 8-5, 99-1"):
        ablation.ablation_table(both, budget="1-1")


def test_convergence_from_experiment_results(ablation_results, grid):
    histories = {name: [] for name in ("as", "pfaco")}
    rows = []
    for name, hs in histories.items():
        for seed in (0, 1):
            r = acokit.solve(grid, START, GOAL, name, ants=6, iterations=4, seed=seed)
            hs.append(r.history_best)
            rows.append({"variant": name, "budget": "6-4", "history_best": list(r.history_best)})
    fig = convergence.convergence_figure(pd.DataFrame(rows))
    assert len(fig.axes) == 1  # stored runs hold no iteration means
    for name, hs in histories.items():
        (line,) = lines(fig, f"history_best:{name}")
        assert np.allclose(line.get_ydata(), np.nanmean(hs, axis=0), equal_nan=True)


def test_ablation_needs_its_columns():
    with pytest.raises(acokit.ConfigError, match="gap"):
        ablation.ablation_table(pd.DataFrame({"variant": ["pfaco"], "time_s": [1.0]}))


# ----------------------------------------------------------------------- files and the CLI


@pytest.mark.parametrize("fmt,magic", [("png", b"\x89PNG"), ("svg", b"<svg"), ("pdf", b"%PDF")])
def test_files_are_written_in_each_format(tmp_path, grid, runs, fmt, magic):
    figures = {
        "path": maps.path_figure(grid, runs["pfaco"][0], START, GOAL),
        "pheromone": pheromone.pheromone_figure(grid, START, GOAL, [runs["as"][0]]),
        "convergence": convergence.convergence_figure(runs),
    }
    (tmp_path / "sub").mkdir()  # an output's folder must exist (acokit.outputs)
    for name, fig in figures.items():
        out = style.save(fig, tmp_path / "sub" / f"{name}.{fmt}")
        data = out.read_bytes()
        assert len(data) > 1000 and magic in data[:400]


def test_unknown_format_is_refused(tmp_path, grid, runs):
    fig = maps.path_figure(grid, runs["pfaco"][0], START, GOAL)
    with pytest.raises(acokit.ConfigError, match=r"\.png"):
        style.save(fig, tmp_path / "figure.jpg")


@pytest.fixture(scope="module")
def map_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("maps") / "instance1.map"
    path.write_text(acokit.Grid.from_ascii(INSTANCE1).to_movingai())
    return path


def invoke(*args: str):
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result


def test_cli_plots_every_figure(tmp_path, map_file, ablation_results):
    common = [str(map_file), "--start", "0,0", "--goal", "9,9", "--ants", "6", "--iterations", "3"]
    commands = {
        "path.png": ["path", *common, "--walks", "2"],
        "pheromone.svg": ["pheromone", *common, "--variant", "as,pfaco"],
        "convergence.pdf": [
            "convergence",
            *common,
            "--variant",
            "as",
            "--variant",
            "pfaco",
            "-r",
            "2",
        ],
        "init.png": [
            "init",
            str(map_file),
            "--start",
            "0,0",
            "--goal",
            "9,9",
            "--strategy",
            "uniform-init,adpi",
        ],
    }
    for name, args in commands.items():
        res = invoke("plot", *args, "-o", str(tmp_path / name))
        assert res.exit_code == 0, res.output
        assert (tmp_path / name).stat().st_size > 1000
    progress = invoke("plot", "convergence", *common, "--variant", "as", "-r", "2", "-o",
                      str(tmp_path / "c.png"))  # fmt: skip
    assert "[2/2] as seed 1" in progress.stderr
    csv = tmp_path / "results.csv"
    ablation_results.to_csv(csv, index=False)
    res = invoke("plot", "ablation", str(csv), "-o", str(tmp_path / "ablation.png"), "-q")
    assert res.exit_code == 0 and res.stderr == ""
    assert (tmp_path / "ablation.png").stat().st_size > 1000


def test_cli_quiet_and_errors_from_the_installed_command(tmp_path, map_file):
    exe = Path(sys.executable).with_name("acokit")
    base = [str(exe), "plot", "pheromone", str(map_file), "--start", "0,0", "--goal", "9,9",
            "--ants", "4", "--iterations", "2", "--variant", "pfaco"]  # fmt: skip
    quiet = subprocess.run([*base, "-q", "-o", str(tmp_path / "q.png")], capture_output=True,
                           text=True, timeout=120, check=False)  # fmt: skip
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == ""
    assert (tmp_path / "q.png").stat().st_size > 1000
    bad = subprocess.run([*base, "-o", str(tmp_path / "x.jpg")], capture_output=True,
                         text=True, timeout=120, check=False)  # fmt: skip
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.count("\n") == 1 and ".png" in bad.stderr
    assert not (tmp_path / "x.jpg").exists()


def test_paper_figures_script(tmp_path, capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("paper_figures",
                                                  ROOT / "examples" / "paper_figures.py")  # fmt: skip
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert script.main(["--out", str(tmp_path), "--ants", "4", "--iterations", "2",
                        "--repetitions", "2", "--variant", "as", "--variant", "pfaco"]) == 0  # fmt: skip
    for name in ("fig2-pheromone", "fig3-initial-pheromone", "fig4-convergence"):
        assert (tmp_path / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert "wrote" in capsys.readouterr().err


def test_example_map_is_the_reconstruction_of_instance1():
    shipped = acokit.read_map(ROOT / "examples" / "maps" / "instance1.map")
    assert shipped == acokit.Grid.from_ascii(INSTANCE1)
    dataset = ROOT / "src" / "acokit" / "data" / "datasets" / "instance1" / "maps"
    if dataset.is_dir():
        assert acokit.read_map(dataset / "instance1.map") == shipped
