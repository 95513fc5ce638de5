"""Chance-constrained plans (give up on unlikely branches) against a brute-force enumeration."""

from __future__ import annotations

import pytest

from experiments.bench import instances as inst
from planning.__main__ import main
from planning.chance import chance_constrained_plan, pareto_front
from planning.errors import InvalidProblemError, NoPlanError
from planning.grounding import CompiledProblem
from planning.parser import parse_problem
from planning.plan import evaluate
from planning.reference import reference_plan
from planning.search import Planner

from .conftest import DOMAIN, MARK


def all_points(c: CompiledProblem, k, w, d):
    """Every (cost, success) of every plan: no pruning, no memo (tiny problems only)."""
    ks = c.known(k)
    if ks.goal.holds(w):
        decs = [x for x in ks.decisions if all(t.holds(w) for t in x.tests)]
        m = ks.goal.content(w)
        s = 1.0 if m is None else float(w[m].sum() / w.sum())
        return [(sum(x.cost for x in decs), s), (0.0, 0.0)]
    pts = [(0.0, 0.0)]
    if d == 0:
        return pts
    for ga in ks.actions:
        if not all(t.holds(w) for t in ga.tests):
            continue
        outs = ga.outcomes.split(w, c.semantics)
        if len(outs) == 1 and ga.next_known[outs[0][0]] == k:
            continue
        acc = [(ga.cost, 0.0)]
        for o, p, post in outs:
            sub = all_points(c, ga.next_known[o], post, d - 1)
            acc = [(a + p * b, s + p * t) for a, s in acc for b, t in sub]
        pts += acc
    return pts


def noisy_mark(fn=0.1, fp=0.02):
    d = inst.anchoring_domain()
    return d, parse_problem(MARK.read_text(), "mark.ptl", d), inst.noisy_camera(fn, fp)


@pytest.mark.parametrize("theta", [0.3, 0.5, 0.6, 0.7])
def test_matches_brute_force(theta):
    d, p, n = noisy_mark(0.15, 0.05)
    c = CompiledProblem(d, p, confidence=0.7, noise=n)
    pts = all_points(c, c.initial_known, c.prior, 4)
    feasible = [cost for cost, s in pts if s >= theta - 1e-9]
    if not feasible:
        with pytest.raises(NoPlanError):
            chance_constrained_plan(c, theta, max_depth=4)
        return
    res = chance_constrained_plan(c, theta, max_depth=4)
    assert res.expected_cost == pytest.approx(min(feasible))
    assert res.success_probability >= theta - 1e-9
    ev = evaluate(res.plan, c)
    assert ev.success_probability == pytest.approx(res.success_probability)


def test_front_is_monotone():
    d, p, n = noisy_mark()
    pts, _ = pareto_front(CompiledProblem(d, p, confidence=0.8, noise=n), max_depth=6)
    costs = [x[0] for x in pts]
    succ = [x[1] for x in pts]
    assert costs == sorted(costs)
    assert succ == sorted(succ)
    assert pts[0][:2] == (0.0, 0.0)  # giving up at once


def test_threshold_one_is_the_strict_plan(domain, mark_problem):
    c = CompiledProblem(domain, mark_problem)
    res = chance_constrained_plan(c, 1.0)
    assert res.plan == Planner(c).run().plan


def test_giving_up_is_cheaper_than_reaching_the_goal_everywhere():
    d, p, n = noisy_mark()
    c = CompiledProblem(d, p, confidence=0.8, noise=n)
    strict = Planner(c, max_depth=8).run()
    loose = chance_constrained_plan(c, 0.6, max_depth=8)
    assert loose.expected_cost < strict.expected_cost
    assert 0.6 <= loose.success_probability < strict.success_probability
    assert ":fail" in str(loose.plan)


def test_errors(domain, mark_problem):
    from belief.worlds import Semantics

    with pytest.raises(InvalidProblemError):
        chance_constrained_plan(CompiledProblem(domain, mark_problem), 1.5)
    with pytest.raises(InvalidProblemError):
        chance_constrained_plan(CompiledProblem(domain, mark_problem, Semantics.POSSIBILISTIC), 0.5)


def test_cli(capsys):
    assert main(["plan", str(DOMAIN), str(MARK), "--success-threshold", "0.7"]) == 0
    assert "expected-cost: 4.5" in capsys.readouterr().out
    assert main(["plan", str(DOMAIN), str(MARK), "--success-threshold", "0.5",
                 "--semantics", "possibilistic"]) == 2  # fmt: skip
    capsys.readouterr()


# ------------------------------------------------------------------ failure cost
@pytest.mark.parametrize("lam", [0.0, 2.0, 5.0, 12.0, 40.0])
def test_failure_cost_matches_brute_force(lam):
    """The penalized optimum is min over every plan of cost + lam * (1 - success)."""
    d, p, n = noisy_mark(0.15, 0.05)
    c = CompiledProblem(d, p, confidence=0.7, noise=n)
    best = min(cost + lam * (1 - s) for cost, s in all_points(c, c.initial_known, c.prior, 4))
    res = Planner(c, max_depth=4, failure_cost=lam).run()
    assert res.optimal
    assert res.objective == pytest.approx(best)
    assert res.objective == pytest.approx(res.expected_cost + lam * (1 - res.success_probability))
    ref = reference_plan(
        CompiledProblem(d, p, confidence=0.7, noise=n), max_depth=4, failure_cost=lam
    )
    assert ref.objective == pytest.approx(best)


def test_failure_cost_gives_a_plan_where_none_reaches_the_goal():
    """Symmetric confusion: alternating reports cancel, no plan reaches nec in every branch."""
    d, p, n = noisy_mark(0.2, 0.2)
    c = CompiledProblem(d, p, confidence=0.9, noise=n)
    with pytest.raises(NoPlanError):
        Planner(c, max_depth=6).run()
    res = Planner(
        CompiledProblem(d, p, confidence=0.9, noise=n), max_depth=6, failure_cost=100.0
    ).run()
    assert res.optimal
    assert ":fail" in str(res.plan)
    assert 0.0 < res.success_probability < 1.0
    assert res.objective < 100.0  # better than giving up at once
    ev = evaluate(res.plan, c)
    assert ev.expected_cost == pytest.approx(res.expected_cost)
    ref = reference_plan(
        CompiledProblem(d, p, confidence=0.9, noise=n), max_depth=6, failure_cost=100.0
    )
    assert ref.objective == pytest.approx(res.objective)


def test_a_high_failure_cost_keeps_the_strict_plan(domain, mark_problem):
    strict = Planner(CompiledProblem(domain, mark_problem)).run()
    pen = Planner(CompiledProblem(domain, mark_problem), failure_cost=1000.0).run()
    assert pen.plan == strict.plan
    assert pen.objective == pytest.approx(strict.expected_cost)


def test_failure_cost_errors(domain, mark_problem):
    from belief.worlds import Semantics

    for bad in (-1.0, float("nan"), float("inf"), "7", True, [1.0]):
        with pytest.raises(InvalidProblemError, match="failure_cost"):
            Planner(CompiledProblem(domain, mark_problem), failure_cost=bad)
        with pytest.raises(InvalidProblemError, match="failure_cost"):
            reference_plan(CompiledProblem(domain, mark_problem), failure_cost=bad)
    with pytest.raises(InvalidProblemError, match="probabilistic"):
        Planner(CompiledProblem(domain, mark_problem, Semantics.POSSIBILISTIC), failure_cost=1.0)


def test_cli_failure_cost(capsys):
    # the failure cost says when a decision is sure enough: at 2, anchoring pi1 at once
    # (wrong with probability 1/4) beats every look
    assert main(["plan", str(DOMAIN), str(MARK), "--failure-cost", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("((anchor g1 pi1) :success)")
    assert "penalized-cost: 0.5" in out
    # with the confidence 1 as the least a decision needs, giving up at once is cheapest
    assert main(["plan", str(DOMAIN), str(MARK), "--failure-cost", "2", "--confidence", "1"]) == 0
    out = capsys.readouterr().out
    assert ":fail" in out
    assert "penalized-cost: 2" in out
    assert main(["plan", str(DOMAIN), str(MARK), "--failure-cost", "2",
                 "--success-threshold", "0.5"]) == 2  # fmt: skip
    assert "two objectives" in capsys.readouterr().err
    assert main(["plan", str(DOMAIN), str(MARK), "--failure-cost", "-2"]) == 2
    assert "argument --failure-cost" in capsys.readouterr().err
