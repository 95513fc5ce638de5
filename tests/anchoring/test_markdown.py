"""The one Markdown table writer (anchoring._markdown), which every package's tables use."""

from __future__ import annotations

import pytest

from anchoring._markdown import markdown_table


def test_table_lines_and_cells() -> None:
    md = markdown_table(["row", "success", "note"], [["a2", "94% [84, 98]", ""], ["d", 3, 0.5]])
    assert md == (
        "| row | success | note |\n|---|---|---|\n| a2 | 94% [84, 98] |  |\n| d | 3 | 0.5 |"
    )
    assert markdown_table(["only"], []) == "| only |\n|---|"


def test_a_pipe_stays_in_its_cell() -> None:
    md = markdown_table(["symbol", "remembered"], [["g1", "color=red|orange"], ["`a|b`", "-"]])
    assert md.splitlines()[2] == "| g1 | color=red\\|orange |"
    assert md.splitlines()[3] == "| `a\\|b` | - |"
    # every line splits into the header's cells at the unescaped pipes
    for line in md.splitlines():
        assert line.replace("\\|", "").count("|") == 3


def test_malformed_tables_are_refused() -> None:
    with pytest.raises(ValueError, match="row 1 of a Markdown table has 1 cells, the header 2"):
        markdown_table(["a", "b"], [["1", "2"], ["3"]])
    with pytest.raises(ValueError, match="cell 0 of row 0 of a Markdown table has a line break"):
        markdown_table(["a"], [["two\nlines"]])
    with pytest.raises(ValueError, match="at least one column"):
        markdown_table([], [])
