"""Run a tune: optuna proposes configurations, acokit races them over the training instances.

Each configuration (an optuna trial) runs on the training instances one at a time, in one
fixed random order, with the same run seed on an instance for every configuration (common
random numbers, as irace does). Two racing rules (the spec's `racing`):

- `f-race` (irace's, `acokit.tune.frace`): configurations race in groups of `race_size`, the
  elites of the last race (its best survivors, at most 2 + log2 of the space's dimensions)
  and newcomers from optuna. After each instance from `first_test` on (every `each_test`),
  Friedman's test over the survivors and Conover's post-hoc comparison with the best-ranked
  eliminate those significantly worse; the elites bring their costs along and cannot be
  eliminated before the newcomers have run on all of their instances. Eliminated newcomers
  are told pruned, surviving ones complete with their mean cost. Which configurations race
  together is fixed by the spec alone, so the trials do not depend on the workers.
- `wilcoxon` (the rule of optuna's `WilcoxonPruner`): each configuration reports its cost
  after each instance, and `RacingPruner` stops it as soon as a Wilcoxon signed-rank test over
  the instances seen so far says it is worse than the incumbent (the best completed trial).
  A configuration that runs on every instance completes with its mean cost. Trials are raced
  in batches of as many as there are workers; within a batch the results are taken in each
  trial's instance order and completed trials are told to optuna only when the batch ends.

The sampler is seeded by trial number, so the trials, pruned or not, depend on the spec (and,
with `wilcoxon`, the batch size) alone: not on which worker finishes first, nor on a kill -9
and a resume. A killed Wilcoxon batch's trials are continued, from the instance each had
reached, as a batch of their own; a killed race is replayed from the costs in the store (the
race's members are a study attribute), running only what is missing.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs
import numpy as np
import optuna
from scipy import stats

from acokit.errors import AcokitError, ConfigError
from acokit.experiments.datasets import Instance
from acokit.experiments.liveness import Heartbeat, alive, owner
from acokit.experiments.runner import executor
from acokit.experiments.spec import run_seed
from acokit.experiments.store import _connect_read_only, _tables
from acokit.hooks import assemble
from acokit.outputs import is_sqlite
from acokit.tune import frace
from acokit.tune.ablation import spec_text
from acokit.tune.instances import Run, evaluate, registry_for_runs
from acokit.tune.spec import TuneSpec
from acokit.variant import Variant

ATTR = "acokit"  # prefix of the study's user attributes
MAX_FAILED_IN_A_ROW = 100


@attrs.define(eq=False)
class Racer:
    """One trial in a batch: its configuration and the costs it has reported so far."""

    trial: Any
    variant: Variant
    costs: list[float]
    buffer: dict[int, float] = attrs.field(factory=dict)
    submitted: int = attrs.field(default=0)
    alive: bool = attrs.field(default=True)


def storage_url(store: str | Path) -> str:
    """The SQLAlchemy URL of the SQLite file `store`, which names exactly that file: built by
    SQLAlchemy (so ``?``, ``#`` and ``%41`` in the name are quoted, not read as a query or an
    escape), braces doubled (optuna fills ``{SCHEMA_VERSION}`` templates in a URL)."""
    import sqlalchemy

    url = sqlalchemy.engine.URL.create("sqlite", database=str(Path(store).resolve()))
    return url.render_as_string(hide_password=False).replace("{", "{{").replace("}", "}}")


def storage(store: str | Path):
    """optuna's RDB storage on the SQLite file `store`, in WAL mode with `synchronous=NORMAL`:
    a commit then waits for no disk sync (a race commits after every run), and what was
    committed survives a killed process (only a power cut may lose the last commits)."""
    import sqlalchemy

    rdb = optuna.storages.RDBStorage(storage_url(store))

    def pragmas(connection: Any, _: Any) -> None:
        cursor = connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    sqlalchemy.event.listen(rdb.engine, "connect", pragmas)
    rdb.engine.dispose()  # the connections opened so far, without the pragmas
    return rdb


def read_only_storage(store: str | Path):
    """optuna's storage on the SQLite file `store`, read-only (SQLite's ``mode=ro``): reading a
    tune changes no byte of its store and makes no file beside it."""
    path = Path(store)
    return optuna.storages.RDBStorage("sqlite://", skip_table_creation=True,
                                      engine_kwargs={"creator": lambda: _connect_read_only(path)})  # fmt: skip


#: optuna's tables that make an SQLite file a tune store.
_OPTUNA_TABLES = ("studies", "trials", "version_info")


def tune_file(store: str | Path) -> bool:
    """Whether `store` holds optuna's tables, found without writing: False for no file yet or
    an SQLite file without tables (what a tune killed while creating its store leaves).

    Raises:
        ConfigError: `store` is not a regular file, is empty, is not SQLite, or is an SQLite
            database (an experiment store, a foreign one) without optuna's tables.
    """
    path = Path(store)
    if not os.path.lexists(path):
        return False
    if not path.is_file():
        raise ConfigError(f"tune store {store} is not a regular file")
    if path.stat().st_size == 0:
        raise ConfigError(f"tune store {store} is empty (0 bytes), not a tune store; remove it "
                          "or choose another --store")  # fmt: skip
    if not is_sqlite(path):
        raise ConfigError(f"tune store {store} is not an SQLite file (not a tune store)")
    try:
        with contextlib.closing(_connect_read_only(path)) as conn:
            tables = _tables(conn, path)
    except AcokitError as exc:
        raise ConfigError(f"tune store {store} cannot be read: {exc}") from None
    if not tables:
        return False
    if "runs" in tables and "meta" in tables:
        raise ConfigError(f"tune store {store} is an acokit experiment store, not a tune store; "
                          "choose another --store")  # fmt: skip
    if not all(t in tables for t in _OPTUNA_TABLES):
        raise ConfigError(f"tune store {store} is an SQLite database but not a tune store "
                          f"(tables: {', '.join(sorted(tables)[:8])}); choose another --store")  # fmt: skip
    return True


def study_names(store: str | Path) -> list[str]:
    """The names of the studies in the tune store `store`, read without writing."""
    if not tune_file(store):
        return []
    storage = read_only_storage(store)
    try:
        return optuna.get_all_study_names(storage)
    except Exception as exc:  # sqlalchemy's and optuna's errors: a damaged or newer store
        raise ConfigError(f"tune store {store} cannot be read: {exc.__class__.__name__}: "
                          f"{str(exc).splitlines()[0] if str(exc) else ''}") from None  # fmt: skip
    finally:
        storage.engine.dispose()


def _stored_attrs(spec: TuneSpec, store: str | Path) -> dict[str, Any]:
    """The acokit attributes of the spec's study in `store`, read without writing ({} for a
    new store or study). Refuses a file that is not a tune store, a store of another study
    or spec, and one that a live process is tuning."""
    names = study_names(store)
    if not names:
        return {}
    if names != [spec.name]:
        raise ConfigError(f"tune store {store} holds study {', '.join(map(repr, names))}, not "
                          f"'{spec.name}'; use another --store")  # fmt: skip
    storage = read_only_storage(store)
    try:
        study = optuna.load_study(study_name=spec.name, storage=storage)
        attrs_, trials = study.user_attrs, len(study.get_trials(deepcopy=False))
    finally:
        storage.engine.dispose()
    if f"{ATTR}.digest" not in attrs_:
        if trials:  # an optuna study of someone else's, not one cut before its attributes
            raise ConfigError(f"tune store {store} holds study '{spec.name}' that acokit tune "
                              "did not make; use another --store")  # fmt: skip
        return {}
    if attrs_.get(f"{ATTR}.racing", "wilcoxon") != spec.racing:  # stores before F-race: wilcoxon
        raise ConfigError(f"tune store {store} was tuned with racing = "
                          f"\"{attrs_.get(f'{ATTR}.racing', 'wilcoxon')}\", the spec races with "
                          f"\"{spec.racing}\"; set its racing key to resume, or use another "
                          "--store")  # fmt: skip
    if attrs_[f"{ATTR}.digest"] != spec.digest():
        raise ConfigError(f"tune store {store} holds study '{spec.name}' of another spec; use "
                          "another --store, or give the spec another name")  # fmt: skip
    holder = attrs_.get(f"{ATTR}.owner")
    if holder and holder != owner() and alive(holder, attrs_.get(BEAT)):
        raise ConfigError(f"tune store {store} is being tuned by another process ({holder})")
    return attrs_


#: The study attribute a tuning process refreshes (`acokit.experiments.liveness.Heartbeat`).
BEAT = f"{ATTR}.beat"
#: Seconds a tune waits for another one that is opening the same folder's stores.
OPENING_S = 60.0


@contextlib.contextmanager
def _opening(store: str | Path) -> Iterator[None]:
    """One tune at a time checks, creates and takes a store in its folder: an flock on the
    folder, which the kernel drops if the process dies. (Not on the store itself: closing a
    descriptor of the store would drop SQLite's own locks on it.) Two tunes started together
    on a new store: the second finds the first's, and is told it is busy."""
    try:
        import fcntl
    except ImportError:  # no flock here: no lock (a race remains possible)
        yield
        return
    try:
        fd = os.open(Path(store).resolve().parent, os.O_RDONLY)
    except OSError:  # no such folder: creating the store will say so
        yield
        return
    try:
        deadline = time.monotonic() + OPENING_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise ConfigError(f"tune store {store}: another tune has been opening a store "
                                      f"in its folder for {OPENING_S:g} s; try again") from None  # fmt: skip
                time.sleep(0.05)
            except OSError:  # a file system without flock: no lock
                break
        yield
    finally:
        os.close(fd)


def open_study(spec: TuneSpec, store: str | Path):
    """The spec's study in `store`, created or resumed, and held by this process; refuses,
    before writing a byte, a file that is not this spec's tune store (or a new file), and a
    store another live process is tuning."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    pruner = (RacingPruner(spec.p_threshold, spec.first_test) if spec.racing == "wilcoxon"
              else optuna.pruners.NopPruner())  # fmt: skip
    with _opening(store):
        stored = _stored_attrs(spec, store)
        try:
            study = optuna.create_study(storage=storage(store), study_name=spec.name,
                                        direction="minimize", pruner=pruner, load_if_exists=True)  # fmt: skip
        except Exception as exc:  # sqlalchemy's errors: a store that cannot be written
            raise ConfigError(f"tune store {store} cannot be opened: {exc.__class__.__name__}: "
                              f"{str(exc).splitlines()[0]}") from None  # fmt: skip
        if not stored:
            study.set_user_attr(f"{ATTR}.digest", spec.digest())
            study.set_user_attr(f"{ATTR}.spec", spec.data)
            study.set_user_attr(f"{ATTR}.order", [f"{i.id}#{rep}" for i, rep in race_order(spec)])
            study.set_user_attr(f"{ATTR}.racing", spec.racing)
        study.set_user_attr(BEAT, time.time())
        study.set_user_attr(f"{ATTR}.owner", owner())
    return study


class RacingPruner(optuna.pruners.BasePruner):
    """optuna's `WilcoxonPruner` rule (prune when a one-sided Wilcoxon signed-rank test over
    the steps both have says the trial is worse than the best completed one, unless its mean
    so far is no worse), with the normal approximation's p-value where the differences hold
    ties or zeros. There scipy's default, an exact permutation test, costs tenths of a second
    a call, and racing calls it after every instance of every trial.

    Args:
        p_threshold: the test's level: a trial is pruned below it.
        n_startup_steps: the least number of shared steps (instances) before a test.
    """

    def __init__(self, p_threshold: float, n_startup_steps: int) -> None:
        self.p_threshold, self.n_startup_steps = p_threshold, n_startup_steps

    def prune(self, study: Any, trial: Any) -> bool:
        try:
            best = study.best_trial
        except ValueError:  # no completed trial yet
            return False
        return wilcoxon_prunes(trial.intermediate_values, best.intermediate_values,
                               self.p_threshold, self.n_startup_steps)  # fmt: skip


def wilcoxon_prunes(mine: Mapping[int, float], theirs: Mapping[int, float], p_threshold: float,
                    n_startup_steps: int) -> bool:  # fmt: skip
    """`RacingPruner`'s decision on a trial's costs by step (`mine`) against the incumbent's
    (`theirs`); benchmarks/racing_aa.py simulates the rule through this."""
    steps = sorted(set(mine) & set(theirs))
    if len(steps) < max(2, n_startup_steps):
        return False
    d = np.array([mine[s] - theirs[s] for s in steps])
    if not np.isfinite(d).all():
        return False
    if np.mean(list(theirs.values())) >= np.mean(list(mine.values())):
        return False  # the trial's mean so far is no worse than the best's: keep racing
    exact = len(d) <= 50 and np.all(d != 0) and len(np.unique(np.abs(d))) == len(d)
    p = stats.wilcoxon(d, alternative="greater", zero_method="zsplit",
                       method="exact" if exact else "approx").pvalue  # fmt: skip
    return bool(p < p_threshold)


def race_order(spec: TuneSpec) -> list[tuple[Instance, int]]:
    """The (training instance, repetition) pairs in the one random order every configuration
    meets them (a repetition is the same instance with another run seed)."""
    pairs = [(inst, rep) for rep in range(spec.train_repetitions) for inst in spec.train]
    perm = np.random.default_rng(spec.seed).permutation(len(pairs))
    return [pairs[i] for i in perm]


def run_tune(spec: TuneSpec, store: str | Path, workers: int | None = None,
             scheduler: str | None = None, local_dask: int | None = None, client: Any = None,
             progress: bool = False) -> Any:  # fmt: skip
    """Tune (or resume) `spec` into the optuna SQLite file `store`; returns the study."""
    study = open_study(spec, store)
    beat = Heartbeat(lambda: study.set_user_attr(BEAT, time.time()))
    order = race_order(spec)
    t0 = time.perf_counter()
    spent = float(study.user_attrs.get(f"{ATTR}.elapsed_s", 0.0))
    elapsed = lambda: spent + time.perf_counter() - t0  # noqa: E731
    bar = _Bar(spec.trials) if progress else None
    try:
        with executor(workers, scheduler, local_dask, client, None, evaluate) as ex:
            if spec.racing == "f-race":
                _frace_tune(study, spec, order, ex, elapsed, bar)
            else:
                _wilcoxon_tune(study, spec, order, ex, elapsed, bar)
    finally:
        beat.stop()
        study.set_user_attr(f"{ATTR}.elapsed_s", elapsed())
        study.set_user_attr(f"{ATTR}.owner", "")
        if bar is not None:
            bar.stop()
    return _finished(study)


def _finished(study: Any) -> Any:
    if not study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        raise AcokitError("tune: no configuration completed; raise the tuning budget")
    return study


def _wilcoxon_tune(study: Any, spec: TuneSpec, order: list, ex: Any, elapsed: Any,
                   bar: Any) -> None:  # fmt: skip
    batch = _adopt(study, spec)  # a killed tune's batch finishes alone, as it would have
    while True:
        batch = batch or _new_racers(study, spec, max(1, ex.capacity // 2), elapsed)
        if not batch:
            break
        _race(study, spec, order, batch, ex)
        batch = []
        study.set_user_attr(f"{ATTR}.elapsed_s", elapsed())
        if bar is not None:
            bar.update(study)


def _new_racers(study: Any, spec: TuneSpec, n: int, elapsed: Any) -> list[Racer]:
    """Up to `n` new trials while the tuning budget lasts; proposals that cannot be assembled
    are told failed and replaced."""
    out: list[Racer] = []
    failed = 0
    while len(out) < n and _budget_left(study, spec, elapsed()):
        racer = _ask(study, spec)
        if racer is not None:
            out.append(racer)
            failed = 0
        elif (failed := failed + 1) >= MAX_FAILED_IN_A_ROW:
            raise ConfigError(f"tune: {failed} proposed configurations in a row cannot be "
                              "assembled; narrow the roles")  # fmt: skip
    return out


def runs_done(study: Any) -> int:
    return sum(len(t.intermediate_values) for t in study.trials)


def _budget_left(study: Any, spec: TuneSpec, elapsed: float) -> bool:
    if spec.trials is not None and len(study.trials) >= spec.trials:
        return False
    if spec.runs is not None and runs_done(study) >= spec.runs:
        return False
    return spec.seconds is None or elapsed < spec.seconds


def _sampler(spec: TuneSpec, number: int):
    seed = int(np.random.SeedSequence([spec.seed, number]).generate_state(1)[0])
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed)


def _ask(study: Any, spec: TuneSpec) -> Racer | None:
    """A new trial and its configuration; None (the trial told failed) when the proposed
    composition cannot be assembled."""
    study.sampler = _sampler(spec, len(study.trials))
    trial = study.ask()
    variant = _propose(study, spec, trial)
    return None if variant is None else Racer(trial, variant, [])


def _propose(study: Any, spec: TuneSpec, trial: Any) -> Variant | None:
    """The trial's configuration, recorded on it; None (the trial told failed) when the
    proposed composition cannot be assembled."""
    variant = spec.space.suggest(trial)
    try:
        assemble(variant, spec.train[0].problem(), spec.space.registry)
    except AcokitError as exc:
        trial.set_user_attr(f"{ATTR}.reason", str(exc))
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return None
    trial.set_user_attr(f"{ATTR}.variant", [spec_text(p) for p in variant.plugins])
    return variant


def _adopt(study: Any, spec: TuneSpec) -> list[Racer]:
    """Trials a killed tune left running, to continue from the instance each had reached."""
    out = []
    for frozen in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        trial = optuna.trial.Trial(study, frozen._trial_id)
        if f"{ATTR}.variant" not in frozen.user_attrs:  # cut while being proposed: finish it
            study.sampler = _sampler(spec, frozen.number)
            variant = _propose(study, spec, trial)
            if variant is not None:
                out.append(Racer(trial, variant, []))
            continue
        costs = [frozen.intermediate_values[s] for s in sorted(frozen.intermediate_values)]
        out.append(Racer(trial, spec.space.variant(frozen.params), costs,
                         submitted=len(costs)))  # fmt: skip
    return out


def _race(study: Any, spec: TuneSpec, order: list, batch: list[Racer], ex: Any) -> None:
    """Race a batch over the instances; tell optuna each pruned trial at once and the
    completed ones, in trial order, at the end."""
    in_flight: dict[Any, tuple[Racer, int]] = {}
    while any(r.alive and len(r.costs) < len(order) for r in batch):
        for racer in _round_robin(batch, len(order)):
            if len(in_flight) >= ex.capacity:
                break
            step = racer.submitted
            racer_run = _run(spec, racer.variant, order[step], step)
            in_flight[ex.submit(racer_run)] = (racer, step)
            racer.submitted = step + 1
        for fut in ex.wait_first(list(in_flight)):
            racer, step = in_flight.pop(fut)
            if not racer.alive:
                continue
            racer.buffer[step] = fut.result()["cost"]
            while len(racer.costs) in racer.buffer:
                s = len(racer.costs)
                racer.costs.append(racer.buffer.pop(s))
                racer.trial.report(racer.costs[-1], step=s)
                if len(racer.costs) < len(order) and racer.trial.should_prune():
                    study.tell(racer.trial, state=optuna.trial.TrialState.PRUNED)
                    racer.alive = False
                    break
    for fut in in_flight:
        fut.cancel()
    for racer in sorted(batch, key=lambda r: r.trial.number):
        if racer.alive:
            study.tell(racer.trial, float(np.mean(racer.costs)))


# ----------------------------------------------------------------------------- F-race

#: Study attribute of an F-race tune: the elites (trial numbers, best first) and the newcomers
#: of the last race begun, and whether it ended. With the costs in the store, this is all a
#: killed race needs to be replayed.
FRACE = f"{ATTR}.frace"


@attrs.define(eq=False)
class Entrant:
    """A configuration in a race: its costs in race order so far, and how many of them it
    brought along (an elite's; it cannot be eliminated before the race has passed them)."""

    number: int
    variant: Variant
    costs: list[float]
    seen: int
    trial: Any = None  # the optuna trial to report to and tell; None once it is finished
    state: Any = None  # a finished newcomer's state (a race replayed after a kill)
    buffer: dict[int, float] = attrs.field(factory=dict)
    submitted: int = 0  # the next step to run
    reported: int = 0  # steps in the store


def n_elites(spec: TuneSpec) -> int:
    """irace's N_min, floor(2 + log2(dimensions)): the most elites a race hands on."""
    space = spec.space
    d = len(space.roles) + len(space.extras) + len(space.ranges)
    return int(2 + math.log2(d)) if d else 2


def _frace_tune(study: Any, spec: TuneSpec, order: list, ex: Any, elapsed: Any,
                bar: Any) -> None:  # fmt: skip
    """Races until the tuning budget is spent: each of the last race's elites and newcomers
    asked from optuna, `race_size` in all (fewer when the budget runs out)."""
    while True:
        state = study.user_attrs.get(FRACE) or {"elites": [], "race": [], "done": True}
        if state["done"]:
            fresh = _frace_newcomers(study, spec, len(state["elites"]), elapsed)
            if not fresh:
                return
            state = {"elites": state["elites"], "race": fresh, "done": False}
            study.set_user_attr(FRACE, state)
        survivors = _frace_race(study, spec, order, _entrants(study, spec, state), ex)
        best = sorted(survivors, key=lambda e: (float(np.mean(e.costs)), e.number))
        study.set_user_attr(FRACE, {"elites": [e.number for e in best[: n_elites(spec)]],
                                    "race": state["race"], "done": True})  # fmt: skip
        study.set_user_attr(f"{ATTR}.elapsed_s", elapsed())
        if bar is not None:
            bar.update(study)


def _frace_newcomers(study: Any, spec: TuneSpec, n_elite: int, elapsed: Any) -> list[int]:
    """The trial numbers of the next race's newcomers: trials a kill left asked but not yet
    racing, then new ones while the budget lasts."""
    out = []
    for frozen in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        if f"{ATTR}.variant" not in frozen.user_attrs:  # cut while being proposed: finish it
            study.sampler = _sampler(spec, frozen.number)
            if _propose(study, spec, optuna.trial.Trial(study, frozen._trial_id)) is None:
                continue
        out.append(frozen.number)
    want = max(1, spec.race_size - n_elite)
    if len(out) < want:
        out += [r.trial.number for r in _new_racers(study, spec, want - len(out), elapsed)]
    return out


def _entrants(study: Any, spec: TuneSpec, state: dict[str, Any]) -> list[Entrant]:
    """A race's configurations, elites first, with the costs the store holds."""
    trials = study.get_trials(deepcopy=False)
    by_number = {t.number: t for t in trials}
    out = []
    for number, elite in [(n, True) for n in state["elites"]] + [(n, False) for n in state["race"]]:
        frozen = by_number[number]
        costs = [frozen.intermediate_values[s] for s in sorted(frozen.intermediate_values)]
        e = Entrant(number, spec.space.variant(frozen.params), costs, len(costs) if elite else 0,
                    submitted=len(costs), reported=len(costs))  # fmt: skip
        if not elite and frozen.state == optuna.trial.TrialState.RUNNING:
            e.trial = optuna.trial.Trial(study, frozen._trial_id)
        elif not elite:
            e.state = frozen.state
        out.append(e)
    return out


def _frace_race(study: Any, spec: TuneSpec, order: list, entrants: list[Entrant],
                ex: Any) -> list[Entrant]:  # fmt: skip
    """Race `entrants` over the training runs; tell optuna each eliminated newcomer at once
    and the surviving ones, in trial order, at the end. Returns the survivors."""
    n = len(order)
    race = frace.Race([e.seen for e in entrants], spec.first_test, spec.each_test, spec.alpha)
    in_flight: dict[Any, tuple[Entrant, int]] = {}
    for step in range(1, n + 1):
        while True:
            for j, e in enumerate(entrants):
                if race.alive[j] and e.trial is None and len(e.costs) < step:
                    race.alive[j] = False  # finished before a kill, and not replayed so: gone
            alive = [e for j, e in enumerate(entrants) if race.alive[j]]
            missing = [e for e in alive if e.trial is not None and len(e.costs) < step]
            if not missing:
                break
            _frace_submit(spec, order, race, alive, step, in_flight, ex)
            for fut in ex.wait_first(list(in_flight)):
                e, s = in_flight.pop(fut)
                e.buffer[s] = fut.result()["cost"]
                while len(e.costs) in e.buffer:
                    e.costs.append(e.buffer.pop(len(e.costs)))
        for j, e in enumerate(entrants):
            if race.alive[j] and e.trial is not None and e.reported < step:
                e.trial.report(e.costs[step - 1], step=step - 1)
                e.reported = step
        costs = np.full((step, len(entrants)), np.nan)
        for j, e in enumerate(entrants):
            if race.alive[j]:
                costs[:, j] = e.costs[:step]
        for j in race.step(step, costs):
            if entrants[j].trial is not None:
                study.tell(entrants[j].trial, state=optuna.trial.TrialState.PRUNED)
                entrants[j].trial = None
    for fut in in_flight:
        fut.cancel()
    survivors = [e for j, e in enumerate(entrants) if race.alive[j]]
    for e in sorted(survivors, key=lambda e: e.number):
        if e.trial is not None:
            study.tell(e.trial, float(np.mean(e.costs)))
            e.trial = None
    return survivors


def _frace_submit(spec: TuneSpec, order: list, race: frace.Race, alive: list[Entrant],
                  step: int, in_flight: dict, ex: Any) -> None:  # fmt: skip
    """Fill the executor with runs of the alive newcomers, lowest step first: up to the next
    test (all of them needed), else one test further (speculative: wasted if eliminated)."""
    n = len(order)
    horizon = next((s for s in range(step, n + 1)
                    if frace.tests_at(s, spec.first_test, spec.each_test)), n)  # fmt: skip
    running = [e for e in alive if e.trial is not None]
    for limit in (horizon, min(n, horizon + spec.each_test)):
        todo = sorted(((s, e.number, e) for e in running for s in range(e.submitted, limit)),
                      key=lambda x: x[:2])  # fmt: skip
        if todo:
            break
    for s, _, e in todo:
        if len(in_flight) >= ex.capacity:
            break
        if s != e.submitted:
            continue  # an entrant's runs go in order: its earlier one did not fit
        in_flight[ex.submit(_run(spec, e.variant, order[s], s))] = (e, s)
        e.submitted = s + 1


def _round_robin(batch: list[Racer], n: int) -> Iterator[Racer]:
    """Alive racers with instances left to submit, fewest submitted first."""
    ready = [r for r in batch if r.alive and r.submitted < n]
    yield from sorted(ready, key=lambda r: (r.submitted - len(r.costs), r.trial.number))


def _run(spec: TuneSpec, variant: Variant, pair: tuple[Instance, int], step: int) -> Run:
    instance, rep = pair
    return Run(variant.plugins, instance, spec.budget, run_seed(spec.seed, "tune", instance.id, rep),
               spec.time_limit, spec.failure_cost, registry_for_runs(spec.space.registry),
               tag=step)  # fmt: skip


class _Bar:
    """A rich progress bar on stderr: trials told of the trial budget, and the best cost."""

    def __init__(self, total: int | None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        self.progress = Progress(TextColumn("trials"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[best]}"), TimeElapsedColumn(),
                                 console=Console(stderr=True))  # fmt: skip
        self.progress.start()
        self.task = self.progress.add_task("trials", total=total, best="")

    def update(self, study: Any) -> None:
        done = [t for t in study.trials if t.state.is_finished()]
        complete = [t.value for t in done if t.state == optuna.trial.TrialState.COMPLETE]
        best = f"best mean gap {100 * min(complete):.2f}%" if complete else ""
        self.progress.update(self.task, completed=len(done), best=best)

    def stop(self) -> None:
        self.progress.stop()


def best_variant(spec: TuneSpec, study: Any) -> Variant:
    """The configuration of the best completed trial, named after the spec."""
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not complete:
        raise AcokitError(f"tune '{spec.name}' has no completed trial yet")
    best = min(complete, key=lambda t: (t.value, t.number))
    variant = spec.space.variant(best.params)
    return attrs.evolve(variant, name=f"{spec.name}-best",
                        description=f"tuned by acokit tune '{spec.name}' (trial {best.number}, "
                                    f"mean training gap {100 * best.value:.2f}%) from "
                                    f"{spec.space.base.name}")  # fmt: skip
