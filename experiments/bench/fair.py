"""The fair exhaustive baseline: a plain memoized expectimin with macro actions (issue 13).

:mod:`planning.reference` memoizes on (belief, remaining depth) and expands
every move as a belief node of its own, so each belief is stored many times;
a speed-up against it measures that overhead, not the value of the bounds of
:mod:`planning.search`. This baseline is the plain exhaustive search a
careful implementer would write:

- **Macro actions.** Moves do not change the belief, so between two sensing
  actions only the cheapest route matters: from a belief at known state
  ``k`` a macro is "the cheapest route (shortest path over the known-state
  graph of the moves applicable under the belief) to a known state ``j``
  where an action that changes the belief applies, then that action", or
  "the cheapest route to a known state where the goal holds, then decide".
  An action with one possible outcome that keeps the belief is a move (an
  edge of the graph); one that changes it (a split, or a hidden effect) ends
  the macro. A route stops at a known state where the goal holds, as every
  planner here closes a branch there.
- **Memo key.** (known state, support bitmask) when sensing is noise-free
  and no action has hidden effects (the belief is the prior restricted to
  its support, so the support is the whole belief, and every macro
  strictly shrinks it: the search is finite without any depth bound). On
  noisy problems the optimum depends on the depth bound (looks can go on
  forever), so the key is (known state, rounded weights, remaining depth)
  with :func:`belief.worlds.belief_key`'s rounding, and routes respect the
  depth in actions, as :mod:`planning.reference` counts it.
- No bounds, no pruning, no control rules; the objective is that of
  :mod:`planning.search` (expected cost, worst case in the possibilistic
  semantics, or with ``failure_cost`` the penalized cost), and a belief
  closes as in :mod:`planning.reference` (:meth:`_Search.close`). Ties go to
  whatever is found first (the value is what is compared).

Every macro is expanded into its moves in the returned plan, which
:func:`planning.plan.evaluate` scores.
"""

from __future__ import annotations

import time
from typing import Any, NamedTuple

import numpy as np

from belief.worlds import FloatArray, Semantics, belief_key
from planning.errors import InvalidProblemError, NoPlanError
from planning.grounding import CompiledProblem, GroundAction, KnownState
from planning.plan import ConditionalPlan, PlanEvaluation, evaluate
from planning.progression import successors
from planning.search import (
    PlanResult,
    SearchStats,
    _Node,
    _objective,
    build_plan,
    check_failure_cost,
    close_now,
)

__all__ = ["fair_plan", "plan_result"]

_INF = float("inf")

_Path = tuple[tuple[GroundAction, int], ...]  # moves and their outcomes
_Route = tuple[float, int, int, _Path]  # cost, hops, end known state, moves


class _Scan(NamedTuple):
    """One known state under one belief: closing it now, its moves, its belief-changing actions."""

    now: tuple[float, _Node | None]  # a goal leaf, or giving up (with a failure cost)
    final: bool  # closing now ends it (nothing else can be cheaper)
    moves: list[tuple[float, int, GroundAction, int]]  # cost, next known state, action, outcome
    changes: list[tuple[GroundAction, list[tuple[int, float, Any]]]]


class _NotSupport(Exception):
    """A belief is not determined by its support: search again keyed on rounded weights."""


class _NotStatic(Exception):
    """Some move depends on the belief, or the goal on the place: routes per belief."""


def _static_move(ga: GroundAction, k: int) -> bool:
    """A move of every belief: one outcome in every world, no precondition, no hidden effect."""
    return (
        ga.outcomes.table.shape[0] == 1
        and not ga.tests
        and ga.transitions is None
        and ga.next_known[0] != k
    )


def _mask(w: FloatArray) -> int:
    return int.from_bytes(np.packbits(w > 0, bitorder="little").tobytes(), "little")


def fair_plan(
    compiled: CompiledProblem,
    max_depth: int | None = None,
    failure_cost: float | None = None,
) -> PlanResult:
    """The optimal plan by exhaustive memoized expectimin over macro actions.

    Parameters
    ----------
    compiled : CompiledProblem
    max_depth : int, optional
        Actions per branch on problems whose beliefs are not determined by
        their support (noisy sensing, hidden effects): default ``2 n + 2``, as
        :mod:`planning.reference`. Noise-free problems are searched without a
        depth bound (the search is finite), and the plan is optimal for every depth.
    failure_cost : float, optional
        Minimize ``E[cost] + failure_cost * (1 - P(success))`` (probabilistic only).

    Raises
    ------
    NoPlanError
        No plan (within the depth bound, on noisy problems).
    InvalidProblemError
        ``max_depth`` is not a non-negative integer, or a search deeper than
        Python's recursion limit (this search recurses).
    """
    lam = check_failure_cost(failure_cost, compiled.semantics)
    if max_depth is not None and (
        isinstance(max_depth, bool) or not isinstance(max_depth, int) or max_depth < 0
    ):
        raise InvalidProblemError(f"max_depth must be an integer >= 0, got {max_depth!r}")
    t0 = time.perf_counter()
    depth = max_depth if max_depth is not None else 2 * compiled.n_hypotheses + 2
    # the fastest mode first; a mode whose assumption fails restarts in the next one
    modes = [(True, True), (True, False)] if not compiled.has_hidden_effects else []
    modes.append((False, False))
    try:
        for support, static in modes:
            search = _Search(compiled, lam, support, static)
            try:
                node = search.run(None if support else depth)
                break
            except (_NotStatic, _NotSupport):
                continue
    except RecursionError:  # exhaustive and recursive: meant for benchmark-sized problems
        raise InvalidProblemError(
            f"the problem is too deep for the fair exhaustive baseline ({compiled.n_hypotheses} "
            "hypotheses): use planning.search.plan"
        ) from None
    stats = SearchStats(search.nodes, search.hits, 0, len(search.memo), time.perf_counter() - t0)
    if node is None:
        raise NoPlanError(f"no plan reaches the goal within {depth} actions per branch")
    plan = build_plan(compiled, node)
    ev = evaluate(plan, compiled)
    plan = plan.with_metrics(ev.expected_cost, ev.success_probability)
    obj = _objective(ev, compiled.semantics, lam)
    return plan_result(
        plan, ev, obj, obj, True, compiled.semantics, stats, search.support,
        plan.depth if search.support else depth,
    )  # fmt: skip


def plan_result(
    plan: ConditionalPlan,
    ev: PlanEvaluation,
    objective: float,
    lower_bound: float,
    optimal: bool,
    semantics: Semantics,
    stats: SearchStats,
    unbounded_optimal: bool,
    depth: int,
) -> PlanResult:
    """A :class:`planning.search.PlanResult` from a benchmark planner (fair, greedy)."""
    return PlanResult(
        plan,
        ev.expected_cost,
        ev.worst_case_cost,
        ev.success_probability,
        objective,
        lower_bound,
        optimal,
        semantics,
        stats,
        unbounded_optimal=unbounded_optimal,
        depth=depth,
    )


class _Search:
    """One search. A belief is an int bitmask of its support (``support``) or its weights.

    In support mode the outcomes of a noise-free action are bit operations on
    precomputed per-outcome masks instead of :func:`planning.progression.successors`'
    numpy split: the same partition of the support (the outcome of each world
    is ``outcome_of``), with the probability a ratio of prior masses; a belief's
    weights (for goal tests and preconditions) are built once per support.
    This is the "pure-Python bitsets" step the issue measured as about 10x.
    """

    def __init__(
        self, c: CompiledProblem, lam: float | None, support: bool, static: bool = False
    ) -> None:
        self.c, self.lam, self.support, self.static = c, lam, support, static
        self._routes: dict[int, list[_Route]] = {}
        self._moves: dict[int, list[tuple[float, int, GroundAction, int]]] = {}
        self._others: dict[int, list[GroundAction]] = {}
        self.goal: dict[object, tuple[bool, bool]] = {}  # static: how a belief closes
        self.prob = c.semantics is Semantics.PROBABILISTIC
        self.memo: dict[tuple[object, ...], tuple[float, _Node | None]] = {}
        self.scans: dict[tuple[int, object], _Scan] = {}
        self.nodes = self.hits = 0
        self.prior = np.asarray(c.prior, dtype=np.float64)
        self._w: dict[int, FloatArray] = {}
        self._mass: dict[int, float] = {}
        self._omasks: dict[int, tuple[tuple[int, int], ...]] = {}
        n = len(self.prior)
        self._chunks: list[list[float]] = []
        for lo in range(0, n, 8):
            part = self.prior[lo : lo + 8]
            subsets = [
                [float(part[i]) for i in range(len(part)) if byte >> i & 1] for byte in range(256)
            ]
            self._chunks.append(
                [(float(sum(x)) if self.prob else max(x, default=0.0)) for x in subsets]
            )

    def run(self, depth: int | None) -> _Node | None:
        b: Any = _mask(self.prior) if self.support else self.prior
        return self.value(self.c.initial_known, b, depth)[1]

    def key(self, b: Any) -> object:
        return b if self.support else belief_key(0, b)[1]

    def weights(self, b: Any) -> FloatArray:
        """The belief's weights (support mode: the prior restricted to the mask, normalized)."""
        if not self.support:
            return b  # type: ignore[no-any-return]
        w = self._w.get(b)
        if w is None:
            bits = np.unpackbits(
                np.frombuffer(b.to_bytes(len(self._chunks), "little"), np.uint8),
                count=len(self.prior),
                bitorder="little",
            ).astype(bool)
            w = np.where(bits, self.prior, 0.0) / self.mass(b)
            self._w[b] = w
        return w

    def mass(self, b: int) -> float:
        """The prior mass (possibilistic: the maximum) of a support, by bytes of the mask.

        A table per byte of the mask (sum or maximum of the prior over its 256 subsets)
        makes it a few lookups, with no array built for a support no test needs.
        """
        m = self._mass.get(b)
        if m is None:
            parts = [t[(b >> (8 * i)) & 0xFF] for i, t in enumerate(self._chunks)]
            m = float(sum(parts)) if self.prob else float(max(parts))
            self._mass[b] = m
        return m

    def split(self, ga: GroundAction, b: Any) -> list[tuple[int, float, Any]]:
        """The outcomes possible in belief ``b``: ``(outcome, weight, next belief)``."""
        if not self.support:
            return successors(b, ga, self.c.semantics)
        om = self._omasks.get(id(ga))
        if om is None:
            if ga.outcomes.outcome_of is None or ga.transitions is not None:
                raise _NotSupport
            oo = ga.outcomes.outcome_of
            om = tuple(
                (int(o), _mask(oo == o))
                for o in range(ga.outcomes.table.shape[0])
                if (oo == o).any()
            )
            self._omasks[id(ga)] = om
        if len(om) == 1:
            return [(om[0][0], 1.0, b)]
        out = []
        total = self.mass(b)
        for o, m in om:
            sub = b & m
            if sub == b:
                return [(o, 1.0, b)]
            if sub:
                out.append((o, self.mass(sub) / total, sub))
        return out

    def scan(self, j: int, b: Any, bk: object) -> _Scan:
        """Known state ``j`` in belief ``b``: shared by every belief node with that belief."""
        hit = self.scans.get((j, bk))
        if hit is not None:
            return hit
        ks = self.c.known(j)
        w = self.weights(b)
        now, final = self.close(ks, w)
        goal = (now[1] is not None and not now[1].give_up, final)
        if self.static and self.goal.setdefault(bk, goal) != goal:  # it depends on the place
            raise _NotStatic
        if final:
            sc = _Scan(now, True, [], [])
        else:
            moves: list[tuple[float, int, GroundAction, int]] = []
            changes: list[tuple[GroundAction, list[tuple[int, float, Any]]]] = []
            for ga in self.others(j):
                if not all(t.holds(w) for t in ga.tests):
                    continue
                outs = self.split(ga, b)
                keeps = ga.transitions is None or ga.transitions[outs[0][0]] is None
                if len(outs) == 1 and keeps:
                    o = outs[0][0]
                    if ga.next_known[o] != j:
                        if self.static:  # a move that depends on the belief
                            raise _NotStatic
                        moves.append((ga.cost, ga.next_known[o], ga, o))
                else:
                    changes.append((ga, outs))
            sc = _Scan(now, False, moves, changes)
        self.scans[(j, bk)] = sc
        return sc

    def routes(self, k: int, b: Any, bk: object, hops_left: int | None) -> list[_Route]:
        """Cheapest routes from ``k``: ``(cost, hops, end, moves)``.

        Without a depth bound, the cheapest route to each known state (Bellman-Ford
        by hops: the graphs have a handful of known states, and a hop count is
        needed for the bounded case anyway). With ``hops_left``, every route that
        is cheaper than all routes to the same state with fewer hops, up to that many.
        """
        if self.static:
            hit = self._routes.get(k)
            if hit is not None:
                return hit
        best: dict[int, float] = {k: 0.0}
        frontier: dict[int, tuple[float, _Path]] = {k: (0.0, ())}
        out: list[_Route] = [(0.0, 0, k, ())]
        hops = 0
        while frontier and (hops_left is None or hops < hops_left):
            hops += 1
            nxt: dict[int, tuple[float, _Path]] = {}
            for j, (cj, path) in frontier.items():
                for cost, dest, ga, o in self.moves(j, b, bk):
                    q = cj + cost
                    if q < best.get(dest, _INF) - 1e-12 and q < nxt.get(dest, (_INF,))[0]:
                        nxt[dest] = (q, (*path, (ga, o)))
            for dest, (q, path) in nxt.items():
                best[dest] = q
                out.append((q, hops, dest, path))
            frontier = nxt
        if hops_left is None:  # only the cheapest route to each state
            cheapest: dict[int, _Route] = {}
            for r in out:
                cheapest[r[2]] = r
            out = list(cheapest.values())
            if self.static:
                self._routes[k] = out
        return out

    def close(self, ks: KnownState, w: FloatArray) -> tuple[tuple[float, _Node | None], bool]:
        """Closing a belief now, and whether that ends it (:func:`planning.search.close_now`)."""
        shut = close_now(ks, w, self.lam)
        return ((_INF, None), False) if shut is None else (shut[:2], shut[2])

    def others(self, j: int) -> list[GroundAction]:
        """The actions of ``j`` that a scan looks at (static: all but the route table's moves)."""
        hit = self._others.get(j)
        if hit is None:
            acts = self.c.known(j).actions
            hit = [ga for ga in acts if not (self.static and _static_move(ga, j))]
            self._others[j] = hit
        return hit

    def moves(self, j: int, b: Any, bk: object) -> list[tuple[float, int, GroundAction, int]]:
        """The moves from ``j`` in belief ``b`` (static: the same in every belief)."""
        if not self.static:
            return self.scan(j, b, bk).moves
        hit = self._moves.get(j)
        if hit is None:
            hit = [(ga.cost, ga.next_known[0], ga, 0) for ga in self.c.known(j).actions
                   if _static_move(ga, j)]  # fmt: skip
            self._moves[j] = hit
        return hit

    def value(self, k: int, b: Any, d: int | None) -> tuple[float, _Node | None]:
        """The optimum from known state ``k`` in belief ``b`` with ``d`` actions left (or any)."""
        bk = self.key(b)
        key = (k, bk) if d is None else (k, bk, d)
        hit = self.memo.get(key)
        if hit is not None:
            self.hits += 1
            return hit
        sc = self.scan(k, b, bk)
        if sc.final or d == 0:
            return sc.now
        self.nodes += 1
        bq, bnode = sc.now
        for rc, hops, j, path in self.routes(k, b, bk, None if d is None else d - 1):
            v, node = self.here(j, b, bk, None if d is None else d - hops)
            q = rc + v
            if node is not None and q < bq - 1e-9 * max(1.0, abs(q)):
                for ga, o in reversed(path):
                    node = _Node(ga, ((o, node),))
                bq, bnode = q, node
        best = (bq, bnode)
        self.memo[key] = best
        return best

    def here(self, j: int, b: Any, bk: object, d: int | None) -> tuple[float, _Node | None]:
        """The best end of a macro at ``j``: decide, or an action that changes the belief.

        It does not depend on where the route started, so every belief node with the
        same belief shares it (memoized on ``j``, the belief and the depth left).
        """
        key = ("here", j, bk) if d is None else ("here", j, bk, d)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        sj = self.scan(j, b, bk)
        if sj.final:
            return sj.now
        bq, bnode = sj.now
        for ga, outs in sj.changes:
            total = 0.0
            kids = []
            for o, p, post in outs:
                v, kid = self.value(ga.next_known[o], post, None if d is None else d - 1)
                if kid is None:
                    total = _INF
                    break
                total = total + p * v if self.prob else max(total, v)
                kids.append((o, kid))
            q = ga.cost + total
            if q < bq - 1e-9 * max(1.0, abs(q)):  # a node only for a better plan
                bq, bnode = q, _Node(ga, tuple(kids))
        best = (bq, bnode)
        self.memo[key] = best
        return best
