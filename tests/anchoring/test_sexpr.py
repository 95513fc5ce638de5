from __future__ import annotations

import contextlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, SList, parse_one, read, render


def test_reads_nested_lists_with_positions() -> None:
    (form,) = read("(and\n  (shape g1 = cup) ; a comment\n  (near g1 b1 = t))", "x.ptl")
    assert isinstance(form, SList)
    assert form.head() == "and"
    lit = form[2]
    assert isinstance(lit, SList)
    assert (lit.line, lit.column) == (3, 3)
    assert [str(x) for x in lit] == ["near", "g1", "b1", "=", "t"]


def test_strings_and_escapes_round_trip() -> None:
    (form,) = read('(say "a b \\" c")')
    assert isinstance(form, SList)
    s = form[1]
    assert isinstance(s, Atom) and s.quoted and s.text == 'a b " c'
    assert read(render(form)) == [form]


@pytest.mark.parametrize(
    ("text", "line", "column", "words"),
    [
        ("(a (b c)", 1, 1, "unclosed"),
        ("(a b))", 1, 6, "unexpected ')'"),
        ('(a "b', 1, 4, "unterminated string"),
        ("\n\n   )", 3, 4, "unexpected ')'"),
    ],
)
def test_errors_name_line_and_column(text: str, line: int, column: int, words: str) -> None:
    with pytest.raises(ParseError) as err:
        read(text, "f.ptl")
    assert (err.value.line, err.value.column, err.value.source) == (line, column, "f.ptl")
    assert words in str(err.value)
    assert str(err.value).startswith(f"f.ptl:{line}:{column}:")


def test_parse_one_rejects_empty_and_extra_text() -> None:
    with pytest.raises(ParseError, match="empty"):
        parse_one("  ; nothing\n")
    with pytest.raises(ParseError, match="more text") as err:
        parse_one("(a) (b)")
    assert err.value.column == 5


atoms = st.text(st.characters(codec="ascii", exclude_characters='();"\\'), min_size=1).filter(
    lambda s: s.isprintable() and not any(c.isspace() for c in s)
)  # control characters are not allowed in atoms (tests/anchoring/test_deep_and_bad_text.py)
nodes = st.recursive(
    atoms.map(Atom),
    lambda kids: st.lists(kids, max_size=4).map(lambda xs: SList(tuple(xs))),
    max_leaves=12,
)


@given(nodes)
def test_render_then_read_is_identity(node: Atom | SList) -> None:
    assert read(render(node)) == [node]


@given(st.text(max_size=60))
def test_reader_raises_only_parse_errors(text: str) -> None:
    with contextlib.suppress(ParseError):
        read(text)
