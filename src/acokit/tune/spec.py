"""Tune specs: what to search, on which instances, within what budget.

Example `tune.toml` (every key; `base`, `train`, `budget` and one tuning budget are required):

    name = "pfaco-small"             # names the study [default: the file's stem]
    base = "pfaco"                   # the starting configuration; roles not opened stay its own
    train = ["10x10", "15x15"]       # datasets (as in experiment specs) or .tsp files
    test = ["20x20"]                 # held out: never seen while tuning [default: none]
    budget = "15-10"                 # one run: ANTS-ITERATIONS, { ants = 15, cpu_s = 0.5 }
                                     # (or evaluations, ant_steps), { ants = 15, seconds = 0.5 }
    trials = 100                     # tuning budget: trials, runs and/or seconds (first reached)
    runs = 20000
    seconds = 3600
    seed = 0                         # master seed: sampler and run seeds [default: 0]
    sampler = "tpe"                  # "tpe" or "random" [default: "tpe"]
    train_repetitions = 1            # runs of a configuration on each training instance
    test_repetitions = 3             # ... and on each test instance [default: 1]
    racing = "f-race"                # "f-race" (irace's) or "wilcoxon" [default: "f-race"]
    first_test = 5                   # training runs before the racing test may eliminate [5]
    each_test = 1                    # f-race: test again after this many more runs [1]
    alpha = 0.05                     # f-race: level of the Friedman and post-hoc tests [0.05]
    race_size = 10                   # f-race: configurations per race, elites included [10]
    p_threshold = 0.1                # wilcoxon: prune when the one-sided p is below this [0.1]
    failure_cost = 10.0              # the cost of a run that finds no solution [10.0]
    time_limit = 120.0               # seconds a run may take [120]
    compare = ["pfaco", "as"]        # compared with the tuned one on the test set [base]
    extras = ["shortcut"]            # plugins that fill no role, to switch on or off
    params = ["adpi.gain", "evaporation.rho", "shortcut.passes"]  # the parameters to tune
                                     # [default: every one with a declared range]

    [roles]                          # "open" (every candidate), a list of plugins, or "fixed"
    construction = ["random-proportional", "pseudo-random-proportional"]

    [ranges]                         # narrow declared ranges: [low, high] or a list of choices
    "adpi.gain" = [1.0, 4.0]

    [fixed]                          # parameters held at a value
    "ltos.depth" = 2

Every key is checked before any run: a bad spec is one line naming the key, the rule and the
value.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any, overload

import attrs

from acokit.catalogue import catalogue
from acokit.errors import AcokitError, ConfigError
from acokit.experiments.budgets import Budget, is_whole
from acokit.experiments.datasets import Instance
from acokit.limits import MAX_REPETITIONS
from acokit.outputs import check_name
from acokit.solving import is_seconds
from acokit.tune.instances import budget_of, fingerprint, load_instances
from acokit.tune.space import Space
from acokit.variant import Variant, read_named_toml

KEYS = ("name", "base", "train", "test", "budget", "trials", "runs", "seconds", "seed",
        "sampler", "train_repetitions", "test_repetitions", "racing", "first_test", "each_test",
        "alpha", "race_size", "p_threshold", "failure_cost", "time_limit", "compare", "extras",
        "params", "roles", "ranges", "fixed")  # fmt: skip
SAMPLERS = ("tpe", "random")
RACING = ("f-race", "wilcoxon")
#: The racing rule of a spec that names none (see docs/tuning.md for the measurement).
DEFAULT_RACING = "f-race"
#: Each rule's own keys; the other rule's are accepted and ignored, so that one spec can
#: switch rules by its `racing` line alone.
RULE_KEYS = {"f-race": ("each_test", "alpha", "race_size"), "wilcoxon": ("p_threshold",)}


@attrs.frozen(eq=False)
class TuneSpec:
    """A validated tune spec: its space, its instances and its budgets."""

    name: str
    space: Space
    train: tuple[Instance, ...]
    test: tuple[Instance, ...]
    budget: Budget
    run_seconds: float | None
    trials: int | None
    runs: int | None
    seconds: float | None
    seed: int
    sampler: str
    first_test: int
    p_threshold: float
    failure_cost: float
    compare: tuple[Variant, ...]
    test_repetitions: int
    train_repetitions: int
    time_limit: float | None
    data: dict[str, Any] = attrs.field(factory=dict)
    racing: str = DEFAULT_RACING
    each_test: int = 1
    alpha: float = 0.05
    race_size: int = 10

    @classmethod
    def from_toml(cls, path: str | Path, registry: Any = None) -> TuneSpec:
        """From a tune spec TOML file; named after the file unless it says otherwise, relative paths
        looked up beside it first.

        Args:
            path: the TOML file.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            The spec.

        Raises:
            ConfigError: the file is missing, too large or not valid TOML, or a key is refused.
        """
        data = read_named_toml(path, "tune spec")
        return cls.from_mapping(data, registry, base=Path(path).parent)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], registry: Any = None,
                     base: Path | None = None) -> TuneSpec:  # fmt: skip
        """From a mapping of the TOML keys (docs/tuning.md); every key is checked before any run.

        Args:
            data: the spec's keys.
            registry: where plugin names are looked up (default: the catalogue).
            base: the folder relative paths are looked up in first, or None.

        Returns:
            The spec.

        Raises:
            ConfigError: an unknown or missing key, or a value out of range (one line naming the
                key, the rule and the value).
        """
        registry = registry or catalogue()
        unknown = sorted(set(data) - set(KEYS))
        if unknown:
            raise ConfigError(f"tune spec has unknown key '{unknown[0]}'; allowed keys: "
                              f"{', '.join(KEYS)}")  # fmt: skip
        for key in ("base", "train", "budget"):
            if key not in data:
                raise ConfigError(f"tune spec needs key '{key}'")
        train = load_instances(_rebased(data["train"], base), "train")
        test = (
            load_instances(_rebased(data.get("test", []), base), "test") if data.get("test") else []
        )
        _disjoint(train, test)
        kind = train[0].kind
        if test and test[0].kind != kind:
            raise ConfigError(
                f"tune spec: train instances are {kind}, test instances {test[0].kind}"
            )
        base_variant = _variant(data["base"], registry, "base", base)
        space = Space.build(base_variant, kind, registry, _table(data, "roles"),
                            _list(data, "extras"), _table(data, "ranges"), _table(data, "fixed"),
                            _list(data, "params") if "params" in data else None)  # fmt: skip
        budget, run_seconds = budget_of(data["budget"])
        trials, runs, seconds = _tuning_budget(data)
        sampler, train_reps = _method(data)
        racing = _racing(data, len(train) * train_reps)
        compare = tuple(_variant(v, registry, "compare", base)
                        for v in _list(data, "compare") or [data["base"]])  # fmt: skip
        name = check_name(data.get("name", "tune"), "tune spec key 'name' (default: the file's "
                          "stem)")  # fmt: skip
        return cls(
            name=name, space=space, train=tuple(train), test=tuple(test), budget=budget,
            run_seconds=run_seconds, trials=trials, runs=runs, seconds=seconds,
            seed=_seed(data), sampler=sampler, **racing,
            failure_cost=_number(data, "failure_cost", 10.0),
            compare=compare, test_repetitions=_count(data, "test_repetitions") or 1,
            train_repetitions=train_reps,
            time_limit=run_seconds or _number(data, "time_limit", 120.0),
            data=json.loads(json.dumps(dict(data), default=str)),
        )  # fmt: skip

    def digest(self) -> str:
        """Hash of what decides the trials (the budgets of the tune itself excluded, so that
        a tune can be resumed with more trials). The racing rule enters as resolved, so that
        a store made under another default rule is refused; a Wilcoxon tune hashes as it did
        before the rule became a choice.

        Returns:
            A hex digest; a store made for another digest is refused.
        """
        keep = {k: v for k, v in self.data.items()
                if k not in ("trials", "runs", "seconds", "name", "racing")}  # fmt: skip
        h = hashlib.sha256(json.dumps(keep, sort_keys=True).encode())
        if self.racing != "wilcoxon":
            h.update(json.dumps(self.racing_settings(), sort_keys=True).encode())
        for inst in (*self.train, *self.test):
            h.update(repr(fingerprint(inst)).encode())
        return h.hexdigest()

    def racing_settings(self) -> dict[str, Any]:
        """The racing rule and its settings, as the spec resolved them.

        Returns:
            ``{"rule": ..., setting: value}``.
        """
        keys = ("first_test", *RULE_KEYS[self.racing])
        return {"racing": self.racing, **{k: getattr(self, k) for k in keys}}


def _tuning_budget(data: Mapping[str, Any]) -> tuple[int | None, int | None, float | None]:
    trials, runs = _count(data, "trials"), _count(data, "runs")
    seconds = _number(data, "seconds", None)
    if trials is None and runs is None and seconds is None:
        raise ConfigError("tune spec needs a tuning budget: 'trials', 'runs' or 'seconds'")
    return trials, runs, seconds


def _method(data: Mapping[str, Any]) -> tuple[str, int]:
    """The sampler and the training repetitions."""
    sampler = data.get("sampler", "tpe")
    if sampler not in SAMPLERS:
        raise ConfigError(f"tune spec key 'sampler' must be one of {', '.join(SAMPLERS)}: "
                          f"{sampler!r}")  # fmt: skip
    return sampler, _count(data, "train_repetitions") or 1


def _racing(data: Mapping[str, Any], n_runs: int) -> dict[str, Any]:
    """The racing rule and its settings; `n_runs`: a configuration's training runs."""
    racing = data.get("racing", DEFAULT_RACING)
    if racing not in RACING:
        raise ConfigError(f"tune spec key 'racing' must be one of {', '.join(RACING)}: "
                          f"{racing!r}")  # fmt: skip
    first_test = _count(data, "first_test") or 5
    if first_test > n_runs:
        raise ConfigError(f"tune spec key 'first_test' ({first_test}) exceeds the "
                          f"{n_runs} training runs of a configuration "
                          "(instances x train_repetitions)")  # fmt: skip
    p = _number(data, "p_threshold", 0.1)
    if not 0 < p < 1:
        raise ConfigError(f"tune spec key 'p_threshold' must be in (0, 1): {p!r}")
    each_test = _count(data, "each_test") or 1
    if racing == "f-race" and first_test % each_test:
        raise ConfigError(f"tune spec key 'first_test' must be a multiple of 'each_test' "
                          f"({each_test}) with racing = \"f-race\", as in irace: "
                          f"{first_test}")  # fmt: skip
    alpha = _number(data, "alpha", 0.05)
    if not 0 < alpha < 1:
        raise ConfigError(f"tune spec key 'alpha' must be in (0, 1): {alpha!r}")
    race_size = _count(data, "race_size") or 10
    if race_size < 2:
        raise ConfigError(f"tune spec key 'race_size' must be a whole number >= 2 (a race "
                          f"needs two configurations): {race_size!r}")  # fmt: skip
    return {"racing": racing, "first_test": first_test, "p_threshold": p,
            "each_test": each_test, "alpha": alpha, "race_size": race_size}  # fmt: skip


def _rebased(entries: Any, base: Path | None) -> Any:
    """Relative .tsp paths and dataset paths found beside the spec file."""
    if base is None or not isinstance(entries, list):
        return entries
    out = []
    for e in entries:
        if isinstance(e, str) and not Path(e).is_absolute() and (base / e).exists():
            e = str(base / e)
        out.append(e)
    return out


def _disjoint(train: list[Instance], test: list[Instance]) -> None:
    seen = {fingerprint(inst): inst.id for inst in train}
    for inst in test:
        if fingerprint(inst) in seen:
            raise ConfigError(f"tune spec: test instance '{inst.id}' is also a training instance "
                              f"('{seen[fingerprint(inst)]}'); keep the sets apart")  # fmt: skip


def _variant(value: Any, registry: Any, key: str, base: Path | None) -> Variant:
    try:
        if isinstance(value, str) and value.endswith(".toml"):
            path = base / value if base is not None and (base / value).exists() else Path(value)
            return Variant.from_toml(path, registry)
        if isinstance(value, str):
            return registry.get_variant(value)
        if isinstance(value, Mapping):
            return Variant.from_mapping(value, str(value.get("name", "custom")), registry)
    except AcokitError as exc:
        raise ConfigError(f"tune spec key '{key}': {exc}") from None
    raise ConfigError(f"tune spec key '{key}' must be a variant name, a .toml file or a table: "
                      f"{value!r}")  # fmt: skip


def _table(data: Mapping[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise ConfigError(f"tune spec key '{key}' must be a table: {value!r}")
    return dict(value)


def _list(data: Mapping[str, Any], key: str) -> list[Any]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise ConfigError(f"tune spec key '{key}' must be a list: {value!r}")
    return value


def _count(data: Mapping[str, Any], key: str) -> int | None:
    value = data.get(key)
    if value is not None and (not is_whole(value) or value < 1):
        raise ConfigError(f"tune spec key '{key}' must be a whole number >= 1: {value!r}")
    if key.endswith("_repetitions") and value is not None and value > MAX_REPETITIONS:
        raise ConfigError(f"tune spec key '{key}' must be at most the limit MAX_REPETITIONS = "
                          f"{MAX_REPETITIONS}: {value!r}")  # fmt: skip
    return value


@overload
def _number(data: Mapping[str, Any], key: str, default: float) -> float: ...
@overload
def _number(data: Mapping[str, Any], key: str, default: None) -> float | None: ...
def _number(data: Mapping[str, Any], key: str, default: float | None) -> float | None:
    """``data[key]``, a number > 0 (``default`` where it is not given)."""
    value = data.get(key, default)
    if value is None:
        return None
    if not is_seconds(value):
        raise ConfigError(f"tune spec key '{key}' must be a number > 0: {value!r}")
    return float(value)


def _seed(data: Mapping[str, Any]) -> int:
    seed = data.get("seed", 0)
    if not is_whole(seed) or seed < 0:
        raise ConfigError(f"tune spec key 'seed' must be a whole number >= 0: {seed!r}")
    return seed
