"""Success rates of experiment reports with their 95% intervals.

Success rates are binomial proportions over few trials (the paper's rows have 10-25
anchoring operations), where the normal approximation is poor; the Wilson score
interval keeps its coverage there and never leaves [0, 1]. scipy computes it
(:meth:`scipy.stats.BinomTestResult.proportion_ci`); this module adds the argument
checks and the interval of no trials.
"""

from __future__ import annotations

__all__ = ["wilson_interval"]


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes, trials : int
        Counts, ``0 <= successes <= trials``.
    confidence : float
        Confidence level of the two-sided interval, in (0, 1) (default 95%).

    Returns
    -------
    (low, high) : tuple of float
        ``(0, 1)`` when there are no trials; exactly 0 (1) at no (all) successes.

    Raises
    ------
    ValueError
        Counts out of order or a confidence outside (0, 1).

    Examples
    --------
    >>> [round(x, 3) for x in wilson_interval(8, 10)]
    [0.49, 0.943]
    """
    if not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"need a confidence in (0, 1), got {confidence!r}")
    if trials == 0:
        return 0.0, 1.0
    from scipy.stats import binomtest  # about 0.3 s to import: only where intervals are made

    ci = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)
