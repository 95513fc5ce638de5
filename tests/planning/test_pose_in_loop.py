"""The running loop reads the pose graph (issue 12.3): positions and ``near`` carry odometry noise.

A can is seen from the start (pose 0, known exactly), the robot drives to
another place, and a ball 0.9 m from the can is seen from there (the can is
out of view): how well the ball is placed relative to the can is the
odometry's doing. The robot reports no self-localization fixes (a dead
reckoning robot), so the odometry noise is all the pose uncertainty there is.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from anchoring import AnchorStore, PoseFix
from anchoring.syntax import parse_description
from belief.object_map import ObjectMap
from planning.recovery.executor import ExecutionContext, RecoveryRound, default_registry
from planning.recovery.robot import MalformedReportError
from sensors import Place, Room, SensorNoise, SimulatedRobot, World, WorldObject

pytestmark = pytest.mark.open3d

SEED = 3
"""A seed whose odometry error leaves the graph's means within ``near`` (checked below)."""


def _world() -> World:
    return World(
        [Room("r1", 0.0, 0.0, 6.0, 5.0)],
        [Place("r1_1", 0.8, 2.5, -0.26), Place("r1_2", 1.3, 3.4, 0.26)],
        [
            WorldObject("can", "garbage-can", 2.0, 2.5, color="green"),
            WorldObject("ball", "ball", 2.0, 3.4, color="red"),
        ],
    )


class DeadReckoning:
    """A simulated robot whose self-localization gives no fixes: odometry is all it has."""

    def __init__(self, robot: SimulatedRobot) -> None:
        self._robot = robot

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    @property
    def fixes(self) -> tuple[PoseFix, ...]:
        return ()


def _run(odometry_sd: float, seed: int = SEED) -> tuple[ExecutionContext, DeadReckoning]:
    """Look at the can, drive (the loop's ``goto`` task), look at the ball."""
    noise = SensorNoise.perfect(
        position_sd=0.03,
        position_sd_per_m=0.03,
        bearing_sd=0.01,
        localization_sd=0.04,
        localization_sd_theta=0.02,
        odometry_sd=odometry_sd,
        odometry_sd_theta=0.03,
        odometry_sd_theta_per_m=0.01,
    )
    robot = DeadReckoning(SimulatedRobot(_world(), np.random.default_rng(seed), noise))
    ctx = ExecutionContext(robot, AnchorStore(), {})  # type: ignore[arg-type]
    first = ctx.look()
    default_registry().run(ctx, "(goto r1_2)")
    second = ctx.look()
    assert [robot.truth(ctx.sensor_id(p.id)).name for p in first] == ["can"]
    assert [robot.truth(ctx.sensor_id(p.id)).name for p in second] == ["ball"]
    return ctx, robot


def _ids(ctx: ExecutionContext, robot: DeadReckoning) -> tuple[str, str]:
    by_name = {robot.truth(ctx.sensor_id(o)).name: o for o in ctx.percepts}
    return by_name["can"], by_name["ball"]


def _near_decision(ctx: ExecutionContext, can: str) -> str:
    """The loop's ``(anchor-find b1)`` for a ball searched near the can: ``near!``'s value."""
    ctx.descriptions["b1"] = parse_description("(and (shape b1 = ball))", primary="b1")
    ctx.round = RecoveryRound(searched={"b1": ("near", (can,))})
    observed = {o.name: o.value for o in default_registry().run(ctx, "(anchor-find b1)")}
    assert observed["seen!"] == "t"
    return observed["near!"]


def test_the_position_covariance_the_loop_reads_grows_with_odometry_noise() -> None:
    sds = (0.001, 0.05, 0.2, 0.6)
    spreads = []
    for sd in sds:
        ctx, robot = _run(sd)
        can, ball = _ids(ctx, robot)
        assert ctx.positions is not None and ball in ctx.positions
        cov = ctx.percepts[ball].covariance  # the fused percept: what matching and planning see
        assert cov is not None
        _, graph_cov = ctx.positions.position(ball)
        np.testing.assert_allclose(cov[:2, :2], graph_cov, rtol=1e-9, atol=1e-12)
        spreads.append(float(np.sqrt(np.trace(cov[:2, :2]))))
        # the can was seen from the start pose: odometry does not touch it
        can_cov = ctx.percepts[can].covariance
        assert can_cov is not None and float(np.sqrt(np.trace(can_cov))) < 0.1
    assert all(b > a for a, b in itertools.pairwise(spreads)), spreads
    assert spreads[0] < 0.1 and spreads[-1] > 0.5, spreads  # about 0.6 m/m x 0.9 m driven, x2 axes


def test_the_loops_near_decision_follows_the_covariance() -> None:
    ctx, robot = _run(0.001)
    can, ball = _ids(ctx, robot)
    assert _near_decision(ctx, can) == can  # well placed: 0.9 m is near (degree ~0.63)

    ctx, robot = _run(0.6)
    can, ball = _ids(ctx, robot)
    near = ctx.vocabulary.relation("near")
    a, b = ctx.percepts[can], ctx.percepts[ball]
    point = near.membership(a.distance_to(b))  # type: ignore[arg-type]
    assert point >= ctx.near_threshold  # the graph's means alone are still near ...
    assert ctx.relation_degree(near, a, b) < ctx.near_threshold  # ... their spread is not
    assert _near_decision(ctx, can) == "f"


def test_without_the_graph_the_loop_decides_otherwise(monkeypatch: pytest.MonkeyPatch) -> None:
    """The graph decides: with its update a no-op the same run says the ball is near."""
    ctx, robot = _run(0.6)
    can, _ = _ids(ctx, robot)
    assert _near_decision(ctx, can) == "f"

    monkeypatch.setattr(ObjectMap, "observe", lambda self, *a, **k: [])
    ctx, robot = _run(0.6)
    can, ball = _ids(ctx, robot)
    assert ctx.positions is not None and len(ctx.positions) == 0
    assert _near_decision(ctx, can) == can
    cov = ctx.percepts[ball].covariance  # the track's: the odometry's noise is not in it
    assert cov is not None and float(np.sqrt(np.trace(cov[:2, :2]))) < 0.2


def test_a_robot_without_odometry_keeps_the_percepts_positions() -> None:
    class NoOdometry:
        """Only the Robot protocol's members: no start_fix, no odometry log."""

        def __init__(self, robot: SimulatedRobot) -> None:
            self._robot = robot

        def __getattr__(self, name: str) -> object:
            if name in ("odometry", "start_fix", "fixes"):
                raise AttributeError(name)
            return getattr(self._robot, name)

    robot = NoOdometry(SimulatedRobot(_world(), np.random.default_rng(0)))
    ctx = ExecutionContext(robot, AnchorStore(), {})  # type: ignore[arg-type]
    assert ctx.positions is None
    (p,) = ctx.look()
    near = ctx.vocabulary.relation("near")
    assert ctx.percepts[p.id].position is not None
    assert ctx.relation_degree(near, ctx.percepts[p.id], ctx.percepts[p.id]) == 1.0


def test_a_measurement_from_a_pose_the_odometry_does_not_reach_is_a_robot_error() -> None:
    class Ahead:
        def __init__(self, robot: SimulatedRobot) -> None:
            self._robot = robot

        def __getattr__(self, name: str) -> object:
            return getattr(self._robot, name)

        @property
        def odometry(self) -> tuple[()]:
            return ()  # the log lags behind the percepts' stamps

        @property
        def fixes(self) -> tuple[()]:
            return ()

    inner = SimulatedRobot(_world(), np.random.default_rng(0))
    inner.move_to("r1_2")
    ctx = ExecutionContext(Ahead(inner), AnchorStore(), {})  # type: ignore[arg-type]
    with pytest.raises(MalformedReportError, match="stamped pose 1"):
        ctx.look()
