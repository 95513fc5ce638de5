"""Conditional plans: trees of actions with observation branches and leaves.

Paper §4, "Generating the recovery plan": "When an action results in
several new belief states with different observations, the planner inserts a
conditional branching in the plan"; the first clause of each branch is the
observation that selects it, the rest are actions, and leaves end in
``:success`` or ``:fail``. A :class:`ConditionalPlan` is one such sequence:
its actions, then either branches or a leaf. Plans are plain values (equal
when they have the same actions, branches and leaves); the planner attaches
the expected cost and success probability it computed, which do not take
part in equality. :func:`evaluate` recomputes both exactly by walking the
tree against a compiled problem. Printing and parsing of the paper's form
live in :mod:`planning.plan_text`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace

from belief.observation import Observation
from belief.worlds import FloatArray, Semantics
from planning.errors import PlanningError
from planning.grounding import CompiledProblem, GroundAction
from planning.progression import progress, successors

__all__ = ["Branch", "ConditionalPlan", "InvalidPlanError", "PlanEvaluation", "evaluate"]

Action = tuple[str, ...]


class InvalidPlanError(PlanningError, ValueError):
    """A plan that does not fit a problem (an inapplicable action, a missing branch...)."""


@dataclass(frozen=True, slots=True)
class Branch:
    """One clause of a ``cond``: the observations that select it and the plan that follows.

    Attributes
    ----------
    observations : tuple of Observation
        What the action before the ``cond`` observed (``(mark! pi2 = t)``), as
        the outcome of its :class:`~planning.grounding.GroundAction` lists them.
    plan : ConditionalPlan
        The plan that follows.
    """

    observations: tuple[Observation, ...]
    plan: ConditionalPlan

    def __post_init__(self) -> None:
        obs = tuple(self.observations)
        for o in obs:
            if not isinstance(o, Observation):
                raise TypeError(
                    f"a branch's observations are Observation values, not {o!r} "
                    "(read printed ones with Observation.parse or planning.parse_plan)"
                )
        object.__setattr__(self, "observations", obs)


@dataclass(frozen=True, slots=True)
class ConditionalPlan:
    """A sequence of actions followed by a ``cond`` of branches or by a leaf.

    Attributes
    ----------
    actions : tuple of tuple of str
        The actions in order, each ``("move", "r1_2")``.
    branches : tuple of Branch
        The ``cond`` clauses (empty for a leaf).
    outcome : str or None
        ``"success"`` or ``"fail"`` for a leaf, ``None`` when the plan branches.
    expected_cost, success_probability : float or None
        Filled in by the planner or by :func:`evaluate` (not part of equality).
    """

    actions: tuple[Action, ...] = ()
    branches: tuple[Branch, ...] = ()
    outcome: str | None = "success"
    expected_cost: float | None = field(default=None, compare=False)
    success_probability: float | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.branches and self.outcome is not None:
            object.__setattr__(self, "outcome", None)
        if not self.branches and self.outcome not in ("success", "fail"):
            raise ValueError("a plan without branches must end in 'success' or 'fail'")

    @property
    def is_leaf(self) -> bool:
        """True when the plan does not branch."""
        return not self.branches

    # Equality, hashing and the walks below are iterative: a plan as deep as the reader
    # accepts (hundreds of nested conds: the planner's plan for 200 candidates) never
    # reaches Python's recursion limit.
    def _flat(self) -> tuple[object, ...]:
        """The tree in pre-order (equal trees give equal tuples).

        Each plan's actions, outcome and branch count, then its branches'
        observations and plans.
        """
        out: list[object] = []
        todo: list[ConditionalPlan | tuple[Observation, ...]] = [self]
        while todo:
            x = todo.pop()
            if isinstance(x, ConditionalPlan):
                out.append((x.actions, x.outcome, len(x.branches)))
                for b in reversed(x.branches):
                    todo.append(b.plan)
                    todo.append(b.observations)
            else:
                out.append(x)
        return tuple(out)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ConditionalPlan):
            return NotImplemented
        return self is other or self._flat() == other._flat()

    def __hash__(self) -> int:
        return hash(self._flat())

    def __iter__(self) -> Iterator[Action]:
        """Every action occurrence of the tree, depth first in printed order."""
        for p in self.subplans():
            yield from p.actions

    def subplans(self) -> Iterator[ConditionalPlan]:
        """This plan and every branch's plan, depth first."""
        todo = [self]
        while todo:
            p = todo.pop()
            yield p
            todo.extend(b.plan for b in reversed(p.branches))

    def count_nodes(self) -> int:
        """Number of action occurrences plus leaves in the tree."""
        return sum(len(p.actions) + p.is_leaf for p in self.subplans())

    def count_leaves(self) -> int:
        """Number of leaves (``:success`` or ``:fail``)."""
        return sum(1 for p in self.subplans() if p.is_leaf)

    @property
    def depth(self) -> int:
        """The largest number of actions on a path from the root to a leaf."""
        best = 0
        todo = [(self, 0)]
        while todo:
            p, above = todo.pop()
            d = above + len(p.actions)
            best = max(best, d)
            todo.extend((b.plan, d) for b in p.branches)
        return best

    def leaves(self) -> Iterator[tuple[tuple[tuple[Observation, ...], ...], ConditionalPlan]]:
        """Each leaf plan with the observations on its path."""
        todo: list[tuple[ConditionalPlan, tuple[tuple[Observation, ...], ...]]] = [(self, ())]
        while todo:
            p, path = todo.pop()
            if p.is_leaf:
                yield path, p
            todo.extend((b.plan, (*path, b.observations)) for b in reversed(p.branches))

    def with_metrics(self, expected_cost: float, success_probability: float) -> ConditionalPlan:
        """The same plan annotated with its expected cost and success probability."""
        return replace(self, expected_cost=expected_cost, success_probability=success_probability)

    def to_text(self, pretty: bool = True) -> str:
        """The plan in the paper's form (see :func:`planning.plan_text.format_plan`)."""
        from planning.plan_text import format_plan

        return format_plan(self, pretty=pretty)

    def __str__(self) -> str:
        return self.to_text(pretty=False)


@dataclass(frozen=True, slots=True)
class PlanEvaluation:
    """The exact evaluation of a plan against a problem.

    Attributes
    ----------
    expected_cost : float
        Sum over leaves of (probability of the path) x (cost of the path).
    worst_case_cost : float
        The largest path cost among paths of non-zero probability.
    success_probability : float
        Sum over leaves of the path probability times the probability, in
        the leaf's belief, of the goal's content (``(anchor g1 = pi1)`` for
        the witness ``pi1``): the chance the decision taken is right.
    goal_reached : bool
        Whether the goal holds (in the planning semantics) at every leaf.
    """

    expected_cost: float
    worst_case_cost: float
    success_probability: float
    goal_reached: bool


def evaluate(plan: ConditionalPlan, compiled: CompiledProblem) -> PlanEvaluation:
    """Walk ``plan`` against ``compiled`` and compute its exact metrics.

    Probabilities are the hypotheses' weights read as probabilities (in the
    possibilistic semantics as well); preconditions and the goal are tested
    in the problem's own semantics.

    Raises
    ------
    InvalidPlanError
        An action that is not applicable where the plan uses it, a branch
        that does not match the action's possible observations.
    """
    acc = {"cost": 0.0, "worst": 0.0, "success": 0.0, "ok": True}
    # depth first in the plan's order, with an explicit stack: a plan may be hundreds of
    # branches deep (the sums add up in the same order as a recursive walk would)
    todo: list[_Walk] = [
        (plan, compiled.initial_known, compiled.prior, compiled.prob_prior, 1.0, 0.0)
    ]
    while todo:
        branches = _walk(*todo.pop(), compiled, acc)
        todo.extend(reversed(branches))
    return PlanEvaluation(
        float(acc["cost"]), float(acc["worst"]), float(acc["success"]), bool(acc["ok"])
    )


_Walk = tuple[ConditionalPlan, int, FloatArray, FloatArray, float, float]
"""A plan still to walk: the plan, the known state, the belief (the problem's semantics and
probabilities), the path's probability and its cost so far."""


def _walk(
    plan: ConditionalPlan,
    k: int,
    w: FloatArray,
    pw: FloatArray,
    prob: float,
    cost: float,
    c: CompiledProblem,
    acc: dict[str, float | bool],
) -> list[_Walk]:
    """Walk a plan's actions; a leaf adds to ``acc``, a ``cond`` returns its branches to walk."""
    for i, name in enumerate(plan.actions):
        ks = c.known(k)
        ga = ks.by_name.get(name)
        text = "(" + " ".join(name) + ")"
        if ga is None or not all(t.holds(w) for t in ga.tests):
            raise InvalidPlanError(f"action {text} is not applicable where the plan uses it")
        cost += ga.cost
        outs = successors(w, ga, c.semantics)
        if len(outs) > 1:
            if i != len(plan.actions) - 1 or not plan.branches:
                raise InvalidPlanError(f"action {text} has several outcomes: the plan must branch")
            return _branch(plan, ga, outs, pw, prob, cost)
        o = outs[0][0]
        w = outs[0][2]
        k = ga.next_known[o]
        pw = progress(pw, ga, o, Semantics.PROBABILISTIC)[1]
    if plan.branches:
        raise InvalidPlanError("a cond must follow an action with several outcomes")
    ks = c.known(k)
    ok = ks.goal.holds(w)
    content = ks.goal.content(w)
    p_goal = 1.0 if content is None else float(pw[content].sum() / pw.sum())
    acc["cost"] = float(acc["cost"]) + prob * cost
    acc["worst"] = max(float(acc["worst"]), cost)
    acc["success"] = float(acc["success"]) + prob * (p_goal if ok else 0.0)
    acc["ok"] = bool(acc["ok"]) and ok
    return []


def _branch(
    plan: ConditionalPlan,
    ga: GroundAction,
    outs: list[tuple[int, float, FloatArray]],
    pw: FloatArray,
    prob: float,
    cost: float,
) -> list[_Walk]:
    """The branches of a ``cond`` to walk, in outcome order (each matched to its clause)."""
    by_obs = {frozenset(b.observations): b for b in plan.branches}
    used = set()
    out: list[_Walk] = []
    for o, _, w2 in outs:
        key = frozenset(ga.observations[o])
        b = by_obs.get(key)
        if b is None:
            raise InvalidPlanError(
                f"no branch for the observation {_text(ga.observations[o])} of {ga.text()}"
            )
        used.add(key)
        p_o, pw2 = progress(pw, ga, o, Semantics.PROBABILISTIC)
        if p_o <= 0:
            continue
        out.append((b.plan, ga.next_known[o], w2, pw2, prob * p_o, cost))
    extra = set(by_obs) - used
    if extra:
        raise InvalidPlanError(
            f"branch {' '.join(sorted(map(str, next(iter(extra)))))} "
            f"cannot happen after {ga.text()}"
        )
    return out


def _text(observations: tuple[Observation, ...]) -> str:
    """The observations as printed in plans and messages: ``(mark! pi2 = t)``."""
    return " ".join(map(str, observations))
