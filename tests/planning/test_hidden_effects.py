"""Actions with causal effects on hidden state: ``(rotate ?y)`` turns a bottle's mark to the robot.

The planner's answers are checked three independent ways: against the
exhaustive reference planner, against :func:`planning.plan.evaluate` (which
walks beliefs with :func:`planning.progression.progress`), and against a walk
over the *true* worlds that follows each world through the outcomes and
destinations of the compiled tables without any belief arithmetic.
"""

from __future__ import annotations

import numpy as np
import pytest

from anchoring.anchors import AnchorStore
from belief.observation import Observation
from belief.worlds import FloatArray, Semantics, belief_key, condition
from planning.domain import Domain
from planning.errors import InvalidProblemError
from planning.grounding import CompiledProblem, GroundAction
from planning.heuristics import Bounds
from planning.parser import parse_domain, parse_problem
from planning.plan import ConditionalPlan, evaluate
from planning.plan_text import parse_plan
from planning.problem import Problem
from planning.progression import progress, successors
from planning.recovery.domain import domain_text
from planning.recovery.executor import ExecutionContext, Executor, default_registry
from planning.reference import reference_plan
from planning.search import Planner, plan

PROB, POSS = Semantics.PROBABILISTIC, Semantics.POSSIBILISTIC
ROTATE = """    :results (cond
      ((mark ?y = t) (mark-visible-from ?y = ?p)))
    :cost 2"""
STOCHASTIC = "((mark ?y = t) (0.8 (mark-visible-from ?y = ?p)) (0.2))"
PLACES = ("r1", "r2", "r3", "r4")

ROTATE_THEN_LOOK = """((rotate b1) (look-at b1)
 (cond
  ((mark! b1 = t) (anchor g1 b1) :success)
  ((mark! b1 = f) (anchor g1 f) :fail)))"""


def rotate_domain(cost: float = 2, results: str | None = None, rotate: bool = True) -> Domain:
    """The shipped domain with another rotate cost or results (or without rotate)."""
    text = domain_text()
    assert ROTATE in text
    if not rotate:
        a = text.index("  ; A causal effect on hidden state")
        b = text.index("  (ptl-action\n    :name (anchor ?s ?x)")
        return parse_domain(text[:a] + text[b:], "<no rotate>")
    new = ROTATE.replace(":cost 2", f":cost {cost:g}")
    if results is not None:
        new = new.replace("((mark ?y = t) (mark-visible-from ?y = ?p))", results)
    return parse_domain(text.replace(ROTATE, new), "<rotate domain>")


def bottle(
    d: Domain,
    priors: tuple[float, ...] = (1, 1, 1, 1, 1),
    extra_init: str = "",
    hypotheses: str | None = None,
    turnable: bool = True,
) -> Problem:
    """A bottle b1 whose mark (if any) faces one of 4 places 10 apart; the robot is at r1.

    ``priors`` weighs the hypotheses "mark visible from r1" ... "from r4" and
    "no mark" (a weight 0 leaves a hypothesis out); r1 is b1's near-place.
    """
    init = ["(robot-at = r1)", *(f"(place {p})" for p in PLACES)]
    init += [f"(distance {a} {b} = 10)" for a in PLACES for b in PLACES if a != b]
    init += ["(perceived-object b1)", "(near-place b1 = r1)", "(symbol g1)", extra_init]
    init += ["(turnable b1)"] if turnable else []
    if hypotheses is None:
        hyps = [
            f"(m-{p} {w:g} (mark b1 = t) (mark-visible-from b1 = {p}) (anchor g1 = b1))"
            for p, w in zip(PLACES, priors, strict=False)
            if w > 0
        ]
        hyps.append(f"(nomark {priors[-1]:g} (mark b1 = f) (anchor g1 = f))")
        hypotheses = " ".join(hyps)
    text = (
        f"(ptl-problem rotate-bottle :domain anchoring :objects ({' '.join(PLACES)} b1 g1)\n"
        f"  :init ({' '.join(init)})\n  :hypotheses ({hypotheses})\n"
        "  :goal (exists (?x) (nec (anchor g1 = ?x))))"
    )
    return parse_problem(text, "<bottle>", d)


# ------------------------------------------------------------ independent checks
def world_walk(c: CompiledProblem, p: ConditionalPlan) -> float:
    """Expected cost by following every true world through outcomes and destinations."""
    return sum(
        float(c.prob_prior[i]) * _walk(c, p, 0, c.initial_known, i)
        for i in range(c.n_worlds)
        if c.prob_prior[i] > 0
    )


def _walk(c: CompiledProblem, p: ConditionalPlan, i: int, k: int, world: int) -> float:
    if i == len(p.actions):
        return 0.0
    ga = c.known(k).by_name[p.actions[i]]
    if ga.decision:
        return ga.cost + _walk(c, p, i + 1, k, world)
    total = ga.cost
    for o in range(len(ga.observations)):
        po = float(ga.prob_table[o, world])
        if po <= 0:
            continue
        tr = None if ga.transitions is None else ga.transitions[o]
        dests = [(world, po)] if tr is None else list(zip(*tr.successors(world), strict=True))
        for j, pj in dests:
            if i == len(p.actions) - 1 and p.branches:
                obs = set(ga.observations[o])
                sub = next(b.plan for b in p.branches if set(b.observations) == obs)
                total += float(pj) * _walk(c, sub, 0, ga.next_known[o], int(j))
            else:
                total += float(pj) * _walk(c, p, i + 1, ga.next_known[o], int(j))
    return total


def exact_values(
    c: CompiledProblem, depth: int
) -> dict[tuple[int, bytes], tuple[FloatArray, float]]:
    """Optimal values (within ``depth`` actions) of every belief reachable from the prior."""
    seen: dict[tuple[int, bytes], tuple[FloatArray, float]] = {}
    memo: dict[tuple[int, bytes, int], float] = {}

    def value(k: int, w: FloatArray, d: int) -> float:
        ks = c.known(k)
        kk = belief_key(k, w)
        if ks.goal.holds(w):
            return sum(x.cost for x in ks.decisions if all(t.holds(w) for t in x.tests))
        if d == 0:
            return float("inf")
        if (*kk, d) in memo:
            return memo[(*kk, d)]
        best = float("inf")
        for ga in ks.actions:
            if not all(t.holds(w) for t in ga.tests):
                continue
            vs = [
                (p, value(ga.next_known[o], post, d - 1))
                for o, p, post in successors(w, ga, c.semantics)
            ]
            q = ga.cost + (
                sum(p * v for p, v in vs) if c.semantics is PROB else max(v for _, v in vs)
            )
            best = min(best, q)
        memo[(*kk, d)] = best
        old = seen.get(kk)
        seen[kk] = (w, best if old is None else min(old[1], best))
        return best

    value(c.initial_known, c.prior, depth)
    return seen


# ------------------------------------------------------------------------ (a), (b)
def test_rotating_is_cheaper_than_touring(domain):
    c = CompiledProblem(domain, bottle(domain))
    assert c.effect_fluents == {"mark-visible-from"}
    assert c.has_hidden_effects
    res = Planner(c).run()
    assert res.plan == parse_plan(ROTATE_THEN_LOOK)
    assert res.optimal
    assert res.expected_cost == pytest.approx(3.0)  # rotate 2 + look 1, whatever the world
    assert res.success_probability == pytest.approx(1.0)
    ref = reference_plan(CompiledProblem(domain, bottle(domain)))
    assert ref.plan == res.plan
    ev = evaluate(res.plan, c)
    assert ev.goal_reached
    assert ev.expected_cost == pytest.approx(3.0)
    assert world_walk(c, res.plan) == pytest.approx(3.0)
    # the tour the planner makes without rotate costs more, by every reckoning
    tour = plan(rotate_domain(rotate=False), bottle(rotate_domain(rotate=False))).plan
    assert evaluate(tour, c).expected_cost == pytest.approx(20.8)
    assert world_walk(c, tour) == pytest.approx(20.8)


def test_expensive_rotation_tours_as_before():
    d = rotate_domain(100)
    res = plan(d, bottle(d))
    assert all(a[0] != "rotate" for a in res.plan)
    without = plan(rotate_domain(rotate=False), bottle(rotate_domain(rotate=False)))
    assert res.plan == without.plan
    # look here (1), then 10 + 1 per further place while the mark is not seen
    assert res.expected_cost == pytest.approx(1 + 0.8 * 11 + 0.6 * 11 + 0.4 * 11)
    assert reference_plan(CompiledProblem(d, bottle(d))).plan == res.plan


def test_rotate_needs_a_turnable_object(domain):
    # the recovery module gives near-place facts (for the e-nose) to every object near a
    # place; without (turnable b1) the problem stays static and is planned as before
    p = bottle(domain, turnable=False)
    c = CompiledProblem(domain, p)
    assert not c.effect_fluents  # no (turnable ...) fact: rotate cannot apply, no closure
    assert not c.has_hidden_effects
    assert ("rotate", "b1") not in c.known(c.initial_known).by_name
    assert Bounds(c).detector
    assert plan(domain, p).plan == plan(rotate_domain(rotate=False), p).plan


def test_static_problems_keep_the_fast_path_and_the_strong_bounds(domain, mark_problem):
    c = CompiledProblem(domain, mark_problem)
    assert not c.effect_fluents and not c.has_hidden_effects
    assert c.n_worlds == len(mark_problem.hypotheses)
    for k in range(c.n_known):
        assert all(ga.transitions is None for ga in c.known(k).actions)
    b = Bounds(c)
    assert b.strict and b.detector and not b.effects
    e = Bounds(CompiledProblem(domain, bottle(domain)))
    assert e.strict and e.effects and not e.detector  # Smith's rule off, the others kept


# --------------------------------------------------------------------------- (c)
def test_stochastic_rotation_probabilistic():
    d = rotate_domain(2, STOCHASTIC)
    c = CompiledProblem(d, bottle(d))
    rot = c.known(c.initial_known).by_name[("rotate", "b1")]
    p, post = progress(c.prior, rot, 0, PROB)
    assert p == pytest.approx(1.0)
    # m-r1 keeps its weight and gets 0.8 of every other marked world's; 0.2 stays put
    np.testing.assert_allclose(post, [0.2 + 0.8 * 0.6, 0.04, 0.04, 0.04, 0.2])
    depth = 2 * c.n_hypotheses + 2
    res = Planner(c, max_depth=depth).run()
    ref = reference_plan(CompiledProblem(d, bottle(d)), max_depth=depth)
    assert res.plan == ref.plan
    assert res.expected_cost == pytest.approx(ref.expected_cost)
    assert res.plan.actions[:2] == (("rotate", "b1"), ("look-at", "b1"))
    assert res.optimal and not res.unbounded_optimal  # the depth bound decided
    # Without a depth bound the planner deepens: rotating eleven times more leaves the mark
    # away with probability 0.2^12 < 1e-8, within the tolerance of certainty, and is cheaper.
    deep = Planner(CompiledProblem(d, bottle(d))).run()
    assert deep.unbounded_optimal and deep.depth > depth
    assert deep.expected_cost < res.expected_cost - 1.0
    # the same depth without bounds (the exhaustive reference takes minutes at depth 27)
    same = Planner(CompiledProblem(d, bottle(d)), use_bounds=False, max_depth=deep.depth).run()
    assert deep.expected_cost == pytest.approx(same.expected_cost)
    # rotate+look (3); unseen w.p. 0.32: again (3); unseen w.p. 0.224: tour r2, r3, r4
    hand = 3 + 0.32 * 3 + 0.224 * 11 + 0.216 * 11 + 0.208 * 11
    assert res.expected_cost == pytest.approx(hand)
    assert evaluate(res.plan, c).expected_cost == pytest.approx(hand)
    assert world_walk(c, res.plan) == pytest.approx(hand)
    plain = Planner(CompiledProblem(d, bottle(d)), use_bounds=False, max_depth=depth).run()
    assert plain.plan == res.plan


def test_stochastic_rotation_possibilistic():
    d = rotate_domain(2, STOCHASTIC)
    c = CompiledProblem(d, bottle(d), POSS)
    rot = c.known(c.initial_known).by_name[("rotate", "b1")]
    p, post = progress(c.prior, rot, 0, POSS)
    assert p == pytest.approx(1.0)
    # max-min: a marked world stays where it was with possibility 0.2 / 0.8
    np.testing.assert_allclose(post, [1.0, 0.25, 0.25, 0.25, 1.0])
    res = Planner(c).run()
    ref = reference_plan(CompiledProblem(d, bottle(d), POSS))
    assert res.plan == ref.plan
    assert res.objective == pytest.approx(ref.objective)
    # a rotation may always fail: in the worst case it only adds its cost, so the tour wins
    assert all(a[0] != "rotate" for a in res.plan)
    assert res.worst_case_cost == pytest.approx(1 + 3 * 11)
    # a sure rotation is the worst-case optimum too
    c2 = CompiledProblem(rotate_domain(), bottle(rotate_domain()), POSS)
    assert Planner(c2).run().plan == parse_plan(ROTATE_THEN_LOOK)


@pytest.mark.parametrize("sem", [PROB, POSS])
def test_successors_equal_progress_outcome_by_outcome(sem):
    d = rotate_domain(2, STOCHASTIC)
    c = CompiledProblem(d, bottle(d, (0.1, 0.2, 0.3, 0.2, 0.2)), sem)
    rng = np.random.default_rng(3)
    for k in range(c.n_known):
        for ga in c.known(k).actions:
            for _ in range(5):
                w = rng.dirichlet(np.ones(c.n_worlds))
                w = w if sem is PROB else w / w.max()
                outs = successors(w, ga, sem)
                assert outs
                for o, p, post in outs:
                    p2, post2 = progress(w, ga, o, sem)
                    assert p == pytest.approx(p2)
                    np.testing.assert_allclose(post, post2, atol=1e-12)
                if ga.transitions is None:
                    for o, p, post in outs:
                        p3, post3 = condition(w, ga.outcomes.table[o], sem)
                        assert p == pytest.approx(p3)
                        np.testing.assert_allclose(post, post3, atol=1e-12)


# --------------------------------------------------------------------------- (d)
def test_evaluate_a_hand_written_plan_with_rotate(domain):
    priors = (0.1, 0.2, 0.3, 0.2, 0.2)
    c = CompiledProblem(domain, bottle(domain, priors))
    look_first = parse_plan(
        """((look-at b1)
         (cond ((mark! b1 = t) (anchor g1 b1) :success)
               ((mark! b1 = f) (rotate b1) (look-at b1)
                (cond ((mark! b1 = t) (anchor g1 b1) :success)
                      ((mark! b1 = f) (anchor g1 f) :fail)))))"""
    )
    ev = evaluate(look_first, c)
    assert ev.goal_reached
    assert ev.expected_cost == pytest.approx(0.1 * 1 + 0.9 * 4)  # 3.7
    assert ev.worst_case_cost == pytest.approx(4.0)
    assert ev.success_probability == pytest.approx(1.0)
    assert world_walk(c, look_first) == pytest.approx(3.7)
    # stochastic rotation (0.8): rotate and look, and once more if the mark was not seen
    d = rotate_domain(2, STOCHASTIC)
    cs = CompiledProblem(d, bottle(d, priors))
    twice = parse_plan(
        """((rotate b1) (look-at b1)
         (cond ((mark! b1 = t) (anchor g1 b1) :success)
               ((mark! b1 = f) (rotate b1) (look-at b1)
                (cond ((mark! b1 = t) (anchor g1 b1) :success)
                      ((mark! b1 = f) :fail)))))"""
    )
    ev = evaluate(twice, cs)
    # seen first: 0.1 (already facing r1) + 0.7 * 0.8 = 0.66; seen second: 0.7 * 0.2 * 0.8
    assert ev.expected_cost == pytest.approx(3 + 0.34 * 3)
    assert ev.success_probability == pytest.approx(0.66 + 0.112)
    assert not ev.goal_reached  # gives up: 0.028 of "mark elsewhere" is left against "no mark"
    assert world_walk(cs, twice) == pytest.approx(4.02)


# --------------------------------------------------------------------------- (e)
def test_closure_adds_reachable_worlds_with_weight_zero(domain):
    p = bottle(domain, (0, 1, 1, 1, 1))  # no hypothesis has the mark facing r1
    c = CompiledProblem(domain, p)
    assert c.n_hypotheses == 4
    assert c.n_worlds == 5
    assert c.table.names[4] == "m-r2 after (rotate b1)"
    assert c.table.value(4, ("mark-visible-from", ("b1",))) == "r1"
    assert c.prior[4] == 0.0
    res = Planner(c).run()
    assert res.plan == parse_plan(ROTATE_THEN_LOOK)
    assert res.plan == reference_plan(CompiledProblem(domain, p)).plan
    assert world_walk(c, res.plan) == pytest.approx(3.0)


def test_closure_past_max_worlds_names_the_action(domain):
    p = bottle(domain, (0, 1, 1, 1, 1))
    with pytest.raises(InvalidProblemError) as ei:
        CompiledProblem(domain, p, max_worlds=4)
    msg = str(ei.value)
    assert "(rotate b1)" in msg
    assert "more than 4 worlds" in msg
    assert "max_worlds" in msg
    with pytest.raises(InvalidProblemError, match="max_worlds"):
        CompiledProblem(domain, p, max_worlds=0)


def test_assigned_instance_that_no_hypothesis_mentions_becomes_hidden(domain):
    # the mark, if any, is known to face r3; only whether there is one is in doubt
    p = bottle(
        domain,
        extra_init="(mark-visible-from b1 = r3)",
        hypotheses="(m 1 (mark b1 = t) (anchor g1 = b1)) (nomark 1 (mark b1 = f) (anchor g1 = f))",
    )
    c = CompiledProblem(domain, p)
    key = ("mark-visible-from", ("b1",))
    assert c.table.is_hidden(key)
    assert c.table.value(0, key) == "r3" and c.table.value(1, key) == "r3"
    assert c.n_worlds == 3  # m with the mark turned to r1
    res = Planner(c).run()
    assert res.plan == parse_plan(ROTATE_THEN_LOOK)  # 3 < move to r3 and look (11)
    assert res.plan == reference_plan(CompiledProblem(domain, p)).plan


def test_hidden_fluent_that_binds_a_precondition_variable_is_an_error(domain):
    p = bottle(domain, hypotheses="(a 1 (robot-at = r1) (anchor g1 = b1)) (b 1 (robot-at = r2))")
    with pytest.raises(InvalidProblemError, match=r"robot-at.*\(move \.\.\.\) binds \?from"):
        CompiledProblem(domain, p)


# ----------------------------------------------------------------- bounds, memo
@pytest.mark.parametrize(
    ("results", "sem", "priors"),
    [
        (None, PROB, (1, 1, 1, 1, 1)),
        (STOCHASTIC, PROB, (0.1, 0.2, 0.3, 0.2, 0.2)),
        (STOCHASTIC, POSS, (1, 1, 1, 1, 1)),
        (None, PROB, (0, 1, 1, 1, 1)),
    ],
)
def test_bounds_stay_admissible_with_hidden_effects(results, sem, priors):
    d = rotate_domain(2, results)
    c = CompiledProblem(d, bottle(d, priors), sem)
    b = Bounds(c)
    values = exact_values(c, 10)
    checked = 0
    for (k, key), (w, v) in values.items():
        if np.isfinite(v):
            assert b.lower(k, w, key) <= v + 1e-9
            checked += 1
    assert checked > 3


def test_memo_does_not_confuse_beliefs_that_effects_move(domain):
    # rotating moves the marked worlds' weight to m-r1: a new belief, with a new key;
    # rotating again changes nothing, and the key says so
    c = CompiledProblem(domain, bottle(domain))
    rot = c.known(c.initial_known).by_name[("rotate", "b1")]
    ((_, _, post),) = successors(c.prior, rot, PROB)
    assert belief_key(c.initial_known, post) != belief_key(c.initial_known, c.prior)
    ((_, _, again),) = successors(post, rot, PROB)
    assert belief_key(c.initial_known, again) == belief_key(c.initial_known, post)
    res = Planner(c, use_control=False).run()
    assert res.plan == parse_plan(ROTATE_THEN_LOOK)


# ---------------------------------------------------------------------- executor
class _Robot:
    places = PLACES
    at: str | None = "r1"
    clock = 0.0

    def move_to(self, place: str) -> object:
        raise AssertionError("the plan does not move")

    def look(self, target: str | None = None) -> list:
        return []

    def smell(self, target: str) -> None:
        return None

    def distance(self, a: str, b: str) -> float:
        return 0.0 if a == b else 10.0

    def place_position(self, name: str) -> tuple[float, float]:
        return (10.0 * PLACES.index(name), 0.0)

    def believed_pose(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0)


def test_executor_progresses_the_belief_through_the_effect(domain):
    c = CompiledProblem(domain, bottle(domain))
    registry = default_registry().copy()
    turned: list[tuple[str, ...]] = []
    registry.register("turn-object", lambda ctx, args: turned.append(args) or [])
    registry.register("anchor-find", lambda ctx, args: [Observation("mark!", (args[0],), "t")])
    ctx = ExecutionContext(_Robot(), AnchorStore(), {})  # type: ignore[arg-type]
    only_rotate = Executor(c, ctx, registry).run(parse_plan("((rotate b1) :success)"))
    assert turned == [("b1",)]
    np.testing.assert_allclose(only_rotate.weights, [0.8, 0, 0, 0, 0.2])
    res = Executor(c, ctx, registry).run(parse_plan(ROTATE_THEN_LOOK))
    assert res.decision == ("g1", "b1")
    np.testing.assert_allclose(res.weights, [1.0, 0, 0, 0, 0])


def test_no_op_actions_are_not_candidates_but_still_evaluate(domain):
    # a bottle that surely has no mark: rotating it can never change a belief
    p = bottle(domain, hypotheses="(a 1 (mark b1 = f) (anchor g1 = f)) (b 1 (anchor g1 = f))")
    c = CompiledProblem(domain, p)
    ks = c.known(c.initial_known)
    rot = ks.by_name[("rotate", "b1")]
    assert isinstance(rot, GroundAction) and rot.transitions is None
    assert rot not in ks.actions
    ev = evaluate(parse_plan("((rotate b1) (anchor g1 f) :fail)"), c)
    assert ev.expected_cost == pytest.approx(2.0)
