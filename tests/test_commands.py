"""Every command line of the library, as a new user meets it: help written for users, the exit
codes of one table, a progress bar that can be turned off, a closed pipe that stops silently."""

from __future__ import annotations

import argparse
import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from planning.cli import EXIT_CODES, ExitCode

ROOT = Path(__file__).resolve().parents[1]

COMMANDS = {
    "python -m planning plan": "planning.__main__",
    "python -m experiments reproduce": "experiments.reproduce",
    "python -m experiments demo": "experiments.demo",
    "python -m experiments faults": "experiments.faults",
    "python -m experiments explain": "experiments.explain",
    "python -m experiments calibrate": "experiments.calibrate",
    "python -m experiments.bench_belief": "experiments.bench_belief",
    "python -m experiments.bench_bound": "experiments.bench_bound",
    "python -m experiments.bench_budgets": "experiments.bench_budgets",
    "python -m experiments.bench_localization": "experiments.bench_localization",
    "python -m experiments.bench_noisy_bound": "experiments.bench_noisy_bound",
    "python -m experiments.bench_planner": "experiments.bench_planner",
    "python -m experiments.bench.table1_problems": "experiments.bench.table1_problems",
    "python -m experiments.bench_sensors": "experiments.bench_sensors",
    "python -m experiments.sensors_figures": "experiments.sensors_figures",
}
LONG_RUNS = [c for c in COMMANDS if "bench_" in c or c.split()[-1] in ("reproduce", "faults")]
LONG_RUNS.append("python -m experiments calibrate")
MARKUP = re.compile(r"``|:(func|mod|class|data|meth|attr):|\bissue \d|\(issue|§\d+\.\d")


def _parser(command: str) -> argparse.ArgumentParser:
    parser: argparse.ArgumentParser = importlib.import_module(COMMANDS[command])._parser()
    if command == "python -m planning plan":
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices["plan"]
    return parser


@pytest.mark.parametrize("command", list(COMMANDS))
def test_help_is_written_for_users(command: str) -> None:
    parser = _parser(command)
    assert parser.prog == command
    text = parser.format_help()
    assert not MARKUP.search(text), MARKUP.search(text)
    assert parser.description and len(parser.description) > 40  # says what the command does
    for action in parser._actions:
        if not action.option_strings or isinstance(action, argparse._HelpAction):
            continue  # positional arguments and -h
        assert action.help and ("default" in action.help or action.required), action.dest


@pytest.mark.parametrize("command", list(COMMANDS))
def test_help_lists_the_exit_codes_of_the_one_table(command: str) -> None:
    text = _parser(command).format_help()
    epilog = text[text.index("exit codes:") :]
    codes = [int(m) for m in re.findall(r"^  (\d+) ", epilog, flags=re.M)]
    assert codes == sorted(codes) and {0, 2, 130, 141} <= set(codes) <= set(map(int, ExitCode))
    flat = " ".join(epilog.split())
    for code in codes:
        if code != ExitCode.FAILURES:  # its meaning is the command's own
            assert f"{code} {' '.join(EXIT_CODES[ExitCode(code)].split())}" in flat


def test_docs_have_the_same_table_of_exit_codes() -> None:
    text = (ROOT / "docs" / "cli.md").read_text()
    for code, meaning in EXIT_CODES.items():
        assert f"| {int(code)} | {meaning} |" in text, code


@pytest.mark.parametrize("command", LONG_RUNS)
def test_every_long_run_can_turn_its_progress_bar_off(command: str) -> None:
    parser = _parser(command)
    flags = {s for a in parser._actions for s in a.option_strings}
    assert "--no-progress" in flags


PLAN = ["planning", "plan", "planning/domains/anchoring.ptl", "planning/problems/mark_example.ptl"]


@pytest.mark.parametrize("argv", [PLAN, ["experiments", "demo"], ["experiments", "--help"]])
def test_a_closed_pipe_is_silent_with_exit_code_141(argv: list[str]) -> None:
    """``python -m planning plan ... | head -1``: the reader is gone before the command writes a
    byte; no traceback, no message, exit code 141."""
    read, write = os.pipe()
    os.close(read)
    try:
        done = subprocess.run(
            [sys.executable, "-m", *argv],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
            check=False,
        )
    finally:
        os.close(write)
    assert (done.returncode, done.stderr) == (ExitCode.BROKEN_PIPE, "")


def test_experiments_without_a_command_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    from experiments.__main__ import main

    assert main([]) == ExitCode.USAGE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no command given; the commands are reproduce" in err


README = (ROOT / "README.md").read_text()


def test_the_readme_gives_every_command_in_the_form_a_fresh_shell_runs() -> None:
    bare = [
        m.start()
        for m in re.finditer(r"python -m", README)
        if not README[: m.start()].endswith(".venv/bin/")
    ]
    assert not bare, [README[i - 30 : i + 30] for i in bare]


def test_the_readme_s_noisy_recipe_prints_what_the_readme_shows(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import shlex

    from planning.__main__ import main

    command, shown = re.search(
        r"```sh\n(\.venv/bin/python -m planning plan [^`]*?)```\n\n```text\n(.*?)```", README, re.S
    ).groups()  # type: ignore[union-attr]
    words = shlex.split(command.replace("\\\n", " "))
    assert words[:3] == [".venv/bin/python", "-m", "planning"]
    monkeypatch.chdir(ROOT)
    assert main(words[3:]) == ExitCode.OK
    printed = capsys.readouterr().out

    def steady(text: str) -> list[str]:
        return [line for line in text.splitlines() if not line.startswith("planning-time-s:")]

    assert steady(printed) == steady(shown)
    assert "success-probability: 0.902007" in printed
