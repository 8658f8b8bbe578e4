"""Experiment specs: variants x datasets x budgets x repetitions, from TOML or Python.

Example ``experiment.toml``:

```toml
name = "small"
variants = ["as", "pfaco", { name = "pfaco-rho3", base = "pfaco", params = { rho = 0.3 } }]
datasets = ["10x10", { name = "mai", path = "../shared/data/movingai", limit = 50 }]
budgets = ["15-10", "30-20", { ants = 30, cpu_s = 0.5 }, { ants = 30, evaluations = 600 }]
repetitions = 1
seed = 2025                        # master seed
time_limit = 120.0                 # seconds per run; a run that finds nothing by then fails
common_random_numbers = false      # true: every variant gets the same seed per instance, rep

[[claims]]                         # verdicts printed by `acokit experiment table`
who = "pfaco"
relation = "beats"
against = ["as"]
measure = "AveragePath"
budget = "30-20"
```

A bad spec (unknown key, variant or dataset, a budget of 0, a time limit <= 0, ...) raises one
[`acokit.ConfigError`][acokit.ConfigError] naming the key and the allowed values, before any run
starts.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from acokit.catalogue import catalogue
from acokit.errors import AcokitError, ConfigError
from acokit.experiments.budgets import Budget, is_whole
from acokit.experiments.claims import parse_claims
from acokit.experiments.datasets import (
    Dataset,
    _allowed_text,
    builtin_datasets,
    is_tsp,
    load_dataset,
    path_exists,
)
from acokit.experiments.factorial import Ablation
from acokit.grid import CORNER_POLICIES, Grid, GridProblem
from acokit.hooks import assemble
from acokit.limits import MAX_INSTANCES_PER_MAP, MAX_REPETITIONS
from acokit.problem import Problem
from acokit.tsp.problem import TSPProblem
from acokit.variant import Variant, read_named_toml

SPEC_KEYS = ("name", "description", "variants", "datasets", "budgets", "repetitions", "seed",
             "time_limit", "corner", "limit", "layout", "common_random_numbers",
             "claims", "ablation")  # fmt: skip
DATASET_KEYS = ("name", "path", "limit", "instances", "seed")
LAYOUTS = ("metrics", "repetitions")
#: A spec name: usable as a file name in the current folder on any system.
_FILE_NAME = re.compile(r'[^./\\:*?"<>|\x00-\x1f][^/\\:*?"<>|\x00-\x1f]{0,199}')


#: Problems of each kind on which a variant's composition is assembled (never solved) to
#: check it: a two-cell grid, four cities on a square.
_PROBES: dict[str, Callable[[], Problem]] = {
    "grid": lambda: GridProblem(Grid.from_ascii(".."), (0, 0), (1, 0)),
    "tsp": lambda: TSPProblem.from_coords(np.array([[0, 0], [1, 0], [1, 1], [0, 1]])),
}


@attrs.frozen
class VariantRef:
    """A variant of the experiment: its label (the ``variant`` column) and its definition."""

    label: str
    variant: Variant

    @classmethod
    def of(cls, item: Any, kinds: Sequence[str] = ("grid",)) -> VariantRef:
        """The variant of a spec entry, checked on a problem of each of ``kinds`` (those of
        the spec's datasets: ``"grid"``, ``"tsp"``)."""
        ref = cls._resolve(item)
        _printable("variants", ref.label)
        ref._refuse_a_borrowed_name()
        for kind in kinds:
            try:  # every plugin parameter and role is checked before any run starts
                assemble(ref.variant, _PROBES[kind]())
            except AcokitError as exc:
                raise ConfigError(f"experiment spec key 'variants': variant '{ref.label}': "
                                  f"{exc}") from None  # fmt: skip
        return ref

    def _refuse_a_borrowed_name(self) -> None:
        """A composed variant labelled with a catalogue variant's name would be printed in
        the tables as that (published) variant: refuse it."""
        named = catalogue().variants.get(self.label)
        same = named is not None and sorted(map(str, named.plugins)) == sorted(
            map(str, self.variant.plugins)
        )  # the same plugins and parameters, in any order
        if named is not None and not same:
            what = self.variant.description or self.variant.describe()
            raise ConfigError(
                f"experiment spec key 'variants': variant '{self.label}' ({what}) differs from "
                f"the catalogue's '{self.label}'; give it a name of its own"
            )

    @classmethod
    def _resolve(cls, item: Any) -> VariantRef:
        if isinstance(item, VariantRef):
            return item
        if isinstance(item, Variant):
            return cls(item.name, item)
        try:
            if isinstance(item, str) and item.endswith(".toml"):
                v = Variant.from_toml(item)
                return cls(v.name, v)
            if isinstance(item, str):
                return cls(item, catalogue().get_variant(item))
            if isinstance(item, Mapping):
                if not isinstance(item.get("name"), str):
                    raise ConfigError(f"a variant table needs a 'name': {dict(item)!r}")
                v = Variant.from_mapping(item, name=item["name"])
                return cls(v.name, v)
        except AcokitError as exc:
            raise ConfigError(f"experiment spec key 'variants': {exc}") from None
        raise ConfigError(
            f"experiment spec key 'variants': each entry must be a variant name, a TOML file "
            f"or a table with 'name' and 'base' or 'plugins': {item!r}"
        )


def _printable(key: str, label: str) -> None:
    """Labels become table rows and figure legends: a line break in one would add rows."""
    if not label.isprintable():
        raise ConfigError(f"experiment spec key '{key}': a name must not hold control characters "
                          f"(line breaks, tabs): {label!r}")  # fmt: skip


def _at_most(key: str, value: int, limit: int, name: str) -> None:
    """Counts multiply into runs: past the limit, a typo, refused before any run."""
    if value > limit:
        raise ConfigError(f"experiment spec key '{key}' must be at most the limit {name} = "
                          f"{limit}: {value!r}")  # fmt: skip


@attrs.frozen
class DatasetRef:
    """A dataset of the experiment: a built-in name or a path, with optional limits."""

    name: str
    path: str
    limit: int | None = None
    instances: int = 10
    seed: int = 0
    #: ``"grid"`` or ``"tsp"`` (a ``.tsp`` file or a directory of them, as the ``tsplib`` set).
    kind: str = "grid"

    @classmethod
    def of(cls, item: Any, limit: int | None = None) -> DatasetRef:
        if isinstance(item, DatasetRef):
            return item
        if isinstance(item, str | Path):
            item = {"path": str(item)}
        if not isinstance(item, Mapping):
            raise ConfigError(
                f"experiment spec key 'datasets': each entry must be a name, a path or a table "
                f"with keys {', '.join(DATASET_KEYS)}: {item!r}"
            )
        unknown = sorted(set(item) - set(DATASET_KEYS))
        if unknown:
            raise ConfigError(
                f"experiment spec key 'datasets': unknown key {', '.join(map(repr, unknown))}; "
                f"allowed: {', '.join(DATASET_KEYS)}"
            )
        path = item.get("path", item.get("name"))
        if not isinstance(path, str | Path):
            raise ConfigError(f"experiment spec key 'datasets': entry needs 'path': {dict(item)!r}")
        path = str(path)
        if path not in builtin_datasets() and not path_exists(path):
            raise ConfigError(f"experiment spec key 'datasets': unknown dataset '{path}'; "
                              f"{_allowed_text()}")  # fmt: skip
        name = item.get("name") or (path if path in builtin_datasets() else Path(path).stem)
        _printable("datasets", str(name))
        lim = item.get("limit", limit)
        for key, value in (("limit", lim), ("instances", item.get("instances", 10))):
            if value is not None and (not is_whole(value) or value < 1):
                raise ConfigError(f"experiment spec key 'datasets.{key}' must be a whole number "
                                  f">= 1: {value!r}")  # fmt: skip
        _at_most("datasets.instances", item.get("instances", 10), MAX_INSTANCES_PER_MAP,
                 "MAX_INSTANCES_PER_MAP")  # fmt: skip
        seed = item.get("seed", 0)
        if not is_whole(seed) or seed < 0:
            raise ConfigError(f"experiment spec key 'datasets.seed' must be a whole number >= 0: "
                              f"{seed!r}")  # fmt: skip
        return cls(str(name), path, lim, item.get("instances", 10), seed,
                   "tsp" if is_tsp(path) else "grid")  # fmt: skip

    def load(self) -> Dataset:
        return load_dataset(self.path, self.name, self.limit, self.instances, self.seed)

    def canonical(self) -> dict[str, Any]:
        """The dataset's options; its content (every map cell and instance) is hashed by the
        runner, so the same files at another path give the same hash."""
        return {"name": self.name, "limit": self.limit, "instances": self.instances,
                "seed": self.seed}  # fmt: skip


@attrs.frozen
class ExperimentSpec:
    """What to run. Build with `from_toml`,
    [`from_mapping`][acokit.experiments.spec.ExperimentSpec.from_mapping] or the constructor
    through `create` (which validates like the TOML path)."""

    name: str
    variants: tuple[VariantRef, ...]
    datasets: tuple[DatasetRef, ...]
    budgets: tuple[Budget, ...]
    repetitions: int = 1
    seed: int = 0
    time_limit: float | None = 120.0
    corner: str = "strict"
    description: str = ""
    layout: str = "metrics"
    #: Same seed for every variant on one (instance, repetition): the paired tests then pair
    #: runs, not only instances.
    common_random_numbers: bool = False
    #: [`Claim`][acokit.experiments.claims.Claim]s whose verdicts the tables print (they do
    #: not change any run, nor the spec's hash).
    claims: tuple = ()
    #: The [`Ablation`][acokit.experiments.factorial.Ablation] whose 2^k cells are the
    #: variants, or None (its factors say which are on in each; not part of the hash: the
    #: variants are).
    ablation: Any = None

    @classmethod
    def from_toml(cls, path: str | Path) -> ExperimentSpec:
        """From a spec TOML file; named after the file unless it says otherwise, relative paths
        looked up beside it first.

        Args:
            path: the TOML file.

        Returns:
            The spec.

        Raises:
            ConfigError: the file is missing, too large or not valid TOML, or a key is refused.
        """
        return cls.from_mapping(read_named_toml(path, "experiment spec"), base=Path(path).parent)

    @classmethod
    def create(cls, **data: Any) -> ExperimentSpec:
        """From keyword arguments, as [`from_mapping`][acokit.experiments.spec.ExperimentSpec.from_mapping]
        takes them: ``ExperimentSpec.create(variants=["pfaco"], datasets=["10x10"])``.

        Args:
            **data: the spec's keys.

        Returns:
            The spec.
        """
        return cls.from_mapping(data)

    @classmethod
    def from_mapping(
        cls, data: Mapping[str, Any], base: str | Path | None = None
    ) -> ExperimentSpec:
        """From a mapping of the TOML keys; relative paths (datasets, variant files) are
        looked up under ``base`` (the spec file's folder) first, then the current folder.

        Args:
            data: the spec's keys (as in its TOML file).
            base: the spec file's folder, or None.

        Returns:
            The spec.

        Raises:
            ConfigError: an unknown or missing key, or a value out of range.
        """
        unknown = sorted(set(data) - set(SPEC_KEYS))
        if unknown:
            raise ConfigError(
                f"experiment spec has unknown key {', '.join(map(repr, unknown))}; "
                f"allowed keys: {', '.join(SPEC_KEYS)}"
            )
        ablation = None
        if "ablation" in data:
            if "variants" in data:
                raise ConfigError("experiment spec: give 'variants' or 'ablation' (whose cells "
                                  "are the variants), not both")  # fmt: skip
            ablation = Ablation.of(data["ablation"])
            try:
                data = {**data, "variants": ablation.cells()}
            except AcokitError as exc:
                raise ConfigError(f"experiment spec key 'ablation': {exc}") from None
        for key in ("variants", "datasets", "budgets"):
            value = data.get(key)
            if isinstance(value, str | Mapping):
                value = [value]
            if not isinstance(value, Sequence) or isinstance(value, str) or not value:
                raise ConfigError(f"experiment spec key '{key}' must be a non-empty list: "
                                  f"{data.get(key)!r}")  # fmt: skip
        listify = lambda v: [v] if isinstance(v, str | Mapping) else list(v)  # noqa: E731
        limit = data.get("limit")
        if limit is not None and (not is_whole(limit) or limit < 1):
            raise ConfigError(f"experiment spec key 'limit' must be a whole number >= 1: {limit!r}")
        datasets = tuple(DatasetRef.of(_rebase(d, base), limit) for d in listify(data["datasets"]))
        _unique("datasets", [d.name for d in datasets])
        kinds = list(dict.fromkeys(d.kind for d in datasets))
        variants = tuple(VariantRef.of(_rebase(v, base, ".toml"), kinds)
                         for v in listify(data["variants"]))  # fmt: skip
        _unique("variants", [v.label for v in variants])
        budgets = tuple(Budget.parse(b) for b in listify(data["budgets"]))
        _unique("budgets", [b.label for b in budgets])
        reps = data.get("repetitions", 1)
        if not is_whole(reps) or reps < 1:
            raise ConfigError(f"experiment spec key 'repetitions' must be a whole number >= 1: "
                              f"{reps!r}")  # fmt: skip
        _at_most("repetitions", reps, MAX_REPETITIONS, "MAX_REPETITIONS")
        seed = data.get("seed", 0)
        if not is_whole(seed) or seed < 0:
            raise ConfigError(f"experiment spec key 'seed' must be a whole number >= 0: {seed!r}")
        tl = data.get("time_limit", 120.0)
        if tl is not None:
            if (
                isinstance(tl, bool)
                or not isinstance(tl, int | float)
                or not (tl > 0)
                or math.isinf(tl)
            ):
                raise ConfigError(
                    f"experiment spec key 'time_limit' must be a number of seconds > 0 "
                    f"(the paper uses 120; leave it out for the default): {tl!r}"
                )
            tl = float(tl)
        corner = data.get("corner", "strict")
        if corner not in CORNER_POLICIES:
            raise ConfigError(f"experiment spec key 'corner' must be one of "
                              f"{', '.join(CORNER_POLICIES)}: {corner!r}")  # fmt: skip
        layout = data.get("layout", "metrics")
        if layout not in LAYOUTS:
            raise ConfigError(f"experiment spec key 'layout' must be one of {', '.join(LAYOUTS)}: "
                              f"{layout!r}")  # fmt: skip
        crn = data.get("common_random_numbers", False)
        if not isinstance(crn, bool):
            raise ConfigError(f"experiment spec key 'common_random_numbers' must be true or "
                              f"false: {crn!r}")  # fmt: skip
        name = data.get("name", "experiment")
        if not isinstance(name, str) or not _FILE_NAME.fullmatch(name):
            raise ConfigError(
                f"experiment spec key 'name' must be a plain file name (it names the default "
                f"store NAME.sqlite in the current folder): 1-200 characters, no folder "
                f"separator, no leading '.', none of : * ? \" < > |: {name!r}"
            )
        spec = cls(name, variants, datasets, budgets, reps, seed, tl, corner,
                   str(data.get("description", "")), layout, crn, ablation=ablation)  # fmt: skip
        if "claims" not in data:
            return spec
        return attrs.evolve(spec, claims=parse_claims(data["claims"], spec))

    def canonical(self) -> dict[str, Any]:
        """Everything that decides the results, as plain JSON-ready data.

        Returns:
            The data the spec's hash is taken of.
        """
        return {
            "variants": [[v.label, _full_composition(v.variant)] for v in self.variants],
            "datasets": [d.canonical() for d in self.datasets],
            "budgets": [b.label for b in self.budgets],
            "repetitions": self.repetitions,
            "seed": self.seed,
            "time_limit": self.time_limit,
            "corner": self.corner,
            # only when on, so that the specs made before the key keep their hashes (and stores)
            **({"common_random_numbers": True} if self.common_random_numbers else {}),
        }

    def to_json(self) -> str:
        """The spec as JSON (name, layout, what decides the results and the claims), as a store
        records it.

        Returns:
            The JSON text, keys sorted.
        """
        claims = {"claims": [c.to_dict() for c in self.claims]} if self.claims else {}
        factors = {"ablation": self.ablation.to_dict()} if self.ablation is not None else {}
        return json.dumps({"name": self.name, "layout": self.layout, **self.canonical(),
                           **claims, **factors}, sort_keys=True)  # fmt: skip


def _rebase(item: Any, base: str | Path | None, suffix: str | None = None) -> Any:
    """A relative path found under ``base`` becomes that path; anything else is unchanged."""
    if base is None:
        return item
    if isinstance(item, Mapping) and "path" in item and suffix is None:
        return {**item, "path": _rebase(item["path"], base)}
    if not isinstance(item, str | Path) or str(item) in builtin_datasets():
        return item
    if suffix is not None and not str(item).endswith(suffix):
        return item
    if Path(item).is_absolute() or not path_exists(Path(base) / item):
        return item
    return str(Path(base) / item)


def _full_composition(variant: Variant) -> list[list[Any]]:
    """Each plugin with every parameter value, defaults included (so that a changed default
    changes the spec hash), plus the module defining it."""
    out = []
    for spec in variant.plugins:
        cls = catalogue().plugin_class(spec.name)
        values = {**cls.defaults(), **spec.kwargs}
        out.append([spec.name, f"{cls.__module__}.{cls.__qualname__}",
                    sorted((k, repr(v)) for k, v in values.items())])  # fmt: skip
    return out


def _unique(key: str, labels: list[str]) -> None:
    seen = set()
    for label in labels:
        if label in seen:
            raise ConfigError(f"experiment spec key '{key}' lists '{label}' twice")
        seen.add(label)


def run_seed(master: int, variant: str, instance: str, repetition: int,
             common: bool = False) -> int:  # fmt: skip
    """The seed of one run: a 63-bit integer drawn from
    ``SeedSequence(entropy=master, spawn_key=blake2b(variant, instance, repetition))``.

    It depends on nothing else (not the budget, executor, worker or order), and
    ``acokit solve --seed`` with it reproduces the run. With ``common`` (common random
    numbers) the variant is left out: every variant gets the same seed on one instance and
    repetition.

    Args:
        master: the experiment's seed.
        variant: the variant's name.
        instance: the instance's name.
        repetition: the repetition, from 0.
        common: give every variant the same seed.

    Returns:
        The seed, ``0 <= seed < 2**63``.
    """
    variant = "" if common else variant
    digest = hashlib.blake2b(
        f"{variant}\x1f{instance}\x1f{repetition}".encode(), digest_size=16
    ).digest()
    key = tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))
    ss = np.random.SeedSequence(entropy=master, spawn_key=key)
    return int(ss.generate_state(1, np.uint64)[0] >> np.uint64(1))
