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
fixes pose ``stamp``.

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

__all__ = ["Odometry", "PoseFix", "RelativeMeasurement"]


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
