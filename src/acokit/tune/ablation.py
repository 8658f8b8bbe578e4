"""Ablation paths between two configurations, in the style of irace's `ablation()`
(Fawcett & Hoos 2016; López-Ibáñez et al., irace 3.5).

The differences between a source configuration A and a target B are listed as single
changes: a role whose plugin differs (the roles that one plugin fills together change as one:
`evaporation` and `deposit_selection` when either side uses `acs-global-update`), an extra
plugin added or removed, or one parameter of a plugin both share (a parameter that changes
from the same value to the same value in several plugins, such as MMAS's `rho`, changes in
all of them at once: it is one rate, as a tune's shared dimension is). Starting from A, each step
evaluates every remaining change applied to the current configuration on the same instances
and seeds, keeps the one with the lowest mean cost, and goes on until B is reached. The path
shows which differences matter, and in which order.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from acokit.experiments.budgets import Budget
from acokit.experiments.datasets import Instance
from acokit.experiments.spec import run_seed
from acokit.experiments.stats import mean_ci
from acokit.plugin import ROLES
from acokit.tune.instances import Run, registry_for_runs, run_all
from acokit.variant import PluginSpec, Variant, _registry


@attrs.frozen
class Change:
    """One difference between the source and the target, and how to apply it."""

    label: str
    apply: Callable[[Variant], Variant] = attrs.field(eq=False, repr=False)


@attrs.frozen(eq=False)
class AblationStep:
    """A configuration on the path: the change that led to it (`"source"` for the first),
    its cost on each run (instance x repetition), and how many changes were tried at this
    step."""

    step: int
    change: str
    variant: Variant
    costs: np.ndarray
    tried: int

    @property
    def mean(self) -> float:
        return float(np.mean(self.costs))


def ablation_path(source: Variant, target: Variant, instances: list[Instance], budget: Budget,
                  seed: int = 0, time_limit: float | None = 120.0, failure_cost: float = 10.0,
                  registry: Any = None, progress: Callable[[str], None] | None = None,
                  repetitions: int = 1, **where: Any) -> list[AblationStep]:  # fmt: skip
    """The greedy path from `source` to `target`, each configuration run `repetitions` times
    on each instance (the same seeds for every configuration). `where`: where runs go
    (`workers`, `scheduler`, `local_dask`, `client`), as for experiments.

    Args:
        source: the configuration the path starts from (the default variant).
        target: the configuration it ends at (the tuned one).
        instances: the instances each configuration runs on.
        budget: ants and iterations of each run.
        seed: the experiment seed the runs' seeds derive from.
        time_limit: wall-clock seconds per run, or None.
        failure_cost: a failed run's cost (its gap counts as this).
        registry: where plugin names are looked up (default: the catalogue).
        progress: receives one line per step, or None.
        repetitions: runs per configuration and instance.
        **where: ``workers``, ``scheduler``, ``local_dask`` or ``client``.

    Returns:
        The steps, ``source`` first and ``target`` last, each with its costs.
    """
    registry = _registry(source, registry)
    changes = differences(source, target, registry)
    pairs = [(inst, rep) for inst in instances for rep in range(repetitions)]

    def costs(variants: list[Variant]) -> list[np.ndarray]:
        runs = [Run(v.plugins, inst, budget, run_seed(seed, "ablation", inst.id, rep), time_limit,
                    failure_cost, registry_for_runs(registry))
                for v in variants for inst, rep in pairs]  # fmt: skip
        flat = np.array([r["cost"] for r in run_all(runs, **where)])
        return list(flat.reshape(len(variants), len(pairs)))

    path = [AblationStep(0, "source", source, costs([source])[0], 1)]
    current = source
    while changes:
        candidates = [c.apply(current) for c in changes]
        results = costs(candidates)
        best = min(range(len(changes)), key=lambda i: (float(np.mean(results[i])), i))
        current = candidates[best]
        path.append(
            AblationStep(len(path), changes[best].label, current, results[best], len(changes))
        )
        if progress is not None:
            progress(f"ablation step {len(path) - 1}: {changes[best].label} "
                     f"(mean gap {100 * path[-1].mean:.2f}%, of {len(changes)} tried)")  # fmt: skip
        del changes[best]
    return path


def differences(source: Variant, target: Variant, registry: Any) -> list[Change]:
    """The single changes that turn `source` into `target`."""
    cls = registry.plugin_class
    a, b = {p.name: p for p in source.plugins}, {p.name: p for p in target.plugins}
    changes: list[Change] = []
    for unit in _role_units(source, target, registry):
        old = [n for n in a if cls(n).claims & unit]
        new = [n for n in b if cls(n).claims & unit]
        if sorted(old) != sorted(new):
            label = f"{'+'.join(sorted(unit, key=list(ROLES).index))}: {', '.join(old)} -> " \
                    f"{', '.join(spec_text(b[n]) for n in new)}"  # fmt: skip
            changes.append(Change(label, _replace(unit, [b[n] for n in new], registry)))
    for name in a:
        if not cls(name).claims and name not in b:
            changes.append(Change(f"- {name}", _drop(name)))
    for name in b:
        if not cls(name).claims and name not in a:
            changes.append(Change(f"+ {spec_text(b[name])}", _add(b[name])))
    tied: dict[tuple[str, str, str], list[str]] = {}  # (param, old, new) -> plugins
    for name in a:
        if name in b:
            full_a = {**cls(name).defaults(), **a[name].kwargs}
            full_b = {**cls(name).defaults(), **b[name].kwargs}
            for param in cls(name).parameter_names():
                if full_a[param] != full_b[param]:
                    key = (param, repr(full_a[param]), repr(full_b[param]))
                    tied.setdefault(key, []).append(name)
    for (param, _, _), names in tied.items():
        value = {**cls(names[0]).defaults(), **b[names[0]].kwargs}[param]
        before = {**cls(names[0]).defaults(), **a[names[0]].kwargs}[param]
        label = f"{names[0]}.{param}" if len(names) == 1 else f"{param} of {', '.join(names)}"
        changes.append(Change(f"{label}: {short(before)} -> {short(value)}",
                              _set(names, param, value)))  # fmt: skip
    return changes


def short(value: Any) -> str:
    """A parameter value for people: floats to 4 significant digits."""
    return f"{value:.4g}" if isinstance(value, float) else repr(value)


def spec_text(spec: PluginSpec) -> str:
    inner = ", ".join(f"{k}={short(v)}" for k, v in spec.params)
    return f"{spec.name}({inner})" if inner else spec.name


def _role_units(source: Variant, target: Variant, registry: Any) -> list[frozenset[str]]:
    """Roles that change together: joined whenever one plugin of either side fills both."""
    units = [frozenset({r}) for r in ROLES]
    for p in (*source.plugins, *target.plugins):
        claims = registry.plugin_class(p.name).claims
        if len(claims) > 1:
            joined = frozenset().union(*(u for u in units if u & claims))
            units = [u for u in units if not u & claims] + [joined]
    return sorted(units, key=lambda u: min(list(ROLES).index(r) for r in u))


def _evolve(variant: Variant, plugins: list[PluginSpec]) -> Variant:
    return attrs.evolve(variant, name="ablation", plugins=tuple(plugins), description="")


def _replace(
    unit: frozenset[str], new: list[PluginSpec], registry: Any
) -> Callable[[Variant], Variant]:
    def apply(v: Variant) -> Variant:
        out: list[PluginSpec] = []
        for p in v.plugins:
            if registry.plugin_class(p.name).claims & unit:
                out += [n for n in new if n not in out]  # in the place of the first replaced
            else:
                out.append(p)
        return _evolve(v, out)

    return apply


def _drop(name: str) -> Callable[[Variant], Variant]:
    return lambda v: _evolve(v, [p for p in v.plugins if p.name != name])


def _add(spec: PluginSpec) -> Callable[[Variant], Variant]:
    return lambda v: _evolve(v, [*v.plugins, spec])


def _set(names: list[str], param: str, value: Any) -> Callable[[Variant], Variant]:
    return lambda v: _evolve(v, [p.updated(**{param: value}) if p.name in names else p
                                 for p in v.plugins])  # fmt: skip


def path_markdown(
    path: list[AblationStep], instances: int, budget: str, repetitions: int = 1
) -> str:
    """The path as a Markdown table: each step's change and mean gap, with the paired
    Wilcoxon p-value of the step against the configuration before it."""
    from scipy import stats

    runs = f"{instances} instances" + (f" x {repetitions} seeds" if repetitions > 1 else "")
    lines = [f"Ablation path: {runs}, budget {budget}; gap to the optimum in %, p: two-sided "
             "Wilcoxon signed-rank of the step against the one before, over the paired runs "
             "(n/a when no run changed).", "",
             "| step | change | mean gap | tried | p vs previous |", "|---|---|---|---|---|"]  # fmt: skip
    for prev, step in zip([None, *path[:-1]], path, strict=True):
        p = "-"
        if prev is not None:
            d = step.costs - prev.costs
            p = "n/a" if not np.any(d) else f"{stats.wilcoxon(d, zero_method='pratt').pvalue:.2g}"
        lines.append(
            f"| {step.step} | {step.change} | {100 * step.mean:.2f}% | {step.tried} | {p} |"
        )
    return "\n".join(lines) + "\n"


def path_figure(path: list[AblationStep], title: str = ""):
    """Mean gap at each step of the path (top to bottom), with a 95% percentile-bootstrap CI
    of the mean over instances, each step labelled with the change that led to it."""
    from matplotlib.figure import Figure

    means = np.array([100 * s.mean for s in path])
    cis = np.array([[100 * v for v in mean_ci(s.costs)] for s in path])
    y = np.arange(len(path))
    lines = sum(len(textwrap.wrap(s.change, 45)) for s in path)
    fig = Figure(figsize=(7.16, 1.0 + 0.17 * lines + 0.08 * len(path)), layout="constrained")
    ax = fig.add_subplot()
    ax.errorbar(means, y, xerr=[means - cis[:, 0], cis[:, 1] - means], fmt="o", color="black",
                ecolor="0.45", capsize=2, markersize=4)  # fmt: skip
    ax.plot(means, y, color="0.6", linewidth=0.8, zorder=0)
    labels = [textwrap.fill(f"{s.step}. {s.change}", 48, subsequent_indent="   ") for s in path]
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("gap to optimum (%): mean over the runs, 95% bootstrap CI", fontsize=8)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlim(left=0.0)
    ax.grid(axis="x", color="0.9")
    fig.suptitle(textwrap.fill(title or f"Ablation path over {len(path[0].costs)} instances", 100),
                 fontsize=8)  # fmt: skip
    return fig
