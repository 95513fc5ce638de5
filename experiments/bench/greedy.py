"""The greedy probability-per-cost index (Blackwell's rule), as a conditional plan.

Classical search theory (Blackwell, cited by Chew 1967): to find one object at
least expected cost, inspect next the box with the largest ratio of detection
probability to inspection cost. Generalized to the compiled anchoring
problems: from a belief, every sensing action here, and every move followed by
a sensing action there, is scored by the probability that its outcome makes
the goal hold (the anchor is decided) divided by its cost (move plus
observation). When no single step can decide (noisy sensors), the score is the
mutual information between world and outcome per unit of cost. The plan is
built for every outcome, so its exact expected cost comes from
:func:`planning.plan.evaluate`, as for the other offline planners.
"""

from __future__ import annotations

import time

from belief.worlds import FloatArray, belief_key
from experiments.bench.fair import plan_result
from planning.errors import NoPlanError
from planning.grounding import CompiledProblem, GroundAction
from planning.plan import evaluate
from planning.progression import progress, successors
from planning.search import PlanResult, SearchStats, _info, _Node, build_plan

__all__ = ["greedy_index_plan"]

_Step = tuple[tuple[int, float, float], GroundAction | None, GroundAction]


def greedy_index_plan(compiled: CompiledProblem, max_depth: int | None = None) -> PlanResult:
    """The plan of the greedy index rule (see the module docstring).

    Raises
    ------
    NoPlanError
        The rule finds no sensing action that helps, or runs past the depth bound.
    """
    t0 = time.perf_counter()
    c = compiled
    sem = c.semantics
    depth0 = max_depth if max_depth is not None else 2 * c.n_hypotheses + 2
    memo: dict[tuple[int, bytes, int], _Node | None] = {}
    count = [0]

    def score(ga: GroundAction, w: FloatArray, extra: float) -> tuple[int, float, float] | None:
        outs = successors(w, ga, sem)
        if len(outs) < 2:
            return None
        cost = max(ga.cost + extra, 1e-9)
        decisive = sum(p for o, p, post in outs if c.known(ga.next_known[o]).goal.holds(post))
        if decisive > 0:
            return (1, decisive / cost, -cost)
        return (0, _info(ga, w) / cost, -cost)

    def go(k: int, w: FloatArray, d: int) -> _Node | None:
        ks = c.known(k)
        if ks.goal.holds(w):
            decs = tuple(x for x in ks.decisions if all(t.holds(w) for t in x.tests))
            return _Node(None, (), decs)
        if d <= 0:
            return None
        key = (*belief_key(k, w), d)
        if key in memo:
            return memo[key]
        count[0] += 1
        best: _Step | None = None
        for ga in ks.actions:
            if ga.tests and not all(t.holds(w) for t in ga.tests):
                continue
            s = score(ga, w, 0.0)
            if s is not None and (best is None or s > best[0]):
                best = (s, None, ga)
            nxt = ga.next_known
            if len(nxt) == 1 and nxt[0] != k:  # a move: then the best sensing action there
                wm = w if ga.transitions is None else progress(w, ga, 0, sem)[1]
                for g2 in c.known(nxt[0]).actions:
                    if g2.tests and not all(t.holds(wm) for t in g2.tests):
                        continue
                    s2 = score(g2, wm, ga.cost)
                    if s2 is not None and (best is None or s2 > best[0]):
                        best = (s2, ga, g2)
        node: _Node | None = None
        if best is not None:
            _, move, sense = best
            if move is not None and move.transitions is not None:
                w = progress(w, move, 0, sem)[1]
            kids: list[tuple[int, _Node]] = []
            for o, _p, post in successors(w, sense, sem):
                sub = go(sense.next_known[o], post, d - (2 if move else 1))
                if sub is None:
                    kids = []
                    break
                kids.append((o, sub))
            if kids:
                node = _Node(sense, tuple(kids))
                if move is not None:
                    node = _Node(move, ((0, node),))
        memo[key] = node
        return node

    root = go(c.initial_known, c.prior, depth0)
    if root is None:
        raise NoPlanError("the greedy index rule reaches no goal within the depth bound")
    plan = build_plan(c, root)
    ev = evaluate(plan, c)
    stats = SearchStats(count[0], 0, 0, len(memo), time.perf_counter() - t0)
    plan = plan.with_metrics(ev.expected_cost, ev.success_probability)
    return plan_result(
        plan, ev, ev.expected_cost, ev.expected_cost, False, sem, stats, False, depth0
    )
