"""The expected-cost-optimal conditional planner (paper §4, "Generating the recovery plan").

Progressive search over belief states, as PTLplan: from the initial belief
state, each applicable action gives new belief states, one per observation
outcome; an action with several outcomes inserts a conditional branch and
each branch is planned separately. A branch is closed when the goal holds:
the applicable *decision* actions (``(anchor g1 pi1)``: ``:decision t`` in
the domain) are appended, and the leaf is ``:fail`` when one of them is
declared to fail there (``(anchor g1 f)``), ``:success`` otherwise.

Objective. In the probabilistic semantics the planner minimizes the expected
cost ``c(a) + sum_o P(o) V(b_o)``; in the possibilistic one (possibility
degrees have no expectation) the worst-case cost ``c(a) + max_o V(b_o)``
over possible outcomes. Among plans of equal cost, the first action in
declaration order (of actions, then objects) wins, so output is
deterministic. Every leaf satisfies the goal in the chosen semantics
(``nec`` with the confidence threshold), so the success probability of a
returned plan is at least the confidence.

Search. Depth-first branch and bound over the AND-OR graph of beliefs
(AO*-style bounds, without an explicit graph): beliefs are memoized by
their hash (known state and rounded weights: the world table is fixed for a
compiled problem, hidden effects only move weight inside it, so this is the
whole belief; noise-free beliefs without hidden effects hash by their
support), values are bounded below by the admissible bounds of
:mod:`planning.heuristics`, actions are tried best bound first, each
outcome's sub-search receives the budget its siblings leave, and a greedy
information-per-cost plan gives the first upper bound. Beliefs progress
through :mod:`planning.progression` (likelihood, then the transition of
effects on hidden fluents). Actions that cannot change the belief (one
possible outcome, same known state, no hidden effect that moves weight) are
pruned; the domain's control rules (:class:`planning.domain.ControlRule`)
prune more, where they are proved sound (:mod:`planning.controls`).
Without a depth bound the ways on from a belief are macro moves: the
cheapest route of pure moves to a known state, then one action there
(:class:`Planner`'s ``macros``); a known state's actions are only computed
when the search reaches it in bound order (:meth:`Planner._ways`), so no
belief between two moves is ever searched, and no control rule on moves is
needed. Same optimum (a run of moves leaves the belief as it was), 1.1-3x
fewer expanded beliefs on the benchmark's mark problems.
An anytime mode stops at a node or time budget and returns the best plan
found with a lower bound on the optimum.

Failure cost (probabilistic semantics). With noisy sensors some branch may
never reach ``nec`` at the confidence (alternating reports cancel out), and
then no plan exists. ``failure_cost=L`` makes the objective the penalized
cost ``E[cost] + L * (1 - P(success))``: any belief may be closed as
``:fail`` for ``L``, and a goal leaf pays ``L`` times the probability that
its conclusion is wrong. Values then decompose over branches as before (it
is the Lagrangian of the chance-constrained problem of :mod:`planning.chance`,
so it searches with the same bounds), ``L`` caps every lower bound, and a
plan always exists.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, replace
from typing import NamedTuple, TypeVar

import numpy as np

from belief.sensor_model import SensorModel
from belief.worlds import FloatArray, Semantics, belief_key
from planning.budgets import NEVER, Deadline, Stopped
from planning.controls import proved_controls
from planning.domain import MAX_COST, Domain, HistoryAtom
from planning.errors import BudgetExceeded, InvalidConfigError, InvalidProblemError, NoPlanError
from planning.formulas import is_var
from planning.grounding import CompiledProblem, GroundAction, KnownState
from planning.heuristics import Bounds
from planning.options import check_count, check_search_options, check_semantics
from planning.plan import Branch, ConditionalPlan, PlanEvaluation, evaluate
from planning.problem import Problem
from planning.progression import progress, successors

__all__ = [
    "DECIDE_CONFIDENCE",
    "MAX_DEEPENING",
    "PlanResult",
    "Planner",
    "SearchStats",
    "close_now",
    "plan",
    "solve",
    "threshold_plan",
]

_INF = float("inf")


def _wrong(content: np.ndarray | None, w: FloatArray) -> float:
    """The probability that a goal leaf's conclusion is wrong: the weight outside ``content``."""
    if content is None:
        return 0.0
    total = float(w.sum())
    return max(0.0, 1.0 - float(w[content].sum()) / total) if total > 0 else 0.0


def check_failure_cost(value: object, semantics: Semantics) -> float | None:
    """``value`` as a failure cost (``None`` stays ``None``), or a typed error saying why not."""
    if value is None:
        return None
    if semantics is not Semantics.PROBABILISTIC:
        raise InvalidProblemError(
            "failure_cost needs the probabilistic semantics (a possibilistic plan has no "
            "probability of failure to charge)"
        )
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidProblemError(f"failure_cost must be a number, got {value!r}")
    x = float(value)
    if not (np.isfinite(x) and 0 <= x <= MAX_COST):
        raise InvalidProblemError(
            f"failure_cost must be a finite number from 0 to {MAX_COST:g}, got {value!r}"
        )
    return x


class _Node:
    """A solved belief: the chosen action and its children, or a leaf with decisions.

    ``route``: the pure moves taken before ``action`` (a macro move, see
    :meth:`Planner._ways`); ``height`` counts every action, the route's too.
    """

    __slots__ = ("action", "children", "decisions", "give_up", "height", "route")

    def __init__(
        self,
        action: GroundAction | None,
        children: tuple[tuple[int, _Node], ...] = (),
        decisions: tuple[GroundAction, ...] = (),
        give_up: bool = False,
        route: tuple[GroundAction, ...] = (),
    ) -> None:
        self.action = action
        self.children = children
        self.decisions = decisions
        self.give_up = give_up
        self.route = route
        self.height: int = (
            0
            if action is None
            else 1 + len(route) + max((c.height for _, c in children), default=0)
        )


_GIVE_UP = _Node(None, (), (), give_up=True)
"""A branch closed as ``:fail`` (with a failure cost)."""

_FRONTIER = _Node(None, (), (), give_up=True)
"""A belief at the depth cut in :meth:`Planner._frontier_bound` (never part of a returned plan)."""

DECIDE_CONFIDENCE = 0.5 + 1e-6
"""The default confidence with a failure cost: a decision needs its conclusion to be more
probable than all the others together (one decision per symbol); the failure cost decides the
rest, by what being wrong costs against what observing more costs."""

MAX_DEEPENING = 8
"""Most deepening passes without a depth bound (from ``2 n + 2``, each half as deep again)."""

MAX_PLAN_ACTIONS = 50_000
"""A deeper pass's plan is only taken while its printed tree (:func:`build_plan`: shared
sub-plans written out in every branch) holds at most this many actions and leaves: a plan's
tree can grow exponentially with its depth under noise (a plan of 40 looks), and one that
cannot be printed, evaluated or read is no use; the last pass within it stands."""

DEEPENING_FACTOR = 3
"""The proof for every depth (the lower-bound passes) and the deeper passes together take at
most this many times the checked steps of the first pass (at least 1000): a plan costs at most
four times what its first depth bound costs, and the last complete pass stands."""


def _tol(x: float) -> float:
    """The tolerance of "no better than ``x``" (relative 1e-6, absolute below 1)."""
    return 1e-6 * max(1.0, abs(x))


def _deeper(depth: int) -> int:
    """The next deepening pass's depth bound."""
    return depth + max(2, depth // 2)


def _leaf_of(ks: KnownState, w: FloatArray, failure_cost: float | None) -> tuple[float, _Node]:
    """A goal leaf: its decisions, their cost, and the failure cost's share for being wrong."""
    decs = tuple(d for d in ks.decisions if all(t.holds(w) for t in d.tests))
    v = sum(d.cost for d in decs)
    if failure_cost is not None:
        v += failure_cost * _wrong(ks.goal.content(w), w)
    return v, _Node(None, (), decs)


def close_now(
    ks: KnownState, w: FloatArray, failure_cost: float | None
) -> tuple[float, _Node, bool] | None:
    """The cheapest way to close belief ``w`` in ``ks`` now, and whether nothing can beat it.

    Without a failure cost a branch closes exactly when the goal holds. With
    one it may also give up (for the failure cost), and a goal leaf is one
    option among going on observing: only a leaf that cannot be wrong ends
    the branch (costs are never negative). None: the branch cannot close here.
    The one rule of every planner here (the search, :mod:`planning.reference`,
    the benchmark's fair baseline).
    """
    if ks.goal.holds(w):
        v, node = _leaf_of(ks, w, failure_cost)
        if failure_cost is None:
            return v, node, True
        if failure_cost < v:
            return failure_cost, _GIVE_UP, False
        return v, node, _wrong(ks.goal.content(w), w) <= 0.0
    return None if failure_cost is None else (failure_cost, _GIVE_UP, False)


def _objective(ev: PlanEvaluation, semantics: Semantics, failure_cost: float | None) -> float:
    """What the search minimizes, for an evaluated plan."""
    obj = ev.expected_cost if semantics is Semantics.PROBABILISTIC else ev.worst_case_cost
    if failure_cost is not None:
        obj += failure_cost * (1.0 - ev.success_probability)
    return obj


class _Watch:
    """Lends a deadline to a compiled problem (its known states compile on first use)."""

    __slots__ = ("c", "deadline", "prev")

    def __init__(self, c: CompiledProblem, deadline: Deadline) -> None:
        self.c, self.deadline, self.prev = c, deadline, NEVER

    def __enter__(self) -> None:
        self.prev = self.c.deadline
        self.c.deadline = self.deadline

    def __exit__(self, *exc: object) -> None:
        self.c.deadline = self.prev


class _Entry(NamedTuple):
    value: float
    node: _Node | None
    depth: int
    cut: bool


class _Hist(NamedTuple):
    last: tuple[str, ...] | None
    since: frozenset[tuple[str, ...]]


_Stop = Stopped  # a node or time budget ran out (see planning.budgets)

_CACHE_BYTES = 64 * 2**20
"""Each of the planner's pure caches (candidate actions with their children's posteriors;
belief bounds) is emptied when it holds more than this many bytes: only recomputation, never
another result, so memory stays bounded on a problem of hundreds of worlds (a 200-candidate
problem's belief key and posterior are 4.8 kB each, and a belief has hundreds of children)."""

_T = TypeVar("_T")
_Call = tuple[object, ...]  # the arguments of a sub-search, yielded by a step to the driver
_Step = Generator[_Call, _T, _T]


def _drive(first: _Step[_T], enter: Callable[..., _T | _Step[_T]]) -> _T:
    """Run a recursive search step by step without Python recursion.

    A step is a generator that yields the arguments of each sub-search it needs
    and receives the sub-search's result; ``enter`` either answers a call at once
    or returns the generator of a new step. The stack of suspended steps lives
    here, so plans hundreds of actions deep (200 candidates) need no deep recursion.
    """
    stack = [first]
    value: object = None
    while True:
        try:
            call = stack[-1].send(value)  # type: ignore[arg-type]
        except StopIteration as done:
            stack.pop()
            if not stack:
                return done.value  # type: ignore[no-any-return]
            value = done.value
            continue
        r = enter(*call)
        if isinstance(r, Generator):
            stack.append(r)
            value = None
        else:
            value = r


_Kid = tuple[float, int, int, FloatArray, float]  # probability, outcome, known, posterior, bound
# bound on Q, rank, action, children, the moves before the action, the cost of both
_Cand = tuple[float, int, GroundAction, list[_Kid], tuple[GroundAction, ...], float]
_Route = tuple[int, float, tuple[GroundAction, ...]]  # to a known state: its cost, the moves
_RANKS = 1 << 32  # a macro's rank: its first action's, then its last action's


def _lead(route: tuple[GroundAction, ...]) -> int:
    """The part of a macro's rank that its route's first move gives (0 without a route)."""
    return route[0].rank * _RANKS if route else 0


# a heap entry: bound, rank, tie-break, an action (a candidate) or a known state to open
_Way = tuple[float, int, int, _Cand | None, _Route | None]


@dataclass(frozen=True, slots=True)
class SearchStats:
    """Search effort: belief nodes expanded, memo hits, bound prunings, wall time."""

    nodes: int
    memo_hits: int
    pruned: int
    memo_size: int
    time_s: float


@dataclass(frozen=True, slots=True)
class PlanResult:
    """A plan with its exact metrics.

    Attributes
    ----------
    plan : ConditionalPlan
    expected_cost : float
        Exact, by walking the tree (probabilities = normalized weights).
    worst_case_cost : float
        The most expensive path.
    success_probability : float
        Exact (see :class:`planning.plan.PlanEvaluation`).
    objective : float
        What the search minimized: expected cost (probabilistic) or worst-case cost.
    lower_bound : float
        A lower bound on the optimal objective (equal to it when ``optimal``).
    optimal : bool
        Optimal within the depth bound ``depth``; False when an anytime budget
        stopped the search first.
    semantics : Semantics
    stats : SearchStats
    unbounded_optimal : bool
        Proved optimal for every depth, not only within ``depth``: no depth cut
        took part in the proof, or the search within ``depth`` with each belief
        at the cut valued at its admissible bound could not do better.
    depth : int or None
        The depth bound of the last search (None: a planner without one).
    unbounded_lower_bound : float or None
        A lower bound on the optimal objective over every depth (equal to
        ``objective`` when ``unbounded_optimal``; None when not computed).
    dropped_controls : tuple of (str, str)
        The domain's control rules not applied, because they could not be
        proved sound on this problem, each with the reason
        (:mod:`planning.controls`). With macro moves (:class:`Planner`'s
        ``macros``) the rules proved sound are not applied either: they are
        not needed.
    """

    plan: ConditionalPlan
    expected_cost: float
    worst_case_cost: float
    success_probability: float
    objective: float
    lower_bound: float
    optimal: bool
    semantics: Semantics
    stats: SearchStats
    unbounded_optimal: bool = False
    depth: int | None = None
    unbounded_lower_bound: float | None = None
    dropped_controls: tuple[tuple[str, str], ...] = ()


class Planner:
    """Branch-and-bound expectimin over compiled belief states.

    Parameters
    ----------
    compiled : CompiledProblem
    max_depth : int, optional
        Most actions (decisions excepted) on a branch. Default: none; the
        search starts at ``2 n + 2`` for ``n`` hypotheses (the problem's own:
        ``compiled.n_hypotheses``, without the worlds that hidden effects add)
        and deepens, each pass half as deep again, until the plan is proved
        optimal for every depth (:attr:`PlanResult.unbounded_optimal`), at most
        :data:`MAX_DEEPENING` times.
    use_control : bool
        Apply the domain's control rules, those proved sound on the problem
        (:mod:`planning.controls`; the others are named in
        :attr:`PlanResult.dropped_controls`).
    use_bounds : bool
        Use the admissible lower bounds and the greedy upper bound (turn off
        to measure their effect; the result is the same).
    noisy_bound : bool
        With a failure cost, also use the two-world bound for noisy beliefs
        (:mod:`planning.noisy_bound`; turn off to measure its effect).
    macros : bool
        Without ``max_depth``, search in *stages*: each is one action that is
        not a pure move (:attr:`planning.grounding.GroundAction.pure_move`),
        reached along the cheapest route of pure moves from where the robot is
        (a macro move). Every plan has a counterpart of no more cost made of
        such stages (a run of pure moves leaves the belief as it was, so the
        cheapest route to the same known state does as well), so the optimum
        is the same; the search skips the beliefs between moves and control
        rules on moves are not needed (none is applied). The depth bound still
        counts every action, a route's moves too: within it, only plans that
        move along cheapest routes are searched, so a pass's plan is the
        optimum among those (a shorter, dearer route that alone fits the depth
        is not tried); the proof for every depth is unchanged. Used only
        when neither the goal nor a decision reads a known fluent that actions
        change (else moving could itself matter).
    node_budget, time_budget : optional
        Anytime mode: stop after this many expanded beliefs / seconds. The
        time budget counts from the planner's creation (building its bounds
        is part of the search) and is checked at every step that can take
        long (:mod:`planning.budgets`), so :meth:`run` returns within a few
        milliseconds of it, with the best plan found or :class:`BudgetExceeded`.
    step_budget : int, optional
        Anytime mode, deterministic: stop at the ``step_budget``-th of those
        checked steps (bounds, grounding and expansions alike; 11,000 to
        25,000 a CPU second), the same point on any machine.
    failure_cost : float, optional
        Minimize ``E[cost] + failure_cost * (1 - P(success))``, allowing
        ``:fail`` leaves (probabilistic semantics only; see the module text).
    deadline : Deadline, optional
        A deadline started earlier (:func:`plan` starts one before compiling
        the problem); it replaces ``time_budget``.
    clock : callable, optional
        The time budget's clock (default :func:`time.monotonic`; tests pass a fake one).

    Raises
    ------
    InvalidConfigError
        A depth or node budget that is not a whole number >= 0, a time budget
        that is not a finite number of seconds > 0.
    """

    def __init__(
        self,
        compiled: CompiledProblem,
        *,
        max_depth: int | None = None,
        use_control: bool = True,
        use_bounds: bool = True,
        macros: bool = True,
        noisy_bound: bool = True,
        node_budget: int | None = None,
        time_budget: float | None = None,
        step_budget: int | None = None,
        failure_cost: float | None = None,
        deadline: Deadline | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        max_depth, node_budget, time_budget = check_search_options(
            max_depth, node_budget, time_budget
        )
        step_budget = check_count(step_budget, "step_budget", minimum=1)
        if deadline is not None and not isinstance(deadline, Deadline):
            raise InvalidConfigError(
                f"deadline must be a planning.budgets.Deadline, got {deadline!r}"
            )
        self.failure_cost = check_failure_cost(failure_cost, compiled.semantics)
        if deadline is not None and step_budget is not None:
            raise InvalidConfigError("give the step budget to the deadline, not beside it")
        self.deadline = (
            deadline if deadline is not None else Deadline(time_budget, clock, steps=step_budget)
        )
        self.c = compiled
        self.sem = compiled.semantics
        self.deepen = max_depth is None
        self.max_depth = max_depth if max_depth is not None else 2 * compiled.n_hypotheses + 2
        self.depth = self.max_depth  # the depth bound of the last pass (see run)
        self.unbounded_lower = 0.0  # a lower bound on the optimum at every depth
        self._frontier = False  # inside _frontier_bound
        self._frontier_memo: dict[tuple[int, bytes, _Hist | None], _Entry] = {}
        self.macros = (
            macros
            and self.deepen
            and not compiled.goal_uses_known
            and not compiled.decisions_use_known
        )
        self._routes: dict[int, list[_Route]] = {}
        self._seq = itertools.count()  # ties in the heap of ways on: first pushed first
        self.use_control = use_control and bool(compiled.domain.controls)
        self.controls: frozenset[str] = frozenset()  # the rules proved sound and applied
        self.dropped_controls: dict[str, str] = {}  # the others, and why
        self.use_bounds = use_bounds
        self.node_budget = node_budget
        self.time_budget = time_budget if deadline is None else deadline.budget
        self.memo: dict[tuple[int, bytes, _Hist | None], _Entry] = {}
        self.nodes = self.hits = self.pruned = 0
        self._hcache: dict[tuple[int, bytes], float] = {}
        self._hbytes = 0
        self._cands: dict[tuple[int, bytes], list[_Cand]] = {}
        self._cbytes = 0
        self._t0 = time.perf_counter()
        self._uses_last = any(h.kind == "last" for r in compiled.domain.controls for h in r.history)
        self._uses_since = any(
            h.kind == "since-obs" for r in compiled.domain.controls for h in r.history
        )
        self._stopped_early = False
        self.too_large = False  # a deeper pass's plan exceeded MAX_PLAN_ACTIONS (see run)
        with self._watching():
            try:
                # The clairvoyant bound is not used with hidden effects: on a stochastic
                # rotation (tests/planning/test_hidden_effects.py) it cut the optimum at depth
                # 27 (9.46 against 9.30 without it), where a goal leaf is reached by pushing a
                # world's weight below the tolerance of certainty instead of separating it.
                clairvoyant = use_bounds and not compiled.has_hidden_effects
                pairs = self.failure_cost if use_bounds and noisy_bound else None
                self.bounds = Bounds(compiled, clairvoyant, self.deadline, pairs)
                if self.use_control:  # only the rules proved sound on this problem
                    known = (self.bounds.reachable, self.bounds.complete)  # walked already
                    self.controls, self.dropped_controls = proved_controls(
                        compiled, self.deadline, known
                    )
                    # with macro moves the rules proved sound are not needed: a stage never
                    # makes two moves where one costs no more (the proof of planning.controls)
                    self.use_control = bool(self.controls) and not self.macros
            except Stopped:
                self._stopped_early = True  # run() says the budget ran out
                self.bounds = Bounds.__new__(Bounds)

    def _watching(self) -> _Watch:
        """While inside, the compiled problem checks this planner's deadline too."""
        return _Watch(self.c, self.deadline)

    # ------------------------------------------------------------------ helpers
    def _combine(self, cost: float, ps: list[float], vs: list[float]) -> float:
        if self.sem is Semantics.PROBABILISTIC:
            return cost + sum(p * v for p, v in zip(ps, vs, strict=True))
        return cost + max(vs)

    def _h(self, k: int, w: FloatArray, key: bytes) -> float:
        ck = (k, key)
        v = self._hcache.get(ck)
        if v is None:
            self.deadline.check()
            close = self._closing(k, w)
            if close is not None and close[2]:
                v = close[0]
            elif not self.use_bounds:
                v = 0.0
            else:
                v = self.bounds.lower(k, w, key)
                if close is not None:  # closing now (giving up, deciding) is one way on
                    v = min(v, close[0])
            self._hbytes += len(key) + 100
            if self._hbytes > _CACHE_BYTES:  # pure caches: emptying them changes no result
                self._hcache.clear()
                self.bounds.cache.clear()
                self._hbytes = 0
            self._hcache[ck] = v
        return v

    def _forbidden(self, ga: GroundAction, hist: _Hist, w: FloatArray) -> bool:
        for chk in ga.controls:
            if (
                chk.rule in self.controls
                and all(_hist_holds(h, hist) for h in chk.history)
                and chk.test.holds(w)
            ):
                return True
        return False

    def _next_hist(self, hist: _Hist, ga: GroundAction, split: bool) -> _Hist:
        since = frozenset() if split else hist.since | {ga.name}
        return _Hist(
            ga.name if self._uses_last else None, since if self._uses_since else frozenset()
        )

    def _leaf(self, k: int, w: FloatArray) -> tuple[float, _Node]:
        return _leaf_of(self.c.known(k), w, self.failure_cost)

    def _closing(self, k: int, w: FloatArray) -> tuple[float, _Node, bool] | None:
        """The cheapest way to close belief ``(k, w)`` now (:func:`close_now`)."""
        return close_now(self.c.known(k), w, self.failure_cost)

    def _tick(self) -> None:
        self.nodes += 1
        if self.node_budget is not None and self.nodes > self.node_budget:
            raise _Stop
        self.deadline.check()

    # ------------------------------------------------------------------- search
    def _solve(
        self, k: int, w: FloatArray, depth: int, alpha: float, hist: _Hist
    ) -> tuple[float, _Node | None, bool]:
        """Optimal value of belief ``(k, w)`` if it is below ``alpha``, else a lower bound.

        Depth first, without Python recursion (:func:`_drive`): a branch may be
        as deep as ``max_depth``.
        """
        r = self._enter(k, w, depth, alpha, hist)
        if isinstance(r, tuple):
            return r
        return _drive(r, self._enter)

    def _enter(
        self, k: int, w: FloatArray, depth: int, alpha: float, hist: _Hist
    ) -> tuple[float, _Node | None, bool] | _Step[tuple[float, _Node | None, bool]]:
        """A belief's answer at once (goal, memo, depth, bound), or the step that expands it."""
        close = self._closing(k, w)
        if close is not None and close[2]:
            return close[0], close[1], False
        _, wkey = belief_key(k, w)
        mkey = (k, wkey, hist if self.use_control else None)
        e = self.memo.get(mkey)
        floor = 0.0
        if e is not None:
            if e.node is not None and (e.depth == depth or (not e.cut and depth >= e.node.height)):
                self.hits += 1
                if e.value < alpha:
                    return e.value, e.node, e.cut
                return e.value, None, e.cut
            if e.node is None and (depth <= e.depth or not e.cut):
                if e.value >= alpha:
                    self.hits += 1
                    return e.value, None, e.cut
                floor = e.value
        if depth <= 0:
            if self._frontier:  # the lower-bound pass: the cut valued at its admissible bound
                h = self._h(k, w, wkey) if self.use_bounds else 0.0
                return h, (_FRONTIER if h < alpha else None), True
            if close is not None and close[0] < alpha:
                return close[0], close[1], True
            return (_INF if close is None else close[0]), None, True
        self._tick()
        h = max(floor, self._h(k, w, wkey))
        if h >= alpha:
            self.pruned += 1
            return h, None, False
        return self._expand(k, w, wkey, mkey, depth, alpha, hist, close)

    def _expand(
        self,
        k: int,
        w: FloatArray,
        wkey: bytes,
        mkey: tuple[int, bytes, _Hist | None],
        depth: int,
        alpha: float,
        hist: _Hist,
        close: tuple[float, _Node, bool] | None,
    ) -> _Step[tuple[float, _Node | None, bool]]:
        """Try the candidate actions of a belief; each child's search is yielded to the driver.

        ``close``: the way to close it now (:meth:`_closing`), if any.
        """
        ways = self._ways(k, w, wkey, hist)
        seen = False  # some way on exists (or a pruned known state's may)
        best, best_node, best_rank, cut_any = _INF, None, -1, False
        # the least lower bound over the ways on (closing now among them), when none beats alpha
        backed = _INF if close is None else close[0]
        if close is not None and close[0] < alpha:
            # closing now (giving up, deciding) comes first: an action must be strictly cheaper
            best, best_node, best_rank = close[0], close[1], -1
        while ways:
            qlb, rank, _, cand, group = heapq.heappop(ways)
            if best_node is None:
                bound = alpha
            else:
                tol = 1e-9 * max(1.0, abs(best))
                bound = min(alpha, best + tol if rank < best_rank else best - tol)
            if qlb >= bound:
                self.pruned += 1
                backed = min(backed, qlb)
                seen = True
                continue
            if cand is None:  # a known state that pure moves reach: its actions, now
                assert group is not None
                self._open(ways, group, qlb, w, wkey)
                continue
            seen = True
            _, _, ga, kids, route, cost = cand
            below = depth - 1 - len(route)  # the depth left after the route and the action
            if below < 0:
                cut_any = True  # the depth bound decides: this way is too long for it
                if not self._frontier:
                    continue
                below = 0  # the frontier values it at its children's bound (still a lower bound)
            split = len(kids) > 1
            nh = self._next_hist(hist, ga, split) if self.use_control else hist
            ps = [x[0] for x in kids]
            vs = [x[4] for x in kids]
            nodes: list[tuple[int, _Node]] = []
            ok = True
            for i, (p, o, nk, post, _) in enumerate(kids):
                if self.sem is Semantics.PROBABILISTIC:
                    rest = self._combine(cost, ps, vs) - p * vs[i]
                    child_alpha = (bound - rest) / p
                else:
                    child_alpha = bound - cost
                v, sub, cut = yield (nk, post, below, child_alpha, nh)
                cut_any |= cut
                if sub is None or v >= child_alpha:
                    ok = False
                    vs[i] = max(v, vs[i])
                    break
                vs[i] = v
                nodes.append((o, sub))
            if not ok:
                backed = min(backed, self._combine(cost, ps, vs))
                continue
            q = self._combine(cost, ps, vs)
            backed = min(backed, q)
            if q < bound:
                nodes.sort(key=lambda x: x[0])
                best, best_node, best_rank = q, _Node(ga, tuple(nodes), route=route), rank
        if best_node is None:
            # Every candidate is proved to cost at least alpha; keeping the least of their
            # backed-up bounds (not alpha itself) lets the next, higher-alpha pass prune here.
            lb = max(alpha, backed) if seen else (_INF if close is None else close[0])
            self.memo[mkey] = _Entry(lb, None, depth, cut_any)
            return lb, None, cut_any
        self.memo[mkey] = _Entry(best, best_node, depth, cut_any)
        return best, best_node, cut_any

    def _ways(self, k: int, w: FloatArray, wkey: bytes, hist: _Hist) -> list[_Way]:
        """The ways on from belief ``(k, w)`` as a heap, least lower bound first.

        Without macro moves, the applicable actions that can change the belief
        and that no control rule forbids (:meth:`_here`). With them
        (:class:`Planner`'s ``macros``), every known state that pure moves
        reach, after the cheapest route there (:meth:`_routes_from`), at the
        route's cost plus that belief's bound: its actions are only computed
        (:meth:`_open`) when the search reaches it, so a place that cannot pay
        costs one bound, as a move did.
        """
        if not self.macros:
            cands = self._here(k, w, wkey)
            if self.use_control:
                cands = [x for x in cands if not (x[2].controls and self._forbidden(x[2], hist, w))]
            return [(c[0], c[1], i, c, None) for i, c in enumerate(cands)]  # sorted: a heap
        ways: list[_Way] = []
        for i, (k2, rc, route) in enumerate(self._routes_from(k)):
            lb = rc if k2 == k else rc + self._h(k2, w, wkey)
            ways.append((lb, _lead(route), -1 - i, None, (k2, rc, route)))
        heapq.heapify(ways)
        return ways

    def _open(self, ways: list[_Way], group: _Route, lb: float, w: FloatArray, wkey: bytes) -> None:
        """Push the actions of a known state ``group`` reaches, after its route, onto ``ways``."""
        k2, rc, route = group
        first = _lead(route)
        for qlb, rank, ga, kids, _, cost in self._here(k2, w, wkey):
            macro = (max(lb, qlb + rc), first + rank, ga, kids, route, cost + rc)
            heapq.heappush(ways, (macro[0], macro[1], next(self._seq), macro, None))

    def _routes_from(self, k: int) -> list[_Route]:
        """The known states that pure moves reach from ``k`` (``k`` first), cheapest routes.

        Dijkstra by hand (a heap): ties between routes of equal cost go to the
        fewest moves, then to the moves' declaration order, so that plans are
        deterministic (scipy's shortest paths do not say which of equal routes
        they keep).
        """
        hit = self._routes.get(k)
        if hit is not None:
            return hit
        done: dict[int, _Route] = {}
        heap: list[tuple[float, int, tuple[int, ...], int, tuple[GroundAction, ...]]] = [
            (0.0, 0, (), k, ())
        ]
        while heap:
            cost, n, ranks, at, route = heapq.heappop(heap)
            if at in done:
                continue
            done[at] = (at, cost, route)
            self.deadline.check()
            for ga in self.c.known(at).actions:
                nk = ga.next_known[0]
                if ga.pure_move and nk not in done:
                    heapq.heappush(
                        heap, (cost + ga.cost, n + 1, (*ranks, ga.rank), nk, (*route, ga))
                    )
        out = list(done.values())
        self._routes[k] = out
        return out

    def _here(self, k: int, w: FloatArray, wkey: bytes) -> list[_Cand]:
        """The applicable actions at ``k`` that can change the belief, best bound first.

        With their children; pure moves are left out with macro moves. Cached per belief.
        """
        ck = (k, wkey)
        hit = self._cands.get(ck)
        if hit is not None:
            return hit
        cands: list[_Cand] = []
        size = len(wkey) + 100
        for ga in self.c.known(k).actions:
            self.deadline.check()  # one action's children and their bounds: a step that can be long
            if self.macros and ga.pure_move:
                continue
            if ga.tests and not all(t.holds(w) for t in ga.tests):
                continue
            outs = successors(w, ga, self.sem)
            if _unchanged(ga, outs, k, wkey):
                continue
            kids = []
            for o, p, post in outs:
                nk = ga.next_known[o]
                _, key = belief_key(nk, post)
                kids.append((p, o, nk, post, self._h(nk, post, key)))
                size += post.nbytes + 150
            kids.sort(key=lambda x: -x[0])
            qlb = self._combine(ga.cost, [x[0] for x in kids], [x[4] for x in kids])
            cands.append((qlb, ga.rank, ga, kids, (), ga.cost))
        cands.sort(key=lambda x: (x[0], x[1]))
        self._cbytes += size
        if self._cbytes > _CACHE_BYTES:  # a pure cache: emptying it changes no result
            self._cands.clear()
            self._cbytes = size
        self._cands[ck] = cands
        return cands

    # ------------------------------------------------------------------- greedy
    def greedy(self) -> tuple[float, _Node] | None:
        """A plan by the myopic rule "most information per unit of cost" (an upper bound)."""
        hist = _Hist(None, frozenset())
        return _drive(
            self._greedy(self.c.initial_known, self.c.prior, self.max_depth, hist), self._greedy
        )

    def _greedy(
        self, k: int, w: FloatArray, depth: int, hist: _Hist
    ) -> _Step[tuple[float, _Node] | None]:
        """One belief of the greedy plan; each branch's belief is yielded to :func:`_drive`."""
        ks = self.c.known(k)
        if ks.goal.holds(w):
            return self._leaf(k, w)
        lam = self.failure_cost
        give_up = None if lam is None else (lam, _GIVE_UP)
        if depth <= 0:
            return give_up
        best: tuple[float, int, GroundAction, list[tuple[int, float, FloatArray]]] | None = None
        for ga in ks.actions:
            self.deadline.check()
            if ga.tests and not all(t.holds(w) for t in ga.tests):
                continue
            if self.use_control and ga.controls and self._forbidden(ga, hist, w):
                continue
            outs = successors(w, ga, self.sem)
            if _unchanged(ga, outs, k, None if ga.transitions is None else belief_key(k, w)[1]):
                continue
            score = self._score(ga, w, outs, k)
            if best is None or score > best[0] + 1e-12:
                best = (score, ga.rank, ga, outs)
        if best is None:
            return give_up
        _, _, ga, outs = best
        nh = self._next_hist(hist, ga, len(outs) > 1) if self.use_control else hist
        ps, vs, nodes = [], [], []
        for o, p, post in outs:
            r = yield (ga.next_known[o], post, depth - 1, nh)
            if r is None:
                return None
            ps.append(p)
            vs.append(r[0])
            nodes.append((o, r[1]))
        q = self._combine(ga.cost, ps, vs)
        if give_up is not None and give_up[0] <= q:
            return give_up
        return q, _Node(ga, tuple(nodes))

    def _score(
        self, ga: GroundAction, w: FloatArray, outs: list[tuple[int, float, FloatArray]], k: int
    ) -> float:
        if len(outs) > 1:
            return _info(ga, w) / max(ga.cost, 1e-9)
        # A move (or an effect on hidden fluents): the best information per cost of
        # what it leads to.
        nk = ga.next_known[outs[0][0]]
        after = w if ga.transitions is None else outs[0][2]
        best = 0.0
        for a2 in self.c.known(nk).actions:
            if a2.sensing and not a2.tests:
                best = max(best, _info(a2, after) / max(ga.cost + a2.cost, 1e-9))
        return best * 0.999  # ties go to observing here

    # -------------------------------------------------------------------- entry
    def run(self) -> PlanResult:
        """Search and return the optimal plan (or the anytime best with a lower bound).

        With a depth bound given, the plan is optimal within it, and
        :attr:`PlanResult.unbounded_optimal` says whether the proof holds for
        every depth (no depth cut decided anything, or :meth:`_frontier_bound`
        proves it). Without one, the search deepens until the plan is proved
        optimal for every depth, a budget or the deepening allowance
        (:data:`DEEPENING_FACTOR`) runs out, or :data:`MAX_DEEPENING` passes
        are done; the last complete pass stands.

        Raises
        ------
        NoPlanError
            No plan reaches the goal within the depth bound (without one: proved
            for every depth, or none found within the deepest pass).
        BudgetExceeded
            The node or time budget ran out before any plan was found.
        """
        c = self.c
        incumbent: tuple[float, _Node] | None = None
        optimal = True
        unbounded = False
        lo = 0.0  # costs are >= 0: a lower bound before any is computed
        depth = self.max_depth
        with self._watching():
            try:
                if self._stopped_early:
                    raise _Stop
                if self.use_bounds:
                    incumbent = self.greedy()
                    _, wkey = belief_key(c.initial_known, c.prior)
                    lo = self._h(c.initial_known, c.prior, wkey)
                    self.unbounded_lower = lo  # admissible: a bound at every depth
                first = self.deadline.checks
                incumbent, cut = self._pass(depth, incumbent, lo)
                unbounded = not cut  # no depth cut decided anything: optimal at any depth
                allowed = DEEPENING_FACTOR * max(self.deadline.checks - first, 1000)
                passes = 0
                while not unbounded:
                    used = self.deadline.checks - first
                    try:
                        with self.deadline.allowance(max(1, allowed - used)):
                            bound = self._frontier_bound(depth, incumbent)
                            self.unbounded_lower = max(self.unbounded_lower, bound)
                            if incumbent is None:
                                unbounded = bound == _INF  # no plan at any depth
                            else:  # the frontier at its lower bound cannot do better
                                unbounded = bound >= incumbent[0] - _tol(incumbent[0])
                            if unbounded or not self.deepen or passes >= MAX_DEEPENING:
                                break
                            deeper = _deeper(depth)
                            found, cut = self._pass(deeper, incumbent, max(lo, bound))
                            if found is not None and _tree_size(found[1]) > MAX_PLAN_ACTIONS:
                                self.too_large = True
                                break  # the last pass whose plan fits stands
                    except Stopped:  # the allowance or the budget: the last complete pass stands
                        break
                    depth, incumbent, passes = deeper, found, passes + 1
                    unbounded = not cut
                lower = incumbent[0] if incumbent is not None else _INF
            except _Stop:
                optimal = False
                lower = lo
                if incumbent is not None:
                    lower = min(lower, incumbent[0])
        self.depth = depth
        elapsed = time.perf_counter() - self._t0
        stats = SearchStats(self.nodes, self.hits, self.pruned, len(self.memo), elapsed)
        if incumbent is None:
            if not optimal:
                raise BudgetExceeded(
                    f"the {self._spent()} budget ran out after {self.nodes} belief states "
                    f"({elapsed:.3g} s) before any plan was found"
                )
            why, proven = self._why(unbounded)
            raise NoPlanError(why, proven=proven)
        plan = build_plan(c, incumbent[1])
        ev = evaluate(plan, c)
        plan = plan.with_metrics(ev.expected_cost, ev.success_probability)
        objective = _objective(ev, self.sem, self.failure_cost)
        return PlanResult(
            plan,
            ev.expected_cost,
            ev.worst_case_cost,
            ev.success_probability,
            objective,
            objective if optimal else lower,
            optimal,
            self.sem,
            stats,
            unbounded_optimal=optimal and unbounded,
            depth=depth,
            unbounded_lower_bound=(
                objective if optimal and unbounded else min(self.unbounded_lower, objective)
            ),
            dropped_controls=tuple(sorted(self.dropped_controls.items())),
        )

    def _pass(
        self, depth: int, incumbent: tuple[float, _Node] | None, lo: float
    ) -> tuple[tuple[float, _Node] | None, bool]:
        """The optimal plan within ``depth`` (or ``incumbent`` when none beats it), and its cut.

        Iterative bounding: search below alpha between the proved lower bound
        ``lo`` and the incumbent's value; a failed pass proves opt >= alpha (and
        leaves its bounds in the memo), a successful one is the optimum. The
        flag says whether a depth cut took part in the proof.
        """
        c = self.c
        hist = _Hist(None, frozenset())
        hi = _INF if incumbent is None else incumbent[0] + _tol(incumbent[0])
        while True:
            final = not np.isfinite(hi) or hi - lo <= 0.02 * max(1.0, abs(hi))
            alpha = hi if final else lo + 0.6 * (hi - lo)
            v, node, cut = self._solve(c.initial_known, c.prior, depth, alpha, hist)
            if node is not None and v < alpha:
                return (v, node), cut
            if final:
                return incumbent, cut
            lo = max(lo, v, alpha)

    def _frontier_bound(self, depth: int, incumbent: tuple[float, _Node] | None) -> float:
        """A lower bound on the optimum at every depth, from the search within ``depth``.

        The same search, with each belief at the depth cut valued at its
        admissible bound (capped by the failure cost) instead of the failure
        cost: the best depth-``depth`` prefix of any plan is worth no more than
        the plan, so the value is a lower bound on the optimum without a depth
        bound. One pass below the incumbent's value: a failed pass proves the
        incumbent optimal for every depth; a successful one gives the bound
        exactly. Its memo is its own (values differ from the plan search's).
        """
        c = self.c
        hist = _Hist(None, frozenset())
        alpha = _INF if incumbent is None else incumbent[0] - _tol(incumbent[0])
        memo, self.memo = self.memo, self._frontier_memo
        self._frontier = True
        try:
            v, _, _ = self._solve(c.initial_known, c.prior, depth, alpha, hist)
        finally:
            self._frontier = False
            self._frontier_memo, self.memo = self.memo, memo
        return v

    def _spent(self) -> str:
        """Which budget ran out: ``node``, ``step`` or ``time``."""
        if self.node_budget is not None and self.nodes > self.node_budget:
            return "node"
        return self.deadline.spent or "time"

    def _why(self, unbounded: bool = False) -> tuple[str, bool]:
        """Why no plan was found, and whether that is proven for any depth.

        ``unbounded``: the lower-bound pass proved that no plan exists at any depth.
        """
        goal = self.c.problem.goal
        b = self.bounds
        names = self.c.table.names
        if b.strict and b.complete:
            try:
                pc = b._pair_costs(self.c.initial_known)
                bad = np.argwhere(b.conflict() & ~np.isfinite(pc))
            except _Stop:  # the deadline passed: say what the search found, unproven
                bad = np.zeros((0, 2), dtype=np.intp)
            if bad.size:
                i, j = (int(x) for x in bad[0])
                return (
                    f"the goal {goal} cannot be reached: no action tells hypothesis {names[i]} "
                    f"from {names[j]}, and they need different conclusions"
                ), True
        if b.enabled and not any(ga.sensing for ga in self.bounds._sense):
            why = f"the goal {goal} cannot be reached: no action observes anything that differs"
            return why, True
        if unbounded:
            return (
                f"the goal {goal} cannot be reached at any depth: within {self.depth} actions "
                f"per branch, even with each deeper belief valued at its lower bound, some branch "
                f"cannot make it hold with confidence {self.c.confidence:g}"
            ), True
        return (
            f"no plan reaches the goal {goal} within {self.depth} actions per branch "
            f"(searched {self.nodes} belief states): no sequence of observations can make it "
            f"hold with confidence {self.c.confidence:g} in every branch"
        ), False


def _unchanged(
    ga: GroundAction, outs: list[tuple[int, float, FloatArray]], k: int, wkey: bytes | None
) -> bool:
    """Whether applying ``ga`` cannot change the belief ``(k, w)`` (``wkey``: its weights' key).

    One possible outcome, the same known state, and no hidden effect that
    moves weight (``wkey`` is only read for actions with hidden effects).
    """
    if len(outs) != 1 or ga.next_known[outs[0][0]] != k:
        return False
    if ga.transitions is None:
        return True
    return wkey is not None and belief_key(k, outs[0][2])[1] == wkey


def _hist_holds(h: HistoryAtom, hist: _Hist) -> bool:
    if h.kind == "last":
        return hist.last is not None and _matches(h, hist.last)
    return any(_matches(h, n) for n in hist.since)


def _matches(h: HistoryAtom, name: tuple[str, ...]) -> bool:
    if name[0] != h.action or len(name) - 1 != len(h.args):
        return False
    return all(is_var(a) or a == v for a, v in zip(h.args, name[1:], strict=True))


def _info(ga: GroundAction, w: FloatArray) -> float:
    """Mutual information (bits) between the world and the action's outcome under ``w``."""
    pw = w / w.sum()
    t = ga.prob_table
    po = t @ pw
    hz = -sum(float(p) * float(np.log2(p)) for p in po if p > 1e-15)
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(t > 1e-15, -t * np.log2(np.where(t > 1e-15, t, 1.0)), 0.0).sum(axis=0)
    return hz - float(np.dot(pw, cond))


def _tree_size(root: _Node, cap: int | None = None) -> int:
    """The actions and leaves of ``root``'s printed tree, counted on the graph.

    Each shared sub-plan counts in every branch that reaches it; past ``cap``
    (default :data:`MAX_PLAN_ACTIONS`), ``cap + 1``.
    """
    cap = MAX_PLAN_ACTIONS if cap is None else cap
    size: dict[int, int] = {}
    stack = [root]
    while stack:
        node = stack[-1]
        if id(node) in size:
            stack.pop()
            continue
        todo = [c for _, c in node.children if id(c) not in size]
        if todo:
            stack.extend(todo)
            continue
        stack.pop()
        n = 1 + len(node.route) + len(node.decisions) + sum(size[id(c)] for _, c in node.children)
        size[id(node)] = min(n, cap + 1)
    return size[id(root)]


def build_plan(c: CompiledProblem, node: _Node) -> ConditionalPlan:
    """Turn a solved policy into a :class:`ConditionalPlan`.

    Branches are ordered by decreasing probability, ties by the order in
    which the action's results produce them (the paper's printed plan).
    """
    return _build(c, node, c.prob_prior)


def _build(c: CompiledProblem, root: _Node, pw0: FloatArray) -> ConditionalPlan:
    """The plan of ``root`` (iterative: a plan may branch hundreds of times deep)."""
    prob = Semantics.PROBABILISTIC
    # an open ``cond``: the actions before it, its action, its children still to build
    # (sort key, outcome, node, belief) and the plans built so far
    Frame = tuple[
        list[tuple[str, ...]],
        GroundAction,
        list[tuple[float, int, _Node, FloatArray]],
        list[ConditionalPlan],
    ]
    frames: list[Frame] = []

    def open_(node: _Node, pw: FloatArray) -> ConditionalPlan | None:
        actions: list[tuple[str, ...]] = []
        while True:
            for move in node.route:  # a macro move's route: one certain outcome each
                actions.append(move.name)
                pw = progress(pw, move, 0, prob)[1]
            if node.action is None or len(node.children) != 1:
                break
            ga = node.action
            o, child = node.children[0]
            actions.append(ga.name)
            pw = progress(pw, ga, o, prob)[1]
            node = child
        if node.action is None:
            actions += [d.name for d in node.decisions]
            fails = node.give_up or any(d.fails for d in node.decisions)
            return ConditionalPlan(tuple(actions), (), "fail" if fails else "success")
        ga = node.action
        actions.append(ga.name)
        todo = []
        for o, child in node.children:
            p, post = progress(pw, ga, o, prob)
            todo.append((-round(p, 12), o, child, post))
        frames.append((actions, ga, todo, []))
        return None

    value = open_(root, pw0)
    while frames:
        actions, ga, todo, done = frames[-1]
        if value is not None:
            done.append(value)
            value = None
        if len(done) < len(todo):
            _, _, child, post = todo[len(done)]
            value = open_(child, post)
            continue
        frames.pop()
        kids = [
            (key, o, Branch(ga.observations[o], sub))
            for (key, o, _, _), sub in zip(todo, done, strict=True)
        ]
        kids.sort(key=lambda x: (x[0], x[1]))
        value = ConditionalPlan(tuple(actions), tuple(b for _, _, b in kids), None)
    assert value is not None
    return value


def solve(compiled: CompiledProblem, **options: object) -> PlanResult:
    """Plan for an already compiled problem (options as :class:`Planner`)."""
    return Planner(compiled, **options).run()  # type: ignore[arg-type]


def plan(
    domain: Domain,
    problem: Problem,
    *,
    semantics: Semantics | str = Semantics.PROBABILISTIC,
    confidence: float | None = None,
    max_depth: int | None = None,
    use_control: bool = True,
    use_bounds: bool = True,
    node_budget: int | None = None,
    time_budget: float | None = None,
    step_budget: int | None = None,
    failure_cost: float | None = None,
    noise: SensorModel | None = None,
    clock: Callable[[], float] | None = None,
) -> PlanResult:
    """Find the optimal conditional plan for ``problem`` in ``domain``.

    Parameters
    ----------
    domain, problem : Domain, Problem
    semantics : Semantics or str
        ``"probabilistic"`` (minimize expected cost) or ``"possibilistic"``
        (minimize worst-case cost; ``nec`` by necessity degrees).
    confidence : float, optional
        Threshold of ``nec``: ``P(F) >= confidence`` (probabilistic) or
        ``N(F) >= confidence`` (possibilistic). 1 means certainty, the
        default. With a failure cost it is the least probability a decision
        needs, default :data:`DECIDE_CONFIDENCE` (a conclusion more probable
        than all the others together): the failure cost then says when a
        decision is sure enough.
    max_depth : int, optional
        Bound on the actions per branch.
    use_control, use_bounds : bool
        Domain control rules; admissible bounds and the greedy first bound.
    node_budget, time_budget : optional
        Anytime mode (see :class:`PlanResult` ``optimal`` and ``lower_bound``):
        belief states to expand, seconds from this call. The time budget is
        checked at every step that can take long, from compiling the problem's
        known states to each candidate action's bounds, so the call returns
        within a few milliseconds of it (:mod:`planning.budgets`).
    step_budget : int, optional
        Anytime mode, deterministic: checked steps of that same kind (11,000 to
        25,000 a CPU second), from compiling the problem on; the same problem
        stops at the same point on any machine (:mod:`planning.budgets`).
    failure_cost : float, optional
        Minimize the penalized cost ``E[cost] + failure_cost * (1 - P(success))``,
        allowing ``:fail`` leaves (probabilistic semantics; see the module text).
    noise : SensorModel, optional
        Plan for noisy sensors: each observation is spread over what the
        sensor model says a sensor reports (default: observations are exact).
    clock : callable, optional
        The time budget's clock (default :func:`time.monotonic`).

    Returns
    -------
    PlanResult

    Raises
    ------
    NoPlanError
        No plan reaches the goal within the depth bound (never with ``failure_cost``).
    InvalidProblemError
        ``failure_cost`` negative, not finite, or with the possibilistic semantics.
    InvalidConfigError
        ``semantics`` not a :class:`~belief.worlds.Semantics` (or its name);
        ``max_depth`` or ``node_budget`` not a non-negative (positive) integer;
        ``time_budget`` not a finite number of seconds > 0 (see :mod:`planning.options`).
    BudgetExceeded
        The anytime budget ran out before any plan was found.
    """
    sem = check_semantics(semantics)
    if confidence is None:
        confidence = 1.0 if failure_cost is None else DECIDE_CONFIDENCE
    _, _, seconds = check_search_options(max_depth, node_budget, time_budget)
    deadline = Deadline(seconds, clock, steps=check_count(step_budget, "step_budget", minimum=1))
    check_failure_cost(failure_cost, sem)
    try:
        compiled = CompiledProblem(domain, problem, sem, confidence, noise=noise, deadline=deadline)
    except Stopped:
        spent = (
            f"step budget ({deadline.steps} steps)"
            if deadline.spent == "step"
            else f"time budget ({deadline.budget:g} s)"
        )
        raise BudgetExceeded(
            f"the {spent} ran out while compiling the problem, before any plan was found"
        ) from None
    compiled.deadline = NEVER  # lent again by the planner while it runs
    options: dict[str, object] = dict(
        max_depth=max_depth,
        use_control=use_control,
        use_bounds=use_bounds,
        node_budget=node_budget,
        deadline=deadline,
    )
    try:
        return Planner(compiled, failure_cost=failure_cost, **options).run()  # type: ignore[arg-type]
    except NoPlanError as e:
        if failure_cost is not None or sem is not Semantics.PROBABILISTIC or confidence >= 1.0:
            raise
        decide = CompiledProblem(domain, problem, sem, DECIDE_CONFIDENCE, noise=noise)
        found = threshold_plan(decide, confidence, **options)
        if found is None:
            raise NoPlanError(
                f"{e}; nor does any plan that gives up on some branches reach a success "
                f"probability of {confidence:g} (failure costs up to {_THRESHOLD_COSTS[-1]:g})",
                proven=False,
            ) from None
        return found


_THRESHOLD_COSTS = tuple(100.0 * 4.0**i for i in range(8))
"""The failure costs :func:`threshold_plan` tries, cheapest first (100 to about 1.6 million)."""


def threshold_plan(compiled: CompiledProblem, theta: float, **options: object) -> PlanResult | None:
    """A plan whose success probability is at least ``theta``, as a whole.

    The confidence mode's second way (:func:`plan` takes it, with ``theta``
    the confidence, when no plan decides at the confidence in every branch):
    the penalized plans of rising failure costs ``L`` (:data:`_THRESHOLD_COSTS`)
    on ``compiled`` (compile it at :data:`DECIDE_CONFIDENCE`, so that a branch
    may decide below ``theta`` when others decide above it, or give up), until
    one succeeds with probability at least ``theta``. Its expected cost is the objective,
    and Lagrangian duality bounds every such plan's: for any plan with success
    ``P >= theta``, ``E[cost] >= V_L - L (1 - theta)``, with ``V_L`` the
    penalized optimum (bounded below by the search's bound for every depth).
    ``optimal`` says whether that bound meets the plan's cost. None when no
    failure cost tried gives the probability.
    """
    best_bound = 0.0
    for lam in _THRESHOLD_COSTS:
        try:
            res = Planner(compiled, failure_cost=lam, **options).run()  # type: ignore[arg-type]
        except BudgetExceeded as e:
            raise BudgetExceeded(
                f"no plan decides at the confidence in every branch, and {e} while looking for "
                f"one that gives up on some branches with success probability {theta:g} "
                f"(at failure cost {lam:g})"
            ) from None
        lb = res.unbounded_lower_bound if res.unbounded_lower_bound is not None else 0.0
        best_bound = max(best_bound, lb - lam * (1.0 - theta))
        if res.success_probability >= theta - 1e-9:
            cost = res.expected_cost
            proved = best_bound >= cost - _tol(cost)
            return replace(
                res,
                objective=cost,
                lower_bound=cost if proved else min(best_bound, cost),
                optimal=proved,
                unbounded_optimal=proved,
                unbounded_lower_bound=cost if proved else min(best_bound, cost),
            )
    return None
