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
  :meth:`Bounds._chains`; 4-12x fewer nodes on the 4-5-candidate mark problems).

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

import numpy as np

from belief.worlds import FloatArray, Semantics
from planning.budgets import NEVER, Deadline
from planning.conditions import monotone
from planning.grounding import CompiledProblem

__all__ = ["Bounds"]

_INF = float("inf")
MAX_KNOWN_STATES = 2000


class Bounds:
    """Lower bounds for one compiled problem (built once, cached per known state).

    ``deadline`` (:class:`planning.budgets.Deadline`) is checked in every loop
    that grows with the problem (the known-state graph, the conflict and
    pair-cost tables): past it, :class:`planning.budgets.Stopped` is raised and
    nothing half-built is kept.
    """

    def __init__(
        self, compiled: CompiledProblem, clairvoyant: bool = True, deadline: Deadline | None = None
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
        self._pc: dict[int, np.ndarray] = {}
        self._cc: dict[int, np.ndarray] = {}
        self._conflict: np.ndarray | None = None
        self.cache: dict[tuple[int, bytes], float] = {}

    # --------------------------------------------------------- known-state graph
    def _explore(self) -> None:
        c = self.c
        order = [c.initial_known]
        seen = {c.initial_known}
        i = 0
        edges: list[tuple[int, int, float]] = []
        while i < len(order) and len(order) <= MAX_KNOWN_STATES:
            self.deadline.check()
            k = order[i]
            i += 1
            for ga in (*c.known(k).actions, *c.known(k).decisions):
                for nk in ga.next_known:
                    if nk != k:
                        edges.append((k, nk, ga.cost))
                    if nk not in seen:
                        seen.add(nk)
                        order.append(nk)
        self.complete = i >= len(order)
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
            for k in order[:i]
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
        m = det.sum(axis=1).astype(np.float64)
        n_known = self.dist.shape[0]
        per_place = np.zeros(n_known)
        np.add.at(per_place, self.sense_known, m)
        d = self.dist.copy()
        np.fill_diagonal(d, _INF)
        tau = d.min(axis=0)
        tau[~np.isfinite(tau)] = 0.0
        self.det = det
        self.det_f = det.astype(np.float64)
        self.places, self.place_of = np.unique(self.sense_known, return_inverse=True)
        self.place_of = self.place_of.reshape(-1)
        pd = self.dist[np.ix_(self.places, self.places)].copy()
        np.fill_diagonal(pd, _INF)
        self.place_dist = pd
        self.det_cost = self.sense_cost / np.maximum(m, 1.0)
        self.det_travel = np.where(
            per_place[self.sense_known] > 0,
            tau[self.sense_known] / np.maximum(per_place[self.sense_known], 1.0),
            0.0,
        )
        self.detector = self.complete

    def _smith(self, k: int, w: FloatArray, supp: np.ndarray) -> float:
        det = self.det[:, supp]
        m = det.sum(axis=1)
        single = (supp.size - m) == 1
        if single.any():  # the other class is a single world too: it is detected as well
            det = det | (~det & single[:, None])
            m = det.sum(axis=1)
        detected = det.any(axis=0)
        if detected.all():
            return 0.0
        undetectable = supp[~detected]
        conflict = self.conflict()
        if undetectable.size > 1 and conflict[np.ix_(undetectable, undetectable)].any():
            return _INF
        must = np.asarray(conflict[:, undetectable].any(axis=1))[supp]
        if not must.any():
            return 0.0
        # Relaxed processing time of each detection: the action's cost shared by the
        # worlds it detects here, plus the cheapest way into its place (from another
        # place where something can be detected, or from here) shared by the
        # detections that place offers. D is a shortest-path closure, so detours
        # through other places never cost less.
        used = m > 0
        mf = m.astype(np.float64)
        n_places = self.places.shape[0]
        per_place = np.bincount(self.place_of, weights=mf, minlength=n_places)
        active = per_place > 0
        into = np.where(active[:, None], self.place_dist, _INF).min(axis=0)
        here = self.places == k
        from_here = self.dist[k, self.places] if k < self.dist.shape[0] else np.zeros(n_places)
        into = np.minimum(into, from_here)
        into[here] = 0.0
        into[~np.isfinite(into)] = 0.0
        tau = into / np.maximum(per_place, 1.0)
        share = np.where(used, self.sense_cost / np.maximum(mf, 1.0) + tau[self.place_of], _INF)
        unit = np.where(det, share[:, None], _INF).min(axis=0)
        idx = np.flatnonzero(must)
        cost = unit[idx]
        if cost.max() == _INF:
            return _INF
        p = w[supp] / w[supp].sum()
        pj = p[idx]
        order = np.argsort(-pj / np.maximum(cost, 1e-12), kind="stable")  # ties: world order
        done = np.cumsum(cost[order])
        p_rest = float(p[~detected].sum())
        if self.c.semantics is Semantics.POSSIBILISTIC:
            return float(done[-1])
        shared = float(np.dot(pj[order], done)) + p_rest * float(done[-1])
        look = np.where(used, self.sense_cost / np.maximum(mf, 1.0), _INF)
        return max(shared, self._chains(det[:, idx], look, into, pj, p_rest))

    def _chains(
        self, det: np.ndarray, look: FloatArray, into: FloatArray, pj: FloatArray, p_rest: float
    ) -> float:
        """The setup-at-the-head relaxation, solved exactly (Sidney's rule for chains).

        The shared-travel bound above spreads the way into a place over the
        detections it offers; in a real plan the whole way is paid before the
        *first* look there. Relax instead to: each job (a world to detect, its
        look cost shared by the worlds that look detects) belongs to the place
        of its looks (a job detectable from several places belongs to none),
        and a place's first job carries the way into it, the others nothing.
        Every plan's completion times are at least those of this relaxation in
        the same order, because the ways into distinct places are distinct
        stretches of the route. Some optimal order of the relaxation takes each
        place's jobs in Smith order (an exchange argument; moving the setup
        with the first job only helps), so each place is a chain whose head
        carries the setup, and one machine with chains and weighted completion
        times is solved exactly by Sidney decomposition: cut every chain into
        blocks at its prefix of largest weight/time ratio, then order all the
        blocks by ratio. No library solves this: it is a few lines.
        """
        t = np.where(det, look[:, None], _INF).min(axis=0)  # per must job
        pl = self.place_of[:, None]
        lo = np.where(det, pl, len(self.places)).min(axis=0)
        hi = np.where(det, pl, -1).max(axis=0)
        fam = np.where(lo == hi, lo, -1)
        order = np.lexsort((-pj / np.maximum(t, 1e-12), fam))  # by place, then Smith order
        blocks: list[tuple[float, list[tuple[float, float]]]] = []  # (ratio, jobs)
        jobs = list(zip(fam[order].tolist(), pj[order].tolist(), t[order].tolist(), strict=True))
        at = 0
        while at < len(jobs):
            f = jobs[at][0]
            stop = at + 1
            while stop < len(jobs) and jobs[stop][0] == f:
                stop += 1
            if f < 0:  # detectable from several places: no setup, each job on its own
                blocks += [(wj / tj if tj > 0 else _INF, [(wj, tj)]) for _, wj, tj in jobs[at:stop]]
            else:
                chain = [(wj, tj) for _, wj, tj in jobs[at:stop]]
                chain[0] = (chain[0][0], chain[0][1] + float(into[f]))
                i = 0
                while i < len(chain):  # the prefix of largest ratio is the next block
                    cw = ct = 0.0
                    best, end = -1.0, i
                    for e in range(i, len(chain)):
                        cw += chain[e][0]
                        ct += chain[e][1]
                        r = cw / ct if ct > 0 else _INF
                        if r > best:
                            best, end = r, e
                    blocks.append((best, chain[i : end + 1]))
                    i = end + 1
            at = stop
        blocks.sort(key=lambda b: -b[0])
        now = value = 0.0
        for _, chunk in blocks:
            for wj, tj in chunk:
                now += tj
                value += wj * now
        return value + p_rest * now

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
        supp = np.flatnonzero(w > 1e-12)
        if self.sense_class.shape[0] == 0:
            return _INF
        cls = self.sense_class[:, supp]
        # an action with hidden effects may change even a single world's belief
        informative = (cls.max(axis=1) != cls.min(axis=1)) | self.sense_effect
        if not informative.any():
            return _INF
        h1 = float(self._costs(k)[informative].min())
        if not self.strict:
            return h1
        h3 = 0.0
        if self.detector:
            h3 = self._smith(k, w, supp)
            if h3 == _INF:
                return _INF
        per = self._conflict_costs(k)[np.ix_(supp, supp)].max(axis=1)
        if per.max() == _INF:
            return _INF
        if self.c.semantics is Semantics.POSSIBILISTIC:  # worst case: the worst world
            h2 = float(per.max())
        else:
            h2 = float(np.dot(w[supp] / w[supp].sum(), per))
        # neither bound dominates: Smith's shares travel among a place's detections,
        # the clairvoyant one pays each world's full way to its separation
        return max(h1, h2, h3)
