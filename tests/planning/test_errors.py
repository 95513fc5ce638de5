"""Every bad-input path: parse errors with positions, undefined names, no plan, exit codes."""

from __future__ import annotations

import pytest

from anchoring.errors import AnchoringError, ParseError
from planning.__main__ import main
from planning.errors import (
    InvalidDomainError,
    InvalidProblemError,
    NoPlanError,
    PlanningParseError,
    UndefinedNameError,
)
from planning.parser import parse_domain, parse_problem
from planning.plan_text import parse_plan
from planning.search import plan

from .conftest import DOMAIN, MARK

GOOD_ACTION = """(ptl-action :name (look ?y)
    :precond ( ((?y) (thing ?y)) )
    :results (cond ((seen ?y = t) (obs (seen! ?y = t))) (true (obs (seen! ?y = f)))))"""


def dom(body: str = GOOD_ACTION, fluents: str = "(thing ?y) (seen ?y)") -> str:
    return f"(ptl-domain d\n  (:fluents {fluents})\n  {body})"


def test_errors_are_anchoring_errors():
    assert issubclass(PlanningParseError, ParseError)
    for cls in (UndefinedNameError, InvalidProblemError, NoPlanError, InvalidDomainError):
        assert issubclass(cls, AnchoringError)


@pytest.mark.parametrize(
    ("text", "line", "column", "words"),
    [
        ("(ptl-domain d (:fluents (a))\n  (ptl-action :name (x)", 2, 3, "expected ')'"),
        ("(ptl-domain d (:fluents (a)) (ptl-action :nam (x)))", 1, 42, "unknown keyword :nam"),
        ("(ptl-domain d (:fluents (a)) (ptl-action :precond ()))", 1, 30, "expected :name"),
        ("(ptl-domain d (:fluents (a))\n (ptl-action :name (x) :cost -1))", 2, 30, "cost >= 0"),
        ("(ptl-domain d (:fluents (a))\n (ptl-action :name (x ?y)))", 2, 20, "not bound"),
        ("(ptl-domain d (:fluents (a)) (frob))", 1, 30, "expected (:fluents"),
        (
            "(ptl-domain d (:fluents (thing ?y) (seen ?y))\n (ptl-action :name (l ?y) "
            ":precond (((?y) (thing ?y))) :results (cond ((seen ?y = t) (0.5 (obs (s! ?y = t))) "
            "(0.2 (obs (s! ?y = f)))))))",
            2,
            71,
            "summing to 1",
        ),
        (
            "(ptl-domain d (:fluents (a)) (ptl-action :name (x) :precond (((?z) (a = )))))",
            1,
            68,
            "one value after '='",
        ),
        ("", 1, 1, "exactly one (ptl-domain"),
    ],
)
def test_domain_parse_errors(text, line, column, words):
    with pytest.raises((PlanningParseError, InvalidDomainError)) as ei:
        parse_domain(text, "bad.ptl")
    msg = str(ei.value)
    assert words in msg
    if isinstance(ei.value, PlanningParseError):
        assert (ei.value.source, ei.value.line, ei.value.column) == ("bad.ptl", line, column)
    assert msg.startswith(f"bad.ptl:{line}:{column}:")


def test_undefined_fluent_in_domain():
    with pytest.raises(UndefinedNameError) as ei:
        parse_domain(dom(fluents="(thing ?y)"), "d.ptl")
    assert ei.value.kind == "fluent"
    assert ei.value.name == "seen"
    assert str(ei.value).startswith("d.ptl:5:21:")


def test_undefined_action_in_control_rule():
    text = dom(GOOD_ACTION + "\n  (ptl-control :forbid (jump ?y))")
    with pytest.raises(UndefinedNameError) as ei:
        parse_domain(text, "d.ptl")
    assert ei.value.kind == "action"
    assert "jump" in str(ei.value)


def problem(body: str) -> str:
    return f"(ptl-problem p :domain d :objects (a b)\n {body})"


@pytest.mark.parametrize(
    ("body", "exc", "words"),
    [
        (":init ((thing c)) :goal (nec (seen a = t))", UndefinedNameError, "undefined object 'c'"),
        (":init ((colour a = red)) :goal true", UndefinedNameError, "undefined fluent 'colour'"),
        (":hypotheses ((0 (seen a = t))) :goal true", InvalidProblemError, "weight 0"),
        (
            ":hypotheses ((h -2 (seen a = t))) :goal true",
            InvalidProblemError,
            "weights must be > 0",
        ),
        (":hypotheses ((x (seen a = t))) :goal true", PlanningParseError, "a weight"),
        (":init ((seen a = t) (seen a = f)) :goal true", InvalidProblemError, "contradicts"),
        (":goal (exists (?x) (nec (seen ?y = t)))", PlanningParseError, "not bound"),
        (":init ((thing a)) :goal (nec (seen a t = t))", PlanningParseError, "takes 1 argument"),
        (":init ((thing a))", PlanningParseError, "expected :goal"),
        (":init (() (thing a)) :goal true", PlanningParseError, "expected a fluent literal"),
    ],
)
def test_problem_errors(body, exc, words):
    d = parse_domain(dom(), "d.ptl")
    with pytest.raises(exc) as ei:
        parse_problem(problem(body), "p.ptl", d)
    assert words in str(ei.value)
    assert str(ei.value).startswith("p.ptl:")


def test_problem_for_another_domain():
    d = parse_domain(dom(), "d.ptl")
    text = "(ptl-problem p :domain other :goal true)"
    with pytest.raises(InvalidProblemError, match="domain 'other'"):
        parse_problem(text, "p.ptl", d)


def test_plan_parse_errors():
    with pytest.raises(PlanningParseError) as ei:
        parse_plan("((move r1) (cond))", "plan.txt")
    assert (ei.value.line, ei.value.column) == (1, 12)
    with pytest.raises(PlanningParseError, match="end with"):
        parse_plan("((move r1))")
    with pytest.raises(PlanningParseError, match="observation"):
        parse_plan("((look b) (cond ((move r1) :success)))")
    with pytest.raises(PlanningParseError, match="nothing after :success"):
        parse_plan("(:success (move r1))")


def test_undefined_action_in_plan(domain):
    with pytest.raises(UndefinedNameError) as ei:
        parse_plan("((fly r1_2) :success)", "plan.txt", domain)
    assert ei.value.kind == "action"
    assert str(ei.value).startswith("plan.txt:1:2:")


def test_unreachable_goal_is_a_clear_error(domain):
    # The mark is visible from r9, which is not a place: h1 and h3 cannot be told apart.
    text = MARK.read_text().replace(
        "(mark-visible-from pi2 = r1_4)", "(mark-visible-from pi2 = r9)"
    )
    text = text.replace(":objects (", ":objects (r9 ")
    p = parse_problem(text, "p.ptl", domain)
    with pytest.raises(NoPlanError) as ei:
        plan(domain, p)
    assert "no action tells hypothesis h1-r1_4 from h3" in ei.value.reason
    with pytest.raises(NoPlanError):
        plan(domain, p, use_bounds=False, max_depth=5)


def test_missing_cost_fluent(domain):
    text = MARK.read_text().replace("(distance r1_1 r1_2 = 1)", "")
    p = parse_problem(text, "p.ptl", domain)
    with pytest.raises(InvalidProblemError, match=r"\(distance r1_1 r1_2\)"):
        plan(domain, p)


def test_hidden_dynamic_fluent(domain):
    text = MARK.read_text().replace("(anchor g1 = f))", "(anchor g1 = f) (robot-at = r1_2))")
    p = parse_problem(text, "p.ptl", domain)
    with pytest.raises(InvalidProblemError, match="robot-at"):
        plan(domain, p)


def test_confidence_out_of_range(domain, mark_problem):
    with pytest.raises(InvalidProblemError):
        plan(domain, mark_problem, confidence=1.5)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_cli_exit_codes(tmp_path, capsys):
    bad = _write(
        tmp_path, "bad.ptl", "(ptl-problem p :domain anchoring\n  :goal (nec (anchor g1 = ))"
    )
    assert main(["plan", str(DOMAIN), bad]) == 5
    err = capsys.readouterr().err
    assert f"{bad}:" in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert main(["plan", str(DOMAIN), str(tmp_path / "missing.ptl")]) == 5
    assert "cannot read" in capsys.readouterr().err
    weight = _write(tmp_path, "w.ptl", MARK.read_text().replace("(h3 1 (mark", "(h3 0 (mark"))
    assert main(["plan", str(DOMAIN), weight]) == 5
    assert "weight 0" in capsys.readouterr().err
    text = MARK.read_text().replace(
        "(mark-visible-from pi2 = r1_4)", "(mark-visible-from pi2 = r9)"
    )
    unreachable = _write(tmp_path, "u.ptl", text.replace(":objects (", ":objects (r9 "))
    assert main(["plan", str(DOMAIN), unreachable]) == 1
    err = capsys.readouterr().err
    assert err.startswith("python -m planning plan: no plan:")
    assert "Traceback" not in err
    assert main(["plan", str(DOMAIN), str(MARK), "--confidence", "2"]) == 2
    assert main(["plan", str(DOMAIN)]) == 2
    assert main(["frobnicate"]) == 2
    capsys.readouterr()
