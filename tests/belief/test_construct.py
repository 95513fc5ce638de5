"""Beliefs built from hypothesis sets: layouts, several symbols, looks already made."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import Percept, find_situation, parse_description
from belief import (
    InconsistentEvidence,
    Viewpoints,
    belief_from_hypotheses,
    formulate,
    mark_detector,
)
from belief.construct import hypothesis_probabilities, view_evidence

PLACES = ("r1_2", "r1_3", "r1_4")
VIEW = Viewpoints(PLACES)
CAN_BALL = "(and (shape {s} = garbage-can) (near {s} {b} = t) (shape {b} = ball) (mark {b} = t))"


def scene(rng: np.random.Generator, n_cans: int, balls_per_can: int, viewpoint: str | None = None):
    ps = []
    k = 1
    for c in range(n_cans):
        x = 3.0 * c
        ps.append(Percept(f"pi{k}", properties={"shape": "garbage-can"}, position=[x, 0.0]))
        k += 1
        for j in range(balls_per_can):
            ps.append(Percept(f"pi{k}", properties={"shape": "ball"}, viewpoint=viewpoint,
                              position=[x + 0.3 * np.cos(j), 0.3 * np.sin(j)]))  # fmt: skip
            k += 1
    rng.shuffle(ps)
    return ps


def test_random_hypothesis_beliefs_agree_with_dense_and_worlds(rng: np.random.Generator) -> None:
    for _ in range(12):
        n = int(rng.integers(1, 4))
        per = int(rng.integers(1, 3))
        d = parse_description(CAN_BALL.format(s="g1", b="b1"))
        cautious = bool(rng.random() < 0.4)
        hs = formulate(find_situation(d, scene(rng, n, per)), viewpoints=VIEW, cautious=cautious)
        b = belief_from_hypotheses(hs)
        dense = b.to_dense()
        # the belief's worlds are the hypotheses' worlds
        want = {tuple(sorted(w.facts.items())): w.weight for w in hs.worlds()}
        got = {tuple(sorted(w.facts.items())): w.weight for w in dense.worlds()}
        assert got.keys() == want.keys()
        for key, w in want.items():
            assert got[key] == pytest.approx(w, abs=1e-9)
        balls = [a[1] for a in b.registry.atoms() if a[0] == "mark"]
        for _ in range(3):
            m = mark_detector(str(rng.choice(balls)), str(rng.choice(PLACES)), VIEW)
            z = str(rng.choice(["t", "f"]))
            b.observe(m, z)
            dense.observe(m, z)
            for a in b.registry.atoms():
                np.testing.assert_allclose(b.marginal(a), dense.marginal(a), atol=1e-9)


def test_decomposed_and_joint_layouts_agree(rng: np.random.Generator) -> None:
    d = parse_description(CAN_BALL.format(s="g1", b="b1"))
    hs = formulate(find_situation(d, scene(rng, 3, 2)), viewpoints=VIEW)
    a = belief_from_hypotheses(hs, layout="decomposed")
    j = belief_from_hypotheses(hs, layout="joint")
    m = mark_detector(hs.candidates[0].candidate.secondaries[0].ids()[0], "r1_3", VIEW)
    a.observe(m, "t")
    j.observe(m, "t")
    for atom in a.registry.atoms():
        np.testing.assert_allclose(a.marginal(atom), j.marginal(atom), atol=1e-12)


def test_two_symbols_share_fluents_with_exclusion() -> None:
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
        Percept("pi4", properties={"shape": "ball"}, position=[4.4, 0.0]),
    ]
    d1 = parse_description(CAN_BALL.format(s="g1", b="b1"))
    d2 = parse_description(
        "(and (shape g2 = garbage-can) (near g2 b2 = t) (shape b2 = ball) (mark b2 = f))"
    )
    h1 = formulate(find_situation(d1, ps), viewpoints=VIEW)
    h2 = formulate(find_situation(d2, ps), viewpoints=VIEW)
    b = belief_from_hypotheses([h1, h2])
    assert b.symbols == ("g1", "g2")
    # one prior per shared fluent
    priors = [e for e in b.evidence if e.atoms == (("mark", "pi2"),)]
    assert len(priors) == 1
    dense = b.to_dense()
    for a in b.registry.atoms():
        np.testing.assert_allclose(b.marginal(a), dense.marginal(a), atol=1e-9)
    b.observe(mark_detector("pi2", "r1_2", VIEW, p_det=0.99, p_fa=0.001), "t")
    assert b.anchor_marginal("g1")["pi1"] > 0.9
    assert b.anchor_marginal("g2")["pi1"] < 0.05  # exclusion, and pi2 has a mark


def test_view_evidence_and_hypothesis_probabilities(rng: np.random.Generator) -> None:
    d = parse_description(CAN_BALL.format(s="g1", b="b1"))
    hs = formulate(find_situation(d, scene(rng, 2, 1, viewpoint="r1_2")), viewpoints=VIEW)
    looks = view_evidence(hs)
    assert len(looks) == 2
    assert all(m.name.endswith("from r1_2") and z == "f" for m, z in looks)
    b = belief_from_hypotheses(hs)
    before = hypothesis_probabilities(b, hs)
    assert sum(before.values()) == pytest.approx(1.0)
    for m, z in looks:
        b.observe(m, z)
    after = hypothesis_probabilities(b, hs)
    assert sum(after.values()) == pytest.approx(1.0)
    none = next(h.name for h in hs.hypotheses if h.anchor == "f")
    assert after[none] > before[none]  # two misses make "no mark anywhere" likelier
    assert view_evidence(formulate(find_situation(d, scene(rng, 2, 1)))) == []


def test_unknown_relation_and_nested_secondaries() -> None:
    d = parse_description("(and (shape g1 = cup) (touching g1 b1 = t) (shape b1 = box))")
    ps = [Percept("pi1", properties={"shape": "cup"}), Percept("pi2", properties={"shape": "box"})]
    hs = formulate(find_situation(d, ps))
    assert str(hs.candidates[0].plus) == "(touching pi1 pi2 = t)"
    nested = parse_description(
        "(and (shape b1 = ball) (color b1 = red) (near b1 x1 = t) (shape x1 = box) "
        "(touching x1 c1 = t) (shape c1 = can))"
    )
    ps = [
        Percept("pi1", properties={"shape": "ball", "color": "red"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "box"}, position=[0.3, 0.0]),
        Percept("pi3", properties={"shape": "can"}, position=[0.5, 0.0]),
    ]
    hs = formulate(find_situation(nested, ps))
    assert hs.candidates[0].candidate.to_text() == "(pi1 ((pi2 (pi3))))"
    assert str(hs.candidates[0].plus) == "(touching pi2 pi3 = t)"
    b = belief_from_hypotheses(hs)
    assert b.anchor_marginal("b1")["pi1"] == pytest.approx(0.9)


def test_strict_observe_on_hypothesis_belief_keeps_state() -> None:
    d = parse_description("(and (shape g1 = bottle) (mark g1 = t))")
    hs = formulate(find_situation(d, [Percept("pi1", properties={"shape": "bottle"})]),
                   viewpoints=VIEW)  # fmt: skip
    b = belief_from_hypotheses(hs)
    sure = {"p_det": 1.0, "p_fa": 0.0}
    b.observe(mark_detector("pi1", "r1_2", VIEW, **sure), "t")
    with pytest.raises(InconsistentEvidence) as err:
        b.observe(mark_detector("pi1", "r1_3", VIEW, **sure), "t")
    assert "look-at pi1 from r1_3" in " ".join(err.value.provenance)
    assert b.decided("g1") == "pi1"


def test_paper_printed_plan_with_perfect_sensing() -> None:
    """The paper's plan for one can and one ball: look at pi2 from r1_2, r1_3, r1_4.

    With the paper's deterministic look-at (p_det = 1, p_fa = 0), every branch ends
    with the anchor decided: (anchor g1 pi1) on a mark, (anchor g1 f) after three misses.
    """
    from belief import PossibilisticBelief
    from belief.formula import Fact

    d = parse_description(CAN_BALL.format(s="g1", b="b1"))
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0]),
    ]
    s = find_situation(d, ps)
    assert (s.case, s.to_text()) == (2, "((pi1 (pi2)))")
    hs = formulate(s, viewpoints=VIEW)
    assert [str(h.formula) for h in hs.hypotheses] == [
        "(and (mark pi2 = t) (anchor g1 = pi1))",
        "(and (mark pi2 = f) (anchor g1 = f))",
    ]
    sure = {"p_det": 1.0, "p_fa": 0.0}
    for found_at in ("r1_2", "r1_3", "r1_4", None):
        b = belief_from_hypotheses(hs)
        pb = PossibilisticBelief.from_probabilities(b.to_dense())
        for place in PLACES:
            z = "t" if place == found_at else "f"
            m = mark_detector("pi2", place, VIEW, **sure)
            b.observe(m, z)
            pb.observe(m, z)
            if z == "t":
                break
        x = "pi1" if found_at else "f"
        assert b.decided("g1", 1.0 - 1e-12) == x
        assert pb.necessity(Fact(("anchor", "g1"), (x,))) == 1.0


def test_rank_hypotheses_dense_and_large(rng: np.random.Generator) -> None:
    from belief import rank_hypotheses

    d = parse_description(CAN_BALL.format(s="g1", b="b1"))
    ps = scene(rng, 2, 1)
    hs = formulate(find_situation(d, ps), viewpoints=VIEW)
    b = belief_from_hypotheses(hs)
    ball = hs.candidates[0].candidate.secondaries[0].ids()[0]
    b.observe(mark_detector(ball, "r1_2", VIEW), "t")
    ranked = rank_hypotheses(b, hs)
    assert ranked[0][0] == "h1"
    assert sum(p for _, p in ranked) == pytest.approx(1.0)
    # 12 (can, ball) pairs: the dense joint is too large, the anchor marginal answers
    big = formulate(find_situation(d, scene(rng, 12, 1)), viewpoints=VIEW)
    bb = belief_from_hypotheses(big)
    top = rank_hypotheses(bb, big, k=2)
    assert len(top) == 2
    assert top[0][1] == pytest.approx(max(bb.anchor_marginal("g1").values()))


def test_missing_ball_found_then_near_measured() -> None:
    """Experiment c1: two cans, the ball hidden; look around, then measure "near"."""
    from anchoring import DEFAULT_VOCABULARY
    from belief import near_degree, object_detector

    d = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))")
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
    ]
    hs = formulate(find_situation(d, ps), viewpoints=VIEW)
    b = belief_from_hypotheses(hs)
    b.observe(object_detector("b1", "r1_2", PLACES), "f")
    b.observe(object_detector("b1", "r1_3", PLACES), "t")
    assert b.marginal_dict(("visible-from", "b1"))["r1_3"] > 0.9
    spec = DEFAULT_VOCABULARY.relation("near")
    ball, cov = np.array([0.5, 0.2]), np.eye(2) * 0.01
    for can, at in (("pi1", [0.0, 0.0]), ("pi3", [4.0, 0.0])):
        deg = near_degree(spec, np.array(at), cov, ball, cov)
        b.observe_relation(("near", can, "b1"), deg)
    assert b.decided("g1", 0.95) == "pi1"
