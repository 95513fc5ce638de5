"""What the robot really perceived in a trial: every wrong reading, beside the ground truth.

The Table 1 rows count right and wrong anchorings; to say *why* one failed
(paper §5: "most failures happened because the perceptual system delivered
wrong data") the trial must keep what the sensors got wrong. :class:`Witness`
wraps the robot the recovery drives (the executor's
:class:`planning.recovery.robot.Robot` interface) and, after every look, sniff
and move, compares what was reported with the simulated world's ground truth.
Each error is a :class:`Slip` of one of :data:`SLIP_KINDS`:

``false-mark``
    a mark reported on an object whose mark the camera could not see (it faces
    away, or the object has none): the paper's "a reflection is seen as a mark";
``missed-mark``
    a mark in view (the camera's own rule: facing the camera, enough pixels)
    that was not reported;
``shape`` / ``colour``
    a shape or a colour reported other than the object's;
``missed-object``
    an object in view (enough pixels in the image, and at least 30% of its
    silhouette unoccluded from the robot's place) that the camera did not
    report;
``ghost``
    a percept of no object (the point-cloud pipeline's cluster of a wall's or a
    piece of furniture's points);
``split``
    one object reported as two or more percepts of one look (an occluder cut
    its points in two; the point-cloud pipeline);
``odour``
    an e-nose sample that reported another substance than the object's;
``move-failure``
    a move that did not reach its place;
``localization``
    a move after which the robot's believed position is more than
    :data:`LOCALIZATION_ERROR` metres from its true one (the paper's "bad self
    localization").

Slips are attributed to the anchoring operation that was running
(:meth:`Witness.begin` / :meth:`Witness.end`, called by
:class:`WitnessedRecovery` around every Find and Reacquire, which keeps the
operations' reports in order); those of the top-level plan's own moves (setup
d) belong to no operation. The witness reads the
ground truth of the simulated robot it is given (its last camera image and
detections, its true pose, the world), whatever robot wraps it (a
``sensors.faults.FaultyRobot``'s injected faults are not slips: the fault
runs record those themselves).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

from anchoring.description import ObjectDescription
from anchoring.percept import Percept
from planning.recovery import Recovery, RecoveryReport

__all__ = [
    "COLOUR",
    "FALSE_MARK",
    "GHOST",
    "LOCALIZATION",
    "LOCALIZATION_ERROR",
    "MISSED_MARK",
    "MISSED_OBJECT",
    "MOVE_FAILURE",
    "ODOUR",
    "SHAPE",
    "SLIP_KINDS",
    "SPLIT",
    "Slip",
    "Witness",
    "WitnessedRecovery",
    "shown",
]

FALSE_MARK = "false-mark"
MISSED_MARK = "missed-mark"
SHAPE = "shape"
COLOUR = "colour"
MISSED_OBJECT = "missed-object"
ODOUR = "odour"
MOVE_FAILURE = "move-failure"
LOCALIZATION = "localization"
GHOST = "ghost"
SPLIT = "split"
SLIP_KINDS = (
    FALSE_MARK, MISSED_MARK, SHAPE, COLOUR, MISSED_OBJECT, ODOUR, MOVE_FAILURE, LOCALIZATION,
    GHOST, SPLIT,
)  # fmt: skip
"""The kinds of :class:`Slip` (see the module docstring)."""

LOCALIZATION_ERROR = 0.2
"""Metres between the believed and the true position after a move that count as bad self
localization: five times the simulator's everyday error (0.04 m), about half its gross one."""

MISSED_OBJECT_FRACTION = 0.3
"""Share of an object's silhouette that must be unoccluded from the robot's place for a
camera that does not report it to count as a miss (``World.visible_from``'s default)."""


@dataclass(frozen=True, slots=True)
class Slip:
    """One wrong reading (or move) of a trial.

    Attributes
    ----------
    kind : str
        One of :data:`SLIP_KINDS`.
    obj : str
        The ground-truth object it concerns (the place, for a move).
    operation : int
        The anchoring operation that was running: its index in
        :attr:`WitnessedRecovery.operations` (``-1``: the top-level plan).
    """

    kind: str
    obj: str
    operation: int = -1

    def as_list(self) -> list[str]:
        """``[kind, obj]``: the slip as a trial row stores it (under its anchoring)."""
        return [self.kind, self.obj]


class Witness:
    """A robot wrapper that records every :class:`Slip` against the ground truth.

    Parameters
    ----------
    robot : Robot
        The robot the recovery drives (delegated to for everything).
    truth : SimulatedRobot
        The simulated robot underneath (the scenario's), whose world, true pose,
        last image and detections are the ground truth.
    """

    def __init__(self, robot: Any, truth: Any) -> None:
        self.robot = robot
        self.truth = truth
        self.slips: list[Slip] = []
        self.operation = -1
        self._operations = 0
        self._view: Any = getattr(truth, "last_view", None)

    # ---------------------------------------------------------- attribution
    def begin(self) -> int:
        """An anchoring operation starts: the slips from now on are its; returns its index."""
        self.operation = self._operations
        self._operations += 1
        return self.operation

    def end(self) -> None:
        """The operation ended: slips from now on belong to the top-level plan."""
        self.operation = -1

    def of(self, operation: int) -> list[Slip]:
        """The slips recorded during an operation (``-1``: the top-level plan's)."""
        return [s for s in self.slips if s.operation == operation]

    def _add(self, kind: str, obj: str) -> None:
        self.slips.append(Slip(kind, obj, self.operation))

    # ------------------------------------------------------------ delegated
    def __getattr__(self, name: str) -> Any:
        # only called for attributes this class does not define
        return getattr(self.__dict__["robot"], name)

    @property
    def places(self) -> tuple[str, ...]:
        """The wrapped robot's places."""
        places: tuple[str, ...] = self.robot.places
        return places

    @property
    def at(self) -> str | None:
        """Where the wrapped robot believes it is."""
        at: str | None = self.robot.at
        return at

    @property
    def clock(self) -> float:
        """The wrapped robot's clock."""
        return float(self.robot.clock)

    def distance(self, a: str, b: str) -> float:
        """Map distance between two places."""
        return float(self.robot.distance(a, b))

    def place_position(self, name: str) -> tuple[float, float]:
        """``(x, y)`` of a place."""
        x, y = self.robot.place_position(name)
        return (float(x), float(y))

    def believed_pose(self) -> tuple[float, float, float]:
        """The pose the wrapped robot believes it has."""
        x, y, th = self.robot.believed_pose()
        return (float(x), float(y), float(th))

    def turn_object(self, target: str) -> bool:
        """Turn a perceived object (nothing to witness: the next look shows the result)."""
        return bool(self.robot.turn_object(target))

    # -------------------------------------------------------------- witnessed
    def move_to(self, place: str) -> Any:
        """Drive to a place; a move that does not get there, or gets there lost, is a slip."""
        report = self.robot.move_to(place)
        if not report.ok:
            self._add(MOVE_FAILURE, place)
        else:
            bx, by, _ = self.truth.believed_pose()
            tx, ty, _ = self.truth.true_pose()
            if float(np.hypot(bx - tx, by - ty)) > LOCALIZATION_ERROR:
                self._add(LOCALIZATION, place)
        return report

    def look(self, target: str | None = None) -> list[Percept]:
        """Look (at a target); every wrong or missing report of the image is a slip."""
        out: list[Percept] = self.robot.look(target)
        self._camera()
        return out

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> Percept | None:
        """Observe with any sensor: a camera image is witnessed like :meth:`look`."""
        out: Percept | None = self.robot.sense(sensor, name, targets)
        if sensor == "e-nose" and name == "odor" and out is not None and targets:
            self._odour(targets[0], out)
        self._camera()
        return out

    def smell(self, target: str) -> Percept | None:
        """Sample with the e-nose; a reported substance other than the object's is a slip."""
        out: Percept | None = self.robot.smell(target)
        if out is not None:
            self._odour(target, out)
        return out

    def _odour(self, target: str, percept: Percept) -> None:
        values = percept.properties.get("odor")
        if not values:
            return  # out of range: no sample, nothing reported
        obj = self.truth.truth(target)
        reported = max(values, key=lambda v: values[v])
        if reported != obj.odor:
            self._add(ODOUR, obj.name)

    def _camera(self) -> None:
        """Compare the newest image's detections (if a new image was taken) with the truth."""
        view = getattr(self.truth, "last_view", None)
        if view is None or view is self._view:
            return
        self._view = view
        from sensors.camera import mark_geometrically_visible
        from sensors.robot import NO_OBJECT, is_no_object

        world, noise = self.truth.world, self.truth.noise
        detections = list(getattr(self.truth, "last_detections", []))
        reported = {d.name for d in detections}
        seen: set[str] = set()
        for d in detections:
            if is_no_object(d.name):
                self._add(GHOST, NO_OBJECT.name)  # the name a ghost's anchor is scored with
                continue
            if d.name in seen:
                self._add(SPLIT, d.name)
                continue
            seen.add(d.name)
            obj = world.object(d.name)
            in_view = mark_geometrically_visible(world, view, view.names.index(d.name), noise)
            if d.mark_seen and not in_view:
                self._add(FALSE_MARK, d.name)
            elif in_view and not d.mark_seen:
                self._add(MISSED_MARK, d.name)
            if d.shape != obj.kind.name:
                self._add(SHAPE, d.name)
            if d.color != obj.color:
                self._add(COLOUR, d.name)
        for name in shown(world, view, self.truth.at, noise, exclude=reported) or ():
            self._add(MISSED_OBJECT, name)


def shown(
    world: Any, view: Any, place: str | None, noise: Any, exclude: Collection[str] = ()
) -> list[str] | None:
    """The objects an image shows well enough that a camera not reporting one missed it.

    Those (not in ``exclude``) with enough pixels in ``view`` (``noise.min_pixels``)
    and at least :data:`MISSED_OBJECT_FRACTION` of their silhouette unoccluded from
    ``place``; ``None`` between places (``place`` is ``None``: a move stopped
    part-way), where there is no ground truth of what should have been seen.
    """
    if place is None:
        return None
    pixels = view.pixels()
    return [
        name
        for i, name in enumerate(view.names)
        if name not in exclude
        and int(pixels[i]) >= noise.min_pixels
        and world.visible_from(name, place, min_fraction=MISSED_OBJECT_FRACTION)
    ]


class WitnessedRecovery(Recovery):
    """The recovery loop on a :class:`Witness`, telling it which anchoring operation runs.

    :attr:`operations` holds every finished operation as ``(index, report)``:
    its slips are ``witness.of(index)`` (:meth:`slips_of`).
    """

    def __init__(self, witness: Witness, **kwargs: Any) -> None:
        super().__init__(witness, **kwargs)
        self.witness = witness
        self.operations: list[tuple[int, RecoveryReport]] = []

    def slips_of(self, report: RecoveryReport) -> list[Slip]:
        """The slips of the operation that gave ``report`` (none for another report)."""
        i = next((i for i, r in self.operations if r is report), None)
        return [] if i is None else self.witness.of(i)

    def _witnessed(self, run: Callable[[], RecoveryReport]) -> RecoveryReport:
        i = self.witness.begin()
        try:
            report = run()
        finally:
            self.witness.end()
        self.operations.append((i, report))
        return report

    def find(self, symbol: str, description: ObjectDescription | str) -> RecoveryReport:
        """Find ``symbol``; the slips meanwhile are this operation's."""
        return self._witnessed(lambda: super(WitnessedRecovery, self).find(symbol, description))

    def reacquire(self, symbol: str) -> RecoveryReport:
        """Reacquire ``symbol``; the slips meanwhile are this operation's."""
        return self._witnessed(lambda: super(WitnessedRecovery, self).reacquire(symbol))
