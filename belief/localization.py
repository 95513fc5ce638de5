"""Object positions carrying the robot's pose uncertainty: a pose graph fed by robot reports.

Issue 12: a detector reports objects *relative to the robot*, and the robot
knows its own pose only through odometry and occasional self-localization
fixes (paper §5: some failures of experiment d came from bad
self-localization). :class:`PoseGraph` is fed exactly those reports
(:mod:`anchoring.measurement`), each stamped with the robot pose it belongs to:

* :meth:`PoseGraph.moved` -- an :class:`~anchoring.measurement.Odometry` step
  (a ``BetweenFactorPose2`` with the step's covariance);
* :meth:`PoseGraph.localized` -- a :class:`~anchoring.measurement.PoseFix`
  (a prior factor on that pose);
* :meth:`PoseGraph.measured` -- a
  :class:`~anchoring.measurement.RelativeMeasurement` of the object the
  caller calls ``key`` (a ``BearingRangeFactor2D`` from the stamped pose).

It answers :meth:`PoseGraph.position` (the object's mean and marginal
covariance) and :meth:`~belief.landmarks.LandmarkMap.near` (the degree of
``near`` from the two objects' *joint* covariance, so the correlation through
a shared pose is counted). The graph is the library's one ISAM2 graph,
:class:`~belief.landmarks.LandmarkMap`, which this class extends with the
robot's pose stamps.

Keys are strings chosen by the caller (an association's track id, say). When
association later decides that two keys were one object, :meth:`merge
<belief.landmarks.LandmarkMap.merge>` moves one key's measurements onto the
other; :meth:`rename <belief.landmarks.LandmarkMap.rename>` and :meth:`drop
<belief.landmarks.LandmarkMap.drop>` re-key or forget one.

Feeding a :class:`sensors.SimulatedRobot` (or any robot with the same
reports)::

    graph = PoseGraph(robot.start_fix)
    report = robot.move_to("r1_2")
    graph.follow(robot.odometry)          # every step so far, once each
    if report.fix is not None:
        graph.localized(report.fix)
    for p in robot.look():
        if p.measurement is not None:
            graph.measured(track_id_of(p), p.measurement)
    graph.near("can", "ball")
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from anchoring._typing import FloatArray
from anchoring.measurement import Odometry, PoseFix, RelativeMeasurement
from belief.errors import BeliefError, PoseStampError
from belief.landmarks import LandmarkMap

__all__ = ["PoseGraph"]


class PoseGraph(LandmarkMap):
    """Robot poses and object positions from a robot's stamped reports (gtsam ISAM2).

    Parameters
    ----------
    start : PoseFix
        The first pose the graph knows (its stamp is the robot's number for
        it; a simulated robot's :attr:`~sensors.SimulatedRobot.start_fix` is
        stamp 0).

    Notes
    -----
    Odometry must come in order, one step per pose (a gap raises
    :class:`~belief.errors.PoseStampError`: without the step the poses after
    it would float free). Measurements and fixes may refer to any pose the
    graph already has, also an earlier one.
    """

    def __init__(self, start: PoseFix) -> None:
        if not isinstance(start, PoseFix):
            raise BeliefError(f"a PoseGraph starts from a PoseFix, got {type(start).__name__}")
        x, y, th = (float(v) for v in start.pose)
        super().__init__((x, y, th), pose_covariance=start.covariance)
        self._first = start.stamp

    @property
    def stamp(self) -> int:
        """The robot's stamp of the newest pose in the graph."""
        return self._first + self.pose_index

    def _index(self, stamp: int, what: str) -> int:
        if not self._first <= stamp <= self.stamp:
            raise PoseStampError(
                f"{what} is stamped pose {stamp}, but the graph has poses "
                f"{self._first}..{self.stamp}"
                + (": feed the odometry up to it first" if stamp > self.stamp else "")
            )
        return stamp - self._first

    def moved(self, odometry: Odometry) -> int:
        """Add one odometry step from the newest pose; returns the new pose's stamp.

        Raises
        ------
        PoseStampError
            The step does not start at :attr:`stamp` (one is missing or fed twice).
        """
        if not isinstance(odometry, Odometry):
            raise BeliefError(f"moved() takes an Odometry, got {type(odometry).__name__}")
        if odometry.start != self.stamp:
            raise PoseStampError(
                f"odometry from pose {odometry.start}, but the graph's newest pose is "
                f"{self.stamp}: "
                + (
                    f"the steps from {self.stamp} to {odometry.start} are missing"
                    if odometry.start > self.stamp
                    else "this step is in already"
                )
            )
        dx, dy, dth = (float(v) for v in odometry.delta)
        self.move(dx, dy, dth, covariance=odometry.covariance)
        return self.stamp

    def follow(self, odometry: Iterable[Odometry]) -> int:
        """Add the steps of a robot's odometry log not in the graph yet; returns :attr:`stamp`.

        Steps that end at or before :attr:`stamp` are skipped, so
        ``graph.follow(robot.odometry)`` after every action feeds each step once.
        """
        for step in odometry:
            if step.end > self.stamp:
                self.moved(step)
        return self.stamp

    def localized(self, fix: PoseFix) -> None:
        """A self-localization fix: a prior factor on the pose it is stamped with."""
        if not isinstance(fix, PoseFix):
            raise BeliefError(f"localized() takes a PoseFix, got {type(fix).__name__}")
        self.prior(fix.pose, fix.covariance, index=self._index(fix.stamp, "the pose fix"))

    def measured(self, key: str, measurement: RelativeMeasurement) -> None:
        """A bearing-range measurement of the object ``key`` from the pose it is stamped with.

        ``key`` is the caller's name for the object (the first measurement of
        a new key creates its landmark, placed through the pose's estimate).
        """
        if not isinstance(measurement, RelativeMeasurement):
            raise BeliefError(
                f"measured() takes a RelativeMeasurement, got {type(measurement).__name__}"
            )
        self.observe(
            key,
            measurement.bearing,
            measurement.range,
            covariance=measurement.covariance,
            pose=self._index(measurement.pose, f"the measurement of {key!r}"),
        )

    def position(self, key: str) -> tuple[FloatArray, FloatArray]:
        """The object's estimated position ``(x, y)`` and its 2 x 2 marginal covariance."""
        return self.landmark(key)

    def innovation(self, key: str, measurement: RelativeMeasurement) -> float:
        """Squared Mahalanobis distance of a new measurement of ``key`` from its landmark.

        The measured point is placed through the estimate of the pose it is
        stamped with; its covariance is the measurement's, the pose's marginal
        (position and the heading's lever arm) and the landmark's marginal,
        the cross-covariance of pose and landmark left out (which can only
        make the distance smaller than the joint one). Call it before
        :meth:`measured`: a value above a chi-square gate says the object is
        not where its landmark is (it was moved).
        """
        if not isinstance(measurement, RelativeMeasurement):
            raise BeliefError(
                f"innovation() takes a RelativeMeasurement, got {type(measurement).__name__}"
            )
        self._index(measurement.pose, f"the measurement of {key!r}")
        mean, lcov = self.position(key)
        pose, pcov = self.robot_pose(measurement.pose)
        r, th = float(measurement.range), float(pose[2])
        phi = th + float(measurement.bearing)
        point = pose[:2] + r * np.array([np.cos(phi), np.sin(phi)])
        lever = np.array([-r * np.sin(phi), r * np.cos(phi)])
        j_m = np.column_stack([lever, [np.cos(phi), np.sin(phi)]])  # d point / d (bearing, range)
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        j_p = np.column_stack([rot, lever])  # d point / d pose (gtsam's body-frame tangent)
        cov = j_m @ measurement.covariance @ j_m.T + j_p @ pcov @ j_p.T + lcov
        d = point - mean
        return float(d @ np.linalg.solve(0.5 * (cov + cov.T), d))

    def robot_pose(self, stamp: int | None = None) -> tuple[FloatArray, FloatArray]:
        """The estimate ``(x, y, theta)`` and 3 x 3 covariance of a pose (default: the newest)."""
        index = None if stamp is None else self._index(stamp, "the pose asked for")
        return self.pose(index)
