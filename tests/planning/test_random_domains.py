"""Optimality against the reference on random domains outside the detector structure.

Each random problem has hidden multi-valued fluents; sensors observe a fluent's value (or
a coarsening of it) from a place, so observations split the worlds into classes of several
worlds: the clairvoyant bound is used, the search-theory bound is not.
"""

from __future__ import annotations

from itertools import permutations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from belief.worlds import Semantics
from planning.errors import NoPlanError
from planning.grounding import CompiledProblem
from planning.parser import parse_domain, parse_problem
from planning.reference import reference_plan
from planning.search import Planner

DOMAIN = """(ptl-domain rnd
  (:fluents (at) (place ?p) (dist ?a ?b) (sensor ?s) (sensor-place ?s) (reads ?s) (coarse ?s)
            (val ?o) (answer))
  (ptl-action :name (go ?to)
    :precond ( ((?from) (at = ?from)) ((?to) (place ?to)) (() (not (= ?to ?from))) )
    :results ((at = ?to))
    :cost (dist ?from ?to))
  (ptl-action :name (sense ?s)
    :precond ( ((?p) (at = ?p)) ((?s) (sensor ?s)) (() (sensor-place ?s = ?p))
               ((?o) (reads ?s = ?o)) )
    :results (cond
      ((and (coarse ?s = t) (or (val ?o = v0) (val ?o = v1))) (obs (low! ?o = t)))
      ((coarse ?s = t) (obs (low! ?o = f)))
      (((?v) (val ?o = ?v)) (obs (val! ?o = ?v))))
    :cost 1)
  (ptl-action :name (decide ?x)
    :precond ( ((?x) (nec (answer = ?x))) )
    :decision t :cost 0))
"""
NOISY = DOMAIN.replace(
    "(((?v) (val ?o = ?v)) (obs (val! ?o = ?v))))",
    "((val ?o = v0) (0.8 (obs (val! ?o = v0))) (0.2 (obs (val! ?o = other))))\n"
    "      (true (obs (val! ?o = other))))",
)


def make(seed: int, noisy: bool = False) -> str:
    rng = np.random.default_rng(seed)
    n_places = int(rng.integers(2, 4))
    n_obj = int(rng.integers(1, 3))
    n_worlds = int(rng.integers(3, 7))
    places = [f"p{i}" for i in range(n_places)]
    objs = [f"o{i}" for i in range(n_obj)]
    sensors = [f"s{i}" for i in range(int(rng.integers(2, 5)))]
    xy = rng.uniform(0, 3, size=(n_places, 2))
    init = ["(at = p0)", *(f"(place {p})" for p in places)]
    for i, j in permutations(range(n_places), 2):
        init.append(f"(dist {places[i]} {places[j]} = {float(np.hypot(*(xy[i] - xy[j]))) + 0.1!r})")
    for i, s in enumerate(sensors):
        init += [
            f"(sensor {s})",
            f"(sensor-place {s} = {places[int(rng.integers(n_places))]})",
            f"(reads {s} = {objs[0] if i == 0 else objs[int(rng.integers(n_obj))]})",
        ]
        if rng.random() < 0.4:
            init.append(f"(coarse {s} = t)")
    hyps = []
    for w in range(n_worlds):
        vs = [int(rng.integers(3)) for _ in objs]
        vals = " ".join(f"(val {o} = v{v})" for o, v in zip(objs, vs, strict=True))
        ans = f"a{vs[0] if rng.random() < 0.85 else int(rng.integers(3))}"
        hyps.append(f"(h{w} {float(rng.uniform(0.2, 1.0))!r} {vals} (answer = {ans}))")
    objects = [*places, *objs, *sensors, "v0", "v1", "v2", "a0", "a1", "a2", "other"]
    return (
        f"(ptl-problem r{seed} :domain rnd :objects ({' '.join(objects)})\n"
        f" :init ({' '.join(init)})\n :hypotheses ({' '.join(hyps)})\n"
        " :goal (exists (?x) (nec (answer = ?x))))"
    )


def _compare(text: str, domain_text: str, sem: Semantics, confidence: float, depth: int) -> None:
    d = parse_domain(domain_text)
    p = parse_problem(text, "<random>", d)
    try:
        ref = reference_plan(CompiledProblem(d, p, sem, confidence), max_depth=depth)
    except NoPlanError:  # no plan: the planner must agree
        with pytest.raises(NoPlanError):
            Planner(CompiledProblem(d, p, sem, confidence), max_depth=depth).run()
        return
    res = Planner(CompiledProblem(d, p, sem, confidence), max_depth=depth).run()
    assert res.objective == pytest.approx(ref.objective, rel=1e-9, abs=1e-9)
    assert res.plan == ref.plan


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.sampled_from(list(Semantics)))
def test_noise_free_random_domains(seed, sem):
    _compare(make(seed), DOMAIN, sem, 1.0, 6)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.sampled_from([0.6, 0.8]))
def test_noisy_random_domains(seed, confidence):
    _compare(make(seed, noisy=True), NOISY, Semantics.PROBABILISTIC, confidence, 4)
