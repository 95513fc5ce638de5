"""Command line: ``python -m planning plan DOMAIN PROBLEM [options]``.

Prints the plan in the paper's form (§4), then ``expected-cost: X``,
``success-probability: Y`` and ``planning-time-s: Z`` (``--json``: one JSON
object with every number at full precision). The exit codes are those of every
command of the library (:mod:`planning.cli`): 0 with a plan, 1 when no plan
exists (the reason on stderr), 2 for a bad option, 5 for a domain or problem
file that cannot be used (a one-line message naming the file, line and column).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

from anchoring.errors import AnchoringError
from planning.cli import (
    BadInputError,
    ExitCode,
    FailuresFound,
    Parser,
    UsageError,
    exit_codes_help,
    run_command,
)
from planning.errors import BudgetExceeded, NoPlanError
from planning.options import check_count, check_seconds

__all__ = ["NOISY_RECIPE", "main", "result_json"]

PROG = "python -m planning"

NOISY_RECIPE = (
    "planning/domains/anchoring_noisy_camera.ptl",
    "planning/problems/mark_example.ptl",
    "--confidence",
    "0.8",
    "--failure-cost",
    "100",
)
"""The noisy-sensor recipe of ``plan --help`` and the README (arguments of ``plan``)."""

_NOISY_HELP = f"""\
noisy sensors: a domain whose observations have weighted outcomes, such as \
planning/domains/anchoring_noisy_camera.ptl (the camera misses a visible mark 20% of the time \
and sees one that is not there 5% of the time), has no plan that decides in every branch at the \
default confidence 1: repeated looks never make the belief certain. Give a failure cost, so that \
a branch decides or gives up where looking again is not worth it (--failure-cost 100 alone: \
success probability 0.937 at expected cost 7.17, about 3 s), and a confidence for the least \
probability a decision needs:

  {PROG} plan {NOISY_RECIPE[0]} \\
      {" ".join(NOISY_RECIPE[1:])}

prints a plan of up to seven looks (two from r1_2, two from r1_3, three from r1_4) with \
expected-cost: 5.7646 and success-probability: 0.902007. (A confidence below 1 alone, such as \
--confidence 0.9, looks for a plan whose success probability reaches it as a whole.)"""


def _count(minimum: int) -> Any:
    """A whole number ``>= minimum`` (a depth, a node budget: the planner's own check)."""

    def parse(text: str) -> int:
        try:
            n = check_count(int(text), "it", minimum=minimum, none=False)
        except ValueError:  # int() or InvalidConfigError (a ValueError too)
            raise argparse.ArgumentTypeError(
                f"expected a whole number >= {minimum}, got {text!r}"
            ) from None
        assert n is not None
        return n

    return parse


def _seconds(text: str) -> float:
    """A finite number of seconds > 0 (the planner's own check, :mod:`planning.options`)."""
    try:
        x = check_seconds(float(text), "a time budget")
    except ValueError as e:  # float() or InvalidConfigError (a ValueError too)
        raise argparse.ArgumentTypeError(
            f"expected a finite number of seconds > 0, got {text}"
        ) from e
    assert x is not None
    return x


def _fraction(low_open: bool) -> Any:
    """A number in (0, 1] (``low_open``, a confidence) or [0, 1] (a success threshold)."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        ok = (x > 0.0 if low_open else x >= 0.0) and x <= 1.0  # NaN fails too
        if not ok:
            raise argparse.ArgumentTypeError(
                f"must be in {'(' if low_open else '['}0, 1], got {text}"
            )
        return x

    return parse


def _failure_cost(text: str) -> float:
    """A failure cost, checked by the planner's own rule (``search.check_failure_cost``)."""
    from belief.worlds import Semantics
    from planning.search import check_failure_cost

    try:
        x = check_failure_cost(float(text), Semantics.PROBABILISTIC)
    except ValueError as e:  # float() or InvalidProblemError (a ValueError too)
        raise argparse.ArgumentTypeError(
            f"expected a finite number from 0 to 1e+100, got {text}"
        ) from e
    assert x is not None
    return x


def _parser() -> argparse.ArgumentParser:
    p = Parser(
        prog=PROG,
        description="Recovery planning for perceptual anchoring: plan the observations that "
        "resolve an ambiguous anchoring at the lowest expected cost.",
        epilog=exit_codes_help(ExitCode.BAD_INPUT, failures="no plan exists"),
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="plan")
    q = sub.add_parser(
        "plan",
        help="plan for a problem and print the plan in the paper's form",
        description="Plan for a ptl problem in a ptl domain and print the plan in the paper's "
        "form, then its expected cost, success probability and planning time.",
        epilog=_NOISY_HELP
        + "\n\n"
        + exit_codes_help(ExitCode.BAD_INPUT, failures="no plan exists (the reason on stderr)"),
    )
    q.add_argument("domain", help="a ptl-domain file (e.g. planning/domains/anchoring.ptl)")
    q.add_argument("problem", help="a ptl-problem file (e.g. planning/problems/mark_example.ptl)")
    q.add_argument(
        "--semantics",
        choices=["probabilistic", "possibilistic"],
        default="probabilistic",
        help="probabilistic (default: minimize the expected cost) or possibilistic (minimize "
        "the worst-case cost)",
    )
    q.add_argument(
        "--confidence",
        type=_fraction(low_open=True),
        default=None,
        help="how sure a decision must be, in (0, 1]: P(anchor) or its necessity at least "
        "this (default 1, certainty; with --failure-cost, more probable than all the other "
        "conclusions together: the failure cost says when a decision is sure enough)",
    )
    q.add_argument(
        "--max-depth",
        type=_count(0),
        default=None,
        help="most actions per branch (default 2 n + 2 for n hypotheses)",
    )
    q.add_argument(
        "--success-threshold",
        type=_fraction(low_open=False),
        default=None,
        help="the cheapest plan whose success probability is at least this, in [0, 1]; "
        "branches may give up (default: none, every branch decides; an exhaustive search, for "
        "small problems)",
    )
    q.add_argument(
        "--failure-cost",
        type=_failure_cost,
        default=None,
        help="minimize E[cost] + this * (1 - P(success)), so that a branch may give up (:fail) "
        "where observing more is not worth it (default: none, every branch decides)",
    )
    q.add_argument(
        "--no-control",
        action="store_true",
        help="ignore the domain's control rules (default: apply them)",
    )
    q.add_argument(
        "--node-budget",
        type=_count(1),
        default=None,
        help="anytime: stop after this many belief states and print the best plan found "
        "(default: no budget)",
    )
    q.add_argument(
        "--time-budget",
        type=_seconds,
        default=None,
        help="anytime: stop after this many seconds (> 0) and print the best plan found "
        "(default: no budget)",
    )
    out = q.add_mutually_exclusive_group()
    out.add_argument(
        "--one-line", action="store_true", help="print the plan on one line (default: indented)"
    )
    out.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object instead: the plan on one line and its numbers at full "
        "precision (default: text)",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (:class:`planning.cli.ExitCode`)."""
    return run_command(f"{PROG} plan", _parser(), argv, _plan)


def _plan(args: argparse.Namespace) -> int:
    if args.success_threshold is not None:
        if args.failure_cost is not None:
            raise UsageError("--success-threshold and --failure-cost are two objectives: give one")
        if args.semantics != "probabilistic":
            raise UsageError("--success-threshold needs --semantics probabilistic")
        ignored = [
            flag
            for flag, value in (
                ("--no-control", args.no_control),
                ("--node-budget", args.node_budget is not None),
                ("--time-budget", args.time_budget is not None),
            )
            if value
        ]
        if ignored:
            raise UsageError(f"--success-threshold does not take {', '.join(ignored)}")
    if args.failure_cost is not None and args.semantics != "probabilistic":
        raise UsageError(
            "--failure-cost needs --semantics probabilistic (a possibilistic plan has no "
            "probability of failure to charge)"
        )
    from planning.errors import InvalidDomainError, InvalidProblemError, UndefinedNameError
    from planning.parser import load_domain, load_problem
    from planning.search import plan

    t0 = time.perf_counter()
    try:
        domain = load_domain(args.domain)
        problem = load_problem(args.problem, domain)
    except AnchoringError as e:  # the readers' typed errors name the file, line and column
        raise BadInputError(str(e)) from None
    try:
        if args.success_threshold is not None:
            from belief.worlds import Semantics
            from planning.chance import chance_constrained_plan
            from planning.grounding import CompiledProblem

            confidence = 1.0 if args.confidence is None else args.confidence
            compiled = CompiledProblem(domain, problem, Semantics.PROBABILISTIC, confidence)
            res = chance_constrained_plan(compiled, args.success_threshold, args.max_depth)
        else:
            res = plan(
                domain,
                problem,
                semantics=args.semantics,
                confidence=args.confidence,
                max_depth=args.max_depth,
                use_control=not args.no_control,
                node_budget=args.node_budget,
                time_budget=args.time_budget,
                failure_cost=args.failure_cost,
            )
    except (NoPlanError, BudgetExceeded) as e:
        raise FailuresFound(f"no plan: {e}") from None
    except (InvalidDomainError, InvalidProblemError, UndefinedNameError) as e:
        # found while compiling the problem against the domain (the options are checked above)
        raise BadInputError(f"{args.problem}: {e}") from None
    except RecursionError:
        raise UsageError(
            "the problem is too deep for the planner (give a smaller --max-depth)"
        ) from None
    elapsed = time.perf_counter() - t0
    if args.json:
        print(json.dumps(result_json(res, elapsed, args.failure_cost is not None), allow_nan=False))
        return ExitCode.OK
    print(res.plan.to_text(pretty=not args.one_line))
    print(f"expected-cost: {res.expected_cost:.6g}")
    print(f"success-probability: {res.success_probability:.6g}")
    if args.failure_cost is not None:
        print(f"penalized-cost: {res.objective:.6g}")
    print(f"planning-time-s: {elapsed:.4f}")
    if not res.optimal:
        print(f"lower-bound: {res.lower_bound:.6g}")
    return ExitCode.OK


def result_json(res: Any, planning_time_s: float, penalized: bool = False) -> dict[str, Any]:
    """``plan --json``: the plan (one line, the paper's form) and its numbers.

    Floats are Python floats, which ``json.dumps`` writes with ``repr`` (the shortest text that
    reads back as the same float); a number that is not finite is ``null``.
    """

    def num(x: float) -> float | None:
        x = float(x)
        return x if math.isfinite(x) else None

    out: dict[str, Any] = {
        "plan": res.plan.to_text(pretty=False),
        "expected_cost": num(res.expected_cost),
        "worst_case_cost": num(res.worst_case_cost),
        "success_probability": num(res.success_probability),
        "objective": num(res.objective),
        "lower_bound": num(res.lower_bound),
        "optimal": bool(res.optimal),
        "semantics": res.semantics.value,
        "nodes": int(res.stats.nodes),
        "planning_time_s": planning_time_s,
    }
    if penalized:
        out["penalized_cost"] = out["objective"]
    return out


if __name__ == "__main__":
    sys.exit(main())
