"""The simulated world: rooms, named places, obstacles and objects, with ground truth.

Paper §5: Pippi moved between places of a room (``r1_1``, ``r1_2``, ... in the
plans of §4) and looked at garbage cans, gas bottles, cups, balls and boxes.
A :class:`World` holds those values, checks that they make sense (objects do
not overlap, places are free floor inside a room), builds the open3d scene on
demand (see :mod:`sensors.geometry`) and answers the geometric questions a
planner's domain needs: from which place a mark (or a hypothetical mark on a
given side) can be seen, from which place an object is visible at all, and
from which place it can be smelled.

The world is mutable only through :meth:`World.set_pose`, :meth:`World.add_object`
and :meth:`World.remove_object` (the paper's rearranging of the gas bottles), and
through the motion of objects given a velocity (:meth:`World.set_velocity`), which
:meth:`World.advance` carries forward to a time (the robot advances the world to
its clock before each look); each change is validated and invalidates the cached
scene.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from sensors.camera import CameraModel
from sensors.errors import (
    InvalidWorldError,
    ObjectOverlapError,
    PlaceInsideObjectError,
    UnknownObjectError,
    UnknownPlaceError,
)
from sensors.geometry import SceneGeometry, build_scene, cast
from sensors.objects import Obstacle, Place, Room, WorldObject
from sensors.paths import shortest_path

__all__ = ["MOTION_STEP", "World"]

Pose = tuple[float, float, float]

MOTION_STEP = 0.01
"""Spacing (m) of the points of a moving object's path checked for collisions."""


def _number(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidWorldError(f"{what} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InvalidWorldError(f"{what} must be finite, got {value!r}")
    return v


def _fold(x: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Unbounded straight-line coordinates folded into ``[lo, hi]`` (reflection at the bounds).

    Returns the folded coordinates and the sign (+1 or -1) of the velocity there.
    """
    span = hi - lo
    if span <= 0.0:
        return np.full_like(x, lo), np.ones_like(x)
    u = np.mod(x - lo, 2.0 * span)
    back = u > span
    return lo + np.where(back, 2.0 * span - u, u), np.where(back, -1.0, 1.0)


class World:
    """Rooms, places, obstacles and objects, with their open3d scene.

    Parameters
    ----------
    rooms : sequence of Room
        At least one room; places must lie inside one.
    places : sequence of Place
        Named robot poses.
    objects : sequence of WorldObject
        The perceivable objects (ground truth).
    obstacles : sequence of Obstacle
        Things that block sight and motion but are never perceived.
    robot_radius : float
        Clearance a place needs from every object and obstacle (m).

    Raises
    ------
    ObjectOverlapError
        Two objects (or an object and an obstacle) overlap.
    PlaceInsideObjectError
        A place is inside an object or obstacle (closer than ``robot_radius``)
        or outside every room.
    InvalidWorldError
        Repeated names, no room, or an object outside every room.
    """

    def __init__(
        self,
        rooms: Sequence[Room],
        places: Sequence[Place] = (),
        objects: Sequence[WorldObject] = (),
        obstacles: Sequence[Obstacle] = (),
        robot_radius: float = 0.2,
    ) -> None:
        if not rooms:
            raise InvalidWorldError("a world needs at least one room")
        self.rooms: tuple[Room, ...] = tuple(rooms)
        self.robot_radius = float(robot_radius)
        self._places: dict[str, Place] = {}
        self._objects: dict[str, WorldObject] = {}
        self._obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self._scene: SceneGeometry | None = None
        self._velocities: dict[str, np.ndarray] = {}
        self._time = 0.0
        self._check_names([r.name for r in self.rooms], "room")
        self._check_names([o.name for o in self._obstacles], "obstacle")
        for ob in self._obstacles:
            if not any(r.contains(np.array([ob.x, ob.y])) for r in self.rooms):
                raise InvalidWorldError(f"obstacle {ob.name!r} is outside every room")
        for obj in objects:
            self.add_object(obj)
        for p in places:
            self.add_place(p)

    def __getstate__(self) -> dict[str, object]:
        state = dict(self.__dict__)
        state["_scene"] = None  # open3d scenes do not pickle; rebuilt on first use
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)

    # ------------------------------------------------------------- contents
    @staticmethod
    def _check_names(names: Iterable[str], what: str) -> None:
        seen: set[str] = set()
        for n in names:
            if n in seen:
                raise InvalidWorldError(f"two {what}s are named {n!r}")
            seen.add(n)

    @property
    def objects(self) -> tuple[WorldObject, ...]:
        """The objects, in insertion order (their index is their scene order)."""
        return tuple(self._objects.values())

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The obstacles."""
        return self._obstacles

    @property
    def places(self) -> tuple[str, ...]:
        """The place names, in insertion order."""
        return tuple(self._places)

    def place(self, name: str) -> Place:
        """The place called ``name`` (:class:`UnknownPlaceError` otherwise)."""
        try:
            return self._places[name]
        except KeyError:
            raise UnknownPlaceError(
                f"unknown place {name!r}: the world's places are {', '.join(self._places)}"
            ) from None

    def object(self, name: str) -> WorldObject:
        """The object called ``name`` (:class:`UnknownObjectError` otherwise)."""
        try:
            return self._objects[name]
        except KeyError:
            raise UnknownObjectError(
                f"unknown object {name!r}: the world's objects are {', '.join(self._objects)}"
            ) from None

    def index_of(self, name: str) -> int:
        """Scene index of the object called ``name``."""
        self.object(name)
        return list(self._objects).index(name)

    def room_of(self, point: np.ndarray) -> Room | None:
        """The room containing a floor point, or ``None``."""
        for r in self.rooms:
            if r.contains(point):
                return r
        return None

    def place_pose(self, name: str) -> Pose:
        """``(x, y, theta)`` of a place; a place without heading faces its room's centre."""
        p = self.place(name)
        if p.theta is not None:
            return (p.x, p.y, p.theta)
        room = self.room_of(p.xy)
        c = room.center if room is not None else p.xy
        th = math.atan2(c[1] - p.y, c[0] - p.x) if np.linalg.norm(c - p.xy) > 1e-9 else 0.0
        return (p.x, p.y, th)

    def clearance(self, point: np.ndarray, ignore: str | None = None) -> float:
        """Distance from a floor point to the nearest object or obstacle footprint (m)."""
        best = math.inf
        for o in self._objects.values():
            if o.name == ignore:
                continue
            best = min(best, float(np.linalg.norm(point - o.xy)) - o.kind.footprint_radius)
        for ob in self._obstacles:
            best = min(best, ob.distance(point))
        return best

    def add_object(self, obj: WorldObject) -> None:
        """Add an object; :class:`ObjectOverlapError` if it overlaps anything."""
        if not isinstance(obj, WorldObject):
            raise InvalidWorldError(f"expected a WorldObject, got {obj!r}")
        if obj.name in self._objects:
            raise InvalidWorldError(f"two objects are named {obj.name!r}")
        self._validate_object(obj)
        for p in self._places.values():
            self._validate_place(p, only=obj)
        self._objects[obj.name] = obj
        self._scene = None

    def remove_object(self, name: str) -> WorldObject:
        """Remove and return the object called ``name``."""
        obj = self.object(name)
        del self._objects[name]
        self._velocities.pop(name, None)
        self._scene = None
        return obj

    def set_pose(self, name: str, x: float, y: float, yaw: float | None = None) -> WorldObject:
        """Move (and turn) an object, keeping its place in the scene order (and its velocity)."""
        old = self.object(name)
        new = old.moved(x, y, yaw)
        self._validate_object(new)
        for p in self._places.values():
            self._validate_place(p, only=new)
        self._objects[name] = new
        self._scene = None
        return new

    # -------------------------------------------------------------- motion
    @property
    def time(self) -> float:
        """The time (s) the moving objects have been advanced to (:meth:`advance`)."""
        return self._time

    @property
    def moving(self) -> tuple[str, ...]:
        """Names of the objects that have a velocity."""
        return tuple(self._velocities)

    def velocity(self, name: str) -> np.ndarray:
        """The velocity ``(vx, vy)`` of an object (m/s; zeros for an object at rest)."""
        self.object(name)
        v = self._velocities.get(name)
        return np.zeros(2) if v is None else v.copy()

    def set_velocity(self, name: str, vx: float, vy: float) -> None:
        """Give an object a constant floor velocity (m/s); ``(0, 0)`` stops it.

        From :attr:`time` on the object moves in a straight line at that
        velocity when the world is advanced (:meth:`advance`); see there how
        it meets walls, objects, obstacles and places.

        Raises
        ------
        UnknownObjectError
            No object is called ``name``.
        InvalidWorldError
            ``vx`` or ``vy`` is not a finite number (NaN, infinity, a string...).
        """
        self.object(name)
        v = np.array(
            [_number(vx, f"velocity of {name!r}: vx"), _number(vy, f"velocity of {name!r}: vy")]
        )
        if np.any(v != 0.0):
            self._velocities[name] = v
        else:
            self._velocities.pop(name, None)

    def advance(self, time: float) -> None:
        """Move every object that has a velocity on to ``time`` (s).

        Motion is a straight line at constant velocity (no friction). An
        object bounces off the walls of its room (the velocity component
        normal to the wall is reversed: the object stays inside the room).
        It stops, its velocity set to zero, at the last point of its path
        (checked every :data:`MOTION_STEP` metres) before it would overlap
        another object or an obstacle, or enter a place's footprint (the
        clearance a robot needs there: places stay free floor, so an object
        rolling towards a place stops short of it, as it would against the
        robot). Objects move one after the other, each against the others'
        new positions. Advancing to a time not after :attr:`time` changes
        nothing (the world does not run backwards; a second robot whose clock
        is behind sees the world as it is).

        Raises
        ------
        InvalidWorldError
            ``time`` is not a finite number.
        """
        t = _number(time, "World.advance: time")
        dt = t - self._time
        if dt <= 0.0:
            return
        moving = list(self._velocities)
        for name in moving:
            self._roll(name, dt)
        self._time = t
        if moving:
            self._scene = None

    def _roll(self, name: str, dt: float) -> None:
        obj = self._objects[name]
        v = self._velocities[name]
        r = obj.kind.footprint_radius
        room = self.room_of(obj.xy) or self.rooms[0]
        bounds = ((room.xmin + r, room.xmax - r), (room.ymin + r, room.ymax - r))
        n = max(1, math.ceil(float(np.linalg.norm(v)) * dt / MOTION_STEP))
        places = np.array([p.xy for p in self._places.values()]).reshape(-1, 2)
        last, signs = obj.xy, np.ones(2)
        for start in range(1, n + 1, 4096):  # in chunks: a long advance stays small in memory
            s = np.arange(start, min(n, start + 4095) + 1, dtype=np.float64) * (dt / n)
            raw = obj.xy[None, :] + s[:, None] * v[None, :]
            xs, sx = _fold(raw[:, 0], *bounds[0])
            ys, sy = _fold(raw[:, 1], *bounds[1])
            pts = np.stack([xs, ys], axis=1)
            free = self.clearances(pts, ignore=name) >= r
            if len(places):
                d = np.linalg.norm(pts[:, None, :] - places[None], axis=2)
                free &= np.all(d >= r + self.robot_radius, axis=1)
            if not free.all():
                k = int(np.argmin(free))
                if k > 0:
                    last = pts[k - 1]
                self._velocities.pop(name)
                break
            last = pts[-1]
            signs = np.array([sx[-1], sy[-1]])
        else:
            self._velocities[name] = v * signs  # reversed by each bounce off a wall
        self._objects[name] = obj.moved(float(last[0]), float(last[1]))

    def _validate_object(self, obj: WorldObject) -> None:
        r = obj.kind.footprint_radius
        if not any(room.contains(obj.xy, margin=r * 0.999) for room in self.rooms):
            raise InvalidWorldError(
                f"object {obj.name!r} at ({obj.x:.2f}, {obj.y:.2f}) is not inside any room"
            )
        for o in self._objects.values():
            if o.name == obj.name:
                continue
            d = float(np.linalg.norm(o.xy - obj.xy))
            if d < r + o.kind.footprint_radius:
                raise ObjectOverlapError(
                    f"object {obj.name!r} at ({obj.x:.2f}, {obj.y:.2f}) overlaps {o.name!r} at "
                    f"({o.x:.2f}, {o.y:.2f}): centres {d:.2f} m apart, footprints need "
                    f"{r + o.kind.footprint_radius:.2f} m"
                )
        for ob in self._obstacles:
            if ob.distance(obj.xy) < r:
                raise ObjectOverlapError(f"object {obj.name!r} overlaps obstacle {ob.name!r}")

    def add_place(self, place: Place) -> None:
        """Add a place; :class:`PlaceInsideObjectError` if it is not free floor."""
        if not isinstance(place, Place):
            raise InvalidWorldError(f"expected a Place, got {place!r}")
        if place.name in self._places:
            raise InvalidWorldError(f"two places are named {place.name!r}")
        self._validate_place(place)
        self._places[place.name] = place

    def _validate_place(self, place: Place, only: WorldObject | None = None) -> None:
        rr = self.robot_radius
        if only is None and not any(r.contains(place.xy, margin=0.0) for r in self.rooms):
            raise PlaceInsideObjectError(
                f"place {place.name!r} at ({place.x:.2f}, {place.y:.2f}) is outside every room"
            )
        objs = [only] if only is not None else list(self._objects.values())
        for o in objs:
            d = float(np.linalg.norm(o.xy - place.xy))
            if d < o.kind.footprint_radius + rr:
                raise PlaceInsideObjectError(
                    f"place {place.name!r} at ({place.x:.2f}, {place.y:.2f}) is inside object "
                    f"{o.name!r} (centres {d:.2f} m apart; the robot needs "
                    f"{o.kind.footprint_radius + rr:.2f} m)"
                )
        if only is None:
            for ob in self._obstacles:
                if ob.distance(place.xy) < rr:
                    raise PlaceInsideObjectError(
                        f"place {place.name!r} is inside obstacle {ob.name!r}"
                    )

    # --------------------------------------------------------------- scene
    def scene(self) -> SceneGeometry:
        """The open3d ray-casting scene (built on first use, rebuilt after changes)."""
        if self._scene is None:
            self._scene = build_scene(self.rooms, self.objects, self._obstacles)
        return self._scene

    def _first_hit(self, eye: np.ndarray, target: np.ndarray) -> tuple[int, float, float]:
        v = target - eye
        dist = float(np.linalg.norm(v))
        ray = np.concatenate([eye, v / dist])[None]
        ids, t, _ = cast(self.scene(), ray)
        return int(ids[0]), float(t[0]), dist

    def side_visible_from(
        self,
        position: Sequence[float] | np.ndarray,
        direction: float,
        place: str,
        *,
        radius: float,
        height: float,
        camera: CameraModel | None = None,
        min_facing: float = 0.3,
        max_range: float = 8.0,
    ) -> bool:
        """Whether a patch on an object's side facing ``direction`` is visible from ``place``.

        Works from an *estimated* position (a percept's), so a planner can ask
        "if the mark were on this side, could I see it from there" without
        ground truth (paper §4, ``mark-visible-from``). The patch is taken at
        ``position + radius * (cos, sin)(direction)`` and height ``height``; it
        is visible when it faces the camera (cosine at least ``min_facing``),
        lies within ``max_range`` and the first surface hit by the ray from the
        camera to it is within ``radius`` of the patch (the object itself, not
        something in front of it). The camera is assumed to be aimed at the
        object (the paper's ``look-at``).
        """
        cam = camera or CameraModel()
        p = np.asarray(position, dtype=float)[:2]
        x, y, _ = self.place_pose(place)
        eye = np.array([x, y, cam.mount_height])
        n = np.array([math.cos(direction), math.sin(direction), 0.0])
        patch = np.array([p[0], p[1], height]) + radius * n
        v = eye - patch
        dist = float(np.linalg.norm(v))
        if dist > max_range or float(np.dot(v / dist, n)) < min_facing:
            return False
        gid, t, d = self._first_hit(eye, patch)
        return gid >= 0 and t > d - max(radius, 0.05)

    def mark_visible_from(
        self, obj: str, place: str, camera: CameraModel | None = None, min_facing: float = 0.3
    ) -> bool:
        """Whether ``obj``'s true mark can be seen from ``place`` (False without a mark).

        Ground truth, for scoring and for building a scenario's background
        knowledge; from percepts use :meth:`side_visible_from`.
        """
        o = self.object(obj)
        c = o.mark_center()
        d = o.mark_direction()
        if c is None or d is None:
            return False
        return self.side_visible_from(
            o.xy,
            d,
            place,
            radius=float(np.linalg.norm(c[:2] - o.xy)),
            height=float(c[2]),
            camera=camera,
            min_facing=min_facing,
        )

    def visible_from(
        self, obj: str, place: str, camera: CameraModel | None = None, min_fraction: float = 0.3
    ) -> bool:
        """Whether ``obj`` is (mostly) visible from ``place`` with the camera aimed at it.

        Casts rays to a 5 x 5 grid of points on the object's silhouette facing the
        place; visible when at least ``min_fraction`` of them first hit the
        object (the hidden ball of setup (c1) is not visible from the start).
        """
        cam = camera or CameraModel()
        o = self.object(obj)
        i = self.index_of(obj)
        x, y, _ = self.place_pose(place)
        eye = np.array([x, y, cam.mount_height])
        to = o.xy - eye[:2]
        dist = float(np.linalg.norm(to))
        if dist > 8.0:
            return False
        u = to / dist
        side = np.array([-u[1], u[0]])
        r, h = 0.9 * o.kind.footprint_radius, o.kind.height
        if o.kind.primitive == "cup":
            r = 0.9 * o.kind.radius
        targets = []
        for a in np.linspace(-0.8, 0.8, 5):
            for b in np.linspace(0.1, 0.9, 5):
                xy = o.xy + a * r * side
                targets.append(np.array([xy[0], xy[1], b * h]))
        pts = np.array(targets)
        dirs = pts - eye
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        rays = np.concatenate([np.broadcast_to(eye, dirs.shape), dirs], axis=1)
        ids, _, _ = cast(self.scene(), rays)
        geo = self.scene()
        hit = geo.object_of[ids] == i
        return bool(hit.mean() >= min_fraction)

    def side_table(
        self,
        position: Sequence[float] | np.ndarray,
        *,
        radius: float,
        height: float,
        n_sides: int = 8,
        places: Sequence[str] | None = None,
        camera: CameraModel | None = None,
        min_facing: float = 0.3,
    ) -> dict[str, tuple[bool, ...]]:
        """For each place, which of ``n_sides`` sides of an object are visible from it.

        Side ``k`` faces the world direction ``2πk / n_sides``. This is the
        planner's ``mark-visible-from`` background knowledge (paper §4): built
        from an estimated position (a percept's), one ray per (side, place).
        """
        if n_sides < 1:
            raise InvalidWorldError(f"n_sides must be >= 1, got {n_sides}")
        dirs = [2.0 * math.pi * k / n_sides for k in range(n_sides)]
        return {
            p: tuple(
                self.side_visible_from(
                    position,
                    d,
                    p,
                    radius=radius,
                    height=height,
                    camera=camera,
                    min_facing=min_facing,
                )
                for d in dirs
            )
            for p in (self.places if places is None else places)
        }

    def mark_table(self, camera: CameraModel | None = None) -> dict[tuple[str, str], bool]:
        """``(object, place) -> mark visible`` for every marked object (ground truth)."""
        return {
            (o.name, p): self.mark_visible_from(o.name, p, camera)
            for o in self.objects
            if o.mark is not None
            for p in self.places
        }

    def visibility_table(self, camera: CameraModel | None = None) -> dict[tuple[str, str], bool]:
        """``(object, place) -> visible`` for every object and place (ground truth)."""
        return {
            (o.name, p): self.visible_from(o.name, p, camera)
            for o in self.objects
            for p in self.places
        }

    def places_within(
        self, position: Sequence[float] | np.ndarray, distance: float
    ) -> tuple[str, ...]:
        """The places within ``distance`` of a floor point, nearest first.

        With a percept's estimated position and ``enose_range`` plus the
        object's radius, these are the places from which it can be smelled.
        """
        p = np.asarray(position, dtype=float)[:2]
        d = {n: float(np.linalg.norm(self.place(n).xy - p)) for n in self.places}
        return tuple(sorted((n for n in d if d[n] <= distance), key=lambda n: d[n]))

    def smellable_from(self, obj: str, place: str, enose_range: float = 0.4) -> bool:
        """Whether the e-nose can sample ``obj`` from ``place`` (surface within range)."""
        o = self.object(obj)
        p = self.place(place)
        return float(np.linalg.norm(o.xy - p.xy)) - o.kind.footprint_radius <= enose_range

    # ---------------------------------------------------------------- paths
    def clearances(self, pts: np.ndarray, ignore: str | None = None) -> np.ndarray:
        """Clearance of many floor points, shape (n, 2) (``-inf`` outside every room).

        ``ignore`` names an object to leave out (the one whose room is asked for).
        """
        best = np.full(len(pts), np.inf)
        others = [o for o in self._objects.values() if o.name != ignore]
        if others:
            centres = np.array([o.xy for o in others])
            radii = np.array([o.kind.footprint_radius for o in others])
            d = np.linalg.norm(pts[:, None, :] - centres[None], axis=2) - radii[None]
            best = np.minimum(best, d.min(axis=1))
        for ob in self._obstacles:
            c, s = math.cos(ob.yaw), math.sin(ob.yaw)
            dx, dy = pts[:, 0] - ob.x, pts[:, 1] - ob.y
            lx, ly = c * dx + s * dy, -s * dx + c * dy
            ex = np.maximum(np.abs(lx) - ob.size[0] / 2, 0.0)
            ey = np.maximum(np.abs(ly) - ob.size[1] / 2, 0.0)
            best = np.minimum(best, np.hypot(ex, ey))
        inside = np.zeros(len(pts), dtype=bool)
        for r in self.rooms:
            inside |= (
                (pts[:, 0] >= r.xmin)
                & (pts[:, 0] <= r.xmax)
                & (pts[:, 1] >= r.ymin)
                & (pts[:, 1] <= r.ymax)
            )
        return np.where(inside, best, -np.inf)

    def path(
        self,
        start: Sequence[float] | np.ndarray,
        goal: Sequence[float] | np.ndarray,
        radius: float | None = None,
        resolution: float = 0.1,
    ) -> list[np.ndarray] | None:
        """A collision-free path between two floor points (:func:`sensors.paths.shortest_path`)."""
        return shortest_path(self, start, goal, radius, resolution)
