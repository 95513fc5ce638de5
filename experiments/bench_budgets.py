"""Benchmark of the planner's time budgets on a crowd of candidates.

Usage::

    python -m experiments.bench_budgets [--n 200] [--budgets 0.1 0.5 1 2 none]
                                        [--none-limit 600] [--no-loop] [--loop-budget 5]
                                        [--out DIR] [--no-progress]

Builds the recovery problem of ``--n`` identical candidates
(:func:`experiments.bench.crowd.crowd_problem`: ``3 n + 1`` hypotheses) once,
then runs :func:`planning.search.plan` with each time budget in a fresh
process, and the recovery loop (both modes) facing the same crowd through
:class:`experiments.bench.crowd.CrowdRobot` with its default time budget per
plan. Prints one table, side by side: the budget, the wall time of the call,
the ratio of the two, the peak resident memory the call added (the child's
``ru_maxrss`` over its size before the call) and the outcome. ``none`` (no
budget) is stopped after ``--none-limit`` seconds and reported as such.
Timings are wall clock on the machine that runs it. The table is also written
to ``DIR/bench_budgets.md`` (atomically).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import pickle
import resource
import signal
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments import cli
from planning.options import check_seconds

__all__ = ["main"]


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _plan_child(blob: bytes, budget: float | None, out: Any) -> None:
    from planning.errors import BudgetExceeded
    from planning.search import plan

    _quiet()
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

    _quiet()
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
    try:
        if not recv.poll(limit):
            return time.perf_counter() - t0, math.nan, f"stopped after {limit:g} s"
        wall, mem, what = recv.recv()
        return wall, mem, what
    finally:  # also on Ctrl-C: the child ignores it (_quiet), the parent stops it
        if p.is_alive():
            p.kill()
        p.join()


def _quiet() -> None:
    """In a child: Ctrl-C is the parent's to handle (it stops the child)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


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


PROG = "python -m experiments.bench_budgets"
FILE = "bench_budgets.md"


def _options(p: argparse.ArgumentParser) -> None:
    from planning.recovery.loop import DEFAULT_TIME_BUDGET

    p.add_argument("--n", type=_positive_int, default=200, help="candidates (default 200)")
    p.add_argument(
        "--budgets",
        type=_budget,
        nargs="+",
        default=[0.1, 0.5, 1.0, 2.0, None],
        help="time budgets in seconds, 'none' for no budget (default 0.1 0.5 1 2 none)",
    )
    p.add_argument(
        "--none-limit",
        type=_budget,
        default=600.0,
        help="stop the call without a budget after this many seconds (default 600)",
    )
    p.add_argument(
        "--no-loop",
        action="store_true",
        help="skip the recovery-loop rows (default: run them)",
    )
    p.add_argument(
        "--loop-budget",
        type=_budget,
        default=None,
        help=f"the loop's time budget per plan (default: the recovery loop's own, "
        f"{DEFAULT_TIME_BUDGET:g} s)",
    )


def _parser() -> argparse.ArgumentParser:
    return cli.bench_parser(
        PROG,
        "Benchmark the planner's time budgets on a crowd of identical candidates "
        "(3 n + 1 hypotheses): plan() with each budget in a fresh process, and the recovery "
        "loop in both modes with its budget per plan; prints one row per call as it ends "
        "(wall time, its ratio to the budget, the peak memory added, the outcome) and writes "
        "the table to --out.",
        Path("results/bench_budgets"),
        options=_options,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table and write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    from experiments.bench.crowd import crowd_problem
    from planning.recovery.loop import DEFAULT_TIME_BUDGET

    out = cli.writable_dir(args.out)
    t0 = time.perf_counter()
    domain, problem = crowd_problem(args.n)
    title = (
        f"# {args.n} candidates, {len(problem.hypotheses)} hypotheses "
        f"(problem built in {time.perf_counter() - t0:.1f} s, not counted below)"
    )
    print(title, flush=True)
    blob = pickle.dumps((domain, problem))
    head = f"| {'call':<34} | {'budget s':>8} | {'wall s':>8} | {'wall/budget':>11} | "
    head += f"{'peak +MB':>8} | outcome"
    rule = "|" + "|".join("-" * n for n in (36, 10, 10, 13, 10, 40)) + "|"
    lines = [head, rule]
    print(head)
    print(rule, flush=True)
    loop_budget = args.loop_budget if args.loop_budget is not None else DEFAULT_TIME_BUDGET
    modes = [] if args.no_loop else ["paper", "probabilistic"]
    bar = tqdm(total=len(args.budgets) + len(modes), unit="call", disable=args.no_progress)

    def row(call: str, budget: float | None, wall: float, mem: float, what: str) -> None:
        ratio = f"{wall / budget:.2f}" if budget else "-"
        b = f"{budget:g}" if budget else "none"
        line = f"| {call:<34} | {b:>8} | {wall:>8.2f} | {ratio:>11} | {mem:>8.0f} | {what}"
        lines.append(line)
        bar.write(line)  # above the bar
        bar.update()

    with bar:
        for budget in args.budgets:
            limit = args.none_limit if budget is None else 10 * budget + 60
            wall, mem, what = _run(_plan_child, (blob, budget), limit)
            row("plan()", budget, wall, mem, what)
        for mode in modes:
            wall, mem, what = _run(_loop_child, (args.n, mode, loop_budget), 1800.0)
            row(f"Recovery.find, {mode} mode (per plan)", loop_budget, wall, mem, what)
    return cli.write_results(out, {FILE: "\n".join([title, "", *lines]) + "\n"})


if __name__ == "__main__":
    raise SystemExit(main())
