"""Setup (c), anchoring with relations (paper §5 (c), Table 1 rows "Find can near ...").

* (c1) "the green garbage can near the red ball": two green cans are visible
  from the start, the red ball is hidden behind one of them; the robot must
  tour the room to find the ball and then check which can it is near.
* (c2) "the green garbage can near the red ball with a mark": a single can and
  a red ball beside it whose mark is turned away from the start; the robot
  must look for the mark on the secondary object, the ball.
"""

from __future__ import annotations

import math

import numpy as np

from sensors._layout import bearing_point, facing, objects_clear
from sensors.noise import SensorNoise
from sensors.objects import Mark, Place, WorldObject
from sensors.robot import RobotConfig
from sensors.scenarios.base import START, Scenario, Target, make_robot, retry, ring_places, room
from sensors.world import World

__all__ = ["near_mark", "near_occluded"]

NEAR_OCCLUDED = (
    "(and (shape g1 = garbage-can) (color g1 = green) (near g1 b1 = t) (shape b1 = ball) "
    "(color b1 = red))"
)
NEAR_MARK = (
    "(and (shape g1 = garbage-can) (color g1 = green) (near g1 b1 = t) (shape b1 = ball) "
    "(color b1 = red) (mark b1 = t))"
)


def near_occluded(
    rng: np.random.Generator, noise: SensorNoise | None = None, config: RobotConfig | None = None
) -> Scenario:
    """Setup (c1): two green cans, the red ball hidden behind one of them from ``r1_1``.

    Places ``r1_2`` ... ``r1_4`` tour the room; the ball is visible from at
    least one of them (checked by ray casting).
    """

    def build() -> Scenario | None:
        world = World([room()], [START])
        eye = START.xy
        cans = []
        for i, sign in enumerate((1.0, -1.0)):
            p = bearing_point(
                eye, 0.0, float(rng.uniform(2.0, 2.8)), sign * float(rng.uniform(0.15, 0.3))
            )
            cans.append(
                WorldObject(
                    f"can_{i + 1}",
                    "garbage-can",
                    float(p[0]),
                    float(p[1]),
                    float(rng.uniform(-math.pi, math.pi)),
                    "green",
                )
            )
        if np.linalg.norm(cans[0].xy - cans[1].xy) < 1.3:
            return None
        near = int(rng.integers(2))
        c = cans[near]
        u = (c.xy - eye) / np.linalg.norm(c.xy - eye)
        bp = c.xy + 0.36 * u
        ball = WorldObject("ball_1", "ball", float(bp[0]), float(bp[1]), 0.0, "red")
        if np.linalg.norm(ball.xy - cans[1 - near].xy) < 1.2:
            return None
        for o in (*cans, ball):
            world.add_object(o)
        jit = rng.uniform(-0.25, 0.25, size=3)
        tour = [
            (3.0 + jit[0], 0.45, None),
            (3.0 + jit[1], 4.55, None),
            (5.45, 2.5 + jit[2], math.pi),
        ]
        centre = (cans[0].xy + cans[1].xy) / 2
        for j, (x, y, th) in enumerate(tour):
            heading = facing((x, y), centre) if th is None else th
            world.add_place(Place(f"r1_{j + 2}", float(x), float(y), heading))
        if world.visible_from("ball_1", "r1_1", min_fraction=0.05):
            return None
        if not any(world.visible_from("ball_1", p) for p in world.places[1:]):
            return None
        return Scenario(
            "c1",
            world,
            make_robot(world, rng, noise, config),
            (Target("g1", NEAR_OCCLUDED, c.name),),
            info={"ball_behind": c.name},
        )

    return retry(build, "(c1)")


def near_mark(
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    with_mark: bool = True,
    mark_visible_at_start: bool = False,
) -> Scenario:
    """Setup (c2): one green can and a red ball beside it with a mark turned away from ``r1_1``.

    Places ``r1_2`` ... ``r1_4`` lie on a ring around the pair; the mark is
    visible from at least one of them. With ``with_mark=False`` the ball has
    no mark at all (the right answer is then ``(anchor g1 f)``).
    """

    def build() -> Scenario | None:
        world = World([room()], [START])
        eye = START.xy
        p = bearing_point(eye, 0.0, float(rng.uniform(2.0, 2.8)), float(rng.uniform(-0.2, 0.2)))
        u = (p - eye) / np.linalg.norm(p - eye)
        side = np.array([-u[1], u[0]]) * (1.0 if rng.random() < 0.5 else -1.0)
        bp = p + 0.5 * side + float(rng.uniform(-0.1, 0.1)) * u
        can = WorldObject(
            "can_1",
            "garbage-can",
            float(p[0]),
            float(p[1]),
            float(rng.uniform(-math.pi, math.pi)),
            "green",
        )
        to_start = facing(bp, eye)
        d = to_start + (
            float(rng.uniform(-0.3, 0.3))
            if mark_visible_at_start
            else float(rng.uniform(0.6, 1.4)) * math.pi
        )
        ball = WorldObject(
            "ball_1",
            "ball",
            float(bp[0]),
            float(bp[1]),
            0.0,
            "red",
            mark=Mark(d) if with_mark else None,
        )
        if not objects_clear([can, ball], eye, 0.05):
            return None
        world.add_object(can)
        world.add_object(ball)
        centre = (can.xy + ball.xy) / 2
        if not ring_places(world, centre, 1.4, 2, 3, facing(centre, eye) + math.pi / 3, rng):
            return None
        if with_mark:
            if world.mark_visible_from("ball_1", "r1_1") != mark_visible_at_start:
                return None
            if not any(world.mark_visible_from("ball_1", q) for q in world.places[1:]):
                return None
        return Scenario(
            "c2",
            world,
            make_robot(world, rng, noise, config),
            (Target("g1", NEAR_MARK, "can_1" if with_mark else None),),
            info={"with_mark": with_mark, "mark_visible_at_start": mark_visible_at_start},
        )

    return retry(build, "(c2)")
