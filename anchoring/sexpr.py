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

Limits. The reader is iterative (no recursion), and it refuses, with a
:class:`~anchoring.errors.ParseError` naming the source, line and column:

* a text longer than :data:`MAX_TEXT_CHARS` (4 MiB) characters;
* lists nested deeper than :data:`MAX_DEPTH` (1000) levels, at the ``(`` that
  opens level 1001 (the planner's printed plan for 200 candidates nests about
  400 levels deep; the paper's descriptions 2).

:func:`read_file` reads a file for the parsers: regular files only (a FIFO,
a device such as ``/dev/zero`` or a directory is refused at once, without
blocking), at most :data:`MAX_TEXT_CHARS` bytes, UTF-8.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from anchoring.errors import ParseError

__all__ = [
    "MAX_DEPTH",
    "MAX_TEXT_CHARS",
    "Atom",
    "Node",
    "SList",
    "check_depth",
    "is_atom",
    "parse_one",
    "read",
    "read_file",
    "render",
]

_DELIMS = frozenset('();"')

MAX_TEXT_CHARS = 4 * 1024 * 1024
"""The longest text :func:`read` accepts (characters), and file :func:`read_file` (bytes): 4 MiB."""

MAX_DEPTH = 1000
"""The deepest nesting of lists :func:`read` accepts."""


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
            tok = text[start:i]
            if not tok.isprintable():
                k = next(k for k, ch in enumerate(tok) if not ch.isprintable())
                raise ParseError(
                    f"unexpected control character U+{ord(tok[k]):04X} in an atom",
                    source,
                    line,
                    start_col + k,
                )
            col += i - start
            yield "atom", tok, line, start_col


def read(
    text: str,
    source: str = "<string>",
    *,
    max_depth: int = MAX_DEPTH,
    max_chars: int = MAX_TEXT_CHARS,
) -> list[Node]:
    """Read every top-level form of ``text``.

    Parameters
    ----------
    text : str
        The source text.
    source : str
        Name used in error messages (a file path, or ``"<string>"``).
    max_depth, max_chars : int
        The limits (see the module text): deeper nesting or a longer text is
        a :class:`~anchoring.errors.ParseError`.

    Returns
    -------
    list of Node
        The top-level forms in order.

    Raises
    ------
    anchoring.errors.ParseError
        On an unbalanced parenthesis, an unterminated string, a text past the
        limits or one that is not a ``str``; the message names the source,
        line and column.
    """
    if not isinstance(text, str):
        raise ParseError(f"expected a text (str), got {type(text).__name__}", source, 1, 1)
    if len(text) > max_chars:
        raise ParseError(
            f"the text has {len(text)} characters; at most {max_chars} "
            f"({max_chars / 2**20:g} MiB) are read",
            source,
            1,
            1,
        )
    stack: list[tuple[list[Node], int, int]] = []
    top: list[Node] = []
    for kind, tok, line, col in _tokens(text, source):
        if kind == "(":
            if len(stack) >= max_depth:
                raise ParseError(f"lists nested deeper than {max_depth} levels", source, line, col)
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
    """True when ``text`` is a non-empty string that reads back as one unquoted atom.

    Whitespace, parentheses, ``;``, ``"`` and non-printable characters (NUL,
    other control and format characters) are not allowed in an atom.
    """
    return (
        isinstance(text, str)
        and text != ""
        and text != "="
        and text.isprintable()
        and not any(c.isspace() or c in _DELIMS for c in text)
    )


def _needs_quotes(text: str) -> bool:
    return not is_atom(text) and text != "="


def _atom_text(node: Atom) -> str:
    if node.quoted or _needs_quotes(node.text):
        escaped = node.text.replace("\\", "\\\\").replace('"', '\\"')
        return f'"{escaped}"'
    return node.text


def render(node: Node, max_chars: int | None = None) -> str:
    """Print a node back in the syntax :func:`read` accepts (one line).

    Iterative, so any depth prints. With ``max_chars`` the text is cut after
    that many characters and ends in ``...`` (for error messages).
    """
    out: list[str] = []
    size = 0
    # A stack of pending work: a node to print, or a literal string (")" or " ").
    todo: list[Node | str] = [node]
    while todo:
        x = todo.pop()
        if isinstance(x, str):
            piece = x
        elif isinstance(x, Atom):
            piece = _atom_text(x)
        else:
            piece = "("
            todo.append(")")
            for i in range(len(x.items) - 1, -1, -1):
                todo.append(x.items[i])
                if i:
                    todo.append(" ")
        out.append(piece)
        size += len(piece)
        if max_chars is not None and size > max_chars:
            return "".join(out)[:max_chars] + "..."
    return "".join(out)


def check_depth(node: Node, limit: int, source: str, what: str) -> None:
    """Raise a positioned :class:`~anchoring.errors.ParseError` if ``node`` nests past ``limit``.

    Iterative; a consumer that walks ``node`` recursively calls it first, so
    that its recursion stays bounded whatever the text.
    """
    todo: list[tuple[Node, int]] = [(node, 1)]
    while todo:
        x, d = todo.pop()
        if isinstance(x, SList):
            if d > limit:
                raise ParseError(
                    f"{what} nested deeper than {limit} levels", source, x.line, x.column
                )
            todo.extend((y, d + 1) for y in reversed(x.items))


def read_file(path: str | Path, max_bytes: int = MAX_TEXT_CHARS) -> str:
    """The UTF-8 text of the regular file ``path``, or a one-line :class:`ParseError`.

    A FIFO, a device (``/dev/zero``), a socket or a directory is refused
    without reading (and without blocking: the file is opened non-blocking
    and checked with ``fstat`` before any read), so is a file of more than
    ``max_bytes`` bytes (4 MiB), one that is not UTF-8 and one that cannot
    be opened. The error names the file, at line 0, column 0.
    """
    p = str(path)

    def fail(message: str) -> ParseError:
        return ParseError(message, p, 0, 0)

    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as e:
        raise fail(f"cannot read the file: {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = (
                "a directory"
                if stat.S_ISDIR(st.st_mode)
                else "a FIFO (named pipe)"
                if stat.S_ISFIFO(st.st_mode)
                else "a device"
                if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
                else "a socket"
                if stat.S_ISSOCK(st.st_mode)
                else "not a regular file"
            )
            raise fail(f"cannot read the file: it is {kind}, not a regular file")
        if st.st_size > max_bytes:
            raise fail(
                f"the file has {st.st_size} bytes; at most {max_bytes} "
                f"({max_bytes / 2**20:g} MiB) are read"
            )
        chunks: list[bytes] = []
        size = 0
        while True:  # read at most max_bytes + 1: a file that grows is still cut off
            try:
                chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            except OSError as e:
                raise fail(f"cannot read the file: {e.strerror}") from None
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > max_bytes:
                raise fail(f"the file has more than {max_bytes} bytes; at most that many are read")
    finally:
        os.close(fd)
    try:
        return b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError as e:
        raise fail(f"expected a UTF-8 text file (byte {e.start} is not UTF-8)") from None
