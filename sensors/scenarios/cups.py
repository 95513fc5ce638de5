"""Setup (a), complementary sensors (paper §5 (a), Table 1 rows "Find, 2-5 odors").

Cups containing different substances are scattered through a room with other
objects; Pippi must find "the green cup that smells of ethanol". Every green
cup matches the visual part (a partial match: the odour is unobserved), and
odours are only sensed up close, so the robot must visit the candidates with
its e-nose.
"""

from __future__ import annotations

import math

import numpy as np

from sensors._layout import bearing_point, facing, free_spot, objects_clear
from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.objects import Place, WorldObject
from sensors.robot import RobotConfig
from sensors.scenarios.base import (
    START,
    SUBSTANCES,
    Scenario,
    Target,
    all_seen_from_start,
    count,
    make_robot,
    retry,
    room,
)
from sensors.world import World

__all__ = ["cups"]


def cups(
    n: int | None,
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    target_odor: str = "ethanol",
    distractors: int | None = None,
) -> Scenario:
    """Setup (a): ``n`` (2-5) green cups with different substances; find the ethanol one.

    Places: ``r1_1`` overlooks all cups; ``r1_2`` ... ``r1_{n+1}`` are the
    approach places of cup 1 ... n (0.32 m in front of it, within e-nose range).
    """
    k = count(n, 2, 5, rng, "(a)")
    if target_odor not in SUBSTANCES:
        raise InvalidWorldError(f"target_odor must be one of {SUBSTANCES}, got {target_odor!r}")

    def build() -> Scenario | None:
        world = World([room()], [START])
        eye = START.xy
        others = [s for s in SUBSTANCES if s != target_odor]
        odors = [target_odor, *rng.permutation(others)[: k - 1].tolist()]
        odors = [str(o) for o in rng.permutation(odors)]
        objs: list[WorldObject] = []
        for i in range(k):
            for _ in range(100):
                p = bearing_point(
                    eye, 0.0, float(rng.uniform(1.3, 3.6)), float(rng.uniform(-0.45, 0.45))
                )
                o = WorldObject(
                    f"cup_{i + 1}",
                    "cup",
                    float(p[0]),
                    float(p[1]),
                    float(rng.uniform(-math.pi, math.pi)),
                    "green",
                    odor=odors[i],
                )
                if objects_clear([*objs, o], eye, 0.04) and all(
                    np.linalg.norm(o.xy - b.xy) >= 0.7 for b in objs
                ):
                    objs.append(o)
                    break
            else:
                return None
        for o in objs:
            world.add_object(o)
        for i, o in enumerate(objs):
            p = o.xy + 0.32 * (eye - o.xy) / np.linalg.norm(eye - o.xy)
            try:
                world.add_place(Place(f"r1_{i + 2}", float(p[0]), float(p[1]), facing(p, o.xy)))
            except InvalidWorldError:
                return None
        views = [(eye, [(o.xy, o.kind.footprint_radius) for o in objs])]
        m = int(rng.integers(1, 4)) if distractors is None else int(distractors)
        kinds = [
            ("cup", "red", "coffee"),
            ("box", "brown", None),
            ("ball", "blue", None),
            ("cup", "white", "water"),
        ]
        for j in range(m):
            kind, color, odor = kinds[int(rng.integers(len(kinds)))]
            spot = free_spot(world, kind, rng, clearance=0.3, keep_view=views)
            if spot is None:
                return None
            world.add_object(
                WorldObject(
                    f"other_{kind}_{j + 1}",
                    kind,
                    float(spot[0]),
                    float(spot[1]),
                    float(rng.uniform(-math.pi, math.pi)),
                    color,
                    odor=odor,
                )
            )
        if not all_seen_from_start(world, [o.name for o in objs]):
            return None
        answer = next(o.name for o in objs if o.odor == target_odor)
        desc = f"(and (shape c1 = cup) (color c1 = green) (odor c1 = {target_odor}))"
        return Scenario(
            "a",
            world,
            make_robot(world, rng, noise, config),
            (Target("c1", desc, answer),),
            info={"cups": k, "odors": dict(zip([o.name for o in objs], odors, strict=True))},
        )

    return retry(build, "(a)")
