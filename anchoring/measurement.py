"""What a robot measures relative to itself: detections, odometry and pose fixes.

A real robot does not see where an object is in the world. Its detector
measures the object *relative to the robot* (a range and a bearing in the
robot's frame, with a covariance), its wheels measure how far it moved between
two of its poses (odometry, in the frame of the pose it started from), and a
self-localization system now and then fixes the pose in the map. The world
position of an object is then an estimate through the robot's uncertain pose,
which :class:`belief.localization.PoseGraph` makes (issue 12; paper §5: some
failures came from bad self-localization).

Every measurement is stamped with the robot pose it belongs to. The robot
numbers its poses ``0, 1, 2, ...`` (one more after every motion), so an
:class:`Odometry` step goes from pose ``start`` to pose ``start + 1``, a
:class:`RelativeMeasurement` is taken at pose ``pose`` and a :class:`PoseFix`
fixes pose ``stamp``. A :class:`FieldOfView` says what a look could have shown
(the camera's cone from the believed pose, cut by the walls and furniture of the
robot's map): an object there that the look did not report was missed or is gone.

Angles are in radians, wrapped to ``[-pi, pi)``; lengths in metres. The
bearing-range covariance is ordered ``(bearing, range)``, as gtsam's
``BearingRange`` is. Bad values raise :class:`InvalidMeasurementError`
naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from anchoring._checks import checked_covariance
from anchoring._typing import FloatArray
from anchoring.errors import InvalidMeasurementError

__all__ = ["FieldOfView", "Odometry", "PoseFix", "RelativeMeasurement"]


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


def _stamp(what: str, raw: object) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int | np.integer) or int(raw) < 0:
        raise InvalidMeasurementError(f"{what}: pose stamp must be an integer >= 0, got {raw!r}")
    return int(raw)


def _number(what: str, raw: object) -> float:
    try:
        v = float(raw)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidMeasurementError(f"{what} is not a number: {raw!r}") from None
    if not math.isfinite(v):
        raise InvalidMeasurementError(f"{what} is not finite: {raw!r}")
    return v


def _pose(what: str, raw: object) -> FloatArray:
    try:
        arr = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidMeasurementError(f"{what} is not numeric: {raw!r}") from None
    if arr.shape != (3,):
        raise InvalidMeasurementError(f"{what} must be (x, y, theta), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidMeasurementError(f"{what} is not finite: {arr.tolist()}")
    arr[2] = _wrap(float(arr[2]))
    arr.flags.writeable = False
    return arr


def _eq(a: FloatArray, b: FloatArray) -> bool:
    return a.shape == b.shape and bool(np.array_equal(a, b))


@dataclass(frozen=True, slots=True, eq=False, init=False)
class RelativeMeasurement:
    """An object's position measured from the robot: bearing and range in the robot frame.

    Parameters
    ----------
    bearing : float
        Angle from the robot's heading to the object (rad, counter-clockwise).
    range : float
        Distance from the robot's centre to the object (m, > 0).
    covariance : array_like, shape (2, 2)
        Covariance of ``(bearing, range)`` (rad^2, rad m, m^2).
    pose : int
        The stamp of the robot pose the measurement was taken from.

    Raises
    ------
    InvalidMeasurementError
        A value that is not finite, a range <= 0, a covariance that is not
        symmetric positive definite, or a bad stamp.
    """

    bearing: float
    range: float
    covariance: FloatArray
    pose: int

    def __init__(self, bearing: float, range: float, covariance: npt.ArrayLike, pose: int) -> None:
        what = "relative measurement"
        r = _number(f"{what}: range", range)
        if r <= 0.0:
            raise InvalidMeasurementError(f"{what}: range must be > 0, got {r}")
        object.__setattr__(self, "bearing", _wrap(_number(f"{what}: bearing", bearing)))
        object.__setattr__(self, "range", r)
        object.__setattr__(
            self, "covariance", checked_covariance(covariance, 2, what, InvalidMeasurementError)
        )
        object.__setattr__(self, "pose", _stamp(what, pose))

    def point(self) -> FloatArray:
        """The measured position in the robot frame, ``(x forward, y left)``."""
        return np.array([self.range * math.cos(self.bearing), self.range * math.sin(self.bearing)])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RelativeMeasurement):
            return NotImplemented
        return (
            self.bearing == other.bearing
            and self.range == other.range
            and _eq(self.covariance, other.covariance)
            and self.pose == other.pose
        )

    def __hash__(self) -> int:
        return hash((self.bearing, self.range, self.pose))

    def __repr__(self) -> str:
        sd = np.sqrt(np.diag(self.covariance))
        return (
            f"RelativeMeasurement(bearing={self.bearing:.4f}+-{sd[0]:.4f}, "
            f"range={self.range:.3f}+-{sd[1]:.3f}, pose={self.pose})"
        )


@dataclass(frozen=True, slots=True, eq=False, init=False)
class Odometry:
    """The robot's measured motion from pose ``start`` to pose ``start + 1``.

    Parameters
    ----------
    start : int
        The stamp of the pose the motion started from.
    delta : array_like, shape (3,)
        ``(dx, dy, dtheta)``: the end pose in the frame of the start pose
        (gtsam's ``Pose2.between``).
    covariance : array_like, shape (3, 3)
        Covariance of ``delta`` (m^2, rad^2).
    """

    start: int
    delta: FloatArray
    covariance: FloatArray

    def __init__(self, start: int, delta: npt.ArrayLike, covariance: npt.ArrayLike) -> None:
        object.__setattr__(self, "start", _stamp("odometry", start))
        object.__setattr__(self, "delta", _pose("odometry: delta", delta))
        object.__setattr__(
            self,
            "covariance",
            checked_covariance(covariance, 3, "odometry", InvalidMeasurementError),
        )

    @property
    def end(self) -> int:
        """The stamp of the pose the motion ended at."""
        return self.start + 1

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Odometry):
            return NotImplemented
        return (
            self.start == other.start
            and _eq(self.delta, other.delta)
            and _eq(self.covariance, other.covariance)
        )

    def __hash__(self) -> int:
        return hash((self.start, tuple(self.delta.tolist())))

    def __repr__(self) -> str:
        return f"Odometry({self.start}->{self.end}, delta={np.round(self.delta, 4).tolist()})"


@dataclass(frozen=True, slots=True, eq=False, init=False)
class PoseFix:
    """A self-localization fix: the pose ``stamp`` in the map frame, with its covariance.

    Parameters
    ----------
    stamp : int
        The pose it fixes.
    pose : array_like, shape (3,)
        ``(x, y, theta)`` in the map frame.
    covariance : array_like, shape (3, 3)
        Its covariance (m^2, rad^2).
    """

    stamp: int
    pose: FloatArray
    covariance: FloatArray

    def __init__(self, stamp: int, pose: npt.ArrayLike, covariance: npt.ArrayLike) -> None:
        object.__setattr__(self, "stamp", _stamp("pose fix", stamp))
        object.__setattr__(self, "pose", _pose("pose fix: pose", pose))
        object.__setattr__(
            self,
            "covariance",
            checked_covariance(covariance, 3, "pose fix", InvalidMeasurementError),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PoseFix):
            return NotImplemented
        return (
            self.stamp == other.stamp
            and _eq(self.pose, other.pose)
            and _eq(self.covariance, other.covariance)
        )

    def __hash__(self) -> int:
        return hash((self.stamp, tuple(self.pose.tolist())))

    def __repr__(self) -> str:
        return f"PoseFix({self.stamp}, pose={np.round(self.pose, 4).tolist()})"


@dataclass(frozen=True, init=False, eq=False)
class FieldOfView:
    """What one look could have shown: the camera's cone from a pose, cut by the robot's map.

    A real robot knows its camera (the horizontal field of view, the range it
    detects objects at) and its map (the walls of the room it is in, the
    furniture). An object estimated inside the cone, in front of the walls and
    not behind a piece of furniture, that the look did not report was missed
    (a detector's false negative) or is not there any more:
    :class:`belief.association.TrackedMemory` counts such looks against the
    object's existence (issue 12). A percept placed behind the walls cannot
    have been seen through them: a wrong position.

    Parameters
    ----------
    pose : array_like, shape (3,)
        The pose ``(x, y, theta)`` the look was taken from (the believed one).
    hfov : float
        The full horizontal field of view, radians, in ``(0, 2 pi]``.
    max_range : float
        The range (m) out to which the detector reports objects.
    region : (xmin, ymin, xmax, ymax), optional
        The walls around the robot (its room, axis-aligned): nothing beyond them is
        seen. ``None``: no walls in the map.
    occluders : sequence of (x, y, radius), optional
        Furniture from the map, as discs: an object behind one is not in view.
    """

    pose: FloatArray
    hfov: float
    max_range: float
    region: tuple[float, float, float, float] | None
    occluders: tuple[tuple[float, float, float], ...]

    def __init__(
        self,
        pose: npt.ArrayLike,
        hfov: float,
        max_range: float,
        region: tuple[float, float, float, float] | None = None,
        occluders: tuple[tuple[float, float, float], ...] = (),
    ) -> None:
        object.__setattr__(self, "pose", _pose("field of view: pose", pose))
        h = _number("field of view: hfov", hfov)
        if not 0.0 < h <= 2.0 * math.pi:
            raise InvalidMeasurementError(f"field of view: hfov must be in (0, 2 pi], got {h}")
        r = _number("field of view: max_range", max_range)
        if r <= 0.0:
            raise InvalidMeasurementError(f"field of view: max_range must be > 0, got {r}")
        object.__setattr__(self, "hfov", h)
        object.__setattr__(self, "max_range", r)
        if region is not None:
            if len(region) != 4:
                raise InvalidMeasurementError(
                    f"field of view: region must be (xmin, ymin, xmax, ymax), got {region!r}"
                )
            box = tuple(_number(f"field of view: region[{i}]", v) for i, v in enumerate(region))
            if not (box[2] > box[0] and box[3] > box[1]):
                raise InvalidMeasurementError(
                    f"field of view: region needs xmax > xmin and ymax > ymin, got {box}"
                )
            region = (box[0], box[1], box[2], box[3])
        object.__setattr__(self, "region", region)
        discs = []
        for i, o in enumerate(occluders):
            if len(o) != 3:
                raise InvalidMeasurementError(
                    f"field of view: occluder {i} must be (x, y, radius), got {o!r}"
                )
            x, y, rad = (_number(f"field of view: occluder {i}", v) for v in o)
            if rad <= 0.0:
                raise InvalidMeasurementError(
                    f"field of view: occluder {i} needs a radius > 0, got {rad}"
                )
            discs.append((x, y, rad))
        object.__setattr__(self, "occluders", tuple(discs))

    def within_walls(self, point: npt.ArrayLike, margin: float = 0.0) -> bool:
        """Whether a floor point lies inside :attr:`region`, or less than ``margin`` beyond it."""
        if self.region is None:
            return True
        x, y = (float(v) for v in np.asarray(point, dtype=np.float64)[:2])
        xmin, ymin, xmax, ymax = self.region
        return xmin - margin <= x <= xmax + margin and ymin - margin <= y <= ymax + margin

    def shows(
        self,
        point: npt.ArrayLike,
        *,
        angle_margin: float = 0.0,
        range_margin: float = 0.0,
        blockers: tuple[tuple[float, float, float], ...] = (),
        occlusion: bool = True,
    ) -> bool:
        """Whether an object at ``point`` would be in the image, well inside it.

        ``angle_margin`` (rad) and ``range_margin`` (m) keep away from the cone's
        edges (where a detector reports an object or not depending on how much of it
        is in the image), and from the walls; negative margins widen the cone instead
        (could a report placed at ``point`` come from this image at all?).
        ``blockers`` are discs ``(x, y, radius)`` that hide what is behind them, as
        the map's :attr:`occluders` do (``occlusion=False``: nothing is hidden).
        """
        xy = np.asarray(point, dtype=np.float64)[:2]
        d = xy - self.pose[:2]
        rng = float(np.hypot(d[0], d[1]))
        if not range_margin < rng <= self.max_range - range_margin:
            return False
        bearing = _wrap(math.atan2(d[1], d[0]) - float(self.pose[2]))
        if abs(bearing) > self.hfov / 2.0 - angle_margin:
            return False
        if self.region is not None:
            xmin, ymin, xmax, ymax = self.region
            m = range_margin
            if not (xmin + m <= xy[0] <= xmax - m and ymin + m <= xy[1] <= ymax - m):
                return False
        for ox, oy, rad in (*self.occluders, *blockers) if occlusion else ():
            o = np.array([ox, oy]) - self.pose[:2]
            along = float(o @ d) / rng
            if along <= 0.0 or along >= rng - rad:
                continue  # behind the robot, or not in front of the point
            across = abs(float(o[0] * d[1] - o[1] * d[0])) / rng
            if across < rad:
                return False
        return True

    def __repr__(self) -> str:
        return (
            f"FieldOfView(pose={np.round(self.pose, 3).tolist()}, hfov={self.hfov:.3f}, "
            f"max_range={self.max_range:g}, region={self.region})"
        )
