"""Random and mutated text into every planning parser: only the library's typed errors escape.

Domains, problems, printed conditional plans and top-level plans are data: the
parsers read them as s-expressions and never evaluate or unpickle them.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anchoring.errors import AnchoringError, ParseError
from planning.domain import Domain
from planning.grounding import CompiledProblem
from planning.parser import parse_domain, parse_problem
from planning.plan import evaluate
from planning.plan_text import parse_plan
from planning.recovery.toplevel import TopLevelPlan

ROOT = Path(__file__).resolve().parents[2]
DOMAIN_TEXT = (ROOT / "planning" / "domains" / "anchoring.ptl").read_text()
PROBLEMS = {p.name: p.read_text() for p in sorted((ROOT / "planning" / "problems").glob("*.ptl"))}
PLAN_TEXT = (
    "((move r1_2) (look-at pi2) (cond ((mark! pi2 = f) (move r1_3) (look-at pi2) (cond "
    "((mark! pi2 = f) (anchor g1 f) :fail) ((mark! pi2 = t) (anchor g1 pi1) :success))) "
    "((mark! pi2 = t) (anchor g1 pi1) :success)))"
)
TOP_LEVEL = "((move r1_2) (find g1) (go-near g1) (inspect g1) (move r1_3) (reacquire g1))"

TOKENS = [
    "(", ")", "(", ")", " ", "\n", "=", ":", ";", '"', "'", "?x", "nec", "and", "or", "not",
    "exists", "forall", ":precond", ":results", ":execute", ":cost", ":decision", ":objects",
    ":init", ":goal", ":hypotheses", ":domain", "cond", ":success", ":fail", "t", "f", "0",
    "-1", "1e309", "nan", "inf", "-0", "0.5", "1/3", "1e-320", "pi2", "g1", "r1_2", "\x00",
    "\u00e9", "((", "))", "__import__('os')", "#.", "prob", "move", "anchor", "look-at",
]  # fmt: skip


@st.composite
def mutated(draw: st.DrawFn, base: str) -> str:
    """``base`` with a few random deletions, insertions, duplications and swaps."""
    text = base
    for _ in range(draw(st.integers(1, 4))):
        n = len(text)
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 40)))
        op = draw(st.sampled_from(["delete", "insert", "duplicate", "replace", "truncate"]))
        if op == "delete":
            text = text[:i] + text[j:]
        elif op == "insert":
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
        elif op == "duplicate":
            text = text[:i] + text[i:j] + text[i:]
        elif op == "replace":
            tok = draw(st.one_of(st.sampled_from(TOKENS), st.text(max_size=6)))
            text = text[:i] + tok + text[j:]
        else:
            text = text[:j]
    return text


def texts(base: str) -> st.SearchStrategy[str]:
    return st.one_of(
        mutated(base),
        st.text(max_size=80),
        st.lists(st.sampled_from(TOKENS), max_size=30).map(" ".join),
    )


def check(e: AnchoringError, source: str) -> None:
    """A typed error whose message says what is wrong and, for syntax, where."""
    msg = str(e)
    assert msg.strip(), type(e)
    if isinstance(e, ParseError):
        assert source in msg, msg
        assert re.search(r":\d+:\d+", msg), msg


@pytest.fixture(scope="module")
def domain() -> Domain:
    return parse_domain(DOMAIN_TEXT, "anchoring.ptl")


FUZZ = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@FUZZ
@given(text=texts(DOMAIN_TEXT))
def test_domain_parser_raises_only_typed_errors(text: str) -> None:
    try:
        parse_domain(text, "fuzz.ptl")
    except AnchoringError as e:
        check(e, "fuzz.ptl")


@FUZZ
@given(
    data=st.data(),
    name=st.sampled_from(sorted(PROBLEMS)),
)
def test_problem_parser_and_compiler_raise_only_typed_errors(
    domain: Domain, data: st.DataObject, name: str
) -> None:
    text = data.draw(texts(PROBLEMS[name]))
    try:
        problem = parse_problem(text, "fuzz.ptl", domain)
        CompiledProblem(domain, problem)
    except AnchoringError as e:
        check(e, "fuzz.ptl")


@FUZZ
@given(text=texts(PLAN_TEXT))
def test_plan_parser_and_evaluation_raise_only_typed_errors(domain: Domain, text: str) -> None:
    problem = parse_problem(PROBLEMS["mark_example.ptl"], "mark_example.ptl", domain)
    compiled = CompiledProblem(domain, problem)
    try:
        plan = parse_plan(text, "fuzz.plan", domain)
        evaluate(plan, compiled)
    except AnchoringError as e:
        check(e, "fuzz.plan")


@FUZZ
@given(text=texts(TOP_LEVEL))
def test_top_level_plan_parser_raises_only_typed_errors(text: str) -> None:
    try:
        plan = TopLevelPlan.parse(text, "fuzz.top")
    except AnchoringError as e:
        check(e, "fuzz.top")
        return
    assert all(t.kind in ("move", "find", "reacquire", "go-near", "inspect") for t in plan.tasks)


def test_files_are_data_never_code(tmp_path: Path, domain: Domain) -> None:
    """Python in a domain or problem is an unknown word, not something that runs."""
    marker = tmp_path / "ran"
    code = f"__import__('pathlib').Path({str(marker)!r}).touch()"
    for text in (
        DOMAIN_TEXT.replace(":cost", f":cost {code} ", 1),
        f"(ptl-domain x {code})",
    ):
        with pytest.raises(AnchoringError):
            parse_domain(text, "evil.ptl")
    problem = PROBLEMS["mark_example.ptl"].replace("(symbol g1)", f"(symbol g1) ({code})")
    with pytest.raises(AnchoringError):
        parse_problem(problem, "evil.ptl", domain)
    assert not marker.exists()
    for module in (
        "reader",
        "parser",
        "domain_parser",
        "plan_text",
        "recovery/toplevel",
        "formulas",
    ):
        src = (ROOT / "planning" / f"{module}.py").read_text()
        for word in ("eval(", "exec(", "pickle", "marshal", "yaml.load", "compile("):
            assert word not in src, (module, word)
