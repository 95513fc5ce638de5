"""One shipped domain serves every experiment family (paper: "one and the same generic domain")."""

from __future__ import annotations

import pytest

from planning.grounding import CompiledProblem
from planning.parser import load_problem
from planning.plan import evaluate
from planning.reference import reference_plan
from planning.search import plan

from .conftest import ROOT

PROBLEMS = sorted((ROOT / "planning" / "problems").glob("*.ptl"))


def test_domain_declares_the_paper_actions(domain):
    assert [a.name for a in domain.actions] == [
        "move",
        "look-at",
        "smell",
        "search",
        "rotate",
        "anchor",
    ]
    assert domain.action("anchor").decision
    assert [r.name for r in domain.controls] == ["no-double-move"]


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_every_shipped_problem_plans_optimally(domain, path):
    p = load_problem(path, domain)
    res = plan(domain, p)
    c = CompiledProblem(domain, p)
    ev = evaluate(res.plan, c)
    assert ev.goal_reached
    assert res.success_probability == pytest.approx(1.0)
    ref = reference_plan(c)
    assert res.plan == ref.plan
    assert res.expected_cost == pytest.approx(ref.expected_cost)


def test_families(domain):
    text = {p.stem: str(plan(domain, load_problem(p, domain)).plan) for p in PROBLEMS}
    assert "(smell cup1)" in text["odor_cups"]
    assert "(search b1)" in text["occluded_ball"]
    assert "(near! b1 = pi3)" in text["occluded_ball"]
    multi = text["multiple_recoveries"]
    assert "(anchor g1 pi1) (anchor g2 cup2) :success" in multi
    assert "(look-at pi2)" in multi
    assert "(smell cup2)" in multi
