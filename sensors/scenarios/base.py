"""What a generated setup is: :class:`Scenario` and :class:`Target`, plus shared helpers.

The generators of the paper's four setups live beside this module (see
:mod:`sensors.scenarios`).

Every generator takes an explicit :class:`numpy.random.Generator`; the layout
and the robot's own noise come from it, so the same seed gives the same world
and the same percepts. Places are named like the paper's (``r1_1`` is always
the start / home place). Ground-truth answers are object names; score a
percept id with :meth:`Scenario.is_correct`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from anchoring.percept import Percept
from sensors._layout import facing
from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.objects import Place, Room, WorldObject
from sensors.robot import RobotConfig, SimulatedRobot
from sensors.world import World

__all__ = [
    "START",
    "SUBSTANCES",
    "Look",
    "Scenario",
    "Target",
    "all_seen_from_start",
    "count",
    "make_robot",
    "retry",
    "ring_places",
    "room",
]

SUBSTANCES = ("ethanol", "water", "vinegar", "ammonia", "coffee")


@dataclass(frozen=True, slots=True)
class Target:
    """One symbol to anchor: its description in the paper's syntax and the right answer.

    ``answer`` is the ground-truth object name the symbol should be anchored
    to (``None``: no object matches, the right outcome is ``(anchor s f)``).
    """

    symbol: str
    description: str
    answer: str | None


@dataclass(frozen=True, slots=True)
class Look:
    """One look of a setup's script (:meth:`Scenario.looks`).

    Attributes
    ----------
    phase : str
        What the robot is doing: ``"find"`` (watching the target before it
        turns away), ``"away"`` (looking elsewhere), ``"back"`` (looking at the
        target's place again) or ``"roll"`` (watching a moving object).
    percepts : tuple of Percept
        What the look reported.
    time : float
        The robot's clock after the look (the percepts' time).
    place : str or None
        Where the robot believes it is.
    """

    phase: str
    percepts: tuple[Percept, ...]
    time: float
    place: str | None


@dataclass(frozen=True, eq=False)
class Scenario:
    """A generated setup: world, robot, targets and the places.

    Attributes
    ----------
    family : str
        ``"a"``, ``"b"``, ``"c1"``, ``"c2"`` or ``"d"``.
    world : World
        Ground truth (shared with the robot).
    robot : SimulatedRobot
        The robot, at ``start``.
    targets : tuple of Target
        One target, or three for (d).
    start, home : str
        The start place and the place to return to (both ``r1_1``).
    info : mapping
        What the seed chose (``{"mark_hidden": True, ...}``), for reports.
    """

    family: str
    world: World
    robot: SimulatedRobot
    targets: tuple[Target, ...]
    start: str = "r1_1"
    home: str = "r1_1"
    info: Mapping[str, Any] = field(default_factory=dict)
    _rearrange: Callable[[np.random.Generator], None] | None = None
    _script: Callable[[Any], Iterator[Look]] | None = None

    @property
    def target(self) -> Target:
        """The (first) target."""
        return self.targets[0]

    @property
    def symbol(self) -> str:
        """The first target's symbol."""
        return self.targets[0].symbol

    @property
    def description(self) -> str:
        """The first target's description text."""
        return self.targets[0].description

    @property
    def answer(self) -> str | None:
        """The first target's ground-truth object name."""
        return self.targets[0].answer

    @property
    def places(self) -> tuple[str, ...]:
        """The place names."""
        return self.world.places

    def truth(self, percept_id: str) -> WorldObject:
        """Ground-truth object behind a percept id (scoring only)."""
        return self.robot.truth(percept_id)

    def is_correct(self, percept_id: str | None, symbol: str | None = None) -> bool:
        """Whether anchoring ``symbol`` (default: the first) to ``percept_id`` is right."""
        t = (
            self.targets[0]
            if symbol is None
            else next(x for x in self.targets if x.symbol == symbol)
        )
        if percept_id is None or percept_id == "f":
            return t.answer is None
        return self.robot.truth(percept_id).name == t.answer

    def rearrange(self, rng: np.random.Generator) -> None:
        """Setup (b): move and turn the bottles while the robot is away (in place)."""
        if self._rearrange is None:
            raise InvalidWorldError(f"setup {self.family!r} has no rearrange step (only 'b' does)")
        self._rearrange(rng)

    def looks(self, robot: Any = None) -> Iterator[Look]:
        """Play the setup's script of looks (the Track setups), yielding each :class:`Look`.

        The script drives the robot (moves, looks, waits) and changes the
        world between looks as the setup says (someone moves the cup); what
        to do with the percepts is the caller's (Find, then Track).

        Parameters
        ----------
        robot : optional
            What to drive instead of :attr:`robot`: a wrapper with the same
            ``look`` / ``move_to`` / ``idle`` / ``clock`` / ``at`` / ``config``
            (one that renames percept ids, or injects faults).
        """
        if self._script is None:
            raise InvalidWorldError(
                f"setup {self.family!r} has no script of looks (the Track setups "
                "'moved-cup' and 'rolling-ball' do)"
            )
        return self._script(self.robot if robot is None else robot)


def room() -> Room:
    """The 6 x 5 m room ``r1`` of setups (a)-(c)."""
    return Room("r1", 0.0, 0.0, 6.0, 5.0)


START = Place("r1_1", 0.6, 2.5, 0.0)


def make_robot(
    world: World, rng: np.random.Generator, noise: SensorNoise | None, config: RobotConfig | None
) -> SimulatedRobot:
    """The scenario's robot at ``r1_1``, with a child generator spawned from ``rng``."""
    return SimulatedRobot(world, rng.spawn(1)[0], noise, start="r1_1", config=config)


def count(n: int | None, lo: int, hi: int, rng: np.random.Generator, what: str) -> int:
    """``n`` checked to lie in ``[lo, hi]``, or drawn uniformly from it when ``None``."""
    if n is None:
        return int(rng.integers(lo, hi + 1))
    if not isinstance(n, int | np.integer) or not lo <= int(n) <= hi:
        raise InvalidWorldError(f"setup {what} takes {lo} to {hi} objects, got n={n!r}")
    return int(n)


def retry(build: Callable[[], Scenario | None], what: str) -> Scenario:
    """Call ``build`` until it returns a layout (it returns ``None`` to reject one)."""
    for _ in range(200):
        s = build()
        if s is not None:
            return s
    raise InvalidWorldError(f"could not lay out setup {what} after 200 tries")


def ring_places(
    world: World,
    centre: np.ndarray,
    radius: float,
    first: int,
    k: int,
    base: float,
    rng: np.random.Generator,
) -> bool:
    """Add ``k`` places on a ring around ``centre`` facing it; False if they do not fit."""
    angles = base + 2 * math.pi * np.arange(k) / k + rng.uniform(-0.2, 0.2)
    for j, a in enumerate(angles):
        for rr in (radius, radius * 0.8, radius * 1.2, radius * 0.65):
            p = centre + rr * np.array([math.cos(a), math.sin(a)])
            if not world.rooms[0].contains(p, margin=0.35) or world.clearance(p) < 0.45:
                continue
            try:
                world.add_place(
                    Place(f"r1_{first + j}", float(p[0]), float(p[1]), facing(p, centre))
                )
            except InvalidWorldError:
                continue
            break
        else:
            return False
    return True


def all_seen_from_start(world: World, names: Sequence[str], min_pixels: int = 20) -> bool:
    """Whether every named object covers ``min_pixels`` in the default camera from ``r1_1``."""
    from sensors.camera import cast

    view = cast(world, world.place_pose("r1_1"))
    px = view.pixels()
    return all(int(px[world.index_of(n)]) >= min_pixels for n in names)
