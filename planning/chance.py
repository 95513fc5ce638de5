"""Chance-constrained plans: minimum expected cost subject to a success-probability threshold.

Paper §4 and PTLplan's threshold semantics: a plan is acceptable when its
probability of success reaches a threshold ``theta``; branches too unlikely
to be worth the cost may be closed as ``:fail`` without reaching the goal
("give up"). Unlike :mod:`planning.search`, where every leaf must reach the
goal, the constraint is on the whole plan, so it does not decompose into
independent branch optima: this module computes, for every belief, the
Pareto front of (expected cost, success probability) over its sub-plans
(exhaustively, with memoization and dominance pruning) and picks at the root
the cheapest point with success >= ``theta``. It is exact and meant for
small problems (its cost grows like the reference planner's).
"""

from __future__ import annotations

import time

from belief.worlds import FloatArray, Semantics, belief_key
from planning.budgets import check_count
from planning.errors import InvalidProblemError, NoPlanError
from planning.grounding import CompiledProblem
from planning.plan import evaluate
from planning.progression import successors
from planning.search import (
    _GIVE_UP,
    PlanResult,
    SearchStats,
    _leaf_of,
    _Node,
    _unchanged,
    build_plan,
)

__all__ = ["chance_constrained_plan", "pareto_front"]

Point = tuple[float, float, _Node]


def _order(x: tuple[float, float, object]) -> tuple[float, float]:
    """Sort key: cost up, success down, equal within 1e-9 (then insertion order)."""
    return (round(x[0], 9), -round(x[1], 9))


def _prune(points: list[Point]) -> list[Point]:
    """Keep the points no other point beats in both cost (lower) and success (higher)."""
    points.sort(key=_order)  # stable: declaration order breaks ties
    out: list[Point] = []
    best = -1.0
    for c, s, n in points:
        if s > best + 1e-12:
            out.append((c, s, n))
            best = s
    return out


def pareto_front(
    compiled: CompiledProblem, max_depth: int | None = None
) -> tuple[list[Point], SearchStats]:
    """The (expected cost, success probability) Pareto front of the initial belief."""
    if compiled.semantics is not Semantics.PROBABILISTIC:
        raise InvalidProblemError("chance-constrained planning needs the probabilistic semantics")
    max_depth = check_count(max_depth, "max_depth")
    t0 = time.perf_counter()
    depth = max_depth if max_depth is not None else 2 * compiled.n_hypotheses + 2
    memo: dict[tuple[int, bytes, int], list[Point]] = {}
    count = [0]

    def front(k: int, w: FloatArray, d: int) -> list[Point]:
        ks = compiled.known(k)
        if ks.goal.holds(w):
            cost, leaf = _leaf_of(ks, w, None)
            content = ks.goal.content(w)
            s = 1.0 if content is None else float(w[content].sum() / w.sum())
            return _prune([(cost, s, leaf), (0.0, 0.0, _GIVE_UP)])
        key = (*belief_key(k, w), d)
        hit = memo.get(key)
        if hit is not None:
            return hit
        count[0] += 1
        pts: list[Point] = [(0.0, 0.0, _GIVE_UP)]
        if d > 0:
            for ga in ks.actions:
                if not all(t.holds(w) for t in ga.tests):
                    continue
                outs = successors(w, ga, compiled.semantics)
                if _unchanged(ga, outs, k, key[1]):
                    continue
                acc: list[tuple[float, float, tuple[tuple[int, _Node], ...]]] = [(ga.cost, 0.0, ())]
                for o, p, post in outs:
                    sub = front(ga.next_known[o], post, d - 1)
                    merged = [
                        (c + p * c2, s + p * s2, (*kids, (o, n2)))
                        for c, s, kids in acc
                        for c2, s2, n2 in sub
                    ]
                    merged.sort(key=_order)
                    acc = []
                    best = -1.0
                    for c, s, kids in merged:
                        if s > best + 1e-12:
                            acc.append((c, s, kids))
                            best = s
                for c, s, kids in acc:
                    pts.append((c, s, _Node(ga, tuple(sorted(kids, key=lambda x: x[0])))))
        res = _prune(pts)
        memo[key] = res
        return res

    try:
        pts = front(compiled.initial_known, compiled.prior, depth)
    except RecursionError:  # exhaustive and recursive: meant for small problems
        raise InvalidProblemError(
            f"the problem is too deep for the exhaustive chance-constrained planner "
            f"(depth bound {depth}, {compiled.n_hypotheses} hypotheses): lower max_depth, or use "
            "planning.search.plan with failure_cost"
        ) from None
    return pts, SearchStats(count[0], 0, 0, len(memo), time.perf_counter() - t0)


def chance_constrained_plan(
    compiled: CompiledProblem, success_threshold: float, max_depth: int | None = None
) -> PlanResult:
    """The cheapest plan whose success probability is at least ``success_threshold``.

    Leaves either reach the goal (with the compiled confidence, and then
    count their probability of being right) or give up (``:fail``, success
    0, no cost).

    Raises
    ------
    NoPlanError
        When no plan within the depth bound reaches the threshold (the reason
        gives the best success probability found).
    """
    if not 0.0 <= success_threshold <= 1.0:
        raise InvalidProblemError(f"success threshold must be in [0, 1], got {success_threshold}")
    pts, stats = pareto_front(compiled, max_depth)
    for _, s, node in pts:
        if s >= success_threshold - 1e-9:
            plan = build_plan(compiled, node)
            ev = evaluate(plan, compiled)
            plan = plan.with_metrics(ev.expected_cost, ev.success_probability)
            return PlanResult(
                plan, ev.expected_cost, ev.worst_case_cost, ev.success_probability,
                ev.expected_cost, ev.expected_cost, True, compiled.semantics, stats,
            )  # fmt: skip
    best = max(s for _, s, _ in pts)
    raise NoPlanError(
        f"no plan reaches success probability {success_threshold:g} within the depth bound "
        f"(the best plan found succeeds with probability {best:.4g})"
    )
