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
- [`write_ioh`][acokit.experiments.anytime.write_ioh]: the runs in IOHprofiler's text format
  (``.info`` + ``.dat``) for IOHanalyzer, one function per dataset, minimising the relative gap
  to the optimum.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from acokit.errors import ConfigError

#: Target gaps to the optimum: 20%, 10%, 5%, 2%, 1%, and the optimum itself.
DEFAULT_TARGETS = (0.2, 0.1, 0.05, 0.02, 0.01, 0.0)
#: Lengths are sums of 1 and sqrt(2): a gap below this is the optimum.
GAP_TOLERANCE = 1e-9


def _config(df: pd.DataFrame) -> pd.Series:
    from acokit.experiments.metrics import _config as label

    return pd.Series([label(v, b) for v, b in zip(df["variant"], df["budget"], strict=True)],
                     index=df.index)  # fmt: skip


def check_targets(targets: Sequence[float]) -> tuple[float, ...]:
    out = tuple(float(t) for t in targets)
    if not out or any(not math.isfinite(t) or t < 0 for t in out):
        raise ConfigError(f"target gaps must be finite numbers >= 0 (0.01 = 1%): {targets!r}")
    return out


def gap_histories(runs: pd.DataFrame) -> list[np.ndarray]:
    """Per run, the best-so-far gap to the optimum per iteration (NaN before a path)."""
    missing = [c for c in ("history_best", "optimum") if c not in runs.columns]
    if missing:
        raise ConfigError(f"anytime curves need the runs' {', '.join(missing)} column(s)")
    out = []
    for hist, opt in zip(runs["history_best"], runs["optimum"], strict=True):
        if isinstance(hist, str):  # a runs CSV (acokit experiment runs): JSON, null = no path
            hist = json.loads(hist)
        if not isinstance(hist, list | tuple | np.ndarray):
            raise ConfigError(f"history_best must be a list of lengths per iteration: {hist!r}")
        h = np.array([math.nan if v is None else v for v in hist], float)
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


def _listed(value) -> list:
    if isinstance(value, str):  # a runs CSV (acokit experiment runs): JSON
        value = json.loads(value)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return []
    return [math.nan if v is None else v for v in value]


def x_histories(runs: pd.DataFrame, x: str = "iterations") -> list[np.ndarray]:
    """Per run, the x value at the end of each iteration: 1, 2, ...; the cumulative
    evaluations; or the cumulative CPU seconds. A store made before acokit recorded the
    evaluations per iteration gets ``iteration x ants`` (what every built-in colony makes);
    CPU times cannot be made up, so runs without them are refused."""
    check_x(x)
    lengths = [len(_listed(h)) for h in runs["history_best"]]
    if x == "iterations":
        return [np.arange(1.0, n + 1) for n in lengths]
    column = {"evaluations": "history_evaluations", "cpu": "history_cpu_s"}[x]
    values = runs[column] if column in runs.columns else [None] * len(runs)
    out = []
    for n, ants, h in zip(lengths, runs["ants"], values, strict=True):
        h = np.asarray(_listed(h), float)
        if len(h) < n and x == "evaluations":
            h = np.arange(1.0, n + 1) * float(ants)
        elif len(h) < n:
            raise ConfigError("these runs have no CPU time per iteration (a store made before "
                              "acokit recorded it): draw them over iterations or evaluations")
        out.append(h[:n])
    return out


def _spent(runs: pd.DataFrame, x: str, xs: list[np.ndarray]) -> np.ndarray:
    """Per run, the x value it ended with (a run that missed a target spent all of it)."""
    if x == "iterations":
        return runs["iterations_run"].to_numpy(float)
    column = {"evaluations": "evaluations", "cpu": "cpu_s"}[x]
    total = runs[column].to_numpy(float) if column in runs.columns else np.full(len(runs), np.nan)
    last = np.array([h[-1] if len(h) else 0.0 for h in xs])
    return np.where(np.isnan(total), last, total)


def hitting_times(runs: pd.DataFrame, targets: Sequence[float] = DEFAULT_TARGETS,
                  x: str = "iterations") -> np.ndarray:  # fmt: skip
    """(runs x targets): the x value (`X_AXES`: the 1-based iteration by default, or the
    cumulative evaluations or CPU seconds at its end) of the first iteration with best-so-far
    gap <= target, inf if never (or when the instance's optimum is unknown)."""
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
    evaluations (what IOHprofiler counts) or CPU time (what ACOTSP and irace budget)."""
    if not len(runs):
        raise ConfigError("no runs to draw anytime curves from")
    times = hitting_times(runs, targets, x)
    config = _config(runs).to_numpy()
    col = X_COLUMN[x]
    if x == "iterations":
        grid = np.arange(1, max(len(_listed(h)) for h in runs["history_best"]) + 1)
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
    ``target``, ``runs``, ``reached``, ``ERT`` (inf where no run reached it)."""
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
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", name)


def map_sizes(runs: pd.DataFrame) -> dict[str, int]:
    """Cells of each instance's map, for IOH's DIM, where the dataset is a built-in one."""
    from acokit.experiments.datasets import builtin_datasets, load_dataset

    sizes: dict[str, int] = {}
    for ds in dict.fromkeys(runs["dataset"]):
        if ds in builtin_datasets():
            for inst in load_dataset(ds).instances:
                sizes[inst.id] = int(inst.grid.free.size)
    return sizes


def write_ioh(runs: pd.DataFrame, directory: str | Path,
              sizes: Mapping[str, int] | None = None) -> list[Path]:  # fmt: skip
    """Write the runs in IOHprofiler's format, readable by IOHanalyzer; returns the files.

    One folder per configuration (algId ``PFACO-30-20``), one function per dataset (funcId 1,
    2, ... in order, funcName the dataset), DIM the map's cell count (``sizes``, by default
    from the built-in datasets; 1 where unknown), IOH instance = the instance's 1-based index
    in the dataset. f(x) is the best-so-far relative gap to the optimum (minimised, 0 =
    optimal); the evaluation count is iteration x ants (one evaluation per ant walk). A line
    is written at the first path and at each improvement; a run that never found a path has
    one line, f(x) = Inf, at its last evaluation.
    """
    runs = runs.reset_index(drop=True)
    if not len(runs):
        raise ConfigError("no runs to export")
    sizes = map_sizes(runs) if sizes is None else sizes
    out_dir = Path(directory)
    gaps = gap_histories(runs)
    config = _config(runs)
    files = []
    for fid, ds in enumerate(dict.fromkeys(runs["dataset"]), start=1):
        in_ds = runs["dataset"] == ds
        index = {name: k for k, name in enumerate(dict.fromkeys(runs.loc[in_ds, "instance"]), 1)}
        for name in dict.fromkeys(config[in_ds]):
            sel = runs.index[in_ds & (config == name)]
            alg = out_dir / _safe(name)
            data_rel = f"data_f{fid}_{_safe(ds)}"
            (alg / data_rel).mkdir(parents=True, exist_ok=True)
            info = alg / f"IOHprofiler_f{fid}_{_safe(ds)}.info"
            blocks = []
            by_dim: dict[int, list[int]] = {}
            for r in sel:
                by_dim.setdefault(int(sizes.get(runs.at[r, "instance"], 1)), []).append(r)
            for dim, rows in by_dim.items():
                dat_rel = f"{data_rel}/IOHprofiler_f{fid}_DIM{dim}.dat"
                entries, lines = [], []
                for r in rows:
                    ants = int(runs.at[r, "ants"])
                    g = gaps[r]
                    lines.append('"function evaluation" "best-so-far f(x)"')
                    best, last = math.inf, max(len(g), 1) * ants
                    for it, value in enumerate(g, start=1):
                        if np.isfinite(value) and value < best - GAP_TOLERANCE:
                            best = max(float(value), 0.0)
                            lines.append(f"{it * ants} {best:.10e}")
                    if not math.isfinite(best):
                        lines.append(f"{last} Inf")
                    final = f"{best:.10e}" if math.isfinite(best) else "Inf"
                    entries.append(f"{index[runs.at[r, 'instance']]}:{last}|{final}")
                (alg / dat_rel).write_text("\n".join(lines) + "\n")
                files.append(alg / dat_rel)
                blocks.append(
                    f"suite = 'acokit', funcId = {fid}, funcName = '{ds}', DIM = {dim}, "
                    f"maximization = 'F', algId = '{name}', algInfo = 'acokit "
                    f"{runs.at[rows[0], 'variant']}, {runs.at[rows[0], 'ants']} ants x "
                    f"{runs.at[rows[0], 'iterations']} iterations'\n"
                    f"% f(x) = best-so-far length / optimum - 1; evaluations = ant walks\n"
                    f"{dat_rel}, " + ", ".join(entries)
                )  # fmt: skip
            info.write_text("\n".join(blocks) + "\n")
            files.append(info)
    return files
