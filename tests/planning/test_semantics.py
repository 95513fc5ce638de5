"""Possibilistic and threshold semantics, control-rule pruning, anytime mode, plan evaluation."""

from __future__ import annotations

import pytest

from belief.worlds import Semantics
from experiments.bench import instances as inst
from planning.errors import BudgetExceeded, NoPlanError
from planning.grounding import CompiledProblem
from planning.parser import parse_problem
from planning.plan import InvalidPlanError, evaluate
from planning.plan_text import parse_plan
from planning.reference import reference_plan
from planning.search import Planner, plan

from .conftest import MARK


def _skewed(domain, weights):
    text = MARK.read_text()
    for name, w in zip(("h1-r1_2 1", "h1-r1_3 1", "h1-r1_4 1", "h3 1"), weights, strict=True):
        text = text.replace(f"({name} ", f"({name.split()[0]} {w} ")
    return parse_problem(text, "skewed.ptl", domain)


def test_threshold_lets_the_plan_skip_an_unlikely_hypothesis(domain):
    # The mark is almost never visible from r1_4: with P >= 0.95 the planner
    # may anchor without looking from there; with certainty it must look.
    p = _skewed(domain, (0.6, 0.37, 0.03, 0.4))
    strict = plan(domain, p)
    loose = plan(domain, p, confidence=0.9)
    assert strict.success_probability == pytest.approx(1.0)
    assert loose.expected_cost < strict.expected_cost
    assert 0.9 <= loose.success_probability < 1.0
    assert "(move r1_4)" not in str(loose.plan)
    ref = reference_plan(CompiledProblem(domain, p, confidence=0.9))
    assert ref.plan == loose.plan


def test_every_leaf_meets_the_confidence_on_noisy_sensing():
    d, n = inst.anchoring_domain(), inst.noisy_camera(0.1, 0.02)
    p = parse_problem(MARK.read_text(), "mark.ptl", d)
    res = plan(d, p, confidence=0.8, max_depth=8, noise=n)
    c = CompiledProblem(d, p, confidence=0.8, noise=n)
    assert evaluate(res.plan, c).goal_reached
    assert res.success_probability >= 0.8
    with pytest.raises(NoPlanError):
        plan(d, p, confidence=1.0, max_depth=6, noise=n)


def test_possibilistic_nec_needs_every_possible_world(domain):
    p = _skewed(domain, (0.6, 0.37, 0.03, 0.4))
    res = plan(domain, p, semantics=Semantics.POSSIBILISTIC)
    assert res.success_probability == pytest.approx(1.0)
    assert "(move r1_4)" in str(res.plan)
    # necessity 0.9: a world of possibility < 0.1 may be left unchecked
    res2 = plan(domain, p, semantics="possibilistic", confidence=0.9)
    assert "(move r1_4)" not in str(res2.plan)
    assert res2.worst_case_cost < res.worst_case_cost


def test_control_rules_change_effort_not_the_optimum():
    import numpy as np

    d = inst.anchoring_domain()
    rng = np.random.default_rng(3)
    p = inst.problem(inst.mark_search_text(2, 3, rng, prior="random", unit=False), d)
    # without macro moves, which make the rule unnecessary (tests/planning/test_macros.py)
    on = Planner(CompiledProblem(d, p), use_bounds=False, macros=False).run()
    off = Planner(CompiledProblem(d, p), use_bounds=False, use_control=False, macros=False).run()
    assert on.plan == off.plan
    assert on.expected_cost == pytest.approx(off.expected_cost)
    assert on.stats.nodes != off.stats.nodes
    assert on.stats.nodes < off.stats.nodes


def test_anytime_returns_a_plan_and_a_lower_bound():
    import numpy as np

    d = inst.anchoring_domain()
    rng = np.random.default_rng(5)
    p = inst.problem(inst.mark_search_text(4, 3, rng, prior="random", unit=False), d)
    full = plan(d, p)
    assert full.stats.nodes > 30
    part = plan(d, p, node_budget=full.stats.nodes // 3)
    assert not part.optimal
    assert part.lower_bound <= full.expected_cost + 1e-9 <= part.expected_cost + 1e-9
    assert evaluate(part.plan, CompiledProblem(d, p)).goal_reached
    with pytest.raises(BudgetExceeded):
        plan(d, p, node_budget=1, use_bounds=False)


def test_evaluate_rejects_plans_that_do_not_fit(domain, mark_problem):
    c = CompiledProblem(domain, mark_problem)
    with pytest.raises(InvalidPlanError, match="not applicable"):
        evaluate(parse_plan("((move r1_1) :success)"), c)
    with pytest.raises(InvalidPlanError, match="must branch"):
        evaluate(parse_plan("((move r1_2) (look-at pi2) :success)"), c)
    with pytest.raises(InvalidPlanError, match="not applicable"):
        evaluate(parse_plan("((anchor g1 pi1) :success)"), c)


def test_evaluate_a_suboptimal_plan(domain, mark_problem):
    c = CompiledProblem(domain, mark_problem)
    text = """((move r1_4) (look-at pi2)
      (cond ((mark! pi2 = t) (anchor g1 pi1) :success)
            ((mark! pi2 = f) (move r1_1) (move r1_2) (look-at pi2)
              (cond ((mark! pi2 = t) (anchor g1 pi1) :success)
                    ((mark! pi2 = f) (move r1_3) (look-at pi2)
                       (cond ((mark! pi2 = t) (anchor g1 pi1) :success)
                             ((mark! pi2 = f) (anchor g1 f) :fail)))))))"""
    ev = evaluate(parse_plan(text), c)
    assert ev.goal_reached
    assert ev.expected_cost == pytest.approx(2 + 0.75 * 3 + 0.5 * 2)
    assert ev.worst_case_cost == pytest.approx(7)
