"""The pose graph fed by the simulated robot: positions and ``near`` carry the localization error."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import stats

from anchoring import DEFAULT_VOCABULARY, Odometry, PoseFix, RelativeMeasurement
from belief import BeliefError, PoseGraph, PoseStampError, UnknownFluentError, near_degree
from sensors import Place, Room, SensorNoise, SimulatedRobot, World, WorldObject
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d

NEAR = DEFAULT_VOCABULARY.relation("near")


def _noise(scale: float = 1.0) -> SensorNoise:
    """The default noise, odometry scaled; no gross localization errors (a fix's
    covariance does not cover them: the robot does not know when they happen)."""
    base = SensorNoise(gross_localization_rate=0.0)
    return base.with_(
        odometry_sd=base.odometry_sd * scale,
        odometry_sd_theta=base.odometry_sd_theta * scale,
        odometry_sd_theta_per_m=base.odometry_sd_theta_per_m * scale,
    )


Readings = list[tuple[str, RelativeMeasurement]]


def _feed(
    robot: SimulatedRobot, places: tuple[str, ...], fixes: bool
) -> tuple[PoseGraph, Readings]:
    """Drive through ``places``, looking at each, feeding the graph as the robot goes.

    Keys are the true objects (a perfect association); returns the graph and the readings.
    """
    graph = PoseGraph(robot.start_fix)
    readings: Readings = []

    def look() -> None:
        for p in robot.look():
            assert p.measurement is not None
            readings.append((robot.truth(p.id).name, p.measurement))
            graph.measured(*readings[-1])

    look()
    for place in places:
        report = robot.move_to(place)
        graph.follow(robot.odometry)
        if fixes and report.fix is not None:
            graph.localized(report.fix)
        look()
    return graph, readings


def _tour(
    seed: int, scale: float, fixes: bool, perception: str = "cloud"
) -> tuple[SimulatedRobot, PoseGraph]:
    """Setup d (six objects, ten places): every place once, then home."""
    robot = make_scenario("d", None, np.random.default_rng(seed), noise=_noise(scale)).robot
    robot.perception = perception
    return robot, _feed(robot, (*robot.places[1:], robot.places[0]), fixes)[0]


@pytest.mark.parametrize("fixes", [True, False], ids=["with-fixes", "odometry-only"])
def test_positions_agree_with_the_truth_within_their_covariance(fixes: bool) -> None:
    nees = []
    for seed in range(5):
        robot, graph = _tour(seed, 1.0, fixes)
        assert len(graph.names()) >= 4
        for key in graph.names():
            mean, cov = graph.position(key)
            e = mean - robot.world.object(key).xy
            nees.append(float(e @ np.linalg.solve(cov, e)))
    dof = 2 * len(nees)
    assert stats.chi2.ppf(0.001, dof) < sum(nees) < stats.chi2.ppf(0.999, dof)


def test_position_covariance_grows_with_odometry_noise() -> None:
    """Same seed, same trajectory and percepts: only the odometry noise is four times larger."""
    # id percepts: with the point cloud's centimetre ranges the graph's relinearization moves
    # a covariance by 1e-5 m^2 either way, more than the growth this compares
    for fixes in (False, True):
        _, low = _tour(3, 1.0, fixes, "ids")
        _, high = _tour(3, 4.0, fixes, "ids")
        assert low.names() == high.names()
        for key in low.names():
            grown = high.position(key)[1] - low.position(key)[1]
            assert np.linalg.eigvalsh(grown).min() > 0.0, key  # strictly larger (Loewner)
    # without fixes the odometry is all the robot knows of its pose: much larger
    _, low = _tour(3, 1.0, False, "ids")
    _, high = _tour(3, 4.0, False, "ids")
    assert (
        max(np.trace(high.position(k)[1]) / np.trace(low.position(k)[1]) for k in low.names()) > 4
    )


def _two_objects() -> World:
    """A can seen only from ``start`` and a ball 0.8 m from it seen only from ``back``,
    after a drive to ``side`` (which sees neither): their relative position is known
    only through the odometry of that drive."""
    return World(
        [Room("r1", 0.0, 0.0, 8.0, 6.0)],
        [
            Place("start", 1.2, 2.5, 0.0),
            Place("side", 1.2, 1.0, -math.pi / 2),
            Place("back", 1.2, 3.5, 0.0),
        ],
        [
            WorldObject("can", "garbage-can", 2.2, 2.5, color="green"),
            WorldObject("ball", "ball", 2.2, 3.3, color="red"),
        ],
    )


def _near_run(seed: int, scale: float) -> tuple[SimulatedRobot, PoseGraph, Readings]:
    robot = SimulatedRobot(  # id percepts: the readings these seeds were chosen with
        _two_objects(),
        np.random.default_rng(seed),
        _noise(scale).with_(move_failure_prob=0.0),
        perception="ids",
    )
    return robot, *_feed(robot, ("side", "back"), fixes=False)


def _difference_covariance(graph: PoseGraph, a: str, b: str) -> np.ndarray:
    j = graph.joint(a, b)
    return j[:2, :2] + j[2:, 2:] - j[:2, 2:] - j[2:, :2]


def test_near_decisions_follow_the_odometry_noise() -> None:
    robot, low, readings = _near_run(0, 1.0)
    assert sorted((k, m.pose) for k, m in readings) == [("ball", 2), ("can", 0)]
    truth = float(np.linalg.norm(robot.world.object("can").xy - robot.world.object("ball").xy))
    assert NEAR.membership(truth) >= NEAR.threshold  # truly near
    _, high, _ = _near_run(0, 4.0)
    assert low.near("can", "ball") >= NEAR.threshold  # odometry x1: (near can ball) = t
    assert high.near("can", "ball") < NEAR.threshold  # x4: not t any more
    # ... because of the covariance: the means alone still say near at x4
    (ma, _), (mb, _) = high.position("can"), high.position("ball")
    assert NEAR.membership(float(np.linalg.norm(mb - ma))) >= NEAR.threshold


def test_near_decisions_over_seeds() -> None:
    """Over 12 seeds: (near can ball) = t almost always at x1, mostly not at x4, and
    the means alone would have said t far more often at x4."""
    decided = {1.0: 0, 4.0: 0}
    by_means = 0
    for seed in range(12):
        for scale in decided:
            _, graph, _ = _near_run(seed, scale)
            decided[scale] += graph.near("can", "ball") >= NEAR.threshold
            if scale == 4.0:
                (ma, _), (mb, _) = graph.position("can"), graph.position("ball")
                by_means += NEAR.membership(float(np.linalg.norm(mb - ma))) >= NEAR.threshold
    assert decided[1.0] >= 10
    assert decided[4.0] <= 6
    assert by_means >= decided[4.0] + 3


def test_near_follows_the_covariance_alone() -> None:
    """The same readings with a larger odometry sd: the means cannot move (the graph has
    no loop), the covariance of the difference grows, and the degree of ``near`` falls."""
    flipped = 0
    for seed in range(6):
        robot, _, readings = _near_run(seed, 1.0)
        graphs = []
        for scale in (1.0, 2.0, 4.0):
            g = PoseGraph(robot.start_fix)
            for step in robot.odometry:  # all the odometry first: readings of earlier poses
                g.moved(Odometry(step.start, step.delta, step.covariance * scale**2))
            for key, m in readings:
                g.measured(key, m)
            graphs.append(g)
        for key in ("can", "ball"):
            for g in graphs[1:]:
                np.testing.assert_allclose(
                    g.position(key)[0], graphs[0].position(key)[0], atol=1e-6
                )
        diffs = [_difference_covariance(g, "can", "ball") for g in graphs]
        assert all(np.linalg.eigvalsh(b - a).min() > 0.0 for a, b in itertools.pairwise(diffs))
        degrees = [g.near("can", "ball") for g in graphs]
        assert degrees[0] > degrees[1] > degrees[2]
        assert degrees[0] - degrees[2] > 0.05
        # the crisp degree of the (shared) means is what ignoring the covariance gives
        (ma, _), (mb, _) = graphs[0].position("can"), graphs[0].position("ball")
        assert NEAR.membership(float(np.linalg.norm(mb - ma))) >= degrees[0]
        flipped += degrees[0] >= NEAR.threshold > degrees[2]
    assert flipped >= 1


def _fix(stamp: int, pose: tuple[float, float, float], sd: float = 0.05) -> PoseFix:
    return PoseFix(stamp, pose, np.diag([sd, sd, sd / 2]) ** 2)


def test_stamps_and_typed_errors() -> None:
    graph = PoseGraph(_fix(5, (0.0, 0.0, 0.0), 1e-3))  # a robot that numbered poses from 5
    assert graph.stamp == 5
    cov = np.diag([0.02, 0.02, 0.01]) ** 2
    steps = [Odometry(5 + k, (0.5, 0.0, 0.1), cov) for k in range(3)]
    assert graph.moved(steps[0]) == 6
    with pytest.raises(PoseStampError, match="in already"):
        graph.moved(steps[0])
    with pytest.raises(PoseStampError, match="steps from 6 to 7 are missing"):
        graph.moved(steps[2])
    assert graph.follow(steps) == 8  # skips the step it has, adds the others
    assert graph.follow(steps) == 8
    m = RelativeMeasurement(0.2, 1.5, np.diag([0.01, 0.03]) ** 2, 6)
    graph.measured("cup", m)  # from an earlier pose
    with pytest.raises(PoseStampError, match="feed the odometry up to it first"):
        graph.measured("cup", RelativeMeasurement(0.2, 1.5, m.covariance, 9))
    with pytest.raises(PoseStampError, match=r"poses 5\.\.8"):
        graph.localized(_fix(4, (0.0, 0.0, 0.0)))
    loose = np.trace(graph.robot_pose()[1])
    graph.localized(_fix(8, tuple(graph.robot_pose()[0])))  # type: ignore[arg-type]
    assert np.trace(graph.robot_pose()[1]) < loose
    assert graph.robot_pose(5)[1][0, 0] < 1e-5
    mean, cov2 = graph.position("cup")
    assert mean.shape == (2,) and cov2.shape == (2, 2)
    with pytest.raises(UnknownFluentError, match="'mug'"):
        graph.position("mug")
    with pytest.raises(BeliefError, match="takes an Odometry"):
        graph.moved((0.5, 0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(BeliefError, match="takes a RelativeMeasurement"):
        graph.measured("cup", (0.2, 1.5))  # type: ignore[arg-type]
    with pytest.raises(BeliefError, match="takes a PoseFix"):
        graph.localized((0.0, 0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(BeliefError, match="starts from a PoseFix"):
        PoseGraph((0.0, 0.0, 0.0))  # type: ignore[arg-type]


def test_joint_covariance_counts_the_shared_pose() -> None:
    """Two objects seen from one uncertain pose: their difference is better known than
    either position, and ``near`` reads the joint covariance (compare near_degree)."""
    graph = PoseGraph(_fix(0, (0.0, 0.0, 0.0), 0.3))
    cov = np.diag([0.01, 0.02]) ** 2
    graph.measured("can", RelativeMeasurement(0.0, 2.0, cov, 0))
    graph.measured("ball", RelativeMeasurement(0.35, 2.1, cov, 0))
    j = graph.joint("can", "ball")
    diff = j[:2, :2] + j[2:, 2:] - j[:2, 2:] - j[2:, :2]
    assert np.trace(diff) < 0.1 * np.trace(j[:2, :2] + j[2:, 2:])
    (ma, ca), (mb, cb) = graph.position("can"), graph.position("ball")
    deg = graph.near("can", "ball")
    assert deg == pytest.approx(
        near_degree(NEAR, ma, j[:2, :2], mb, j[2:, 2:], cross=j[:2, 2:]), abs=1e-12
    )
    assert deg > near_degree(NEAR, ma, ca, mb, cb)  # ignoring the correlation blurs it
