"""Faults seen by the executor, and the planner's budgets (issue 8: limits respected)."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest

from anchoring.anchors import AnchorStore
from anchoring.percept import Percept
from experiments.bench import instances as inst
from planning.errors import BudgetExceeded
from planning.grounding import CompiledProblem
from planning.plan import evaluate
from planning.recovery.executor import ExecutionContext, Unforeseen, default_registry
from planning.search import Planner, plan


class _BlindRobot:
    """A robot whose camera reports nothing (a dropped image)."""

    places = ("r1", "r2")
    at = "r1"
    clock = 0.0
    looks = 0

    def look(self, target: str | None = None) -> list[Percept]:
        self.looks += 1
        return []


def test_an_empty_image_is_a_sensor_failure_not_a_missing_mark() -> None:
    """Regression: a dropped image used to be read as ``(mark! pi2 = f)``, lowering the
    belief in the right candidate; it is an unforeseen sensor event now."""
    robot = _BlindRobot()
    ctx = ExecutionContext(robot, AnchorStore(), {})  # type: ignore[arg-type]
    with pytest.raises(Unforeseen, match="camera reported nothing") as info:
        default_registry().run(ctx, "(anchor-find pi2)")
    assert info.value.kind == "sensor"
    assert robot.looks == 1 + ctx.sensor_retries == 3  # retried within a bound
    assert "the camera reported nothing" in ctx.log[-1]


def _problem(k: int, v: int, seed: int = 5):  # type: ignore[no-untyped-def]
    d = inst.anchoring_domain()
    rng = np.random.default_rng(seed)
    return d, inst.problem(inst.mark_search_text(k, v, rng, prior="random", unit=False), d)


@pytest.mark.parametrize("budget", [1, 2, 5, 20, 100, 400])
def test_node_budget_is_honored_with_a_plan_and_bound_or_a_typed_error(budget: int) -> None:
    d, p = _problem(3, 3)
    full = plan(d, p)
    c = CompiledProblem(d, p)
    planner = Planner(c, node_budget=budget)
    try:
        res = planner.run()
    except BudgetExceeded as e:
        assert "budget ran out" in str(e) and "before any plan was found" in str(e)
        assert planner.nodes <= budget + 1
        return
    # never more than one expansion past the budget
    assert res.stats.nodes <= budget + 1
    if res.optimal:
        assert res.expected_cost == pytest.approx(full.expected_cost)
    else:
        assert res.lower_bound <= full.expected_cost + 1e-9 <= res.expected_cost + 1e-9
    assert evaluate(res.plan, c).goal_reached


def test_without_the_greedy_bound_a_tiny_budget_says_no_plan_within_budget() -> None:
    d, p = _problem(3, 3)
    with pytest.raises(BudgetExceeded, match="before any plan was found"):
        plan(d, p, node_budget=1, use_bounds=False)


def test_time_budget_is_honored_on_a_large_instance() -> None:
    d, p = _problem(6, 6)
    t0 = time.perf_counter()
    try:
        res = plan(d, p, time_budget=0.2)
    except BudgetExceeded:
        res = None
    elapsed = time.perf_counter() - t0
    # compiling the problem and building the plan come on top of the search's 0.2 s
    assert elapsed < 5.0
    if res is not None:
        assert res.stats.time_s < 0.2 + 1.0
        assert res.optimal or res.lower_bound <= res.expected_cost + 1e-9


def test_memory_stays_bounded_on_the_largest_benchmark_instance() -> None:
    """8 candidates x 8 places (65 hypotheses): the memo grows with the expanded nodes only.

    (About 3 ms per node on this instance: the node budget bounds memory, the time
    budget bounds time.)
    """
    d, p = _problem(8, 8)
    c = CompiledProblem(d, p)
    tracemalloc.start()
    try:
        planner = Planner(c, node_budget=300)
        try:
            res = planner.run()
            assert not res.optimal and res.stats.nodes <= 301
            assert res.stats.memo_size <= res.stats.nodes
        except BudgetExceeded:
            assert planner.nodes <= 301
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 200 * 2**20, f"peak {peak / 2**20:.0f} MiB"
