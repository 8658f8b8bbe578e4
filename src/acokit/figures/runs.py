"""The runs table that the figures of experiment results draw from."""

from __future__ import annotations

from typing import Any

import pandas as pd

from acokit.errors import ConfigError


def runs_frame(results: Any) -> pd.DataFrame:
    """``results`` itself when it is a runs table, one row per run.

    Args:
        results: a pandas DataFrame, such as `acokit.experiments.load_results` reads from a
            results store.

    Returns:
        The DataFrame.

    Raises:
        ConfigError: ``results`` is no DataFrame.
    """
    if not isinstance(results, pd.DataFrame):
        raise ConfigError("results must be a pandas DataFrame of runs "
                          "(acokit.experiments.load_results reads one from a results store): "
                          f"got {type(results).__name__}")  # fmt: skip
    return results
