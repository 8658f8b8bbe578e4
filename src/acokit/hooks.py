"""The engine's hook plumbing: a variant's plugins assembled and checked, and the one typed
wrapper (`PhaseHooks`) through which `acokit.colony` calls their phase hooks.
"""

from __future__ import annotations

import inspect
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np
import pluggy

from acokit import hookspecs
from acokit.catalogue import Registry, catalogue
from acokit.construction.parts import WalkPart
from acokit.errors import AcokitError, ConfigError, PluginError
from acokit.kernels import TransitionFactors
from acokit.plugin import ROLES, Plugin
from acokit.problem import ColonyView, Problem
from acokit.variant import Variant
from acokit.walks import Selection, Solution, Walks

_NO_ANTS = np.empty(0, dtype=np.intp)
_NO_WEIGHTS = np.empty(0)

#: Per (plugin class, attribute name): its hookimpl options, None when it is not a hook.
_HOOKIMPL_OPTS: dict[tuple[type, str], Any] = {}


#: Per class: the names of its per-instance slots.
_SLOTS: dict[type, frozenset[str]] = {}


def _slots(cls: type) -> frozenset[str]:
    """Names of the per-instance slots of ``cls`` (attrs classes keep their fields there)."""
    if cls not in _SLOTS:
        _SLOTS[cls] = frozenset(name for c in cls.__mro__ for name in getattr(c, "__slots__", ()))
    return _SLOTS[cls]


class _PluginManager(pluggy.PluginManager):
    """A pluggy manager that remembers, per plugin class, which attributes are hooks.

    Registering a plugin makes pluggy inspect every attribute of the instance statically;
    a colony registers fresh instances of the same classes every run, so the answers are
    cached per class (each caller gets its own copy of the options). Attributes the
    instance holds itself (in its ``__dict__`` or a slot) are always inspected.
    """

    def parse_hookimpl_opts(self, plugin: Any, name: str) -> Any:
        if name in getattr(plugin, "__dict__", ()) or name in _slots(type(plugin)):
            if not inspect.isroutine(getattr(plugin, name, None)):  # a value, not a hook
                return None
            return super().parse_hookimpl_opts(plugin, name)
        key = (type(plugin), name)
        if key not in _HOOKIMPL_OPTS:
            _HOOKIMPL_OPTS[key] = super().parse_hookimpl_opts(plugin, name)
        opts = _HOOKIMPL_OPTS[key]
        return None if opts is None else dict(opts)


#: A hook's call plan: firstresult, then its implementations in call order, each as (index
#: of the plugin in the composition or -1, function, argument names); a function of a
#: plugin index is bound to that colony's instance of the plugin.
_Plan = tuple[bool, list[tuple[int, Callable[..., Any], tuple[str, ...]]]]

#: Per composition (the plugin classes, in order): every hook's plan, or None where an
#: implementation is a wrapper or takes keyword arguments (pluggy then calls every hook).
_PLANS: dict[tuple[type, ...], dict[str, _Plan] | None] = {}


def _manager(plugins: list[Plugin]) -> _PluginManager:
    """A pluggy manager holding ``plugins``: pluggy checks each implementation against its
    spec and orders the implementations."""
    pm = _PluginManager("acokit")
    pm.add_hookspecs(hookspecs)
    for plugin in reversed(plugins):  # pluggy calls last-registered first
        pm.register(plugin, name=plugin.name)
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"plugin '{pm.get_name(exc.plugin)}': {exc}") from None
    return pm


def _plan(pm: _PluginManager, plugins: list[Plugin]) -> dict[str, _Plan] | None:
    """What pluggy would call for each hook of ``pm``, in its order, by plugin position."""
    index = {id(p): i for i, p in enumerate(plugins)}
    plans: dict[str, _Plan] = {}
    for name, caller in vars(pm.hook).items():
        impls = caller.get_hookimpls()
        if any(i.wrapper or i.hookwrapper or getattr(i, "kwargnames", ()) for i in impls):
            return None
        firstresult = bool(caller.spec is not None and caller.spec.opts.get("firstresult"))
        plans[name] = (firstresult, [_entry(i, index) for i in reversed(impls)])
    return plans


def _entry(impl: Any, index: dict[int, int]) -> tuple[int, Callable[..., Any], tuple[str, ...]]:
    function = impl.function
    if getattr(function, "__self__", None) is impl.plugin:  # a method: bound per colony
        return index[id(impl.plugin)], function.__func__, tuple(impl.argnames)
    return -1, function, tuple(impl.argnames)  # a static function: the same for every colony


def _holds_hooks(plugin: Plugin) -> bool:
    """Whether the instance itself holds a hook function (one its class does not show)."""
    names = [*getattr(plugin, "__dict__", ()), *_slots(type(plugin))]
    return any(hasattr(getattr(plugin, n, None), "acokit_impl") for n in names)


class PhaseHooks:
    """The one typed wrapper through which the engine calls phase hooks.

    pluggy validates a composition and orders its implementations the first time a process
    assembles it; later colonies of the same plugin classes bind their own instances to that
    plan and are called in pluggy's order with pluggy's semantics (``firstresult`` stops at
    the first non-None result; otherwise the non-None results, as a list): registering the
    plugins with pluggy again for every run would be a sizeable part of a short run.
    Compositions with wrappers, and plugins that hold hook functions of their own, are
    registered with pluggy every time.
    """

    def __init__(self, plugins: list[Plugin]) -> None:
        self._plugins = plugins
        self._owner = {role: p.name for p in plugins for role in p.claims}
        key = tuple(type(p) for p in plugins)
        cacheable = not any(_holds_hooks(p) for p in plugins)
        if cacheable and key in _PLANS:
            plans = _PLANS[key]
            pm = None if plans is not None else _manager(plugins)
        else:
            pm = _manager(plugins)
            plans = _plan(pm, plugins)
            if cacheable:
                _PLANS[key] = plans
        self._pm = pm  # None when the plan is bound below
        self._calls = None if plans is None else {
            name: (first, [(f if i < 0 else f.__get__(plugins[i]), args) for i, f, args in impls])
            for name, (first, impls) in plans.items()
        }  # fmt: skip

    def _call(self, name: str, **kwargs: Any) -> Any:
        try:
            if self._calls is None:
                assert self._pm is not None  # __init__ keeps the manager when there is no plan
                return getattr(self._pm.hook, name)(**kwargs)
            firstresult, impls = self._calls[name]
            results = []
            for function, argnames in impls:
                result = function(*[kwargs[a] for a in argnames])
                if result is not None:
                    if firstresult:
                        return result
                    results.append(result)
            return None if firstresult else results
        except AcokitError:
            raise
        except Exception as exc:
            raise PluginError(
                f"plugin '{self._culprit(exc)}' raised in {name}: {type(exc).__name__}: {exc}"
            ) from exc

    def _culprit(self, exc: BaseException) -> str:
        for frame, _ in traceback.walk_tb(exc.__traceback__):
            owner = frame.f_locals.get("self")
            for plugin in self._plugins:
                if owner is plugin:
                    return plugin.name
        return "?"

    def _wrong(self, role: str, hook: str, expected: str, got: Any) -> PluginError:
        return PluginError(
            f"plugin '{self._owner.get(role, '?')}' must return {expected} from {hook}: got {got!r}"
        )

    def _edge_array(self, colony: ColonyView, role: str, hook: str) -> np.ndarray:
        shape = (colony.problem.n_nodes, colony.problem.n_slots)
        array = self._call(hook, colony=colony)
        if not isinstance(array, np.ndarray) or array.shape != shape:
            raise self._wrong(
                role, hook, f"an array of shape {shape}", getattr(array, "shape", array)
            )
        array = np.ascontiguousarray(array, dtype=np.float64)
        if not np.isfinite(array).all() or (array < 0).any():
            raise self._wrong(role, hook, "finite values >= 0", "negative or non-finite values")
        return array.copy()

    def initial_pheromone(self, colony: ColonyView) -> np.ndarray:
        return self._edge_array(colony, "initial_pheromone", "acokit_initial_pheromone")

    def heuristic(self, colony: ColonyView) -> np.ndarray:
        return self._edge_array(colony, "heuristic", "acokit_heuristic")

    def initialize(self, colony: ColonyView) -> None:
        self._call("acokit_initialize", colony=colony)

    def construction(self, colony: ColonyView) -> WalkPart:
        rule = self._call("acokit_construction", colony=colony)
        if not isinstance(rule, WalkPart):
            raise self._wrong("construction", "acokit_construction", "an acokit.WalkPart", rule)
        return rule

    def walk_steps(self, colony: ColonyView) -> list[WalkPart]:
        parts = [p for p in self._call("acokit_walk_steps", colony=colony) if p is not None]
        for part in parts:
            if not isinstance(part, WalkPart):
                raise PluginError(
                    f"acokit_walk_steps must return acokit.WalkPart or None: {part!r}"
                )
        return parts

    def transition_factors(self, colony: ColonyView) -> list[TransitionFactors]:
        factors = [
            f for f in self._call("acokit_transition_factors", colony=colony) if f is not None
        ]
        for f in factors:
            if not isinstance(f, TransitionFactors):
                raise PluginError(
                    f"acokit_transition_factors must return acokit.TransitionFactors or None: {f!r}"
                )
        return factors

    def post_walk(self, colony: ColonyView, walks: Walks) -> None:
        self._call("acokit_post_walk", colony=colony, walks=walks)

    def evaporate(self, colony: ColonyView) -> None:
        self._call("acokit_evaporate", colony=colony)

    def deposit_selection(self, colony: ColonyView, walks: Walks) -> Selection:
        """The selection, either form, as a Selection of an intp index array, one float64
        weight per index, and a list of kept (solution, weight) pairs."""
        hook = "acokit_deposit_selection"
        selection = self._call(hook, colony=colony, walks=walks)
        if isinstance(selection, Selection):
            ants = np.asarray(selection.ants, dtype=np.intp).reshape(-1)
            try:
                weights = selection.ant_weights().reshape(-1)
            except ValueError:
                raise self._wrong("deposit_selection", hook, f"{ants.size} weights for "
                                  f"{ants.size} walks", selection.weights) from None  # fmt: skip
            kept = list(selection.solutions)
        else:
            ants, weights, kept = _NO_ANTS, _NO_WEIGHTS, list(selection or ())
        for item in kept:
            if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Solution)):
                raise self._wrong("deposit_selection", hook,
                                  "a Selection or a list of (Solution, weight) pairs", item)  # fmt: skip
        listed = ants.tolist()  # min and max of a short list: faster in Python than numpy
        if listed and not (
            min(listed) >= 0 and max(listed) < walks.success.size and walks.success[ants].all()
        ):  # fmt: skip
            raise self._wrong("deposit_selection", hook, "indices of successful walks", ants)
        return Selection(ants, weights, kept)

    def deposit_amount(
        self, colony: ColonyView, lengths: np.ndarray, turns: np.ndarray
    ) -> np.ndarray:
        hook = "acokit_deposit_amount"
        amounts = self._call(hook, colony=colony, lengths=lengths, turns=turns)
        amounts = np.asarray(amounts, dtype=np.float64) if amounts is not None else None
        if amounts is None or amounts.shape != lengths.shape:
            shape = None if amounts is None else amounts.shape
            raise self._wrong("deposit_amount", hook, f"an array of shape {lengths.shape}", shape)
        if not np.isfinite(amounts).all():
            raise self._wrong("deposit_amount", hook, "finite amounts", amounts)
        return amounts

    def after_deposit(self, colony: ColonyView, walks: Walks) -> None:
        self._call("acokit_after_deposit", colony=colony, walks=walks)


def assemble(variant: Variant, problem: Problem, registry: Registry | None = None) -> list[Plugin]:
    """Fresh plugin instances for one colony, after checking the composition.

    Raises:
        ConfigError: duplicate plugin, two plugins claiming one role, a missing role, or a
            plugin that does not support the problem.
    """
    registry = registry or catalogue()
    plugins = [registry.plugin_class(s.name).from_params(s.kwargs) for s in variant.plugins]
    seen: dict[str, str] = {}
    for plugin in plugins:
        if plugin.problems is not None and problem.kind not in plugin.problems:
            raise ConfigError(
                f"plugin '{plugin.name}' works on {', '.join(sorted(plugin.problems))} problems, "
                f"not on a {problem.kind} problem"
            )
        if plugin.name in seen.values():
            raise ConfigError(f"variant '{variant.name}' lists plugin '{plugin.name}' twice")
        for role in plugin.claims:
            if role in seen:
                raise ConfigError(
                    f"plugins '{seen[role]}' and '{plugin.name}' both claim role '{role}' "
                    f"in variant '{variant.name}'; keep one"
                )
            seen[role] = plugin.name
    missing = [r for r in ROLES if r not in seen]
    if missing:
        offers = {
            r: sorted(n for n, i in registry.plugins.items() if r in i.cls.claims) for r in missing
        }
        text = "; ".join(
            f"'{r}' (e.g. {', '.join(offers[r]) or 'none installed'})" for r in missing
        )
        raise ConfigError(f"variant '{variant.name}' has no plugin for role {text}")
    return plugins
