from __future__ import annotations

import subprocess
import sys

import pytest

from experiments.__main__ import main


def test_demo_runs_and_shows_the_worked_example(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "situation: case 2: fail, observe" in out
    assert "b1: percept pi2 does not show mark (partial)" in out
    assert "find c1: conflict" in out


def test_unknown_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["nope"]) == 2
    assert "unknown command 'nope'" in capsys.readouterr().err
    assert main([]) == 2
    assert main(["--help"]) == 0


def test_module_entry_point() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "experiments", "--help"], capture_output=True, text=True, check=True
    )
    assert "demo" in out.stdout
