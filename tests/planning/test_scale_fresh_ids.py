"""The recovery with fresh percept ids per look (issue 12.5): percepts pile up, nothing crashes.

:class:`FreshIds` wraps the simulated robot so that every look renames every
percept ``{id}-{k}`` (``k`` counts the looks), as a real detector gives fresh
ids each frame, and maps the renamed ids back to the simulator's for aiming,
smelling, sensing, turning and scoring. On setup c1 (the ball hidden behind a
can) the accumulated percepts used to make the missing ball's ``visible-from``
conditional a dense table over ``2**n`` candidates: ``ValueError: maximum
supported dimension for an ndarray is currently 64``. Anchoring the right
object with fresh ids needs association (issue 12's other points). A whole c1
recovery with fresh ids is still too slow in the plan search over the piled-up
candidates to be a test (the belief no longer crashes: ``tests/belief/test_scale.py``);
this file keeps the wrapper, which issue 12's tests will drive.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from anchoring.percept import Percept
from sensors.objects import WorldObject
from sensors.robot import SimulatedRobot
from sensors.scenarios import make_scenario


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


def test_fresh_ids_rename_every_look() -> None:
    sc = make_scenario("c1", None, np.random.default_rng(0))
    robot = FreshIds(sc.robot)
    first, second = robot.look(), robot.look()
    assert first and {p.id for p in first}.isdisjoint(p.id for p in second)
    assert all(robot.truth(p.id).name == sc.robot.truth(p.id.rsplit("-", 1)[0]).name
               for p in first)  # fmt: skip
