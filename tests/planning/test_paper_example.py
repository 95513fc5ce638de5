"""The paper's example (§4): the printed plan, its cost 4.5, through the API and the CLI."""

from __future__ import annotations

import subprocess
import sys

import pytest

from planning.__main__ import main
from planning.grounding import CompiledProblem
from planning.plan_text import parse_plan
from planning.reference import reference_plan
from planning.search import plan

from .conftest import DOMAIN, MARK, PAPER_PLAN, ROOT


def _norm(text: str) -> str:
    return " ".join(text.split())


def test_plan_is_the_papers(domain, mark_problem):
    res = plan(domain, mark_problem)
    assert res.plan == parse_plan(PAPER_PLAN)
    assert res.plan.to_text() == PAPER_PLAN
    assert res.expected_cost == pytest.approx(4.5)
    assert res.success_probability == pytest.approx(1.0)
    assert res.optimal
    assert res.lower_bound == pytest.approx(4.5)
    assert res.plan.depth == 7
    assert res.plan.count_leaves() == 4


def test_reference_agrees(domain, mark_problem):
    ref = reference_plan(CompiledProblem(domain, mark_problem))
    assert ref.plan == parse_plan(PAPER_PLAN)
    assert ref.expected_cost == pytest.approx(4.5)


def test_possibilistic_gives_the_same_plan(domain, mark_problem):
    res = plan(domain, mark_problem, semantics="possibilistic")
    assert res.plan == parse_plan(PAPER_PLAN)
    assert res.worst_case_cost == pytest.approx(6.0)
    assert res.objective == pytest.approx(6.0)


def test_cli_in_process(capsys):
    assert main(["plan", str(DOMAIN), str(MARK)]) == 0
    out = capsys.readouterr().out
    text, _, tail = out.partition("\nexpected-cost:")
    assert _norm(text) == _norm(PAPER_PLAN)
    lines = ("expected-cost:" + tail).splitlines()
    assert lines[0] == "expected-cost: 4.5"
    assert lines[1] == "success-probability: 1"
    assert lines[2].startswith("planning-time-s: ")
    assert float(lines[2].split()[1]) < 5


def test_cli_subprocess():
    out = subprocess.run(
        [sys.executable, "-m", "planning", "plan", str(DOMAIN), str(MARK)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(PAPER_PLAN + "\n")
    assert "expected-cost: 4.5\n" in out.stdout
    assert "success-probability: 1\n" in out.stdout
    assert out.stderr == ""
