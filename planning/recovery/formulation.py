"""From an ambiguous anchoring situation's hypotheses to a planning problem (paper §4, steps 2-3).

``belief.formulate`` gives the recovery's initial situation as plain data: the
hypotheses as weighted worlds over fluents such as ``(mark pi2)``,
``(mark-visible-from pi2)``, ``(odor pi3)``, ``(visible-from b1)`` and
``(anchor g1)``, and the goal's kind. This module wraps them, together with
what the robot knows of its surroundings (places, distances, where each
perceived object can be smelled from, where the robot is), into the same
``ptl-problem`` a user could write in a file, for the generic domain
``planning/domains/anchoring.ptl``.

The problem is produced as text and read by the planner's own parser, so it
is validated exactly like a file, and the text can be kept with a trial's
results to replay its planning step.

Fluent names map one to one, except the relation of a *missing* secondary
object (the hidden ball of setup c1): belief's ``(near pi1 b1 = t)`` is the
domain's ``(seen-near b1 = pi1)``, the primary candidate the object will be
found near once it is seen.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from belief.hypothesis_set import GoalKind, HypothesisSet
from planning.domain import Domain
from planning.errors import InvalidProblemError
from planning.parser import parse_problem
from planning.problem import Problem

__all__ = [
    "DomainFacts",
    "MapInfo",
    "domain_facts",
    "problem_text",
    "recovery_problem",
    "worlds_problem_text",
]

DIRECT = frozenset({"anchor", "mark", "mark-visible-from", "odor", "visible-from", "seen-near"})
"""Hidden fluents of the anchoring domain that belief's worlds use under the same name."""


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
        For a perceived object, the place close enough to sample it with the
        e-nose (objects with no such place cannot be smelled).
    """

    places: tuple[str, ...]
    distance: Callable[[str, str], float]
    smell_places: Mapping[str, str] = field(default_factory=dict)


World = Mapping[tuple[str, ...], str]
"""A belief world: fluent atoms such as ``("near", "pi1", "b1")`` and their values."""

DomainFacts = Mapping[tuple[str, tuple[str, ...]], str]
"""A world in the domain's terms: ``{("mark", ("pi2",)): "t"}``."""


def domain_facts(world: World) -> dict[tuple[str, tuple[str, ...]], str]:
    """Translate one belief world into the anchoring domain's hidden fluents."""
    out: dict[tuple[str, tuple[str, ...]], str] = {}
    near: dict[str, str] = {}
    for atom, value in world.items():
        name, args = atom[0], tuple(atom[1:])
        if name in DIRECT:
            out[(name, args)] = value
        elif name == "near" and len(args) == 2:
            primary, missing = args
            near.setdefault(missing, "f")
            if value == "t":
                near[missing] = primary
        else:
            raise InvalidProblemError(
                f"hypothesis fluent ({' '.join(atom)}) has no counterpart in the anchoring "
                "domain (its relation cannot be observed by any action)"
            )
    for missing, primary in near.items():
        out[("seen-near", (missing,))] = primary
    return out


def _fact(name: str, args: Sequence[str], value: str) -> str:
    inner = " ".join((name, *args))
    return f"({inner} = {value})" if value != "t" or name in DIRECT else f"({inner})"


def worlds_problem_text(
    worlds: Sequence[tuple[float, DomainFacts]],
    *,
    symbols: Sequence[str],
    percepts: Sequence[str],
    searched: Sequence[str],
    goal: str,
    robot_at: str,
    world_map: MapInfo,
    name: str = "recovery",
) -> str:
    """The ``ptl-problem`` text for weighted worlds (in the domain's terms) and the robot's map."""
    if robot_at not in world_map.places:
        raise InvalidProblemError(f"the robot is at {robot_at!r}, which is not a known place")
    facts = [f"(robot-at = {robot_at})"]
    facts += [f"(place {p})" for p in world_map.places]
    for a in world_map.places:
        for b in world_map.places:
            if a != b:
                d = float(world_map.distance(a, b))
                if not np.isfinite(d) or d < 0:
                    raise InvalidProblemError(f"distance from {a} to {b} is {d}")
                facts.append(f"(distance {a} {b} = {d:.4f})")
    facts += [f"(perceived-object {y})" for y in percepts]
    facts += [
        f"(near-place {y} = {world_map.smell_places[y]})"
        for y in percepts
        if y in world_map.smell_places
    ]
    facts += [f"(symbol {s})" for s in symbols]
    facts += [f"(searched-object {s})" for s in searched]
    hyps = []
    values: list[str] = []
    for i, (weight, world) in enumerate(worlds):
        if weight <= 0:
            continue
        facts_i = sorted(world.items())
        values += [v for _, v in facts_i if v not in ("t", "f")]
        items = " ".join(_fact(n, a, v) for (n, a), v in facts_i)
        hyps.append(f"(w{i} {weight:.12g} {items})")
    if not hyps:
        raise InvalidProblemError("no hypothesis has a positive weight")
    objects = list(dict.fromkeys([*world_map.places, *percepts, *symbols, *searched, *values]))
    return (
        f"(ptl-problem {name}\n"
        f"  :domain anchoring\n"
        f"  :objects ({' '.join(objects)})\n"
        f"  :init ({' '.join(facts)})\n"
        f"  :hypotheses ({' '.join(hyps)})\n"
        f"  :goal {goal})\n"
    )


def problem_text(
    hset: HypothesisSet, *, robot_at: str, world_map: MapInfo, name: str = "recovery"
) -> str:
    """The ``ptl-problem`` text of a hypothesis set (see :func:`recovery_problem`)."""
    worlds = [(w.weight, dict(w.facts)) for w in hset.worlds()]
    percepts: list[str] = []
    searched: list[str] = []
    for _, world in worlds:
        for atom, value in world.items():
            if atom[0] in ("mark", "mark-visible-from", "odor", "near"):
                percepts.append(atom[1])
            elif atom[0] == "visible-from":
                searched.append(atom[1])
            if atom[0] == "anchor" and value != "f":
                percepts.append(value)
    symbol = hset.symbol
    if hset.goal is GoalKind.VISIBLE_FROM:
        goal = f"(exists (?x) (nec (visible-from {symbol} = ?x)))"
    else:
        goal = f"(exists (?x) (nec (anchor {symbol} = ?x)))"
    return worlds_problem_text(
        [(w, domain_facts(f)) for w, f in worlds],
        symbols=[symbol],
        percepts=list(dict.fromkeys(percepts)),
        searched=list(dict.fromkeys(searched)),
        goal=goal,
        robot_at=robot_at,
        world_map=world_map,
        name=name,
    )


def recovery_problem(
    hset: HypothesisSet, domain: Domain, *, robot_at: str, world_map: MapInfo
) -> Problem:
    """The planning problem of an ambiguous situation's hypotheses.

    Parameters
    ----------
    hset : HypothesisSet
        From :func:`belief.formulate`.
    domain : Domain
        The anchoring domain the problem is written for.
    robot_at : str
        Where the robot is.
    world_map : MapInfo
        Places, distances and smelling places.
    """
    return parse_problem(
        problem_text(hset, robot_at=robot_at, world_map=world_map), "<recovery>", domain
    )
