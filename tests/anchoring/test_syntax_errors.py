"""Bad descriptions get typed errors that name what is wrong and where."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring import (
    AnchoringError,
    ContradictoryDescriptionError,
    DescriptionError,
    InvalidValueError,
    ParseError,
    UndeclaredSymbolError,
    UnknownPropertyError,
    parse_description,
)

from .strategies import descriptions


@pytest.mark.parametrize(
    ("text", "error", "pattern"),
    [
        ("(and (shape g1 = cup) (colour g1 = red))", UnknownPropertyError, r"d\.txt:1:23: .*colour"),
        ("(and (shape g1 = cup) (near g1 b1 = t))", UndeclaredSymbolError, r"d\.txt:1:23:.*'b1'"),
        ("(and (shape g1 = cup)\n (shape g1 = ball))", ContradictoryDescriptionError,
         r"d\.txt:2:2:.*'g1'.*cup"),
        ("(and (the g1) (a g1) (shape g1 = cup))", ContradictoryDescriptionError, r"definite"),
        ("(and (mark g1 = maybe))", InvalidValueError, r"'maybe'.*mark.*t f"),
        ("(and (near g1 = t))", DescriptionError, r"relation between two symbols"),
        ("(and (shape g1 g2 = cup))", DescriptionError, r"property of one symbol"),
        ("(and (shape g1 = cup) (near g1 b1 = maybe) (shape b1 = ball))", ParseError,
         r"1:23: expected t or f"),
        ("(and (shape g1 cup))", ParseError, r"1:6: expected '='"),
        ("(and (shape g1 =))", ParseError, r"1:16: expected a value"),
        ("(and (shape = cup))", ParseError, r"one symbol .* or two"),
        ("(and)", ParseError, r"1:1: expected at least one literal"),
        ("shape", ParseError, r"expected a description"),
        ("(and (shape g1 = cup)", ParseError, r"1:1: unclosed"),
        ("(and (shape g1 = cup)) (x)", ParseError, r"more text"),
        ("(and (shape g1 = cup) (and (shape g1 = cup)))", ParseError, r"'and' may only stand"),
        ("(and (shape g1 = cup) (shape b1 = ball))", DescriptionError, r"'b1' is not related"),
        ("(and (shape a1 = cup) (near a1 b1 = t) (shape b1 = ball) (near b1 c1 = t)"
         " (shape c1 = box) (near c1 a1 = t))", DescriptionError, r"trees rooted at 'a1'"),
        ("(and (shape a1 = cup) (near a1 a1 = t))", DescriptionError, r"to itself"),
        ("(and ((shape) g1 = cup))", ParseError, r"expected a property or relation name"),
    ],
)  # fmt: skip
def test_bad_description(text: str, error: type[Exception], pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        parse_description(text, source="d.txt")


def test_unknown_primary() -> None:
    with pytest.raises(UndeclaredSymbolError, match="'zz'"):
        parse_description("(and (shape g1 = cup))", primary="zz")


def test_builder_checks_against_a_vocabulary() -> None:
    from anchoring import the

    with pytest.raises(UnknownPropertyError, match="'weight' of symbol 'x'"):
        the("x", weight="heavy").check()


@settings(max_examples=300, deadline=None)
@given(descriptions(max_depth=2), st.data())
def test_mutated_text_raises_only_typed_errors(d, data) -> None:  # type: ignore[no-untyped-def]
    text = str(d)
    i = data.draw(st.integers(0, len(text)))
    j = data.draw(st.integers(i, min(len(text), i + 6)))
    junk = data.draw(st.sampled_from(["", "(", ")", "=", " ", "x", '"', "near", "t f", ";"]))
    mutated = text[:i] + junk + text[j:]
    error: AnchoringError | None = None
    try:
        parse_description(mutated)
    except AnchoringError as e:  # anything else escapes and fails the test
        error = e
    if error is not None:
        assert str(error)
        if isinstance(error, ParseError):
            assert re.match(r"<string>:\d+:\d+: ", str(error))
