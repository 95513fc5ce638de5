"""The perceived objects' positions from the pose graph, kept in step with the association.

Issue 12.3: positions and ``near`` carry the robot's pose uncertainty. An
:class:`ObjectMap` owns the recovery loop's one :class:`~belief.localization.PoseGraph`
(gtsam ISAM2 of robot poses and object landmarks) and is fed, at every report
the loop takes in (:meth:`planning.recovery.executor.ExecutionContext.see`),

* the robot's odometry and self-localization logs (:meth:`follow`: every new
  :class:`~anchoring.measurement.Odometry` step and
  :class:`~anchoring.measurement.PoseFix`),
* and each associated percept's relative measurement under the id of the
  perceived object the association gave it (:meth:`observe`: sensor id ->
  object id, :attr:`belief.association.Association.objects`).

Its answers are what the loop's decisions read: :meth:`position` (an
object's estimate and marginal covariance, which the memory's fused percept
takes) and :meth:`near` (the degree of a distance relation from the two
objects' joint covariance, :func:`belief.landmarks.near_degree`).

Keys stay in step with the association's objects:

* an object the memory no longer has (it forgot every object on a
  Reacquire, or deleted one) loses its landmark (:meth:`LandmarkMap.drop
  <belief.landmarks.LandmarkMap.drop>`); :meth:`merge` and :meth:`rename`
  pass an association's later change of mind on to the graph;
* a landmark is a *static* object: when a measurement the association gave
  to an object falls outside the object's landmark gate
  (:meth:`PoseGraph.innovation <belief.localization.PoseGraph.innovation>`
  above the chi-square gate), the object was moved (its Kalman track's gate,
  which widens while nobody looks, still took it), and its landmark restarts
  from that measurement: a landmark never averages two places. An object
  moved farther than its track's gate is a new object for the association,
  with a landmark of its own.

A look whose association found a self-localization offset
(:attr:`Association.offset <belief.association.Association.offset>`, a
gross localization error the look's percepts show) was taken from a pose
whose newest fix is wrong by that much: that fix is not entered (it stays in
:attr:`rejected`), and odometry and the landmarks seen before place the pose.
Fixes wait for the next look with measurements for that reason.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence

import numpy as np

from anchoring._typing import FloatArray
from anchoring.measurement import Odometry, PoseFix
from anchoring.percept import Percept
from anchoring.tracks import chi2_gate
from anchoring.vocabulary import RelationMeasure, RelationSpec
from belief.association import GATE_PROBABILITY
from belief.errors import BeliefError, PoseStampError
from belief.localization import PoseGraph

__all__ = ["ObjectMap"]


class ObjectMap:
    """Object landmarks of a robot's looks, by the association's object ids (gtsam ISAM2).

    Parameters
    ----------
    start : PoseFix
        The robot's first pose (``robot.start_fix``).
    gate : float, optional
        Squared-Mahalanobis distance above which a measurement of an object
        says it was moved (its landmark restarts); default the association's
        (:data:`belief.association.GATE_PROBABILITY` in 2-D, 13.8).

    Attributes
    ----------
    graph : PoseGraph
        The pose graph (read it for robot poses, covariances, benchmarks).
    restarts : list of (str, int)
        Every landmark restarted: the object and the pose stamp it was seen moved from.
    rejected : list of PoseFix
        The fixes not entered (contradicted by the association's offset).
    """

    def __init__(self, start: PoseFix, *, gate: float | None = None) -> None:
        if gate is None:
            gate = chi2_gate(2, GATE_PROBABILITY)
        if not (isinstance(gate, int | float) and np.isfinite(gate) and gate > 0):
            raise BeliefError(f"ObjectMap: gate must be finite and > 0, got {gate!r}")
        self.graph = PoseGraph(start)
        self.gate = float(gate)
        self._fixes = 0  # fixes of the robot's log taken so far
        self._pending: list[PoseFix] = []
        self.restarts: list[tuple[str, int]] = []
        self.rejected: list[PoseFix] = []

    @classmethod
    def of(cls, robot: object, *, gate: float | None = None) -> ObjectMap | None:
        """The map of a robot that reports its start pose and odometry, else ``None``.

        A robot without ``start_fix`` (a :class:`PoseFix`) and ``odometry``
        (its log of :class:`Odometry` steps) gives no pose graph: its percepts'
        world positions are all the loop has.
        """
        start = getattr(robot, "start_fix", None)
        if not isinstance(start, PoseFix) or getattr(robot, "odometry", None) is None:
            return None
        return cls(start, gate=gate)

    # ------------------------------------------------------------ mapping-like
    def __contains__(self, oid: object) -> bool:
        return isinstance(oid, str) and oid in self.graph.names()

    def __iter__(self) -> Iterator[str]:
        return iter(self.graph.names())

    def __len__(self) -> int:
        return len(self.graph.names())

    # ------------------------------------------------------------------ feeding
    def follow(self, odometry: Iterable[Odometry], fixes: Sequence[PoseFix] = ()) -> None:
        """Take the robot's logs: the odometry steps not in the graph, the fixes not seen yet.

        Both logs are the robot's whole history (``robot.odometry``,
        ``robot.fixes``); each entry is taken once. The fixes wait for the next
        :meth:`observe` with measurements (see the module docstring).

        Raises
        ------
        PoseStampError
            A step is missing from the log, or a fix is stamped with a pose
            the odometry does not reach.
        """
        self.graph.follow(odometry)
        fixes = tuple(fixes)
        if len(fixes) < self._fixes:
            raise BeliefError(
                f"the robot's fix log shrank from {self._fixes} to {len(fixes)} entries"
            )
        for fix in fixes[self._fixes :]:
            if not isinstance(fix, PoseFix):
                raise BeliefError(f"a fix must be a PoseFix, got {type(fix).__name__}")
            if fix.stamp > self.graph.stamp:
                raise PoseStampError(
                    f"the fix of pose {fix.stamp} came before the odometry to it "
                    f"(the graph's newest pose is {self.graph.stamp})"
                )
            self._pending.append(fix)
        self._fixes = len(fixes)

    def observe(
        self,
        percepts: Iterable[Percept],
        objects: Mapping[str, str],
        *,
        known: Collection[str],
        offset: Sequence[float] = (0.0, 0.0),
    ) -> list[str]:
        """Enter one report's measurements under the objects the association gave them.

        Parameters
        ----------
        percepts : iterable of Percept
            The report (the robot's ids); those with a
            :attr:`~anchoring.percept.Percept.measurement` are entered.
        objects : mapping of str to str
            Sensor id -> object id (the association of this report).
        known : collection of str
            The objects the memory has now: landmarks of any other are dropped.
        offset : (float, float)
            The report's self-localization offset found by the association.

        Returns
        -------
        list of str
            The objects whose landmark restarted (seen moved).
        """
        for oid in [k for k in self.graph.names() if k not in known]:
            self.graph.drop(oid)
        measured = [
            (objects[p.id], p.measurement)
            for p in percepts
            if p.measurement is not None and p.id in objects
        ]
        if not measured:
            return []
        if self._pending:
            if any(abs(float(v)) > 0.0 for v in offset):
                self.rejected.append(self._pending.pop())  # the fix this look contradicts
            for fix in self._pending:
                self.graph.localized(fix)
            self._pending = []
        moved = []
        for oid, m in measured:
            if oid in self and self.graph.innovation(oid, m) > self.gate:
                self.graph.drop(oid)
                self.restarts.append((oid, m.pose))
                moved.append(oid)
        for oid, m in measured:
            self.graph.measured(oid, m)
        self.graph.update()
        return moved

    def merge(self, keep: str, other: str) -> None:
        """The association decided that ``other`` is ``keep``: one landmark from both."""
        if other not in self:
            return
        if keep not in self:
            self.graph.rename(other, keep)
        else:
            self.graph.merge(keep, other)

    def rename(self, old: str, new: str) -> None:
        """The association calls object ``old`` ``new`` now."""
        if old in self:
            self.graph.rename(old, new)

    def drop(self, oid: str) -> None:
        """Forget object ``oid``'s landmark (no-op when it has none)."""
        if oid in self:
            self.graph.drop(oid)

    # ------------------------------------------------------------------ queries
    def position(self, oid: str) -> tuple[FloatArray, FloatArray]:
        """Object ``oid``'s position estimate ``(x, y)`` and 2 x 2 marginal covariance."""
        return self.graph.position(oid)

    def near(self, spec: RelationSpec, a: str, b: str) -> float | None:
        """Degree of the distance relation ``(spec a b)`` from the joint estimate.

        ``None`` when ``spec`` is not a distance relation, or when either
        object has no landmark (the caller falls back on the percepts' positions).
        """
        if spec.measure is not RelationMeasure.DISTANCE or a == b:
            return None
        if a not in self or b not in self:
            return None
        return self.graph.near(a, b, spec)

    def placement(self, percept: Percept) -> tuple[FloatArray, FloatArray] | None:
        """Position and covariance of ``percept`` (an object's fused percept) at its landmark.

        The first two axes of the position and the covariance's 2 x 2 block
        are the graph's; a third axis (height) is kept. ``None`` when the
        object has no landmark (or the percept no position).
        """
        if percept.id not in self or percept.position is None or percept.covariance is None:
            return None
        mean, cov = self.position(percept.id)
        pos = np.array(percept.position, dtype=np.float64)
        full = np.array(percept.covariance, dtype=np.float64)
        pos[:2] = mean
        full[:2, :2] = 0.5 * (cov + cov.T)
        full[:2, 2:] = 0.0
        full[2:, :2] = 0.0
        return pos, full
