"""A crowd of identical candidates: the recovery problem and the robot of the budget benchmark.

Issue 14.3: with fresh percept ids, candidates pile up (a wild position or a
moved object is a new perceived object), and a recovery may face hundreds of
them. :func:`crowd_problem` is the problem the recovery loop formulates for
``n`` red gas bottles of which one carries the mark the description asks for,
visible from one of three places (``3 n + 1`` hypotheses: the mark on a bottle
seen from a place, or on none); :class:`CrowdRobot` is a scripted robot that
shows the loop those bottles (no simulator: the loop's own cost is what is
measured).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anchoring import Percept, find_situation, parse_description
from belief import formulate
from planning.domain import Domain
from planning.problem import Problem
from planning.recovery.formulation import MapInfo, recovery_domain, recovery_problem

__all__ = ["DESCRIPTION", "VIEWS", "CrowdRobot", "crowd_percepts", "crowd_problem"]

DESCRIPTION = "(and (shape g1 = gas-bottle) (color g1 = red) (mark g1 = t))"
"""What the recovery looks for: a red gas bottle with a mark."""

VIEWS = ("r1", "r2", "r3")
"""The places a mark may be seen from; the robot starts at ``start``."""

_PLACES = {"start": (0.0, -1.0), "r1": (0.0, 0.0), "r2": (2.5, 0.0), "r3": (5.0, 0.0)}


def crowd_percepts(n: int, seed: int = 0) -> list[Percept]:
    """``n`` red gas bottles ``pi1 ... pi{n}``, marks unobserved, within 2.5 m of a view."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform((0.0, 0.5), (5.0, 2.0), size=(n, 2))
    return [
        Percept(
            f"pi{k + 1}",
            properties={"shape": "gas-bottle", "color": "red"},
            position=xy[k],
            viewpoint="start",
        )
        for k in range(n)
    ]


def crowd_problem(n: int, seed: int = 0) -> tuple[Domain, Problem]:
    """The recovery domain and problem of ``n`` candidates (as the recovery loop builds them)."""
    situation = find_situation(parse_description(DESCRIPTION), crowd_percepts(n, seed))
    hset = formulate(situation, viewpoints=list(VIEWS))
    places = tuple(_PLACES)
    problem = recovery_problem(
        hset,
        robot_at="start",
        world_map=MapInfo(places, lambda a, b: _distance(a, b)),
        name=f"crowd-{n}",
    )
    return recovery_domain(problem), problem


def _distance(a: str, b: str) -> float:
    return float(np.hypot(*np.subtract(_PLACES[a], _PLACES[b])))


@dataclass(frozen=True, slots=True)
class _Move:
    target: str
    reached: str | None
    cost: float
    ok: bool
    reason: str = ""


class CrowdRobot:
    """A scripted robot before ``n`` red gas bottles; bottle ``marked`` shows a mark from ``r2``.

    Percept ids are stable (``pi1`` ...); a look from ``marked_from`` reports the
    marked bottle's mark, every other look leaves the marks unobserved (a mark
    faces one side). ``marked=None``: no bottle has a mark.
    """

    def __init__(
        self, n: int, seed: int = 0, marked: int | None = None, marked_from: str = "r2"
    ) -> None:
        self._percepts = crowd_percepts(n, seed)
        self.marked = None if marked is None else f"pi{marked}"
        self.marked_from = marked_from
        self.places = tuple(_PLACES)
        self.at: str | None = "start"
        self.clock = 0.0
        self.looks = 0

    def move_to(self, place: str) -> _Move:
        """Go there (every move succeeds)."""
        assert self.at is not None
        cost = _distance(self.at, place)
        self.at = place
        self.clock += cost
        return _Move(place, place, cost, True)

    def look(self, target: str | None = None) -> list[Percept]:
        """The bottles, with the mark when it faces the robot."""
        self.looks += 1
        self.clock += 1.0
        out = []
        for p in self._percepts:
            seen = p.id == self.marked and self.at == self.marked_from
            props: dict[str, str] = {"shape": "gas-bottle", "color": "red"}
            if seen:
                props["mark"] = "t"
            out.append(Percept(p.id, properties=props, position=p.position, viewpoint=self.at))
        return out

    def smell(self, target: str) -> None:
        """No e-nose."""
        return None

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> None:
        """No other sensor."""
        return None

    def turn_object(self, target: str) -> bool:
        """No arm."""
        return False

    def distance(self, a: str, b: str) -> float:
        """Euclidean distance between places."""
        return _distance(a, b)

    def place_position(self, name: str) -> tuple[float, float]:
        """Where a place is."""
        return _PLACES[name]

    def believed_pose(self) -> tuple[float, float, float]:
        """At the place it is at (no localization error)."""
        x, y = _PLACES[self.at or "start"]
        return (x, y, 0.0)
