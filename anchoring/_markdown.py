"""Markdown tables, the one way every package writes them.

A GitHub-flavoured table: a header line, a ``|---|`` line, one line per row, cells set
off by ``" | "``. It lives in the lowest room, ``anchoring``, because every package
writes such tables (the notebooks' ``_repr_markdown_``, the experiments' reports) and
none may import a room above its own. Written here rather than taken from ``tabulate``
(0.10): its ``github`` and ``pipe`` formats pad every column to its widest cell, and with
the alignment off still draw the ``---`` rule that wide, so the reports' committed
tables would all change; it leaves a ``|`` inside a cell unescaped; and ``anchoring``
would need a dependency beyond numpy.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["markdown_table"]


def markdown_table(header: Sequence[object], rows: Iterable[Sequence[object]]) -> str:
    r"""The rows under the header as a Markdown table, without a final newline.

    Cells are written with ``str``; a ``|`` inside a cell is escaped (``\|``) so that
    it stays in its cell.

    Raises
    ------
    ValueError
        A row with another number of cells than the header, or a cell with a line
        break (a table cell holds one line).
    """
    width = len(header)
    if width == 0:
        raise ValueError("a Markdown table needs at least one column")
    lines = [_line(header, "the header"), "|" + "---|" * width]
    for i, row in enumerate(rows):
        if len(row) != width:
            raise ValueError(
                f"row {i} of a Markdown table has {len(row)} cells, the header {width}"
            )
        lines.append(_line(row, f"row {i}"))
    return "\n".join(lines)


def _line(cells: Sequence[object], where: str) -> str:
    texts = []
    for j, cell in enumerate(cells):
        text = str(cell)
        if "\n" in text or "\r" in text:
            raise ValueError(f"cell {j} of {where} of a Markdown table has a line break")
        texts.append(text.replace("|", "\\|"))
    return "| " + " | ".join(texts) + " |"
