"""``python -m planning plan``: --json for scripts, the noisy-sensor recipe, one-line mistakes
(a closed pipe: tests/test_commands.py)."""

from __future__ import annotations

import json

import pytest

import planning.search
from planning.__main__ import NOISY_RECIPE, _parser, main
from planning.cli import ExitCode
from planning.parser import load_domain, load_problem
from planning.plan_text import parse_plan
from planning.search import plan

from .conftest import DOMAIN, MARK, PAPER_PLAN, ROOT

NOISY = ROOT / NOISY_RECIPE[0]
PROG = "python -m planning plan"


def _json(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, object]:
    assert main(["plan", *args, "--json"]) == ExitCode.OK
    out = capsys.readouterr()
    assert out.err == "" and out.out.count("\n") == 1
    got = json.loads(out.out)
    assert isinstance(got, dict)
    return got


def test_json_is_the_plan_and_its_numbers_at_full_precision(
    capsys: pytest.CaptureFixture[str],
) -> None:
    got = _json(capsys, str(DOMAIN), str(MARK))
    assert parse_plan(str(got["plan"])) == parse_plan(PAPER_PLAN)
    assert got["expected_cost"] == 4.5 and got["success_probability"] == 1.0
    assert got["optimal"] is True and got["semantics"] == "probabilistic"
    assert set(got) >= {"worst_case_cost", "objective", "lower_bound", "nodes", "planning_time_s"}


def test_json_round_trips_the_planner_s_floats(capsys: pytest.CaptureFixture[str]) -> None:
    """The noisy recipe's numbers have many digits: the JSON reads back as the same floats."""
    got = _json(capsys, *(str(ROOT / a) if a.endswith(".ptl") else a for a in NOISY_RECIPE))
    domain = load_domain(NOISY)
    res = plan(domain, load_problem(MARK, domain), confidence=0.8, failure_cost=100.0)
    assert parse_plan(str(got["plan"])) == res.plan
    for key, value in (
        ("expected_cost", res.expected_cost),
        ("worst_case_cost", res.worst_case_cost),
        ("success_probability", res.success_probability),
        ("objective", res.objective),
        ("penalized_cost", res.objective),
        ("lower_bound", res.lower_bound),
    ):
        assert got[key] == value, key  # exactly: repr round trip
    assert len(repr(res.expected_cost)) > 10  # the test needs digits a %g would cut


def test_the_noisy_recipe_gives_a_real_plan(capsys: pytest.CaptureFixture[str]) -> None:
    args = [str(ROOT / a) if a.endswith(".ptl") else a for a in NOISY_RECIPE]
    assert main(["plan", *args]) == ExitCode.OK
    out = capsys.readouterr().out.splitlines()
    assert "expected-cost: 5.7646" in out and "success-probability: 0.902007" in out
    assert out[0] == "((move r1_2) (look-at pi2)"
    text = " ".join(_help().split())
    assert " ".join(NOISY_RECIPE[1:]) in text and NOISY_RECIPE[0] in text
    assert "expected-cost: 5.7646 and success-probability: 0.902007" in text


def _help() -> str:
    sub = next(a for a in _parser()._actions if a.dest == "command")
    return sub.choices["plan"].format_help()  # type: ignore[attr-defined, no-any-return]


def test_the_noisy_domain_is_the_shipped_domain_with_a_noisy_camera() -> None:
    """anchoring_noisy_camera.ptl repeats anchoring.ptl: only its header and look-at differ."""
    exact = DOMAIN.read_text()
    noisy = NOISY.read_text()
    body = exact[exact.index("(ptl-domain anchoring") :]
    noisy_body = noisy[noisy.index("(ptl-domain anchoring") :]
    exact_look = """      ((and (mark ?y = t) (mark-visible-from ?y = ?p)) (obs (mark! ?y = t)))
      ((not (and (mark ?y = t) (mark-visible-from ?y = ?p))) (obs (mark! ?y = f))))"""
    noisy_look = """      ((and (mark ?y = t) (mark-visible-from ?y = ?p))
       (0.8 (obs (mark! ?y = t))) (0.2 (obs (mark! ?y = f))))
      ((not (and (mark ?y = t) (mark-visible-from ?y = ?p)))
       (0.05 (obs (mark! ?y = t))) (0.95 (obs (mark! ?y = f)))))"""
    assert body.count(exact_look) == 1
    assert noisy_body == body.replace(exact_look, noisy_look)


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        ([str(DOMAIN), "missing.ptl"], ExitCode.BAD_INPUT, "missing.ptl:0:0: cannot read the file"),
        ([str(DOMAIN), str(ROOT)], ExitCode.BAD_INPUT, f"{ROOT}:0:0: cannot read the file"),
        ([str(MARK), str(DOMAIN)], ExitCode.BAD_INPUT, f"{MARK}:7:1: expected (ptl-domain"),
        ([str(DOMAIN), str(MARK), "--confidence", "0"], ExitCode.USAGE, "argument --confidence"),
        ([str(DOMAIN), str(MARK), "--node-budget", "0"], ExitCode.USAGE, "argument --node-budget"),
        (
            [str(DOMAIN), str(MARK), "--failure-cost", "1", "--semantics", "possibilistic"],
            ExitCode.USAGE,
            "--failure-cost needs --semantics probabilistic",
        ),
        (
            [str(DOMAIN), str(MARK), "--success-threshold", "0.5", "--time-budget", "1"],
            ExitCode.USAGE,
            "--success-threshold does not take --time-budget",
        ),
        ([str(DOMAIN), str(MARK), "--json", "--one-line"], ExitCode.USAGE, "argument --one-line"),
        ([str(DOMAIN), str(MARK), "--max-depth", "0"], ExitCode.FAILURES, "no plan: "),
    ],
)
def test_a_mistake_is_one_line_with_its_exit_code(
    capsys: pytest.CaptureFixture[str], args: list[str], code: ExitCode, message: str
) -> None:
    assert main(["plan", *args]) == code
    out = capsys.readouterr()
    assert out.out == "" and out.err.count("\n") == 1, out.err
    assert out.err.startswith(f"{PROG}: {message}"), out.err


def test_ctrl_c_is_one_line_and_exit_code_130(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(*args: object, **kwargs: object) -> object:
        raise KeyboardInterrupt

    monkeypatch.setattr(planning.search, "plan", interrupted)
    assert main(["plan", str(DOMAIN), str(MARK)]) == ExitCode.INTERRUPTED == 130
    out = capsys.readouterr()
    assert out.out == "" and out.err == f"{PROG}: interrupted\n"


def test_a_bug_keeps_its_traceback(monkeypatch: pytest.MonkeyPatch) -> None:
    def bug(*args: object, **kwargs: object) -> object:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(planning.search, "plan", bug)
    with pytest.raises(ZeroDivisionError):
        main(["plan", str(DOMAIN), str(MARK)])
