"""Everything a sweep prints (`report`): the metrics table, the Friedman tests, the
factorial verdicts of an ablation and the verdicts on claims, rendered.
"""

from __future__ import annotations

import pandas as pd

from acokit.experiments.claims import claims_frame, render_claims
from acokit.experiments.factorial import Ablation, render_verdicts
from acokit.experiments.metrics import friedman_summary, summarize, summarize_repetitions
from acokit.experiments.rendering import render, render_friedman


def report(runs: pd.DataFrame, reference: pd.DataFrame | None = None, fmt: str = "markdown",
           layout: str = "metrics", paper: bool = False, ablation: Ablation | None = None,
           claims=(), claims_note: str = "") -> str:  # fmt: skip
    """Everything a sweep prints: the table (Table I metrics with the paired comparisons, and
    the paper's unpaired p-value when ``paper``; or the Table II layout), then in Markdown and
    LaTeX the Friedman test per dataset, the factorial verdicts of ``ablation``, and the
    verdicts on ``claims`` ([`Claim`][acokit.experiments.claims.Claim]s, with
    ``claims_note`` under them). CSV is the table only (machine-readable; the other tables
    are [`friedman_summary`][acokit.experiments.metrics.friedman_summary],
    [`verdicts`][acokit.experiments.factorial.verdicts] and
    [`claims_frame`][acokit.experiments.claims.claims_frame]).

    Args:
        runs: one row per run (a store's runs).
        reference: the ``A*`` rows (default: ``runs.attrs["reference"]``).
        fmt: ``"markdown"``, ``"latex"`` or ``"csv"``.
        layout: ``"metrics"`` or ``"repetitions"``.
        paper: add the paper's unpaired p-value.
        ablation: the factors whose verdicts to add (an
            [`Ablation`][acokit.experiments.factorial.Ablation]), or None.
        claims: the claims to judge.
        claims_note: a line under the claims' verdicts.

    Returns:
        The text.
    """
    if layout == "repetitions":
        parts = [render(summarize_repetitions(runs, reference), fmt)]
    else:
        parts = [render(summarize(runs, reference, paper=paper), fmt)]
        if fmt != "csv":
            parts.append(render_friedman(friedman_summary(runs), fmt))
            if ablation is not None:
                parts.append(render_verdicts(runs, ablation, fmt))
    if claims and fmt != "csv":
        parts.append(render_claims(claims_frame(runs, claims, reference), fmt, claims_note))
    return "\n".join(parts)
