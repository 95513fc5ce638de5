"""Numbers at the edges (issue 14, "Bad input"): huge weights and costs, NaN, inf, negative counts.

Each is either planned correctly or refused with a typed error naming the value; never an
``IndexError`` from the search, never a wrong "no plan reaches the goal", never a traceback
from the CLI.
"""

from __future__ import annotations

import math
import re

import pytest

from belief.worlds import Semantics
from planning.__main__ import main
from planning.domain import MAX_COST
from planning.errors import (
    InvalidConfigError,
    InvalidDomainError,
    InvalidProblemError,
    PlanningParseError,
)
from planning.grounding import CompiledProblem
from planning.parser import parse_domain, parse_problem
from planning.search import plan

from .conftest import DOMAIN, MARK

MARK_TEXT = MARK.read_text()
DOMAIN_TEXT = DOMAIN.read_text()


def weights(w: str, names: tuple[str, ...] = ("h1-r1_2", "h1-r1_3", "h1-r1_4", "h3")) -> str:
    text = MARK_TEXT
    for n in names:
        text = text.replace(f"({n} 1 ", f"({n} {w} ")
    return text


def test_weights_whose_sum_overflows_plan_like_equal_weights(domain):
    ref = plan(domain, parse_problem(MARK_TEXT, domain=domain))
    res = plan(domain, parse_problem(weights("1e308"), domain=domain))
    assert res.plan == ref.plan
    assert res.expected_cost == pytest.approx(ref.expected_cost)
    assert res.success_probability == pytest.approx(1.0)


def test_two_huge_weights_share_the_probability(domain):
    text = weights("1e308", ("h1-r1_2", "h3"))
    res = plan(domain, parse_problem(text, domain=domain))
    assert math.isfinite(res.expected_cost)
    assert res.plan.actions[:2] == (("move", "r1_2"), ("look-at", "pi2"))


@pytest.mark.parametrize("semantics", list(Semantics))
def test_huge_weights_compile_to_finite_priors(domain, semantics):
    c = CompiledProblem(domain, parse_problem(weights("1.7e308"), domain=domain), semantics)
    assert all(math.isfinite(x) and x > 0 for x in c.prior[: c.n_hypotheses])
    assert c.prob_prior[: c.n_hypotheses].sum() == pytest.approx(1.0)


def test_infinite_or_nan_weight_is_a_positioned_parse_error(domain):
    for w in ("1e309", "inf", "nan", "-inf"):
        with pytest.raises(PlanningParseError, match=r"p\.ptl:\d+:\d+: expected a weight"):
            parse_problem(weights(w, ("h3",)), "p.ptl", domain)


def distances(value: str) -> str:
    return re.sub(r"\(distance (\S+) (\S+) = 1\)", rf"(distance \1 \2 = {value})", MARK_TEXT)


def test_huge_cost_fluents_are_refused_not_reported_as_no_plan(domain):
    p = parse_problem(distances("1e308"), domain=domain)
    with pytest.raises(InvalidProblemError, match=r"larger than 1e\+100"):
        plan(domain, p)


def test_cost_at_the_limit_plans(domain):
    res = plan(domain, parse_problem(distances(repr(MAX_COST)), domain=domain))
    assert math.isfinite(res.expected_cost)
    assert res.expected_cost == pytest.approx(2.25 * MAX_COST)  # 2.25 moves expected


def test_huge_constant_cost_is_a_positioned_domain_error():
    text = DOMAIN_TEXT.replace(":cost 1\n", ":cost 1e308\n", 1)
    with pytest.raises(InvalidDomainError, match=r"d\.ptl:\d+:\d+: the cost 1e308"):
        parse_domain(text, "d.ptl")


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("time_budget", math.nan),
        ("time_budget", math.inf),
        ("time_budget", -1.0),
        ("time_budget", 0),
        ("time_budget", "1"),
        ("node_budget", -1),
        ("node_budget", 0),
        ("node_budget", 1.5),
        ("node_budget", True),
        ("max_depth", -1),
        ("max_depth", math.nan),
        ("max_depth", math.inf),
        ("max_depth", 2.0),
        ("semantics", "bogus"),
        ("semantics", 3),
        ("semantics", None),
        ("failure_cost", math.nan),
        ("failure_cost", 1e308),
    ],
)
def test_bad_search_options_are_typed_errors(domain, mark_problem, option, value):
    expected = InvalidProblemError if option == "failure_cost" else InvalidConfigError
    with pytest.raises(expected) as e:
        plan(domain, mark_problem, **{option: value})
    assert isinstance(e.value, ValueError)
    assert option in str(e.value)


def test_compiled_problem_checks_its_semantics(domain, mark_problem):
    with pytest.raises(InvalidConfigError, match="semantics"):
        CompiledProblem(domain, mark_problem, "probabilistic-ish")  # type: ignore[arg-type]
    c = CompiledProblem(domain, mark_problem, "possibilistic")  # type: ignore[arg-type]
    assert c.semantics is Semantics.POSSIBILISTIC


@pytest.mark.parametrize(
    "args",
    [
        ["--time-budget", "nan"],
        ["--time-budget", "-1"],
        ["--node-budget", "-5"],
        ["--max-depth", "-1"],
        ["--failure-cost", "1e308"],
    ],
)
def test_cli_bad_numbers_are_one_line_errors(capsys, args):
    assert main(["plan", str(DOMAIN), str(MARK), *args]) == 2
    err = capsys.readouterr().err
    # one line, the command's name first (planning.cli)
    assert err.count("\n") == 1 and err.startswith(f"python -m planning plan: argument {args[0]}: ")
    assert "Traceback" not in err


@pytest.mark.parametrize("which", ["weights", "costs"])
def test_cli_huge_numbers_never_trace_back(tmp_path, capsys, which):
    p = tmp_path / "p.ptl"
    p.write_text(weights("1e308") if which == "weights" else distances("1e308"))
    code = main(["plan", str(DOMAIN), str(p)])
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    if which == "weights":
        assert code == 0 and "expected-cost: 4.5" in out.out
    else:
        assert code == 5 and out.err.count("\n") == 1 and "larger than" in out.err
