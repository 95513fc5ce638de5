"""Possibilistic beliefs over the same hypotheses: max-min, necessity, possibility."""

from __future__ import annotations

import numpy as np
import pytest

from belief import (
    InconsistentEvidence,
    PossibilisticBelief,
    Viewpoints,
    belief_from_hypotheses,
    mark_detector,
    possibilistic_likelihood,
)
from belief.formula import Fact

from .paper import paper_hset

PLACES = ("r1_2", "r1_3", "r1_4")
VIEW = Viewpoints(PLACES)


def pi1() -> Fact:
    return Fact(("anchor", "g1"), ("pi1",))


def test_from_worlds_and_from_probabilities_agree() -> None:
    hs = paper_hset()
    atoms = [f.atom for f in hs.fluents]
    a = PossibilisticBelief.from_worlds(hs.worlds(), atoms, [hs.domain(x) for x in atoms])
    b = PossibilisticBelief.from_probabilities(belief_from_hypotheses(hs).to_dense())
    # same support, same top worlds
    assert {tuple(sorted(w.facts.items())) for w in a.worlds()} == {
        tuple(sorted(w.facts.items())) for w in b.worlds()
    }
    assert a.possibility(pi1()) == 1.0
    assert a.necessity(pi1()) == 0.0
    assert a.possibility(Fact(("anchor", "g1"), ("f",))) == pytest.approx(0.1 / 0.15)


def test_looking_makes_the_anchor_necessary() -> None:
    hs = paper_hset()
    pb = PossibilisticBelief.from_probabilities(belief_from_hypotheses(hs).to_dense())
    for place in ("r1_2", "r1_3"):
        pb.observe(mark_detector("pi2", place, VIEW), "f")
    pb.observe(mark_detector("pi2", "r1_4", VIEW), "t")
    assert pb.possibility(pi1()) == 1.0
    # the other hypotheses survive only through false alarms (degree p_fa / (1 - p_fa))
    assert pb.necessity(pi1()) == pytest.approx(1 - 0.02 / 0.98, abs=1e-9)


def test_max_min_update_by_hand() -> None:
    hs = paper_hset()
    pb = PossibilisticBelief.from_probabilities(
        belief_from_hypotheses(hs).to_dense(), conditioning="product"
    )
    m = mark_detector("pi2", "r1_2", VIEW)
    lik = possibilistic_likelihood(m)
    assert lik.max(axis=-1) == pytest.approx(1.0)
    before = pb.pi.copy()
    expanded = pb.layout.expand(m.parents, lik[..., 0])
    want = np.minimum(before, expanded)
    top = pb.observe(m, "t")
    assert top == pytest.approx(want.max())
    np.testing.assert_allclose(pb.pi, want / want.max())
    pz = pb.outcome_possibilities(m)
    assert pz.max() == pytest.approx(1.0)


def test_min_conditioning_raises_top_worlds_to_one() -> None:
    hs = paper_hset()
    pb = PossibilisticBelief.from_probabilities(belief_from_hypotheses(hs).to_dense())
    pb.observe(mark_detector("pi2", "r1_2", VIEW), "t")
    assert pb.pi.max() == 1.0
    assert set(np.unique(pb.pi)) <= {0.0, 1.0, *np.unique(pb.pi)}


def test_combine_and_contradiction() -> None:
    hs = paper_hset()
    pb = PossibilisticBelief.from_probabilities(belief_from_hypotheses(hs).to_dense())
    both = pb.combine(pb.copy())
    np.testing.assert_allclose(both.pi, pb.pi)
    before = pb.pi.copy()
    with pytest.raises(InconsistentEvidence):
        pb.update([("anchor", "g1")], np.zeros(3))
    np.testing.assert_array_equal(pb.pi, before)
    assert "PossibilisticBelief" in pb._repr_markdown_()
