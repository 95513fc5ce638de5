"""The Track setups: objects that move while the robot keeps an anchor (paper §2, Track).

Paper §2: while the robot acts, Track updates an anchor's position from new
percepts. Two generators give the two ways an anchored object moves:

* ``"moved-cup"`` :func:`moved_cup` -- a green cup with a mark (the target)
  and a look-alike green cup without one; the robot finds the target, turns
  to look elsewhere for a while, someone moves the target by a plausible
  amount meanwhile, and the robot looks back;
* ``"rolling-ball"`` :func:`rolling_ball` -- a red ball rolling at constant
  velocity across the robot's view while the robot looks once a second.

Each scenario carries its script (:meth:`Scenario.looks`): the moves, looks
and world changes, yielding the percepts of every look; what the anchoring
layer does with them (Find, then Track with a static or a constant-velocity
Kalman track) is the caller's. Percept ids are never needed: ground truth is
for scoring only (:meth:`Scenario.truth`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from functools import partial
from typing import Any

import numpy as np

from sensors._layout import bearing_point, facing, free_spot, objects_clear
from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.objects import Mark, Place, WorldObject
from sensors.robot import RobotConfig
from sensors.scenarios.base import (
    Look,
    Scenario,
    Target,
    all_seen_from_start,
    make_robot,
    retry,
    room,
)
from sensors.world import World

__all__ = ["TRACKING", "moved_cup", "rolling_ball"]

TRACKING = ("moved-cup", "rolling-ball")
"""The Track setups :func:`sensors.scenarios.make_scenario` accepts beside Table 1's."""

EYE = Place("r1_1", 1.2, 2.5, 0.0)
"""Where the robot stands, facing the objects (+x)."""

ELSEWHERE = Place("r1_2", 1.2, 2.5, math.pi / 2)
"""The same spot, facing the shelf by the +y wall: the robot has turned to look elsewhere."""


def _range(value: object, what: str, lo: float = 0.0) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise InvalidWorldError(
            f"{what} must be a pair of numbers (low, high), got {value!r}"
        ) from None
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b):
        raise InvalidWorldError(f"{what} must be finite with {lo} <= low <= high, got {value!r}")
    return a, b


def _positive(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidWorldError(f"{what} must be a number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise InvalidWorldError(f"{what} must be finite and >= 0, got {value!r}")
    return v


def _count(value: object, what: str, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or int(value) < lo:
        raise InvalidWorldError(f"{what} must be an integer >= {lo}, got {value!r}")
    return int(value)


def _ahead(eye: np.ndarray, p: np.ndarray, limit: float = math.radians(22.0)) -> bool:
    """Whether ``p`` is within ``limit`` of the +x heading from ``eye`` (the image is ±30°)."""
    return abs(facing(eye, p)) <= limit


def _go(robot: Any, place: str) -> None:
    """Drive to ``place``, again from where it stopped if a move stops part-way."""
    for _ in range(5):
        if robot.move_to(place).ok:
            return
    raise InvalidWorldError(f"the robot could not reach {place!r} in 5 tries")


def _look(robot: Any, phase: str) -> Look:
    return Look(phase, tuple(robot.look()), float(robot.clock), robot.at)


def _watch(robot: Any, phase: str, looks: int, period: float) -> Iterator[Look]:
    """``looks`` looks, one every ``period`` seconds (waiting between them)."""
    for k in range(looks):
        if k:
            robot.idle(max(0.0, period - float(robot.config.look_time)))
        yield _look(robot, phase)


def _cup_script(
    world: World,
    moved: tuple[float, float, float],
    away: float,
    find_looks: int,
    away_looks: int,
    back_looks: int,
    robot: Any,
) -> Iterator[Look]:
    """:func:`moved_cup`'s script (module level, so that a scenario pickles)."""
    yield from _watch(robot, "find", find_looks, 1.0)
    _go(robot, "r1_2")
    arrived = float(robot.clock)
    for k in range(away_looks):
        yield _look(robot, "away")
        if k == 0:  # someone moves the cup while the robot looks elsewhere
            world.set_pose("cup_1", *moved)
    robot.idle(max(0.0, arrived + away - float(robot.clock)))
    _go(robot, "r1_1")
    yield from _watch(robot, "back", back_looks, 1.0)


def _shelf(world: World, rng: np.random.Generator) -> None:
    """Something to look at from ``r1_2``: a box and a blue ball by the +y wall."""
    x = EYE.x + float(rng.uniform(-0.3, 0.3))
    world.add_object(WorldObject("shelf_box", "box", x - 0.3, 4.4, 0.0, "brown"))
    world.add_object(WorldObject("shelf_ball", "ball", x + 0.35, 4.3, 0.0, "blue"))


def moved_cup(
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    *,
    shift: tuple[float, float] = (0.4, 0.6),
    distractor_distance: tuple[float, float] = (1.0, 1.2),
    away: float = 60.0,
    find_looks: int = 3,
    away_looks: int = 5,
    back_looks: int = 3,
) -> Scenario:
    """A cup moved while the robot looks elsewhere; a look-alike cup stands nearby.

    The target ``cup_1`` is a green cup whose mark faces ``r1_1``, 1.4-2.0 m
    ahead; the look-alike ``cup_2`` (green, no mark) stands
    ``distractor_distance`` metres from it (by default just outside the gate
    the target's track has after a minute away, about 0.85 m). Both cups,
    before and after the move, lie within 22 degrees of the image's centre.
    The description is "the green cup with a mark", so Find from ``r1_1``
    anchors ``cup_1`` (one complete and one partial candidate, case 4); the
    mark is seen from one side only and the move turns the cup, so afterwards
    the two cups may look alike (Track ignores only percepts that contradict
    the anchor's properties, and an unseen mark does not).

    The script (:meth:`Scenario.looks`): ``find_looks`` ``"find"`` looks
    from ``r1_1``, one a second (a mark is not seen in every image: Find
    until anchored, then Track); the robot turns to ``r1_2`` (the same spot,
    facing the shelf by the wall) and takes ``away_looks`` ``"away"`` looks;
    after the first of them someone moves ``cup_1`` by ``shift`` metres
    (uniform) and turns it, in a direction at least 90 degrees from the
    look-alike's (so it ends up further from the look-alike than before) and
    where it is seen from ``r1_1``; the robot waits until it has been away
    ``away`` seconds, turns back to ``r1_1`` and takes ``back_looks``
    ``"back"`` looks, one a second (a look may miss the cup). ``info`` holds
    the move: ``moved_from``, ``moved_to``, ``shift``, ``distractor``.

    The default shift (0.4-0.6 m) is beyond the gate of a track that does
    not grow with time (about 0.3 m for a cup at 1.5 m) and inside the gate
    of a static Kalman track with the default process noise after a minute.
    """
    lo, hi = _range(shift, "moved_cup: shift")
    d_lo, d_hi = _range(distractor_distance, "moved_cup: distractor_distance", lo=0.2)
    away = _positive(away, "moved_cup: away")
    find_looks = _count(find_looks, "moved_cup: find_looks", 1)
    away_looks = _count(away_looks, "moved_cup: away_looks", 1)
    back_looks = _count(back_looks, "moved_cup: back_looks", 1)
    eye = EYE.xy

    def build() -> Scenario | None:
        world = World([room()], [EYE, ELSEWHERE])
        _shelf(world, rng)
        c = bearing_point(eye, 0.0, float(rng.uniform(1.4, 2.0)), float(rng.uniform(-0.25, 0.25)))
        yaw = float(rng.uniform(-math.pi, math.pi))
        target = WorldObject(
            "cup_1", "cup", float(c[0]), float(c[1]), yaw, "green",
            mark=Mark(facing(c, eye) - yaw, width=0.05, height=0.05),
        )  # fmt: skip
        a = float(rng.uniform(-math.pi, math.pi))
        d = c + float(rng.uniform(d_lo, d_hi)) * np.array([math.cos(a), math.sin(a)])
        other = WorldObject("cup_2", "cup", float(d[0]), float(d[1]),
                            float(rng.uniform(-math.pi, math.pi)), "green")  # fmt: skip
        b = a + math.pi + float(rng.uniform(-math.pi / 2, math.pi / 2))  # away from cup_2
        m = c + float(rng.uniform(lo, hi)) * np.array([math.cos(b), math.sin(b)])
        new_yaw = float(rng.uniform(-math.pi, math.pi))
        moved = target.moved(float(m[0]), float(m[1]), new_yaw)
        if not (
            _ahead(eye, d) and _ahead(eye, m)  # well inside the image, also when mislocalized
            and objects_clear([target, other], eye, 0.05)
            and objects_clear([moved, other], eye, 0.05)
        ):  # fmt: skip
            return None
        try:
            world.add_object(target)
            world.add_object(other)
            world.set_pose("cup_1", moved.x, moved.y, new_yaw)  # the move must be possible
        except InvalidWorldError:
            return None
        seen_after = all_seen_from_start(world, ["cup_1", "cup_2"])
        world.set_pose("cup_1", target.x, target.y, target.yaw)
        if not (
            seen_after
            and all_seen_from_start(world, ["cup_1", "cup_2"])
            and world.mark_visible_from("cup_1", "r1_1")
        ):
            return None

        desc = "(and (shape c1 = cup) (color c1 = green) (mark c1 = t))"
        return Scenario(
            "moved-cup",
            world,
            make_robot(world, rng, noise, config),
            (Target("c1", desc, "cup_1"),),
            info={
                "moved_from": (target.x, target.y),
                "moved_to": (moved.x, moved.y),
                "shift": float(np.linalg.norm(moved.xy - target.xy)),
                "distractor": "cup_2",
                "away": away,
            },
            _script=partial(
                _cup_script,
                world,
                (moved.x, moved.y, new_yaw),
                away,
                find_looks,
                away_looks,
                back_looks,
            ),
        )

    return retry(build, "moved-cup")


def rolling_ball(
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    *,
    speed: tuple[float, float] = (0.12, 0.25),
    looks: int = 12,
    period: float = 1.0,
) -> Scenario:
    """A red ball rolling at constant velocity across the view; the robot looks every ``period`` s.

    The ball ``ball`` (red) rolls at ``speed`` m/s (uniform) in a straight
    line across the line of sight of ``r1_1`` (within 30 degrees of
    perpendicular), its path's middle 2.6-3.6 m ahead; a green garbage can
    and a box stand off its path. The layout is checked by ray casting: the
    ball is seen from ``r1_1`` at every look time, and its path clears the
    walls, the other objects and the places (so it neither bounces nor stops
    during the script). The script (:meth:`Scenario.looks`): ``looks``
    ``"roll"`` looks from ``r1_1``, one every ``period`` seconds (the robot
    waits ``period - look_time`` between looks). ``info``: ``velocity``,
    ``start``, ``speed``, ``period``, ``looks``.

    The default speed is too fast for a static track (it lags the ball by
    more than its gate after a few looks) and easy for a constant-velocity one.
    """
    lo, hi = _range(speed, "rolling_ball: speed")
    looks = _count(looks, "rolling_ball: looks", 1)
    period = _positive(period, "rolling_ball: period")
    eye = EYE.xy
    cfg = config or RobotConfig()
    wait = max(0.0, period - cfg.look_time)
    times = cfg.look_time + (cfg.look_time + wait) * np.arange(looks)
    span = float(times[-1]) + period

    def build() -> Scenario | None:
        world = World([room()], [EYE])
        mid = bearing_point(eye, 0.0, float(rng.uniform(2.6, 3.6)), float(rng.uniform(-0.1, 0.1)))
        sight = facing(eye, mid)
        side = float(rng.choice([-1.0, 1.0]))
        heading = sight + side * math.pi / 2 + float(rng.uniform(-math.pi / 6, math.pi / 6))
        s = float(rng.uniform(lo, hi))
        v = s * np.array([math.cos(heading), math.sin(heading)])
        start = mid - v * span / 2
        path = start[None, :] + np.linspace(0.0, span, 60)[:, None] * v[None, :]
        ball = WorldObject("ball", "ball", float(start[0]), float(start[1]), 0.0, "red")
        r = ball.kind.footprint_radius
        if not all(world.rooms[0].contains(p, margin=r + 0.05) for p in path):
            return None
        try:
            world.add_object(ball)
        except InvalidWorldError:
            return None
        along = [(p, r) for p in path[::6]]
        for name, kind, color in (("can", "garbage-can", "green"), ("box", "box", "brown")):
            spot = free_spot(world, kind, rng, clear_of=list(path), clearance=0.35,
                             keep_view=[(eye, along)])  # fmt: skip
            if spot is None:
                return None
            world.add_object(WorldObject(name, kind, float(spot[0]), float(spot[1]),
                                         float(rng.uniform(-math.pi, math.pi)), color))  # fmt: skip
        free = world.clearances(path, ignore="ball") >= r
        places = np.linalg.norm(path - eye[None, :], axis=1) >= r + world.robot_radius
        if not (free.all() and places.all()):
            return None
        for t in times:
            world.set_pose("ball", *(start + v * t))
            if not all_seen_from_start(world, ["ball"]):
                return None
        world.set_pose("ball", float(start[0]), float(start[1]))
        world.set_velocity("ball", float(v[0]), float(v[1]))

        return Scenario(
            "rolling-ball",
            world,
            make_robot(world, rng, noise, config),
            (Target("b1", "(and (shape b1 = ball) (color b1 = red))", "ball"),),
            info={
                "velocity": (float(v[0]), float(v[1])),
                "start": (float(start[0]), float(start[1])),
                "speed": s,
                "period": period,
                "looks": looks,
            },
            _script=partial(_watch, phase="roll", looks=looks, period=period),
        )

    return retry(build, "rolling-ball")
