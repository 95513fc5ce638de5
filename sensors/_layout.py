"""Helpers for randomized scenario layouts (sampling free spots, keeping views clear)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sensors.objects import WorldObject, get_kind
from sensors.world import World

__all__ = ["Point", "angular_clear", "bearing_point", "facing", "free_spot", "objects_clear"]

Point = Sequence[float] | np.ndarray
"""A floor point: a pair of floats or an array."""


def bearing_point(origin: Point, heading: float, rng: float, bearing: float) -> np.ndarray:
    """The floor point at range ``rng`` and ``bearing`` from a pose."""
    a = heading + bearing
    return np.array([origin[0] + rng * math.cos(a), origin[1] + rng * math.sin(a)])


def facing(src: Point, dst: Point) -> float:
    """Heading from ``src`` towards ``dst``."""
    return math.atan2(dst[1] - src[1], dst[0] - src[0])


def angular_clear(
    eye: Point, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float], margin: float
) -> bool:
    """True when two footprints (centre, radius) seen from ``eye`` do not overlap in angle."""
    (pa, ra), (pb, rb) = a, b
    da = float(np.hypot(pa[0] - eye[0], pa[1] - eye[1]))
    db = float(np.hypot(pb[0] - eye[0], pb[1] - eye[1]))
    ba = facing(eye, pa)
    bb = facing(eye, pb)
    ha = math.asin(min(1.0, ra / max(da, 1e-9)))
    hb = math.asin(min(1.0, rb / max(db, 1e-9)))
    return abs(math.remainder(ba - bb, 2 * math.pi)) > ha + hb + margin


def free_spot(
    world: World,
    kind: str,
    rng: np.random.Generator,
    clear_of: Sequence[np.ndarray] = (),
    clearance: float = 0.5,
    keep_view: Sequence[tuple[np.ndarray, Sequence[tuple[np.ndarray, float]]]] = (),
    tries: int = 200,
) -> np.ndarray | None:
    """A random free floor spot for an object of ``kind``.

    It keeps ``clearance`` metres from every object, place and point in
    ``clear_of``, and does not hide any of the listed (centre, radius)
    footprints from the listed eyes in ``keep_view``.
    """
    k = get_kind(kind)
    room = world.rooms[0]
    places = [world.place(p).xy for p in world.places]
    for _ in range(tries):
        m = k.footprint_radius + 0.1
        p = np.array(
            [rng.uniform(room.xmin + m, room.xmax - m), rng.uniform(room.ymin + m, room.ymax - m)]
        )
        if world.clearance(p) < clearance + k.footprint_radius:
            continue
        if any(
            np.linalg.norm(p - q) < clearance + k.footprint_radius for q in [*places, *clear_of]
        ):
            continue
        ok = True
        for eye, targets in keep_view:
            for c, r in targets:
                if np.linalg.norm(p - eye) < np.linalg.norm(c - eye) + 0.5 and not angular_clear(
                    eye, (p, k.footprint_radius), (c, r), 0.05
                ):
                    ok = False
        if ok:
            return p
    return None


def objects_clear(objs: Sequence[WorldObject], eye: Point, margin: float) -> bool:
    """True when no two objects overlap in angle as seen from ``eye``."""
    for i, a in enumerate(objs):
        for b in objs[i + 1 :]:
            if not angular_clear(
                eye, (a.xy, a.kind.footprint_radius), (b.xy, b.kind.footprint_radius), margin
            ):
                return False
    return True
