"""Seeded fault injectors: a robot whose sensors and motion misbehave on purpose.

The paper's robot failed mostly because perception delivered wrong data, a few
times because of self-localization (§5), and it names two "particularly
difficult situations" (§3): characteristics of an object changed in an
unpredictable way (a deformed shape), and percepts that are not just uncertain
but wrong (a reflection seen as a mark). :class:`sensors.noise.SensorNoise`
models the everyday noise; this module adds *faults*, rarer and harsher events
that a recovery must survive:

===================  ====================================================================
kind                 what happens (each with probability ``rate`` per opportunity)
===================  ====================================================================
``dropout``          a look returns nothing (every percept of that image is lost)
``misclassify``      a burst of misclassifications starts: for the next ``burst`` looks
                     and sniffs every colour, shape and odour is replaced by another value
``reflection``       a percept without a mark reports ``mark = t`` (a reflection)
``moved-object``     during a plan action, an object is moved ``move_distance`` metres
                     (a person carried it away while the recovery plan ran)
``move-failure``     a move fails: it ends at another place, or does not start (no path)
``enose-failure``    the e-nose fails: no sample (``None``) or an empty sample
``wild-position``    a percept's position is off by ``position_error`` metres (its
                     covariance does not say so)
``sensor-error``     the camera's or the e-nose's driver raises :class:`SensorFailure`
                     (a :class:`~anchoring.errors.RobotError`) instead of answering
``sensor-block``     the camera or the e-nose does not answer: the call blocks for
                     ``block_time`` seconds of wall clock, then its driver gives up with
                     :class:`SensorTimeout`; with ``block_time = inf`` it never returns
``nan-position``     a detection's position is NaN: the driver cannot make it a
                     :class:`Percept` (:class:`~anchoring.errors.InvalidPerceptError`)
                     and raises :class:`SensorFailure` from that error
``duplicate-id``     the detector gives one look's detection the id of another detection
                     of the same look (two percepts, one id)
``swapped-ids``      the detector exchanges the ids of two detections of one look: each
                     percept's data are one object's, its id names the other
``deformed``         during a plan action, an object is deformed: from then on every
                     look reports it with another shape (the paper's "characteristics
                     changed in an unpredictable way"); its identity does not change
===================  ====================================================================

Under fresh percept ids (a real detector's, :mod:`sensors.robot`) an id means
nothing across looks, so the id faults are faults of one look: what the
robot's id of a detection *addresses*. A task about a percept (aim, sniff,
turn) acts on the object the robot itself associates with that id, so after
``swapped-ids`` an aimed look or a sniff at the percept that showed object A
goes to object B, until a new look gives new ids; and a scoring by the robot's
id (``RecoveryReport.detection``) counts an anchor whose newest id was swapped
as the other object, since that is what the robot would act on.
``duplicate-id`` makes one id name two detections, which no task can address;
the recovery loop refuses such a report
(:class:`planning.recovery.robot.MalformedReportError`, a ``RobotError``).

The three faults that raise end the call: the robot does not go on, and the
recovery loop reports a clean failure with the error as its reason
(:mod:`planning.recovery.loop`). The camera faults fire before the image is
taken (``sensor-error``, ``sensor-block``) or while its detections become
percepts (``nan-position``); the e-nose faults before the sample.

:class:`FaultyRobot` wraps any robot with the executor's interface
(:class:`planning.recovery.robot.Robot`: ``places``, ``at``, ``clock``, ``move_to``,
``look``, ``smell``, ``distance``, ``place_position``, ``believed_pose``) and
delegates everything else (``truth``, ``true_pose``, ``idle``, ``sense``,
``turn_object``, ...) to it, so the executor, the recovery loop and the
top-level plans are driven through the faults (``sense`` and ``turn_object``
pass through unchanged). Every draw goes through the explicit generator given
to it, and the number of draws per call does not depend on whether a fault
fires, so two rates on the same seed perturb the same calls (until a fault
that raises ends one). The kinds after ``wild-position`` draw from a child
stream of that generator (``rng.spawn``), so the first seven kinds draw
exactly what they drew before the later ones existed. :attr:`FaultyRobot.injected`
counts the faults by kind and :attr:`FaultyRobot.events` describes each.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from anchoring.errors import InvalidPerceptError, RobotError
from anchoring.percept import Percept
from sensors.enose import DEFAULT_ODORS
from sensors.errors import SensorError
from sensors.objects import COLORS, KINDS

__all__ = [
    "FAULT_KINDS",
    "Fault",
    "FaultConfigError",
    "FaultKind",
    "FaultyRobot",
    "SensorFailure",
    "SensorTimeout",
]


class FaultConfigError(SensorError, ValueError):
    """A fault specification with a bad kind or parameter."""


class SensorFailure(RobotError):
    """The simulated robot's sensor driver failed (an injected fault), as a real driver can.

    A :class:`~anchoring.errors.RobotError`, not a :class:`~sensors.errors.SensorError`:
    it is no bad input of the user's but the (simulated) hardware failing. The
    recovery loop ends the anchoring as a clean failure with its message.
    """


class SensorTimeout(SensorFailure):
    """A sensor did not answer within its driver's timeout (``sensor-block``)."""


class FaultKind(Enum):
    """The kinds of injected faults (see the module docstring)."""

    DROPOUT = "dropout"
    MISCLASSIFY = "misclassify"
    REFLECTION = "reflection"
    MOVED_OBJECT = "moved-object"
    MOVE_FAILURE = "move-failure"
    ENOSE_FAILURE = "enose-failure"
    WILD_POSITION = "wild-position"
    SENSOR_ERROR = "sensor-error"
    SENSOR_BLOCK = "sensor-block"
    NAN_POSITION = "nan-position"
    DUPLICATE_ID = "duplicate-id"
    SWAPPED_IDS = "swapped-ids"
    DEFORMED = "deformed"


FAULT_KINDS: tuple[str, ...] = tuple(k.value for k in FaultKind)

_SHAPES = tuple(sorted(KINDS))
"""The shapes a misclassification or a deformation reports."""


@dataclass(frozen=True, slots=True)
class Fault:
    """One fault injector: a kind, a rate and the kind's parameters.

    Parameters
    ----------
    kind : FaultKind or str
        Which fault (``"dropout"``, ``"misclassify"``, ...).
    rate : float
        Probability per opportunity: per look (``dropout``, ``misclassify``,
        and, among the looks with two percepts or more, ``duplicate-id`` and
        ``swapped-ids``), per percept (``reflection``, ``wild-position``,
        ``nan-position``), per plan action (``moved-object``, ``deformed``), per
        move (``move-failure``), per sniff (``enose-failure``), per look and
        per sniff (``sensor-error``, ``sensor-block``).
    burst : int
        ``misclassify``: looks and sniffs a burst lasts (default 3).
    move_distance : float
        ``moved-object``: how far the object is carried, metres (default 0.6).
    position_error : float
        ``wild-position``: size of the position error, metres (default 3.0).
    block_time : float
        ``sensor-block``: seconds of wall clock the call blocks before its driver
        gives up (default 0.25); ``math.inf``: it never returns (a hang, which
        only the trial's watchdog can stop).
    """

    kind: FaultKind | str
    rate: float
    burst: int = 3
    move_distance: float = 0.6
    position_error: float = 3.0
    block_time: float = 0.25

    def __post_init__(self) -> None:
        try:
            kind = FaultKind(self.kind) if not isinstance(self.kind, FaultKind) else self.kind
        except ValueError:
            raise FaultConfigError(
                f"unknown fault kind {self.kind!r}; known kinds: {', '.join(FAULT_KINDS)}"
            ) from None
        object.__setattr__(self, "kind", kind)
        rate = _number(self.rate, "rate", kind)
        if not 0.0 <= rate <= 1.0:
            raise FaultConfigError(f"fault {kind.value}: rate = {self.rate!r} is not in [0, 1]")
        if isinstance(self.burst, bool) or not isinstance(self.burst, int | np.integer):
            raise FaultConfigError(f"fault {kind.value}: burst = {self.burst!r} is not an integer")
        if self.burst < 1:
            raise FaultConfigError(f"fault {kind.value}: burst = {self.burst} must be at least 1")
        for name in ("move_distance", "position_error"):
            v = _number(getattr(self, name), name, kind)
            if not 0.0 < v < 1e3:
                raise FaultConfigError(
                    f"fault {kind.value}: {name} = {getattr(self, name)!r} must be in (0, 1000) m"
                )
        block = self.block_time
        if not (isinstance(block, int | float | np.integer | np.floating) and block == math.inf):
            block = _number(block, "block_time", kind)
            if not 0.0 < block < 1e3:
                raise FaultConfigError(
                    f"fault {kind.value}: block_time = {self.block_time!r} must be in (0, 1000) s "
                    "or inf (never returns)"
                )
        object.__setattr__(self, "rate", rate)
        object.__setattr__(self, "block_time", float(block))

    @property
    def name(self) -> str:
        """The kind's name (``"dropout"``, ...)."""
        assert isinstance(self.kind, FaultKind)
        return self.kind.value


def _number(v: Any, name: str, kind: FaultKind) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        raise FaultConfigError(f"fault {kind.value}: {name} = {v!r} is not a number")
    f = float(v)
    if not np.isfinite(f):
        raise FaultConfigError(f"fault {kind.value}: {name} = {v!r} is not finite")
    return f


@dataclass(frozen=True, slots=True)
class _Report:
    """A move report of the wrapped robot's shape (see ``sensors.robot.MoveReport``)."""

    target: str
    reached: str | None
    cost: float
    ok: bool
    reason: str
    duration: float = 0.0


class FaultyRobot:
    """A robot whose sensors and motion suffer the given faults.

    Parameters
    ----------
    robot : SimulatedRobot or any Robot
        The robot to wrap (it does the real work).
    faults : iterable of Fault
        The injectors (several may be active together).
    rng : numpy.random.Generator
        The faults' own random stream (independent of the robot's noise).
    world : World, optional
        The world whose objects ``moved-object`` moves and ``deformed`` deforms
        (default ``robot.world``). ``deformed`` also needs the robot's ground
        truth (``robot.truth``, as :class:`~sensors.robot.SimulatedRobot` has) to
        know which percepts show a deformed object; without it, it never fires.

    Raises
    ------
    SensorFailure
        From :meth:`look` and :meth:`smell` (``sensor-error``, ``nan-position``).
    SensorTimeout
        From :meth:`look` and :meth:`smell` (``sensor-block``), after ``block_time``.
    """

    def __init__(
        self,
        robot: Any,
        faults: Iterable[Fault],
        rng: np.random.Generator,
        world: Any = None,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise FaultConfigError("FaultyRobot needs a numpy.random.Generator")
        self.robot = robot
        self.faults: tuple[Fault, ...] = tuple(faults)
        for f in self.faults:
            if not isinstance(f, Fault):
                raise FaultConfigError(f"expected Fault values, got {f!r}")
        self.rng = rng
        # the later kinds' draws: a child stream, so that the first seven kinds draw from
        # ``rng`` exactly what they drew before these existed (spawning draws nothing)
        self._later = rng.spawn(1)[0]
        self.world = world if world is not None else getattr(robot, "world", None)
        self.injected: Counter[str] = Counter()
        self.events: list[str] = []
        self.deformed: dict[str, str] = {}
        """Ground-truth object name -> the shape it reads as since it was deformed."""
        self._burst = 0
        self._looks = 0

    def _rate(self, kind: FaultKind) -> float:
        return max((f.rate for f in self.faults if f.kind is kind), default=0.0)

    def _param(self, kind: FaultKind, name: str) -> Any:
        f = next((f for f in self.faults if f.kind is kind), None)
        return getattr(f if f is not None else Fault(kind, 0.0), name)

    def _fire(self, kind: FaultKind, u: float, what: str) -> bool:
        if u < self._rate(kind):
            self.injected[kind.value] += 1
            self.events.append(f"{kind.value}: {what} (t={self.robot.clock:.1f} s)")
            return True
        return False

    @property
    def total_injected(self) -> int:
        """Faults injected so far, all kinds."""
        return sum(self.injected.values())

    # ------------------------------------------------------------- delegated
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
        """Map distance between two places (no faults: it is map knowledge)."""
        return float(self.robot.distance(a, b))

    def place_position(self, name: str) -> tuple[float, float]:
        """Where a place is (map knowledge)."""
        x, y = self.robot.place_position(name)
        return (float(x), float(y))

    def believed_pose(self) -> tuple[float, float, float]:
        """The wrapped robot's self-localization."""
        x, y, th = self.robot.believed_pose()
        return (float(x), float(y), float(th))

    # ---------------------------------------------------------------- motion
    def move_to(self, place: str) -> Any:
        """Move; ``move-failure`` makes it end at another place or not start."""
        u = self.rng.random(3)
        self._plan_action(float(u[2]))
        others = [p for p in self.robot.places if p not in (place, self.robot.at)]
        if (
            others
            and place in self.robot.places
            and place != self.robot.at
            and self._fire(FaultKind.MOVE_FAILURE, float(u[0]), f"move to {place}")
        ):
            if u[1] < 0.5:
                start = self.robot.at
                return _Report(place, start, 0.0, False, "no path (fault)", 0.0)
            other = others[int(u[1] * 2 % 1.0 * len(others)) % len(others)]
            rep = self.robot.move_to(other)
            return _Report(
                place,
                rep.reached,
                float(rep.cost),
                False,
                f"ended at {rep.reached} (fault)",
                float(getattr(rep, "duration", 0.0)),
            )
        return self.robot.move_to(place)

    def _plan_action(self, u: float) -> None:
        """A plan action (move, aimed look, sniff): the world may change under it."""
        w = self._later.random(3)
        self._maybe_move_object(u)
        self._maybe_deform(w)

    def _maybe_move_object(self, u: float) -> None:
        """``moved-object``: carry a random object away (only once a plan runs)."""
        world = self.world
        if world is None or self._looks == 0 or not world.objects:
            return
        draws = self.rng.random(1 + 2 * 8)
        if u >= self._rate(FaultKind.MOVED_OBJECT):
            return
        objs = world.objects
        obj = objs[int(draws[0] * len(objs)) % len(objs)]
        dist = float(self._param(FaultKind.MOVED_OBJECT, "move_distance"))
        for i in range(8):
            ang = 2.0 * np.pi * float(draws[1 + 2 * i])
            r = dist * (0.5 + float(draws[2 + 2 * i]))
            x, y = obj.x + r * np.cos(ang), obj.y + r * np.sin(ang)
            try:
                world.set_pose(obj.name, float(x), float(y))
            except SensorError:
                continue
            self._fire(FaultKind.MOVED_OBJECT, 0.0, f"{obj.name} moved {r:.2f} m")
            return

    def _maybe_deform(self, w: np.ndarray) -> None:
        """``deformed``: a random object's shape changes for good (only once a plan runs)."""
        world = self.world
        if (
            world is None
            or self._looks == 0
            or not world.objects
            or not callable(getattr(self.robot, "truth", None))
            or w[0] >= self._rate(FaultKind.DEFORMED)
        ):
            return
        objs = world.objects
        obj = objs[int(w[1] * len(objs)) % len(objs)]
        now = self.deformed.get(obj.name, obj.attribute("shape"))
        new = _other(_SHAPES, now, float(w[2]))
        self.deformed[obj.name] = new
        self._fire(FaultKind.DEFORMED, 0.0, f"{obj.name} deformed: it reads as a {new} now")

    def _sensor_faults(self, sensor: str, u_error: float, u_block: float) -> None:
        """``sensor-error`` and ``sensor-block``: the driver raises, or blocks and then raises."""
        if self._fire(FaultKind.SENSOR_ERROR, u_error, f"the {sensor} driver failed"):
            raise SensorFailure(f"the {sensor} driver reported an error instead of data (fault)")
        if self._fire(FaultKind.SENSOR_BLOCK, u_block, f"the {sensor} blocked"):
            block = float(self._param(FaultKind.SENSOR_BLOCK, "block_time"))
            if math.isinf(block):
                while True:  # never returns: only a watchdog stops this call
                    time.sleep(3600.0)
            time.sleep(block)
            raise SensorTimeout(f"the {sensor} did not answer within {block:g} s (fault)")

    # --------------------------------------------------------------- sensing
    def look(self, target: str | None = None) -> list[Percept]:
        """Look; faults can fail the call, drop the image or corrupt its percepts and ids."""
        u = self.rng.random(3)
        v = self._later.random(8)
        if target is not None:
            self._plan_action(float(u[2]))
        self._looks += 1
        self._sensor_faults("camera", float(v[0]), float(v[1]))
        view: list[Percept] = list(self.robot.look(target))
        if self._fire(FaultKind.DROPOUT, float(u[0]), f"look from {self.at} returned nothing"):
            return []
        if self._burst == 0 and self._fire(
            FaultKind.MISCLASSIFY, float(u[1]), "a burst of misclassifications starts"
        ):
            self._burst = int(self._param(FaultKind.MISCLASSIFY, "burst"))
        burst = self._burst > 0
        if burst:
            self._burst -= 1
        out = [self._corrupt(p, burst) for p in view]
        if len(out) >= 2:
            i, j = _pair(len(out), float(v[4]), float(v[5]))
            a, b = out[i].id, out[j].id
            if self._fire(FaultKind.SWAPPED_IDS, float(v[2]), f"{a} and {b} swapped ids"):
                out[i], out[j] = _renamed(out[i], b), _renamed(out[j], a)
            i, j = _pair(len(out), float(v[6]), float(v[7]))
            a, b = out[i].id, out[j].id
            if self._fire(FaultKind.DUPLICATE_ID, float(v[3]), f"{b} reported as {a}"):
                out[j] = _renamed(out[j], a)
        return out

    def _corrupt(self, p: Percept, burst: bool) -> Percept:
        u = self.rng.random(6)
        props = {k: dict(v) for k, v in p.properties.items()}
        unobserved = set(p.unobserved)
        position, changed = p.position, False
        if self.deformed and "shape" in props:
            shape = self.deformed.get(self.robot.truth(p.id).name)
            if shape is not None:
                props["shape"] = {shape: 1.0}
                changed = True
        if burst:
            for name, values, ui in (
                ("color", tuple(COLORS), u[0]),
                ("shape", _SHAPES, u[1]),
            ):
                if name in props:
                    props[name] = {_other(values, _top(props[name]), float(ui)): 1.0}
                    changed = True
        if (
            "mark" not in props
            and p.modality == "vision"
            and self._fire(FaultKind.REFLECTION, float(u[2]), f"{p.id} shows a reflection as mark")
        ):
            props["mark"] = {"t": 1.0}
            unobserved.discard("mark")
            changed = True
        if position is not None and self._fire(
            FaultKind.WILD_POSITION, float(u[3]), f"{p.id} position off"
        ):
            err = float(self._param(FaultKind.WILD_POSITION, "position_error"))
            ang = 2.0 * np.pi * float(u[4])
            position = position.copy()
            position[0] += err * np.cos(ang)
            position[1] += err * np.sin(ang)
            changed = True
        nan = position is not None and self._fire(
            FaultKind.NAN_POSITION, float(u[5]), f"{p.id} position is NaN"
        )
        if nan:
            assert position is not None
            position = np.full(position.shape, np.nan)
        if not changed and not nan:
            return p
        try:  # what a driver does: make the detection a Percept (which checks it)
            return Percept(
                p.id,
                p.modality,
                props,
                position,
                p.covariance,
                frozenset(unobserved),
                p.viewpoint,
                p.time,
                dict(p.relations),
                # the bearing and range behind a position the fault moved would say otherwise
                p.measurement if position is p.position else None,
            )
        except InvalidPerceptError as e:
            raise SensorFailure(f"the camera's detection {p.id} is malformed: {e}") from e

    def smell(self, target: str) -> Percept | None:
        """Sniff; the e-nose can fail, and a misclassification burst corrupts the odour."""
        u = self.rng.random(4)
        v = self._later.random(2)
        self._plan_action(float(u[3]))
        self._sensor_faults("e-nose", float(v[0]), float(v[1]))
        p: Percept | None = self.robot.smell(target)
        if self._fire(FaultKind.ENOSE_FAILURE, float(u[0]), f"e-nose failed on {target}"):
            if u[1] < 0.5:
                return None
            return Percept(
                target,
                "olfaction",
                {},
                unobserved=frozenset({"odor"}),
                viewpoint=self.at,
                time=self.clock,
            )
        if p is not None and self._burst > 0 and "odor" in p.properties:
            self._burst -= 1
            odor = _other(DEFAULT_ODORS, _top(p.properties["odor"]), float(u[2]))
            return Percept(
                p.id, p.modality, {"odor": {odor: 1.0}}, viewpoint=p.viewpoint, time=p.time
            )
        return p


def _top(dist: Mapping[str, float]) -> str:
    return max(dist, key=lambda k: dist[k])


def _other(values: tuple[str, ...], current: str, u: float) -> str:
    """A value other than ``current``, chosen by ``u`` in [0, 1)."""
    rest = [v for v in values if v != current] or list(values)
    return rest[min(int(u * len(rest)), len(rest) - 1)]


def _pair(n: int, a: float, b: float) -> tuple[int, int]:
    """Two different indices below ``n`` (at least 2), chosen by ``a`` and ``b`` in [0, 1)."""
    i = min(int(a * n), n - 1)
    return i, (i + 1 + min(int(b * (n - 1)), n - 2)) % n


def _renamed(p: Percept, pid: str) -> Percept:
    """``p`` under another id (its data unchanged)."""
    return dataclasses.replace(p, id=pid)
