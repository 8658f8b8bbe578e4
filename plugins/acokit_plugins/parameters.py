"""Parameters that several plugins take, declared once: the PFACO paper's common settings
(Q = 2, rho = 0.2) as defaults, each with one validator and one tuning range."""

import attrs

from acokit.ranges import Float
from acokit.validators import in_range, positive


def rho(log: bool = False):
    """The evaporation rate, 0 < rho < 1 (default 0.2); ``log``: tune it on a log scale."""
    return attrs.field(default=0.2, validator=in_range(0, 1),
                       metadata={"range": Float(0.01, 0.99, log=log)})  # fmt: skip


def deposit_q():
    """The deposit constant Q of ``Q / L`` (default 2)."""
    return attrs.field(default=2.0, validator=positive,
                       metadata={"range": Float(0.1, 10.0, log=True)})  # fmt: skip


def initial_tau0():
    """The constant ``tau0`` of an initial-pheromone rule (default 1)."""
    return attrs.field(default=1.0, validator=positive,
                       metadata={"range": Float(0.01, 10.0, log=True)})  # fmt: skip
