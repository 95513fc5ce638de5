"""Checks of the numbers and names a user gives the planner (typed errors, never a wrong answer).

A NaN, an infinity or a negative count would otherwise be accepted silently: a NaN time
budget compares false with every clock reading, so the search never stops on it, and a
negative depth makes the search report "no plan reaches the goal" for a problem that has
one. Each check raises :class:`~planning.errors.InvalidConfigError` (a ``ValueError`` too)
naming the option and the value.
"""

from __future__ import annotations

import math
import numbers

from belief.worlds import Semantics
from planning.errors import InvalidConfigError

__all__ = [
    "check_count",
    "check_search_options",
    "check_seconds",
    "check_semantics",
    "check_time_budget",
]


def check_semantics(value: object, what: str = "semantics") -> Semantics:
    """``value`` as a :class:`~belief.worlds.Semantics`: a member, or its name as a string."""
    if isinstance(value, Semantics):
        return value
    if isinstance(value, str):
        try:
            return Semantics(value)
        except ValueError:
            pass
    known = ", ".join(repr(s.value) for s in Semantics)
    raise InvalidConfigError(f"{what} = {value!r} is not one of {known} (or a Semantics member)")


def check_count(value: object, what: str, *, minimum: int = 0, none: bool = True) -> int | None:
    """``value`` as a whole number ``>= minimum`` (``None`` passes when ``none``).

    Integral numpy and Python integers are accepted; bools, floats (even ``2.0``:
    a budget of expansions is counted, not measured), NaN and infinities are not.
    """
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidConfigError(
            f"{what} must be a whole number >= {minimum}"
            + (" or None" if none else "")
            + f", got {value!r}"
        )
    n = int(value)
    if n < minimum:
        raise InvalidConfigError(f"{what} must be a whole number >= {minimum}, got {value!r}")
    return n


def check_seconds(value: object, what: str) -> float | None:
    """``value`` as a finite number of seconds ``> 0`` (``None`` stays ``None``)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidConfigError(f"{what} must be a number of seconds, got {value!r}")
    x = float(value)
    if not (math.isfinite(x) and x > 0):
        raise InvalidConfigError(f"{what} must be a finite number of seconds > 0, got {value!r}")
    return x


def check_time_budget(value: object, what: str = "time_budget") -> float | None:
    """A time budget: ``None`` (no budget) or a finite number of seconds ``> 0``."""
    return check_seconds(value, what)


def check_search_options(
    max_depth: object, node_budget: object, time_budget: object
) -> tuple[int | None, int | None, float | None]:
    """The search's depth bound and budgets, checked (see the module text)."""
    return (
        check_count(max_depth, "max_depth"),
        check_count(node_budget, "node_budget", minimum=1),
        check_seconds(time_budget, "time_budget"),
    )
