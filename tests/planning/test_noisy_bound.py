"""The two-world bound for noisy beliefs (:mod:`planning.noisy_bound`) is admissible and sharp.

On small noisy mark searches (1-2 candidates x 2-3 places, camera misses and
false marks swept, failure costs 10 to 1000) the bound at the root and at the
beliefs the planner bounds on the way is checked against the optimum there,
found by the planner with the new bound switched off (deepening until proved
optimal for every depth; where not proved, its optimum within its depth,
which is at least the optimum for every depth, so the check still holds);
and the planner's optimum with the bound equals the one without it. The
failure cost needs the probabilistic semantics, so there is no possibilistic
case. Scaled by 1.5, the bound fails the admissibility check (checked by hand
once: 12 of the 15 problems and the two-world check fail).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from belief.worlds import FloatArray, Semantics
from experiments.bench import instances as inst
from experiments.bench_bound import bounded_beliefs
from planning.grounding import CompiledProblem
from planning.heuristics import Bounds
from planning.noisy_bound import PairBound
from planning.search import DECIDE_CONFIDENCE, Planner, PlanResult

SHAPES = ((1, 2), (1, 3), (2, 2))
NOISE = ((0.1, 0.0), (0.3, 0.05))
COSTS = (10.0, 100.0, 1000.0)
# (two candidates with the noisier camera at failure cost 100, or at 1000, plan for minutes)
CASES = [
    (k, v, fn, fp, lam)
    for k, v in SHAPES
    for fn, fp in NOISE
    for lam in COSTS
    if k == 1 or lam <= 10.0 or (lam <= 100.0 and fn <= 0.1)
]


def _compiled(k: int, v: int, fn: float, fp: float, layout: str = "euclidean") -> CompiledProblem:
    rng = np.random.default_rng([7, k, v])
    text = inst.mark_search_text(k, v, rng, prior="random", layout=layout)
    return CompiledProblem(
        inst.anchoring_domain(),
        inst.problem(text),
        Semantics.PROBABILISTIC,
        DECIDE_CONFIDENCE,
        noise=inst.noisy_camera(fn, fp),
    )


def _optimum(
    c: CompiledProblem,
    lam: float,
    at: tuple[int, FloatArray] | None = None,
    depth: int | None = None,
    new_bound: bool = False,
) -> PlanResult:
    """The planner's optimum from ``at`` (default: the root), without the new bound by default.

    ``depth``: within that many actions per branch (default: deepening).
    """
    if at is not None:
        c = copy.copy(c)
        c.initial_known, c.prior, c.prob_prior = at[0], at[1], at[1] / at[1].sum()
    p = Planner(c, failure_cost=lam, max_depth=depth, noisy_bound=new_bound)
    return p.run()


@pytest.mark.parametrize(("k", "v", "fn", "fp", "lam"), CASES)
def test_bound_is_below_the_optimum_at_the_root_and_on_the_way(
    k: int, v: int, fn: float, fp: float, lam: float
) -> None:
    c = _compiled(k, v, fn, fp)
    planner = Planner(c, failure_cost=lam)
    noisy = planner.bounds.noisy
    assert noisy is not None
    assert noisy.pairs > 0
    beliefs = bounded_beliefs(planner)  # the beliefs the planner bounds, in order
    without = _optimum(c, lam)
    # Both are values of real plans, so at least the optimum for every depth (the deepening
    # may stop at different depths with and without the bound)
    best = min(planner.run().objective, without.objective)
    assert noisy.value(c.initial_known, c.prior) <= best + 1e-9
    # the same optimum with and without the bound within one depth bound
    depth = 2 * c.n_hypotheses + 2
    a = _optimum(c, lam, depth=depth, new_bound=True).objective
    assert a == pytest.approx(_optimum(c, lam, depth=depth).objective, rel=1e-9, abs=1e-9)
    # beliefs on the way: every fifth one, at most 8 (each needs its own exact search)
    for kk, w in beliefs[1::5][:8]:
        bound = noisy.value(kk, w)
        if bound <= 1e-9:
            continue
        opt = _optimum(c, lam, (kk, w)).objective
        assert bound <= opt + 1e-9 * max(1.0, opt), (kk, w.tolist(), bound, opt)


def test_the_bound_beats_one_look_and_prunes() -> None:
    """On the noisy 1 x 3 search the root bound is above the one-look bound, and fewer
    beliefs are expanded with it (the same optimum)."""
    c = _compiled(1, 3, 0.2, 0.05, layout="unit")
    with_it = Planner(c, failure_cost=100.0)
    without = Planner(
        _compiled(1, 3, 0.2, 0.05, layout="unit"), failure_cost=100.0, noisy_bound=False
    )
    assert without.bounds.noisy is None
    key = b"root"
    h_new = with_it._h(c.initial_known, c.prior, key)
    h_old = without._h(c.initial_known, c.prior, key)
    assert h_new > 2.0 * h_old
    a, b = with_it.run(), without.run()
    assert a.objective == pytest.approx(b.objective, rel=1e-9)
    assert with_it.nodes < without.nodes


def test_not_built_without_a_failure_cost_or_with_hidden_effects() -> None:
    c = _compiled(1, 2, 0.1, 0.0)
    assert Bounds(c).noisy is None  # no failure cost: nothing to charge
    from tests.planning.test_fast_bound import turnable_bottle

    hidden = CompiledProblem(
        inst.anchoring_domain(),
        turnable_bottle(),
        Semantics.PROBABILISTIC,
        DECIDE_CONFIDENCE,
        noise=inst.noisy_camera(0.1, 0.05),
    )
    assert hidden.has_hidden_effects
    b = Bounds(hidden, failure_cost=100.0)
    assert b.noisy is None
    assert PairBound(hidden, 100.0, b.reachable, b.deadline).pairs == 0


def test_two_worlds_is_nearly_exact() -> None:
    """One candidate and one place: two worlds, so the bound is the two-world value itself,
    off only by the grid's interpolation (below the optimum, within 2% of it)."""
    c = _compiled(1, 1, 0.2, 0.05)
    assert c.n_worlds == 2
    res = _optimum(c, 100.0)
    # within 1e-4 of the optimum for every depth (the deepening stops at the plan size cap)
    assert res.unbounded_lower_bound >= res.objective * (1 - 1e-4)
    b = Bounds(c, failure_cost=100.0)
    assert b.noisy is not None
    root = b.noisy.value(c.initial_known, c.prior)
    assert 0.98 * res.objective <= root <= res.unbounded_lower_bound + 1e-9
