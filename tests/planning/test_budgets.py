"""Budgets honoured (issue 14.3): the deadline logic with a fake clock, deep plans, typed errors.

No assertion here times anything: a fake clock checks that the planner reads
the clock between any two long steps and stops at the first reading past its
deadline; ``experiments/bench_budgets.py`` prints the real budget against the
wall time side by side.
"""

from __future__ import annotations

import math
import re
import tracemalloc

import numpy as np
import pytest

import planning.search as search_mod
from belief.observation import Observation
from belief.worlds import Semantics
from experiments.bench import instances as inst
from experiments.bench.crowd import DESCRIPTION, CrowdRobot, crowd_problem
from planning.budgets import Deadline, Stopped, check_count, check_time_budget
from planning.errors import BudgetExceeded, InvalidConfigError
from planning.grounding import CompiledProblem
from planning.heuristics import Bounds
from planning.plan import Branch, ConditionalPlan, evaluate
from planning.recovery import Mode, Recovery, RecoveryConfig
from planning.search import Planner, plan


class FakeClock:
    """Advances ``step`` seconds at every reading; counts the work done between readings."""

    def __init__(self, step: float = 0.001) -> None:
        self.now = 0.0
        self.step = step
        self.reads = 0
        self.work = 0  # long steps since the last reading
        self.most_work = 0  # the most long steps between two readings

    def __call__(self) -> float:
        self.reads += 1
        self.most_work = max(self.most_work, self.work)
        self.work = 0
        self.now += self.step
        return self.now


def _count_work(monkeypatch: pytest.MonkeyPatch, clock: FakeClock) -> None:
    """Count a bound, a belief's successors, a ground action and a hypothesis as long steps."""
    import planning.grounding as grounding_mod

    def counted(f):  # type: ignore[no-untyped-def]
        def g(*a, **k):  # type: ignore[no-untyped-def]
            clock.work += 1
            return f(*a, **k)

        return g

    monkeypatch.setattr(Bounds, "_lower", counted(Bounds._lower))
    monkeypatch.setattr(search_mod, "successors", counted(search_mod.successors))
    monkeypatch.setattr(
        grounding_mod.CompiledProblem, "_ground", counted(grounding_mod.CompiledProblem._ground)
    )


# ------------------------------------------------------------------------ the deadline
def test_deadline_reads_its_clock_and_raises_once_past() -> None:
    clock = FakeClock(step=0.25)
    d = Deadline(1.0, clock)  # reading 1: now 0.25, end 1.25
    assert d.limited and not d.expired()  # 0.5
    d.check()  # 0.75
    assert d.remaining() == pytest.approx(0.25)  # 1.0
    with pytest.raises(Stopped):
        d.check()  # 1.25
    assert d.expired()


def test_a_step_budget_stops_at_the_first_check_past_its_count() -> None:
    clock = FakeClock()
    d = Deadline(None, clock, steps=3)
    assert d.limited and d.spent is None
    for _ in range(3):
        d.check()
    assert d.remaining() == math.inf  # no time budget: seconds are not what it counts
    with pytest.raises(Stopped):
        d.check()
    assert d.spent == "step" and d.expired() and d.remaining() == 0.0
    assert clock.reads == 0  # a step budget alone never reads a clock
    with pytest.raises(InvalidConfigError, match="steps"):
        Deadline(None, steps=0)


def test_with_both_budgets_the_first_to_run_out_is_the_one_spent() -> None:
    d = Deadline(1.0, FakeClock(step=0.25), steps=100)
    spent = [d.expired() for _ in range(10)]
    assert spent.index(True) == 3 and d.spent == "time"
    d = Deadline(100.0, FakeClock(step=0.25), steps=2)
    spent = [d.expired() for _ in range(10)]
    assert spent.index(True) == 2 and d.spent == "step"


def test_no_budget_never_reads_the_clock() -> None:
    clock = FakeClock()
    d = Deadline(None, clock)
    for _ in range(10):
        d.check()
    assert not d.expired() and d.remaining() == math.inf and clock.reads == 0


def test_a_cpu_deadline_reads_the_cpu_clock_only_past_the_wall_deadline() -> None:
    """The CPU clock runs at half the wall clock's pace (a loaded machine): the budget is CPU's."""
    wall = FakeClock(step=1.0)
    cpu_reads = []

    def cpu() -> float:
        cpu_reads.append(wall.now)
        return wall.now / 2

    d = Deadline(3.0, wall, cpu_clock=cpu)  # cpu start 0, wall 1 -> end 4
    for _ in range(2):
        d.check()  # wall 2, 3: no CPU reading
    assert cpu_reads == [0.0]
    d.check()  # wall 4: CPU 2 -> 1 left, end moves to 5 + 1
    assert cpu_reads == [0.0, 4.0] and d.end == 6.0
    with pytest.raises(Stopped):
        d.check()  # wall 6 >= 6: CPU 3, the budget is spent
    assert cpu_reads == [0.0, 4.0, 6.0]
    assert Deadline.cpu(None).end == math.inf


@pytest.mark.parametrize("budget", [0.005, 0.05, 0.5])
def test_planner_stops_at_the_first_reading_past_its_deadline(
    budget: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A large mark problem (121 hypotheses): the planner never works long unchecked."""
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(8, 15, np.random.default_rng(1), prior="random"), d)
    clock = FakeClock(step=0.001)
    _count_work(monkeypatch, clock)
    c = CompiledProblem(d, p)
    planner = Planner(c, time_budget=budget, clock=clock)
    try:
        res = planner.run()
    except BudgetExceeded as e:
        assert "time budget ran out" in str(e)
    else:
        assert not res.optimal and res.lower_bound <= res.objective + 1e-9
        assert evaluate(res.plan, c).goal_reached
    end = planner.deadline.end
    # the search ended at its first reading past the deadline (building the plan of an
    # anytime result reads no clock); it never did more than two long steps unchecked
    assert end <= clock.now < end + 2 * clock.step
    assert clock.most_work <= 2


@pytest.mark.parametrize("steps", [5, 3000, 12000])
def test_a_step_budget_stops_the_planner_at_the_same_point_whatever_the_clock(
    steps: int,
) -> None:
    """The deterministic budget: two clocks of very different speeds, the same answer."""
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(8, 15, np.random.default_rng(1), prior="random"), d)
    answers = []
    for step in (1e-6, 1e-3):
        try:
            res = plan(d, p, step_budget=steps, time_budget=1e6, clock=FakeClock(step=step))
        except BudgetExceeded as e:
            assert "step budget" in str(e) and "before any plan was found" in str(e)
            answers.append(("none", str(e).split(" (")[0]))
        else:
            assert not res.optimal and res.lower_bound <= res.objective + 1e-9
            answers.append((res.plan.to_text(), res.stats.nodes, res.lower_bound))
    assert answers[0] == answers[1]
    if steps == 12000:
        assert answers[0][0] != "none"  # a budget that lets the greedy plan through


def test_a_step_budget_beside_a_deadline_is_a_typed_error() -> None:
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, None), d)
    with pytest.raises(InvalidConfigError, match="step budget"):
        Planner(CompiledProblem(d, p), step_budget=10, deadline=Deadline(1.0))


_CROWDS: dict[int, tuple[object, object]] = {}


def _crowd(n: int) -> tuple[object, object]:
    if n not in _CROWDS:
        _CROWDS[n] = crowd_problem(n)
    return _CROWDS[n]


@pytest.mark.parametrize("n", [40, pytest.param(200, marks=pytest.mark.slow)])
def test_a_crowd_problem_stops_at_its_deadline_with_a_fake_clock(
    n: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Compiling, the bounds' tables and the greedy plan of 3 n + 1 hypotheses: each checked."""
    domain, problem = _crowd(n)
    assert len(problem.hypotheses) == 3 * n + 1  # type: ignore[attr-defined]
    for budget in (0.01, 0.3, 3.0):
        clock = FakeClock(step=0.001)
        _count_work(monkeypatch, clock)
        try:
            res = plan(domain, problem, time_budget=budget, clock=clock)  # type: ignore[arg-type]
        except BudgetExceeded as e:
            assert "time budget" in str(e)
        else:
            assert not res.optimal
        assert budget < clock.now <= budget + 2 * clock.step + 1e-9
        assert clock.most_work <= 2
        monkeypatch.undo()


@pytest.mark.slow
@pytest.mark.parametrize("budget", [0.1, 1.0])
@pytest.mark.parametrize("semantics", ["probabilistic", "possibilistic"])
def test_plan_on_200_candidates_with_a_real_budget_returns_a_typed_answer(
    budget: float, semantics: str
) -> None:
    """A real clock: the budget-exhausted error (no plan yet) or the anytime plan, bounded memory."""
    domain, problem = _crowd(200)
    tracemalloc.start()
    try:
        try:
            res = plan(domain, problem, time_budget=budget, semantics=semantics)  # type: ignore[arg-type]
        except BudgetExceeded as e:
            assert "before any plan was found" in str(e)
        else:
            assert not res.optimal
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 1024 * 2**20, f"peak {peak / 2**20:.0f} MiB"


# --------------------------------------------------------------------- deep plans
def _chain(depth: int) -> ConditionalPlan:
    """A plan that branches ``depth`` times, one branch ending at each level."""
    node = ConditionalPlan((("anchor", "g1", "f"),), (), "success")
    for i in range(depth, 0, -1):
        found = ConditionalPlan((("anchor", "g1", f"pi{i}"),), (), "success")
        node = ConditionalPlan(
            (("look-at", f"pi{i}"),),
            (
                Branch((Observation("mark!", (f"pi{i}",), "t"),), found),
                Branch((Observation("mark!", (f"pi{i}",), "f"),), node),
            ),
            None,
        )
    return node


def test_plans_thousands_of_branches_deep_need_no_recursion() -> None:
    p = _chain(2000)
    assert p.depth == 2001
    assert p.count_leaves() == 2001
    assert p.count_nodes() == 2000 + 2001 + 2001
    assert sum(1 for _ in p) == 4001
    assert len(list(p.leaves())) == 2001
    one = p.to_text(pretty=False)
    assert one.startswith("((look-at pi1) (cond ((mark! pi1 = t) (anchor g1 pi1) :success) ")
    assert one.endswith(":success)" + "))" * 2000)
    assert p.to_text().count("\n") == 3 * 2000


def test_printing_is_unchanged_on_a_small_plan() -> None:
    p = _chain(2)
    assert p.to_text(pretty=False) == (
        "((look-at pi1) (cond ((mark! pi1 = t) (anchor g1 pi1) :success) "
        "((mark! pi1 = f) (look-at pi2) (cond ((mark! pi2 = t) (anchor g1 pi2) :success) "
        "((mark! pi2 = f) (anchor g1 f) :success)))))"
    )
    assert p.to_text().splitlines() == [
        "((look-at pi1)",
        " (cond",
        "  ((mark! pi1 = t) (anchor g1 pi1) :success)",
        "  ((mark! pi1 = f) (look-at pi2)",
        "   (cond",
        "    ((mark! pi2 = t) (anchor g1 pi2) :success)",
        "    ((mark! pi2 = f) (anchor g1 f) :success)))))",
    ]


def test_a_search_deeper_than_the_recursion_limit() -> None:
    """The search, the greedy plan, building and evaluating it: no Python recursion.

    One candidate, 20 places: the plan moves and looks 40 actions deep, and the
    search runs with 45 frames of room above this test's own (a recursive search
    needs one or two per level, plus the grounding's own at the deepest belief).
    """
    import inspect
    import sys

    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 20, None), d)
    expected = plan(d, p)
    assert expected.plan.depth >= 40
    limit = sys.getrecursionlimit()
    try:
        sys.setrecursionlimit(len(inspect.stack(0)) + 45)
        res = plan(d, p)
    finally:
        sys.setrecursionlimit(limit)
    assert res.optimal and res.plan == expected.plan


# -------------------------------------------------------------------- typed errors
BAD_SECONDS = [-1.0, 0.0, math.nan, math.inf, -math.inf, "1", True, [1.0]]
BAD_COUNTS = [-1, 1.5, 2.0, math.nan, math.inf, "3", True, None.__class__]


@pytest.mark.parametrize("value", BAD_SECONDS)
def test_a_bad_time_budget_is_a_typed_error(value: object) -> None:
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, None), d)
    with pytest.raises(InvalidConfigError, match="time_budget"):
        plan(d, p, time_budget=value)  # type: ignore[arg-type]
    with pytest.raises(InvalidConfigError, match="time_budget"):
        Planner(CompiledProblem(d, p), time_budget=value)  # type: ignore[arg-type]
    with pytest.raises(InvalidConfigError, match="time_budget"):
        RecoveryConfig(time_budget=value)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["max_depth", "node_budget", "step_budget"])
@pytest.mark.parametrize("value", BAD_COUNTS)
def test_a_bad_depth_or_node_budget_is_a_typed_error(name: str, value: object) -> None:
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, None), d)
    with pytest.raises(InvalidConfigError, match=name):
        plan(d, p, **{name: value})  # type: ignore[arg-type]
    with pytest.raises(InvalidConfigError, match=name):
        Planner(CompiledProblem(d, p), **{name: value})  # type: ignore[arg-type]


def test_good_values_pass_the_checks() -> None:
    assert check_time_budget(None) is None and check_time_budget(2) == 2.0
    assert check_time_budget(np.float64(0.5)) == 0.5
    assert check_count(np.int64(3), "n") == 3 and check_count(0, "n") == 0
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, None), d)
    assert plan(d, p, max_depth=np.int64(6), node_budget=100, time_budget=30).optimal


@pytest.mark.parametrize(
    "kwargs",
    [
        {"node_budget": 0},
        {"node_budget": 2.5},
        {"step_budget": 0},
        {"step_budget": 1e5},
        {"max_replans": -1},
        {"max_replans": 1.0},
        {"confidence": math.nan},
        {"confidence": 0.0},
        {"confidence": 1.5},
        {"p_none": 1.0},
        {"p_none": -0.1},
    ],
)
def test_a_bad_recovery_config_is_a_typed_error(kwargs: dict[str, object]) -> None:
    with pytest.raises(InvalidConfigError, match=next(iter(kwargs))):
        RecoveryConfig(**kwargs)  # type: ignore[arg-type]


def test_a_bad_semantics_is_a_typed_error() -> None:
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, None), d)
    with pytest.raises(InvalidConfigError, match="semantics"):
        plan(d, p, semantics="bayesian")
    with pytest.raises(InvalidConfigError, match="semantics"):
        plan(d, p, semantics=3)  # type: ignore[arg-type]


def test_the_recovery_loop_has_a_deterministic_budget_and_a_time_safety_net_per_plan() -> None:
    cfg = RecoveryConfig()
    assert cfg.step_budget == 60_000 and cfg.node_budget is None and cfg.time_budget == 20.0
    assert RecoveryConfig(time_budget=None, step_budget=None).time_budget is None


def test_a_plan_out_of_steps_is_a_clean_failure_whatever_the_machine() -> None:
    robot = CrowdRobot(12, marked=5)
    cfg = RecoveryConfig(mode=Mode.PROBABILISTIC, step_budget=20, time_budget=None)
    report = Recovery(robot, config=cfg).find("g1", DESCRIPTION)
    assert report.status == "failed" and report.error is None
    assert "the step budget ran out" in report.reason, report.reason


# ---------------------------------------------------------------- the recovery loop
@pytest.mark.parametrize("mode", [Mode.PAPER, Mode.PROBABILISTIC])
@pytest.mark.parametrize("semantics", [Semantics.PROBABILISTIC, Semantics.POSSIBILISTIC])
def test_a_plan_out_of_time_is_a_clean_failure_with_its_reason(
    mode: Mode, semantics: Semantics
) -> None:
    """No plan within the budget is the loop's decision, with its reason, not an error."""
    robot = CrowdRobot(12, marked=5)
    cfg = RecoveryConfig(mode=mode, semantics=semantics, time_budget=1e-9)
    report = Recovery(robot, config=cfg).find("g1", DESCRIPTION)
    assert report.status == "failed" and report.error is None
    assert re.match(
        r"no recovery plan within the planner's budget \(\d+ hypotheses\): the time "
        r"budget ran out after 0 belief states",
        report.reason,
    ), report.reason


@pytest.mark.parametrize("mode", [Mode.PAPER, Mode.PROBABILISTIC])
def test_a_small_crowd_is_recovered_within_the_default_budget(mode: Mode) -> None:
    robot = CrowdRobot(6, marked=4)
    report = Recovery(robot, config=RecoveryConfig(mode=mode)).find("g1", DESCRIPTION)
    assert report.status == "anchored" and report.percept == "pi4"


@pytest.mark.slow
@pytest.mark.parametrize("mode", [Mode.PAPER, Mode.PROBABILISTIC])
def test_the_loop_facing_200_candidates_ends_cleanly(mode: Mode) -> None:
    """Not an exception (it was a RecursionError after 72 s or 204 s): a reasoned outcome."""
    robot = CrowdRobot(200, marked=101)
    report = Recovery(robot, config=RecoveryConfig(mode=mode, time_budget=1.0)).find(
        "g1", DESCRIPTION
    )
    assert report.error is None
    assert report.status in ("anchored", "failed", "not-found")
    if report.status == "failed":
        assert "budget" in report.reason


# -------------------------------------------------------------------------- the CLI
@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--time-budget", "nan"),
        ("--time-budget", "-1"),
        ("--time-budget", "0"),
        ("--time-budget", "inf"),
        ("--node-budget", "-3"),
        ("--node-budget", "1.5"),
        ("--max-depth", "-1"),
        ("--max-depth", "2.5"),
    ],
)
def test_a_bad_budget_or_depth_on_the_command_line_is_a_one_line_usage_error(
    option: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from planning.__main__ import main

    from .conftest import DOMAIN, MARK

    assert main(["plan", str(DOMAIN), str(MARK), option, value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"argument {option}" in err and "Traceback" not in err


def test_a_time_budget_on_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    from planning.__main__ import main

    from .conftest import DOMAIN, MARK

    assert main(["plan", str(DOMAIN), str(MARK), "--time-budget", "30", "--one-line"]) == 0
    assert "expected-cost: 4.5" in capsys.readouterr().out


def test_the_exhaustive_chance_planner_too_deep_is_a_typed_error() -> None:
    """planning.chance stays recursive (exhaustive, for small problems): bounded by a typed error."""
    import inspect
    import sys

    from planning.chance import chance_constrained_plan
    from planning.errors import InvalidProblemError

    d = inst.anchoring_domain()
    c = CompiledProblem(d, inst.problem(inst.mark_search_text(1, 20, None), d))
    with pytest.raises(InvalidConfigError, match="max_depth"):
        chance_constrained_plan(c, 0.9, max_depth=-2)
    limit = sys.getrecursionlimit()
    try:
        sys.setrecursionlimit(len(inspect.stack(0)) + 40)
        with pytest.raises(InvalidProblemError, match="too deep for the exhaustive"):
            chance_constrained_plan(c, 0.9)
    finally:
        sys.setrecursionlimit(limit)


def test_the_exhaustive_reference_planner_too_deep_is_a_typed_error() -> None:
    """planning.reference stays recursive (the exhaustive check of the tests): a typed error."""
    import inspect
    import sys

    from planning.errors import InvalidProblemError
    from planning.reference import reference_plan

    d = inst.anchoring_domain()
    c = CompiledProblem(d, inst.problem(inst.mark_search_text(1, 20, None), d))
    limit = sys.getrecursionlimit()
    try:
        sys.setrecursionlimit(len(inspect.stack(0)) + 40)
        with pytest.raises(InvalidProblemError, match="too deep for the exhaustive reference"):
            reference_plan(c)
    finally:
        sys.setrecursionlimit(limit)
