from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from experiments import cli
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


def test_a_benchmarks_command_line_is_the_shared_one(tmp_path: Path) -> None:
    def options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--repeats", type=int, default=3, help="repeats (default 3)")

    p = cli.bench_parser("python -m x", "what it does", Path("results/x"), "tiny", options)
    flags = [a.option_strings[0] for a in p._actions]
    assert flags == ["-h", "--out", "--quick", "--repeats", "--no-progress"]
    args = p.parse_args(["--quick", "--out", str(tmp_path)])
    assert (args.out, args.quick, args.repeats, args.no_progress) == (tmp_path, True, 3, False)
    assert "exit codes:" in p.format_help()
    without = [a.dest for a in cli.bench_parser("python -m x", "what", Path("x"))._actions]
    assert "quick" not in without and "no_progress" in without


def test_a_benchmarks_csv_keeps_every_digit_and_its_files_are_announced(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [{"name": "a", "diff": 2.2e-16, "t": 0.123456789012345, "extra": 1}]
    text = cli.table_csv(rows, ["name", "diff", "t"])
    assert text == "name,diff,t\na,2.2e-16,0.123456789012345\n"
    with pytest.raises(KeyError):
        cli.table_csv(rows, ["name", "missing"])
    assert cli.write_results(tmp_path, {"x.md": "# x\n", "x.csv": text}) == 0
    assert (tmp_path / "x.csv").read_text() == text and (tmp_path / "x.md").read_text() == "# x\n"
    assert capsys.readouterr().out == f"wrote {tmp_path}/ (x.md, x.csv)\n"
    assert sorted(f.name for f in tmp_path.iterdir()) == ["x.csv", "x.md"]  # no temporary left
