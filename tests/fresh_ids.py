"""A robot wrapper whose looks report fresh percept ids, as a real detector's do (DESIGN.md).

:class:`FreshIds` wraps a :class:`sensors.SimulatedRobot` so that every look
renames every percept ``{id}-{k}`` (``k`` counts the looks), and maps the
renamed ids back to the simulator's for aiming, smelling, sensing, turning
and scoring (:meth:`FreshIds.truth`). Everything else (``move_to``,
``idle``, ``clock``, ``at``, ...) is the wrapped robot's. Tests that must not
rely on the simulator's stable ids drive this instead of the robot.
"""

from __future__ import annotations

import dataclasses

from anchoring.percept import Percept
from sensors.objects import WorldObject
from sensors.robot import SimulatedRobot


class FreshIds:
    """A :class:`SimulatedRobot` whose looks report fresh percept ids."""

    def __init__(self, robot: SimulatedRobot) -> None:
        self._robot = robot
        self._looks = 0
        self._sim: dict[str, str] = {}  # renamed id -> the simulator's id

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    def _back(self, pid: str) -> str:
        return self._sim.get(pid, pid)

    def _as(self, p: Percept | None, asked: tuple[str, ...]) -> Percept | None:
        if p is None:
            return None
        for a in asked:  # a percept about an object asked for keeps the asked-for id
            if self._back(a) == p.id:
                return dataclasses.replace(p, id=a)
        return p

    def look(self, target: str | None = None) -> list[Percept]:
        self._looks += 1
        out = []
        for p in self._robot.look(None if target is None else self._back(target)):
            new = f"{p.id}-{self._looks}"
            self._sim[new] = p.id
            out.append(dataclasses.replace(p, id=new))
        return out

    def smell(self, target: str) -> Percept | None:
        return self._as(self._robot.smell(self._back(target)), (target,))

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> Percept | None:
        p = self._robot.sense(sensor, name, tuple(self._back(t) for t in targets))
        return self._as(p, targets)

    def turn_object(self, target: str) -> bool:
        return self._robot.turn_object(self._back(target))

    def within_reach(self, target: str) -> bool:
        return self._robot.within_reach(self._back(target))

    def truth(self, percept_id: str) -> WorldObject:
        return self._robot.truth(self._back(percept_id))
