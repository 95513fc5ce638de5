"""Setup (d), multiple recoveries (paper §5 (d), Table 1 row "Multiple recoveries").

Pippi must inspect three known garbage cans and return home. Each can is
described so that its anchoring may need a recovery:

* ``g1`` "the green garbage can with a mark": two green cans, one marked; in
  some setups the mark is turned away from the inspection place;
* ``g2`` "the blue garbage can near the red ball": two blue cans, a red ball
  near one; in some setups the ball is hidden behind its can;
* ``g3`` "the yellow garbage can": a single can (anchored directly).

Which complications a setup has is drawn from the seed, each with probability
:data:`COMPLICATION_RATE` and independently (or fixed with ``mark_hidden`` /
``ball_hidden``); both are recorded in :attr:`Scenario.info`.
Places: ``r1_1`` home, ``r1_2`` ... ``r1_4`` the inspection places of g1, g2,
g3, and ``r1_5`` ... ``r1_10`` two recovery views around each group.

How many anchorings are ambiguous, against the paper (checked for issue 12;
nothing changed). The paper ran (d) 8 times, 3 top-level anchorings each (24);
its 15-step plan "was executed successfully in only some of the setups. In
some other setups perceptual ambiguities were encountered during the
execution: a mark was not visible and/or a nearby ball was occluded. In
different cases different top-level anchoring operations required additional
actions resulting in the total execution of up to 27 actions." That fixes:

* two kinds of ambiguity, alone or together: a hidden mark (here g1) and an
  occluded ball (g2);
* at most two recoveries in a run: 27 - 15 = 12 extra actions are two
  recoveries of the paper's own length (its printed plan looks from up to
  three places, a move and a look each: up to 6 actions besides the anchor),
  so no run had a third;
* runs with no ambiguity at all: "only some" of the 8, more than one and
  fewer than half.

So between a quarter and a half of the paper's 24 anchorings were ambiguous
(2-3 plain runs, the others with one or two: 5-12 of 24), and the even
reading (2 plain runs, 2 with the mark hidden, 2 with the ball, 2 with both)
gives 8 of 24, a third. The rate 0.5 gives exactly that: a plain run with
probability 1/4 (2 of 8), one ambiguity 1/2, both 1/4, a third of the
anchorings ambiguous. A third complicated can (g3), or both complications in
every run, would contradict "only some of the setups" and the 27 actions.
Noisy readings add recoveries of their own (a visible mark missed), as they
did for the paper's robot.
"""

from __future__ import annotations

import math

import numpy as np

from sensors._layout import facing
from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.objects import Mark, Place, Room, WorldObject
from sensors.robot import RobotConfig
from sensors.scenarios.base import Scenario, Target, make_robot, retry
from sensors.world import World

__all__ = ["COMPLICATION_RATE", "multiple"]

COMPLICATION_RATE = 0.5
"""Probability that g1's mark is turned away, and (independently) that g2's ball is hidden:
a third of the anchorings ambiguous and a quarter of the runs plain, as the paper's runs
(see the module docstring)."""

G1 = "(and (shape g1 = garbage-can) (color g1 = green) (mark g1 = t))"
G2 = (
    "(and (shape g2 = garbage-can) (color g2 = blue) (near g2 b2 = t) (shape b2 = ball) "
    "(color b2 = red))"
)
G3 = "(and (shape g3 = garbage-can) (color g3 = yellow))"

HOME = Place("r1_1", 0.6, 3.0, 0.0)
# group centres and the direction (from the centre) of their inspection place
GROUPS = (((3.0, 4.9), -math.pi / 2), ((7.0, 3.6), math.pi), ((5.0, 1.1), math.pi / 2))


def multiple(
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    mark_hidden: bool | None = None,
    ball_hidden: bool | None = None,
) -> Scenario:
    """Setup (d): three garbage cans to inspect (g1, g2, g3), then return home (``r1_1``)."""

    def build() -> Scenario | None:
        mh = bool(rng.random() < COMPLICATION_RATE) if mark_hidden is None else mark_hidden
        bh = bool(rng.random() < COMPLICATION_RATE) if ball_hidden is None else ball_hidden
        world = World([Room("r1", 0.0, 0.0, 8.0, 6.0)], [HOME])
        centres, insp = [], []
        for k, ((cx, cy), a) in enumerate(GROUPS):
            c = np.array([cx, cy]) + rng.uniform(-0.2, 0.2, 2)
            q = c + 1.7 * np.array([math.cos(a), math.sin(a)])
            world.add_place(Place(f"r1_{k + 2}", float(q[0]), float(q[1]), facing(q, c)))
            centres.append(c)
            insp.append(q)
        perp = [np.array([-math.sin(a), math.cos(a)]) for _, a in GROUPS]
        # group 1: two green cans, one marked
        marked = int(rng.integers(2))
        g1_names = []
        for i, s in enumerate((-1.0, 1.0)):
            p = centres[0] + s * 0.5 * perp[0]
            yaw = float(rng.uniform(-math.pi, math.pi))
            mark = None
            if i == marked:
                to = facing(p, insp[0])
                d = to + (
                    float(rng.uniform(0.6, 1.4)) * math.pi if mh else float(rng.uniform(-0.3, 0.3))
                )
                mark = Mark(d - yaw)
            name = f"green_can_{i + 1}"
            world.add_object(
                WorldObject(name, "garbage-can", float(p[0]), float(p[1]), yaw, "green", mark=mark)
            )
            g1_names.append(name)
        # group 2: two blue cans, a red ball near one (hidden behind it, or beside it)
        near = int(rng.integers(2))
        cans2 = []
        for i, s in enumerate((-1.0, 1.0)):
            p = centres[1] + s * 0.65 * perp[1]
            name = f"blue_can_{i + 1}"
            world.add_object(
                WorldObject(
                    name,
                    "garbage-can",
                    float(p[0]),
                    float(p[1]),
                    float(rng.uniform(-math.pi, math.pi)),
                    "blue",
                )
            )
            cans2.append((name, p, s))
        cname, cp, cs = cans2[near]
        u = (cp - insp[1]) / np.linalg.norm(cp - insp[1])
        bp = cp + 0.36 * u if bh else cp + cs * 0.42 * perp[1]
        world.add_object(WorldObject("ball_1", "ball", float(bp[0]), float(bp[1]), 0.0, "red"))
        # group 3: a single yellow can
        p3 = centres[2]
        world.add_object(
            WorldObject(
                "yellow_can",
                "garbage-can",
                float(p3[0]),
                float(p3[1]),
                float(rng.uniform(-math.pi, math.pi)),
                "yellow",
            )
        )
        # recovery views: two around each group
        idx = 5
        for k, (_, a) in enumerate(GROUPS):
            for off in (1.9, -1.9):
                placed = False
                for rr in (1.4, 1.2, 1.6, 1.0):
                    ang = a + off + float(rng.uniform(-0.15, 0.15))
                    q = centres[k] + rr * np.array([math.cos(ang), math.sin(ang)])
                    if not world.rooms[0].contains(q, margin=0.35):
                        continue
                    try:
                        world.add_place(
                            Place(f"r1_{idx}", float(q[0]), float(q[1]), facing(q, centres[k]))
                        )
                    except InvalidWorldError:
                        continue
                    placed = True
                    break
                if not placed:
                    return None
                idx += 1
        g1 = g1_names[marked]
        extra = world.places[4:]
        if world.mark_visible_from(g1, "r1_2") == mh:
            return None
        if mh and not any(world.mark_visible_from(g1, q) for q in extra):
            return None
        if world.visible_from("ball_1", "r1_3", min_fraction=0.05) == bh:
            return None
        if bh and not any(world.visible_from("ball_1", q) for q in extra):
            return None
        for n_ in (*g1_names, "yellow_can", *(c[0] for c in cans2)):
            insp_place = {"g": "r1_2", "b": "r1_3", "y": "r1_4"}[n_[0]]
            if not world.visible_from(n_, insp_place):
                return None
        targets = (Target("g1", G1, g1), Target("g2", G2, cname), Target("g3", G3, "yellow_can"))
        return Scenario(
            "d",
            world,
            make_robot(world, rng, noise, config),
            targets,
            info={
                "mark_hidden": mh,
                "ball_hidden": bh,
                "inspect": {"g1": "r1_2", "g2": "r1_3", "g3": "r1_4"},
            },
        )

    return retry(build, "(d)")
