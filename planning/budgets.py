"""The planner's budgets: a wall-clock deadline checked at every long step, and checked values.

A time budget is honoured by a :class:`Deadline` that every step of
:func:`planning.search.plan` which can take long asks (compiling a known state's
ground actions, the bounds' tables, the greedy first plan, each candidate
action's children and their bounds, every expanded belief): once it has
passed, :meth:`Deadline.check` raises :class:`Stopped`, which the planner turns
into its anytime result (the best plan found so far, ``optimal=False``) or, with
no plan yet, :class:`~planning.errors.BudgetExceeded`. The clock is read with
:func:`time.monotonic` (a few tens of nanoseconds a read); a test passes a fake
clock to check the deadline logic without timing anything.

The ``check_*`` functions turn a user's budget, depth or count into a value or
an :class:`~planning.errors.InvalidConfigError` that says what was expected.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from planning.options import check_count, check_time_budget  # the one place of the checks

__all__ = [
    "Deadline",
    "Stopped",
    "check_count",
    "check_time_budget",
]

Clock = Callable[[], float]


class Stopped(Exception):
    """A budget ran out: raised inside the search, never out of :func:`planning.search.plan`."""


class Deadline:
    """A point in time after which :meth:`check` raises :class:`Stopped`.

    Parameters
    ----------
    budget : float or None
        Seconds from now; ``None`` never expires (and never reads the clock).
    clock : callable, optional
        Seconds as a float, monotonic (default :func:`time.monotonic`).
    cpu_clock : callable, optional
        Count the budget in this clock's seconds instead, a clock that never
        runs faster than ``clock`` (:func:`time.thread_time`: the CPU time of
        the thread that plans, which the machine's load does not change; see
        :meth:`cpu`). ``clock`` stays the cheap test at every check (about
        0.2 us a reading, against 2 us for the thread's CPU time): only once its
        deadline has passed is the CPU time read, and the deadline moved on by
        what is left of the budget.
    """

    __slots__ = ("budget", "clock", "cpu_clock", "cpu_start", "end")

    def __init__(
        self, budget: float | None, clock: Clock | None = None, *, cpu_clock: Clock | None = None
    ) -> None:
        self.budget = budget
        self.clock: Clock = time.monotonic if clock is None else clock
        self.cpu_clock = cpu_clock
        self.cpu_start = 0.0 if cpu_clock is None or budget is None else cpu_clock()
        self.end = math.inf if budget is None else self.clock() + budget

    @classmethod
    def cpu(cls, budget: float | None) -> Deadline:
        """A budget of CPU seconds of the calling thread (results do not depend on the load)."""
        return cls(budget, cpu_clock=time.thread_time)

    @property
    def limited(self) -> bool:
        """Whether the deadline can expire at all."""
        return self.end != math.inf

    def _passed(self) -> bool:
        """Whether the budget is spent, the clock's deadline having passed (CPU: else move it)."""
        if self.cpu_clock is None or self.budget is None:
            return True
        left = self.budget - (self.cpu_clock() - self.cpu_start)
        if left <= 0:
            return True
        self.end = self.clock() + left
        return False

    def expired(self) -> bool:
        """Whether the deadline has passed."""
        return self.end != math.inf and self.clock() >= self.end and self._passed()

    def check(self) -> None:
        """Raise :class:`Stopped` once the deadline has passed."""
        if self.end != math.inf and self.clock() >= self.end and self._passed():
            raise Stopped

    def remaining(self) -> float:
        """Seconds left by ``clock`` (``inf`` without a budget, 0 once passed)."""
        if self.end == math.inf:
            return math.inf
        return max(0.0, self.end - self.clock())


NEVER = Deadline(None)
"""A deadline that never expires (the default of every checked step)."""
