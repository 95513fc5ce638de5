"""Generators of recovery problems in the paper's experiment families (for tests and benchmarks).

Paper "Experimental Evaluation": (a) cups told apart by the e-nose, (b) gas
bottles with a mark visible from one side, (c) a garbage can near a ball
that may be occluded or whose mark may be turned away. The generators write
``ptl-problem`` text for the shipped domain ``planning/domains/anchoring.ptl``
(so every instance can be saved and read back) and are seeded by an explicit
``numpy.random.Generator``.
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from belief.errors import InvalidNoiseError
from belief.sensor_model import Detection, SensorModel
from planning.domain import Domain
from planning.parser import parse_problem
from planning.problem import Problem
from planning.recovery.domain import anchoring_domain

__all__ = [
    "LAYOUTS",
    "anchoring_domain",
    "case1_search_text",
    "mark_search_text",
    "noisy_camera",
    "odor_text",
    "problem",
]


def noisy_camera(false_negative: float, false_positive: float) -> SensorModel:
    """A camera that misses a visible mark or sees one that is not there; other sensors exact.

    Pass it as ``CompiledProblem(..., noise=noisy_camera(fn, fp))`` or
    ``plan(..., noise=...)``: the sensor model is the one place noise lives.
    """
    fn, fp = float(false_negative), float(false_positive)
    if not (0 <= fn < 1 and 0 <= fp < 1):
        raise InvalidNoiseError(f"noise rates must be in [0, 1), got {fn}, {fp}")
    return SensorModel.default().perfect().with_(mark=Detection(1.0 - fn, fp))


LAYOUTS = ("unit", "euclidean", "corridor")
"""Place layouts: a unit-cost complete graph, one Euclidean room, two rooms joined by a corridor."""


def _places(
    names: list[str], rng: np.random.Generator | None, unit: bool, layout: str | None = None
) -> list[str]:
    """``place`` and ``distance`` facts; ``layout`` overrides ``unit`` (see :data:`LAYOUTS`).

    ``corridor``: the first place and half of the others lie in room A
    (``[0, 3]^2``, door at ``(3, 1.5)``), the rest in room B (``[9, 12]^2``,
    door at ``(9, 1.5)``); crossing costs door to door (6) plus the walks to
    the doors, so distances are shortest paths and obey the triangle inequality.
    """
    if layout is None:
        layout = "unit" if unit or rng is None else "euclidean"
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}; expected one of {LAYOUTS}")
    if layout != "unit" and rng is None:
        raise ValueError(f"layout {layout!r} needs a random generator")
    facts = [f"(place {p})" for p in names]
    n = len(names)
    dist = np.ones((n, n))
    if layout == "euclidean":
        assert rng is not None
        xy = rng.uniform(0.0, 5.0, size=(n, 2))
        dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    elif layout == "corridor":
        assert rng is not None
        room = np.array([0] + [1 if i % 2 else 0 for i in range(n - 1)])
        xy = rng.uniform(0.0, 3.0, size=(n, 2)) + np.where(room == 1, 9.0, 0.0)[:, None] * [1, 0]
        doors = np.array([[3.0, 1.5], [9.0, 1.5]])
        to_door = np.hypot(*(xy - doors[room]).T)
        dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        cross = to_door[:, None] + 6.0 + to_door[None, :]
        dist = np.where(room[:, None] == room[None, :], dist, cross)
    for i, j in permutations(range(n), 2):
        facts.append(f"(distance {names[i]} {names[j]} = {float(dist[i, j])!r})")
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
    layout: str | None = None,
    cautious: bool = False,
    pair_weight: float = 0.2,
) -> str:
    """Families (b)/(c2): ``K`` candidate objects, the mark visible from one of ``V`` places.

    Candidate ``k`` is the pair (``c{k}``, ``b{k}``): the can and the ball whose
    mark decides it. Hypotheses: the mark is on ``b{k}`` and visible from place
    ``r{v}`` (``K V`` of them), plus "no mark anywhere" (``(anchor g1 = f)``).
    The robot starts at ``start``. ``layout`` is one of :data:`LAYOUTS`
    (default: from ``unit``).

    ``cautious`` adds the paper's "two candidates match" hypotheses: marks on
    ``b{i}`` and ``b{j}`` (visible from ``r{u}`` and ``r{v}``), where g1 cannot be
    anchored uniquely (``(anchor g1 = f)``); each has ``pair_weight`` times the
    weight of a single-match hypothesis. This adds ``C(K, 2) V^2`` hypotheses.
    """
    places = ["start", *(f"r{v + 1}" for v in range(n_places))]
    objs = [
        *places,
        *(f"c{k + 1}" for k in range(n_candidates)),
        *(f"b{k + 1}" for k in range(n_candidates)),
        "g1",
    ]
    init = ["(robot-at = start)", *_places(places, rng, unit, layout), "(symbol g1)"]
    init += [f"(perceived-object b{k + 1})" for k in range(n_candidates)]
    hyps = []
    for k in range(n_candidates):
        for v in range(n_places):
            hyps.append(
                f"(m{k + 1}-r{v + 1} W (mark b{k + 1} = t) (mark-visible-from b{k + 1} = r{v + 1}) "
                f"(anchor g1 = c{k + 1}))"
            )
    n_single = len(hyps)
    if with_none:
        hyps.append("(none W (anchor g1 = f))")
    if cautious:
        for i in range(n_candidates):
            for j in range(i + 1, n_candidates):
                for u in range(n_places):
                    for v in range(n_places):
                        hyps.append(
                            f"(m{i + 1}-r{u + 1}-m{j + 1}-r{v + 1} W (mark b{i + 1} = t) "
                            f"(mark-visible-from b{i + 1} = r{u + 1}) (mark b{j + 1} = t) "
                            f"(mark-visible-from b{j + 1} = r{v + 1}) (anchor g1 = f))"
                        )
    ws = _weights(len(hyps), rng, prior)
    n_base = n_single + (1 if with_none else 0)
    ws = [w if i < n_base else w * pair_weight for i, w in enumerate(ws)]
    hyps = [h.replace(" W ", f" {w!r} ", 1) for h, w in zip(hyps, ws, strict=True)]
    name = f"mark-{n_candidates}x{n_places}" + ("-cautious" if cautious else "")
    return _problem_text(name, objs, init, hyps, "(exists (?x) (nec (anchor g1 = ?x)))")


def odor_text(
    n_cups: int,
    rng: np.random.Generator | None = None,
    *,
    prior: str = "uniform",
    unit: bool = True,
    layout: str | None = None,
) -> str:
    """Family (a): ``n_cups`` green cups; g1 is the one that smells of ethanol (or none is)."""
    places = ["start", *(f"near-cup{k + 1}" for k in range(n_cups))]
    cups = [f"cup{k + 1}" for k in range(n_cups)]
    objs = [*places, *cups, "g1", "ethanol", "other"]
    init = ["(robot-at = start)", *_places(places, rng, unit, layout), "(symbol g1)"]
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
    layout: str | None = None,
) -> str:
    """Family (c1): the ball b1 is hidden behind one of two cans; find it and the can it is near.

    Hypotheses ``(visible-from b1 = r{v})`` with ``(seen-near b1 = pi1|pi3)``
    and ``(anchor g1 = pi1|pi3)``, plus "nowhere around" (``visible-from b1 = f``).
    The goal is the anchor of g1, or (``anchor_goal=False``) the paper's case-1
    goal ``(exists (?x) (nec (visible-from b1 = ?x)))``.
    """
    places = ["start", *(f"r{v + 1}" for v in range(n_places))]
    objs = [*places, "pi1", "pi3", "b1", "g1"]
    init = ["(robot-at = start)", *_places(places, rng, unit, layout), "(searched-object b1)"]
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
