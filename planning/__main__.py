"""Command line: ``python -m planning plan DOMAIN PROBLEM [options]``.

Prints the plan in the paper's form (§4), then ``expected-cost: X``,
``success-probability: Y`` and ``planning-time-s: Z``. Exit code 0 with a
plan, 1 when no plan exists (the reason on stderr), 2 for bad input (a
one-line message naming the file, line and column on stderr).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from anchoring.errors import AnchoringError
from planning.errors import BudgetExceeded, NoPlanError
from planning.options import check_seconds

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        """A usage error: one line on stderr (``--help`` has the usage), exit code 2."""
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _count(text: str) -> int:
    """A whole number >= 0 (a depth, a node budget)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text}")
    return n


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


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m planning", description="Recovery planning for perceptual anchoring")
    sub = p.add_subparsers(dest="command", required=True)
    q = sub.add_parser("plan", help="plan for a problem and print the plan in the paper's form")
    q.add_argument("domain", help="a ptl-domain file (e.g. planning/domains/anchoring.ptl)")
    q.add_argument("problem", help="a ptl-problem file")
    q.add_argument(
        "--semantics", choices=["probabilistic", "possibilistic"], default="probabilistic"
    )
    q.add_argument("--confidence", type=float, default=1.0, help="threshold of nec (default 1)")
    q.add_argument("--max-depth", type=_count, default=None, help="actions per branch")
    q.add_argument(
        "--success-threshold",
        type=float,
        default=None,
        help="chance-constrained: cheapest plan with P(success) >= this; branches may give up",
    )
    q.add_argument(
        "--failure-cost",
        type=float,
        default=None,
        help="minimize E[cost] + this * (1 - P(success)); branches may give up (:fail)",
    )
    q.add_argument("--no-control", action="store_true", help="ignore the domain's control rules")
    q.add_argument(
        "--node-budget", type=_count, default=None, help="anytime: belief states to expand"
    )
    q.add_argument("--time-budget", type=_seconds, default=None, help="anytime: seconds (> 0)")
    q.add_argument("--one-line", action="store_true", help="print the plan on one line")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    from planning.parser import load_domain, load_problem
    from planning.search import plan

    t0 = time.perf_counter()
    try:
        if not 0 < args.confidence <= 1:
            print(f"error: --confidence must be in (0, 1], got {args.confidence}", file=sys.stderr)
            return 2
        domain = load_domain(args.domain)
        problem = load_problem(args.problem, domain)
        if args.success_threshold is not None and args.failure_cost is not None:
            print(
                "error: --success-threshold and --failure-cost are two objectives: give one",
                file=sys.stderr,
            )
            return 2
        if args.success_threshold is not None:
            from belief.worlds import Semantics
            from planning.chance import chance_constrained_plan
            from planning.grounding import CompiledProblem

            if args.semantics != "probabilistic":
                print("error: --success-threshold needs --semantics probabilistic", file=sys.stderr)
                return 2
            compiled = CompiledProblem(domain, problem, Semantics.PROBABILISTIC, args.confidence)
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
        print(f"no plan: {e}", file=sys.stderr)
        return 1
    except AnchoringError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RecursionError:
        print(
            "error: the problem is too deep for the planner (raise --max-depth less)",
            file=sys.stderr,
        )
        return 2
    elapsed = time.perf_counter() - t0
    print(res.plan.to_text(pretty=not args.one_line))
    print(f"expected-cost: {res.expected_cost:.6g}")
    print(f"success-probability: {res.success_probability:.6g}")
    if args.failure_cost is not None:
        print(f"penalized-cost: {res.objective:.6g}")
    print(f"planning-time-s: {elapsed:.4f}")
    if not res.optimal:
        print(f"lower-bound: {res.lower_bound:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
