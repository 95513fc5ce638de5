"""Benchmark of the planner's time budgets on a crowd of candidates (issue 14.3).

Usage::

    python -m experiments.bench_budgets [--n 200] [--budgets 0.1 0.5 1 2 none]
                                        [--none-limit 600] [--no-loop] [--loop-budget 5]

Builds the recovery problem of ``--n`` identical candidates
(:func:`experiments.bench.crowd.crowd_problem`: ``3 n + 1`` hypotheses) once,
then runs :func:`planning.search.plan` with each time budget in a fresh
process, and the recovery loop (both modes) facing the same crowd through
:class:`experiments.bench.crowd.CrowdRobot` with its default time budget per
plan. Prints one table, side by side: the budget, the wall time of the call,
the ratio of the two, the peak resident memory the call added (the child's
``ru_maxrss`` over its size before the call) and the outcome. ``none`` (no
budget) is stopped after ``--none-limit`` seconds and reported as such.
Timings are wall clock on the machine that runs it.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import pickle
import resource
import sys
import time
from collections.abc import Sequence
from typing import Any

from planning.options import check_seconds

__all__ = ["main"]


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _plan_child(blob: bytes, budget: float | None, out: Any) -> None:
    from planning.errors import BudgetExceeded
    from planning.search import plan

    domain, problem = pickle.loads(blob)
    rss0 = _rss_mb()
    t0 = time.perf_counter()
    try:
        r = plan(domain, problem, time_budget=budget)
        what = f"plan, {'optimal' if r.optimal else 'anytime'}, cost {r.expected_cost:.1f}"
    except BudgetExceeded:
        what = "BudgetExceeded"
    except Exception as e:  # reported, not raised: the table is the point
        what = f"{type(e).__name__}: {e}"[:60]
    out.send((time.perf_counter() - t0, _rss_mb() - rss0, what))


def _loop_child(n: int, mode: str, budget: float | None, out: Any) -> None:
    from experiments.bench.crowd import DESCRIPTION, CrowdRobot
    from planning.recovery import Mode, Recovery, RecoveryConfig

    rss0 = _rss_mb()
    t0 = time.perf_counter()
    try:
        cfg = RecoveryConfig(mode=Mode(mode), time_budget=budget)
        report = Recovery(CrowdRobot(n, marked=n // 2 + 1), config=cfg).find("g1", DESCRIPTION)
        what = f"{report.status}: {report.reason}"[:60]
    except Exception as e:
        what = f"{type(e).__name__}: {e}"[:60]
    out.send((time.perf_counter() - t0, _rss_mb() - rss0, what))


def _run(target: Any, args: tuple[Any, ...], limit: float) -> tuple[float, float, str]:
    """Run ``target(*args, conn)`` in a fresh process; stop it after ``limit`` seconds."""
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    p = ctx.Process(target=target, args=(*args, send), daemon=True)
    t0 = time.perf_counter()
    p.start()
    send.close()
    ready = recv.poll(limit)
    if not ready:
        p.kill()
        p.join()
        return time.perf_counter() - t0, math.nan, f"stopped after {limit:g} s"
    wall, mem, what = recv.recv()
    p.join()
    return wall, mem, what


def _budget(text: str) -> float | None:
    if text == "none":
        return None
    try:
        return check_seconds(float(text), "a budget")
    except ValueError as e:  # float() or InvalidConfigError (a ValueError too)
        raise argparse.ArgumentTypeError(
            f"expected seconds > 0 (finite) or 'none', got {text!r}"
        ) from e


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= n <= 2000:
        raise argparse.ArgumentTypeError(f"expected 1 to 2000 candidates, got {n}")
    return n


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print the table; return the exit code."""
    ap = argparse.ArgumentParser(
        prog="python -m experiments.bench_budgets",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--n", type=_positive_int, default=200, help="candidates (default 200)")
    ap.add_argument(
        "--budgets", type=_budget, nargs="+", default=[0.1, 0.5, 1.0, 2.0, None],
        help="time budgets in seconds, 'none' for no budget",
    )  # fmt: skip
    ap.add_argument(
        "--none-limit", type=_budget, default=600.0, help="stop the unbudgeted call after this"
    )
    ap.add_argument("--no-loop", action="store_true", help="skip the recovery-loop rows")
    ap.add_argument(
        "--loop-budget",
        type=_budget,
        default=None,
        help="the loop's time budget per plan (default: RecoveryConfig's)",
    )
    args = ap.parse_args(argv)
    from experiments.bench.crowd import crowd_problem
    from planning.recovery.loop import DEFAULT_TIME_BUDGET

    t0 = time.perf_counter()
    domain, problem = crowd_problem(args.n)
    print(
        f"# {args.n} candidates, {len(problem.hypotheses)} hypotheses "
        f"(problem built in {time.perf_counter() - t0:.1f} s, not counted below)",
        flush=True,
    )
    blob = pickle.dumps((domain, problem))
    rows = []
    head = f"| {'call':<34} | {'budget s':>8} | {'wall s':>8} | {'wall/budget':>11} | "
    head += f"{'peak +MB':>8} | outcome"
    print(head)
    print("|" + "|".join("-" * n for n in (36, 10, 10, 13, 10, 40)) + "|", flush=True)

    def row(call: str, budget: float | None, wall: float, mem: float, what: str) -> None:
        ratio = f"{wall / budget:.2f}" if budget else "-"
        b = f"{budget:g}" if budget else "none"
        line = f"| {call:<34} | {b:>8} | {wall:>8.2f} | {ratio:>11} | {mem:>8.0f} | {what}"
        rows.append(line)
        print(line, flush=True)

    for budget in args.budgets:
        limit = args.none_limit if budget is None else 10 * budget + 60
        wall, mem, what = _run(_plan_child, (blob, budget), limit)
        row("plan()", budget, wall, mem, what)
    if not args.no_loop:
        loop_budget = args.loop_budget if args.loop_budget is not None else DEFAULT_TIME_BUDGET
        for mode in ("paper", "probabilistic"):
            wall, mem, what = _run(_loop_child, (args.n, mode, loop_budget), 1800.0)
            row(f"Recovery.find, {mode} mode (per plan)", loop_budget, wall, mem, what)
    return 0


if __name__ == "__main__":
    sys.exit(main())
