"""Admissible lower bounds on the optimal cost of a belief state, and the known-state graph.

Used by :mod:`planning.search` for branch and bound (paper §4 asks for
plans that handle situations "in an optimal way in terms of the number of
observation and movement actions required"; bounds make the optimum cheap).

Valid lower bounds on the cost still to pay (the search takes their maximum):

* *one look*: when the goal does not hold and does not depend on known
  fluents, some action that tells two worlds of the support apart must be
  paid for, plus the cheapest way to reach the known state where it applies:
  ``min_a D[k, k_a] + c_a`` over informative ``a``;
* *clairvoyant*, in the strict semantics (confidence 1, a monotone goal):
  if the true world is ``w``, the plan must separate ``w`` from every world
  ``w'`` of the support that cannot share a leaf with it (no goal witness in
  common), so it pays at least ``max_{w'} min_{a separates w, w'} D[k, k_a] + c_a``;
  the bound is the expectation of that over ``w``;
* *search theory*, for the detector structure (every look isolates single
  worlds, deterministically): a weighted sum of completion times on one
  machine, relaxed two ways and each relaxation solved exactly: Smith's rule
  with the way into a place shared by its detections, and Sidney's rule for
  chains with the whole way into a place carried by its first detection (see
  :func:`sidney`; 4-12x fewer nodes on the 4-5-candidate mark problems);
* *two worlds*, with a failure cost (noisy sensors): the plan's objective is
  linear in the worlds' weights, so splitting the belief into pieces on
  conflicting pairs of worlds and summing each pair's exact optimum (value
  iteration on a grid, read by interpolation below the concave value) is a
  lower bound that sees the repeated looks noisy sensors need
  (:class:`planning.noisy_bound.PairBound`, whose module text argues it).

``D`` is the all-pairs cheapest-cost matrix of the known-state graph, built
from every ground action's effect on the known state, ignoring belief
preconditions (a relaxation, so distances are lower bounds).

Hidden effects. All three bounds were first argued for static hidden state;
on a problem whose actions change hidden fluents
(:attr:`planning.grounding.CompiledProblem.has_hidden_effects`) the first two
still hold once every action with hidden effects is counted as one that
"tells every pair of worlds apart", and the third is not used:

* with the goal independent of known fluents, a belief changes only through
  an observation that tells worlds of its support apart or through a
  transition, so the first such action on any path costs at least
  ``min_a D[k, k_a] + c_a`` over informative sensing actions *and* all
  actions with hidden effects (always counted informative, also on a single
  world);
* on the path that the true world ``w`` follows, until the first action with
  hidden effects the belief evolves as in a static problem, so a world ``w'``
  that no action on the way separates from ``w`` stays in the support and a
  goal leaf is impossible while they conflict: the path pays a separating
  action *or* an action with hidden effects, whichever comes first, and that
  is what the clairvoyant bound charges when hidden-effect actions separate
  every pair;
* Smith's and Sidney's rules schedule the detections of a fixed true world,
  which effects move: for problems with hidden effects the detector structure
  is switched off (the other two bounds remain), for static problems nothing
  changes.
"""

from __future__ import annotations

import itertools

import numpy as np

from belief.worlds import FloatArray, Semantics
from planning.budgets import NEVER, Deadline
from planning.conditions import monotone
from planning.grounding import CompiledProblem
from planning.noisy_bound import PairBound

__all__ = ["Bounds", "reachable_known", "sidney"]

_INF = float("inf")
MAX_KNOWN_STATES = 2000


def sidney(jobs: list[tuple[int, float, float]], into: list[float], p_rest: float) -> float:
    """The setup-at-the-head relaxation, solved exactly (Sidney's rule for chains).

    ``jobs`` are (place or -1, weight, processing time), grouped by place and
    in Smith order within a place; ``into[f]`` is the way into place ``f``;
    ``p_rest`` the weight of the worlds that are never detected (they wait for
    every job).

    The shared-travel bound of :meth:`Bounds._smith` spreads the way into a
    place over the detections it offers; in a real plan the whole way is paid
    before the *first* look there. Relax instead to: each job (a world to
    detect, its look cost shared by the worlds that look detects) belongs to
    the place of its looks (a job detectable from several places belongs to
    none), and a place's first job carries the way into it, the others
    nothing. Every plan's completion times are at least those of this
    relaxation in the same order, because the ways into distinct places are
    distinct stretches of the route. Some optimal order of the relaxation
    takes each place's jobs in Smith order (an exchange argument; moving the
    setup with the first job only helps), so each place is a chain whose head
    carries the setup, and one machine with chains and weighted completion
    times is solved exactly by Sidney decomposition: cut every chain into
    blocks at its prefix of largest weight/time ratio, then order all the
    blocks by ratio. No library solves this: it is a few lines.
    """
    # Blocks as (ratio, weight, time, the block's own weighted completion from its start),
    # each chain cut by the usual merge: a job whose block has a larger ratio than the block
    # before it in the chain joins that block (the same blocks as "the prefix of largest
    # ratio, repeatedly", in one pass)
    blocks: list[tuple[float, int, float, float, float]] = []
    start = 0  # where the current chain's blocks begin
    for at, (f, wj, tj) in enumerate(jobs):
        if f < 0:  # detectable from several places: no setup, each job on its own
            start = len(blocks)
        elif at == 0 or jobs[at - 1][0] != f:  # a chain's head carries the way in
            start = len(blocks)
            tj += into[f]
        cw, ct, inner = wj, tj, wj * tj
        while len(blocks) > start:
            pr, _, pw, pt, pin = blocks[-1]
            if not (cw / ct if ct > 0 else _INF) > pr:
                break
            blocks.pop()
            cw, ct, inner = pw + cw, pt + ct, pin + inner + cw * pt
        blocks.append((cw / ct if ct > 0 else _INF, at, cw, ct, inner))
    blocks.sort(key=lambda b: -b[0])  # stable: equal ratios keep the chains' order
    now = value = 0.0
    for _, _, cw, ct, inner in blocks:
        value += cw * now + inner
        now += ct
    return value + p_rest * now


def reachable_known(c: CompiledProblem, deadline: Deadline = NEVER) -> tuple[list[int], bool]:
    """The known states reachable from the initial one (breadth first), and whether all are.

    At most :data:`MAX_KNOWN_STATES` are explored (one checked step each); ``False``
    when more remain. Every action counts, decisions included, whatever the belief.
    """
    order = [c.initial_known]
    seen = {c.initial_known}
    i = 0
    while i < len(order) and len(order) <= MAX_KNOWN_STATES:
        deadline.check()
        k = order[i]
        i += 1
        for ga in (*c.known(k).actions, *c.known(k).decisions):
            for nk in ga.next_known:
                if nk not in seen:
                    seen.add(nk)
                    order.append(nk)
    return order[:i], i >= len(order)


class Bounds:
    """Lower bounds for one compiled problem (built once, cached per known state).

    ``deadline`` (:class:`planning.budgets.Deadline`) is checked in every loop
    that grows with the problem (the known-state graph, the conflict and
    pair-cost tables): past it, :class:`planning.budgets.Stopped` is raised and
    nothing half-built is kept.
    """

    def __init__(
        self,
        compiled: CompiledProblem,
        clairvoyant: bool = True,
        deadline: Deadline | None = None,
        failure_cost: float | None = None,
    ) -> None:
        self.deadline = NEVER if deadline is None else deadline
        self.c = compiled
        self.enabled = not compiled.goal_uses_known
        self._explore()
        ks0 = compiled.known(compiled.initial_known)
        self.strict = (
            clairvoyant
            and self.enabled
            and compiled.confidence >= 1.0 - 1e-9
            and monotone(ks0.goal)
        )
        self._setup_detectors()
        self._tables()
        self._pc: dict[int, np.ndarray] = {}
        self._cc: dict[int, np.ndarray] = {}
        self._conflict: np.ndarray | None = None
        self._conflict_bits: list[int] | None = None
        self.cache: dict[tuple[int, bytes], float] = {}
        # with a failure cost: the two-world bound for noisy beliefs (planning.noisy_bound)
        self.noisy: PairBound | None = None
        if failure_cost is not None and self.enabled and self.complete:
            built = PairBound(compiled, failure_cost, self.reachable, self.deadline)
            self.noisy = built if built.pairs else None

    # --------------------------------------------------------- known-state graph
    def _explore(self) -> None:
        c = self.c
        explored, self.complete = reachable_known(c, self.deadline)
        self.reachable = explored
        edges = [
            (k, nk, ga.cost)
            for k in explored
            for ga in (*c.known(k).actions, *c.known(k).decisions)
            for nk in ga.next_known
            if nk != k
        ]
        n = c.n_known
        d = np.full((n, n), _INF)
        np.fill_diagonal(d, 0.0)
        for a, b, w in edges:
            d[a, b] = min(d[a, b], w)
        for m in range(n):  # Floyd-Warshall, vectorized per pivot
            self.deadline.check()
            d = np.minimum(d, d[:, m : m + 1] + d[m : m + 1, :])
        self.dist = d
        # Actions with hidden effects join the sensing actions as if they told every pair of
        # worlds apart (classes 0..n-1): see the module docstring for why the bounds then hold.
        sense = [
            ga
            for k in explored
            for ga in c.known(k).actions
            if ga.sensing or ga.transitions is not None
        ]
        self._sense = sense
        self.sense_effect = np.array([ga.transitions is not None for ga in sense], dtype=bool)
        self.effects = bool(self.sense_effect.any())
        self.sense_known = np.array([ga.known for ga in sense], dtype=np.int64)
        self.sense_cost = np.array([ga.cost for ga in sense], dtype=np.float64)
        every = np.arange(c.n_worlds, dtype=np.int64)
        self.sense_class = (
            np.array(
                [every if ga.transitions is not None else ga.classes for ga in sense],
                dtype=np.int64,
            )
            if sense
            else np.zeros((0, c.n_worlds), dtype=np.int64)
        )

    def _setup_detectors(self) -> None:
        """Check the *detector* structure and precompute the search-theory bound's data.

        Detector structure: every sensing action splits the worlds into
        singletons and at most one other class, deterministically, and the
        goal holds in every single world. Then every plan is a path of
        detections with isolated worlds hanging off it, and the expected cost
        is a weighted sum of completion times: Smith's rule on relaxed
        processing times (action cost shared by the worlds it detects,
        travel into a place shared by the detections made there) bounds it.
        """
        c = self.c
        self.detector = False
        if not self.strict or self.sense_class.shape[0] == 0 or self.effects:
            return  # with hidden effects the true world moves: no fixed detections to schedule
        n = c.n_worlds
        det = np.zeros((self.sense_class.shape[0], n), dtype=bool)
        for i, cls in enumerate(self.sense_class):
            counts = np.bincount(cls)
            if int((counts > 1).sum()) > 1:
                return
            det[i] = counts[cls] == 1
        for ga in self._sense:
            if not ga.outcomes.deterministic():
                return
        goal = c.known(c.initial_known).goal
        for w in range(n):
            e = np.zeros(n)
            e[w] = 1.0
            if not goal.holds(e):
                return
        self.det = det
        self.places, self.place_of = np.unique(self.sense_known, return_inverse=True)
        self.place_of = self.place_of.reshape(-1)
        pd = self.dist[np.ix_(self.places, self.places)].copy()
        np.fill_diagonal(pd, _INF)
        self.place_dist = pd
        self.detector = self.complete

    def _smith(self, k: int, s: int, sidx: list[int], p: list[float]) -> float:
        """Smith's rule with shared travel, and :func:`sidney`; 0 or inf when they say so.

        ``s`` is the support as a bitset (bit ``i``: world ``i``), ``sidx`` its
        worlds in increasing order, ``p`` their normalized weights.
        """
        size = len(sidx)
        ms = [(bits & s).bit_count() for bits in self._det_bits]  # detections in the support
        if size - 1 in ms:
            # an action detects all worlds but one: that one is detected too, and so is
            # every world of the support: nothing must be paid for
            return 0.0
        undetectable = s & ~self._det_any
        if not undetectable:
            return 0.0
        conflict = self._conflict_masks()
        x = undetectable
        while x:
            low = x & -x
            if conflict[low.bit_length() - 1] & undetectable:
                return _INF
            x ^= low
        jobs = [j for j, i in enumerate(sidx) if conflict[i] & undetectable]  # must be detected
        if not jobs:
            return 0.0
        # Relaxed processing time of each detection: the action's cost shared by the
        # worlds it detects here, plus the cheapest way into its place (from another
        # place where something can be detected, or from here) shared by the
        # detections that place offers. D is a shortest-path closure, so detours
        # through other places never cost less.
        per_place = [sum(ms[lo:hi]) for lo, hi in self._place_span]
        from_here, here = self._from_here(k)
        into: list[float] = []
        for q, ranked in enumerate(self._into_rank):
            v = _INF
            for dv, r in ranked:  # ascending: the first active place is the cheapest way in
                if per_place[r]:
                    v = dv
                    break
            v = min(v, from_here[q])
            into.append(0.0 if q == here or v == _INF else v)
        tau = [v / (n or 1) for v, n in zip(into, per_place, strict=True)]  # n: a count
        cost, place_of, det_acts = self._cost, self._place_of, self._det_acts
        unit: list[float] = []  # Smith's processing time of each job
        t: list[float] = []  # its look cost alone (the chains' processing time)
        for j in jobs:
            u = v = _INF
            for a in det_acts[sidx[j]]:  # every one detects a world of the support: m >= 1
                look = cost[a] / ms[a]
                share = look + tau[place_of[a]]
                if share < u:
                    u = share
                if look < v:
                    v = look
            if u == _INF:
                return _INF
            unit.append(u)
            t.append(v)
        pj = [p[j] for j in jobs]
        keys = [-w / (u if u > 1e-12 else 1e-12) for w, u in zip(pj, unit, strict=True)]
        now = shared = 0.0
        for e in sorted(range(len(jobs)), key=keys.__getitem__):  # stable: ties in world order
            now += unit[e]
            shared += pj[e] * now
        if self.c.semantics is Semantics.POSSIBILISTIC:
            return now
        p_rest = 0.0
        x = undetectable
        while x:
            low = x & -x
            p_rest += p[sidx.index(low.bit_length() - 1)]
            x ^= low
        shared += p_rest * now
        fam = [self._det_fam[sidx[j]] for j in jobs]
        keys2 = [(f, -w / (v if v > 1e-12 else 1e-12)) for f, w, v in zip(fam, pj, t, strict=True)]
        order = sorted(range(len(jobs)), key=keys2.__getitem__)  # by place, then Smith order
        chained = sidney([(fam[e], pj[e], t[e]) for e in order], into, p_rest)
        return max(shared, chained)

    def distance(self, a: int, b: int) -> float:
        """Cheapest cost from known state ``a`` to ``b`` (0 when unknown: still a lower bound)."""
        if not self.complete or a >= self.dist.shape[0] or b >= self.dist.shape[1]:
            return 0.0
        return float(self.dist[a, b])

    def _costs(self, k: int) -> FloatArray:
        if not self.complete or k >= self.dist.shape[0]:
            out: FloatArray = self.sense_cost.copy()
            return out
        res: FloatArray = self.dist[k, self.sense_known] + self.sense_cost
        return res

    # ------------------------------------------------------------------- bounds
    def conflict(self) -> np.ndarray:
        """``conflict[w, v]``: the goal cannot hold in a belief containing both worlds."""
        if self._conflict is None:
            n = self.c.n_worlds
            goal = self.c.known(self.c.initial_known).goal
            out = np.zeros((n, n), dtype=bool)
            for a in range(n):
                self.deadline.check()
                for b in range(a + 1, n):
                    w = np.zeros(n)
                    w[a] = w[b] = 0.5
                    out[a, b] = out[b, a] = not goal.holds(w)
            self._conflict = out
        return self._conflict

    def _conflict_masks(self) -> list[int]:
        """:meth:`conflict` as bitsets: bit ``j`` of entry ``i`` when ``i``, ``j`` conflict."""
        if self._conflict_bits is None:
            self._conflict_bits = [
                sum(1 << j for j in np.flatnonzero(row).tolist()) for row in self.conflict()
            ]
        return self._conflict_bits

    def _pair_costs(self, k: int) -> np.ndarray:
        pc = self._pc.get(k)
        if pc is None:
            n = self.c.n_worlds
            pc = np.full((n, n), _INF)
            costs = self._costs(k)
            for a in np.argsort(costs, kind="stable"):
                self.deadline.check()
                cls = self.sense_class[a]
                sep = cls[:, None] != cls[None, :]
                np.minimum(pc, np.where(sep, costs[a], _INF), out=pc)
            self._pc[k] = pc
        return pc

    def _conflict_costs(self, k: int) -> np.ndarray:
        """``pair_costs`` where the two worlds conflict, else 0 (cached per known state)."""
        cc = self._cc.get(k)
        if cc is None:
            cc = np.where(self.conflict(), self._pair_costs(k), 0.0)
            self._cc[k] = cc
        return cc

    def lower(self, k: int, w: FloatArray, key: bytes) -> float:
        """A lower bound on the cost to reach the goal from belief ``(k, w)`` (goal not holding)."""
        ck = (k, key)
        v = self.cache.get(ck)
        if v is not None:
            return v
        v = self._lower(k, w)
        self.cache[ck] = v
        return v

    def _lower(self, k: int, w: FloatArray) -> float:
        if not self.enabled:
            return 0.0
        if not self._other:
            return _INF
        wl = w.tolist()
        sidx = [i for i, x in enumerate(wl) if x > 1e-12]
        if not sidx:
            raise ValueError(f"belief at known state {k} has no world of weight > 1e-12")
        s = 0
        for i in sidx:
            s |= 1 << i
        first = sidx[0]
        h1 = _INF  # the cheapest informative action, in this known state's cost order
        for cost, a in self._by_cost(k):
            if s & self._other[a][first]:
                h1 = cost
                break
        else:
            return _INF
        if self.noisy is not None:
            h1 = max(h1, self.noisy.value(k, w))
        if not self.strict:
            return h1
        tot = 0.0
        for i in sidx:
            tot += wl[i]
        p = [wl[i] / tot for i in sidx]
        h3 = 0.0
        if self.detector:
            h3 = self._smith(k, s, sidx, p)
            if h3 == _INF:
                return _INF
        ranked = self._ranked(k)
        h2 = 0.0
        possibilistic = self.c.semantics is Semantics.POSSIBILISTIC
        for j, i in enumerate(sidx):
            per = 0.0  # the dearest separation from a conflicting world of the support
            for v, bits in ranked[i]:
                if s & bits:
                    per = v
                    break
            if per == _INF:
                return _INF
            if possibilistic:  # worst case: the worst world
                h2 = max(h2, per)
            else:
                h2 += p[j] * per
        # neither bound dominates: Smith's shares travel among a place's detections,
        # the clairvoyant one pays each world's full way to its separation
        return max(h1, h2, h3)

    # ------------------------------------------------- tables for one belief's value
    def _tables(self) -> None:
        """Python ints and lists for :meth:`_lower`, built once from the numpy tables.

        The per-belief arrays hold 5-21 numbers, where each numpy call costs
        more than its work: bitsets (``int``, bit ``i`` for world ``i``) and
        lists make one belief's bound 10-20x cheaper with the same values
        (``experiments/bench_bound.py`` measures it against the numpy
        evaluation kept in :mod:`planning._bounds_numpy`).
        """
        n = self.c.n_worlds
        # _other[a][i]: the worlds that action a tells apart from world i (all, as -1, for
        # an action with hidden effects, which counts as informative even on one world)
        self._other: list[list[int]] = []
        full = (1 << n) - 1
        for cls, effect in zip(self.sense_class.tolist(), self.sense_effect.tolist(), strict=True):
            if effect:
                self._other.append([-1] * n)
                continue
            same: dict[int, int] = {}
            for i, ci in enumerate(cls):
                same[ci] = same.get(ci, 0) | 1 << i
            self._other.append([full & ~same[ci] for ci in cls])
        self._costs_by_k: dict[int, list[tuple[float, int]]] = {}
        self._ranked_by_k: dict[int, list[list[tuple[float, int]]]] = {}
        if not self.detector:
            return
        # the actions in the order of their places, so that a place's actions are a slice
        by_place = np.argsort(self.place_of, kind="stable")
        det = self.det[by_place]
        self._det_bits = [sum(1 << i for i in np.flatnonzero(row).tolist()) for row in det]
        self._det_any = sum(1 << i for i in np.flatnonzero(det.any(axis=0)).tolist())
        self._cost: list[float] = self.sense_cost[by_place].tolist()
        self._place_of: list[int] = self.place_of[by_place].tolist()
        bounds = np.searchsorted(self.place_of[by_place], np.arange(len(self.places) + 1))
        self._place_span = list(itertools.pairwise(bounds.tolist()))
        # per world: the actions that detect it, and the place of them all (-1: several)
        self._det_acts = [np.flatnonzero(col).tolist() for col in det.T]
        places = [sorted({self._place_of[a] for a in acts}) for acts in self._det_acts]
        self._det_fam = [q[0] if len(q) == 1 else -1 for q in places]
        self._n_places = int(self.places.shape[0])
        # per place q, the other places ranked by the cheapest way from them into q
        pd = self.place_dist.tolist()
        self._into_rank = [
            sorted((pd[r][q], r) for r in range(self._n_places) if pd[r][q] < _INF)
            for q in range(self._n_places)
        ]
        self._here: dict[int, tuple[list[float], int]] = {}

    def _by_cost(self, k: int) -> list[tuple[float, int]]:
        """The sensing actions as (cost from known state ``k``, index), cheapest first."""
        out = self._costs_by_k.get(k)
        if out is None:
            costs = self._costs(k).tolist()
            out = sorted((v, a) for a, v in enumerate(costs))
            self._costs_by_k[k] = out
        return out

    def _ranked(self, k: int) -> list[list[tuple[float, int]]]:
        """The clairvoyant bound's table: per world, whom it conflicts with, dearest first.

        Entry ``i`` lists (a cost of telling ``i`` from ``j`` in known state
        ``k``, the bitset of the worlds ``j`` that conflict with ``i`` at that
        cost), one item per distinct cost, dearest first: so the support's
        dearest is found in a few steps.
        """
        out = self._ranked_by_k.get(k)
        if out is None:
            out = []
            for row in self._conflict_costs(k).tolist():  # its building checks the deadline
                levels: dict[float, int] = {}
                for j, v in enumerate(row):
                    if v > 0.0:
                        levels[v] = levels.get(v, 0) | 1 << j
                out.append(sorted(levels.items(), reverse=True))
            self._ranked_by_k[k] = out
        return out

    def _from_here(self, k: int) -> tuple[list[float], int]:
        """The cheapest way from known state ``k`` into each place, and ``k``'s place (or -1)."""
        out = self._here.get(k)
        if out is None:
            known = k < self.dist.shape[0]
            fh = self.dist[k, self.places].tolist() if known else [0.0] * self._n_places
            at = np.flatnonzero(self.places == k).tolist()
            out = (fh, at[0] if at else -1)
            self._here[k] = out
        return out
