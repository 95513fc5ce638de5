"""Setup (b), reacquiring displaced objects (paper §5 (b), Table 1 rows "Reacquire").

Two or more identically coloured gas bottles stand in a room with boxes; one,
``gb-b``, has a white mark on one side. The mark first faces Pippi, so the
first Find is easy; then the bottles are rearranged and turned while the
robot is away, so neither the stored position nor the (now hidden) mark tells
which bottle is gb-b.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from sensors._layout import bearing_point, facing, free_spot, objects_clear
from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.objects import Mark, WorldObject
from sensors.robot import RobotConfig
from sensors.scenarios.base import (
    START,
    Scenario,
    Target,
    all_seen_from_start,
    count,
    make_robot,
    retry,
    ring_places,
    room,
)
from sensors.world import World

__all__ = ["gas_bottles"]


def gas_bottles(
    n: int | None,
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    color: str = "red",
) -> Scenario:
    """Setup (b): ``n`` (2-4) identical gas bottles, ``gb-b`` with a white mark facing ``r1_1``.

    :meth:`Scenario.rearrange` permutes and jitters the bottles' positions and
    turns them so that gb-b's mark faces away from ``r1_1`` (it stays visible
    from at least one of ``r1_2`` ... ``r1_5``, around the bottles).
    """
    k = count(n, 2, 4, rng, "(b)")

    def build() -> Scenario | None:
        world = World([room()], [START])
        eye = START.xy
        marked = int(rng.integers(k))
        bearings = np.sort(rng.uniform(-0.4, 0.4, size=k))
        objs = []
        for i in range(k):
            p = bearing_point(eye, 0.0, float(rng.uniform(2.2, 3.0)), float(bearings[i]))
            yaw = float(rng.uniform(-math.pi, math.pi))
            mark = (
                Mark(facing(p, eye) - yaw + float(rng.uniform(-0.3, 0.3))) if i == marked else None
            )
            objs.append(
                WorldObject(
                    f"bottle_{i + 1}", "gas-bottle", float(p[0]), float(p[1]), yaw, color, mark=mark
                )
            )
        if not objects_clear(objs, eye, 0.04) or any(
            np.linalg.norm(a.xy - b.xy) < 0.45 for i, a in enumerate(objs) for b in objs[i + 1 :]
        ):
            return None
        for o in objs:
            world.add_object(o)
        centre = np.mean([o.xy for o in objs], axis=0)
        if not ring_places(world, centre, 1.5, 2, 4, facing(centre, eye) + math.pi / 5, rng):
            return None
        views = [(eye, [(o.xy, o.kind.footprint_radius) for o in objs])]
        for j in range(int(rng.integers(1, 3))):
            spot = free_spot(world, "box", rng, clearance=0.3, keep_view=views)
            if spot is None:
                return None
            world.add_object(
                WorldObject(
                    f"box_{j + 1}",
                    "box",
                    float(spot[0]),
                    float(spot[1]),
                    float(rng.uniform(-math.pi, math.pi)),
                    "brown",
                )
            )
        names = [o.name for o in objs]
        if not all_seen_from_start(world, [o.name for o in objs]):
            return None
        gbb = names[marked]

        desc = f"(and (shape gb-b = gas-bottle) (color gb-b = {color}) (mark gb-b = t))"
        return Scenario(
            "b",
            world,
            make_robot(world, rng, noise, config),
            (Target("gb-b", desc, gbb),),
            info={"bottles": k, "marked": gbb},
            _rearrange=partial(rearrange_bottles, world, tuple(names), gbb, tuple(eye)),
        )

    return retry(build, "(b)")


def rearrange_bottles(
    world: World, names: tuple[str, ...], gbb: str, eye: tuple[float, ...], r: np.random.Generator
) -> None:
    """Permute, jitter and turn the bottles so that gb-b's mark no longer faces ``eye``.

    The new layout keeps the bottles apart and unoccluded from the start, and gb-b's mark visible
    from at least one place other than ``r1_1``; the world is changed in place.
    """
    k = len(names)
    old = {nm: world.object(nm) for nm in names}
    spots = [old[nm].xy for nm in names]
    for _ in range(200):
        perm = r.permutation(k)
        new = []
        for i, nm in enumerate(names):
            p = spots[int(perm[i])] + r.normal(0.0, 0.15, 2)
            if nm == gbb:
                away = facing(p, eye) + r.uniform(0.65, 1.35) * math.pi
                mk = old[nm].mark
                yaw = away - (mk.angle if mk is not None else 0.0)
            else:
                yaw = float(r.uniform(-math.pi, math.pi))
            new.append(old[nm].moved(float(p[0]), float(p[1]), float(yaw)))
        for nm in names:
            world.remove_object(nm)
        try:
            for o in new:
                world.add_object(o)
            if not objects_clear(new, eye, 0.02):
                raise InvalidWorldError("occluded")
            if not any(world.mark_visible_from(gbb, p) for p in world.places[1:]):
                raise InvalidWorldError("mark visible from nowhere")
            if world.mark_visible_from(gbb, "r1_1"):
                raise InvalidWorldError("mark still visible from the start")
            return
        except InvalidWorldError:
            present = {o.name for o in world.objects}
            for nm in names:
                if nm in present:
                    world.remove_object(nm)
            for nm in names:
                world.add_object(old[nm])
    raise InvalidWorldError("could not rearrange the gas bottles")
