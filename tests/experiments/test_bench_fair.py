"""The fair exhaustive baseline (experiments/bench/fair.py) against planning.reference."""

from __future__ import annotations

import pytest

from belief.worlds import Semantics
from experiments.bench.episodes import WRONG_ANCHOR_PENALTY
from experiments.bench.fair import fair_plan
from experiments.bench.families import instances
from experiments.bench.instances import anchoring_domain, problem
from experiments.bench.table1_problems import load
from planning.errors import InvalidProblemError
from planning.grounding import CompiledProblem
from planning.parser import parse_problem
from planning.plan import evaluate
from planning.problem import format_problem
from planning.reference import reference_plan

PLACES = ("r0", "ra", "rb", "rc")
# r0 -> rc costs 9 directly but 2 through ra: no triangle inequality
NON_METRIC = {("r0", "rc"): 9.0, ("rc", "r0"): 9.0}


def _non_metric_text() -> str:
    dist = " ".join(
        f"(distance {a} {b} = {NON_METRIC.get((a, b), 1.0):g})"
        for a in PLACES
        for b in PLACES
        if a != b
    )
    hyps = " ".join(
        f"(h-{r} {w} (mark pi2 = t) (mark-visible-from pi2 = {r}) (anchor g1 = pi1))"
        for r, w in (("ra", 0.05), ("rb", 0.05), ("rc", 0.7))
    )
    return f"""(ptl-problem non-metric
  :domain anchoring
  :objects (r0 ra rb rc pi1 pi2 g1)
  :init ((robot-at = r0) (place r0) (place ra) (place rb) (place rc) {dist}
         (perceived-object pi1) (perceived-object pi2) (symbol g1))
  :hypotheses ({hyps} (h-none 0.2 (mark pi2 = f) (anchor g1 = f)))
  :goal (exists (?x) (nec (anchor g1 = ?x))))"""


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-6 * max(1.0, abs(a))


def test_same_optimum_as_reference_on_the_quick_instances() -> None:
    d = anchoring_domain()
    checked = 0
    for inst in instances(True, 0, d):
        if inst.n_hypotheses > (7 if inst.noise is None else 4):
            continue
        fc = WRONG_ANCHOR_PENALTY if inst.noise is not None else None
        ref = reference_plan(inst.compile(d), failure_cost=fc)
        c = inst.compile(d)
        fair = fair_plan(c, failure_cost=fc)
        assert _same(fair.objective, ref.objective), inst.name
        # the plan (macros expanded into moves) scores what the search found
        ev = evaluate(fair.plan, c)
        penalty = 0.0 if fc is None else fc * (1 - ev.success_probability)
        assert _same(ev.expected_cost + penalty, fair.objective)
        assert fair.stats.nodes < ref.stats.nodes, inst.name
        checked += 1
    assert checked >= 8


def test_routes_through_a_cheaper_detour_on_non_metric_distances() -> None:
    d = anchoring_domain()
    p = problem(_non_metric_text(), d)
    ref = reference_plan(CompiledProblem(d, p, Semantics.PROBABILISTIC))
    fair = fair_plan(CompiledProblem(d, p, Semantics.PROBABILISTIC))
    assert _same(fair.objective, ref.objective)
    # the macro's route: the detour r0 -> ra -> rc (2) instead of the direct move (9)
    assert fair.plan.to_text(pretty=False).startswith("((move ra) (move rc) (look-at pi2)")


def test_depth_bound_is_checked() -> None:
    d = anchoring_domain()
    inst = next(instances(True, 0, d))
    with pytest.raises(InvalidProblemError, match="max_depth"):
        fair_plan(inst.compile(d), max_depth=-1)


def test_table1_problems_load_and_round_trip() -> None:
    domain, probs = load()
    probs = list(probs)
    assert len(probs) >= 50
    for name, p in probs[:10]:
        assert name.startswith("b4-")
        assert parse_problem(format_problem(p), domain=domain) == p
        c = CompiledProblem(domain, p, Semantics.PROBABILISTIC)
        assert c.n_hypotheses == len(p.hypotheses) >= 2
