"""The e-nose and the robot's motion and self-localization."""

from __future__ import annotations

import numpy as np
import pytest

from sensors import (
    ElectronicNose,
    InvalidWorldError,
    Place,
    RobotConfig,
    SensorNoise,
    SimulatedRobot,
    UnknownPerceptIdError,
    UnknownPlaceError,
    World,
)

pytestmark = pytest.mark.open3d


def test_odor_only_sensed_up_close(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng, SensorNoise.perfect())
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    far = robot.smell(ids["cup"])
    assert far.id == ids["cup"]
    assert far.modality == "olfaction"
    assert "odor" in far.unobserved
    assert "odor" not in far.properties
    t0 = robot.clock
    cup_pos = next(p.position for p in robot.look() if robot.truth(p.id).name == "cup")
    assert small_world.places_within(cup_pos, 0.4 + 0.0675) == ("r1_5",)
    robot.move_to("r1_5")
    assert small_world.smellable_from("cup", "r1_5")
    assert not small_world.smellable_from("cup", "r1_1")
    near = robot.smell(ids["cup"])
    assert near.id == ids["cup"]
    assert dict(near.properties["odor"]) == {"ethanol": 1.0}
    assert robot.clock - t0 > robot.config.enose.sample_time  # sniffing takes time


def test_odorless_objects_smell_of_none(small_world: World) -> None:
    robot = SimulatedRobot(
        small_world, np.random.default_rng(0), SensorNoise.perfect(), start="r1_3"
    )
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    small_world.add_place(Place("r1_9", 3.8, 2.5, np.pi))
    robot.move_to("r1_9")
    s = robot.smell(ids["ball"])
    assert dict(s.properties["odor"]) == {"none": 1.0}


def test_smell_and_look_need_seen_percepts(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng)
    with pytest.raises(UnknownPerceptIdError, match="pi7"):
        robot.smell("pi7")
    with pytest.raises(UnknownPerceptIdError):
        robot.look(target="pi7")
    with pytest.raises(UnknownPerceptIdError):
        robot.truth("pi7")
    with pytest.raises(UnknownPlaceError):
        robot.move_to("r9_9")


def test_enose_confusion_matrix() -> None:
    nose = ElectronicNose()
    m = nose.confusion(0.9)
    assert m.shape == (len(nose.classes), len(nose.classes))
    assert np.allclose(m.sum(axis=1), 1.0)
    assert np.allclose(np.diag(m), 0.9)
    lik = nose.likelihood("ethanol", 0.9)
    assert lik["ethanol"] == pytest.approx(0.9)
    with pytest.raises(InvalidWorldError, match="not one of"):
        nose.sample("gasoline", 0.1, SensorNoise(), np.random.default_rng(0))


def test_move_report_cost_and_clock(small_world: World) -> None:
    robot = SimulatedRobot(small_world, np.random.default_rng(0), SensorNoise.perfect())
    assert robot.places == small_world.places
    assert robot.at == "r1_1"
    rep = robot.move_to("r1_3")
    assert rep.ok
    assert rep.reached == "r1_3"
    assert rep.reason == "arrived"
    assert rep.cost > 5.0  # around the can and the ball, not through them
    assert robot.clock == pytest.approx(rep.duration)
    assert rep.duration >= rep.cost / robot.config.speed
    assert robot.at == "r1_3"
    again = robot.move_to("r1_3")
    assert again.ok
    assert again.cost == 0.0
    assert robot.believed_pose() == pytest.approx(small_world.place_pose("r1_3"))


def test_localization_error_shifts_percepts(small_world: World) -> None:
    noise = SensorNoise.perfect(localization_sd=0.3)
    robot = SimulatedRobot(small_world, np.random.default_rng(1), noise)
    robot.move_to("r1_3")
    true, bel = np.array(robot.true_pose()), np.array(robot.believed_pose())
    err = bel[:2] - true[:2]
    assert np.linalg.norm(err) > 0.05
    can = small_world.object("can")
    (p,) = [p for p in robot.look() if robot.truth(p.id).name == "can"]
    assert p.position is not None
    # the percept is shifted roughly like the pose error (plus a rotation about the robot)
    assert np.linalg.norm(p.position - can.xy) > 0.05
    assert np.linalg.norm((p.position - can.xy) - err) < 0.1 + 3.0 * abs(bel[2] - true[2])


def test_turn_object_faces_the_mark_to_the_robot_within_reach(small_world: World) -> None:
    small_world.add_place(Place("r1_9", 3.6, 3.4, np.pi))  # 0.28 m from the bottle's surface
    robot = SimulatedRobot(small_world, np.random.default_rng(0), SensorNoise.perfect())
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    bottle = ids["bottle"]
    before = small_world.object("bottle")
    assert small_world.mark_visible_from("bottle", "r1_4")
    # out of reach from r1_1: nothing turns and no time passes
    t0 = robot.clock
    assert not robot.within_reach(bottle)
    assert robot.turn_object(bottle) is False
    assert small_world.object("bottle").yaw == before.yaw
    assert robot.clock == t0
    robot.move_to("r1_9")
    assert robot.within_reach(bottle)
    assert not small_world.mark_visible_from("bottle", "r1_9")
    seen = {robot.truth(p.id).name: p for p in robot.look(target=bottle)}
    assert "mark" not in seen["bottle"].properties
    t1 = robot.clock
    assert robot.turn_object(bottle) is True
    assert robot.clock - t1 == pytest.approx(robot.config.handle_time)
    after = small_world.object("bottle")
    assert (after.x, after.y) == (before.x, before.y)  # turned about its centre
    rx, ry, _ = robot.true_pose()
    direction = after.mark_direction()
    assert direction is not None
    assert np.cos(direction - np.arctan2(ry - after.y, rx - after.x)) == pytest.approx(1.0)
    assert small_world.mark_visible_from("bottle", "r1_9")
    assert not small_world.mark_visible_from("bottle", "r1_4")
    seen = {robot.truth(p.id).name: p for p in robot.look(target=bottle)}
    assert dict(seen["bottle"].properties["mark"]) == {"t": 1.0}  # the camera sees it now


def test_turn_object_without_a_mark_or_unseen(small_world: World) -> None:
    robot = SimulatedRobot(small_world, np.random.default_rng(0), SensorNoise.perfect())
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    robot.move_to("r1_5")  # within the e-nose's reach of the cup
    cup = small_world.object("cup")
    assert robot.turn_object(ids["cup"]) is True  # within reach, but no mark to turn
    assert small_world.object("cup").yaw == cup.yaw
    with pytest.raises(UnknownPerceptIdError, match="pi7"):
        robot.turn_object("pi7")
    with pytest.raises(InvalidWorldError, match="handle_time"):
        RobotConfig(handle_time=-1.0)
