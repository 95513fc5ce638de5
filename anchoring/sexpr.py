r"""A small reader for the paper's Lisp-like syntax, with source positions.

Descriptions (``(and (shape g1 = garbage-can) ...)``), ``ptl-action`` domains,
problems and printed plans all share this syntax. The reader turns text into
:class:`Atom` and :class:`SList` nodes that remember their line and column, so
that every later error can say where it happened. It is written by hand
because the syntax is tiny and no maintained library gives s-expressions with
positions and typed errors; nothing here evaluates the text.

Comments run from ``;`` to the end of the line. Atoms are any run of
characters other than whitespace, parentheses, ``;`` and ``"``; a string in
double quotes is one atom (``\\"`` and ``\\\\`` escape inside it).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from anchoring.errors import ParseError

__all__ = ["Atom", "Node", "SList", "is_atom", "parse_one", "read", "render"]

_DELIMS = frozenset('();"')


@dataclass(frozen=True, slots=True)
class Atom:
    """A symbol, number or string, with its 1-based position in the source."""

    text: str
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)
    quoted: bool = False

    def __str__(self) -> str:
        return render(self)


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesized list, with the position of its opening parenthesis."""

    items: tuple[Atom | SList, ...]
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)

    def __len__(self) -> int:
        return len(self.items)

    def __iter__(self) -> Iterator[Atom | SList]:
        return iter(self.items)

    def __getitem__(self, i: int) -> Atom | SList:
        return self.items[i]

    def __str__(self) -> str:
        return render(self)

    def head(self) -> str | None:
        """The text of the first item when it is an atom, else ``None``."""
        if self.items and isinstance(self.items[0], Atom):
            return self.items[0].text
        return None


Node = Atom | SList


def _tokens(text: str, source: str) -> Iterator[tuple[str, str, int, int]]:
    """Yield ``(kind, text, line, column)`` with kind in ``( ) atom str``."""
    i, n, line, col = 0, len(text), 1, 1
    while i < n:
        c = text[i]
        if c == "\n":
            i, line, col = i + 1, line + 1, 1
        elif c.isspace():
            i, col = i + 1, col + 1
        elif c == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif c in "()":
            yield c, c, line, col
            i, col = i + 1, col + 1
        elif c == '"':
            start_line, start_col = line, col
            i, col = i + 1, col + 1
            chars: list[str] = []
            while True:
                if i >= n:
                    raise ParseError(
                        "unterminated string: expected a closing '\"'",
                        source,
                        start_line,
                        start_col,
                    )
                c = text[i]
                if c == "\\" and i + 1 < n and text[i + 1] in '"\\':
                    chars.append(text[i + 1])
                    i, col = i + 2, col + 2
                    continue
                if c == '"':
                    i, col = i + 1, col + 1
                    break
                if c == "\n":
                    line, col = line + 1, 1
                else:
                    col += 1
                chars.append(c)
                i += 1
            yield "str", "".join(chars), start_line, start_col
        else:
            start = i
            start_col = col
            while i < n and not text[i].isspace() and text[i] not in _DELIMS:
                i += 1
            col += i - start
            yield "atom", text[start:i], line, start_col


def read(text: str, source: str = "<string>") -> list[Node]:
    """Read every top-level form of ``text``.

    Parameters
    ----------
    text : str
        The source text.
    source : str
        Name used in error messages (a file path, or ``"<string>"``).

    Returns
    -------
    list of Node
        The top-level forms in order.

    Raises
    ------
    anchoring.errors.ParseError
        On an unbalanced parenthesis or an unterminated string; the message
        names the source, line and column.
    """
    stack: list[tuple[list[Node], int, int]] = []
    top: list[Node] = []
    for kind, tok, line, col in _tokens(text, source):
        if kind == "(":
            stack.append(([], line, col))
        elif kind == ")":
            if not stack:
                raise ParseError("unexpected ')': no list is open here", source, line, col)
            items, l0, c0 = stack.pop()
            node = SList(tuple(items), l0, c0)
            (stack[-1][0] if stack else top).append(node)
        else:
            atom = Atom(tok, line, col, quoted=kind == "str")
            (stack[-1][0] if stack else top).append(atom)
    if stack:
        _, l0, c0 = stack[-1]
        raise ParseError("unclosed '(': expected ')' before the end of the text", source, l0, c0)
    return top


def parse_one(text: str, source: str = "<string>", what: str = "a form") -> Node:
    """Read exactly one top-level form, or raise a positioned error."""
    forms = read(text, source)
    if not forms:
        raise ParseError(f"expected {what}, found an empty text", source, 1, 1)
    if len(forms) > 1:
        extra = forms[1]
        raise ParseError(
            f"expected a single {what}, found more text after it", source, extra.line, extra.column
        )
    return forms[0]


def is_atom(text: object) -> bool:
    """True when ``text`` is a non-empty string that reads back as one unquoted atom."""
    return (
        isinstance(text, str)
        and text != ""
        and text != "="
        and not any(c.isspace() or c in _DELIMS for c in text)
    )


def _needs_quotes(text: str) -> bool:
    return not is_atom(text) and text != "="


def render(node: Node) -> str:
    """Print a node back in the syntax :func:`read` accepts (one line)."""
    if isinstance(node, Atom):
        if node.quoted or _needs_quotes(node.text):
            escaped = node.text.replace("\\", "\\\\").replace('"', '\\"')
            return f'"{escaped}"'
        return node.text
    return "(" + " ".join(render(x) for x in node.items) + ")"
