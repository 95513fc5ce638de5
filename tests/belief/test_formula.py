"""Formulas in the paper's syntax, simplification, worlds, and weighted-world rendering."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from belief import FALSE, TRUE, BeliefError, Fact, WeightedWorld, conj, disj, models, neg
from belief.formula import evaluate, holds
from belief.weighted import merge_worlds, render_hypotheses, worlds_table

M2 = Fact(("mark", "pi2"), ("t",))
M4 = Fact(("mark", "pi4"), ("f",))
A = Fact(("anchor", "g1"), ("pi1",))
DOMS = {("mark", "pi2"): ("t", "f"), ("mark", "pi4"): ("t", "f"), ("anchor", "g1"): ("pi1", "f")}


def test_printing_in_paper_style() -> None:
    assert str(conj(M2, M4, A)) == "(and (mark pi2 = t) (mark pi4 = f) (anchor g1 = pi1))"
    assert str(disj(M2, M4)) == "(or (mark pi2 = t) (mark pi4 = f))"
    assert str(neg(M2)) == "(not (mark pi2 = t))"
    assert str(Fact(("mark", "pi2"), ("t", "f"))) == "(mark pi2 = t f)"
    assert str(TRUE) == "true"
    assert str(FALSE) == "false"


def test_simplification() -> None:
    assert conj() == TRUE
    assert disj() == FALSE
    assert conj(M2, TRUE) == M2
    assert conj(M2, FALSE) == FALSE
    assert disj(M2, TRUE) == TRUE
    assert disj(M2, FALSE) == M2
    assert conj(conj(M2, M4), A) == conj(M2, M4, A)
    assert conj(M2, M2) == M2
    assert neg(neg(M2)) == M2
    assert neg(TRUE) == FALSE


def test_models_enumerate_worlds() -> None:
    ws = list(models(conj(disj(M2, M4), A), DOMS, over=list(DOMS)))
    assert len(ws) == 3
    assert all(w[("anchor", "g1")] == "pi1" for w in ws)
    assert list(models(conj(M2, neg(M2)), DOMS)) == []
    with pytest.raises(BeliefError):
        list(models(Fact(("odor", "pi1"), ("x",)), DOMS))
    with pytest.raises(BeliefError):
        holds(M2, {})
    assert evaluate(conj(M2, M4), {("mark", "pi2"): "f"}) is False
    assert evaluate(conj(M2, M4), {("mark", "pi2"): "t"}) is None


@given(st.lists(st.sampled_from([M2, M4, A, neg(M2), neg(A)]), min_size=1, max_size=4))
def test_models_agree_with_holds(parts: list) -> None:
    f = disj(conj(*parts), parts[0])
    full = list(models(TRUE, DOMS, over=list(DOMS)))
    sat = list(models(f, DOMS, over=list(DOMS)))
    assert sat == [w for w in full if holds(f, w)]


def test_weighted_worlds_render_as_ptl_hypotheses() -> None:
    w1 = WeightedWorld(0.5, {("mark", "pi2"): "t", ("anchor", "g1"): "pi1"}, "h1")
    w2 = WeightedWorld(0.5, {("mark", "pi2"): "f", ("anchor", "g1"): "f"}, "h3")
    assert render_hypotheses([w1, w2]) == (
        "((0.5 (mark pi2 = t) (anchor g1 = pi1))\n (0.5 (mark pi2 = f) (anchor g1 = f)))"
    )
    assert render_hypotheses([]) == "()"
    merged = merge_worlds([w1, WeightedWorld(0.25, dict(w1.facts), "h4")])
    assert len(merged) == 1
    assert merged[0].weight == 0.75
    assert merged[0].hypothesis == "h1+h4"
    assert "| h1 | 0.5 | t | pi1 |" in worlds_table([w1])
