"""The shared reader of ptl texts: positioned errors, keywords and formulas (paper §4 syntax).

Used by :mod:`planning.domain_parser` and :mod:`planning.parser`; texts are read
with :func:`anchoring.sexpr.read`, so every node knows its line and column.
"""

from __future__ import annotations

import math
from pathlib import Path

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, Node, SList, check_depth, read, read_file, render
from planning.errors import PlanningParseError
from planning.formulas import (
    And,
    Const,
    Eq,
    Exists,
    Forall,
    Formula,
    Literal,
    Nec,
    Not,
    Or,
    Poss,
    is_var,
)

__all__: list[str] = []

_CONNECTIVES = ("and", "or", "not", "exists", "forall", "nec", "poss", "=")

MAX_FORMULA_DEPTH = 100
"""The deepest nesting of lists in one formula (``(not (and (mark x = t)))`` nests 3 deep).

Deeper formulas are a :class:`~planning.errors.PlanningParseError` at the list that goes past
the limit. The shipped domain's formulas nest at most 6 deep.
"""


def number(text: str) -> float | None:
    """The finite number ``text`` spells, or ``None`` (the one number check of the ptl language)."""
    try:
        x = float(text)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


class Reader:
    """Shared helpers: positioned errors and typed accessors."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, node: Node, message: str) -> PlanningParseError:
        return PlanningParseError(message, self.source, node.line, node.column)

    def where(self, node: Node) -> str:
        return f"{self.source}:{node.line}:{node.column}"

    def slist(self, node: Node, what: str) -> SList:
        if not isinstance(node, SList):
            raise self.fail(
                node, f"expected {what} (a parenthesized list), found '{render(node, 80)}'"
            )
        return node

    def atom(self, node: Node, what: str) -> str:
        if not isinstance(node, Atom):
            raise self.fail(node, f"expected {what} (an atom), found a list '{render(node, 80)}'")
        return node.text

    def keywords(
        self, items: tuple[Node, ...], allowed: tuple[str, ...], what: str
    ) -> dict[str, Node]:
        out: dict[str, Node] = {}
        i = 0
        while i < len(items):
            key = items[i]
            if not isinstance(key, Atom) or not key.text.startswith(":"):
                raise self.fail(key, f"expected a keyword of {what} ({' '.join(allowed)})")
            if key.text not in allowed:
                raise self.fail(
                    key,
                    f"unknown keyword {key.text} in {what}; expected one of {' '.join(allowed)}",
                )
            if key.text in out:
                raise self.fail(key, f"keyword {key.text} is given twice in {what}")
            if i + 1 >= len(items):
                raise self.fail(key, f"expected a value after {key.text}")
            out[key.text] = items[i + 1]
            i += 2
        return out

    # ----------------------------------------------------------------- formulas
    def formula(self, node: Node) -> Formula:
        """The formula ``node`` spells; nested at most :data:`MAX_FORMULA_DEPTH` lists deep.

        The depth is checked first, without recursion, so that reading the
        formula (and every later walk of it: grounding, printing) stays well
        within Python's recursion limit.
        """
        try:
            check_depth(node, MAX_FORMULA_DEPTH, self.source, "a formula")
        except ParseError as e:
            raise PlanningParseError(e.reason, e.source, e.line, e.column) from None
        return self._formula(node)

    def _formula(self, node: Node) -> Formula:
        if isinstance(node, Atom):
            if node.text in ("true", "t"):
                return Const(True)
            if node.text in ("false", "nil"):
                return Const(False)
            raise self.fail(node, f"expected a formula, found the atom '{node.text}'")
        if not node.items:
            raise self.fail(node, "expected a formula, found '()'")
        head = node.head()
        if head is None:
            raise self.fail(node, "expected a formula: a list starting with a name or connective")
        rest = node.items[1:]
        if head in ("and", "or"):
            items = tuple(self._formula(x) for x in rest)
            return And(items) if head == "and" else Or(items)
        if head in ("not", "nec", "poss"):
            if len(rest) != 1:
                raise self.fail(node, f"expected ({head} FORMULA) with exactly one formula")
            inner = self._formula(rest[0])
            return Not(inner) if head == "not" else Nec(inner) if head == "nec" else Poss(inner)
        if head in ("exists", "forall"):
            if len(rest) != 2:
                raise self.fail(node, f"expected ({head} (?x ...) FORMULA)")
            vs = self.variables(rest[0])
            body = self._formula(rest[1])
            return Exists(vs, body) if head == "exists" else Forall(vs, body)
        if head == "=":
            if len(rest) != 2:
                raise self.fail(node, "expected (= TERM TERM)")
            return Eq(self.atom(rest[0], "a term"), self.atom(rest[1], "a term"))
        return self.literal(node)

    def variables(self, node: Node) -> tuple[str, ...]:
        lst = self.slist(node, "a list of variables (?x ...)")
        out = []
        for v in lst:
            t = self.atom(v, "a variable")
            if not is_var(t):
                raise self.fail(v, f"expected a variable starting with '?', found '{t}'")
            out.append(t)
        return tuple(out)

    def literal(self, node: Node) -> Literal:
        lst = self.slist(node, "a fluent literal (f args = value)")
        texts = [self.atom(x, "a fluent name, argument or value") for x in lst]
        if not texts:
            raise self.fail(node, "expected a fluent literal (f args = value), found ()")
        name = texts[0]
        if name in _CONNECTIVES:
            raise self.fail(node, f"'{name}' cannot be used as a fluent name")
        if "=" in texts:
            k = texts.index("=")
            if k == 0 or len(texts) != k + 2:
                raise self.fail(node, "expected (fluent args... = value) with one value after '='")
            return Literal(name, tuple(texts[1:k]), texts[k + 1])
        return Literal(name, tuple(texts[1:]), "t")


def read_forms(text: str, source: str) -> list[Node]:
    try:
        return read(text, source)
    except PlanningParseError:
        raise
    except ParseError as e:
        raise PlanningParseError(e.reason, e.source, e.line, e.column) from None


def read_text(p: Path) -> str:
    """The text of file ``p``, or a positioned error (see :func:`anchoring.sexpr.read_file`).

    Regular files of at most 4 MiB only: a FIFO or a device is refused without blocking.
    """
    try:
        return read_file(p)
    except ParseError as e:
        raise PlanningParseError(e.reason, e.source, e.line, e.column) from None
