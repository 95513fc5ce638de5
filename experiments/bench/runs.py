"""Timed runs of the offline planners on one instance.

Ours (exact and anytime), the fair exhaustive baseline (:mod:`experiments.bench.fair`), the
reference (:mod:`planning.reference`) and the greedy index. A baseline that reaches its
time limit gets status ``timeout``, ``time_s`` = the limit and ``censored`` true: every
ratio counts it at its limit, as a lower bound.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from typing import Any

from experiments.bench.episodes import WRONG_ANCHOR_PENALTY, penalized_cost
from experiments.bench.fair import fair_plan
from experiments.bench.families import Instance
from experiments.bench.greedy import greedy_index_plan
from experiments.watchdog import TrialTimeout as Timeout
from experiments.watchdog import time_limit
from planning.domain import Domain
from planning.errors import BudgetExceeded, NoPlanError
from planning.grounding import CompiledProblem
from planning.reference import reference_plan
from planning.search import PlanResult, solve

__all__ = ["Timeout", "offline_rows", "proof", "time_limit"]

Row = dict[str, Any]


def proof(r: PlanResult) -> tuple[bool, int | None]:
    """``(unbounded_optimal, depth)`` of a result: proved for every depth, and the depth bound."""
    return r.unbounded_optimal, r.depth


def _result_row(r: PlanResult, elapsed: float, status: str, penalized: bool) -> Row:
    pen = penalized_cost(r)
    unbounded, depth = proof(r)
    return {
        "unbounded_optimal": unbounded,
        "depth_bound": depth,
        "status": status,
        "expected_cost": r.expected_cost,
        "success_probability": r.success_probability,
        "penalized_cost": pen,
        "objective": pen if penalized else r.expected_cost,
        "lower_bound": r.lower_bound,
        "time_s": elapsed,
        "plan_nodes": r.plan.count_nodes(),
        "plan_depth": r.plan.depth,
        "search_nodes": r.stats.nodes,
    }


def _timed(
    fn: Callable[[CompiledProblem], PlanResult],
    make: Callable[[], CompiledProblem],
    limit: float,
    ok_status: Callable[[PlanResult], str],
    penalized: bool,
) -> tuple[Row, PlanResult | None]:
    t0 = time.perf_counter()
    try:
        with time_limit(limit):
            c = make()
            r = fn(c)
    except Timeout:
        return {"status": "timeout", "time_s": limit, "censored": True}, None
    except BudgetExceeded:
        return {"status": "budget-no-plan", "time_s": time.perf_counter() - t0}, None
    except NoPlanError:
        return {"status": "no-plan", "time_s": time.perf_counter() - t0}, None
    elapsed = time.perf_counter() - t0
    return _result_row(r, elapsed, ok_status(r), penalized), r


def offline_rows(
    inst: Instance,
    domain: Domain,
    *,
    exact_cap: float,
    anytime_budget: float,
    ref_cap: float,
    ref_max_hyps: int,
    fair_cap: float,
    fair_max_hyps: int,
    repeats: int = 1,
) -> tuple[list[Row], PlanResult | None]:
    """Rows for ours (exact, anytime), the reference and the greedy index; and our plan.

    ``ours-exact`` is the planner with a ``exact_cap`` time budget: status
    ``optimal`` when it proved the optimum, ``timeout`` otherwise.
    ``ours-anytime`` is the planner with ``anytime_budget``: the plan found and
    its own lower bound (when ``anytime_budget == exact_cap`` the two rows come
    from one run). The reference runs only up to ``ref_max_hyps`` hypotheses,
    within ``ref_cap`` seconds, the fair exhaustive baseline up to ``fair_max_hyps``
    within ``fair_cap`` (on noisy instances at the depth bound our search reports, whose
    optimum ours is then). ``repeats`` > 1 times ours several times and
    keeps the median.

    Noisy instances are planned with the failure cost
    :data:`~experiments.bench.episodes.WRONG_ANCHOR_PENALTY` (ours and the
    reference: some branch may never reach the confidence, and a plan may
    close it as ``:fail``), so their ``objective`` is the penalized cost
    ``E[cost] + penalty * (1 - P(success))``; noise-free ones keep the paper's
    objective, the expected cost of a plan that always reaches the goal.
    """
    make = lambda: inst.compile(domain)  # noqa: E731
    rows: list[Row] = []
    noisy = inst.noise is not None
    fc = WRONG_ANCHOR_PENALTY if noisy else None

    def ours(budget: float) -> Callable[[CompiledProblem], PlanResult]:
        return lambda c: solve(c, time_budget=budget, failure_cost=fc)

    times = []
    row: Row = {}
    res: PlanResult | None = None
    for _ in range(max(1, repeats)):
        row, res = _timed(
            ours(exact_cap),
            make,
            exact_cap + 30.0,
            lambda r: "optimal" if r.optimal else "anytime",
            noisy,
        )
        times.append(row["time_s"])
    row["time_s"] = statistics.median(times)
    exact = dict(row)
    if exact["status"] == "anytime":
        exact = {"status": "timeout", "time_s": row["time_s"], "lower_bound": row["lower_bound"]}
    rows.append({"planner": "ours-exact", **exact})
    if anytime_budget == exact_cap:
        any_row = dict(row)
    else:
        any_row, res_any = _timed(
            ours(anytime_budget),
            make,
            anytime_budget + 30.0,
            lambda r: "optimal" if r.optimal else "anytime",
            noisy,
        )
        if res is None or (res_any is not None and res_any.objective < res.objective):
            res = res_any
    if "lower_bound" in any_row and any_row.get("objective") is not None:
        lb = float(any_row["lower_bound"])
        any_row["gap_own_lb"] = (float(any_row["objective"]) - lb) / lb if lb > 0 else 0.0
    rows.append({"planner": "ours-anytime", **any_row})
    if inst.n_hypotheses <= ref_max_hyps:
        rrow, _ = _timed(
            lambda c: reference_plan(c, failure_cost=fc), make, ref_cap, lambda r: "optimal", noisy
        )
    else:
        rrow = {"status": "not-run", "time_s": math.nan}
    rows.append({"planner": "reference", **rrow})
    if inst.n_hypotheses <= fair_max_hyps:
        # noisy: the optimum depends on the depth bound; search the one our plan reports
        fdepth = proof(res)[1] if (noisy and res is not None) else None
        frow, _ = _timed(
            lambda c: fair_plan(c, max_depth=fdepth, failure_cost=fc),
            make,
            fair_cap,
            lambda r: "optimal",
            noisy,
        )
    else:
        frow = {"status": "not-run", "time_s": math.nan}
    rows.append({"planner": "fair-exhaustive", **frow})
    grow, _ = _timed(
        lambda c: greedy_index_plan(c, max_depth=4 * c.n_worlds + 8),
        make,
        30.0,
        lambda r: "solved",
        noisy,
    )
    grow.pop("lower_bound", None)  # the greedy plan's cost is no lower bound
    rows.append({"planner": "greedy-index", **grow})
    return rows, res
