"""Honest outcome classes: an injected bug is an internal error, never a clean failure."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from experiments import faults, reproduce
from experiments.runner import (
    CLEAN_FAILURE,
    CORRECT,
    EXIT_HANG,
    EXIT_INTERNAL_ERROR,
    EXIT_OK,
    HANG,
    INTERNAL_ERROR,
    OUTCOMES,
    WRONG,
    exit_code,
)
from experiments.table1 import classify, trial_outcome
from planning.errors import InvalidProblemError
from planning.recovery.robot import RobotError

pytestmark = pytest.mark.open3d


def _invalid_problem(*args: object, **kwargs: object) -> object:
    raise InvalidProblemError("injected: every generated problem is invalid")


def _bug(*args: object, **kwargs: object) -> object:
    raise IndexError("injected bug")


def _rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(path.read_text().splitlines()))


@pytest.mark.parametrize(
    ("target", "fn", "message"),
    [
        # a library error on a problem the library generated: caught by the recovery loop
        ("planning.recovery.loop.recovery_problem", _invalid_problem, "InvalidProblemError"),
        # an exception out of the trial: caught by the runner
        ("planning.recovery.executor.Executor.run", _bug, "IndexError: injected bug"),
    ],
)
def test_an_injected_bug_is_an_internal_error_in_reproduce_and_faults(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    target: str,
    fn: object,
    message: str,
) -> None:
    monkeypatch.setattr(target, fn)
    common = ["--no-progress", "--workers", "1", "--rows", "a2"]
    code = reproduce.main(["--quick", *common, "--ids", "fresh", "--out", str(tmp_path / "t1")])
    out, err = capsys.readouterr()
    assert code == EXIT_INTERNAL_ERROR
    totals = json.loads(out.strip().splitlines()[-2])  # the last line: "wrote DIR/ (...)"
    assert totals["internal-error"] == 3 and totals["clean-failure"] == 0
    assert "INTERNAL-ERROR a2/0000/paper:" in err and message in err
    trials = _rows(tmp_path / "t1/trials.csv")
    assert {t["outcome"] for t in trials} == {INTERNAL_ERROR}
    assert all(int(t["internal"]) == int(t["anchors"]) for t in trials)
    summary = (tmp_path / "t1/summary.md").read_text()
    assert "| internal errors | hangs |" in summary and "| 0 | 0 | 1 | 0 |" in summary

    code = faults.main(
        ["--quick", *common, "--kinds", "none", "dropout", "--out", str(tmp_path / "f")]
    )
    out, err = capsys.readouterr()
    assert code == EXIT_INTERNAL_ERROR
    totals = json.loads(out.strip().splitlines()[-2])  # the last line: "wrote DIR/ (...)"
    assert totals["internal-error"] == totals["trials"] == 4 and totals["clean-failure"] == 0
    assert message in err
    for s in _rows(tmp_path / "f/summary.csv"):
        assert int(s["internal"]) == int(s["anchors"]) and int(s["clean"]) == 0
        assert int(s["internal_trials"]) == int(s["trials"])
    assert "| internal errors | hangs |" in (tmp_path / "f/summary.md").read_text()


def test_the_loop_tells_an_exception_from_a_decision(monkeypatch: pytest.MonkeyPatch) -> None:
    from anchoring.anchors import Functionality, Outcome, Status
    from planning.recovery import loop

    rec = object.__new__(loop.Recovery)
    rec.ctx = SimpleNamespace(cost=0.0, log=[])  # type: ignore[assignment]
    outcome = Outcome(Functionality.FIND, "c1", Status.AMBIGUOUS, reason="ambiguous")

    def run_raising(exc: Exception) -> loop.RecoveryReport:
        def _run(*args: object) -> None:
            raise exc

        monkeypatch.setattr(rec, "_run", _run)
        return rec._resolve("c1", None, outcome, "find")  # type: ignore[arg-type]

    bug = run_raising(InvalidProblemError("distance from a to b is nan"))
    assert bug.status == "failed"
    assert bug.error == bug.reason == "InvalidProblemError: distance from a to b is nan"
    decided = run_raising(loop._CannotGoOn("the robot could not reach a place (last: blocked)"))
    assert decided.status == "failed" and decided.error is None
    assert decided.reason == "the robot could not reach a place (last: blocked)"
    # the robot's driver failed: not the library's error, a failure with the robot's reason
    robot = run_raising(RobotError("the camera gave no frame"))
    assert robot.status == "failed" and robot.error is None
    assert robot.reason == "the robot failed: the camera gave no frame"
    with pytest.raises(KeyError):  # anything else is not caught: the runner records it
        run_raising(KeyError("d7"))


@pytest.mark.parametrize(
    ("error", "outcome", "code"),
    [
        (RobotError("injected: the camera driver failed"), CLEAN_FAILURE, EXIT_OK),
        (OSError("injected: a bug in a driver's own code"), INTERNAL_ERROR, EXIT_INTERNAL_ERROR),
    ],
)
def test_a_robot_error_is_a_clean_failure_and_any_other_exception_an_internal_error(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    error: Exception,
    outcome: str,
    code: int,
) -> None:
    """Every look of the simulated robot raises: the robot protocol's own error is the robot
    that cannot go on, with its reason; any other exception is counted as an internal error."""

    def look(*args: object, **kwargs: object) -> object:
        raise error

    monkeypatch.setattr("sensors.robot.SimulatedRobot.look", look)
    args = ["--quick", "--no-progress", "--workers", "1", "--rows", "a2", "--kinds", "none"]
    assert faults.main([*args, "--out", str(tmp_path)]) == code
    out, err = capsys.readouterr()
    totals = json.loads(out.strip().splitlines()[-2])  # the last line: "wrote DIR/ (...)"
    assert totals[outcome] == totals["trials"] == 2
    assert ("INTERNAL-ERROR none/0/a2/0000/paper: " in err) == (outcome == INTERNAL_ERROR)
    for t in _rows(tmp_path / "trials.csv"):
        assert t["outcome"] == outcome and str(error) in t["reason"]
        if outcome == CLEAN_FAILURE:
            assert "the robot failed: injected" in t["reason"] and "Error: " not in t["reason"]
        else:
            assert "OSError: injected" in t["reason"]


def _report(symbol: str, status: str, percept: str | None = None, reason: str = "", error=None):  # type: ignore[no-untyped-def]
    return SimpleNamespace(
        symbol=symbol, status=status, percept=percept, detection=percept, reason=reason, error=error
    )


def test_classify_every_anchoring() -> None:
    scenario = SimpleNamespace(
        targets=[SimpleNamespace(symbol=s) for s in ("g1", "g2", "g3")],
        is_correct=lambda percept, sym: percept == "right",
    )
    cases = [
        ([_report("g1", "anchored", "right")], "", [CORRECT, CLEAN_FAILURE, CLEAN_FAILURE]),
        ([_report("g1", "anchored", "other")], "halted", [WRONG, CLEAN_FAILURE, CLEAN_FAILURE]),
        ([_report("g1", "failed", reason="P = 0.4 < 0.95")], "h", [CLEAN_FAILURE] * 3),
        ([_report("g1", "failed")], "h", [INTERNAL_ERROR, CLEAN_FAILURE, CLEAN_FAILURE]),
        ([_report("g1", "failed", reason="X: y", error="X: y")], "h", [INTERNAL_ERROR] * 3),
    ]
    for reports, halted, want in cases:
        got = classify(scenario, reports, halted or "g1: failed")
        assert [a.outcome for a in got] == want, (reports, halted)
    # not reached, and nothing says why: not a clean failure
    got = classify(scenario, [_report("g1", "anchored", "right")], "")
    assert [a.outcome for a in got] == [CORRECT, INTERNAL_ERROR, INTERNAL_ERROR]
    assert trial_outcome(got) == INTERNAL_ERROR
    assert trial_outcome(classify(scenario, [_report("g1", "conflict", reason="case 5")], "x")) == (
        CLEAN_FAILURE
    )


def test_exit_codes_follow_the_worst_outcome() -> None:
    assert OUTCOMES == (CORRECT, WRONG, CLEAN_FAILURE, INTERNAL_ERROR, HANG)
    assert exit_code([CORRECT, WRONG, CLEAN_FAILURE]) == EXIT_OK
    assert exit_code([CORRECT, HANG]) == EXIT_HANG
    assert exit_code([HANG, INTERNAL_ERROR]) == EXIT_INTERNAL_ERROR
    for cmd in (faults, reproduce):
        text = cmd._parser().format_help()
        assert "1 at least one trial ended in an internal error" in " ".join(text.split())
