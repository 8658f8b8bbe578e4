"""F-race (racing = "f-race"): the Friedman and Conover steps against independent
computations, planted effects and A/A nulls, elitism, and the tuner racing with it (the CLI,
resuming after an interruption and after SIGKILL, the spec's keys)."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import optuna
import pytest
from cli_runner import run_cli
from scipy import stats

import acokit
from acokit.tune import TuneSpec, frace, load_study, tune
from acokit.tune.race import FRACE, n_elites

#: a hand-made matrix (6 instances x 4 candidates) with ties within rows and a clearly worse
#: last candidate
HAND = np.array([[1.0, 2.0, 2.0, 4.0],
                 [0.5, 0.5, 1.0, 3.0],
                 [2.0, 1.0, 3.0, 3.0],
                 [1.0, 1.5, 0.8, 2.5],
                 [0.0, 0.0, 0.0, 1.0],
                 [3.0, 2.0, 1.0, 4.0]])  # fmt: skip


def brute_ranks(row) -> list[float]:
    """Mid-ranks by counting: 1 + the number of smaller values + half the number of others
    equal to it."""
    return [1 + sum(v < x for v in row) + (sum(v == x for v in row) - 1) / 2 for x in row]


def textbook_conover(x: np.ndarray, alpha: float) -> tuple[float, np.ndarray, float]:
    """Conover (1999), Practical Nonparametric Statistics, pp. 369-371: T1 (Friedman with ties)
    from A1 and C1, and the critical difference of rank sums
    t_{1-a/2, (b-1)(k-1)} * sqrt(2b(A1 - C1) / ((b-1)(k-1)) * (1 - T1 / (b(k-1))))."""
    b, k = x.shape
    r = np.array([brute_ranks(row) for row in x])
    big_r = r.sum(axis=0)
    a1 = float((r**2).sum())
    c1 = b * k * (k + 1) ** 2 / 4
    t1 = (k - 1) * float(sum((rj - b * (k + 1) / 2) ** 2 for rj in big_r)) / (a1 - c1)
    t = stats.t.ppf(1 - alpha / 2, (b - 1) * (k - 1))
    critical = t * math.sqrt(2 * b * (a1 - c1) / ((b - 1) * (k - 1)) * (1 - t1 / (b * (k - 1))))
    return t1, big_r, critical


# ----------------------------------------------------------------------- the statistics


def test_friedman_matches_scipy_and_the_textbook_on_a_hand_made_matrix():
    statistic, p, rank_sums = frace.friedman(HAND)
    ref = stats.friedmanchisquare(*HAND.T)
    assert statistic == pytest.approx(ref.statistic, rel=1e-12)
    assert p == pytest.approx(ref.pvalue, rel=1e-12)
    t1, big_r, _ = textbook_conover(HAND, 0.05)
    assert statistic == pytest.approx(t1, rel=1e-12)
    assert list(rank_sums) == pytest.approx(list(big_r))
    assert list(big_r) == [11.5, 12.0, 13.0, 23.5]  # counted by hand, too
    assert np.array_equal(frace.rank_rows(HAND), np.array([brute_ranks(r) for r in HAND]))


def test_conover_step_keeps_exactly_those_within_the_textbook_critical_difference():
    rng = np.random.default_rng(3)
    checked = 0
    for case in range(200):
        b, k = int(rng.integers(5, 30)), int(rng.integers(3, 9))
        x = np.round(rng.normal(size=(b, k)) + np.linspace(0, rng.uniform(0, 1.5), k), 1)
        t1, big_r, critical = textbook_conover(x, 0.05)
        assert frace.conover_difference(x, 0.05) == pytest.approx(critical, rel=1e-9)
        keep = frace.eliminate(x, 0.05)
        if stats.friedmanchisquare(*x.T).pvalue < 0.05:
            expected = big_r - big_r.min() <= critical
            checked += 1
        else:
            expected = np.ones(k, dtype=bool)  # Friedman does not reject: nobody goes
        assert np.array_equal(keep, expected), case
    assert checked > 50  # enough cases where the post-hoc step decided


def test_conover_step_agrees_with_scikit_posthocs():
    """scikit-posthocs' p-values of Conover's test (pairs with the best-ranked): eliminated
    exactly where p < alpha, when Friedman rejects."""
    sp = pytest.importorskip("scikit_posthocs")
    rng = np.random.default_rng(11)
    for _ in range(40):
        x = rng.normal(size=(15, 5)) + np.array([0, 0.2, 0.4, 0.8, 1.2])
        if stats.friedmanchisquare(*x.T).pvalue >= 0.05:
            continue
        p = sp.posthoc_conover_friedman(x).to_numpy()
        best = int(np.argmin(frace.rank_rows(x).sum(axis=0)))
        assert np.array_equal(frace.eliminate(x, 0.05), ~(p[best] < 0.05))


def test_signed_rank_p_values_match_scipy():
    rng = np.random.default_rng(5)
    for case in range(300):
        d = rng.normal(0.2, 1, int(rng.integers(2, 70)))
        d = np.round(d, case % 3)  # 0 decimals: zeros and ties; 2: rarely any
        if not np.any(d):
            continue
        nz = d[d != 0]
        exact = len(nz) < 50 and len(nz) == len(d) and len(np.unique(np.abs(nz))) == len(nz)
        ref = stats.wilcoxon(nz, correction=True, method="exact" if exact else "approx").pvalue
        assert frace.wilcoxon_p(d) == pytest.approx(ref, rel=1e-9, abs=1e-12), case
        exact = len(d) <= 50 and np.all(d != 0) and len(np.unique(np.abs(d))) == len(d)
        ref = stats.wilcoxon(d, alternative="greater", zero_method="zsplit",
                             method="exact" if exact else "approx").pvalue  # fmt: skip
        got = frace.signed_rank_p(d, "greater", "zsplit", False, bool(exact))
        assert got == pytest.approx(ref, rel=1e-9, abs=1e-12), case


def test_two_survivors_as_irace_tests_them():
    a = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    # one at least as good everywhere: the other goes without a test (irace's shortcut)
    assert list(frace.eliminate(np.c_[a, a + [0, 0, 0, 0, 0, 0.1]], 0.05)) == [True, False]
    assert list(frace.eliminate(np.c_[a + 0.1, a], 0.05)) == [False, True]
    # tied everywhere: both stay (irace would drop the second; see the module docstring)
    assert list(frace.eliminate(np.c_[a, a], 0.05)) == [True, True]
    # mixed signs, not significant: both stay
    assert (
        list(frace.eliminate(np.c_[a, a + [0.1, -0.1, 0.1, -0.1, 0.1, -0.1]], 0.05)) == [True] * 2
    )
    # mixed signs, significant (exact two-sided p of 1 negative of 20: 2 * 2/2^20): the worse goes
    rng = np.random.default_rng(0)
    base = rng.uniform(0, 1, 20)
    d = rng.uniform(0.1, 1, 20)
    d[3] = -0.05
    assert frace.wilcoxon_p(-d) < 1e-4
    assert list(frace.eliminate(np.c_[base + d, base], 0.05)) == [False, True]


# ----------------------------------------------------------------------- planted effects, A/A


def test_a_planted_clearly_worse_candidate_is_eliminated():
    """Eight equal candidates and one worse by 2 noise sd, over 20 instances (common random
    numbers: a shared instance effect). Not one of 4,000 seeds kept it (a miss rate below
    7.5e-4 at 95%), so more than 2 misses in 100 races has probability below 1e-4."""
    eliminated, at, equal_kept = 0, [], 0
    for seed in range(100):
        rng = np.random.default_rng(seed)
        x = rng.normal(0, 2, (20, 1)) + rng.normal(0, 1, (20, 9))
        x[:, 8] += 2.0
        race = frace.simulate(x)
        eliminated += not race.alive[8]
        at.append(race.eliminated_at[8] or 99)
        equal_kept += int(race.alive[:8].sum())
    assert eliminated >= 98
    assert np.median(at) <= 8  # early (tests start after instance 5): racing saves the runs
    assert equal_kept / 800 > 0.75  # and most of the equal ones stay (0.82 over 4,000 seeds)


def test_a_single_elimination_test_on_an_aa_matrix_eliminates_about_alpha_at_most():
    """Under H0 Friedman rejects with probability ~alpha, and only a rejection eliminates, so
    the expected share eliminated by one test is below alpha. 3000 null 15 x 6 matrices:
    the rejection rate's standard error is 0.004; the bound 0.065 is 3.75 of them above alpha
    (false failure < 1e-4 for a calibrated test)."""
    rng = np.random.default_rng(2026)
    rejected = share = 0.0
    for _ in range(3000):
        x = rng.normal(size=(15, 1)) + rng.normal(size=(15, 6))
        rejected += frace.friedman(x)[1] < 0.05
        share += float(np.mean(~frace.eliminate(x, 0.05)))
    assert rejected / 3000 <= 0.065
    assert share / 3000 <= rejected / 3000


def test_an_aa_race_over_the_smallest_training_set_eliminates_about_alpha():
    """A whole race (10 equal candidates over 10 instances, tests after instances 5-10, as a
    tiny tune runs): in 20,000 races the share eliminated was 0.048 with a per-race standard
    deviation of 0.15, so over these 500 races the mean has a standard error of 0.0067; the
    bound 0.075 is 4.1 of them above (false failure < 1e-4, normal approximation). More
    instances mean more tests, and more eliminations (benchmarks/results/racing.md)."""
    rng = np.random.default_rng(7)
    shares = []
    for _ in range(500):
        x = rng.normal(size=(10, 1)) + rng.normal(size=(10, 10))
        shares.append(float(np.mean(~frace.simulate(x).alive)))
    assert np.mean(shares) <= 0.075, np.mean(shares)


# ----------------------------------------------------------------------- elitism


def test_an_elite_is_not_eliminated_before_the_newcomers_have_its_instances():
    """Column 0 is an elite evaluated on all 12 instances, column 1 one evaluated on the first
    8; both are clearly worse than the newcomers. Newcomers would go at once; the elites stay
    until the race has passed their instances, and go at the first test after."""
    rng = np.random.default_rng(4)
    x = rng.normal(0, 1, (12, 1)) + rng.normal(0, 0.3, (12, 6))
    x[:, :2] += 3.0
    race = frace.Race([12, 8, 0, 0, 0, 0])
    eliminated: dict[int, int] = {}
    for step in range(1, 13):
        for j in race.step(step, x):
            eliminated[j] = step
        if step < 8:
            assert race.alive[:2].all()
    assert eliminated[1] == 8 and eliminated[0] == 12
    # the same columns as newcomers go at the first test
    fresh = frace.simulate(x)
    assert fresh.eliminated_at[0] == fresh.eliminated_at[1] == 5


def test_n_elites_is_iraces_n_min():
    spec = TuneSpec.from_mapping(dict(SPEC, params=["adpi.gain", "random-proportional.beta"]))
    assert n_elites(spec) == 3  # 1 role + 2 parameters: floor(2 + log2(3))


# ----------------------------------------------------------------------- the tuner

SPEC = {"base": "pfaco", "train": [{"path": "10x10", "limit": 10}], "budget": "10-5",
        "trials": 12, "seed": 5, "racing": "f-race", "params": ["adpi.gain"],
        "roles": {"heuristic": ["goal-heuristic", "edge-heuristic"]}}  # fmt: skip


def _key(study) -> list:
    return [(t.number, t.state, t.params, t.intermediate_values, t.value) for t in study.trials]


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """An uninterrupted F-race tune: two races (10 newcomers, then the elites and 2)."""
    path = tmp_path_factory.mktemp("whole") / "whole.sqlite"
    return tune(TuneSpec.from_mapping(SPEC), path, workers=1).study


def test_a_tune_races_with_f_race(whole):
    states = [t.state for t in whole.trials]
    assert len(states) == 12
    pruned = [t for t in whole.trials if t.state == optuna.trial.TrialState.PRUNED]
    assert pruned and all(len(t.intermediate_values) < 10 for t in pruned)
    complete = [t for t in whole.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert all(len(t.intermediate_values) == 10 for t in complete)
    state = whole.user_attrs[FRACE]
    assert state["done"] and state["race"] == [10, 11]
    assert 1 <= len(state["elites"]) <= 3  # n_elites: 1 role + 1 parameter
    # an elite is a completed trial with the lowest mean costs among its race's survivors
    assert all(whole.trials[n].state == optuna.trial.TrialState.COMPLETE for n in state["elites"])
    # what goes is the weaker heuristic on 10x10 at 10-5 (edge; goal-heuristic never fails)
    assert all(t.params["heuristic"] == "edge-heuristic" for t in pruned)
    means = [np.mean(list(t.intermediate_values.values())) for t in complete]
    assert all(np.mean(list(t.intermediate_values.values())) > max(means) for t in pruned)


def test_f_race_trials_do_not_depend_on_the_workers(whole, tmp_path):
    pool = tune(TuneSpec.from_mapping(SPEC), tmp_path / "pool.sqlite", workers=2).study
    assert _key(pool) == _key(whole)


@pytest.mark.parametrize("cut", ["pruned", "complete", "report"])
def test_an_interrupted_f_race_tune_resumes_to_the_same_trials(whole, tmp_path, monkeypatch, cut):
    """Stopped (as by Ctrl-C) right after the first elimination, between the completed
    trials told at a race's end, or in the middle of a race's runs: the resumed tune replays
    the race from the store and ends with the same trials as the uninterrupted one."""
    states = optuna.trial.TrialState
    stopped = []
    if cut == "report":
        real = optuna.trial.Trial.report

        def hook(self, value, step):
            real(self, value, step)
            if step == 6 and self.number == 3 and not stopped:
                stopped.append(step)
                raise KeyboardInterrupt

        monkeypatch.setattr(optuna.trial.Trial, "report", hook)
    else:
        real = optuna.study.Study.tell
        wanted = states.PRUNED if cut == "pruned" else None

        def hook(self, trial, *args, state=None, **kwargs):
            told = real(self, trial, *args, state=state, **kwargs)
            if state == wanted and not stopped:
                stopped.append(trial)
                raise KeyboardInterrupt
            return told

        monkeypatch.setattr(optuna.study.Study, "tell", hook)
    spec = TuneSpec.from_mapping(SPEC)
    with pytest.raises(KeyboardInterrupt):
        tune(spec, tmp_path / "cut.sqlite", workers=1)
    monkeypatch.undo()
    assert stopped
    cut_study = load_study(tmp_path / "cut.sqlite")
    assert cut_study.user_attrs[FRACE]["done"] is False  # stopped inside a race
    resumed = tune(spec, tmp_path / "cut.sqlite", workers=1).study
    assert _key(resumed) == _key(whole)
    assert resumed.user_attrs[FRACE] == whole.user_attrs[FRACE]


def test_a_f_race_tune_killed_with_sigkill_resumes_to_the_same_trials(whole, tmp_path):
    (tmp_path / "spec.toml").write_text(_toml(SPEC))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    cmd = [sys.executable, "-m", "acokit", "tune", "spec.toml", "--workers", "1", "-q"]
    for attempt in range(5):  # the kill must land inside a race: the poll may miss, so retry
        store = tmp_path / f"killed{attempt}.sqlite"
        proc = subprocess.Popen([*cmd, "--store", store.name], cwd=tmp_path, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline and not _mid_race(store):
            time.sleep(0.02)
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        if proc.returncode == -signal.SIGKILL and not load_study(store).user_attrs[FRACE]["done"]:
            break
    else:
        pytest.fail("in 5 tries, no SIGKILL landed inside a race")
    subprocess.run([*cmd, "--store", store.name], cwd=tmp_path, env=env, check=True,
                   capture_output=True)  # fmt: skip
    resumed = load_study(store)
    assert _key(resumed) == _key(whole)


def _mid_race(store: Path) -> bool:
    """Some trial eliminated and another still running with runs reported."""
    if not store.exists():
        return False
    try:
        with sqlite3.connect(store) as db:
            pruned = db.execute("SELECT count(*) FROM trials WHERE state = 'PRUNED'").fetchone()[0]
            mid = db.execute("SELECT count(*) FROM trials t JOIN trial_intermediate_values v "
                             "ON t.trial_id = v.trial_id WHERE t.state = 'RUNNING'").fetchone()[0]  # fmt: skip
    except sqlite3.Error:
        return False
    return pruned >= 1 and mid >= 3


def _toml(data: dict) -> str:
    import tomli_w

    return tomli_w.dumps(data)


def test_acokit_tune_with_f_race_end_to_end(tmp_path, monkeypatch, capsys):
    data = dict(SPEC, name="fr", trials=6, train=[{"path": "10x10", "limit": 8}],
                test=[{"path": "15x15", "limit": 4}])  # fmt: skip
    (tmp_path / "fr.toml").write_text(_toml(data))
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(monkeypatch, capsys, "tune", "fr.toml", "--workers", "1", "-q")
    assert code == 0, err
    assert out.startswith("Tune 'fr': 6 trials (") and "Test set: 4 instances" in out
    study = load_study(tmp_path / "fr.sqlite")
    assert study.user_attrs["acokit.racing"] == "f-race"
    assert study.user_attrs[FRACE]["done"] and len(study.trials) == 6
    best = acokit.Variant.from_toml(tmp_path / "fr-best.toml")
    assert "goal-heuristic" in best.names()
    # the same store under the other rule is refused, in one line
    (tmp_path / "fw.toml").write_text(_toml(dict(data, racing="wilcoxon")))
    code, _, err = run_cli(monkeypatch, capsys, "tune", "fw.toml", "--store", "fr.sqlite", "-q")
    assert code == 2 and err.count("\n") == 1
    assert 'was tuned with racing = "f-race", the spec races with "wilcoxon"' in err


def test_the_wilcoxon_rule_still_races_and_hashes_as_before(tmp_path):
    import hashlib

    data = dict(SPEC, racing="wilcoxon", trials=8)
    spec = TuneSpec.from_mapping(data)
    # a store made before the rule was a choice (no `racing` key) resumes under "wilcoxon"
    keep = {k: v for k, v in spec.data.items() if k not in ("trials", "runs", "seconds", "name",
                                                           "racing")}  # fmt: skip
    h = hashlib.sha256(json.dumps(keep, sort_keys=True).encode())
    for inst in spec.train:
        cells = inst.grid.free  # a grid instance's fingerprint, as tune stores took it
        h.update(repr(("grid", cells.tobytes(), cells.shape, inst.start, inst.goal)).encode())
    assert spec.digest() == h.hexdigest()
    assert TuneSpec.from_mapping(dict(data, racing="f-race")).digest() != spec.digest()
    study = tune(spec, tmp_path / "w.sqlite", workers=1).study
    assert FRACE not in study.user_attrs and len(study.trials) == 8
    assert any(t.state == optuna.trial.TrialState.PRUNED for t in study.trials)


@pytest.mark.parametrize("change, message", [
    ({"racing": "irace"}, "tune spec key 'racing' must be one of f-race, wilcoxon: 'irace'"),
    ({"alpha": 1.5}, "tune spec key 'alpha' must be in (0, 1): 1.5"),
    ({"alpha": 0}, "tune spec key 'alpha' must be a number > 0: 0"),
    ({"each_test": 0}, "tune spec key 'each_test' must be a whole number >= 1: 0"),
    ({"each_test": 2}, "tune spec key 'first_test' must be a multiple of 'each_test' (2) with "
                       'racing = "f-race", as in irace: 5'),
    ({"race_size": 1}, "tune spec key 'race_size' must be a whole number >= 2 (a race needs two "
                       "configurations): 1"),
    ({"first_test": 11}, "tune spec key 'first_test' (11) exceeds the 10 training runs"),
])  # fmt: skip
def test_bad_racing_keys_are_one_line(change, message):
    with pytest.raises(acokit.ConfigError) as info:
        TuneSpec.from_mapping({**SPEC, **change})
    text = str(info.value)
    assert "\n" not in text and message in text, text


def test_the_other_rules_keys_are_accepted_and_ignored():
    spec = TuneSpec.from_mapping({**SPEC, "p_threshold": 0.2, "each_test": 5})
    assert spec.racing == "f-race" and spec.each_test == 5
    spec = TuneSpec.from_mapping({**SPEC, "racing": "wilcoxon", "each_test": 2, "alpha": 0.1})
    assert spec.racing_settings() == {"racing": "wilcoxon", "first_test": 5, "p_threshold": 0.1}
