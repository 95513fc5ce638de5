"""From an ambiguous anchoring situation's hypotheses to a planning problem (paper §4, steps 2-3).

``belief.formulate`` gives the recovery's initial situation as plain data: the
hypotheses as weighted worlds over fluents such as ``(mark pi2)``,
``(mark-visible-from pi2)``, ``(odor pi3)``, ``(color pi1)``, ``(touching pi1 pi2)``,
``(visible-from b1)`` and ``(anchor g1)``, and the goal's kind. This module
wraps them, together with what the robot knows of its surroundings (places,
distances, where each perceived object can be sensed from up close, where the
robot is), into a :class:`planning.Problem` value for the recovery domain
(:func:`planning.recovery.domain.anchoring_domain`). No text is written or
parsed on the way; :func:`planning.format_problem` prints a problem for files,
reports and replay.

Fluents map one to one, whatever their name: a property or relation the
shipped domain does not observe gets its sensing action from the sensor model
(:func:`recovery_domain`). The one translation is the relation of a *missing*
secondary object (the hidden ball of setup c1): belief's ``(near pi1 b1 = t)``
is the domain's ``(seen-near b1 = pi1)``, the primary candidate the object
will be found in that relation to once it is seen.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from belief.hypothesis_set import GoalKind, HypothesisSet
from belief.sensor_model import SensorModel
from planning.domain import Domain
from planning.errors import InvalidProblemError
from planning.formulas import Exists, Formula, Literal, Nec
from planning.problem import BUILTIN_CONSTANTS, Fact, Hypothesis, Problem
from planning.recovery.domain import anchoring_domain

__all__ = [
    "DomainFacts",
    "MapInfo",
    "anchor_goal",
    "domain_facts",
    "needed_observables",
    "recovery_domain",
    "recovery_problem",
    "world_facts",
    "worlds_problem",
]

STRUCTURAL = frozenset({"anchor", "visible-from", "seen-near"})
"""Hidden fluents of the recovery domain that no sensing action observes directly."""


@dataclass(frozen=True)
class MapInfo:
    """What the planner needs to know about where the robot can go.

    Attributes
    ----------
    places : tuple of str
        The places the robot can move to, in declaration order.
    distance : callable
        ``distance(a, b)``: the cost of moving from place ``a`` to ``b``.
    smell_places : mapping of str to str
        For a perceived object, the place close enough to sense it from up
        close (the e-nose, a scale): objects with no such place cannot be.
    turnable : frozenset of str
        Perceived objects the robot may turn (the domain's ``(rotate ?y)``, from
        their close place) so that their mark faces it.
    """

    places: tuple[str, ...]
    distance: Callable[[str, str], float]
    smell_places: Mapping[str, str] = field(default_factory=dict)
    turnable: frozenset[str] = frozenset()


World = Mapping[tuple[str, ...], str]
"""A belief world: fluent atoms such as ``("near", "pi1", "b1")`` and their values."""

DomainFacts = Mapping[tuple[str, tuple[str, ...]], str]
"""A world in the domain's terms: ``{("mark", ("pi2",)): "t"}``."""


def domain_facts(
    world: World, missing: Iterable[str] = ()
) -> dict[tuple[str, tuple[str, ...]], str]:
    """Translate one belief world into the recovery domain's hidden fluents.

    ``missing`` are the secondary symbols not seen yet: a relation atom that
    names one of them becomes ``(seen-near s = primary)``.
    """
    gone = set(missing)
    out: dict[tuple[str, tuple[str, ...]], str] = {}
    related: dict[str, str] = {}
    for atom, value in world.items():
        name, args = atom[0], tuple(atom[1:])
        if name not in STRUCTURAL and len(args) == 2 and (args[0] in gone or args[1] in gone):
            symbol, primary = (args[1], args[0]) if args[1] in gone else args
            related.setdefault(symbol, "f")
            if value == "t":
                related[symbol] = primary
        else:
            out[(name, args)] = value
    for symbol, primary in related.items():
        out[("seen-near", (symbol,))] = primary
    return out


def anchor_goal(symbol: str, kind: GoalKind = GoalKind.ANCHOR) -> Formula:
    """``(exists (?x) (nec (anchor s = ?x)))``, or ``visible-from`` for case 1 (paper §4)."""
    fluent = "visible-from" if kind is GoalKind.VISIBLE_FROM else "anchor"
    return Exists(("?x",), Nec(Literal(fluent, (symbol,), "?x")))


def worlds_problem(
    worlds: Sequence[tuple[float, DomainFacts]],
    *,
    symbols: Sequence[str],
    percepts: Sequence[str],
    searched: Sequence[str],
    goal: Formula,
    robot_at: str,
    world_map: MapInfo,
    name: str = "recovery",
) -> Problem:
    """The problem of weighted worlds (in the domain's terms) and the robot's map."""
    if robot_at not in world_map.places:
        raise InvalidProblemError(f"the robot is at {robot_at!r}, which is not a known place")
    init = [Fact("robot-at", (), robot_at)]
    init += [Fact("place", (p,), "t") for p in world_map.places]
    for a in world_map.places:
        for b in world_map.places:
            if a != b:
                d = float(world_map.distance(a, b))
                if not np.isfinite(d) or d < 0:
                    raise InvalidProblemError(f"distance from {a} to {b} is {d}")
                init.append(Fact("distance", (a, b), repr(d)))
    init += [Fact("perceived-object", (y,), "t") for y in percepts]
    init += [
        Fact("near-place", (y,), world_map.smell_places[y])
        for y in percepts
        if y in world_map.smell_places
    ]
    init += [
        Fact("turnable", (y,), "t")
        for y in percepts
        if y in world_map.turnable and y in world_map.smell_places
    ]
    init += [Fact("symbol", (s,), "t") for s in symbols]
    init += [Fact("searched-object", (s,), "t") for s in searched]
    hyps = []
    values: list[str] = []
    for i, (weight, world) in enumerate(worlds):
        if not weight > 0 or not np.isfinite(weight):
            continue
        facts = tuple(Fact(n, a, v) for (n, a), v in sorted(world.items()))
        values += [f.value for f in facts if f.value not in BUILTIN_CONSTANTS]
        hyps.append(Hypothesis(float(weight), facts, f"w{i}"))
    if not hyps:
        raise InvalidProblemError("no hypothesis has a positive weight")
    objects = tuple(
        o
        for o in dict.fromkeys([*world_map.places, *percepts, *symbols, *searched, *values])
        if o not in BUILTIN_CONSTANTS
    )
    return Problem(name, "anchoring", objects, tuple(init), tuple(hyps), goal, f"<{name}>")


def recovery_problem(
    hset: HypothesisSet, *, robot_at: str, world_map: MapInfo, name: str = "recovery"
) -> Problem:
    """The planning problem of an ambiguous situation's hypotheses.

    Parameters
    ----------
    hset : HypothesisSet
        From :func:`belief.formulate`.
    robot_at : str
        Where the robot is.
    world_map : MapInfo
        Places, distances and the places to sense objects from up close.
    name : str
        The problem's name.

    Returns
    -------
    Problem
        For the domain :func:`recovery_domain` gives for it.
    """
    worlds = [(w.weight, dict(w.facts)) for w in hset.worlds()]
    missing = _missing(hset)
    percepts: list[str] = []
    for _, world in worlds:
        for atom, value in world.items():
            if atom[0] == "anchor":
                if value != "f":
                    percepts.append(value)
            elif atom[0] != "visible-from":
                percepts += [a for a in atom[1:] if a not in missing]
    facts = world_facts(hset)
    return worlds_problem(
        [(w, facts(f)) for w, f in worlds],
        symbols=[hset.symbol],
        percepts=list(dict.fromkeys(percepts)),
        searched=missing,
        goal=anchor_goal(hset.symbol, hset.goal),
        robot_at=robot_at,
        world_map=world_map,
        name=name,
    )


def _missing(hset: HypothesisSet) -> list[str]:
    """The secondary symbols not seen yet (those with a ``visible-from`` fluent)."""
    return list(
        dict.fromkeys(a[1] for w in hset.worlds() for a in w.facts if a[0] == "visible-from")
    )


def world_facts(hset: HypothesisSet) -> Callable[[World], DomainFacts]:
    """How :func:`recovery_problem` writes a world of ``hset`` in the domain's terms.

    :func:`domain_facts` with the symbols ``hset`` has not seen yet; the gtsam
    record (:class:`belief.record.BeliefRecord`) reads its posterior over a
    compiled problem's worlds through it.
    """
    return functools.partial(domain_facts, missing=_missing(hset))


def needed_observables(problem: Problem) -> frozenset[tuple[str, int]]:
    """The properties and relations the problem's hypotheses leave open, with their arity."""
    out = set()
    for h in problem.hypotheses:
        for f in h.facts:
            if f.fluent not in STRUCTURAL and not f.fluent.endswith("-visible-from"):
                out.add((f.fluent, len(f.args)))
    return frozenset(out)


def recovery_domain(problem: Problem, model: SensorModel | None = None) -> Domain:
    """The recovery domain with a sensing action for every property ``problem`` leaves open.

    Raises
    ------
    InvalidProblemError
        When a hidden fluent is neither in the shipped domain nor declared in the
        sensor model (no sensor can observe it).
    """
    model = model or SensorModel.default()
    base = anchoring_domain()
    declared = dict(base.fluents)
    needed = frozenset((n, k) for n, k in needed_observables(problem) if n not in declared)
    unknown = sorted(n for n, _ in needed if n not in model)
    if unknown:
        raise InvalidProblemError(
            f"hypothesis fluent {unknown[0]} is not observed by any sensor: declare it in the "
            f"sensor model (belief/models/default.sensors has the format), model {model.name!r} "
            f"declares {', '.join(model.observables)}"
        )
    return anchoring_domain(model, needed)
