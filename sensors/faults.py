"""Seeded fault injectors: a robot whose sensors and motion misbehave on purpose.

The paper's robot failed mostly because perception delivered wrong data, a few
times because of self-localization (§5). :class:`sensors.noise.SensorNoise`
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
===================  ====================================================================

:class:`FaultyRobot` wraps any robot with the executor's interface
(:class:`planning.recovery.robot.Robot`: ``places``, ``at``, ``clock``, ``move_to``,
``look``, ``smell``, ``distance``, ``place_position``, ``believed_pose``) and
delegates everything else (``truth``, ``true_pose``, ``idle``, ...) to it, so
the executor, the recovery loop and the top-level plans are driven through the
faults. Every draw goes through the explicit generator given to it, and the
number of draws per call does not depend on whether a fault fires, so two
rates on the same seed perturb the same calls. :attr:`FaultyRobot.injected`
counts the faults by kind and :attr:`FaultyRobot.events` describes each.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from anchoring.percept import Percept
from sensors.enose import DEFAULT_ODORS
from sensors.errors import SensorError
from sensors.objects import COLORS, KINDS

__all__ = ["FAULT_KINDS", "Fault", "FaultConfigError", "FaultKind", "FaultyRobot"]


class FaultConfigError(SensorError, ValueError):
    """A fault specification with a bad kind or parameter."""


class FaultKind(Enum):
    """The kinds of injected faults (see the module docstring)."""

    DROPOUT = "dropout"
    MISCLASSIFY = "misclassify"
    REFLECTION = "reflection"
    MOVED_OBJECT = "moved-object"
    MOVE_FAILURE = "move-failure"
    ENOSE_FAILURE = "enose-failure"
    WILD_POSITION = "wild-position"


FAULT_KINDS: tuple[str, ...] = tuple(k.value for k in FaultKind)


@dataclass(frozen=True, slots=True)
class Fault:
    """One fault injector: a kind, a rate and the kind's parameters.

    Parameters
    ----------
    kind : FaultKind or str
        Which fault (``"dropout"``, ``"misclassify"``, ...).
    rate : float
        Probability per opportunity: per look (``dropout``, ``misclassify``),
        per percept (``reflection``, ``wild-position``), per plan action
        (``moved-object``), per move (``move-failure``), per sniff
        (``enose-failure``).
    burst : int
        ``misclassify``: looks and sniffs a burst lasts (default 3).
    move_distance : float
        ``moved-object``: how far the object is carried, metres (default 0.6).
    position_error : float
        ``wild-position``: size of the position error, metres (default 3.0).
    """

    kind: FaultKind | str
    rate: float
    burst: int = 3
    move_distance: float = 0.6
    position_error: float = 3.0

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
        object.__setattr__(self, "rate", rate)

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
        The world whose objects ``moved-object`` moves (default ``robot.world``).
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
        self.world = world if world is not None else getattr(robot, "world", None)
        self.injected: Counter[str] = Counter()
        self.events: list[str] = []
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
        self._maybe_move_object(float(u[2]))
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

    # --------------------------------------------------------------- sensing
    def look(self, target: str | None = None) -> list[Percept]:
        """Look; faults can drop the image or corrupt its percepts."""
        u = self.rng.random(3)
        if target is not None:
            self._maybe_move_object(float(u[2]))
        self._looks += 1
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
        return [self._corrupt(p, burst) for p in view]

    def _corrupt(self, p: Percept, burst: bool) -> Percept:
        u = self.rng.random(6)
        props = {k: dict(v) for k, v in p.properties.items()}
        unobserved = set(p.unobserved)
        position, changed = p.position, False
        if burst:
            for name, values, ui in (
                ("color", tuple(COLORS), u[0]),
                ("shape", tuple(sorted(KINDS)), u[1]),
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
        if not changed:
            return p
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
        )

    def smell(self, target: str) -> Percept | None:
        """Sniff; the e-nose can fail, and a misclassification burst corrupts the odour."""
        u = self.rng.random(4)
        self._maybe_move_object(float(u[3]))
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
