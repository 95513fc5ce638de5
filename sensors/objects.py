"""The things in the simulated world: object kinds, objects, marks, places, rooms.

Paper §5 ("Experimental Evaluation"): Pippi worked in rooms with garbage cans,
gas bottles, cups, balls and boxes; some objects carried a mark on one side
(a white mark on a gas bottle, a mark on a red ball) and some smelled (cups
with different substances). These are plain frozen values; the
:class:`~sensors.world.World` holds them and builds the open3d meshes.

Conventions: metres and radians, a right-handed world frame with ``z`` up and
the floor at ``z = 0``; an object's ``(x, y)`` is the centre of its footprint
and ``yaw`` its heading about ``z``. A mark's ``angle`` is measured from the
object's yaw, so turning the object turns the mark with it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from sensors.errors import InvalidWorldError, UnknownKindError

__all__ = [
    "COLORS",
    "KINDS",
    "Mark",
    "ObjectKind",
    "Obstacle",
    "Place",
    "Room",
    "WorldObject",
    "get_kind",
    "register_kind",
]

PRIMITIVES = ("cylinder", "sphere", "box", "cup")

COLORS: Mapping[str, tuple[float, float, float]] = MappingProxyType(
    {
        "green": (0.13, 0.62, 0.25),
        "red": (0.85, 0.12, 0.12),
        "blue": (0.15, 0.3, 0.85),
        "white": (0.97, 0.97, 0.97),
        "yellow": (0.95, 0.85, 0.1),
        "orange": (0.98, 0.55, 0.1),
        "olive": (0.5, 0.55, 0.15),
        "cyan": (0.1, 0.8, 0.85),
        "gray": (0.55, 0.55, 0.55),
        "black": (0.1, 0.1, 0.1),
        "brown": (0.55, 0.35, 0.18),
        "purple": (0.55, 0.2, 0.7),
    }
)
"""Colour words the pictures know (RGB in [0, 1]); other words draw gray."""


def _atom(value: object, what: str) -> str:
    if not isinstance(value, str) or not value or any(c.isspace() or c in '();"' for c in value):
        raise InvalidWorldError(f"{what} must be a non-empty word without spaces, got {value!r}")
    return value


def _finite(value: object, what: str, positive: bool = False) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidWorldError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(v) or (positive and v <= 0.0):
        kind = "a finite number > 0" if positive else "a finite number"
        raise InvalidWorldError(f"{what} must be {kind}, got {value!r}")
    return v


@dataclass(frozen=True, slots=True)
class ObjectKind:
    """A kind of object: its shape word and its geometry.

    Parameters
    ----------
    name : str
        The shape word the camera reports (``"garbage-can"``, ``"cup"``...).
    primitive : {"cylinder", "sphere", "box", "cup"}
        The mesh: an upright cylinder, a sphere resting on the floor, a box,
        or a cup (a cylinder with a handle).
    radius : float
        Cylinder / sphere / cup radius (m); ignored for boxes.
    height : float
        Height (m); for spheres it is ``2 * radius``.
    size : tuple of float
        Box extents ``(lx, ly, lz)`` (m); only for boxes.
    mark_size : tuple of float
        Default width and height of a mark patch on this kind (m).
    mark_height : float
        Height of the mark's centre as a fraction of the object's height.
    """

    name: str
    primitive: str
    radius: float = 0.1
    height: float = 0.2
    size: tuple[float, float, float] = (0.3, 0.3, 0.3)
    mark_size: tuple[float, float] = (0.1, 0.1)
    mark_height: float = 0.55

    def __post_init__(self) -> None:
        _atom(self.name, "object kind name")
        if self.primitive not in PRIMITIVES:
            raise InvalidWorldError(
                f"kind {self.name!r}: primitive must be one of {PRIMITIVES}, got {self.primitive!r}"
            )
        _finite(self.radius, f"kind {self.name!r} radius", positive=True)
        _finite(self.height, f"kind {self.name!r} height", positive=True)
        if len(self.size) != 3:
            raise InvalidWorldError(f"kind {self.name!r}: size must be (lx, ly, lz)")
        for s in (*self.size, *self.mark_size):
            _finite(s, f"kind {self.name!r} size", positive=True)
        if not 0.0 < self.mark_height < 1.0:
            raise InvalidWorldError(f"kind {self.name!r}: mark_height must be in (0, 1)")
        if self.primitive == "sphere":
            object.__setattr__(self, "height", 2.0 * float(self.radius))
        if self.primitive == "box":
            object.__setattr__(self, "height", float(self.size[2]))

    @property
    def footprint_radius(self) -> float:
        """Radius of the circle that covers the object's footprint (m)."""
        if self.primitive == "box":
            return 0.5 * math.hypot(self.size[0], self.size[1])
        if self.primitive == "cup":
            return self.radius * 1.5  # the handle sticks out
        return self.radius

    @property
    def surface_bias(self) -> float:
        """How far the mean of the visible surface points sits in front of the axis (m).

        For a cylinder or sphere seen by a pinhole camera the visible points are
        spread uniformly across the projected width, so their mean lies
        ``(π/4)·r`` in front of the axis. For a box, half the mean half-extent
        is used (it depends on the view; a model of the box would do better).
        """
        if self.primitive == "box":
            return 0.25 * (self.size[0] + self.size[1]) * 0.5
        return math.pi / 4.0 * self.radius

    @property
    def projected_area(self) -> float:
        """Approximate silhouette area seen from the side (m²)."""
        if self.primitive == "sphere":
            return math.pi * self.radius**2
        if self.primitive == "box":
            return 0.5 * (self.size[0] + self.size[1]) * self.size[2]
        return 2.0 * self.radius * self.height


_KINDS: dict[str, ObjectKind] = {
    k.name: k
    for k in (
        ObjectKind("garbage-can", "cylinder", radius=0.2, height=0.6, mark_size=(0.16, 0.18)),
        ObjectKind("gas-bottle", "cylinder", radius=0.12, height=0.7, mark_size=(0.12, 0.16)),
        ObjectKind("cup", "cup", radius=0.045, height=0.1, mark_size=(0.04, 0.04)),
        ObjectKind("ball", "sphere", radius=0.1, mark_size=(0.09, 0.09), mark_height=0.5),
        ObjectKind("box", "box", size=(0.4, 0.3, 0.3), mark_size=(0.15, 0.15)),
    )
}
KINDS: Mapping[str, ObjectKind] = MappingProxyType(_KINDS)
"""The registered kinds, by name (the paper's five plus any user-defined)."""


def register_kind(kind: ObjectKind) -> ObjectKind:
    """Register a user-defined kind so objects may name it; returns ``kind``."""
    if not isinstance(kind, ObjectKind):
        raise InvalidWorldError(f"register_kind expects an ObjectKind, got {kind!r}")
    _KINDS[kind.name] = kind
    return kind


def get_kind(kind: str | ObjectKind) -> ObjectKind:
    """The kind named ``kind`` (or ``kind`` itself); :class:`UnknownKindError` otherwise."""
    if isinstance(kind, ObjectKind):
        return kind
    try:
        return _KINDS[kind]
    except (KeyError, TypeError):
        raise UnknownKindError(
            f"unknown object kind {kind!r}: known kinds are {', '.join(sorted(_KINDS))} "
            "(define more with sensors.objects.register_kind(ObjectKind(...)))"
        ) from None


@dataclass(frozen=True, slots=True)
class Mark:
    """A mark on one side of an object (its own thin mesh, hence its own geometry id).

    Parameters
    ----------
    angle : float
        Direction of the mark's outward normal, relative to the object's yaw (rad).
    color : str
        The mark's colour word (the paper's white mark).
    width, height : float, optional
        Patch size (m); the kind's ``mark_size`` when omitted.
    """

    angle: float = 0.0
    color: str = "white"
    width: float | None = None
    height: float | None = None

    def __post_init__(self) -> None:
        _finite(self.angle, "mark angle")
        _atom(self.color, "mark color")
        for s in (self.width, self.height):
            if s is not None:
                _finite(s, "mark size", positive=True)


@dataclass(frozen=True, slots=True)
class WorldObject:
    """One physical object with its ground truth.

    Parameters
    ----------
    name : str
        Ground-truth name (``"cup_1"``); never shown to the anchoring layer.
    kind : ObjectKind or str
        The kind (a registered name is looked up).
    x, y : float
        Footprint centre (m).
    yaw : float
        Heading (rad).
    color : str
        Colour word.
    mark : Mark, optional
        A mark on one side.
    odor : str, optional
        What the object smells of (``"ethanol"``); ``None`` for odourless things.
    attributes : mapping of str to str, optional
        Any other ground-truth property, by the vocabulary's name (``{"mass":
        "heavy"}``): what a sensor declared as data reads
        (:class:`sensors.data_sensor.DataSensor`).
    """

    name: str
    kind: ObjectKind
    x: float
    y: float
    yaw: float = 0.0
    color: str = "gray"
    mark: Mark | None = None
    odor: str | None = None
    attributes: Mapping[str, str] = field(default_factory=dict, hash=False)

    if TYPE_CHECKING:  # the generated __init__ also takes a registered kind's name

        def __init__(
            self,
            name: str,
            kind: ObjectKind | str,
            x: float,
            y: float,
            yaw: float = 0.0,
            color: str = "gray",
            mark: Mark | None = None,
            odor: str | None = None,
            attributes: Mapping[str, str] | None = None,
        ) -> None: ...

    def __post_init__(self) -> None:
        _atom(self.name, "object name")
        object.__setattr__(self, "kind", get_kind(self.kind))
        object.__setattr__(self, "x", _finite(self.x, f"object {self.name!r} x"))
        object.__setattr__(self, "y", _finite(self.y, f"object {self.name!r} y"))
        object.__setattr__(self, "yaw", _finite(self.yaw, f"object {self.name!r} yaw"))
        _atom(self.color, f"object {self.name!r} color")
        if self.odor is not None:
            _atom(self.odor, f"object {self.name!r} odor")
        attrs = dict(self.attributes or {})
        for key, value in attrs.items():
            _atom(key, f"object {self.name!r} attribute name")
            _atom(value, f"object {self.name!r} attribute {key!r}")
        object.__setattr__(self, "attributes", attrs)  # a plain dict: worlds are pickled
        if self.mark is not None and not isinstance(self.mark, Mark):
            raise InvalidWorldError(f"object {self.name!r}: mark must be a Mark, got {self.mark!r}")

    @property
    def xy(self) -> np.ndarray:
        """Footprint centre as an array ``(x, y)``."""
        return np.array([self.x, self.y])

    @property
    def center(self) -> np.ndarray:
        """Centre of the object's volume ``(x, y, z)``."""
        return np.array([self.x, self.y, 0.5 * self.kind.height])

    def attribute(self, name: str) -> str | None:
        """The ground truth of property ``name``: ``shape``, ``color``, ``odor`` or an attribute."""
        if name == "shape":
            return self.kind.name
        if name in ("color", "odor"):
            return str(getattr(self, name)) if getattr(self, name) is not None else None
        return self.attributes.get(name)

    def mark_direction(self) -> float | None:
        """World-frame direction of the mark's outward normal (rad), or ``None``."""
        return None if self.mark is None else self.yaw + self.mark.angle

    def mark_size(self) -> tuple[float, float]:
        """Width and height of the mark patch (m)."""
        w, h = self.kind.mark_size
        if self.mark is not None:
            w = self.mark.width if self.mark.width is not None else w
            h = self.mark.height if self.mark.height is not None else h
        return w, h

    def surface_point(self, direction: float, z: float | None = None) -> np.ndarray:
        """The point of the object's side surface in world direction ``direction``."""
        k = self.kind
        zz = k.mark_height * k.height if z is None else z
        if k.primitive == "box":
            lx, ly = k.size[0] / 2, k.size[1] / 2
            local = direction - self.yaw
            c, s = math.cos(local), math.sin(local)
            t = min(
                lx / abs(c) if abs(c) > 1e-9 else math.inf,
                ly / abs(s) if abs(s) > 1e-9 else math.inf,
            )
            r = t
        elif k.primitive == "sphere":
            dz = zz - k.radius
            r = math.sqrt(max(k.radius**2 - dz**2, 0.0))
        else:
            r = k.radius
        return np.array([self.x + r * math.cos(direction), self.y + r * math.sin(direction), zz])

    def mark_center(self) -> np.ndarray | None:
        """World position of the mark's centre, or ``None`` without a mark."""
        d = self.mark_direction()
        return None if d is None else self.surface_point(d)

    def moved(self, x: float, y: float, yaw: float | None = None) -> WorldObject:
        """A copy at another pose (the mark turns with the object)."""
        return WorldObject(
            self.name,
            self.kind,
            x,
            y,
            self.yaw if yaw is None else yaw,
            self.color,
            self.mark,
            self.odor,
            dict(self.attributes),
        )


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A box-shaped obstacle (a table, a shelf): blocks sight and motion, is never perceived."""

    name: str
    x: float
    y: float
    size: tuple[float, float, float] = (1.0, 0.5, 0.8)
    yaw: float = 0.0
    color: str = "gray"

    def __post_init__(self) -> None:
        _atom(self.name, "obstacle name")
        _finite(self.x, f"obstacle {self.name!r} x")
        _finite(self.y, f"obstacle {self.name!r} y")
        _finite(self.yaw, f"obstacle {self.name!r} yaw")
        if len(self.size) != 3:
            raise InvalidWorldError(f"obstacle {self.name!r}: size must be (lx, ly, lz)")
        for s in self.size:
            _finite(s, f"obstacle {self.name!r} size", positive=True)

    def distance(self, point: np.ndarray) -> float:
        """Distance from a floor point to the obstacle's footprint (0 inside)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = float(point[0]) - self.x, float(point[1]) - self.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex = max(abs(lx) - self.size[0] / 2, 0.0)
        ey = max(abs(ly) - self.size[1] / 2, 0.0)
        return math.hypot(ex, ey)


@dataclass(frozen=True, slots=True)
class Place:
    """A named robot pose (the paper's ``r1_1``, ``r1_2``...).

    ``theta`` is the heading the robot takes on arrival; ``None`` means "face
    the centre of the room the place is in".
    """

    name: str
    x: float
    y: float
    theta: float | None = None

    def __post_init__(self) -> None:
        _atom(self.name, "place name")
        _finite(self.x, f"place {self.name!r} x")
        _finite(self.y, f"place {self.name!r} y")
        if self.theta is not None:
            _finite(self.theta, f"place {self.name!r} theta")

    @property
    def xy(self) -> np.ndarray:
        """Position as an array ``(x, y)``."""
        return np.array([self.x, self.y])


@dataclass(frozen=True, slots=True)
class Room:
    """An axis-aligned rectangular room; its walls are drawn and (optionally) cast."""

    name: str
    xmin: float
    ymin: float
    xmax: float
    ymax: float
    walls: bool = True
    wall_height: float = 1.0

    def __post_init__(self) -> None:
        _atom(self.name, "room name")
        for v, w in (
            (self.xmin, "xmin"),
            (self.ymin, "ymin"),
            (self.xmax, "xmax"),
            (self.ymax, "ymax"),
        ):
            _finite(v, f"room {self.name!r} {w}")
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise InvalidWorldError(f"room {self.name!r}: need xmax > xmin and ymax > ymin")

    def contains(self, point: np.ndarray, margin: float = 0.0) -> bool:
        """True when the floor point lies inside the room, ``margin`` from the walls."""
        x, y = float(point[0]), float(point[1])
        return (
            self.xmin + margin <= x <= self.xmax - margin
            and self.ymin + margin <= y <= self.ymax - margin
        )

    @property
    def center(self) -> np.ndarray:
        """The room's centre ``(x, y)``."""
        return np.array([(self.xmin + self.xmax) / 2, (self.ymin + self.ymax) / 2])
