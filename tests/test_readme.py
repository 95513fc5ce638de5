"""The README's Python examples run as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_has_examples() -> None:
    assert BLOCKS


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_readme_block_runs(code: str) -> None:
    exec(compile(code, str(README), "exec"), {})


def test_readme_keeps_exactly_the_two_setup_commands() -> None:
    text = README.read_text()
    assert "make reproduce" in text and "make test" in text
    commands = re.findall(r"^make \w+", text, flags=re.M)
    assert sorted(set(commands)) == ["make reproduce", "make test"]
