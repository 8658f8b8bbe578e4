"""Run budgets and the plain values beneath the experiment spec, its runner and its tables:
a module that imports no other module of the experiments package, so each of them can use it
without reaching up."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from acokit.errors import ConfigError
from acokit.limits import MAX_ITERATIONS
from acokit.solving import is_seconds

_BUDGET = re.compile(r"^\s*(\d+)\s*-\s*(\d+)\s*$")
#: The start and goal columns of a TSP run (a tour has neither).
NO_POINT = (-1, -1)

#: Iterations allowed to a run budgeted in CPU seconds only: a cap that never ends such a run in
#: practice (as the tuner's seconds budgets), small enough for the per-iteration histories.
CPU_BUDGET_ITERATIONS = 100_000
#: What a budget may limit besides the ants per iteration, in label order.
BUDGET_KEYS = ("ants", "iterations", "cpu_s", "evaluations", "ant_steps")
_UNITS = {"iterations": "iterations", "cpu_s": "CPU s", "evaluations": "evaluations",
          "ant_steps": "ant-steps"}  # fmt: skip
_LABEL_PART = re.compile(r"^(?:(\d+)|cpu(\d+(?:\.\d*)?)s|(\d+)evals|(\d+)steps)$")


@attrs.frozen
class Budget:
    """What one run may spend: ``ants`` per iteration and, for as long as the first limit
    allows, ``iterations``, ``cpu_s`` CPU seconds (the run's thread), ``evaluations`` (walks
    constructed) and ``ant_steps`` (moves plus backtracks). ``"30-20"`` is 30 ants for 20
    iterations; ``Budget(30, cpu_s=0.5)`` 30 ants for 0.5 CPU seconds.

    A run stops at the end of the iteration that reaches a limit. Limits other than
    iterations make the number of iterations a cap (`max_iterations`): ``evaluations`` and
    ``ant_steps`` imply one (every iteration makes ``ants`` walks of at least one step), a
    CPU budget alone gets `CPU_BUDGET_ITERATIONS`. A CPU budget makes results depend on the
    machine's speed and load; the others do not.
    """

    ants: int
    iterations: int | None = None
    cpu_s: float | None = None
    evaluations: int | None = None
    ant_steps: int | None = None

    @property
    def label(self) -> str:
        """``"30-20"``; other limits as ``"30-cpu0.5s"``, ``"30-600evals"``, ``"30-5000steps"``
        (the ``budget`` column and the tables' configuration names: ``PFACO-30-600evals``)."""
        parts = [str(self.ants)]
        if self.iterations is not None:
            parts.append(str(self.iterations))
        if self.cpu_s is not None:
            parts.append(f"cpu{np.format_float_positional(self.cpu_s, trim='-')}s")  # no "e-5"
        if self.evaluations is not None:
            parts.append(f"{self.evaluations}evals")
        if self.ant_steps is not None:
            parts.append(f"{self.ant_steps}steps")
        return "-".join(parts)

    @property
    def kind(self) -> str:
        """What limits the run: ``"iterations"``, ``"cpu_s"``, ``"evaluations"`` or
        ``"ant_steps"``, joined by ``"+"`` when several do."""
        return "+".join(k for k in BUDGET_KEYS[1:] if getattr(self, k) is not None)

    def describe(self) -> str:
        """In words, for tables and figures: ``"30 ants x 20 iterations"``,
        ``"30 ants, 0.5 CPU s"``, ``"30 ants, 600 evaluations"``."""
        limits = [f"{getattr(self, k):g} {_UNITS[k]}" for k in BUDGET_KEYS[1:]
                  if getattr(self, k) is not None]  # fmt: skip
        if self.kind == "iterations":
            return f"{self.ants} ants x {self.iterations} iterations"
        return f"{self.ants} ants, " + ", ".join(limits)

    @property
    def max_iterations(self) -> int:
        """The iterations a run is given: ``iterations``, or the fewest that any other
        limit can need (``ceil(evaluations / ants)``, ``ceil(ant_steps / ants)``), or
        `CPU_BUDGET_ITERATIONS` for a CPU budget alone."""
        caps = [self.iterations] if self.iterations is not None else []
        caps += [-(-n // self.ants) for n in (self.evaluations, self.ant_steps) if n is not None]
        return min(caps) if caps else CPU_BUDGET_ITERATIONS

    def limits(self) -> dict[str, Any]:
        """The run's keyword arguments beside ants and iterations (`acokit.solve`)."""
        return {"cpu_s": self.cpu_s, "evaluations": self.evaluations,
                "ant_steps": self.ant_steps}  # fmt: skip

    def size(self) -> tuple[int, float, int]:
        """A sort key: by kind (iterations, evaluations, ant-steps, CPU), then by how much
        they allow, then by ants."""
        order = {"iterations": 0, "evaluations": 1, "ant_steps": 2, "cpu_s": 3}
        kind = self.kind.split("+")[0]
        amount = {"iterations": self.ants * (self.iterations or 0), "evaluations": self.evaluations,
                  "ant_steps": self.ant_steps, "cpu_s": self.cpu_s}[kind]  # fmt: skip
        return order[kind], float(amount or 0), self.ants

    @classmethod
    def from_label(cls, label: str) -> Budget:
        """The budget a `label` names (``"30-20"``, ``"30-cpu0.5s"``, ...)."""
        ants, *rest = str(label).split("-")
        fields: dict[str, Any] = {}
        for part in rest:
            m = _LABEL_PART.match(part)
            if not m or not ants.isdigit():
                raise ConfigError(f"not a budget label: {label!r}")
            its, cpu, evals, steps = m.groups()
            key, value = next((k, v) for k, v in zip(BUDGET_KEYS[1:], (its, cpu, evals, steps),
                                                     strict=True) if v is not None)  # fmt: skip
            fields[key] = float(value) if key == "cpu_s" else int(value)
        return cls.parse({"ants": int(ants), **fields}) if rest else cls.parse(label)

    @classmethod
    def parse(cls, value: Any) -> Budget:
        """From ``"ANTS-ITERATIONS"``, ``[ants, iterations]`` or a table of `BUDGET_KEYS`
        (``{ ants = 30, cpu_s = 0.5 }``)."""
        if isinstance(value, Budget):
            return value
        if isinstance(value, Mapping):
            return cls._from_mapping(value)
        if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2:
            ants, iterations = value
        else:
            m = _BUDGET.match(str(value))
            if not m:
                raise ConfigError(
                    f"experiment spec key 'budgets': {value!r} is not ANTS-ITERATIONS "
                    f"(whole numbers >= 1, e.g. '15-10' or '30-20') or a table such as "
                    f"{{ ants = 30, cpu_s = 0.5 }}"
                )
            ants, iterations = int(m.group(1)), int(m.group(2))
        if (
            not (isinstance(ants, int) and isinstance(iterations, int))
            or ants < 1
            or iterations < 1
        ):
            raise ConfigError(
                f"experiment spec key 'budgets': budget {value!r} needs ants >= 1 and "
                f"iterations >= 1 (e.g. '15-10' or '30-20')"
            )
        if iterations > MAX_ITERATIONS:
            raise ConfigError(f"experiment spec key 'budgets': budget {value!r} has more than "
                              f"{MAX_ITERATIONS} iterations")  # fmt: skip
        return cls(ants, iterations)

    @classmethod
    def _from_mapping(cls, value: Mapping[str, Any]) -> Budget:
        where = "experiment spec key 'budgets'"
        unknown = sorted(set(value) - set(BUDGET_KEYS))
        if unknown or "ants" not in value or not set(value) - {"ants"}:
            raise ConfigError(
                f"{where}: a budget table has 'ants' and one or more of "
                f"{', '.join(BUDGET_KEYS[1:])} (e.g. {{ ants = 30, evaluations = 600 }}): "
                f"{dict(value)!r}"
            )
        fields: dict[str, Any] = {}
        for key in BUDGET_KEYS:
            v = value.get(key)
            if v is None:
                continue
            if key == "cpu_s":
                if not is_seconds(v):
                    raise ConfigError(f"{where}: 'cpu_s' must be a number of CPU seconds > 0: "
                                      f"{v!r}")  # fmt: skip
                v = float(v)
            elif not is_whole(v) or v < 1:
                raise ConfigError(f"{where}: '{key}' must be a whole number >= 1: {v!r}")
            elif key == "iterations" and v > MAX_ITERATIONS:
                raise ConfigError(f"{where}: budget {dict(value)!r} has more than "
                                  f"{MAX_ITERATIONS} iterations")  # fmt: skip
            fields[key] = v
        budget = cls(**fields)
        if budget.max_iterations > MAX_ITERATIONS:
            raise ConfigError(f"{where}: budget {dict(value)!r} needs more than {MAX_ITERATIONS} "
                              f"iterations")  # fmt: skip
        return budget


def is_whole(value: Any) -> bool:
    """Whether ``value`` is an int (a bool, which Python counts as one, is not)."""
    return isinstance(value, int) and not isinstance(value, bool)
