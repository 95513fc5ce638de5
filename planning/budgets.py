"""The planner's budgets: a deadline checked at every long step, and checked values.

A time budget is honoured by a :class:`Deadline` that every step of
:func:`planning.search.plan` which can take long asks (compiling a known state's
ground actions, the bounds' tables, the greedy first plan, each candidate
action's children and their bounds, every expanded belief): once it has
passed, :meth:`Deadline.check` raises :class:`Stopped`, which the planner turns
into its anytime result (the best plan found so far, ``optimal=False``) or, with
no plan yet, :class:`~planning.errors.BudgetExceeded`. The clock is read with
:func:`time.monotonic` (a few tens of nanoseconds a read); a test passes a fake
clock to check the deadline logic without timing anything.

A *step budget* counts those same checks instead of seconds: ``Deadline(None,
steps=n)`` stops at the ``n``-th checked step. It is deterministic (the same
problem is stopped at the same point on any machine, under any load, in any
process), which a time budget, even of CPU seconds, is not: a plan that comes
within a hair of its time budget is cut on one machine and not on another. The
recovery loop's default is a step budget, with a CPU-time budget far beyond it
as a safety net (:class:`planning.recovery.RecoveryConfig`). Measured on the
planner (``docs/recovery.md``, "Budgets"): 11,000 to 25,000 checked steps per
CPU second, from Table 1's problems to 601 hypotheses.

The ``check_*`` functions turn a user's budget, depth or count into a value or
an :class:`~planning.errors.InvalidConfigError` that says what was expected.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from planning.options import check_count, check_time_budget  # the one place of the checks

__all__ = [
    "AllowanceSpent",
    "Deadline",
    "Stopped",
    "check_count",
    "check_time_budget",
]

Clock = Callable[[], float]


class Stopped(Exception):
    """A budget ran out: raised inside the search, never out of :func:`planning.search.plan`."""


class AllowanceSpent(Stopped):
    """An allowance of :meth:`Deadline.allowance` ran out (the budget itself did not)."""


class Deadline:
    """A point in time, or a count of checked steps, past which :meth:`check` raises.

    What it raises is :class:`Stopped`, which the planner turns into its anytime result.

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
    steps : int, optional
        A deterministic budget as well: the ``steps``-th call of :meth:`check`
        (or :meth:`expired`) stops (see the module text). ``None``: no step
        budget. Checked by :func:`~planning.options.check_count` (>= 1).

    Attributes
    ----------
    spent : str or None
        Which budget ran out, once one has: ``"step"`` or ``"time"``.
    """

    __slots__ = (
        "budget",
        "checks",
        "clock",
        "cpu_clock",
        "cpu_start",
        "end",
        "left",
        "spent",
        "steps",
    )

    def __init__(
        self,
        budget: float | None,
        clock: Clock | None = None,
        *,
        cpu_clock: Clock | None = None,
        steps: int | None = None,
    ) -> None:
        self.budget = budget
        self.clock: Clock = time.monotonic if clock is None else clock
        self.cpu_clock = cpu_clock
        self.cpu_start = 0.0 if cpu_clock is None or budget is None else cpu_clock()
        self.end = math.inf if budget is None else self.clock() + budget
        self.steps = check_count(steps, "steps", minimum=1)
        self.left = math.inf if self.steps is None else self.steps
        self.spent: str | None = None
        self.checks = 0  # checked steps so far (what an allowance is measured in)

    @classmethod
    def cpu(cls, budget: float | None, *, steps: int | None = None) -> Deadline:
        """A budget of CPU seconds of the calling thread (results do not depend on the load)."""
        return cls(budget, cpu_clock=time.thread_time, steps=steps)

    @property
    def limited(self) -> bool:
        """Whether the deadline can expire at all."""
        return self.end != math.inf or self.steps is not None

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
        """Whether the deadline has passed (a checked step of the step budget)."""
        if self.spent is not None:
            return True
        self.checks += 1
        self.left -= 1
        if self.left < 0:
            self.spent = "step"
        elif self.end != math.inf and self.clock() >= self.end and self._passed():
            self.spent = "time"
        return self.spent is not None

    @contextmanager
    def allowance(self, steps: int) -> Iterator[None]:
        """Within the block, at most ``steps`` more checked steps, beside the budget itself.

        When the allowance runs out first, :class:`AllowanceSpent` leaves the
        block and the deadline goes on as if the block had taken ``steps``
        steps: the budget is not spent. When the budget runs out first,
        :class:`Stopped` leaves it as usual.
        """
        saved = self.left
        if steps >= saved:  # the budget binds first anyway
            yield
            return
        self.left = steps
        try:
            yield
        except Stopped:
            if self.spent != "step" or saved - steps <= 0:
                raise
            self.spent = None
            self.left = saved - steps
            raise AllowanceSpent from None
        self.left = saved - (steps - self.left)

    def check(self) -> None:
        """Raise :class:`Stopped` once the deadline has passed (a step of the step budget)."""
        if self.expired():
            raise Stopped

    def remaining(self) -> float:
        """Seconds left by ``clock`` (``inf`` without a time budget, 0 once passed)."""
        if self.spent is not None:
            return 0.0
        if self.end == math.inf:
            return math.inf
        return max(0.0, self.end - self.clock())


NEVER = Deadline(None)
"""A deadline that never expires (the default of every checked step)."""
