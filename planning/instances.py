"""Generators of recovery problems in the paper's experiment families (for tests and benchmarks).

Paper "Experimental Evaluation": (a) cups told apart by the e-nose, (b) gas
bottles with a mark visible from one side, (c) a garbage can near a ball
that may be occluded or whose mark may be turned away. The generators write
``ptl-problem`` text for the shipped domain ``planning/domains/anchoring.ptl``
(so every instance can be saved and read back) and are seeded by an explicit
``numpy.random.Generator``.
"""

from __future__ import annotations

from importlib import resources
from itertools import permutations

import numpy as np

from planning.domain import Domain
from planning.parser import parse_domain, parse_problem
from planning.problem import Problem

__all__ = [
    "anchoring_domain",
    "case1_search_text",
    "mark_search_text",
    "noisy_domain",
    "odor_text",
    "problem",
]

_LOOK = """    :results (cond
      ((and (mark ?y = t) (mark-visible-from ?y = ?p)) (obs (mark! ?y = t)))
      ((not (and (mark ?y = t) (mark-visible-from ?y = ?p))) (obs (mark! ?y = f))))"""


def domain_text() -> str:
    """The text of the shipped domain ``anchoring.ptl``."""
    return (resources.files("planning") / "domains" / "anchoring.ptl").read_text(encoding="utf-8")


def anchoring_domain() -> Domain:
    """The shipped generic domain (paper §4: one domain for every experiment)."""
    return parse_domain(domain_text(), "planning/domains/anchoring.ptl")


def noisy_domain(false_negative: float, false_positive: float) -> Domain:
    """The shipped domain with a noisy camera: look-at misses a visible mark or hallucinates one."""
    fn, fp = float(false_negative), float(false_positive)
    if not (0 <= fn < 1 and 0 <= fp < 1):
        raise ValueError("noise rates must be in [0, 1)")
    alt_t = (
        f"({1 - fn!r} (obs (mark! ?y = t))) ({fn!r} (obs (mark! ?y = f)))"
        if fn > 0
        else "(obs (mark! ?y = t))"
    )
    alt_f = (
        f"({fp!r} (obs (mark! ?y = t))) ({1 - fp!r} (obs (mark! ?y = f)))"
        if fp > 0
        else "(obs (mark! ?y = f))"
    )
    noisy = f"""    :results (cond
      ((and (mark ?y = t) (mark-visible-from ?y = ?p)) {alt_t})
      ((not (and (mark ?y = t) (mark-visible-from ?y = ?p))) {alt_f}))"""
    text = domain_text()
    assert _LOOK in text
    return parse_domain(text.replace(_LOOK, noisy), "<noisy anchoring domain>")


def _places(names: list[str], rng: np.random.Generator | None, unit: bool) -> list[str]:
    facts = [f"(place {p})" for p in names]
    xy = rng.uniform(0.0, 5.0, size=(len(names), 2)) if rng is not None and not unit else None
    for i, j in permutations(range(len(names)), 2):
        d = 1.0 if xy is None else float(np.hypot(*(xy[i] - xy[j])))
        facts.append(f"(distance {names[i]} {names[j]} = {d!r})")
    return facts


def _weights(n: int, rng: np.random.Generator | None, prior: str) -> list[float]:
    if prior == "uniform" or rng is None:
        return [1.0] * n
    w = rng.dirichlet(np.full(n, 1.0))
    return [float(max(x, 1e-3)) for x in w]


def mark_search_text(
    n_candidates: int,
    n_places: int,
    rng: np.random.Generator | None = None,
    *,
    prior: str = "uniform",
    unit: bool = True,
    with_none: bool = True,
) -> str:
    """Families (b)/(c2): ``K`` candidate objects, the mark visible from one of ``V`` places.

    Candidate ``k`` is the pair (``c{k}``, ``b{k}``): the can and the ball whose
    mark decides it. Hypotheses: the mark is on ``b{k}`` and visible from place
    ``r{v}`` (``K V`` of them), plus "no mark anywhere" (``(anchor g1 = f)``).
    The robot starts at ``start``.
    """
    places = ["start", *(f"r{v + 1}" for v in range(n_places))]
    objs = [
        *places,
        *(f"c{k + 1}" for k in range(n_candidates)),
        *(f"b{k + 1}" for k in range(n_candidates)),
        "g1",
    ]
    init = ["(robot-at = start)", *_places(places, rng, unit), "(symbol g1)"]
    init += [f"(perceived-object b{k + 1})" for k in range(n_candidates)]
    hyps = []
    for k in range(n_candidates):
        for v in range(n_places):
            hyps.append(
                f"(m{k + 1}-r{v + 1} W (mark b{k + 1} = t) (mark-visible-from b{k + 1} = r{v + 1}) "
                f"(anchor g1 = c{k + 1}))"
            )
    if with_none:
        hyps.append("(none W (anchor g1 = f))")
    ws = _weights(len(hyps), rng, prior)
    hyps = [h.replace(" W ", f" {w!r} ", 1) for h, w in zip(hyps, ws, strict=True)]
    return _problem_text(
        f"mark-{n_candidates}x{n_places}", objs, init, hyps, "(exists (?x) (nec (anchor g1 = ?x)))"
    )


def odor_text(
    n_cups: int,
    rng: np.random.Generator | None = None,
    *,
    prior: str = "uniform",
    unit: bool = True,
) -> str:
    """Family (a): ``n_cups`` green cups; g1 is the one that smells of ethanol (or none is)."""
    places = ["start", *(f"near-cup{k + 1}" for k in range(n_cups))]
    cups = [f"cup{k + 1}" for k in range(n_cups)]
    objs = [*places, *cups, "g1", "ethanol", "other"]
    init = ["(robot-at = start)", *_places(places, rng, unit), "(symbol g1)"]
    for k, c in enumerate(cups):
        init += [f"(perceived-object {c})", f"(near-place {c} = near-cup{k + 1})"]
    hyps = []
    for c in cups:
        facts = " ".join(f"(odor {d} = {'ethanol' if d == c else 'other'})" for d in cups)
        hyps.append(f"(h-{c} W {facts} (anchor g1 = {c}))")
    facts = " ".join(f"(odor {d} = other)" for d in cups)
    hyps.append(f"(none W {facts} (anchor g1 = f))")
    ws = _weights(len(hyps), rng, prior)
    hyps = [h.replace(" W ", f" {w!r} ", 1) for h, w in zip(hyps, ws, strict=True)]
    return _problem_text(f"odor-{n_cups}", objs, init, hyps, "(exists (?x) (nec (anchor g1 = ?x)))")


def case1_search_text(
    n_places: int,
    rng: np.random.Generator | None = None,
    *,
    prior: str = "uniform",
    unit: bool = True,
    anchor_goal: bool = True,
) -> str:
    """Family (c1): the ball b1 is hidden behind one of two cans; find it and the can it is near.

    Hypotheses ``(visible-from b1 = r{v})`` with ``(seen-near b1 = pi1|pi3)``
    and ``(anchor g1 = pi1|pi3)``, plus "nowhere around" (``visible-from b1 = f``).
    The goal is the anchor of g1, or (``anchor_goal=False``) the paper's case-1
    goal ``(exists (?x) (nec (visible-from b1 = ?x)))``.
    """
    places = ["start", *(f"r{v + 1}" for v in range(n_places))]
    objs = [*places, "pi1", "pi3", "b1", "g1"]
    init = ["(robot-at = start)", *_places(places, rng, unit), "(searched-object b1)"]
    if anchor_goal:
        init.append("(symbol g1)")
    hyps = []
    for v in range(n_places):
        for can in ("pi1", "pi3"):
            anchor = f" (anchor g1 = {can})" if anchor_goal else ""
            hyps.append(
                f"(h-r{v + 1}-{can} W (visible-from b1 = r{v + 1}) (seen-near b1 = {can}){anchor})"
            )
    hyps.append("(nowhere W (visible-from b1 = f))")
    ws = _weights(len(hyps), rng, prior)
    hyps = [h.replace(" W ", f" {w!r} ", 1) for h, w in zip(hyps, ws, strict=True)]
    goal = (
        "(exists (?x) (nec (anchor g1 = ?x)))"
        if anchor_goal
        else "(exists (?x) (nec (visible-from b1 = ?x)))"
    )
    return _problem_text(f"case1-{n_places}", objs, init, hyps, goal)


def _problem_text(name: str, objs: list[str], init: list[str], hyps: list[str], goal: str) -> str:
    lines = [f"(ptl-problem {name}", "  :domain anchoring", f"  :objects ({' '.join(objs)})"]
    lines.append("  :init (" + "\n         ".join(init) + ")")
    lines.append("  :hypotheses (" + "\n               ".join(hyps) + ")")
    lines.append(f"  :goal {goal})")
    return "\n".join(lines) + "\n"


def problem(text: str, domain: Domain | None = None) -> Problem:
    """Parse a generated problem text (against the shipped domain by default)."""
    return parse_problem(text, "<generated>", domain or anchoring_domain())
