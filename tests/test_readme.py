"""The README's Python examples run as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
# a ```python block, and the ```text block right after it when it has one: what it prints
BLOCKS = re.findall(r"```python\n(.*?)```(?:\s*```text\n(.*?)```)?", README.read_text(), flags=re.S)


def test_readme_has_examples() -> None:
    assert BLOCKS


def test_every_example_shows_what_it_prints() -> None:
    """A block that prints has its output below it, so a reader sees it without running it."""
    for code, shown in BLOCKS:
        if "print(" in code:
            assert shown, f"no ```text output after the block starting {code[:60]!r}"


@pytest.mark.parametrize(("code", "shown"), BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_readme_block_prints_what_the_readme_shows(
    code: str, shown: str, capsys: pytest.CaptureFixture[str]
) -> None:
    exec(compile(code, str(README), "exec"), {})
    assert capsys.readouterr().out == shown


def test_readme_keeps_exactly_the_two_setup_commands() -> None:
    text = README.read_text()
    assert "make reproduce" in text and "make test" in text
    commands = re.findall(r"^make \w+", text, flags=re.M)
    assert sorted(set(commands)) == ["make reproduce", "make test"]
