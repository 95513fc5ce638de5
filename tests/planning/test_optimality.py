"""The optimized planner against the plain exhaustive expectimin on random small problems."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.bench import instances as inst
from planning.grounding import CompiledProblem
from planning.plan import evaluate
from planning.reference import reference_plan
from planning.search import Planner

CASES = [(1, 3), (2, 2), (2, 3), (3, 2)]


def _check(compiled, depth=None, **kw):
    ref = reference_plan(compiled, max_depth=depth)
    res = Planner(compiled, max_depth=depth, **kw).run()
    assert res.objective == pytest.approx(ref.objective, rel=1e-9, abs=1e-9)
    assert res.plan == ref.plan
    ev = evaluate(res.plan, compiled)
    assert ev.goal_reached
    assert ev.expected_cost == pytest.approx(res.expected_cost)
    return res, ref


@pytest.mark.parametrize("seed", range(6))
def test_noise_free_random(seed):
    rng = np.random.default_rng(seed)
    k, v = CASES[seed % len(CASES)]
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(k, v, rng, prior="random", unit=False), d)
    res, ref = _check(CompiledProblem(d, p))
    assert res.success_probability == pytest.approx(1.0)
    assert res.stats.nodes < ref.stats.nodes


@pytest.mark.parametrize("seed", range(4))
def test_noisy_random(seed):
    rng = np.random.default_rng(100 + seed)
    fn, fp = rng.uniform(0.02, 0.15), rng.uniform(0.0, 0.05)
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(1, 2, rng, prior="random", unit=False), d)
    c = CompiledProblem(d, p, confidence=0.85, noise=inst.noisy_camera(fn, fp))
    res, _ = _check(c, depth=7)
    assert res.success_probability >= 0.85 - 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_odor_and_case1_random(seed):
    rng = np.random.default_rng(200 + seed)
    d = inst.anchoring_domain()
    p1 = inst.problem(inst.odor_text(3, rng, prior="random", unit=False), d)
    _check(CompiledProblem(d, p1))
    p2 = inst.problem(inst.case1_search_text(2, rng, prior="random", unit=False), d)
    _check(CompiledProblem(d, p2))
    p3 = inst.problem(inst.case1_search_text(2, rng, anchor_goal=False), d)
    _check(CompiledProblem(d, p3))


@pytest.mark.parametrize("seed", range(3))
def test_possibilistic_random(seed):
    rng = np.random.default_rng(300 + seed)
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(2, 2, rng, prior="random", unit=False), d)
    from belief.worlds import Semantics

    c = CompiledProblem(d, p, Semantics.POSSIBILISTIC)
    res, _ = _check(c)
    # worst case = the most expensive path of the tree
    assert res.objective == pytest.approx(res.worst_case_cost)
    assert res.objective >= res.expected_cost - 1e-9


def test_bounds_do_not_change_the_optimum():
    rng = np.random.default_rng(7)
    d = inst.anchoring_domain()
    p = inst.problem(inst.mark_search_text(3, 3, rng, prior="random", unit=False), d)
    with_b = Planner(CompiledProblem(d, p)).run()
    without = Planner(CompiledProblem(d, p), use_bounds=False).run()
    assert with_b.plan == without.plan
    assert with_b.stats.nodes < without.stats.nodes
