"""Claims and verdicts (confirmed, refuted, not significant, not testable here), computed from
stores planted through the store's own API: one value set flipped flips the verdict, A/A
stores give "not significant"; the paper's claims ride on the Table I and II presets, a spec's
[[claims]] on any experiment."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from cli_runner import run_cli

from acokit.errors import ConfigError
from acokit.experiments import (
    Claim,
    ExperimentSpec,
    claims_frame,
    render_claims,
    results_table,
    run_seed,
    table1,
    table2,
    verdict,
)
from acokit.experiments.claims import (
    CONFIRMED,
    NOT_SIGNIFICANT,
    NOT_TESTABLE,
    REFUTED,
    STATUSES,
    parse_claims,
)
from acokit.experiments.presets import TABLE1_CLAIMS, TABLE2_CLAIMS
from acokit.experiments.store import RUN_COLUMNS, Store

N = 60  # instances: above 50, scipy's Wilcoxon is its fast normal approximation


def _row(task, variant, budget, instance, rep, length, *, dataset="d", success=True,
         time_s=0.01, turns=2, seed=None, optimum=None) -> dict:  # fmt: skip
    optimum = 10.0 + instance if optimum is None else optimum
    ants, iters = (int(x) for x in budget.split("-"))
    return {
        "task": task, "variant": variant, "dataset": dataset,
        "instance": f"{dataset}:m:{instance:03d}", "map": "m", "start_x": 0, "start_y": 0,
        "goal_x": 1, "goal_y": 1, "budget": budget, "ants": ants, "iterations": iters,
        "repetition": rep, "seed": seed if seed is not None else task, "success": success,
        "length": length if success else math.inf, "turns": turns, "time_s": time_s,
        "optimum": optimum, "gap": length / optimum - 1 if success else None,
        "convergence_iteration": 1, "iterations_run": iters, "timed_out": False, "reason": "",
        "path": [[0, 0]], "history_best": [length] * iters, "cpu_s": time_s,
        "evaluations": ants * iters, "ant_steps": 10 * ants * iters,
        "history_cpu_s": [time_s] * iters,
        "history_evaluations": [ants * (k + 1) for k in range(iters)],
    }  # fmt: skip


def plant(path, lengths: dict, *, budgets=None, reps: int = 1, claims=(), crn=False,
          success=None, times=None, dataset="d") -> str:  # fmt: skip
    """A store whose runs have exactly the given lengths: ``lengths[variant]`` is an
    (instances x repetitions) array; written through Store.open / add_all as a sweep would."""
    rows = []
    for v, a in lengths.items():
        a = np.asarray(a, float).reshape(len(a), -1)
        budget = (budgets or {}).get(v, "30-20")
        for i in range(a.shape[0]):
            for r in range(a.shape[1]):
                ok = True if success is None else bool(success[v][i, r])
                t = 0.01 if times is None else float(times[v][i, r])
                seed = run_seed(1, v, f"{dataset}:m:{i:03d}", r, crn)
                rows.append(_row(len(rows), v, budget, i, r, float(a[i, r]), success=ok,
                                 time_s=t, seed=seed, dataset=dataset))  # fmt: skip
    assert set(rows[0]) == set(RUN_COLUMNS)  # a whole row, as execute() makes it
    spec = {"name": "planted", "claims": [c.to_dict() if isinstance(c, Claim) else c
                                          for c in claims]}  # fmt: skip
    with Store.open(path, "planted", "0", json.dumps(spec)) as store:
        n = max(len(np.asarray(a)) for a in lengths.values())
        store.add_references([{"dataset": dataset, "instance": f"{dataset}:m:{i:03d}",
                               "map": "m", "optimum": 10.0 + i, "turns": 3, "time_s": 1e-4}
                              for i in range(n)])  # fmt: skip
        store.add_all(rows)
    return str(path)


def _base(n: int = N, reps: int = 1) -> np.ndarray:
    """Optimum plus the instances' own spread, far larger than the algorithms' differences."""
    return (10.0 + np.arange(n))[:, None] + np.random.default_rng(n).uniform(0, 1, (n, reps))


# ----------------------------------------------------------------------------- beats / best


def test_a_planted_win_is_confirmed_and_one_flipped_value_set_refutes_it(tmp_path):
    RNG = np.random.default_rng(2026)  # each test its own stream
    base = _base()
    claim = Claim("A-30-20", "beats", against=("B-30-20",))
    good = plant(tmp_path / "good.sqlite", {"A": base, "B": base + 0.5})
    v = verdict(good, claim)
    assert v.status == CONFIRMED and v.p < 1e-6 and v.effect == 1.0 and v.n == N
    assert "Wilcoxon signed-rank, paired by instance" in v.test
    flipped = plant(tmp_path / "flip.sqlite", {"A": base + 0.5, "B": base})
    v = verdict(flipped, claim)
    assert v.status == REFUTED and v.effect == 0.0 and "B-30-20 is significantly better" in v.why
    aa = plant(
        tmp_path / "aa.sqlite",
        {"A": base + RNG.normal(0, 0.3, base.shape), "B": base + RNG.normal(0, 0.3, base.shape)},
    )
    v = verdict(aa, claim)
    assert v.status == NOT_SIGNIFICANT and v.p > 0.05 and 0.3 < v.effect < 0.7


def test_best_is_against_every_other_configuration_with_holm_over_the_claim(tmp_path):
    RNG = np.random.default_rng(2026)  # each test its own stream
    base = _base()
    lengths = {"A": base, "B": base + 0.5, "C": base + 0.6}
    claim = Claim("A-30-20", "best")
    v = verdict(plant(tmp_path / "s.sqlite", lengths), claim)
    assert v.status == CONFIRMED and "significant in all 2 comparisons" in v.why
    assert list(v.comparisons["other"]) == ["B-30-20", "C-30-20"]
    assert "(Holm over 2)" in v.test
    close = {**lengths, "C": base + RNG.normal(0, 0.3, base.shape)}  # c as good as a
    v = verdict(plant(tmp_path / "c.sqlite", close), claim)
    assert v.status == NOT_SIGNIFICANT and "against C-30-20 on d" in v.why
    assert "significantly better in the other 1" in v.why
    beaten = {**lengths, "C": base - 0.4}
    v = verdict(plant(tmp_path / "x.sqlite", beaten), claim)
    assert v.status == REFUTED and "C-30-20 is significantly better on d" in v.why


def test_a_failed_run_counts_as_longer_than_any_path(tmp_path):
    base = _base()
    fail = np.ones_like(base, bool)
    fail[::2] = False  # b fails on every other instance, a never
    v = verdict(plant(tmp_path / "f.sqlite", {"A": base + 0.2, "B": base},
                      success={"A": np.ones_like(base, bool), "B": fail}),
                Claim("A-30-20", "beats", against=("B-30-20",)))  # fmt: skip
    assert v.status == NOT_SIGNIFICANT or v.status == CONFIRMED
    assert v.comparisons.iloc[0]["effect"] == pytest.approx(0.5)  # wins half, loses half


def test_aa_stores_are_not_significant_at_about_alpha():
    """Many A/A stores (as runs frames, the same code path): verdicts other than 'not
    significant' stay near the 5% a test at alpha 0.05 allows."""
    wrong = 0
    for k in range(80):
        rng = np.random.default_rng(k)
        base = (10.0 + np.arange(30))[:, None] + rng.uniform(0, 1, (30, 1))
        frame = pd.DataFrame(
            [
                _row(i, v, "30-20", i % 30, 0, float(x + rng.normal(0, 0.3)))
                for v in ("a", "b")
                for i, x in enumerate(base[:, 0])
            ]
        )
        wrong += verdict(frame, Claim("a-30-20", "beats", against=("b-30-20",))).status != \
            NOT_SIGNIFICANT  # fmt: skip
    assert wrong <= 10  # 5% of 80 is 4; a binomial 99.9% bound about 11


def _frame(lengths: dict, budgets: dict | None = None) -> pd.DataFrame:
    """A runs frame (the path verdict() takes for a DataFrame) of (instances x reps) arrays."""
    rows = []
    for (v, budget), a in ((k if isinstance(k, tuple) else (k, "30-20"), a)
                           for k, a in lengths.items()):  # fmt: skip
        for i in range(a.shape[0]):
            for r in range(a.shape[1]):
                rows.append(_row(len(rows), v, budget, i, r, float(a[i, r])))
    return pd.DataFrame(rows)


def test_the_other_tests_keep_aa_comparisons_at_alpha():
    """A/A nulls for the tests besides the paired Wilcoxon: Mann-Whitney on one instance,
    Brown-Forsythe on its spread, the per-instance PathImprove; each rejects about 5%."""
    wrong = {"one instance": 0, "spread": 0, "PathImprove": 0}
    for k in range(60):
        rng = np.random.default_rng(100 + k)
        one = {v: 17 + rng.normal(0, 0.5, (1, 10)) for v in ("a", "b")}
        for what, claim in (
            ("one instance", Claim("a-30-20", "best")),
            ("spread", Claim("a-30-20", "lowest-sd", measure="Std.")),
        ):
            wrong[what] += verdict(_frame(one), claim).status != NOT_SIGNIFICANT
        base = (10.0 + np.arange(30))[:, None]
        runs = _frame({(v, b): base + rng.normal(0, 0.4, (30, 1)) - (b == "30-20") * 0.3
                       for v in ("a", "b") for b in ("15-10", "30-20")})  # fmt: skip
        claim = Claim("a", "best", measure="PathImprove(%)")
        wrong["PathImprove"] += verdict(runs, claim).status != NOT_SIGNIFICANT
    assert all(n <= 8 for n in wrong.values()), wrong  # 5% of 60 is 3


def test_against_astar_pairs_each_instance_with_its_optimum(tmp_path):
    base = (10.0 + np.arange(N))[:, None]
    store = plant(tmp_path / "s.sqlite", {"A": base + 0.0, "B": base + 1.0})
    v = verdict(store, Claim("A-30-20", "beats", against=("A*",)))
    assert v.status == NOT_SIGNIFICANT and "all 60 differences zero" in v.why  # optimal = A*
    v = verdict(store, Claim("B-30-20", "beats", against=("A*",)))
    assert v.status == REFUTED and "A* is significantly better" in v.why
    v = verdict(store, Claim("A-30-20", "beats", against=("A*",), measure="Turning"))
    assert v.status == CONFIRMED  # 2 turns against A*'s 3 everywhere


# ----------------------------------------------------------------------------- not testable


def test_what_the_runs_cannot_answer_is_not_testable_with_the_reason(tmp_path):
    base = _base()
    store = plant(tmp_path / "s.sqlite", {"A": base, "B": base + 0.5})
    cases = {
        Claim("Z-30-20", "best"): "no runs of Z-30-20 on d",
        Claim("A-30-20", "best", dataset="e"): "no runs on e",
        Claim("A-30-20", "lowest-sd"): "one number per configuration",
        Claim("A-30-20", "best", untestable="a reading of a figure"): "a reading of a figure",
        Claim("A-30-20", "beats", against=("A*",), measure="Gap(%)"): "A* has no Gap(%)",
        Claim("A-30-20", "best", measure="PathImprove(%)"): "ran one budget",
    }
    for claim, why in cases.items():
        v = verdict(store, claim)
        assert v.status == NOT_TESTABLE and why in v.why, (claim, v)
    with Store.open(store, "planted", "0", "{}") as s:  # a store without CPU times
        s.conn.execute("UPDATE runs SET cpu_s = NULL")
    v = verdict(store, Claim("A-30-20", "best", measure="CPU(s)"))
    assert v.status == NOT_TESTABLE and "not recorded" in v.why


def test_too_few_instances_are_not_testable(tmp_path):
    base = _base(4)
    v = verdict(plant(tmp_path / "s.sqlite", {"A": base, "B": base + 1}),
                Claim("A-30-20", "best"))  # fmt: skip
    assert v.status == NOT_TESTABLE and "4 pairs" in v.why


# ----------------------------------------------------------------------------- spreads


def test_lowest_sd_with_repetitions_compares_the_run_to_run_spread(tmp_path):
    RNG = np.random.default_rng(2026)  # each test its own stream
    n, reps = N, 5
    base = (10.0 + np.arange(n))[:, None] * np.ones((1, reps))
    steady = base + RNG.normal(0, 0.2, (n, reps))
    shaky = base + RNG.normal(0, 1.0, (n, reps))
    claim = Claim("A-30-20", "lowest-sd", measure="SD-P")
    v = verdict(plant(tmp_path / "s.sqlite", {"A": steady, "B": shaky}), claim)
    assert v.status == CONFIRMED and v.n == n and "per-instance SDs" in v.test
    v = verdict(plant(tmp_path / "f.sqlite", {"A": shaky, "B": steady}), claim)
    assert v.status == REFUTED
    v = verdict(plant(tmp_path / "aa.sqlite", {"A": base + RNG.normal(0, 0.5, (n, reps)),
                                               "B": base + RNG.normal(0, 0.5, (n, reps))}),
                claim)  # fmt: skip
    assert v.status == NOT_SIGNIFICANT


def test_one_instance_compares_independent_repetitions(tmp_path):
    RNG = np.random.default_rng(2026)  # each test its own stream
    """Table II: 10 runs on one instance; the repetitions are independent samples."""
    reps = 10
    low = np.full((1, reps), 17.0) + RNG.normal(0, 0.3, (1, reps))
    high = low + 2.0
    v = verdict(plant(tmp_path / "s.sqlite", {"A": low, "B": high}), Claim("A-30-20", "best"))
    assert v.status == CONFIRMED and "Mann-Whitney U" in v.test and v.n == 2 * reps
    v = verdict(plant(tmp_path / "f.sqlite", {"A": high, "B": low}), Claim("A-30-20", "best"))
    assert v.status == REFUTED
    tight = np.full((1, reps), 17.0) + RNG.normal(0, 0.1, (1, reps))
    wide = np.full((1, reps), 17.0) + RNG.normal(0, 2.0, (1, reps))
    claim = Claim("A-30-20", "lowest-sd", measure="Std.")
    v = verdict(plant(tmp_path / "sd.sqlite", {"A": tight, "B": wide}), claim)
    assert v.status == CONFIRMED and v.effect_name == "SD ratio" and v.effect < 0.5
    assert "Brown-Forsythe" in v.test
    v = verdict(plant(tmp_path / "sdf.sqlite", {"A": wide, "B": tight}), claim)
    assert v.status == REFUTED


# ----------------------------------------------------------------------------- success rates


@pytest.mark.parametrize(("successes", "value", "relation", "status"), [
    (100, 94, "success-at-most", REFUTED),      # the paper's IHMACO: 94%; here every run
    (80, 94, "success-at-most", CONFIRMED),     # significantly below 94%
    (93, 94, "success-at-most", NOT_SIGNIFICANT),
    (100, 100, "success-at-least", NOT_SIGNIFICANT),  # 100% can be refuted, not confirmed
    (97, 100, "success-at-least", REFUTED),
    (100, 90, "success-at-least", CONFIRMED),
])  # fmt: skip
def test_success_claims_use_the_exact_binomial_test(tmp_path, successes, value, relation,
                                                    status):  # fmt: skip
    n = 100
    ok = np.arange(n)[:, None] < successes
    store = plant(tmp_path / "s.sqlite", {"A": _base(n), "B": _base(n)},
                  success={"A": ok, "B": np.ones((n, 1), bool)})  # fmt: skip
    v = verdict(store, Claim("A-30-20", relation, measure="SuccessRate(%)", value=value))
    assert v.status == status and v.effect == successes and v.n == n
    assert f"exact binomial vs {value}%" in v.test
    if successes == n and value == 100:
        assert "can be refuted, not confirmed" in v.why


# ----------------------------------------------------------------------------- PathImprove


def test_path_improve_is_compared_per_instance(tmp_path):
    base = _base()
    store = tmp_path / "p.sqlite"
    rows, task = [], 0
    for v, (small, large) in {"A": (base + 0.1, base), "B": (base + 1.0, base)}.items():
        for budget, a in (("15-10", small), ("30-20", large)):
            for i in range(N):
                rows.append(_row(task, v, budget, i, 0, float(a[i, 0])))
                task += 1
    with Store.open(store, "planted", "0", "{}") as s:
        s.add_all(rows)
    v = verdict(store, Claim("A", "best", measure="PathImprove(%)"))
    assert v.status == CONFIRMED  # a improves by 0.1 per instance, b by 1.0: a's is smallest
    v = verdict(store, Claim("B", "best", measure="PathImprove(%)"))
    assert v.status == REFUTED


# ----------------------------------------------------------------------------- CRN


def test_common_random_numbers_pair_on_instance_and_repetition(tmp_path):
    n, reps = 20, 4

    def lengths(crn: bool, v: str, delta: float) -> np.ndarray:
        out = np.empty((n, reps))
        for i in range(n):
            for r in range(reps):
                seed = run_seed(1, v, f"d:m:{i:03d}", r, crn)
                shared = np.random.default_rng(seed).normal(0, 1.0)  # the common stream
                own = np.random.default_rng([seed, ord(v)]).normal(0, 0.3)
                out[i, r] = 10 + i + shared + own + delta
        return out

    claim = Claim("B-30-20", "beats", against=("A-30-20",))
    p = {}
    for crn in (True, False):
        store = plant(
            tmp_path / f"{crn}.sqlite",
            {"A": lengths(crn, "A", 0.4), "B": lengths(crn, "B", 0.0)},
            crn=crn,
        )
        v = verdict(store, claim)
        p[crn] = v.p
        assert v.n == (n * reps if crn else n)
        assert ("(instance, repetition)" in v.test) == crn
    assert p[True] < 1e-6 and p[True] < p[False]


# ----------------------------------------------------------------------------- specs and presets


def test_spec_claims_are_checked_against_the_spec():
    base = {"name": "c", "variants": ["as", "pfaco"], "datasets": ["10x10"], "limit": 6,
            "budgets": ["5-3"]}  # fmt: skip
    spec = ExperimentSpec.from_mapping({**base, "claims": [
        {"who": "pfaco", "relation": "beats", "against": ["as"]},
        {"who": "PFACO-5-3", "relation": "best", "measure": "Mean", "dataset": "10x10"},
    ]})  # fmt: skip
    assert [c.measure for c in spec.claims] == ["AveragePath", "AveragePath"]
    assert spec.canonical() == ExperimentSpec.from_mapping(base).canonical()  # same hash
    assert json.loads(spec.to_json())["claims"][0]["against"] == ["as"]
    bad = [
        ({"who": "pfaco", "relation": "beats"}, "needs 'against'"),
        ({"who": "pfaco", "relation": "rules"}, "relation' must be one of"),
        ({"who": "pfaco", "relation": "best", "measure": "Speed"}, "measure' must be one of"),
        ({"who": "mmas", "relation": "best"}, "unknown configuration 'mmas'"),
        ({"who": "pfaco", "relation": "best", "dataset": "20x20"}, "unknown dataset"),
        ({"who": "pfaco", "relation": "success-at-least"}, "success rate in percent"),
        ({"who": "pfaco", "relation": "best", "colour": 1}, "unknown key 'colour'"),
    ]
    for claim, message in bad:
        with pytest.raises(ConfigError, match=message):
            ExperimentSpec.from_mapping({**base, "claims": [claim]})


def test_the_presets_carry_the_paper_s_claims_with_their_sections():
    for spec, claims in ((table1(), TABLE1_CLAIMS), (table2(), TABLE2_CLAIMS)):
        assert len(spec.claims) == len(claims) >= 5
        for claim in spec.claims:
            assert claim.quote and claim.section.startswith("IV-C")
    assert {c.relation for c in table1().claims} >= {
        "best",
        "beats",
        "fastest",
        "lowest-sd",
        "not-worse",
        "success-at-most",
    }
    assert table1(limit=3).claims == table1().claims  # the names hold with any limit
    assert table1(repetitions=3).repetitions == 3


def test_the_claims_table_in_every_format(tmp_path):
    base = _base()
    claims = [Claim("A-30-20", "beats", against=("B-30-20",), quote="A beats B | really",
                    section="II"), Claim("A-30-20", "lowest-sd")]  # fmt: skip
    store = plant(tmp_path / "s.sqlite", {"A": base, "B": base + 0.5}, claims=claims)
    table = claims_frame(store, parse_claims(claims))
    assert list(table["verdict"]) == [CONFIRMED, NOT_TESTABLE]
    assert set(table["verdict"]) <= set(STATUSES)
    md = render_claims(table, "markdown", note="a note")
    assert "| A beats B / really | II | AveragePath |" in md and md.rstrip().endswith("a note")
    assert r"\begin{tabular}" in render_claims(table, "latex")
    back = pd.read_csv(__import__("io").StringIO(render_claims(table, "csv")))
    assert list(back["verdict"]) == [CONFIRMED, NOT_TESTABLE]
    text = results_table(store)  # the store's spec carries the claims
    assert "Claims and verdicts" in text and "| confirmed |" in text
    only = results_table(store, "csv", only_claims=True)
    assert only.startswith("claim,section,measure,test,p,effect,effect_name,n,verdict,why")


def test_experiment_table_of_a_spec_prints_its_claims(tmp_path, monkeypatch, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('name = "s"\nvariants = ["as", "pfaco"]\ndatasets = ["10x10"]\nlimit = 6\n'
                    'budgets = ["5-3"]\nseed = 1\n')  # fmt: skip
    store = tmp_path / "s.sqlite"
    code, out, err = run_cli(monkeypatch, capsys, "experiment", "run", spec, "--store", store,
                             "--workers", "1", "--quiet")  # fmt: skip
    assert code == 0, err and "Claims" not in out
    spec.write_text(spec.read_text() + '\n[[claims]]\nwho = "pfaco"\nrelation = "beats"\n'
                    'against = ["as"]\nquote = "PFACO beats AS"\n')  # fmt: skip
    code, out, err = run_cli(monkeypatch, capsys, "experiment", "table", spec, "--store", store,
                             "--claims")  # fmt: skip
    assert code == 0, err
    assert "| PFACO beats AS | - | AveragePath |" in out
    assert any(f"| {s} |" in out for s in STATUSES)
    other = tmp_path / "o.toml"
    other.write_text(spec.read_text().replace("limit = 6", "limit = 5"))
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", other, "--store", store)
    assert code == 2 and "another experiment spec" in err


def test_reproduce_prints_the_claims_table(tmp_path, monkeypatch, capsys):
    store = tmp_path / "t2.sqlite"
    code, out, err = run_cli(monkeypatch, capsys, "reproduce", "table2", "--repetitions", "6",
                             "--store", store, "--workers", "1", "--quiet")  # fmt: skip
    assert code == 0, err
    claims = out[out.index("Claims and verdicts") :]
    assert claims.count("| IV-C") == len(TABLE2_CLAIMS)
    assert "| not testable here | a reading of Fig. 2" in claims
    assert "Mann-Whitney U over the runs of one instance" in claims
    assert "reconstruction of its datasets" in claims
    assert results_table(store).endswith(out[out.index("Claims and verdicts") :])


def test_the_reference_row_is_a_star_on_a_grid_optimum_on_the_tsp_and_claims_name_it_either_way():
    from acokit.experiments import summarize

    grid = _frame({"a": (11.0 + np.arange(N))[:, None]})  # every run 1 above its optimum 10 + i
    tsp = grid.assign(start_x=-1, start_y=-1, goal_x=-1, goal_y=-1)  # tours: no start or goal
    reference = pd.DataFrame(
        {
            "dataset": "d",
            "instance": grid["instance"],
            "map": "m",
            "optimum": 10.0 + np.arange(N),
            "turns": 3,
            "time_s": 0.01,
        }
    )
    assert summarize(grid, reference)["config"].tolist() == ["A*", "a-30-20"]
    assert summarize(tsp, reference)["config"].tolist() == ["optimum", "a-30-20"]
    for runs, label in ((grid, "A*"), (tsp, "optimum")):
        for named in ("A*", "optimum"):
            v = verdict(runs, Claim("a-30-20", "beats", against=(named,)), reference)
            assert v.status == REFUTED and f"{label} is significantly better" in v.why
            assert v.comparisons["other"].tolist() == [label]
