"""The robot the plan executor drives: a protocol that ``sensors`` (or a real robot) implements.

Paper §4, "Plan execution": actions such as ``(look-at pi2)`` are translated
into executable perceptive and movement tasks (the ``:execute`` field).
``planning`` never imports ``sensors`` (DESIGN.md); the executor talks to any
object with this shape.

A robot that cannot do what it was asked raises :class:`RobotError` (a driver
that gives no frame, a sensor that does not answer within its driver's
timeout, a detection that cannot be made into a valid :class:`Percept`). The
recovery loop reports it as a clean failure with its reason: the robot could
not go on. It checks every report at the boundary too (:func:`checked_report`):
a report that breaks the protocol raises :class:`MalformedReportError`, a
:class:`RobotError`. Any other exception out of a robot call is an internal
error, as an exception from the library's own code is.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol, runtime_checkable

from anchoring.errors import DuplicatePerceptError, RobotError
from anchoring.percept import Percept
from anchoring.relational import check_report

__all__ = ["MalformedReportError", "MoveReport", "Robot", "RobotError", "checked_report"]


class MalformedReportError(RobotError):
    """A robot's report that breaks the protocol (the loop refuses it, with this reason)."""


def checked_report(percepts: Iterable[Percept], sensor: str = "robot") -> list[Percept]:
    """A robot's report as a list, refused when it breaks the protocol.

    Within one report, percepts that share an id are one object seen by several
    sensors (:func:`anchoring.relational.merge_percepts`); two percepts with the
    same id *and* modality are two detections under one name, which no later
    task can address (an aimed look or a sniff at that id could mean either):
    :class:`MalformedReportError`, naming the id. Anything that is not a
    :class:`Percept` is refused too.

    Parameters
    ----------
    percepts : iterable of Percept
        What the robot returned.
    sensor : str
        Who reported it, for the message (``"camera"``, ``"e-nose"``...).
    """
    out = list(percepts)
    for p in out:
        if not isinstance(p, Percept):
            raise MalformedReportError(
                f"the {sensor} reported {type(p).__name__} {p!r}, not a Percept"
            )
    try:  # the library's one rule for duplicate ids (the public API applies it too)
        return check_report(out)
    except DuplicatePerceptError as e:
        which = ", ".join(f"{pid} ({modality})" for pid, modality in e.duplicates)
        raise MalformedReportError(
            f"the {sensor} reported two percepts under one id in one report: {which}"
        ) from None


@runtime_checkable
class MoveReport(Protocol):
    """What a move reports: where it was going, where it got, what it cost."""

    @property
    def target(self) -> str:
        """The place asked for."""
        ...

    @property
    def reached(self) -> str | None:
        """The place reached (``None`` when lost between places)."""
        ...

    @property
    def cost(self) -> float:
        """The cost paid (distance or time)."""
        ...

    @property
    def ok(self) -> bool:
        """True when ``reached == target``."""
        ...

    @property
    def reason(self) -> str:
        """Why the move failed (empty when ``ok``)."""
        ...


@runtime_checkable
class Robot(Protocol):
    """A mobile robot with named places and sensors: all the executor asks of a robot.

    A real robot implements these members (a structural protocol: no base
    class needed); ``sensors.SimulatedRobot`` is the library's own. Sensors
    are addressed by the names the sensor model gives them
    (:class:`belief.sensor_model.SensorModel`): the camera through
    :meth:`look`, the electronic nose through :meth:`smell`, and any sensor
    through :meth:`sense`. A member that cannot do what it was asked raises
    :class:`RobotError` (see the module docstring).

    Percept ids are the robot's own and need not be stable: a detector may
    give fresh ids every frame. The recovery associates each look's percepts
    to its perceived objects (:class:`belief.association.TrackedMemory`) and
    passes the robot, as ``target``, the robot's id of the object's newest
    percept; a report about a target (an e-nose sample, a sensor's reading, a
    contact) carries the target's id and no position.

    Optional members: a robot that also reports what it measured relative to
    itself gets its objects' positions from a pose graph
    (:class:`belief.object_map.ObjectMap`, issue 12.3): ``start_fix`` (the
    :class:`~anchoring.measurement.PoseFix` of pose 0), ``odometry`` (every
    :class:`~anchoring.measurement.Odometry` step so far, in order), ``fixes``
    (every self-localization :class:`~anchoring.measurement.PoseFix` so far;
    none when absent) and, on each vision percept,
    :attr:`~anchoring.percept.Percept.measurement`. They are read at every
    report the executor takes in. A robot without ``start_fix`` or
    ``odometry`` keeps the behaviour of before: positions are its percepts'
    world positions (Kalman-tracked), ``near`` the distance between them. A
    measurement stamped with a pose the odometry log does not reach raises
    :class:`MalformedReportError`.
    """

    @property
    def places(self) -> tuple[str, ...]:
        """The places the robot can move to (the problem's ``place`` objects)."""
        ...

    @property
    def at(self) -> str | None:
        """The place the robot is at, or ``None`` between places."""
        ...

    @property
    def clock(self) -> float:
        """Time elapsed (seconds, simulated or real)."""
        ...

    def move_to(self, place: str) -> MoveReport:
        """Go to ``place``."""
        ...

    def look(self, target: str | None = None) -> list[Percept]:
        """Take an image (aimed at the percept ``target`` when given); the percepts seen."""
        ...

    def smell(self, target: str) -> Percept | None:
        """Sample the odor of ``target`` with the e-nose (``None`` when too far)."""
        ...

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> Percept | None:
        """Observe property or relation ``name`` of the percepts ``targets`` with ``sensor``.

        The executor's ``(sense SENSOR NAME TARGET...)`` task, which the recovery
        domain generates from the sensor model for every property and relation
        a sensor observes (:mod:`planning.recovery.domain`). Returns a percept
        of ``targets[0]`` (same id) that reports ``name`` (for a relation, the
        relation to ``targets[1]`` in :attr:`Percept.relations`); a viewpoint-
        dependent feature not visible from here is left unobserved. ``None``
        when the sensor cannot observe from where the robot is (too far).
        The executor observes the camera's properties and position relations
        with :meth:`look` itself (which percept of the image is the target is
        the association's answer); only a relation a camera reports directly
        (``touching``) comes through here from the camera.
        """
        ...

    def turn_object(self, target: str) -> bool:
        """Turn a perceived object in reach so that its mark, if any, faces the robot.

        The ``(rotate ?y)`` action's task (only planned with
        ``RecoveryConfig(turn_objects=True)``); a robot that cannot manipulate
        returns False. True when the object was turned.
        """
        ...

    def distance(self, a: str, b: str) -> float:
        """The cost of moving between two places on the robot's map (metres)."""
        ...

    def place_position(self, name: str) -> tuple[float, float]:
        """Where a place is on the map ``(x, y)``."""
        ...

    def believed_pose(self) -> tuple[float, float, float]:
        """The robot's self-localization estimate ``(x, y, theta)``."""
        ...
