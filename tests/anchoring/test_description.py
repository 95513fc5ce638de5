from __future__ import annotations

import pytest
from hypothesis import given, settings

from anchoring import (
    ContradictoryDescriptionError,
    Definiteness,
    DescriptionError,
    ObjectDescription,
    a,
    parse_description,
    the,
)

from .strategies import descriptions

PAPER = "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))"


def test_paper_example_parses_and_prints_unchanged() -> None:
    d = parse_description(PAPER)
    assert d.symbol == "g1"
    assert d.symbols() == ("g1", "b1")
    assert d.definite and d.find("b1").definite
    assert str(d) == PAPER


def test_builder_writes_the_same_description_as_the_parser() -> None:
    built = the("g1", shape="garbage-can").related("near", the("b1", shape="ball").has("mark", "t"))
    assert built == parse_description(PAPER)


def test_nested_relations_to_any_depth() -> None:
    text = (
        "(and (color b = red) (shape b = ball) (near b x = t) (color x = blue) (shape x = box)"
        " (touching x c = t) (color c = green) (shape c = garbage-can))"
    )
    d = parse_description(text)
    assert d.symbols() == ("b", "x", "c")
    box = d.secondaries[0].description
    assert box.symbol == "x"
    assert box.secondaries[0].description.symbol == "c"
    assert box.secondaries[0].relations[0].name == "touching"
    assert str(d) == text


def test_articles_and_value_lists() -> None:
    d = parse_description("(and (a c1) (shape c1 = cup) (color c1 = green red))")
    assert d.definiteness is Definiteness.INDEFINITE
    assert d.property("color") is not None and d.property("color").values == ("green", "red")
    assert str(d) == "(and (a c1) (shape c1 = cup) (color c1 = green red))"
    assert str(the("x")) == "(and (the x))"


def test_literal_order_does_not_matter_for_structure() -> None:
    one = parse_description("(and (shape g1 = cup) (near g1 b1 = t) (shape b1 = ball))")
    two = parse_description("(and (near g1 b1 = t) (shape b1 = ball) (shape g1 = cup))")
    assert one == two


def test_inverse_relation_keeps_its_direction() -> None:
    d = parse_description("(and (shape g1 = cup) (near b1 g1 = t) (shape b1 = ball))")
    rel = d.secondaries[0].relations[0]
    assert rel.inverse
    assert "(near b1 g1 = t)" in str(d)
    assert parse_description(str(d)) == d


def test_primary_can_be_chosen() -> None:
    d = parse_description(PAPER, primary="b1")
    assert d.symbol == "b1" and d.symbols() == ("b1", "g1")
    assert d.secondaries[0].relations[0].inverse


def test_repeated_property_narrows_or_contradicts() -> None:
    d = parse_description("(and (color x = red green) (color x = green blue))")
    assert d.property("color") is not None and d.property("color").values == ("green",)
    with pytest.raises(ContradictoryDescriptionError, match=r"color.*1:\d+"):
        parse_description("(and (color x = red) (shape x = ball) (color x = green))")
    assert the("x", color="red").has("color", "red", "green").property("color").values == ("red",)  # type: ignore[union-attr]
    with pytest.raises(ContradictoryDescriptionError):
        the("x", color="red").has("color", "green")


def test_builder_rejects_trees_that_repeat_a_symbol() -> None:
    ball = a("b1", shape="ball")
    with pytest.raises(DescriptionError, match="appears twice"):
        the("g1").related("near", ball).related("near", the("x").related("near", ball))


def test_related_twice_to_the_same_object_adds_relations() -> None:
    ball = a("b1", shape="ball")
    d = the("g1", shape="cup").related("near", ball).related("touching", ball)
    assert len(d.secondaries) == 1
    assert [r.name for r in d.secondaries[0].relations] == ["near", "touching"]
    assert parse_description(str(d)) == d
    with pytest.raises(ContradictoryDescriptionError):
        d.related("near", ball)


def test_markdown_repr_lists_every_symbol() -> None:
    md = parse_description(PAPER)._repr_markdown_()
    assert "| g1 | primary |" in md and "| b1 | secondary of g1 |" in md


@settings(max_examples=200, deadline=None)
@given(descriptions())
def test_parse_of_print_is_identity(d: ObjectDescription) -> None:
    assert parse_description(str(d)) == d
