"""Relational anchoring candidates (§3) and the classification of whole situations."""

from __future__ import annotations

import pytest

from anchoring import (
    CandidateKind,
    Case,
    Percept,
    RecoveryAction,
    Result,
    find_situation,
    parse_description,
)

EXAMPLE = parse_description(
    "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (color b1 = red) (mark b1 = t))"
)
CAN = Percept("pi1", properties={"shape": "garbage-can", "color": "green"}, position=[0.0, 0.0])
BALL = Percept("pi2", properties={"shape": "ball", "color": "red"}, position=[0.5, 0.1])


def test_paper_worked_example() -> None:
    """'g1 is a garbage can near a red ball with a mark': can and ball seen, no mark."""
    s = find_situation(EXAMPLE, [CAN, BALL])
    assert s.primary.case is Case.UNIQUE_FULL and s.primary.result is Result.OK  # case 3
    (cand,) = s.candidates
    (balls,) = cand.secondaries
    assert balls.symbol == "b1" and balls.ids() == ("pi2",)
    assert balls.outcome.case is Case.PARTIAL_ONLY and balls.outcome.result is Result.FAIL  # case 2
    assert cand.kind is CandidateKind.PARTIAL
    assert (s.outcome.case, s.result, s.outcome.action) == (
        Case.PARTIAL_ONLY,
        Result.FAIL,
        RecoveryAction.OBSERVE,
    )
    assert s.to_text() == "((pi1 (pi2)))"
    assert next(iter(cand.failures()))[:2] == ("b1", None)
    assert "case 2: fail, observe" in str(s)


def test_mark_seen_makes_it_complete() -> None:
    s = find_situation(EXAMPLE, [CAN, BALL.with_properties(mark="t")])
    assert s.ok and s.case == 3 and s.selected is not None and s.selected.percept.id == "pi1"


def test_two_candidates_as_in_the_hypothesis_example() -> None:
    can2 = Percept("pi3", properties={"shape": "garbage-can"}, position=[5.0, 0.0])
    ball2 = Percept("pi4", properties={"shape": "ball", "color": "red"}, position=[5.4, 0.0])
    s = find_situation(EXAMPLE, [CAN, BALL, can2, ball2])
    assert s.to_text() == "((pi1 (pi2)) (pi3 (pi4)))"
    assert s.case == 2 and len(s.partial) == 2


def test_hidden_secondary_is_case_1_in_its_list() -> None:
    """Experiment (c1): two cans, the ball hidden behind one of them."""
    d = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))")
    can2 = Percept("pi3", properties={"shape": "garbage-can"}, position=[3.0, 0.0])
    s = find_situation(d, [CAN, can2])
    assert s.primary.case is Case.MULTIPLE_FULL
    assert all(c.secondaries[0].outcome.action is RecoveryAction.SEARCH for c in s.candidates)
    assert s.case == 2 and s.outcome.action is RecoveryAction.OBSERVE
    ball = Percept("pi5", properties={"shape": "ball"}, position=[3.3, 0.2])
    found = find_situation(d, [CAN, can2, ball])
    assert found.ok and found.selected is not None and found.selected.percept.id == "pi3"


def test_two_red_balls_near_the_can_is_a_conflict() -> None:
    d = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))")
    ball2 = Percept("pi3", properties={"shape": "ball"}, position=[-0.4, 0.0])
    s = find_situation(d, [CAN, BALL, ball2])
    assert s.result is Result.CONFLICT and s.conflicts and s.selected is None
    assert s.candidates[0].secondaries[0].outcome.case is Case.MULTIPLE_FULL
    indefinite = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (a b1) (shape b1 = ball))"
    )
    assert find_situation(indefinite, [CAN, BALL, ball2]).ok


def test_percepts_that_fail_the_relation_are_not_candidates() -> None:
    far_ball = Percept("pi9", properties={"shape": "ball", "color": "red"}, position=[9.0, 0.0])
    s = find_situation(EXAMPLE, [CAN, far_ball])
    assert s.candidates[0].secondaries[0].ids() == ()
    assert s.candidates[0].secondaries[0].outcome.case is Case.NO_CANDIDATES


def test_nested_relations_recurse() -> None:
    d = parse_description(
        "(and (color b = red) (shape b = ball) (near b x = t) (color x = blue) (shape x = box)"
        " (touching x c = t) (color c = green) (shape c = garbage-can))"
    )
    ball = Percept("p1", properties={"shape": "ball", "color": "red"}, position=[0, 0])
    box = Percept(
        "p2",
        properties={"shape": "box", "color": "blue"},
        position=[0.5, 0],
        relations={("touching", "p3"): 1.0},
    )
    can = Percept("p3", properties={"shape": "garbage-can", "color": "green"}, position=[1, 0])
    s = find_situation(d, [ball, box, can])
    assert s.ok and s.to_text() == "((p1 ((p2 (p3)))))"
    # the touching relation cannot be established from this view: partial, two levels down
    box_unsure = Percept("p2", properties={"shape": "box", "color": "blue"}, position=[0.5, 0])
    s2 = find_situation(d, [ball, box_unsure, can])
    assert s2.case == 2 and s2.outcome.action is RecoveryAction.OBSERVE
    inner = s2.candidates[0].secondaries[0].candidates[0].secondaries[0]
    assert inner.symbol == "c" and inner.outcome.case is Case.PARTIAL_ONLY
    # a second green can touching the box would be a conflict deep in the tree
    can2 = Percept("p4", properties={"shape": "garbage-can", "color": "green"}, position=[0.9, 0.3])
    box_two = Percept(
        "p2",
        properties={"shape": "box", "color": "blue"},
        position=[0.5, 0],
        relations={("touching", "p3"): 1.0, ("touching", "p4"): 1.0},
    )
    assert find_situation(d, [ball, box_two, can, can2]).result is Result.CONFLICT


@pytest.mark.parametrize(("cautious", "ok"), [(False, True), (True, False)])
def test_case_4_definite_follows_the_cautious_choice(cautious: bool, ok: bool) -> None:
    d = parse_description("(and (shape g = gas-bottle) (mark g = t))")
    marked = Percept("pi1", properties={"shape": "gas-bottle", "mark": "t"})
    unsure = Percept("pi2", properties={"shape": "gas-bottle"})
    s = find_situation(d, [marked, unsure], cautious=cautious)
    assert s.case == 4 and s.ok is ok
    assert (s.selected is not None) is ok


def test_indefinite_case_5_picks_the_best_degree() -> None:
    d = parse_description("(and (a c) (shape c = cup) (color c = red))")
    weak = Percept("pi1", properties={"shape": "cup", "color": {"red": 0.6, "orange": 0.4}})
    strong = Percept("pi2", properties={"shape": "cup", "color": "red"})
    s = find_situation(d, [weak, strong])
    assert s.case == 5 and s.ok and s.selected is not None and s.selected.percept.id == "pi2"


def test_percepts_with_one_id_are_merged_across_modalities() -> None:
    d = parse_description("(and (shape c = cup) (odor c = ethanol))")
    seen = Percept("pi1", "vision", {"shape": "cup"}, time=1)
    smelt = Percept("pi1", "olfaction", {"odor": "ethanol"}, time=2)
    s = find_situation(d, [seen, smelt])
    assert s.ok and len(s.candidates) == 1
    assert "| `pi1` | complete |" in s._repr_markdown_()
