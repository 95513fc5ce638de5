"""Small statistics for experiment reports: success rates with 95% intervals, medians.

Success rates are binomial proportions over few trials (the paper's rows have 10-25
anchoring operations), where the normal approximation is poor; the Wilson score
interval keeps its coverage there and never leaves [0, 1].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["Z95", "median", "wilson_interval"]

Z95 = 1.959963984540054
"""The standard normal 97.5% quantile."""


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes, trials : int
        Counts, ``0 <= successes <= trials``.
    z : float
        Normal quantile (default: 95% two-sided).

    Returns
    -------
    (low, high) : tuple of float
        ``(0, 1)`` when there are no trials.

    Examples
    --------
    >>> [round(x, 3) for x in wilson_interval(8, 10)]
    [0.49, 0.943]
    """
    if not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denom = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)  # exact ends, no 0.9999...
    return low, high


def median(values: Sequence[float]) -> float:
    """The median, or NaN for no values."""
    if not values:
        return math.nan
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
