"""Control rules apply only where they are proved sound (planning.controls)."""

from __future__ import annotations

from pathlib import Path

import pytest

from planning.controls import proved_controls
from planning.grounding import CompiledProblem
from planning.parser import load_domain, parse_problem
from planning.reference import reference_plan
from planning.search import Planner

ROOT = Path(__file__).resolve().parents[2]
MARK = (ROOT / "planning" / "problems" / "mark_example.ptl").read_text()


@pytest.fixture(scope="module")
def domain():
    return load_domain(ROOT / "planning" / "domains" / "anchoring.ptl")


def _mark(domain, far: float, prior: tuple[float, float, float, float] = (1, 1, 1, 1)):
    """The paper's example with r1_1 -> r1_4 (both ways) costing ``far``, priors ``prior``."""
    text = MARK.replace("(distance r1_1 r1_4 = 1)", f"(distance r1_1 r1_4 = {far})")
    text = text.replace("(distance r1_4 r1_1 = 1)", f"(distance r1_4 r1_1 = {far})")
    for name, p in zip(("h1-r1_2", "h1-r1_3", "h1-r1_4", "h3"), prior, strict=True):
        text = text.replace(f"({name} 1 ", f"({name} {p} ")
    return parse_problem(text, domain=domain)


def test_metric_distances_keep_the_rule(domain):
    c = CompiledProblem(domain, _mark(domain, 2.0))  # 2 = 1 + 1: still metric
    assert proved_controls(c) == (frozenset({"no-double-move"}), {})
    res = Planner(c).run()
    assert res.dropped_controls == ()


def test_non_metric_distances_drop_the_rule_and_plan_the_optimum(domain):
    # r1_1 -> r1_4 costs 5, through r1_2 it costs 2: two moves in a row are cheaper, and with
    # the mark most likely seen from r1_4 the optimum goes there through r1_2 (which looks
    # on the way); the rule would forbid the second move
    problem = _mark(domain, 5.0, prior=(1, 1, 6, 1))
    c = CompiledProblem(domain, problem)
    kept, dropped = proved_controls(c)
    assert kept == frozenset()
    assert "two move in a row" in dropped["no-double-move"]
    assert "cost 2" in dropped["no-double-move"] and "against 5" in dropped["no-double-move"]
    res = Planner(c).run()
    assert [name for name, _ in res.dropped_controls] == ["no-double-move"]
    ref = reference_plan(CompiledProblem(domain, problem))
    assert res.expected_cost == pytest.approx(ref.expected_cost)
    # what the rule would have cost: forced by hand, it is worse
    forced = Planner(CompiledProblem(domain, problem), macros=False)  # macros need no rule
    forced.controls, forced.use_control = frozenset({"no-double-move"}), True
    assert forced.run().expected_cost > ref.expected_cost + 1e-6


def test_rules_of_other_shapes_are_not_applied(domain):
    from dataclasses import replace

    from planning.domain import ControlRule, HistoryAtom

    odd = ControlRule(
        "no-look-after-move", "look-at", ("?y",), (HistoryAtom("last", "move", ("?p",)),)
    )
    d = replace(domain, controls=(*domain.controls, odd))
    c = CompiledProblem(d, _mark(d, 1.0))
    kept, dropped = proved_controls(c)
    assert kept == frozenset({"no-double-move"})
    assert "shape" in dropped["no-look-after-move"]
    # the odd rule would make the paper's example unsolvable; dropped, it plans the paper's plan
    assert Planner(c).run().expected_cost == pytest.approx(4.5)
