"""Plans optimal for every depth: deepening, the frontier's lower bound, the failure cost's
leaves, and the confidence mode's plans that give up on some branches (planning.search)."""

from __future__ import annotations

from pathlib import Path

import pytest

from belief.sensor_model import SensorModel
from belief.worlds import Semantics
from planning.budgets import AllowanceSpent, Deadline, Stopped
from planning.errors import NoPlanError
from planning.grounding import CompiledProblem
from planning.parser import load_domain, load_problem, parse_problem
from planning.reference import reference_plan
from planning.search import DECIDE_CONFIDENCE, Planner, plan, threshold_plan

ROOT = Path(__file__).resolve().parents[2]
PROB = Semantics.PROBABILISTIC


@pytest.fixture(scope="module")
def domain():
    return load_domain(ROOT / "planning" / "domains" / "anchoring.ptl")


@pytest.fixture(scope="module")
def mark(domain):
    return load_problem(ROOT / "planning" / "problems" / "mark_example.ptl", domain)


def _camera(fn: float, fp: float) -> SensorModel:
    from experiments.bench.instances import noisy_camera

    return noisy_camera(fn, fp)


def test_noise_free_plans_are_proved_for_every_depth_at_once(domain, mark):
    res = plan(domain, mark)
    assert res.expected_cost == pytest.approx(4.5)
    assert res.optimal and res.unbounded_optimal
    assert res.depth == 2 * 4 + 2 and res.unbounded_lower_bound == pytest.approx(4.5)


def test_failure_cost_decides_below_the_confidence_and_observes_past_it(domain, mark):
    noise = _camera(0.2, 0.05)
    # at confidence 1 nothing noisy is ever certain: the old leaves gave up (P = 0.04)
    res = plan(domain, mark, noise=noise, failure_cost=100.0, max_depth=6)
    assert res.success_probability > 0.8
    ref = reference_plan(
        CompiledProblem(domain, mark, PROB, DECIDE_CONFIDENCE, noise=noise),
        max_depth=6,
        failure_cost=100.0,
    )
    assert res.objective == pytest.approx(ref.objective)
    # a confidence below which no decision is taken: anchoring at once at P = 0.75 is
    # allowed at 0.5, but observing first is cheaper (the old planner anchored at once)
    low = plan(domain, mark, noise=noise, failure_cost=100.0, confidence=0.5, max_depth=6)
    assert low.objective < 25.0 - 1.0 and low.plan.actions[0][0] == "move"


def test_the_depth_bound_binds_under_noise_and_the_frontier_bound_is_a_lower_bound(domain, mark):
    noise = _camera(0.2, 0.05)
    comp = {d: plan(domain, mark, noise=noise, failure_cost=100.0, max_depth=d) for d in (4, 6, 8)}
    assert comp[4].objective > comp[6].objective > comp[8].objective  # deeper is cheaper
    for d in (4, 6):
        r = comp[d]
        assert not r.unbounded_optimal
        assert r.unbounded_lower_bound is not None
        # a lower bound at every depth: below the deeper optimum too
        assert r.unbounded_lower_bound <= comp[8].objective + 1e-9


@pytest.fixture(scope="module")
def two(domain):
    """The paper's example with one place the mark may be seen from (two hypotheses)."""
    text = (ROOT / "planning" / "problems" / "mark_example.ptl").read_text()
    for place in ("r1_3", "r1_4"):
        text = text.replace(
            f"(h1-{place} 1 (mark pi2 = t) (mark-visible-from pi2 = {place}) (anchor g1 = pi1))", ""
        )
    return parse_problem(text, domain=domain)


def test_deepening_goes_past_the_first_depth_bound(domain, two):
    noise = _camera(0.2, 0.05)
    res = plan(domain, two, noise=noise, failure_cost=100.0)
    fixed = plan(domain, two, noise=noise, failure_cost=100.0, max_depth=6)  # 2 n + 2
    assert res.depth > 6 and res.objective < fixed.objective - 0.1
    ref = reference_plan(
        CompiledProblem(domain, two, PROB, DECIDE_CONFIDENCE, noise=noise),
        max_depth=res.depth,
        failure_cost=100.0,
    )
    assert res.objective == pytest.approx(ref.objective)
    assert res.unbounded_lower_bound is not None
    assert res.unbounded_lower_bound <= res.objective + 1e-9


def test_a_plan_that_gives_up_on_some_branches_reaches_the_confidence(domain, two):
    noise = _camera(0.3, 0.05)
    # with a camera that misses the mark 30% of the time, no plan decides at 0.99 in every
    # branch (at any depth the deepening reaches); one that decides lower in some branches,
    # higher in others and gives up in a few reaches 0.99 as a whole
    c = CompiledProblem(domain, two, PROB, 0.99, noise=noise)
    with pytest.raises(NoPlanError):
        Planner(c).run()
    res = plan(domain, two, noise=noise, confidence=0.99)
    assert res.success_probability >= 0.99
    assert res.lower_bound <= res.expected_cost
    decide = CompiledProblem(domain, two, PROB, DECIDE_CONFIDENCE, noise=noise)
    assert threshold_plan(decide, 0.999999, max_depth=2) is None  # too shallow for it


def _spend(d: Deadline, allowance: int, steps: int) -> None:
    with d.allowance(allowance):
        for _ in range(steps):
            d.check()


def test_an_allowance_stops_a_block_and_leaves_the_budget():
    d = Deadline(None, steps=100)
    with pytest.raises(AllowanceSpent):
        _spend(d, 10, 20)
    assert d.spent is None and d.left == 90
    _spend(d, 5, 1)
    assert d.left == 89
    with pytest.raises(Stopped) as stop:  # the budget binds first: a plain stop
        _spend(d, 1000, 200)
    assert not isinstance(stop.value, AllowanceSpent) and d.spent == "step"


def test_deepening_stops_before_a_plan_too_large_to_print(domain, two, monkeypatch):
    import planning.search as search

    # a camera that misses 30%: each deeper pass doubles the printed tree, and at depth 19
    # the plan prints 18967 actions and leaves; the next pass's would not fit the cap
    noise = _camera(0.3, 0.05)

    def planner():
        return Planner(
            CompiledProblem(domain, two, PROB, DECIDE_CONFIDENCE, noise=noise), failure_cost=100.0
        )

    p = planner()
    free = p.run()
    big = _printed_size(free.plan)
    assert p.too_large and 1000 < big <= search.MAX_PLAN_ACTIONS
    monkeypatch.setattr(search, "MAX_PLAN_ACTIONS", big // 2)
    p = planner()
    capped = p.run()
    assert p.too_large and _printed_size(capped.plan) <= big // 2
    assert capped.objective >= free.objective - 1e-9  # a shallower plan, no better
    assert capped.depth is not None and free.depth is not None and capped.depth < free.depth


def _printed_size(p) -> int:
    """Actions and leaves of a printed plan (ConditionalPlan), counted on its tree."""
    n = len(p.actions) + 1
    return n + sum(_printed_size(b.plan) for b in p.branches)
