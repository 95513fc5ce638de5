"""The benchmark's simulated episodes follow effects on hidden fluents (the true world moves)."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.bench.episodes import Episode, run_plan, sample_episodes, sample_step
from planning.grounding import CompiledProblem
from planning.parser import parse_domain, parse_problem
from planning.recovery.domain import domain_text
from planning.search import Planner

ROTATE = "((mark ?y = t) (mark-visible-from ?y = ?p))"
PLACES = ("r1", "r2", "r3")


def _compiled(results: str = ROTATE) -> CompiledProblem:
    text = domain_text()
    assert ROTATE in text
    d = parse_domain(text.replace(ROTATE, results), "<rotate>")
    init = ["(robot-at = r1)", *(f"(place {p})" for p in PLACES)]
    init += [f"(distance {a} {b} = 10)" for a in PLACES for b in PLACES if a != b]
    init += ["(perceived-object b1)", "(turnable b1)", "(near-place b1 = r1)", "(symbol g1)"]
    hyps = [
        f"(m-{p} 1 (mark b1 = t) (mark-visible-from b1 = {p}) (anchor g1 = b1))" for p in PLACES
    ]
    hyps.append("(nomark 1 (mark b1 = f) (anchor g1 = f))")
    p = parse_problem(
        f"(ptl-problem b :domain anchoring :objects ({' '.join(PLACES)} b1 g1)"
        f" :init ({' '.join(init)}) :hypotheses ({' '.join(hyps)})"
        " :goal (exists (?x) (nec (anchor g1 = ?x))))",
        "<b>",
        d,
    )
    return CompiledProblem(d, p)


def test_sample_step_draws_outcome_then_destination():
    c = _compiled("((mark ?y = t) (0.8 (mark-visible-from ?y = ?p)) (0.2))")
    rot = c.known(c.initial_known).by_name[("rotate", "b1")]
    us = (np.arange(10_000) + 0.5) / 10_000
    dest = [sample_step(rot, 1, float(u)) for u in us]  # world 1: the mark faces r2
    assert {o for o, _ in dest} == {0}
    frac = np.bincount([j for _, j in dest], minlength=c.n_worlds) / len(us)
    np.testing.assert_allclose(frac, [0.8, 0.2, 0, 0], atol=1e-3)
    assert sample_step(rot, 3, 0.5) == (0, 3)  # no mark: nothing turns
    look = c.known(c.initial_known).by_name[("look-at", "b1")]
    assert look.transitions is None
    assert sample_step(look, 1, 0.3) == (1, 1)  # (mark! b1 = f), the world stays


def test_episodes_of_a_rotating_plan_cost_what_the_planner_expects():
    c = _compiled("((mark ?y = t) (0.8 (mark-visible-from ?y = ?p)) (0.2))")
    res = Planner(c).run()
    assert ("rotate", "b1") in set(res.plan)
    costs = [run_plan(c, res.plan, ep).cost for ep in sample_episodes(c, 4000, seed=5)]
    assert np.mean(costs) == pytest.approx(res.expected_cost, rel=0.05)
    # the mark facing r2, turned on the first try: rotate, look, anchor (cost 3, right)
    first = run_plan(c, res.plan, Episode(1, (0.1,) * 8))
    assert first.success and first.cost == pytest.approx(3.0)
