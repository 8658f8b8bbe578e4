"""Anytime performance from each run's best-so-far history (``history_best`` in the store).

A final-length table says how good a configuration is at the end of its budget; these say how
fast it gets there:

- [`hitting_times`][acokit.experiments.anytime.hitting_times]: per run and target gap tau,
  the first iteration (1-based) at which the best-so-far length is within ``(1 + tau)`` of
  the instance's optimum (inf if never), or the evaluations or CPU seconds spent by then.
- [`ecdf`][acokit.experiments.anytime.ecdf]: per configuration, the fraction of (run, target)
  pairs reached by iteration t (or by an evaluation count, or CPU time), the empirical
  run-time distribution over several targets at once (COCO and IOHprofiler draw the same
  curve, Hansen et al. 2016).
- [`ert`][acokit.experiments.anytime.ert]: expected running time (Auger and Hansen 2005) per
  target, in iterations, evaluations or CPU seconds: what all runs spent (a run that misses the
  target spent all it ran) divided by the number of runs that reached it; inf when none did.
- [`write_ioh`][acokit.experiments.anytime.write_ioh]: the runs in IOHexperimenter's format
  (JSON metadata + ``.dat`` files, as ioh's Analyzer logger writes them) for IOHanalyzer and
  iohinspector, one function per dataset, minimising the relative gap to the optimum.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from acokit.errors import ConfigError
from acokit.experiments.datasets import builtin_datasets, load_dataset
from acokit.experiments.metrics import _config as label
from acokit.outputs import check_folder, check_output, make_folder, write_output

#: Target gaps to the optimum: 20%, 10%, 5%, 2%, 1%, and the optimum itself.
DEFAULT_TARGETS = (0.2, 0.1, 0.05, 0.02, 0.01, 0.0)
#: Lengths are sums of 1 and sqrt(2): a gap below this is the optimum.
GAP_TOLERANCE = 1e-9


def _config(df: pd.DataFrame) -> pd.Series:
    return pd.Series([label(v, b) for v, b in zip(df["variant"], df["budget"], strict=True)],
                     index=df.index)  # fmt: skip


def check_targets(targets: Sequence[float]) -> tuple[float, ...]:
    out = tuple(float(t) for t in targets)
    if not out or any(not math.isfinite(t) or t < 0 for t in out):
        raise ConfigError(f"target gaps must be finite numbers >= 0 (0.01 = 1%): {targets!r}")
    return out


def _need(runs: pd.DataFrame, *columns: str) -> None:
    missing = [c for c in columns if c not in runs.columns]
    if missing:
        raise ConfigError(f"anytime curves need the runs' {', '.join(missing)} column(s)")


def gap_histories(runs: pd.DataFrame) -> list[np.ndarray]:
    """Per run, the best-so-far gap to the optimum per iteration (NaN before a path)."""
    _need(runs, "history_best", "optimum")
    out = []
    for hist, opt in zip(runs["history_best"], runs["optimum"], strict=True):
        h = _numbers(hist, "history_best")
        if opt is None or not np.isfinite(opt) or opt <= 0:
            out.append(np.full(h.shape, math.nan))
        else:
            gap = h / float(opt) - 1.0
            out.append(np.where(np.abs(gap) < GAP_TOLERANCE, 0.0, gap))
    return out


#: What the anytime curves count on their x axis: iterations, evaluations (walks constructed)
#: or CPU seconds of the run (``time.thread_time``), each cumulative at an iteration's end.
X_AXES = ("iterations", "evaluations", "cpu")
#: The column of `ecdf` holding the x value, and the axis in words.
X_COLUMN = {"iterations": "iteration", "evaluations": "evaluations", "cpu": "cpu_s"}
X_LABEL = {"iterations": "iterations", "evaluations": "evaluations (ant walks)",
           "cpu": "CPU seconds"}  # fmt: skip


def check_x(x: str) -> str:
    if x not in X_AXES:
        raise ConfigError(f"anytime curves are drawn over one of {', '.join(X_AXES)}: {x!r}")
    return x


def _numbers(value, column: str) -> np.ndarray:
    """A per-iteration history as floats: a list (a store's), its JSON (a runs CSV's; null =
    no path yet), or nothing (NaN: an empty history); anything else is one line naming it."""
    shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except ValueError:
            raise ConfigError(f"{column} must be a JSON list of numbers per iteration: "
                              f"{shown}") from None  # fmt: skip
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return np.empty(0)
    try:
        if not isinstance(value, list | tuple | np.ndarray):
            raise TypeError
        return np.array([math.nan if v is None else v for v in value], float).reshape(-1)
    except (TypeError, ValueError):
        raise ConfigError(f"{column} must be a list of numbers per iteration: {shown}") from None


def x_histories(runs: pd.DataFrame, x: str = "iterations") -> list[np.ndarray]:
    """Per run, the x value at the end of each iteration: 1, 2, ...; the cumulative
    evaluations; or the cumulative CPU seconds. A store made before acokit recorded the
    evaluations per iteration gets ``iteration x ants`` (what every built-in colony makes);
    CPU times cannot be made up, so runs without them are refused."""
    check_x(x)
    _need(runs, "history_best", *(("ants",) if x == "evaluations" else ()))
    lengths = [len(_numbers(h, "history_best")) for h in runs["history_best"]]
    if x == "iterations":
        return [np.arange(1.0, n + 1) for n in lengths]
    column = {"evaluations": "history_evaluations", "cpu": "history_cpu_s"}[x]
    values = runs[column] if column in runs.columns else [None] * len(runs)
    out = []
    for n, ants, h in zip(lengths, runs["ants"], values, strict=True):
        h = _numbers(h, column)
        if len(h) < n and x == "evaluations":
            h = np.arange(1.0, n + 1) * float(ants)
        elif len(h) < n:
            raise ConfigError(
                "these runs have no CPU time per iteration (a store made before "
                "acokit recorded it): draw them over iterations or evaluations"
            )
        out.append(h[:n])
    return out


def _spent(runs: pd.DataFrame, x: str, xs: list[np.ndarray]) -> np.ndarray:
    """Per run, the x value it ended with (a run that missed a target spent all of it)."""
    if x == "iterations":
        _need(runs, "iterations_run")
        return runs["iterations_run"].to_numpy(float)
    column = {"evaluations": "evaluations", "cpu": "cpu_s"}[x]
    total = runs[column].to_numpy(float) if column in runs.columns else np.full(len(runs), np.nan)
    last = np.array([h[-1] if len(h) else 0.0 for h in xs])
    return np.where(np.isnan(total), last, total)


def hitting_times(runs: pd.DataFrame, targets: Sequence[float] = DEFAULT_TARGETS,
                  x: str = "iterations") -> np.ndarray:  # fmt: skip
    """(runs x targets): the x value (`X_AXES`: the 1-based iteration by default, or the
    cumulative evaluations or CPU seconds at its end) of the first iteration with best-so-far
    gap <= target, inf if never (or when the instance's optimum is unknown).

    Args:
        runs: one row per run, with ``history_best`` and ``optimum`` (a store's runs).
        targets: target gaps to the optimum (fractions: 0.01 = 1 %).
        x: ``"iterations"``, ``"evaluations"`` or ``"cpu"`` (`X_AXES`).

    Returns:
        ``(runs, targets)`` float64 hitting values.
    """
    targets = check_targets(targets)
    xs = x_histories(runs, x)
    out = np.full((len(runs), len(targets)), math.inf)
    for r, gaps in enumerate(gap_histories(runs)):
        with np.errstate(invalid="ignore"):
            for j, tau in enumerate(targets):
                hit = np.flatnonzero(gaps <= tau + GAP_TOLERANCE)
                if len(hit):
                    out[r, j] = xs[r][hit[0]]
    return out


def ecdf(runs: pd.DataFrame, targets: Sequence[float] = DEFAULT_TARGETS,
         x: str = "iterations") -> pd.DataFrame:  # fmt: skip
    """Per configuration, the fraction of (run, target) pairs with the target reached by
    each x: iterations t = 1..max (column ``iteration``), or over evaluations or CPU seconds
    (columns ``evaluations``, ``cpu_s``) at every value where some run reached a target and
    at the most any run spent. Columns ``config``, the x column, ``fraction``.

    Over iterations, a colony of 30 ants and one of 15 are charged the same for an iteration,
    though the first constructs twice the walks: compare colonies of other sizes over
    evaluations (what IOHprofiler counts) or CPU time (what ACOTSP and irace budget).

    Args:
        runs: one row per run, with ``history_best`` and ``optimum`` (a store's runs).
        targets: target gaps to the optimum (fractions: 0.01 = 1 %).
        x: ``"iterations"``, ``"evaluations"`` or ``"cpu"`` (`X_AXES`).

    Returns:
        The curves, one row per (configuration, x value).

    Raises:
        ConfigError: no runs, no run with a recorded iteration, or an unknown ``x``.
    """
    if not len(runs):
        raise ConfigError("no runs to draw anytime curves from")
    _need(runs, "variant", "budget", "history_best", "optimum")
    times = hitting_times(runs, targets, x)
    config = _config(runs).to_numpy()
    col = X_COLUMN[x]
    if x == "iterations":
        grid = np.arange(1, max(len(_numbers(h, "history_best")) for h in runs["history_best"]) + 1)
        if not grid.size:
            raise ConfigError("no run recorded an iteration (every history_best is empty): "
                              "no anytime curve to draw")  # fmt: skip
    else:
        spent = _spent(runs, x, x_histories(runs, x))
        grid = np.unique(np.concatenate([times[np.isfinite(times)], [spent.max()]]))
    rows = []
    for name in dict.fromkeys(config):
        t = np.sort(times[config == name].ravel())
        fractions = np.searchsorted(t, grid, side="right") / len(t)  # reached by each x
        rows += [{"config": name, col: int(g) if x == "iterations" else float(g),
                  "fraction": float(f)} for g, f in zip(grid, fractions, strict=True)]  # fmt: skip
    return pd.DataFrame(rows, columns=["config", col, "fraction"])


def ert(runs: pd.DataFrame, targets: Sequence[float] = DEFAULT_TARGETS,
        x: str = "iterations") -> pd.DataFrame:  # fmt: skip
    """Expected running time per configuration and target gap, in iterations (default),
    evaluations or CPU seconds (``x``): what all runs spent until they reached the target (a
    run that missed it: all it spent) over the number that reached it. Columns ``config``,
    ``target``, ``runs``, ``reached``, ``ERT`` (inf where no run reached it).

    Args:
        runs: one row per run, with ``history_best`` and ``optimum`` (a store's runs).
        targets: target gaps to the optimum (fractions: 0.01 = 1 %).
        x: ``"iterations"``, ``"evaluations"`` or ``"cpu"`` (`X_AXES`).

    Returns:
        One row per (configuration, target).
    """
    targets = check_targets(targets)
    times = hitting_times(runs, targets, x)
    spent = _spent(runs, x, x_histories(runs, x))
    config = _config(runs).to_numpy()
    rows = []
    for name in dict.fromkeys(config):
        sel = config == name
        for j, tau in enumerate(targets):
            t = times[sel, j]
            hit = np.isfinite(t)
            total = float(np.where(hit, t, spent[sel]).sum())
            rows.append({"config": name, "target": tau, "runs": int(sel.sum()),
                         "reached": int(hit.sum()),
                         "ERT": total / hit.sum() if hit.any() else math.inf})  # fmt: skip
    return pd.DataFrame(rows, columns=["config", "target", "runs", "reached", "ERT"])


# --------------------------------------------------------------------------- IOHprofiler


def _safe(name: str) -> str:
    """A file name for `name`, which stays in its folder (no leading dot: not '..')."""
    return re.sub(r"^\.|[^A-Za-z0-9_.+-]", "_", name)


def map_sizes(runs: pd.DataFrame) -> dict[str, int]:
    """Cells of each instance's map (cities of a TSP), for IOH's DIM, where the dataset is a
    built-in one."""
    sizes: dict[str, int] = {}
    for ds in dict.fromkeys(runs["dataset"]):
        if ds in builtin_datasets():
            for inst in load_dataset(ds).instances:
                sizes[inst.id] = inst.size
    return sizes


#: The IOHexperimenter release whose Analyzer output `write_ioh` mirrors (read from its files).
IOH_FORMAT_VERSION = "0.4.2"


def ioh_trace(gaps: np.ndarray, walks: np.ndarray, evaluations: int) -> list[tuple[int, float]]:
    """One run's ``.dat`` lines: (evaluation, best-so-far gap) at evaluation 1, at each
    improvement and at the last evaluation, as ioh's Analyzer logs a run.

    ``walks`` holds the evaluations (walks constructed) done by the end of each iteration,
    ``evaluations`` the run's total. The store keeps the best-so-far per iteration, not per
    walk, so an improvement is logged at the last walk of its iteration: the fixed-target
    times are those of ``hitting_times(..., x="evaluations")``, never early. What the first
    walk found is not stored: the line at evaluation 1, which IOH readers need to tell runs
    apart, says inf unless the first iteration was one walk. A run that never found a path
    stays at inf.
    """
    trace = [(1, math.inf)]
    best = math.inf
    for e, value in zip(walks, gaps, strict=True):
        if np.isfinite(value) and value < best - GAP_TOLERANCE:
            best = max(float(value), 0.0)
            if int(e) <= trace[-1][0]:  # the first walk (or an iteration of no walks)
                trace[-1] = (trace[-1][0], best)
            else:
                trace.append((int(e), best))
    if trace[-1][0] < evaluations:
        trace.append((int(evaluations), best))
    return trace


def _ioh_number(value: float) -> str:
    return repr(value) if math.isfinite(value) else "Inf"  # repr: the exact float back


def write_ioh(runs: pd.DataFrame, directory: str | Path, sizes: Mapping[str, int] | None = None,
              inputs: Iterable[str | Path] = ()) -> list[Path]:  # fmt: skip
    """Write the runs in IOHexperimenter's format, as its Analyzer logger does (ioh 0.4.2),
    for IOHanalyzer and iohinspector; returns the files written.

    One folder per configuration (the algorithm, ``PFACO-30-20``), holding per dataset (the
    function: id 1, 2, ... in order, named by the dataset) ``IOHprofiler_f1_20x20.json``, the
    metadata and the list of runs, and ``data_f1_20x20/IOHprofiler_f1_DIM400.dat``, a header
    line and the lines of `ioh_trace` per run. The dimension is the map's cell count
    (``sizes``, by default from the built-in datasets; 1 where unknown); the IOH instance is
    the instance's 1-based index in the dataset; each run carries its ``repetition`` as a run
    attribute (not its 64-bit seed: IOH's attributes are doubles). f(x) (``raw_y``) is the
    best-so-far relative gap to the optimum, minimised: 0 is optimal whatever the instance's
    length, so IOH's targets, which are shared by the instances of a function, mean the same
    on every instance. Evaluations count ant walks, as the store counted them (``ants x
    iterations`` for the built-in colonies and for stores made before it did). The best
    solution's ``x`` is left empty: the solution is a path, not a vector of the dimension's
    numbers.

    Files are written by `acokit.outputs`' rule (never over ``inputs``, a store or anything
    but a regular file), each checked before any is written; the folder is made if its parent
    exists.

    Args:
        runs: one row per run (a store's runs).
        directory: the folder to write into.
        sizes: the cell count of each dataset's maps, by dataset name.
        inputs: files that must not be written over (the store read).

    Returns:
        The files written.

    Raises:
        ConfigError: no runs, or a file that may not be written.
    """
    runs = runs.reset_index(drop=True)
    if not len(runs):
        raise ConfigError("no runs to export")
    sizes = map_sizes(runs) if sizes is None else sizes
    out_dir = Path(directory)
    check_folder(out_dir)
    texts: dict[Path, str] = {}
    gaps = gap_histories(runs)
    walks = x_histories(runs, "evaluations")  # the store's, or iteration x ants in old stores
    spent = _spent(runs, "evaluations", walks)
    config = _config(runs)
    repetition = runs["repetition"] if "repetition" in runs.columns else pd.Series(0, runs.index)
    for fid, ds in enumerate(dict.fromkeys(runs["dataset"]), start=1):
        in_ds = runs["dataset"] == ds
        index = {name: k for k, name in enumerate(dict.fromkeys(runs.loc[in_ds, "instance"]), 1)}
        stem = f"f{fid}_{_safe(str(ds))}"
        for name in dict.fromkeys(config[in_ds]):
            sel = sorted(
                runs.index[in_ds & (config == name)],
                key=lambda r: (index[runs.at[r, "instance"]], int(repetition[r])),
            )
            alg = out_dir / _safe(name)
            by_dim: dict[int, list[int]] = {}
            for r in sel:
                by_dim.setdefault(int(sizes.get(runs.at[r, "instance"], 1)), []).append(r)
            scenarios = []
            for dim, rows in by_dim.items():
                dat_rel = f"data_{stem}/IOHprofiler_f{fid}_DIM{dim}.dat"
                lines, entries = [], []
                for r in rows:
                    done = int(spent[r])
                    trace = ioh_trace(gaps[r], walks[r], done)
                    lines.append("evaluations raw_y")
                    lines += [f"{e} {_ioh_number(y)}" for e, y in trace]
                    best = min(trace, key=lambda line: (line[1], line[0]))
                    entries.append({
                        "instance": index[runs.at[r, "instance"]], "evals": done,
                        "best": {"evals": best[0], "x": [],
                                 "y": best[1] if math.isfinite(best[1]) else None},
                        "repetition": int(repetition[r]),
                    })  # fmt: skip
                texts[alg / dat_rel] = "\n".join(lines) + "\n"
                scenarios.append({"dimension": dim, "path": dat_rel, "runs": entries})
            first = sel[0]
            meta = {
                "version": IOH_FORMAT_VERSION, "suite": "acokit", "function_id": fid,
                "function_name": str(ds), "maximization": False,
                "algorithm": {"name": name, "info": (
                    f"acokit {runs.at[first, 'variant']}, {runs.at[first, 'ants']} ants x "
                    f"{runs.at[first, 'iterations']} iterations; f = best-so-far length / "
                    f"optimum - 1, evaluations = ant walks")},
                "run_attributes": ["repetition"],
                "attributes": ["evaluations", "raw_y"], "scenarios": scenarios,
            }  # fmt: skip
            texts[alg / f"IOHprofiler_{stem}.json"] = json.dumps(meta, indent=1,
                                                                allow_nan=False) + "\n"  # fmt: skip
    for file in texts:  # all refused or none: a FIFO or a store among them stops the export
        if os.path.lexists(file):
            check_output(file, inputs)
    for file, text in texts.items():
        make_folder(file.parent)
        write_output(file, text, inputs)
    return list(texts)
