"""acokit tune: the space read from the plugins, specs refused before any run, racing with a
paired test, resuming after kill -9, Dask, the outputs, and ablation paths."""

from __future__ import annotations

import contextlib
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
import tomllib
from pathlib import Path

import attrs
import numpy as np
import optuna
import pytest
from cli_runner import run_cli

import acokit
from acokit.catalogue import catalogue
from acokit.ranges import Float
from acokit.tune import TuneSpec, ablation_path, load_study, tune
from acokit.tune.ablation import differences
from acokit.tune.instances import budget_of, load_instances
from acokit.tune.race import RacingPruner
from acokit.validators import in_range

TSP = Path(__file__).parent / "data" / "tsplib"


@attrs.define(kw_only=True)
class AwayHeuristic(acokit.Plugin):
    """eta = distance to the goal: moves away from the goal look best. Strictly worse than the
    goal heuristic on every map with room to wander."""

    name = "away-heuristic"
    claims = frozenset({"heuristic"})
    problems = frozenset({"grid"})

    @acokit.hookimpl
    def acokit_heuristic(self, colony):
        p = colony.problem
        target = np.where(p.neighbors >= 0, p.neighbors, 0)
        return np.where(p.neighbors >= 0, 1.0 + p.euclid_to(p.goal_xy)[target], 0.0)


def with_away() -> acokit.Registry:
    registry = catalogue().copy()
    registry.plugin(AwayHeuristic)
    return registry


def spec_of(registry=None, **data) -> TuneSpec:
    base = {"base": "pfaco", "train": [{"path": "10x10", "limit": 10}], "budget": "15-10",
            "trials": 8, "params": []}  # fmt: skip
    merged = {**base, **data}
    return TuneSpec.from_mapping({k: v for k, v in merged.items() if v is not None}, registry)


# ----------------------------------------------------------------------- ranges and space


def test_every_installed_plugin_range_passes_its_validator():
    """Checked at registration; here, each end and the middle by hand, through the field's
    own validator."""
    checked = 0
    for info in catalogue().plugins.values():
        for field in attrs.fields(info.cls):
            r = field.metadata.get("range")
            if r is None:
                continue
            for value in r.values():
                kwargs = {field.name: value}
                info.cls(**kwargs)  # raises if the validator refuses
                checked += 1
    assert checked > 40


def test_a_range_outside_the_validator_is_refused_at_registration():
    @attrs.define(kw_only=True)
    class Bad(acokit.Plugin):
        name = "bad-range"
        rho: float = attrs.field(default=0.5, validator=in_range(0, 1),
                                 metadata={"range": Float(0.0, 0.9)})  # fmt: skip

    with pytest.raises(
        acokit.PluginError, match=r"range \[0, 0.9\] of 'rho'.*must be in \(0, 1\): 0.0"
    ):
        acokit.Registry().plugin(Bad)


def test_space_roles_candidates_and_conditional_parameters():
    spec = spec_of(roles={"heuristic": "open", "construction": ["random-proportional",
                                                                  "pseudo-random-proportional"]},
                   params=None)  # fmt: skip
    space = spec.space
    assert space.roles["heuristic"] == ("edge-heuristic", "goal-heuristic", "progress-heuristic")
    assert "progress-heuristic.kappa" in space.ranges and "adpi.gain" in space.ranges
    v = space.variant(
        {
            "heuristic": "edge-heuristic",
            "construction": "pseudo-random-proportional",
            **{
                k: r.values()[0]
                for k, r in space.ranges.items()
                if not k.startswith(("progress-heuristic.", "random-proportional."))
            },
        }
    )
    names = v.names()
    assert names[:3] == ["adpi", "edge-heuristic", "pseudo-random-proportional"]  # base order kept
    acokit.solve("examples/maps/grid20.map", (0, 0), (19, 19), variant=v, ants=5, iterations=2)


def test_a_parameter_several_plugins_take_is_one_dimension():
    """MMAS reads one evaporation rate in three plugins: tuned as one `rho`, unless the spec
    names `PLUGIN.rho` dimensions one by one."""
    spec = spec_of(base="mmas-2opt", train=[str(TSP / "eil51.tsp")], first_test=1, params=None)
    assert {"rho", "Q"} <= set(spec.space.ranges) and "evaporation.rho" not in spec.space.ranges
    v = spec.space.variant({k: r.values()[1] for k, r in spec.space.ranges.items()})
    rhos = {p.name: p.kwargs["rho"] for p in v.plugins if "rho" in p.kwargs}
    assert set(rhos) == {"length-estimate-init", "evaporation", "mmas-bounds"}
    assert set(rhos.values()) == {0.99}
    apart = spec_of(base="mmas-2opt", train=[str(TSP / "eil51.tsp")], first_test=1,
                    params=["evaporation.rho"])  # fmt: skip
    assert list(apart.space.ranges) == ["evaporation.rho"]


def test_a_multi_role_plugin_is_a_candidate_of_its_first_role_and_fills_both():
    spec = spec_of(base="acs", roles={"evaporation": "open", "deposit_selection": "open"})
    assert "acs-global-update" in spec.space.roles["evaporation"]
    assert "acs-global-update" not in spec.space.roles["deposit_selection"]
    v = spec.space.variant({"evaporation": "acs-global-update"})
    assert v.names().count("acs-global-update") == 1 and "psprs" not in v.names()


def test_the_example_in_the_spec_docstring_is_a_valid_spec():
    import acokit.tune.spec as module

    text = module.__doc__.split("Example `tune.toml`", 1)[1].split(":\n", 1)[1]
    text = textwrap.dedent(text.split("Every key is checked")[0])
    data = tomllib.loads(text)
    assert set(data) == set(module.KEYS)  # the example shows every key
    spec = TuneSpec.from_mapping(data)
    assert len(spec.train) == 200 and len(spec.test) == 100
    assert set(spec.space.ranges) == {"adpi.gain", "evaporation.rho", "shortcut.passes"}
    assert spec.space.extras == ("shortcut",) and spec.test_repetitions == 3


@pytest.mark.parametrize("change, message", [
    ({"roles": {"walk": "open"}}, "tune spec key 'roles': unknown role 'walk'; roles: initial_pheromone"),
    ({"roles": {"heuristic": ["goal-heuristic", "no-such"]}}, "unknown plugin 'no-such'"),
    ({"roles": {"heuristic": ["adpi"]}}, "roles.heuristic': plugin 'adpi' does not claim it"),
    ({"ranges": {"adpi.gain": [3.0, 1.0]}}, "ranges.adpi.gain': the range is empty (low 3.0 > high 1.0)"),
    ({"ranges": {"evaporation.rho": [0.5, 1.5]}},
     "'rho' of plugin 'evaporation' must be in (0, 1): 1.5"),
    ({"ranges": {"adpi.gain": [0.1, 4.0]}}, "is outside the declared range [0.5, 8] log"),
    ({"ranges": {"adpi.nope": [1, 2]}}, "no plugin of the space takes 'adpi.nope'"),
    ({"fixed": {"evaporation.rho": 2}}, "'rho' of plugin 'evaporation' must be in (0, 1): 2"),
    ({"test": [{"path": "10x10", "limit": 3}]},
     "test instance '10x10/"),
    ({"train": ["no-such-set"]}, "tune spec key 'train': unknown dataset 'no-such-set'"),
    ({"budget": "15x10"}, "tune spec key 'budget': '15x10' is not ANTS-ITERATIONS"),
    ({"trials": 0}, "tune spec key 'trials' must be a whole number >= 1: 0"),
    ({"sampler": "grid"}, "tune spec key 'sampler' must be one of tpe, random: 'grid'"),
    ({"extras": ["adpi"]}, "tune spec key 'extras': 'adpi' fills role initial_pheromone"),
    ({"params": ["ltos.reparent"]}, "'ltos.reparent' is no tunable parameter"),
    ({"budgt": "15-10"}, "tune spec has unknown key 'budgt'"),
])  # fmt: skip
def test_bad_specs_are_one_line_before_any_run(tmp_path, monkeypatch, capsys, change, message):
    data = {"base": "pfaco", "train": [{"path": "10x10", "limit": 10}], "budget": "15-10",
            "trials": 2, **change}  # fmt: skip
    import tomli_w

    spec = tmp_path / "bad.toml"
    spec.write_text(tomli_w.dumps(data))
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(monkeypatch, capsys, "tune", spec, "--store", "s.sqlite", "-q")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("acokit: error: ") and message in err, err
    assert not (tmp_path / "s.sqlite").exists()  # refused before any run, and before the store


def test_instances_of_one_kind_with_known_optima():
    with pytest.raises(acokit.ConfigError, match="mixes problem kinds"):
        load_instances([{"path": "10x10", "limit": 2}, str(TSP / "eil51.tsp")], "train")
    (inst,) = load_instances([str(TSP / "eil51.tsp")], "train")
    assert inst.kind == "tsp" and inst.optimum == 426  # TSPLIB's published optimum
    assert budget_of({"ants": 10, "seconds": 0.5})[1] == 0.5


# ----------------------------------------------------------------------- racing


def _study_with_best(values):
    study = optuna.create_study(direction="minimize", pruner=RacingPruner(0.1, 5))
    study.add_trial(optuna.trial.create_trial(
        value=float(np.mean(values)), intermediate_values=dict(enumerate(map(float, values))),
        params={}, distributions={}))  # fmt: skip
    return study


def _pruned_after(study, values) -> bool:
    trial = study.ask()
    for step, v in enumerate(values):
        trial.report(float(v), step)
    return trial.should_prune()


def test_the_racing_test_prunes_a_planted_worse_configuration():
    rng = np.random.default_rng(1)
    best = rng.uniform(0, 0.2, 20)
    worse = best + rng.uniform(0.01, 0.05, 20)  # worse on every instance
    study = _study_with_best(best)
    assert not _pruned_after(study, worse[:4])  # fewer than first_test instances
    assert _pruned_after(study, worse[:8])
    assert not _pruned_after(study, best - 0.01)  # better: never pruned


def test_the_racing_test_is_calibrated_on_an_aa_comparison():
    """Both from one distribution: a single look prunes in about p_threshold of the cases."""
    rng = np.random.default_rng(7)
    pruned = 0
    reps = 300
    for _ in range(reps):
        study = _study_with_best(rng.uniform(0, 1, 20))
        pruned += _pruned_after(study, rng.uniform(0, 1, 20))
    assert 0.05 <= pruned / reps <= 0.15, pruned / reps


def test_a_tune_finds_the_better_of_two_plugins(tmp_path):
    spec = spec_of(with_away(), roles={"heuristic": ["away-heuristic", "goal-heuristic"]},
                   trials=20)  # fmt: skip
    result = tune(spec, tmp_path / "t.sqlite", best=tmp_path / "best.toml", workers=1)
    assert "goal-heuristic" in result.best.names()
    states = [t.state for t in result.study.trials]
    away = [t for t in result.study.trials if t.params["heuristic"] == "away-heuristic"]
    assert away and len(states) == 20
    # racing: once a goal-heuristic trial completes, the away trials stop early
    assert any(t.state == optuna.trial.TrialState.PRUNED and len(t.intermediate_values) < 10
               for t in away)  # fmt: skip


TUNE_SPEC = """\
name = "resume"
base = "pfaco"
train = [{ path = "10x10", limit = 10 }]
test = [{ path = "15x15", limit = 6 }]
budget = "10-5"
trials = 10
seed = 3
params = ["adpi.gain", "evaporation.rho", "random-proportional.beta"]
[roles]
heuristic = ["goal-heuristic", "edge-heuristic"]
"""


def _trials(store):
    return [(t.number, t.state, t.params, t.intermediate_values, t.value)
            for t in load_study(store).trials]  # fmt: skip


@pytest.mark.parametrize("workers", ["1", "2"])  # 2: batches of two trials racing at once
def test_a_tune_killed_with_sigkill_resumes_to_the_same_trials(tmp_path, workers):
    (tmp_path / "spec.toml").write_text(TUNE_SPEC)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    cmd = [sys.executable, "-m", "acokit", "tune", "spec.toml", "--workers", workers, "-q"]
    subprocess.run([*cmd, "--store", "whole.sqlite"], cwd=tmp_path, env=env, check=True,
                   capture_output=True)  # fmt: skip
    for attempt in range(5):  # the kill must land in the middle of a trial: the poll may miss
        store = tmp_path / f"killed{attempt}.sqlite"  # every window (a busy machine), so retry
        proc = subprocess.Popen([*cmd, "--store", store.name], cwd=tmp_path, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline and not _mid_trial(store):
            time.sleep(0.02)
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        killed = load_study(store)
        if any(t.state == optuna.trial.TrialState.RUNNING for t in killed.trials):
            break
    else:
        pytest.fail("in 5 tries, no SIGKILL landed in the middle of a trial")
    subprocess.run([*cmd, "--store", store.name], cwd=tmp_path, env=env, check=True,
                   capture_output=True)  # fmt: skip
    assert _trials(store) == _trials(tmp_path / "whole.sqlite")
    assert len(_trials(tmp_path / "whole.sqlite")) == 10


def _mid_trial(store: Path) -> bool:
    """At least 3 trials finished and one running that has reported a run."""
    if not store.exists():
        return False
    try:
        with sqlite3.connect(store) as db:
            done = db.execute("SELECT count(*) FROM trials WHERE state IN ('COMPLETE', 'PRUNED')"
                              ).fetchone()[0]  # fmt: skip
            mid = db.execute("SELECT count(*) FROM trials t JOIN trial_intermediate_values v "
                             "ON t.trial_id = v.trial_id WHERE t.state = 'RUNNING'").fetchone()[0]  # fmt: skip
    except sqlite3.Error:
        return False
    return done >= 3 and mid >= 1


def test_a_batch_stopped_with_one_trial_pruned_resumes_alone(tmp_path, monkeypatch):
    """Stopped right after one trial of a batch of two was pruned, while the other still
    runs: the resumed tune finishes that one alone before it asks for new trials, as the
    uninterrupted tune did."""
    spec = spec_of(roles={"heuristic": ["goal-heuristic", "edge-heuristic"]}, trials=16,
                   params=["adpi.gain", "random-proportional.beta"], budget="10-5", seed=5)  # fmt: skip
    whole = tune(spec, tmp_path / "whole.sqlite", workers=2).study
    states = optuna.trial.TrialState
    real_tell = optuna.study.Study.tell
    stopped = []

    def tell(self, trial, *args, state=None, **kwargs):
        told = real_tell(self, trial, *args, state=state, **kwargs)
        running = self.get_trials(deepcopy=False, states=(states.RUNNING,))
        if state == states.PRUNED and running and not stopped:
            stopped.append(trial.number)
            raise KeyboardInterrupt  # as Ctrl-C or a kill would, mid-batch
        return told

    monkeypatch.setattr(optuna.study.Study, "tell", tell)
    with pytest.raises(KeyboardInterrupt):
        tune(spec, tmp_path / "cut.sqlite", workers=2)
    monkeypatch.setattr(optuna.study.Study, "tell", real_tell)
    assert stopped, "no trial was pruned beside a running one: the test saw nothing"
    resumed = tune(spec, tmp_path / "cut.sqlite", workers=2).study
    key = lambda s: [(t.number, t.state, t.params, t.intermediate_values) for t in s.trials]  # noqa: E731
    assert key(resumed) == key(whole)


def test_trials_are_the_same_on_a_process_pool_and_on_a_dask_cluster(tmp_path):
    spec = spec_of(roles={"heuristic": ["goal-heuristic", "edge-heuristic"]},
                   params=["adpi.gain"], trials=6, budget="10-5")  # fmt: skip
    pool = tune(spec, tmp_path / "pool.sqlite", workers=2).study
    dask = tune(spec, tmp_path / "dask.sqlite", local_dask=2).study
    key = lambda s: [(t.number, t.state, t.params, t.intermediate_values) for t in s.trials]  # noqa: E731
    assert key(pool) == key(dask) and len(pool.trials) == 6


def test_outputs_best_toml_table_and_dashboard(tmp_path, monkeypatch, capsys):
    (tmp_path / "spec.toml").write_text(TUNE_SPEC.replace("trials = 10", "trials = 4"))
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(monkeypatch, capsys, "tune", "spec.toml", "--workers", "1", "-q")
    assert code == 0, err
    assert out.startswith("Tune 'resume': 4 trials (") and "| trial | mean gap |" in out
    assert "Test set: 6 instances, budget 10-5" in out and "| resume-best | 100% |" in out
    # the best configuration runs from the CLI
    Path("line.map").write_text("type octile\nheight 1\nwidth 3\nmap\n...\n")
    code, solved, err = run_cli(monkeypatch, capsys, "solve", "line.map", "--start", "0,0",
                                "--goal", "2,0", "--variant", "resume-best.toml")  # fmt: skip
    assert code == 0 and "resume-best" in solved, (solved, err)
    code, table, _ = run_cli(monkeypatch, capsys, "tune", "table", "resume.sqlite")
    assert code == 0 and table == out
    # optuna-dashboard's own WSGI app lists the study and its trials
    import json
    from wsgiref.util import setup_testing_defaults

    import optuna_dashboard

    app = optuna_dashboard.wsgi(f"sqlite:///{tmp_path / 'resume.sqlite'}")

    def get(path):
        env = {"PATH_INFO": path, "REQUEST_METHOD": "GET"}
        setup_testing_defaults(env)
        status = []
        body = b"".join(app(env, lambda s, h, *a: status.append(s)))
        return status[0], json.loads(body)

    status, studies = get("/api/studies")
    assert status.startswith("200") and [s["study_name"] for s in studies["study_summaries"]] == [
        "resume"
    ]
    status, detail = get(f"/api/studies/{studies['study_summaries'][0]['study_id']}")
    assert status.startswith("200") and len(detail["trials"]) == 4


def test_a_budget_in_seconds_runs_each_configuration_for_that_long(tmp_path):
    spec = spec_of(budget={"ants": 5, "seconds": 0.2}, trials=1, train=[{"path": "10x10", "limit": 3}],
                   first_test=2)  # fmt: skip
    t0 = time.perf_counter()
    result = tune(spec, tmp_path / "s.sqlite", workers=1)
    assert time.perf_counter() - t0 < 10
    (trial,) = result.study.trials
    assert len(trial.intermediate_values) == 3 and trial.value == 0.0  # 0.2 s solves a 10x10


def test_a_tsp_tune_runs_on_tsplib_files(tmp_path):
    spec = TuneSpec.from_mapping({
        "base": "mmas-2opt", "train": [str(TSP / "eil51.tsp"), str(TSP / "berlin52.tsp")],
        "test": [str(TSP / "st70.tsp")], "budget": "10-5", "trials": 3, "first_test": 2,
        "params": ["mmas-bounds.p_best", "two-opt.neighbours"]})  # fmt: skip
    result = tune(spec, tmp_path / "tsp.sqlite", workers=1)
    assert result.best.names() == acokit.catalogue().get_variant("mmas-2opt").names()
    assert result.test is not None and set(result.test["config"]) == {"tune-best", "mmas-2opt"}
    gaps = result.test["mean_gap_pct"]
    assert (gaps >= 0).all()  # never shorter than the published optimum


# ----------------------------------------------------------------------- ablation


def test_an_ablation_path_reaches_the_target_one_change_at_a_time():
    reg = catalogue()
    a = reg.get_variant("pfaco")
    b = a.with_plugin("goal-heuristic").with_plugin("shortcut").with_params({"adpi.gain": 3.0})
    instances = load_instances([{"path": "10x10", "limit": 6}], "d")
    path = ablation_path(a, b, instances, acokit.experiments.Budget(10, 5), workers=1)
    assert [s.tried for s in path] == [1, 3, 2, 1]
    assert sorted(s.change for s in path[1:]) == [
        "+ shortcut",
        "adpi.gain: 2 -> 3",
        "heuristic: edge-heuristic -> goal-heuristic",
    ]
    assert sorted(map(str, path[-1].variant.plugins)) == sorted(map(str, b.plugins))
    # the last step's costs are B's own, run through acokit.solve with the same seeds
    from acokit.experiments.spec import run_seed

    for inst, cost in zip(instances, path[-1].costs, strict=True):
        r = acokit.solve(inst.grid, inst.start, inst.goal, variant=b, ants=10, iterations=5,
                         seed=run_seed(0, "ablation", inst.id, 0))  # fmt: skip
        assert cost == pytest.approx(r.length / inst.optimum - 1, abs=1e-7)


def test_a_rate_several_plugins_read_changes_in_all_at_once():
    reg = catalogue()
    a = reg.get_variant("mmas-2opt")
    b = a.with_params({"rho": 0.5, "two-opt.neighbours": 10})
    labels = sorted(c.label for c in differences(a, b, reg))
    assert labels == ["rho of length-estimate-init, evaporation, mmas-bounds: 0.2 -> 0.5",
                      "two-opt.neighbours: 20 -> 10"]  # fmt: skip


def test_roles_one_plugin_fills_together_change_as_one():
    reg = catalogue()
    labels = [c.label for c in differences(reg.get_variant("acs"), reg.get_variant("as"), reg)]
    assert any(label.startswith("evaporation+deposit_selection: acs-global-update -> ")
               for label in labels), labels  # fmt: skip


def test_ablate_cli_prints_the_path_and_draws_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("b.toml").write_text('base = "pfaco"\nparams = { "adpi.gain" = 3.0 }\n')
    code, out, err = run_cli(monkeypatch, capsys, "ablate", "--from", "pfaco", "--to", "b.toml",
                             "--dataset", "10x10", "--limit", "6", "--budget", "10-5",
                             "--workers", "1", "--plot", "path.png", "-q")  # fmt: skip
    assert code == 0, err
    assert "| 1 | adpi.gain: 2 -> 3 |" in out and Path("path.png").stat().st_size > 5000
    code, _, err = run_cli(monkeypatch, capsys, "ablate", "--from", "pfaco")
    assert code == 2 and "needs both --from and --to" in err
