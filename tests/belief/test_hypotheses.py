"""The paper's hypothesis formulation (§4, steps 1-3), the worked example first."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import DescriptionInsufficient, Percept, find_situation, parse_description
from belief import (
    BeliefError,
    GoalKind,
    HypothesisKind,
    Viewpoints,
    formulate,
    render_hypotheses,
)

PAPER_D = "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))"
PLACES = ("r1_2", "r1_3", "r1_4")


def paper_situation(cautious: bool = False):
    d = parse_description(PAPER_D)
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
        Percept("pi4", properties={"shape": "ball"}, position=[4.4, 0.0]),
    ]
    return find_situation(d, ps, cautious=cautious)


def test_paper_example_h1_h2_h3(capsys: pytest.CaptureFixture[str]) -> None:
    hs = formulate(paper_situation(), viewpoints=PLACES)
    print(hs.text())
    out = capsys.readouterr().out
    assert "D = " + PAPER_D in out
    # step 1: the candidates' descriptions, "= t f" for the unobserved mark
    c1, c2 = hs.candidates
    assert c1.candidate.to_text() == "(pi1 (pi2))"
    assert c2.candidate.to_text() == "(pi3 (pi4))"
    assert str(c1.described) == (
        "(and (shape pi1 = garbage-can) (near pi1 pi2 = t) (shape pi2 = ball) (mark pi2 = t f))"
    )
    assert str(c2.described) == (
        "(and (shape pi3 = garbage-can) (near pi3 pi4 = t) (shape pi4 = ball) (mark pi4 = t f))"
    )
    # step 2: D+ and D-
    assert (str(c1.plus), str(c1.minus)) == ("(mark pi2 = t)", "(mark pi2 = f)")
    assert (str(c2.plus), str(c2.minus)) == ("(mark pi4 = t)", "(mark pi4 = f)")
    # step 3: h1, h2, h3 (the symbol anchored is g1, the primary)
    assert [(h.name, str(h.formula)) for h in hs.hypotheses] == [
        ("h1", "(and (mark pi2 = t) (mark pi4 = f) (anchor g1 = pi1))"),
        ("h2", "(and (mark pi2 = f) (mark pi4 = t) (anchor g1 = pi3))"),
        ("h3", "(and (mark pi2 = f) (mark pi4 = f) (anchor g1 = f))"),
    ]
    assert [h.kind for h in hs.hypotheses] == [
        HypothesisKind.MATCH,
        HypothesisKind.MATCH,
        HypothesisKind.NO_MATCH,
    ]
    assert hs.goal is GoalKind.ANCHOR


def test_paper_example_visible_from_subdivision(capsys: pytest.CaptureFixture[str]) -> None:
    hs = formulate(paper_situation(), viewpoints=PLACES)
    h1, h2, h3 = hs.hypotheses
    # h1 and h2 each subdivide into three hypotheses about where the mark is visible from
    assert [w.facts[("mark-visible-from", "pi2")] for w in h1.worlds] == list(PLACES)
    assert all(w.facts[("mark-visible-from", "pi4")] == "f" for w in h1.worlds)
    assert [w.facts[("mark-visible-from", "pi4")] for w in h2.worlds] == list(PLACES)
    assert len(h3.worlds) == 1
    ptl = render_hypotheses(hs.worlds())
    print(ptl)
    assert ptl.splitlines()[0] == (
        "((0.15 (mark pi2 = t) (mark-visible-from pi2 = r1_2) (mark pi4 = f) "
        "(mark-visible-from pi4 = f) (anchor g1 = pi1))"
    )
    assert ptl.splitlines()[-1].endswith(
        "(mark pi4 = f) (mark-visible-from pi4 = f) (anchor g1 = f)))"
    )
    assert hs.to_ptl() == ptl
    assert sum(w.weight for w in hs.worlds()) == pytest.approx(1.0)
    assert capsys.readouterr().out.count("(anchor g1 = pi3)") == 3


def test_priors_follow_degrees_and_p_none() -> None:
    hs = formulate(paper_situation(), viewpoints=PLACES, p_none=0.2)
    assert [h.weight for h in hs.hypotheses] == pytest.approx([0.4, 0.4, 0.2])


def test_without_viewpoints_no_subdivision() -> None:
    hs = formulate(paper_situation())
    assert [len(h.worlds) for h in hs.hypotheses] == [1, 1, 1]
    assert ("mark-visible-from", "pi2") not in {f.atom for f in hs.fluents}


def test_cautious_adds_two_match_hypothesis() -> None:
    hs = formulate(paper_situation(), viewpoints=PLACES, cautious=True)
    kinds = [h.kind for h in hs.hypotheses]
    assert kinds.count(HypothesisKind.TWO_MATCH) == 1
    two = hs.hypotheses[-1]
    assert str(two.formula) == "(and (mark pi2 = t) (mark pi4 = t) (anchor g1 = f))"
    assert len(two.worlds) == 9
    assert sum(w.weight for w in hs.worlds()) == pytest.approx(1.0)


def test_case_four_cautious_keeps_complete_and_two_match() -> None:
    d = parse_description("(and (shape g1 = bottle) (mark g1 = t))")
    ps = [
        Percept("pi1", properties={"shape": "bottle", "mark": "t"}),
        Percept("pi2", properties={"shape": "bottle"}),
    ]
    s = find_situation(d, ps, cautious=True)
    assert s.case == 4
    hs = formulate(s, viewpoints=PLACES)
    assert [str(h.formula) for h in hs.hypotheses] == [
        "(and (mark pi2 = f) (anchor g1 = pi1))",
        "(and (mark pi2 = t) (anchor g1 = f))",
    ]
    assert any("(anchor g1 = pi2)" in x for x in hs.dropped)


def test_several_partial_secondaries_at_least_one_all_mismatch() -> None:
    d = parse_description(PAPER_D)
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0]),
        Percept("pi5", properties={"shape": "ball"}, position=[0.0, 0.4]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
        Percept("pi4", properties={"shape": "ball"}, position=[4.4, 0.0]),
    ]
    hs = formulate(find_situation(d, ps))
    c1 = hs.candidates[0]
    assert c1.candidate.to_text() == "(pi1 (pi2 pi5))"
    assert str(c1.plus) == "(or (mark pi2 = t) (mark pi5 = t))"
    assert str(c1.minus) == "(and (mark pi2 = f) (mark pi5 = f))"
    h1 = hs.hypotheses[0]
    assert str(h1.formula) == (
        "(and (or (mark pi2 = t) (mark pi5 = t)) (mark pi4 = f) (anchor g1 = pi1))"
    )
    assert len(h1.worlds) == 3  # tt, tf, ft for (pi2, pi5)
    assert sum(w.weight for w in h1.worlds) == pytest.approx(h1.weight)


def test_odor_open_domain_and_mismatch_negation() -> None:
    d = parse_description("(and (shape c1 = cup) (color c1 = green) (odor c1 = ethanol))")
    ps = [Percept(f"pi{i}", properties={"shape": "cup", "color": "green"}) for i in (1, 2, 3)]
    hs = formulate(find_situation(d, ps))
    assert str(hs.candidates[0].plus) == "(odor pi1 = ethanol)"
    assert str(hs.candidates[0].minus) == "(not (odor pi1 = ethanol))"
    assert hs.domain(("odor", "pi1")) == ("ethanol", "other")
    hs2 = formulate(find_situation(d, ps), domains={"odor": ("ethanol", "water", "acetone")})
    assert str(hs2.candidates[0].minus) == "(odor pi1 = water acetone)"
    assert len(hs2.hypotheses) == 4
    # h1: pi1 ethanol, the others water or acetone: 4 worlds
    assert len(hs2.hypotheses[0].worlds) == 4


def test_case_one_visible_from_hypotheses() -> None:
    d = parse_description("(and (shape g1 = garbage-can))")
    s = find_situation(d, [Percept("pi9", properties={"shape": "box"})])
    assert s.case == 1
    hs = formulate(s, viewpoints=PLACES, p_absent=0.25)
    assert hs.goal is GoalKind.VISIBLE_FROM
    assert [str(h.formula) for h in hs.hypotheses] == [
        "(visible-from g1 = r1_2)",
        "(visible-from g1 = r1_3)",
        "(visible-from g1 = r1_4)",
        "(visible-from g1 = f)",
    ]
    assert [h.weight for h in hs.hypotheses] == pytest.approx([0.25, 0.25, 0.25, 0.25])
    with pytest.raises(BeliefError, match="viewpoints"):
        formulate(s)


def test_missing_secondary_visible_from_with_relation() -> None:
    d = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))")
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
    ]
    s = find_situation(d, ps)
    hs = formulate(s, viewpoints=PLACES)
    assert [str(c.plus) for c in hs.candidates] == ["(near pi1 b1 = t)", "(near pi3 b1 = t)"]
    h1 = hs.hypotheses[0]
    assert str(h1.formula) == "(and (near pi1 b1 = t) (near pi3 b1 = f) (anchor g1 = pi1))"
    # the ball is near pi1, so it is around: visible from one of the places
    assert sorted(w.facts[("visible-from", "b1")] for w in h1.worlds) == sorted(PLACES)
    none = hs.hypotheses[-1]
    assert {w.facts[("visible-from", "b1")] for w in none.worlds} == {*PLACES, "f"}


def test_conflict_raises_description_insufficient() -> None:
    d = parse_description("(and (shape g1 = cup))")
    ps = [Percept("pi1", properties={"shape": "cup"}), Percept("pi2", properties={"shape": "cup"})]
    with pytest.raises(DescriptionInsufficient):
        formulate(find_situation(d, ps))


def test_side_table_viewpoints() -> None:
    v = Viewpoints(PLACES, sides=("n", "e", "s", "w"), visible={"r1_2": {"n", "e"}, "r1_3": {"s"}})
    hs = formulate(paper_situation(), viewpoints=v)
    assert hs.domain(("mark-side", "pi2")) == ("n", "e", "s", "w", "f")
    assert len(hs.hypotheses[0].worlds) == 4
    assert v.sees("r1_2", "e")
    assert not v.sees("r1_4", "e")


def test_markdown_table() -> None:
    md = formulate(paper_situation(), viewpoints=PLACES)._repr_markdown_()
    assert "| h1 | match |" in md
    assert "mark-visible-from pi2" in md


def test_world_weights_sum_within_hypotheses() -> None:
    hs = formulate(paper_situation(), viewpoints=PLACES, cautious=True)
    for h in hs.hypotheses:
        assert np.isclose(sum(w.weight for w in h.worlds), h.weight)


def test_several_objects_observed_to_match_a_definite_description_are_inconsistent() -> None:
    """Reacquire after the bottles were moved: two bottles outside the position gate both show
    the mark. Each is only a partial candidate (by position), but no hypothesis "it is this
    one, the other is not marked" survives what was seen: the typed InconsistentEvidence names
    them (the loop reports the conflict), never a bare error."""
    from anchoring import AnchorStore
    from anchoring.tracks import StaticTrack
    from belief import InconsistentEvidence

    store = AnchorStore(track_factory=lambda p: StaticTrack.from_percept(p, process_noise=1e-4))
    cov = np.eye(2) * 0.01
    bottle = {"shape": "gas-bottle", "color": "green"}
    marked = Percept("pi1", properties={**bottle, "mark": "t"}, position=[2.0, 1.0],
                     covariance=cov, time=0)  # fmt: skip
    assert store.find("gb-b", "(and (shape gb-b = gas-bottle) (mark gb-b = t))", [marked]).ok
    far = [
        Percept(f"q{i}", properties={**bottle, "mark": "t"}, position=[x, 4.0], covariance=cov,
                time=60.0)
        for i, x in ((1, 6.0), (2, 8.0))
    ]  # fmt: skip
    out = store.reacquire("gb-b", [*far, Percept("q3", properties=bottle, position=[4.0, 4.0],
                                                 covariance=cov, time=60.0)])  # fmt: skip
    assert out.situation is not None and out.needs_recovery
    with pytest.raises(InconsistentEvidence, match="q1, q2 all match") as err:
        formulate(out.situation)
    assert err.value.provenance == ("q1 matches gb-b", "q2 matches gb-b")
