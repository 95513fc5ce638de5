"""An admissible bound for noisy beliefs with a failure cost: two-world problems solved exactly.

With noisy sensors and a failure cost ``L`` (:mod:`planning.search`, "Failure
cost") a branch ends by deciding, paying ``L`` times the probability that the
conclusion is wrong, or by giving up for ``L``. The one-look bound of
:mod:`planning.heuristics` sees none of the repeated looks that a noisy
camera needs before a decision is cheap; this bound does. Measured on five
noisy F5/F3 instances (1 x 3, 1 x 4, 2 x 3 camera, 3 odors): the root bound
goes from 11-33% of the optimum to 22-49%, and the search expands 33-53%
fewer beliefs, same optima. The planner builds it whenever it has a failure
cost (:class:`planning.search.Planner`'s ``noisy_bound``).

The argument, in three steps.

1. *A pair of conflicting worlds.* Worlds ``i`` and ``j`` *conflict* when no
   goal content can hold both: a goal leaf's content (``goal.content``,
   whose complement the failure cost charges) is a subset of one of the
   masks of the goal's ``nec``/``poss`` tests or empty, so ``i`` and ``j``
   conflict when no such mask of any reachable known state's goal contains
   both (when some goal's content can be ``None``, "no world is wrong",
   nothing conflicts and the bound is off). Fix any plan ``pi`` from belief
   ``(k, w)``. Its objective is linear in the (unnormalized) weights:
   ``J(pi, w) = sum_v w_v J_v(pi)``, with ``J_v`` the expected cost plus
   failure cost when ``v`` is the true world. For weights ``x`` on ``i`` and
   ``j`` only, ``pi`` is a plan of the *two-world problem*: the same known
   states, every action of each (belief preconditions dropped: more plans),
   each leaf paying ``L`` times the smaller of its two weights (a leaf is
   wrong for ``i`` or for ``j``, a give-up for both; decision costs are
   dropped, they are >= 0). So ``J(pi, x) >= V2_ij(k, x)``, the optimum of
   that problem, and so does the optimum of the full problem from ``x``.
2. *Superadditivity.* If ``w >= sum_B x^B`` (weight by weight) with each
   ``x^B`` on one conflicting pair, ``J(pi, w) >= sum_B J(pi, x^B) >= sum_B
   V2_B(k, x^B)`` for every plan, so for the optimal one: the sum is a lower
   bound on the belief's value. The pieces used here spread each world's
   weight over its conflicting partners in proportion to theirs,
   ``x^{ij}_i = p_i p_j / C_i`` with ``C_i`` the weight of ``i``'s partners
   (any choice is admissible; spreading is what concavity rewards: at the
   uniform 1 x 3 mark search it gives 4.49 against 2.25 for a matching).
3. *The two-world value on a grid.* ``V2_ij(k, .)`` is homogeneous, so it is
   a function of ``q = x_i / (x_i + x_j)`` times ``x_i + x_j``, and
   concave in ``q`` (the least of the plans' affine functions of ``q``).
   Value iteration from ``f_0 = 0`` on grid points of ``q``, reading between
   grid points by linear interpolation, ``f_{n+1}(k, q) = min(L min(q, 1 -
   q), min_a c_a + sum_o P(o | q) f_n(k_o, q_o))``, stays below ``V2``: by
   induction, ``f_n <= V2`` on the grid, so its interpolation is below the
   interpolation of ``V2``, which is below ``V2`` (concave: above its
   chords), and the Bellman step is monotone and ``V2`` is at least its
   own Bellman step (a plan stops or takes a first action). So every iterate,
   read by interpolation anywhere, is a lower bound; iteration stops when no
   grid value moves by more than 1e-9. It holds for every depth, so the depth
   cut's beliefs (``Planner._frontier_bound``) may be valued at it too.

Not used with hidden effects (the true world moves; step 1 assumes it
stays), without a failure cost, or when the tables would exceed
:data:`MAX_TABLE`. The grid is dense in log-odds (from -16 to 16) because the
small errors near ``q = 0`` and ``q = 1`` are where a noisy plan decides.
"""

from __future__ import annotations

import numpy as np

from belief.worlds import FloatArray
from planning.budgets import Deadline
from planning.conditions import (
    AndTest,
    AnyNecTest,
    BeliefTest,
    ConstTest,
    NecTest,
    NotTest,
    OrTest,
    PossTest,
)
from planning.grounding import CompiledProblem

__all__ = ["GRID", "MAX_TABLE", "PairBound", "content_masks"]

GRID = 129
"""Grid points of ``q`` per pair and known state (both ends included)."""

MAX_TABLE = 4_000_000
"""Most numbers (known states x pairs x grid points) the tables may hold; beyond, no bound."""

MAX_SWEEPS = 2000
"""Most value-iteration sweeps (every sweep's table is a valid bound; this caps the build)."""


def content_masks(t: BeliefTest, out: list[np.ndarray]) -> bool:
    """Append the world masks a goal leaf's content can lie in; False when it can be ``None``.

    ``None`` (no world wrong) comes from a constant or negated test, an ``and``
    of only such tests, or an ``or`` with such an item.
    """
    if isinstance(t, NecTest | PossTest):
        out.append(t.mask)
        return True
    if isinstance(t, AnyNecTest):
        out.extend(t.masks)
        return True
    if isinstance(t, AndTest):
        results = [content_masks(x, out) for x in t.items]
        return any(results)
    if isinstance(t, OrTest):
        results = [content_masks(x, out) for x in t.items]
        return all(results)
    assert isinstance(t, ConstTest | NotTest)
    return False


def _grid() -> FloatArray:
    inner = 1.0 / (1.0 + np.exp(-np.linspace(-16.0, 16.0, GRID - 2)))
    out: FloatArray = np.concatenate([[0.0], inner, [1.0]])
    return out


class PairBound:
    """The two-world bound for one compiled problem (see the module text).

    ``pairs`` is 0 when the bound does not apply (then :meth:`value` is 0).
    ``reachable`` are the known states the tables cover (the bounds' walk);
    ``deadline`` is checked once per known state and sweep.
    """

    def __init__(
        self,
        c: CompiledProblem,
        failure_cost: float,
        reachable: list[int],
        deadline: Deadline,
    ) -> None:
        self.pairs = 0
        self.sweeps = 0
        n = c.n_worlds
        if c.has_hidden_effects or n < 2:
            return
        masks: list[np.ndarray] = []
        for k in reachable:
            if not content_masks(c.known(k).goal, masks):
                return
        if not masks:
            return
        m = np.array(masks, dtype=bool)
        together = np.einsum("ai,aj->ij", m.astype(np.int64), m.astype(np.int64)) > 0
        conflict = ~together
        np.fill_diagonal(conflict, False)
        self._i, self._j = (x.astype(np.intp) for x in np.nonzero(np.triu(conflict, 1)))
        npairs = int(self._i.shape[0])
        if npairs == 0 or c.n_known * npairs * GRID > MAX_TABLE:
            return
        self._adj = conflict.astype(np.float64)
        self._q = _grid()
        self._row = (np.arange(npairs) * GRID)[:, None]  # offsets of each pair's row, flattened
        self._table = self._solve(c, failure_cost, reachable, deadline, npairs)
        self.pairs = npairs

    def _solve(
        self,
        c: CompiledProblem,
        lam: float,
        reachable: list[int],
        deadline: Deadline,
        npairs: int,
    ) -> FloatArray:
        """Value iteration of every pair's problem at once (arrays: pairs x grid points)."""
        q = self._q[None, :]
        i, j = self._i, self._j
        stop = lam * np.minimum(q, 1.0 - q) * np.ones((npairs, 1))
        # per known state, per action: its cost and per outcome (next known state, P(o|i),
        # P(o|j)); outcomes that tell no pair apart keep q, the same for all pairs
        acts = []
        for k in reachable:
            row = []
            for ga in c.known(k).actions:
                outs = [
                    (nk, ga.prob_table[o, i][:, None], ga.prob_table[o, j][:, None])
                    for o, nk in enumerate(ga.next_known)
                ]
                row.append((ga.cost, outs))
            acts.append((k, row))
        f = np.zeros((c.n_known, npairs, GRID))
        for sweep in range(MAX_SWEEPS):
            new = np.zeros_like(f)
            for k, row in acts:
                deadline.check()
                best = stop.copy()
                for cost, outs in row:
                    total = np.full((npairs, GRID), cost)
                    for nk, pi, pj in outs:
                        po = q * pi + (1.0 - q) * pj
                        safe = np.where(po > 0.0, po, 1.0)
                        qo = np.where(po > 0.0, q * pi / safe, q)
                        total += po * self._read(f[nk], qo)
                    np.minimum(best, total, out=best)
                new[k] = best
            moved = float(np.abs(new - f).max())
            f = new
            self.sweeps = sweep + 1
            if moved <= 1e-9 * max(1.0, lam):
                break
        return f

    def _read(self, table: FloatArray, qs: FloatArray) -> FloatArray:
        """Linear interpolation of each pair's row of ``table`` at its ``qs`` (same shape)."""
        grid = self._q
        at = np.clip(np.searchsorted(grid, qs, side="right") - 1, 0, GRID - 2)
        lo = grid[at]
        frac = (qs - lo) / (grid[at + 1] - lo)
        flat = table.reshape(-1)
        idx = (self._row if qs.ndim == 2 else self._row[:, 0]) + at
        out: FloatArray = (1.0 - frac) * flat[idx] + frac * flat[idx + 1]
        return out

    def value(self, k: int, w: FloatArray) -> float:
        """The bound at belief ``(k, w)`` (weights need not be normalized)."""
        if not self.pairs or k >= self._table.shape[0]:
            return 0.0
        p = w / w.sum()
        partners = self._adj @ p  # C_i: the weight of i's conflicting worlds
        pi, pj = p[self._i], p[self._j]
        both = pi * pj
        ci, cj = partners[self._i], partners[self._j]
        xi = np.divide(both, ci, out=np.zeros_like(both), where=ci > 0.0)
        xj = np.divide(both, cj, out=np.zeros_like(both), where=cj > 0.0)
        mass = xi + xj
        qs = np.divide(xi, mass, out=np.full_like(mass, 0.5), where=mass > 0.0)
        return float(mass @ self._read(self._table[k], qs))
