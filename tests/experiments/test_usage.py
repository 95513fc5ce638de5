"""Usage errors, not tracebacks: a wrong value on the command line is one line and exit code 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from experiments import cli, faults, reproduce
from experiments.runner import EXIT_USAGE

COMMANDS = {"faults": faults, "reproduce": reproduce}


def _bad_values(tmp_path: Path) -> list[tuple[list[str], str]]:
    afile = tmp_path / "afile"
    afile.write_text("x")
    return [
        (["--seed", "-1"], "argument --seed: must be a non-negative integer, got -1"),
        (["--seed", "1.5"], "argument --seed: not an integer: '1.5'"),
        (["--hang-limit", "inf"], "argument --hang-limit: a time limit must be a positive, finite"),
        (["--hang-limit", "nan"], "argument --hang-limit: a time limit must be a positive, finite"),
        (["--hang-limit", "-3"], "argument --hang-limit: a time limit must be a positive, finite"),
        (["--trials", "0"], "argument --trials: must be from 1 to 10000, got 0"),
        (["--trials", "10000000"], "argument --trials: must be from 1 to 10000, got 10000000"),
        (["--workers", "0"], "argument --workers: must be from 1 to 256, got 0"),
        (["--out", str(afile)], f"--out {afile}: not a directory"),
        (["--out", str(afile / "sub")], f"--out {afile / 'sub'}: "),
        (["--rows"], "argument --rows: expected at least one argument"),
        (["--nope"], "unrecognized arguments: --nope"),
    ]


@pytest.mark.parametrize("name", list(COMMANDS))
def test_bad_values_are_one_line_and_exit_code_2(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for args, message in _bad_values(tmp_path):
        out = tmp_path / "out"
        argv = ["--quick", "--no-progress", "--out", str(out), *args]
        assert COMMANDS[name].main(argv) == EXIT_USAGE, args
        got = capsys.readouterr()
        assert got.out == "", args
        assert got.err.count("\n") == 1, got.err
        assert got.err.startswith(f"python -m experiments {name}: {message}"), (args, got.err)
        assert "--out" in args or not out.exists(), args  # nothing was written


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_run_too_large_is_refused_before_any_trial_is_allocated(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def never(*args: object, **kwargs: object) -> object:
        raise AssertionError("trial_specs was called")

    monkeypatch.setattr(COMMANDS[name], "trial_specs", never)
    argv = ["--no-progress", "--trials", str(cli.MAX_TRIALS), "--out", str(tmp_path / "o")]
    assert COMMANDS[name].main(argv) == EXIT_USAGE
    err = capsys.readouterr().err
    assert f"more than the maximum {cli.MAX_RUN_TRIALS}" in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_fault_rates_must_be_distinct_probabilities(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = ["--out", str(tmp_path)]
    assert faults.main(["--rates", "0.2", "0.2", *out]) == EXIT_USAGE
    assert faults.main(["--rates", "nan", *out]) == EXIT_USAGE
    assert faults.main(["--rates", *out]) == EXIT_USAGE
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "python -m experiments faults: --rates must be distinct, got 0.2 0.2",
        "python -m experiments faults: argument --rates: must be a probability in [0, 1], got nan",
        "python -m experiments faults: argument --rates: expected at least one argument",
    ]


def test_the_command_line_never_shows_a_traceback(tmp_path: Path) -> None:
    for name in COMMANDS:
        for args in (["--seed", "-1"], ["--hang-limit", "inf"], ["--out", "/proc/nope/x"]):
            done = subprocess.run(
                [sys.executable, "-m", "experiments", name, "--quick", *args],
                capture_output=True,
                text=True,
                timeout=120,
                cwd=tmp_path,
            )
            assert done.returncode == EXIT_USAGE, done.stderr
            assert "Traceback" not in done.stderr and done.stderr.count("\n") == 1, done.stderr


def test_help_documents_the_limits_and_exit_codes() -> None:
    for cmd in COMMANDS.values():
        text = " ".join(cmd._parser().format_help().split())
        assert "at most 10000" in text and "at most 200000 trials in a run" in text
        assert "2 usage error" in text and "4 the results store in --out refused" in text
        assert "non-negative integer" in text and "positive, at most 1e+06" in text


def test_a_dask_address_without_a_scheduler_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--quick", "--no-progress", "--kinds", "none", "--rows", "a2", "--dask", "nowhere"]
    assert faults.main([*argv, "--out", str(tmp_path)]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert err == (
        "python -m experiments faults: --dask nowhere: ValueError: missing port number in "
        "address 'nowhere'\n"
    )


def test_a_resume_with_other_trials_into_the_default_folder_is_one_line(tmp_path: Path) -> None:
    """The user's mistake of issue 15: ``reproduce`` again with another ``--trials``."""
    base = [sys.executable, "-m", "experiments", "reproduce", "--rows", "a2", "--semantics",
            "probabilistic", "--workers", "1", "--no-progress"]  # fmt: skip
    first = subprocess.run(
        [*base, "--trials", "1"], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert first.returncode == 0, first.stderr
    assert first.stdout.splitlines()[-1].startswith("wrote results/table1/ (trials.csv, ")
    again = subprocess.run(
        [*base, "--trials", "2"], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert again.returncode == 4 and again.stdout == ""
    assert again.stderr == (
        "python -m experiments reproduce: results/table1 holds trials of another run (trials: "
        "1 != 2); use another --out, or --restart to discard them\n"
    )
