"""A plain exhaustive memoized expectimin: the reference the optimized planner is checked against.

Paper §4 defines the search space (belief states, actions, observation
branches); this module searches all of it, without bounds, pruning or
control rules: ``V(b, d) = decision costs`` when the goal holds in ``b``,
otherwise ``min_a c(a) + sum_o P(o) V(b_o, d - 1)`` (``max_o`` in the
possibilistic semantics) over every applicable action, memoized on the
belief and the remaining depth ``d``. With a failure cost ``L`` (see
:mod:`planning.search`) every belief may also be closed as ``:fail`` for
``L``, a goal leaf pays ``L`` times its probability of being wrong, and is
one option beside observing more (unless it cannot be wrong).
Ties go to the first action in declaration order, as in :mod:`planning.search`.
It is exponential (about x10 per three hypotheses in the noise-free mark
family, see ``docs/planning.md``); use it on small problems, in tests and
benchmarks.
"""

from __future__ import annotations

import time

from belief.worlds import FloatArray, Semantics, belief_key
from planning.errors import InvalidProblemError, NoPlanError
from planning.grounding import CompiledProblem
from planning.plan import evaluate
from planning.progression import successors
from planning.search import (
    PlanResult,
    SearchStats,
    _Node,
    _objective,
    build_plan,
    check_failure_cost,
    close_now,
)

__all__ = ["reference_plan"]

_INF = float("inf")


def reference_plan(
    compiled: CompiledProblem, max_depth: int | None = None, failure_cost: float | None = None
) -> PlanResult:
    """The optimal plan by exhaustive memoized expectimin.

    Parameters
    ----------
    compiled : CompiledProblem
    max_depth : int, optional
        Actions per branch (default ``2 n + 2`` as in :class:`planning.search.Planner`).
    failure_cost : float, optional
        Minimize ``E[cost] + failure_cost * (1 - P(success))`` (probabilistic only).

    Raises
    ------
    NoPlanError
        No plan within the depth bound.
    InvalidProblemError
        A search deeper than Python's recursion limit allows (this exhaustive
        search recurses; :mod:`planning.search` does not).
    """
    lam = check_failure_cost(failure_cost, compiled.semantics)
    t0 = time.perf_counter()
    depth = max_depth if max_depth is not None else 2 * compiled.n_hypotheses + 2
    memo: dict[tuple[int, bytes, int], tuple[float, _Node | None]] = {}
    prob = compiled.semantics is Semantics.PROBABILISTIC
    counter = [0]

    def value(k: int, w: FloatArray, d: int) -> tuple[float, _Node | None]:
        ks = compiled.known(k)
        shut = close_now(ks, w, lam)
        now: tuple[float, _Node | None] = (_INF, None) if shut is None else shut[:2]
        if (shut is not None and shut[2]) or d == 0:
            return now
        key = (*belief_key(k, w), d)
        hit = memo.get(key)
        if hit is not None:
            return hit
        counter[0] += 1
        best = now
        for ga in ks.actions:
            if not all(t.holds(w) for t in ga.tests):
                continue
            total = 0.0
            kids = []
            for o, p, post in successors(w, ga, compiled.semantics):
                v, node = value(ga.next_known[o], post, d - 1)
                if node is None:
                    total = _INF
                    break
                total = total + p * v if prob else max(total, v)
                kids.append((o, node))
            q = ga.cost + total
            if q < best[0] - 1e-9 * max(1.0, abs(q)):
                best = (q, _Node(ga, tuple(kids)))
        memo[key] = best
        return best

    try:
        _v, node = value(compiled.initial_known, compiled.prior, depth)
    except RecursionError:  # exhaustive and recursive: meant for small problems
        raise InvalidProblemError(
            f"the problem is too deep for the exhaustive reference planner (depth bound "
            f"{depth}, {compiled.n_hypotheses} hypotheses): lower max_depth, or use "
            "planning.search.plan"
        ) from None
    stats = SearchStats(counter[0], 0, 0, len(memo), time.perf_counter() - t0)
    if node is None:
        raise NoPlanError(f"no plan reaches the goal within {depth} actions per branch")
    plan = build_plan(compiled, node)
    ev = evaluate(plan, compiled)
    plan = plan.with_metrics(ev.expected_cost, ev.success_probability)
    obj = _objective(ev, compiled.semantics, lam)
    return PlanResult(
        plan,
        ev.expected_cost,
        ev.worst_case_cost,
        ev.success_probability,
        obj,
        obj,
        True,
        compiled.semantics,
        stats,
    )
