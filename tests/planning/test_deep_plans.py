"""Deep plans and bad files (issue 14.4, 14.6, 14.8): round trips at depth, :execute arity, CLIs.

The planner's printed plan for 170 candidates nests 342 lists deep; it must parse back into an
equal plan (a slow test plans it; a fast one builds the same shape). Special files and huge
files given to the CLI are one-line errors with exit code 5, never a hang or a traceback.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from anchoring import AnchorStore
from belief.observation import Observation
from planning.__main__ import main
from planning.errors import PlanningParseError
from planning.plan import Branch, ConditionalPlan
from planning.plan_text import parse_plan
from planning.recovery.executor import (
    ExecutionContext,
    ExecutionError,
    TaskArityError,
    TaskRegistry,
    default_registry,
)

from .conftest import DOMAIN, MARK

ROOT = Path(__file__).resolve().parents[2]


def mark_search_plan(n: int) -> ConditionalPlan:
    """The shape of the planner's plan for ``n`` candidates: look at each in turn (built bottom up)."""
    plan = ConditionalPlan((("anchor", "g1", "f"),), (), "fail")
    for k in range(n, 0, -1):
        found = ConditionalPlan((("anchor", "g1", f"c{k}"),), (), "success")
        plan = ConditionalPlan(
            (("move", f"r{k}"), ("look-at", f"b{k}")),
            (
                Branch((Observation("mark!", (f"b{k}",), "t"),), found),
                Branch((Observation("mark!", (f"b{k}",), "f"),), plan),
            ),
            None,
        )
    return plan


def depth_of(text: str) -> int:
    d = best = 0
    for c in text:
        d += c == "("
        d -= c == ")"
        best = max(best, d)
    return best


@pytest.mark.parametrize("n", [170, 250])
def test_a_deep_plan_round_trips(n):
    plan = mark_search_plan(n)
    assert plan.depth == 2 * n + 1
    for pretty in (True, False):
        text = plan.to_text(pretty=pretty)
        assert depth_of(text) >= 2 * n
        back = parse_plan(text)
        assert back == plan and hash(back) == hash(plan)
        assert back.count_leaves() == n + 1
        assert back.depth == plan.depth
        assert len(list(back.leaves())) == n + 1


def test_plan_equality_sees_every_difference():
    a, b = mark_search_plan(50), mark_search_plan(50)
    assert a == b
    deep = b
    while deep.branches:
        deep = deep.branches[-1].plan
    c = parse_plan(b.to_text().replace("(anchor g1 f) :fail", "(anchor g1 f) :success"))
    assert c != a
    assert ConditionalPlan() != a


@pytest.mark.slow
def test_the_planners_plan_for_170_candidates_parses_back():
    import experiments.bench.instances as inst
    from planning.search import plan

    d = inst.anchoring_domain()
    res = plan(d, inst.problem(inst.mark_search_text(170, 1), d))
    text = res.plan.to_text()
    assert depth_of(text) >= 340
    assert parse_plan(text, domain=d) == res.plan
    assert parse_plan(res.plan.to_text(pretty=False)) == res.plan


def test_parse_plan_reports_the_first_error_in_reading_order():
    text = "((look-at b1) (cond ((mark! b1 = t) (move (x)) :success) ((mark! b1 = f) 7)))"
    with pytest.raises(PlanningParseError, match=rf":1:{text.index('(x)') + 1}: expected an"):
        parse_plan(text)
    with pytest.raises(PlanningParseError, match="expected a clause"):
        parse_plan("((look-at b1) (cond ((mark! b1 = t) :success) nope))")


# ------------------------------------------------------------------ :execute tasks
def test_execute_forms_with_the_wrong_arity_name_the_task():
    ctx = ExecutionContext(None, AnchorStore(), {})  # type: ignore[arg-type]
    reg = default_registry()
    for form, task in [
        ("(goto)", "goto"),
        ("(goto r1 r2)", "goto"),
        ("(anchor-symbol g1)", "anchor-symbol"),
        ("(anchor-find)", "anchor-find"),
        ("(sense camera)", "sense"),
        ("(aiming-at)", "aiming-at"),
    ]:
        with pytest.raises(TaskArityError, match=f"task '{task}' takes") as e:
            reg.run(ctx, form)
        assert isinstance(e.value, ExecutionError) and isinstance(e.value, ValueError)


def test_a_missing_task_is_an_execution_error():
    ctx = ExecutionContext(None, AnchorStore(), {})  # type: ignore[arg-type]
    with pytest.raises(ExecutionError, match="no task for :execute form"):
        TaskRegistry().run(ctx, "(fly r1)")
    reg = TaskRegistry()
    reg.register("two", lambda c, a: [], arity=2)
    assert reg.copy().run(ctx, "(two a b)") == []
    with pytest.raises(TaskArityError, match="takes 2 argument"):
        reg.copy().run(ctx, "(two a)")
    reg.register("two", lambda c, a: [])  # replaced without an arity: any number
    assert reg.run(ctx, "(two)") == []


# ------------------------------------------------------------------ the CLI
def run_cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "planning", "plan", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        cwd=ROOT,
    )


def test_cli_refuses_a_fifo_without_blocking(tmp_path):
    fifo = tmp_path / "problem.ptl"
    os.mkfifo(fifo)
    r = run_cli(str(DOMAIN), str(fifo), timeout=30)
    assert r.returncode == 5
    assert r.stderr.count("\n") == 1 and "FIFO" in r.stderr, r.stderr


@pytest.mark.parametrize("which", ["domain", "problem"])
def test_cli_refuses_dev_zero_and_directories(tmp_path, capsys, which):
    for bad in ("/dev/zero", str(tmp_path)):
        args = [bad, str(MARK)] if which == "domain" else [str(DOMAIN), bad]
        assert main(["plan", *args]) == 5
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith(f"python -m planning plan: {bad}:0:0: cannot read"), err


@pytest.mark.parametrize(
    "content",
    [
        "(" * 10**5 + ")" * 10**5,
        "(ptl-problem p :domain anchoring :goal " + "(not " * 10**4 + "t" + ")" * 10**4 + ")",
        " " * (4 * 2**20 + 1),
        "(ptl-problem p\x00 :domain anchoring)",
    ],
    ids=["nested-1e5", "formula-1e4", "over-4MiB", "nul"],
)
def test_cli_bad_problem_texts_are_one_line_errors(tmp_path, capsys, content):
    p = tmp_path / "p.ptl"
    p.write_text(content)
    assert main(["plan", str(DOMAIN), str(p)]) == 5
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"python -m planning plan: {p}:"), err[:300]
    assert len(err) < 300
