"""Objects that move in the simulated world: constant velocity, walls, obstacles, places, the clock."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from sensors import (
    InvalidWorldError,
    Obstacle,
    Place,
    Room,
    SensorNoise,
    SimulatedRobot,
    UnknownObjectError,
    World,
    WorldObject,
)
from sensors.world import MOTION_STEP


def _world(obstacles: tuple[Obstacle, ...] = ()) -> World:
    return World(
        [Room("r", 0.0, 0.0, 4.0, 3.0)],
        [Place("p", 0.5, 0.5, 0.0)],
        [WorldObject("ball", "ball", 2.0, 1.5, color="red"), WorldObject("box", "box", 3.5, 2.6)],
        obstacles,
    )


def test_an_object_moves_at_its_velocity_and_the_rest_stay() -> None:
    w = _world()
    assert w.moving == () and w.time == 0.0
    w.set_velocity("ball", 0.2, -0.1)
    np.testing.assert_allclose(w.velocity("ball"), [0.2, -0.1])
    np.testing.assert_allclose(w.velocity("box"), [0.0, 0.0])
    w.advance(2.0)
    np.testing.assert_allclose(w.object("ball").xy, [2.4, 1.3])
    np.testing.assert_allclose(w.object("box").xy, [3.5, 2.6])
    assert w.time == 2.0 and w.moving == ("ball",)
    w.advance(1.0)  # the world does not run backwards
    assert w.time == 2.0
    np.testing.assert_allclose(w.object("ball").xy, [2.4, 1.3])
    w.set_velocity("ball", 0, 0)  # stopped
    w.advance(5.0)
    np.testing.assert_allclose(w.object("ball").xy, [2.4, 1.3])
    assert w.moving == ()


def test_advancing_in_steps_or_at_once_ends_in_the_same_place() -> None:
    """Exactly with walls only; a stop against an object may differ by one motion step."""
    a, b = (World([Room("r", 0.0, 0.0, 4.0, 3.0)], [], [WorldObject("ball", "ball", 2.0, 1.5)])
            for _ in range(2))  # fmt: skip
    for w in (a, b):
        w.set_velocity("ball", 0.37, 0.23)
    for t in np.linspace(0.5, 20.0, 40):
        a.advance(float(t))
    b.advance(20.0)
    np.testing.assert_allclose(a.object("ball").xy, b.object("ball").xy, atol=1e-9)
    np.testing.assert_allclose(a.velocity("ball"), b.velocity("ball"))


def test_an_object_bounces_off_the_walls_and_stays_in_its_room() -> None:
    w = World([Room("r", 0.0, 0.0, 4.0, 3.0)], [], [WorldObject("ball", "ball", 2.0, 1.5)])
    w.set_velocity("ball", 1.0, 0.0)
    w.advance(2.5)  # 2.5 m east: hits x = 3.9 (wall minus radius) after 1.9 m, back 0.6 m
    np.testing.assert_allclose(w.object("ball").xy, [3.3, 1.5])
    np.testing.assert_allclose(w.velocity("ball"), [-1.0, 0.0])
    w.set_velocity("ball", 0.7, -0.45)
    for t in np.arange(3.0, 60.0, 0.7):
        w.advance(float(t))
        assert w.rooms[0].contains(w.object("ball").xy, margin=0.1 - 1e-9)
    assert np.linalg.norm(w.velocity("ball")) == pytest.approx(np.hypot(0.7, 0.45))


def test_an_object_stops_short_of_objects_obstacles_and_places() -> None:
    w = _world()
    w.set_velocity("ball", 0.3, 0.22)  # towards the box at (3.5, 2.6)
    w.advance(30.0)
    assert w.moving == ()
    gap = np.linalg.norm(w.object("ball").xy - w.object("box").xy) - 0.1 - 0.25
    assert 0.0 <= gap <= MOTION_STEP + 1e-9
    w2 = _world((Obstacle("table", 1.0, 1.5, (0.6, 0.4, 0.7)),))
    w2.set_velocity("ball", -0.5, 0.0)
    w2.advance(10.0)
    assert 0.1 <= w2.obstacles[0].distance(w2.object("ball").xy) <= 0.1 + MOTION_STEP + 1e-9
    w3 = _world()
    w3.set_velocity("ball", -0.3, -0.2)  # towards the place p at (0.5, 0.5)
    w3.advance(20.0)
    d = np.linalg.norm(w3.object("ball").xy - w3.place("p").xy)
    assert 0.1 + w3.robot_radius <= d <= 0.1 + w3.robot_radius + MOTION_STEP + 1e-9
    assert w3.moving == ()


def test_bad_velocities_and_times_are_typed_errors() -> None:
    w = _world()
    for bad in (float("nan"), float("inf"), "0.1", None, True):
        with pytest.raises(InvalidWorldError, match="vx"):
            w.set_velocity("ball", bad, 0.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidWorldError, match="vy"):
        w.set_velocity("ball", 0.0, float("-inf"))
    with pytest.raises(UnknownObjectError, match="nothing"):
        w.set_velocity("nothing", 0.1, 0.0)
    with pytest.raises(InvalidWorldError, match="time"):
        w.advance(float("nan"))
    assert w.moving == ()


def test_moving_objects_survive_pickling_and_removal() -> None:
    w = _world()
    w.set_velocity("ball", 0.1, 0.0)
    copy = pickle.loads(pickle.dumps(w))
    copy.advance(1.0)
    np.testing.assert_allclose(copy.object("ball").xy, [2.1, 1.5])
    np.testing.assert_allclose(w.object("ball").xy, [2.0, 1.5])
    w.remove_object("ball")
    assert w.moving == ()
    w.advance(3.0)


@pytest.mark.open3d
def test_the_robot_sees_a_moving_object_where_it_is_at_the_time_of_the_look() -> None:
    w = World(
        [Room("r", 0.0, 0.0, 6.0, 5.0)],
        [Place("r1_1", 0.8, 2.5, 0.0)],
        [WorldObject("ball", "ball", 3.0, 1.8, color="red")],
    )
    w.set_velocity("ball", 0.0, 0.2)
    robot = SimulatedRobot(w, np.random.default_rng(0), SensorNoise.perfect())
    robot.idle(4.0)
    (p,) = robot.look()
    assert p.time == robot.clock == 5.0 == w.time
    np.testing.assert_allclose(w.object("ball").xy, [3.0, 2.8])
    assert p.position is not None
    np.testing.assert_allclose(p.position, [3.0, 2.8], atol=0.03)
