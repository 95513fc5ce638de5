"""The planner's bound (bitsets, :mod:`planning.heuristics`) against its numpy evaluation.

:mod:`planning._bounds_numpy` is the per-belief evaluation the bitset port
replaced; both read the same tables, so on any belief they must give the same
value (within 1e-12 relative: only the order of a few sums differs), and the
planner must find the same optimum with either.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from belief.worlds import FloatArray, Semantics
from experiments.bench import families
from experiments.bench import instances as inst
from experiments.bench.episodes import WRONG_ANCHOR_PENALTY
from experiments.bench_bound import bounded_beliefs
from planning import _bounds_numpy
from planning.grounding import CompiledProblem
from planning.heuristics import Bounds
from planning.problem import Problem
from planning.search import Planner

PROB, POSS = Semantics.PROBABILISTIC, Semantics.POSSIBILISTIC
PLACES = ("r1", "r2", "r3")


def turnable_bottle() -> Problem:
    """A bottle whose mark faces one of 3 places and that the robot can rotate (hidden effects)."""
    init = ["(robot-at = r1)", *(f"(place {p})" for p in PLACES)]
    init += [f"(distance {a} {b} = 3)" for a in PLACES for b in PLACES if a != b]
    init += ["(perceived-object b1)", "(near-place b1 = r1)", "(symbol g1)", "(turnable b1)"]
    hyps = [
        f"(m-{p} {w} (mark b1 = t) (mark-visible-from b1 = {p}) (anchor g1 = b1))"
        for p, w in zip(PLACES, (0.3, 0.2, 0.3), strict=True)
    ]
    hyps.append("(nomark 0.2 (mark b1 = f) (anchor g1 = f))")
    text = (
        f"(ptl-problem bottle :domain anchoring :objects ({' '.join(PLACES)} b1 g1)\n"
        f"  :init ({' '.join(init)})\n  :hypotheses ({' '.join(hyps)})\n"
        "  :goal (exists (?x) (nec (anchor g1 = ?x))))"
    )
    return inst.problem(text)


def _mark(k: int, v: int, seed: int, layout: str, cautious: bool = False) -> Problem:
    rng = np.random.default_rng([seed, k, v])
    return inst.problem(
        inst.mark_search_text(k, v, rng, prior="random", layout=layout, cautious=cautious)
    )


def _odor(k: int, seed: int) -> Problem:
    return inst.problem(inst.odor_text(k, np.random.default_rng([seed, k]), prior="random"))


CAMERA = inst.noisy_camera(0.2, 0.05)
PROBLEMS = {  # name: (problem, semantics, confidence, noise)
    "mark-1x3-unit": (_mark(1, 3, 1, "unit"), PROB, 1.0, None),
    "mark-3x4-euclidean": (_mark(3, 4, 2, "euclidean"), PROB, 1.0, None),
    "mark-4x4-corridor": (_mark(4, 4, 3, "corridor"), PROB, 1.0, None),
    "mark-5x4-euclidean": (_mark(5, 4, 4, "euclidean"), PROB, 1.0, None),
    "mark-4x5-unit": (_mark(4, 5, 5, "unit"), PROB, 1.0, None),
    "cautious-2x3": (_mark(2, 3, 1, "euclidean", cautious=True), PROB, 1.0, None),
    "odor-4": (_odor(4, 1), PROB, 1.0, None),
    "possibilistic-mark-3x3": (_mark(3, 3, 6, "corridor"), POSS, 1.0, None),
    "possibilistic-cautious-2x3": (_mark(2, 3, 7, "unit", cautious=True), POSS, 1.0, None),
    "noisy-mark-2x3-nec0.9": (_mark(2, 3, 8, "unit"), PROB, 0.9, CAMERA),
    "noisy-mark-1x3-nec0.9": (_mark(1, 3, 8, "unit"), PROB, 0.9, CAMERA),
    "noisy-mark-2x3-strict": (_mark(2, 3, 9, "euclidean"), PROB, 1.0, CAMERA),
    "hidden-effects": (turnable_bottle(), PROB, 1.0, None),
    "hidden-effects-possibilistic": (turnable_bottle(), POSS, 1.0, None),
}


def _compiled(name: str) -> CompiledProblem:
    problem, sem, confidence, noise = PROBLEMS[name]
    return CompiledProblem(inst.anchoring_domain(), problem, sem, confidence, noise=noise)


def _random_beliefs(c: CompiledProblem, rng: np.random.Generator, n: int) -> list[FloatArray]:
    out = []
    for _ in range(n):
        w = rng.random(c.n_worlds) * (rng.random(c.n_worlds) < rng.uniform(0.2, 1.0))
        if not w.any():
            w[rng.integers(c.n_worlds)] = 1.0
        out.append(w / (w.sum() if c.semantics is PROB else w.max()))
    return out


def _assert_same(b: Bounds, k: int, w: FloatArray) -> None:
    new, old = b._lower(k, w), _bounds_numpy.lower(b, k, w)
    if math.isinf(old) or old == 0.0:
        assert new == old, (k, w, new, old)
    else:
        assert abs(new - old) <= 1e-12 * abs(old), (k, w, new, old)


@pytest.mark.parametrize("name", list(PROBLEMS))
def test_the_bound_equals_the_numpy_evaluation_on_random_beliefs(name: str) -> None:
    c = _compiled(name)
    b = Bounds(c)
    rng = np.random.default_rng(sum(map(ord, name)))
    for w in _random_beliefs(c, rng, 150):
        for k in range(b.dist.shape[0]):
            _assert_same(b, k, w)


def test_the_problems_cover_every_kind_of_bound() -> None:
    """The cases above reach each branch: detector, strict only, plain, hidden effects."""
    kinds = set()
    for name in PROBLEMS:
        b = Bounds(_compiled(name))
        kinds.add((b.strict, b.detector, b.effects, b.c.semantics))
    assert (True, True, False, PROB) in kinds
    assert (True, True, False, POSS) in kinds
    assert (False, False, False, PROB) in kinds  # noisy, nec 0.9: the one-look bound alone
    assert (True, False, False, PROB) in kinds  # noisy outcomes: no detector structure
    assert (True, False, True, PROB) in kinds
    assert (True, False, True, POSS) in kinds


@pytest.mark.parametrize("name", ["mark-3x4-euclidean", "cautious-2x3", "noisy-mark-1x3-nec0.9"])
def test_the_bound_equals_the_numpy_evaluation_on_the_planners_beliefs(name: str) -> None:
    c = _compiled(name)
    p = Planner(c, failure_cost=WRONG_ANCHOR_PENALTY if PROBLEMS[name][3] else None)
    seen = bounded_beliefs(p)
    assert len(seen) > 20
    for k, w in seen:
        _assert_same(p.bounds, k, w)


def test_a_belief_without_support_is_a_clear_error() -> None:
    b = Bounds(_compiled("mark-1x3-unit"))
    with pytest.raises(ValueError, match="no world of weight"):
        b._lower(0, np.zeros(b.c.n_worlds))


QUICK = [i for i in families.instances(quick=True) if i.n_hypotheses <= 16]


@pytest.mark.parametrize("instance", QUICK, ids=[i.name for i in QUICK])
def test_the_planner_finds_the_same_optimum_with_either_bound(
    instance: families.Instance,
) -> None:
    fc = WRONG_ANCHOR_PENALTY if instance.noise is not None else None
    d = inst.anchoring_domain()
    fast = Planner(instance.compile(d), failure_cost=fc).run()
    ref = Planner(instance.compile(d), failure_cost=fc)
    ref.bounds._lower = functools.partial(_bounds_numpy.lower, ref.bounds)  # type: ignore[method-assign]
    slow = ref.run()
    assert fast.expected_cost == pytest.approx(slow.expected_cost, rel=1e-9, abs=1e-12)
    assert fast.objective == pytest.approx(slow.objective, rel=1e-9, abs=1e-12)
