"""Observations are typed values from grounding to the plan, the executor and the record (issue 11).

The outcome labels of a compiled problem, the branches of a plan and what the
executor observes are :class:`belief.observation.Observation` values; plans
still print (and read back) in the paper's form, byte for byte as before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import planning.grounding as grounding
import planning.recovery.loop as loop
from belief.observation import Observation
from belief.record import BeliefRecord
from belief.sensor_model import SensorModel
from planning.grounding import CompiledProblem, KnownState
from planning.parser import load_domain, load_problem
from planning.plan import Branch, ConditionalPlan, InvalidPlanError, evaluate
from planning.plan_text import format_plan, parse_plan
from planning.recovery import Mode, Recovery, RecoveryConfig
from planning.recovery.executor import ExecutionResult, Executor
from planning.search import PlanResult, solve
from sensors.scenarios import make_scenario

from .conftest import PAPER_PLAN

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "planning" / "problems"

# printed by the planner before observations were typed (branch typed-obs, parent ac62a26):
# the same problem must print the same bytes
OCCLUDED_BALL_NOISY = """((move r1) (search b1)
 (cond
  ((seen! b1 = f) (move r2) (search b1)
   (cond
    ((seen! b1 = f) (search b1)
     (cond
      ((seen! b1 = f) (move r1) (search b1)
       (cond
        ((seen! b1 = f) (anchor g1 f) :fail)
        ((seen! b1 = t) (near! b1 = pi1) (anchor g1 pi1) :success)
        ((seen! b1 = t) (near! b1 = pi3) (anchor g1 pi3) :success)))
      ((seen! b1 = t) (near! b1 = pi1) (anchor g1 pi1) :success)
      ((seen! b1 = t) (near! b1 = pi3) (anchor g1 pi3) :success)))
    ((seen! b1 = t) (near! b1 = pi1) (anchor g1 pi1) :success)
    ((seen! b1 = t) (near! b1 = pi3) (anchor g1 pi3) :success)))
  ((seen! b1 = t) (near! b1 = pi1) (anchor g1 pi1) :success)
  ((seen! b1 = t) (near! b1 = pi3) (anchor g1 pi3) :success)))"""
"""With the failure cost the goal holding at 90% is not the end of a branch: after three
"not seen", one more search from r1 is worth its cost."""
ODOR_CUPS_ONE_LINE = (
    "((move near-cup1) (smell cup1) (cond ((odor! cup1 = other) (move near-cup2) (smell cup2) "
    "(cond ((odor! cup2 = other) (move near-cup3) (smell cup3) (cond ((odor! cup3 = ethanol) "
    "(anchor g1 cup3) :success) ((odor! cup3 = other) (anchor g1 f) :fail))) ((odor! cup2 = "
    "ethanol) (anchor g1 cup2) :success))) ((odor! cup1 = ethanol) (anchor g1 cup1) :success)))"
)


def _typed(outcome: object) -> bool:
    return isinstance(outcome, tuple) and all(isinstance(o, Observation) for o in outcome)


def _branches(plan: ConditionalPlan) -> list[Branch]:
    return [b for p in plan.subplans() for b in p.branches]


def _states(c: CompiledProblem) -> list[KnownState]:
    """Every known state the problem reaches, compiled."""
    out, i = [], 0
    while i < c.n_known:  # compiling a state interns the states its actions lead to
        out.append(c.known(i))
        i += 1
    return out


def _check_compiled(c: CompiledProblem) -> int:
    """Every ground action of every known state has typed outcome labels; how many observations."""
    seen = 0
    for ks in _states(c):
        for ga in ks.by_name.values():
            assert all(_typed(o) for o in ga.observations), ga.text()
            assert ga.outcomes.labels == ga.observations
            seen += sum(len(o) for o in ga.observations)
    return seen


def _check_plan(plan: ConditionalPlan, c: CompiledProblem) -> None:
    assert all(_typed(b.observations) and b.observations for b in _branches(plan))
    assert parse_plan(format_plan(plan)) == plan
    assert parse_plan(format_plan(plan, pretty=False)) == plan
    evaluate(plan, c)  # branches are matched to the outcomes by value


@pytest.mark.parametrize("noisy", [False, True], ids=["noise-free", "noisy"])
@pytest.mark.parametrize("name", ["mark_example", "occluded_ball", "odor_cups"])
def test_outcome_labels_and_branches_are_observations(domain, name, noisy):
    problem = load_problem(PROBLEMS / f"{name}.ptl", domain)
    kw = {"noise": SensorModel.default(), "confidence": 0.9} if noisy else {}
    c = CompiledProblem(domain, problem, **kw)
    res = solve(c, failure_cost=100.0) if noisy else solve(c)
    assert _check_compiled(c) > 0
    _check_plan(res.plan, c)
    # the branches carry the very values of the outcome tables
    outcomes = {o for ks in _states(c) for ga in ks.by_name.values() for o in ga.observations}
    assert all(b.observations in outcomes for b in _branches(res.plan))


def test_plans_print_as_before(domain):
    paper = solve(CompiledProblem(domain, load_problem(PROBLEMS / "mark_example.ptl", domain)))
    assert format_plan(paper.plan) == PAPER_PLAN
    assert format_plan(parse_plan(PAPER_PLAN)) == PAPER_PLAN
    ball = load_problem(PROBLEMS / "occluded_ball.ptl", domain)
    noisy = CompiledProblem(domain, ball, noise=SensorModel.default(), confidence=0.9)
    # an outcome with two observations (seen! and near!), spread by the sensor model
    assert format_plan(solve(noisy, failure_cost=100.0).plan) == OCCLUDED_BALL_NOISY
    odor = solve(CompiledProblem(domain, load_problem(PROBLEMS / "odor_cups.ptl", domain)))
    assert odor.plan.to_text(pretty=False) == ODOR_CUPS_ONE_LINE == str(odor.plan)
    for text in (OCCLUDED_BALL_NOISY, ODOR_CUPS_ONE_LINE):
        p = parse_plan(text)
        assert format_plan(p, pretty="\n" in text) == text


def test_a_branch_is_matched_by_value_not_by_text(domain):
    c = CompiledProblem(domain, load_problem(PROBLEMS / "mark_example.ptl", domain))
    good = parse_plan(PAPER_PLAN)
    assert evaluate(good, c).expected_cost == pytest.approx(4.5)
    # the same printed text, another value: the first branch observes pi3, not pi2
    first = good.branches[0]
    other = Branch((Observation("mark!", ("pi3",), first.observations[0].value),), first.plan)
    wrong = ConditionalPlan(good.actions, (other, *good.branches[1:]), None)
    with pytest.raises(InvalidPlanError, match=r"no branch for the observation \(mark! pi2 = f\)"):
        evaluate(wrong, c)
    # a branch of text is refused where it is made, not mismatched later
    with pytest.raises(TypeError, match=r"Observation values, not '\(mark! pi2 = f\)'"):
        Branch(("(mark! pi2 = f)",), first.plan)  # type: ignore[arg-type]
    listed = Branch([Observation("mark!", ("pi2",), "f")], first.plan)  # type: ignore[arg-type]
    assert listed == first and isinstance(listed.observations, tuple)


def test_sensor_model_reports_observations():
    model = SensorModel.default()
    seen, near = Observation("seen!", ("b1",), "t"), Observation("near!", ("b1",), "pi1")
    reports = dict(model.reports((seen, near), {}))
    # a miss reports only (seen! b1 = f): where the object is, is not observed then
    assert reports == {
        (seen, near): model["presence"].distribution("t")["t"],
        (Observation("seen!", ("b1",), "f"),): pytest.approx(
            model["presence"].distribution("t")["f"]
        ),
    }
    odor = Observation("odor!", ("cup1",), "ethanol")
    values = {odor.key: ("ethanol", "other")}
    spread = dict(model.reports((odor,), values))
    assert set(spread) == {(odor,), (Observation("odor!", ("cup1",), "other"),)}
    assert sum(spread.values()) == pytest.approx(1.0)
    undeclared = Observation("weight!", ("cup1",), "heavy")
    assert model.reports((undeclared,), {}) == [((undeclared,), 1.0)]
    assert model.reports((), {}) == [((), 1.0)]


@pytest.mark.parametrize("mode", list(Mode), ids=[m.value for m in Mode])
def test_a_recovery_compares_observations_as_values(monkeypatch, mode):
    """A simulated recovery, with no observation printed or parsed on the way."""

    def no_parse(text: str) -> Observation:
        raise AssertionError(f"Observation.parse({text!r}) called during a recovery")

    def no_literal_text(*args: object) -> str:
        raise AssertionError(f"grounding printed the literal {args}")

    monkeypatch.setattr(Observation, "parse", staticmethod(no_parse))
    monkeypatch.setattr(grounding, "literal_text", no_literal_text)

    solved: list[tuple[CompiledProblem, PlanResult]] = []
    executed: list[ExecutionResult] = []
    recorded: list[Observation] = []

    def spy_solve(compiled: CompiledProblem, **options: object) -> PlanResult:
        res = solve(compiled, **options)
        solved.append((compiled, res))
        return res

    class SpyExecutor(Executor):
        def run(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            out = super().run(*args, **kwargs)
            executed.append(out)
            return out

    observe = BeliefRecord.observe

    def spy_observe(self: BeliefRecord, observations, place):  # type: ignore[no-untyped-def]
        recorded.extend(observations)
        return observe(self, observations, place)

    monkeypatch.setattr(loop, "solve", spy_solve)
    monkeypatch.setattr(loop, "Executor", SpyExecutor)
    monkeypatch.setattr(BeliefRecord, "observe", spy_observe)

    sc = make_scenario("c2", None, np.random.default_rng(4))
    sc.robot.perception = "ids"  # the percepts' order (pi1, pi2) this test names is the ids'
    rep = Recovery(sc.robot, config=RecoveryConfig(mode=mode)).find(sc.symbol, sc.description)
    assert rep.status == "anchored", rep.reason
    assert solved and executed
    for compiled, res in solved:
        assert _check_compiled(compiled) > 0
        assert all(_typed(b.observations) and b.observations for b in _branches(res.plan))
        assert parse_plan(res.plan.to_text()) == res.plan
    observed = [o for r in executed for _, obs in r.observations for o in obs]
    assert len(observed) >= 2 and all(isinstance(o, Observation) for o in observed)
    assert {o.name for o in observed} == {"mark!"}
    if mode is Mode.PROBABILISTIC:
        assert recorded == observed  # the gtsam record keeps the same values
    # the reports print them as the plans always did
    assert rep.plans == [res.plan.to_text(pretty=False) for _, res in solved]
    assert "(mark! pi2 = t)" in rep.plans[0]
    assert rep.log[-2:] == ["look at pi2 from r1_3: mark seen", "anchor g1 -> pi1"]


def test_a_domain_file_observation_grounds_to_its_value():
    d = load_domain(ROOT / "planning" / "domains" / "anchoring.ptl")
    c = CompiledProblem(d, load_problem(PROBLEMS / "occluded_ball.ptl", d))
    move = c.known(c.initial_known).by_name[("move", "r1")]
    ga = c.known(move.next_known[0]).by_name[("search", "b1")]
    assert set(ga.observations) == {
        (Observation("seen!", ("b1",), "t"), Observation("near!", ("b1",), v))
        for v in ("pi1", "pi3")
    } | {(Observation("seen!", ("b1",), "f"),)}
