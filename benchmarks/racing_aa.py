"""The tuner's two racing rules on synthetic races (issue item 3), one command:

    python benchmarks/racing_aa.py [--sims 1000] [--tunes 100] [--instances 10 40 200]

Candidates' costs are drawn with common random numbers: on instance i, candidate j costs
u_i + delta_j + e_ij, where u_i (the instance's hardness) is shared by every candidate and
e_ij is the run's own noise, so that the only difference between candidates is the planted
delta_j. Two shapes:

* `continuous`: u ~ N(0, 1), e ~ N(0, 1); a planted effect is 0.5 (half a noise sd).
* `saturated`: max(0, u + delta + e) rounded to 0.01, u ~ N(-1, 1), e ~ N(0, 0.5): about 80%
  of the runs cost 0 and many others tie, as grid gaps do when most configurations find the
  optimum; a planted effect is 0.25 (half a noise sd).

Each rule runs its own tuner loop over the columns in trial order, with its defaults:

* `wilcoxon` (acokit's rule until now, optuna's WilcoxonPruner rule): trials one at a time
  (`--workers 1`), each looked at after every instance from `first_test` = 5 on against the
  best completed trial, pruned at one-sided p < 0.1 (`wilcoxon_prunes`, here through a
  faster copy checked against it on 2000 random cases at the start). `wilcoxon, one fixed
  incumbent` (A/A only) races every trial against the first one instead: the same test
  without the incumbent's selection, for comparison with the issue's single-pair figure.
* `f-race` (`acokit.tune.frace.Race`, the tuner's own): races of `race_size` = 10, the
  first of 10 newcomers, later ones of the surviving elites (at most 4: 2 + log2 of a 5-
  dimension space) and newcomers; Friedman + Conover at alpha 0.05 after every instance from
  the 5th on, a Wilcoxon test between two survivors; elites protected until the newcomers
  have seen their instances (here: the race's last instance).

Measured, for each shape and training-set size:

* A/A: `--tunes` tunes of 30 equally good configurations; the share of challengers (every
  trial but the first for `wilcoxon`, every newcomer for `f-race`) eliminated, and their
  mean runs (a share of the instances).
* planted better / worse: `--sims` tunes in which trial 10 (the first newcomer of the second
  race for `f-race`, the 11th trial for `wilcoxon`: both after 10 equal configurations) is
  better (worse) by the planted effect; how often it is kept (eliminated).

Both rules see the same cost matrices (the same seeds). With `--real`, one small real tune
per rule as well (`REAL`: the PFACO family on the bundled 10x10 set at 15-10, tested on 50
held-out 15x15 instances against `pfaco`), the same spec but for its `racing` line;
`--real-only` runs just those and appends them to the results file. Writes
`benchmarks/results/racing.md`.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from acokit.tune import frace
from acokit.tune.race import wilcoxon_prunes

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
FIRST_TEST, P_THRESHOLD, ALPHA, RACE_SIZE, ELITES, TRIALS, PLANTED_AT = 5, 0.1, 0.05, 10, 4, 30, 10
SHAPES = {"continuous": 0.5, "saturated": 0.25}  # shape: planted effect (half a noise sd)
REAL = {
    "name": "racing", "base": "pfaco", "train": ["10x10"], "test": [{"path": "15x15", "limit": 50}],
    "budget": "15-10", "trials": 60, "seed": 2026, "test_repetitions": 2, "compare": ["pfaco"],
    "roles": {
        "heuristic": ["edge-heuristic", "goal-heuristic", "progress-heuristic"],
        "construction": ["random-proportional", "pseudo-random-proportional"],
        "deposit_selection": ["psprs", "all-ants", "elitist", "rank-based"],
    },
}  # fmt: skip


def costs(shape: str, n: int, deltas: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """An instances x candidates matrix with common random numbers: shared instance effects."""
    k = len(deltas)
    if shape == "continuous":
        return rng.normal(0, 1, (n, 1)) + deltas[None, :] + rng.normal(0, 1, (n, k))
    raw = rng.normal(-1, 1, (n, 1)) + deltas[None, :] + rng.normal(0, 0.5, (n, k))
    return np.round(np.maximum(raw, 0.0), 2)


def prunes(mine: np.ndarray, theirs: np.ndarray, mine_mean: float | None = None,
           their_mean: float | None = None) -> bool:  # fmt: skip
    """`wilcoxon_prunes` on arrays (steps 0..k-1 against all of the incumbent's), with
    `frace.signed_rank_p` in place of scipy's `wilcoxon` (the same p-values, checked by
    `check_prunes`, without scipy's milliseconds a call); the means may come precomputed."""
    k = len(mine)
    if k < max(2, FIRST_TEST):
        return False
    mine_mean = mine.mean() if mine_mean is None else mine_mean
    if (theirs.mean() if their_mean is None else their_mean) >= mine_mean:
        return False
    d = mine - theirs[:k]
    exact = k <= 50 and np.all(d != 0) and len(np.unique(np.abs(d))) == k
    return frace.signed_rank_p(d, "greater", "zsplit", False, bool(exact)) < P_THRESHOLD


def check_prunes(rng: np.random.Generator, cases: int = 2000) -> None:
    for case in range(cases):
        n = int(rng.integers(5, 80))
        theirs = costs(("continuous", "saturated")[case % 2], n, np.zeros(1), rng)[:, 0]
        k = int(rng.integers(1, n + 1))
        mine = theirs[:k] + rng.normal(0.3, 1, k) * (case % 2 + 1) / 2
        if case % 2:
            mine = np.round(np.maximum(mine, 0), 2)
        real = wilcoxon_prunes(dict(enumerate(mine)), dict(enumerate(theirs)), P_THRESHOLD,
                               FIRST_TEST)  # fmt: skip
        assert real == prunes(mine, theirs), (case, n, k)


def wilcoxon_tune(c: np.ndarray, stop_after: int | None = None,
                  fixed: bool = False) -> list[tuple[bool, int]]:  # fmt: skip
    """The tuner with the Wilcoxon rule over the columns of `c`: per trial (eliminated, runs).
    `fixed`: every trial against the first one instead of the best completed (no selection)."""
    n, out, completed = c.shape[0], [], []
    for j in range(c.shape[1]):
        col = c[:, j]
        incumbent = None
        if completed:
            incumbent = completed[0] if fixed else min(completed, key=lambda v: v.mean())
        runs = n
        if incumbent is not None:
            prefix = np.cumsum(col) / np.arange(1, n + 1)
            their_mean = incumbent.mean()
            for k in range(1, n):  # the tuner asks after every run but the last
                if prunes(col[:k], incumbent, prefix[k - 1], their_mean):
                    runs = k
                    break
        out.append((runs < n, runs))
        if runs == n:
            completed.append(col)
        if stop_after is not None and j >= stop_after:
            break
    return out


def frace_tune(c: np.ndarray, stop_after: int | None = None) -> tuple[list, list]:
    """The tuner with F-race over the columns of `c`: per newcomer (eliminated, runs), in trial
    order, and per elite entering a race (eliminated)."""
    n, trials = c.shape
    newcomers: list[tuple[bool, int]] = []
    elites_out: list[bool] = []
    elites: list[int] = []
    nxt = 0
    while nxt < trials:
        fresh = list(range(nxt, min(trials, nxt + max(1, RACE_SIZE - len(elites)))))
        nxt = fresh[-1] + 1
        cols = elites + fresh
        race = frace.simulate(c[:, cols], [n] * len(elites) + [0] * len(fresh), FIRST_TEST, 1,
                              ALPHA)  # fmt: skip
        for pos, _ in enumerate(elites):
            elites_out.append(not race.alive[pos])
        for pos in range(len(elites), len(cols)):
            at = race.eliminated_at[pos]
            newcomers.append((at is not None, n if at is None else at))
        survivors = [cols[p] for p in np.flatnonzero(race.alive)]
        elites = sorted(survivors, key=lambda j: (c[:, j].mean(), j))[:ELITES]
        if stop_after is not None and nxt > stop_after:
            break
    return newcomers, elites_out


def share(hits: int, total: int) -> str:
    """A percentage with its 95% Wilson interval."""
    if not total:
        return "n/a"
    p, z = hits / total, 1.96
    centre = (p + z * z / (2 * total)) / (1 + z * z / total)
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / (1 + z * z / total)
    low, high = max(0.0, centre - half), min(1.0, centre + half)
    return f"{100 * p:.1f}% ({100 * low:.1f}-{100 * high:.1f})"


def measure(shape: str, n: int, tunes: int, sims: int, seed: int) -> dict[str, dict[str, str]]:
    effect = SHAPES[shape]
    rows: dict[str, dict[str, str]] = {"wilcoxon": {}, "wilcoxon, one fixed incumbent": {},
                                       "f-race": {}}  # fmt: skip
    # A/A: every configuration equally good
    w_aa, w_fixed, f_aa, f_el = [], [], [], []
    for t in range(tunes):
        c = costs(shape, n, np.zeros(TRIALS), np.random.default_rng([seed, n, t, 0]))
        w_aa += wilcoxon_tune(c)[1:]  # the first trial has nothing to race against
        w_fixed += wilcoxon_tune(c, fixed=True)[1:]
        news, el = frace_tune(c)
        f_aa += news
        f_el += el
    rows["wilcoxon, one fixed incumbent"].update(elites="(no elites)", better="-", worse="-")
    for rule, res in (("wilcoxon", w_aa), ("wilcoxon, one fixed incumbent", w_fixed),
                      ("f-race", f_aa)):  # fmt: skip
        rows[rule]["aa"] = share(sum(e for e, _ in res), len(res))
        rows[rule]["runs"] = f"{100 * np.mean([r for _, r in res]) / n:.0f}%"
    rows["wilcoxon"]["elites"] = "(no elites)"
    rows["f-race"]["elites"] = share(sum(f_el), len(f_el))
    # planted: trial PLANTED_AT better or worse, after PLANTED_AT equal ones
    for label, sign in (("better", -1), ("worse", +1)):
        w_hits = f_hits = 0
        for s in range(sims):
            deltas = np.zeros(PLANTED_AT + RACE_SIZE)
            deltas[PLANTED_AT] = sign * effect
            c = costs(shape, n, deltas, np.random.default_rng([seed, n, s, 1 + (sign > 0)]))
            w_elim = wilcoxon_tune(c, stop_after=PLANTED_AT)[PLANTED_AT][0]
            f_elim = frace_tune(c, stop_after=PLANTED_AT)[0][PLANTED_AT][0]
            w_hits += (not w_elim) if sign < 0 else w_elim
            f_hits += (not f_elim) if sign < 0 else f_elim
        rows["wilcoxon"][label] = share(w_hits, sims)
        rows["f-race"][label] = share(f_hits, sims)
    return rows


def real_tunes(workers: int | None) -> list[str]:
    """`REAL` tuned once with each rule: table rows."""
    import tempfile

    import optuna

    from acokit.tune import TuneSpec, tune
    from acokit.tune.race import runs_done

    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for rule in ("wilcoxon", "f-race"):
            spec = TuneSpec.from_mapping({**REAL, "racing": rule})
            t0 = time.perf_counter()
            result = tune(spec, Path(scratch) / f"{rule}.sqlite", workers=workers)
            wall = time.perf_counter() - t0
            trials = result.study.trials
            state = optuna.trial.TrialState
            complete = [t for t in trials if t.state == state.COMPLETE]
            pruned = sum(t.state == state.PRUNED for t in trials)
            best = min(complete, key=lambda t: (t.value, t.number))
            table = result.test.set_index("config")
            tuned, ref = table.loc[result.best.name], table.loc["pfaco"]
            rows.append(f"| {rule} | {len(trials)} | {len(complete)} | {pruned} | "
                        f"{runs_done(result.study)} | {wall:.0f} | {100 * best.value:.2f}% | "
                        f"{tuned['mean_gap_pct']:.2f}% | {ref['mean_gap_pct']:.2f}% | "
                        f"{ref['p_holm']:.2g} | {' + '.join(result.best.names())} |")  # fmt: skip
            print(rows[-1], flush=True)
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sims", type=int, default=1000, help="planted tunes per cell [1000]")
    ap.add_argument("--tunes", type=int, default=100, help="A/A tunes of 30 trials per cell [100]")
    ap.add_argument("--instances", type=int, nargs="+", default=[10, 40, 200])
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", type=Path, default=RESULTS / "racing.md")
    ap.add_argument("--real", action="store_true", help="also one real tune with each rule")
    ap.add_argument("--real-only", action="store_true", help="only the real tunes (appended)")
    ap.add_argument("--workers", type=int, default=None, help="for the real tunes")
    args = ap.parse_args(argv)
    command = "python benchmarks/racing_aa.py " + " ".join(sys.argv[1:] if argv is None else argv)
    if args.real_only:
        args.out.write_text(args.out.read_text() + real_section(args.workers, command))
        return
    check_prunes(np.random.default_rng(args.seed))
    t0 = time.perf_counter()
    lines = []
    for shape in SHAPES:
        for n in args.instances:
            rows = measure(shape, n, args.tunes, args.sims, args.seed)
            for rule, r in rows.items():
                lines.append(f"| {shape} | {n} | {rule} | {r['aa']} | {r['runs']} | "
                             f"{r['elites']} | {r['better']} | {r['worse']} |")  # fmt: skip
                print(lines[-1], flush=True)
    text = [
        "# Racing rules on synthetic races: A/A and planted effects",
        "",
        f"Command: `{command.strip()}` ({time.perf_counter() - t0:.0f} s). Machine: "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores shared with "
        f"other jobs; Python {platform.python_version()}, numpy {np.__version__}.",
        "",
        "How the races are drawn and run: see the docstring of `benchmarks/racing_aa.py`. "
        f"A/A: {args.tunes} tunes of {TRIALS} equally good configurations per row; planted: "
        f"{args.sims} tunes per row, the planted configuration arriving after {PLANTED_AT} "
        "equal ones. Percentages with 95% Wilson intervals.",
        "",
        "| shape | instances | rule | A/A: equal challengers eliminated | A/A: runs per "
        "challenger | A/A: elites eliminated | planted better kept | planted worse "
        "eliminated |",
        "|---|---:|---|---|---:|---|---|---|",
        *lines,
        "",
    ]
    args.out.write_text(
        "\n".join(text) + (real_section(args.workers, command) if args.real else "")
    )


def real_section(workers: int | None, command: str) -> str:
    import tomli_w

    t0 = time.perf_counter()
    rows = real_tunes(workers)
    return "\n".join([
        "", "## One real tune with each rule", "",
        f"Command: `{command.strip()}` ({time.perf_counter() - t0:.0f} s for both tunes, "
        f"{workers or os.cpu_count()} workers). The spec, with `racing` set to each rule:", "",
        "```toml", tomli_w.dumps(REAL).strip(), "```", "",
        "Training: the 100 bundled 10x10 instances; test: 50 held-out 15x15 instances x 2 seeds. "
        "best train: the tuned configuration's mean training gap; p: two-sided Wilcoxon "
        "signed-rank of the tuned configuration against pfaco over the test instances.", "",
        "| rule | trials | complete | pruned | runs | wall s | best train | tuned test | pfaco "
        "test | p | tuned configuration |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
        *rows, "",
    ])  # fmt: skip


if __name__ == "__main__":
    main()
