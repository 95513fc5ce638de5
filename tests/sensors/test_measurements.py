"""The robot reports what a real one does: relative measurements, odometry, pose fixes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from anchoring import Odometry, PoseFix
from sensors import Place, Room, SensorNoise, SimulatedRobot, World, WorldObject
from sensors.robot import NO_OBJECT
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d


def _between(a: tuple[float, float, float], b: tuple[float, float, float]) -> np.ndarray:
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, math.remainder(b[2] - a[2], 2 * math.pi)])


def _bearing_range(pose: tuple[float, float, float], xy: np.ndarray) -> np.ndarray:
    d = xy - np.array(pose[:2])
    b = math.remainder(math.atan2(d[1], d[0]) - pose[2], 2 * math.pi)
    return np.array([b, float(np.linalg.norm(d))])


def test_percepts_carry_bearing_and_range_from_the_stamped_pose(small_world: World) -> None:
    noise = SensorNoise.perfect(localization_sd=0.2, bearing_sd=0.01, position_sd=0.03)
    robot = SimulatedRobot(small_world, np.random.default_rng(3), noise)
    robot.move_to("r1_2")
    assert robot.pose_stamp == 1
    bel = robot.believed_pose()
    for p in robot.look():
        m = p.measurement
        assert m is not None and m.pose == robot.pose_stamp
        assert m.covariance.shape == (2, 2)
        # the world-frame position is the same measurement through the believed pose
        phi = bel[2] + m.bearing
        assert p.position is not None
        np.testing.assert_allclose(
            p.position, [bel[0] + m.range * math.cos(phi), bel[1] + m.range * math.sin(phi)]
        )
        # and the measurement itself is relative to the true pose: the localization
        # error does not enter it
        truth = _bearing_range(robot.true_pose(), robot.truth(p.id).xy)
        assert abs(math.remainder(m.bearing - truth[0], 2 * math.pi)) < 5 * math.sqrt(
            m.covariance[0, 0]
        )
        assert abs(m.range - truth[1]) < 5 * math.sqrt(m.covariance[1, 1])


def test_relative_measurements_agree_with_their_covariance() -> None:
    """Chi-square over the setups' looks, with the default noise (occlusions included)."""
    nees = []
    for seed in range(6):
        scenario = make_scenario("d", None, np.random.default_rng(seed))
        robot = scenario.robot
        for place in (*robot.places[1:], robot.places[0]):
            robot.move_to(place)
            for p in robot.look():
                m = p.measurement
                assert m is not None
                if robot.truth(p.id) is NO_OBJECT:  # a strip of wall: no truth to compare
                    continue
                e = np.array([m.bearing, m.range]) - _bearing_range(
                    robot.true_pose(), robot.truth(p.id).xy
                )
                e[0] = math.remainder(e[0], 2 * math.pi)
                nees.append(float(e @ np.linalg.solve(m.covariance, e)))
    n = len(nees)
    assert n > 50
    # overconfident measurements would put the sum far above the chi-square's 99.9 %;
    # a covariance much too large far below its 0.1 %
    total = sum(nees)
    assert total < 1.5 * stats.chi2.ppf(0.999, 2 * n)
    assert total > stats.chi2.ppf(0.001, 2 * n) / 1.5


def test_every_motion_is_an_odometry_step(small_world: World) -> None:
    robot = SimulatedRobot(small_world, np.random.default_rng(0), SensorNoise())
    assert robot.pose_stamp == 0 and robot.odometry == ()
    assert isinstance(robot.start_fix, PoseFix) and robot.start_fix.stamp == 0
    np.testing.assert_allclose(robot.start_fix.pose, robot.true_pose())
    rep = robot.move_to("r1_3")
    assert rep.reason == "arrived"
    assert isinstance(rep.odometry, Odometry)
    assert robot.odometry == (rep.odometry,)
    assert (rep.odometry.start, rep.odometry.end, robot.pose_stamp) == (0, 1, 1)
    assert rep.fix is not None and rep.fix.stamp == 1
    np.testing.assert_allclose(rep.fix.pose, robot.believed_pose())
    sd = SensorNoise().localization_sd
    np.testing.assert_allclose(np.diag(rep.fix.covariance)[:2], [sd**2, sd**2])
    again = robot.move_to("r1_3")  # a turn on the spot at most: a step, no fix
    assert again.reason == "already there"
    assert again.odometry is not None and again.odometry.start == 1 and again.fix is None
    seen = robot.look()
    assert {p.measurement.pose for p in seen if p.measurement} == {2}
    aimed = robot.look(target=seen[0].id)  # the turn to the target is a step of its own
    assert robot.pose_stamp == 3 and robot.odometry[-1].start == 2
    assert {p.measurement.pose for p in aimed if p.measurement} == {3}
    assert [s.start for s in robot.odometry] == [0, 1, 2]


def test_no_path_is_no_motion() -> None:
    world = World(
        [Room("r1", 0.0, 0.0, 3.0, 3.0), Room("r2", 5.0, 0.0, 8.0, 3.0)],
        [Place("r1_1", 1.0, 1.5, 0.0), Place("r2_1", 6.0, 1.5, 0.0)],
        [WorldObject("can", "garbage-can", 2.5, 1.5)],
    )
    robot = SimulatedRobot(world, np.random.default_rng(0))
    rep = robot.move_to("r2_1")
    assert rep.reason == "no path"
    assert rep.odometry is None and rep.fix is None and robot.pose_stamp == 0


def test_odometry_noise_agrees_with_its_covariance(small_world: World) -> None:
    noise = SensorNoise.perfect(odometry_sd=0.05, odometry_sd_theta=0.05)
    robot = SimulatedRobot(small_world, np.random.default_rng(7), noise)
    z = []
    for k in range(40):
        before = robot.true_pose()
        robot.move_to(small_world.places[(k * 3 + 1) % len(small_world.places)])
        after = robot.true_pose()
        step = robot.odometry[-1]
        e = step.delta - _between(before, after)
        e[2] = math.remainder(e[2], 2 * math.pi)
        z.append(e / np.sqrt(np.diag(step.covariance)))
    zz = np.concatenate(z)
    assert np.sum(zz**2) < stats.chi2.ppf(0.999, zz.size)
    assert np.sum(zz**2) > stats.chi2.ppf(0.001, zz.size)
    # without odometry noise the wheels measure the motion exactly
    exact = SimulatedRobot(small_world, np.random.default_rng(7), SensorNoise.perfect())
    before = exact.true_pose()
    exact.move_to("r1_3")
    np.testing.assert_allclose(exact.odometry[0].delta, _between(before, exact.true_pose()))


def test_odometry_noise_does_not_reshuffle_the_other_draws(small_world: World) -> None:
    """The odometry draws come from a child stream: a seed's percepts stay the same."""

    def run(scale: float) -> tuple[list[tuple[str, list[float]]], list[Odometry]]:
        base = SensorNoise()
        noise = base.with_(
            odometry_sd=base.odometry_sd * scale,
            odometry_sd_theta=base.odometry_sd_theta * scale,
            odometry_sd_theta_per_m=base.odometry_sd_theta_per_m * scale,
        )
        robot = SimulatedRobot(small_world, np.random.default_rng(11), noise)
        out = []
        for place in ("r1_2", "r1_3", "r1_4", "r1_1"):
            robot.move_to(place)
            out += [(p.id, p.position.tolist()) for p in robot.look() if p.position is not None]
            out.append(("pose", list(robot.true_pose())))
        return out, list(robot.odometry)

    seen1, odo1 = run(1.0)
    seen4, odo4 = run(4.0)
    assert seen1 == seen4
    assert [s.start for s in odo1] == [s.start for s in odo4]
    for a, b in zip(odo1, odo4, strict=True):
        va, vb = np.diag(a.covariance), np.diag(b.covariance)
        moved = va > 1e-8  # above the floor (0.1 mm, 0.1 mrad)
        assert moved.any()
        np.testing.assert_allclose(vb[moved], 16 * va[moved], rtol=1e-9)
        assert np.all(vb >= va)
        assert not np.allclose(a.delta, b.delta)
