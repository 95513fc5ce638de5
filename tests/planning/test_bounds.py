"""The admissible bounds of planning.heuristics against exact optimal values."""

from __future__ import annotations

import numpy as np
import pytest

from belief.worlds import belief_key
from experiments.bench import instances as inst
from planning.grounding import CompiledProblem
from planning.heuristics import Bounds


def exact_values(c: CompiledProblem) -> dict[tuple[int, bytes], tuple[float, np.ndarray]]:
    """V*(b) of every belief reachable from the prior (plain memoized expectimin, no depth bound).

    Noise-free problems only: every action that changes the belief shrinks the
    support or changes the known state, and moves alone never repeat usefully,
    so the recursion is bounded by a budget of consecutive moves.
    """
    memo: dict[tuple[int, bytes, int], float] = {}
    seen: dict[tuple[int, bytes], tuple[float, np.ndarray]] = {}
    n_known = c.n_known

    def v(k: int, w: np.ndarray, moves: int) -> float:
        ks = c.known(k)
        if ks.goal.holds(w):
            return sum(x.cost for x in ks.decisions if all(t.holds(w) for t in x.tests))
        key = belief_key(k, w)
        mk = (*key, moves)
        if mk in memo:
            return memo[mk]
        best = float("inf")
        for ga in ks.actions:
            outs = ga.outcomes.split(w, c.semantics)
            if len(outs) == 1 and ga.next_known[outs[0][0]] == k:
                continue
            move = len(outs) == 1
            if move and moves <= 0:
                continue
            q = ga.cost
            for o, p, post in outs:
                q += p * v(ga.next_known[o], post, moves - 1 if move else n_known)
                if q >= best:
                    break
            best = min(best, q)
        memo[mk] = best
        old = seen.get(key)
        if old is None or best < old[0]:
            seen[key] = (best, w)
        return best

    v(c.initial_known, c.prior, n_known)
    return seen


CASES = [
    (k, v, layout, seed)
    for k, v in ((1, 3), (1, 4), (2, 3), (3, 2))
    for layout in ("unit", "euclidean", "corridor")
    for seed in (1, 2)
]


@pytest.mark.parametrize(("k", "v", "layout", "seed"), CASES)
def test_bounds_never_exceed_the_optimum(k, v, layout, seed):
    d = inst.anchoring_domain()
    rng = np.random.default_rng([seed, k, v])
    p = inst.problem(inst.mark_search_text(k, v, rng, prior="random", layout=layout), d)
    c = CompiledProblem(d, p)
    b = Bounds(c)
    assert b.detector
    values = exact_values(c)
    assert len(values) > 5
    for (kk, key), (opt, w) in values.items():
        assert b.lower(kk, w, key) <= opt + 1e-9, (kk, w, opt)


def test_the_chain_relaxation_is_tighter_where_the_way_in_matters():
    """Sidney's chains carry the whole way into a place: a larger bound than shared travel."""
    d = inst.anchoring_domain()
    tighter = 0
    for seed in range(1, 4):
        rng = np.random.default_rng([seed, 3, 3])
        c = CompiledProblem(
            d, inst.problem(inst.mark_search_text(3, 3, rng, prior="random", layout="euclidean"), d)
        )
        b = Bounds(c)
        for (kk, key), (opt, w) in exact_values(c).items():
            sidx = np.flatnonzero(w > 1e-12).tolist()
            p = (w[sidx] / w[sidx].sum()).tolist()
            smith = b._smith(kk, sum(1 << i for i in sidx), sidx, p)
            lower = b.lower(kk, w, key)
            assert lower <= opt + 1e-9
            tighter += lower > max(smith, 0.0) + 1e-9
    assert tighter > 0
