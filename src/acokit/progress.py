"""Progress lines for long runs (``acokit solve`` on large maps, figure commands)."""

from __future__ import annotations

import time
from collections.abc import Callable

from acokit.colony import Colony
from acokit.walks import Walks

Progress = Callable[[str], None]


class IterationProgress:
    """``on_iteration`` callback reporting a long run's progress, at most every ``every_s``
    seconds (a run shorter than that reports nothing).

    Args:
        progress: receives each line (e.g. ``print``).
        label: what the line names first (the variant and the instance).
        every_s: the least time between two lines, in seconds.
        clock: the time source, in seconds (a test passes a fake one).
    """

    def __init__(self, progress: Progress, label: str, every_s: float = 2.0,
                 clock: Callable[[], float] = time.monotonic) -> None:  # fmt: skip
        self.progress, self.label, self.every_s, self.clock = progress, label, every_s, clock
        self.last = clock()

    def __call__(self, colony: Colony, walks: Walks) -> None:
        now = self.clock()
        if now - self.last < self.every_s:
            return
        self.last = now
        best = f"{colony.best.length:.3f}" if colony.best is not None else "no path yet"
        self.progress(f"{self.label}: iteration {colony.iteration + 1}/{colony.n_iterations}, "
                      f"best {best}")  # fmt: skip
