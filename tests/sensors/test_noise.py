"""The noise parameters demonstrably change what is perceived (fixed seeds, binomial bounds)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sensors import Place, Room, SensorNoise, SimulatedRobot, World, WorldObject
from sensors.camera import View, cast, detect

pytestmark = pytest.mark.open3d

N = 400


def _within(k: int, n: int, p: float) -> bool:
    """k successes out of n are within 4 binomial standard deviations of p."""
    return abs(k / n - p) <= 4.0 * math.sqrt(max(p * (1 - p), 1e-4) / n) + 1e-9


def _views(world: World, place: str) -> View:
    return cast(world, world.place_pose(place))


def _repeat(world: World, view: View, noise: SensorNoise, seed: int = 7) -> list[list]:
    rng = np.random.default_rng(seed)
    return [detect(world, view, noise, rng) for _ in range(N)]


@pytest.mark.parametrize("rate", [0.0, 0.3])
def test_missed_detections(small_world: World, rate: float) -> None:
    runs = _repeat(small_world, _views(small_world, "r1_1"), SensorNoise(miss_rate=rate))
    found = sum(any(d.name == "can" for d in r) for r in runs)
    assert _within(N - found, N, rate)


@pytest.mark.parametrize("rate", [0.0, 0.4])
def test_color_and_shape_confusion(small_world: World, rate: float) -> None:
    noise = SensorNoise.perfect(color_confusion=rate, shape_confusion=rate / 2)
    runs = _repeat(small_world, _views(small_world, "r1_1"), noise)
    cans = [d for r in runs for d in r if d.name == "can"]
    assert len(cans) == N
    assert _within(sum(d.color != "green" for d in cans), N, rate)
    assert _within(sum(d.shape != "garbage-can" for d in cans), N, rate / 2)
    if rate:
        assert {d.color for d in cans} == {"green", "olive"}


@pytest.mark.parametrize("p", [1.0, 0.5])
def test_mark_detection_probability(small_world: World, p: float) -> None:
    runs = _repeat(
        small_world, _views(small_world, "r1_4"), SensorNoise.perfect(mark_detect_prob=p)
    )
    seen = sum(d.mark_seen for r in runs for d in r if d.name == "bottle")
    assert _within(seen, N, p)


@pytest.mark.parametrize("rate", [0.0, 0.25])
def test_false_marks(small_world: World, rate: float) -> None:
    runs = _repeat(
        small_world, _views(small_world, "r1_1"), SensorNoise.perfect(false_mark_rate=rate)
    )
    # from r1_1 the bottle's mark faces away and the can has none: any mark is false
    assert _within(sum(d.mark_seen for r in runs for d in r if d.name == "can"), N, rate)
    assert _within(sum(d.mark_seen for r in runs for d in r if d.name == "bottle"), N, rate)


def test_min_pixels_and_range(small_world: World) -> None:
    view = _views(small_world, "r1_1")
    rng = np.random.default_rng(0)
    assert detect(small_world, view, SensorNoise.perfect(min_pixels=100_000), rng) == []
    assert detect(small_world, view, SensorNoise.perfect(max_range=1.0), rng) == []
    cup_px = int(view.pixels()[small_world.index_of("cup")])
    names = {
        d.name for d in detect(small_world, view, SensorNoise.perfect(min_pixels=cup_px + 1), rng)
    }
    assert "cup" not in names
    assert "can" in names


def _half_hidden() -> World:
    return World(
        [Room("r", 0.0, 0.0, 8.0, 5.0)],
        [Place("p", 0.5, 2.5, 0.0)],
        [
            WorldObject("front", "garbage-can", 2.5, 2.5, color="green"),
            WorldObject("back", "garbage-can", 4.5, 2.85, color="green"),
        ],
    )


def test_partial_occlusion_raises_confusion() -> None:
    w = _half_hidden()
    view = _views(w, "p")
    runs = _repeat(w, view, SensorNoise.perfect(occluded_confusion=0.5))
    back = [d for r in runs for d in r if d.name == "back"]
    front = [d for r in runs for d in r if d.name == "front"]
    assert len(back) == N
    assert back[0].visible_fraction < 0.5
    assert all(d.shape == "garbage-can" and d.color == "green" for d in front)
    assert _within(sum(d.color != "green" for d in back), N, 0.5)
    # and a mostly hidden object is not detected at all
    assert not any(
        d.name == "back"
        for d in detect(
            w, view, SensorNoise.perfect(min_visible_fraction=0.9), np.random.default_rng(0)
        )
    )


def test_position_noise_grows_with_range() -> None:
    w = World(
        [Room("r", 0.0, 0.0, 10.0, 4.0)],
        [Place("p", 0.5, 2.0, 0.0)],
        [WorldObject("near", "garbage-can", 2.0, 2.6), WorldObject("far", "garbage-can", 8.0, 1.4)],
    )
    noise = SensorNoise.perfect(position_sd=0.02, position_sd_per_m=0.03, bearing_sd=0.01)
    runs = _repeat(w, _views(w, "p"), noise)
    spread = {}
    for name in ("near", "far"):
        pts = np.array([d.position for r in runs for d in r if d.name == name])
        spread[name] = float(np.sqrt(np.trace(np.cov(pts.T))))
        truth = w.object(name).xy
        assert np.linalg.norm(pts.mean(axis=0) - truth) < 0.05  # unbiased after the correction
    assert spread["far"] > 2.5 * spread["near"]
    # range sd at ~7.6 m: 0.02 + 0.03 * 7.6 = 0.25 m; lateral 0.076 m
    assert spread["far"] == pytest.approx(math.hypot(0.02 + 0.03 * 7.6, 0.076), rel=0.2)
    still = _repeat(w, _views(w, "p"), SensorNoise.perfect())
    assert len({tuple(np.round(d.position, 9)) for r in still for d in r if d.name == "far"}) == 1


@pytest.mark.parametrize("accuracy", [1.0, 0.6])
def test_enose_accuracy(small_world: World, accuracy: float) -> None:
    robot = SimulatedRobot(
        small_world, np.random.default_rng(5), SensorNoise.perfect(enose_accuracy=accuracy)
    )
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    robot.move_to("r1_5")
    reports = [robot.smell(ids["cup"]).most_likely("odor") for _ in range(N)]
    assert _within(sum(r == "ethanol" for r in reports), N, accuracy)


@pytest.mark.parametrize("p", [0.0, 0.5])
def test_move_failures(small_world: World, p: float) -> None:
    robot = SimulatedRobot(
        small_world, np.random.default_rng(9), SensorNoise.perfect(move_failure_prob=p)
    )
    fails = 0
    for i in range(100):
        rep = robot.move_to("r1_3" if i % 2 == 0 else "r1_1")
        if not rep.ok:
            fails += 1
            assert rep.reached is None
            assert robot.at is None
            assert rep.reason == "stopped part-way"
            robot.move_to("r1_1")  # recover
    assert _within(fails, 100, p)


@pytest.mark.parametrize("sd", [0.0, 0.1])
def test_localization_error(small_world: World, sd: float) -> None:
    robot = SimulatedRobot(
        small_world,
        np.random.default_rng(2),
        SensorNoise.perfect(localization_sd=sd, localization_sd_theta=sd / 5),
    )
    errs = []
    for i in range(200):
        robot.move_to("r1_3" if i % 2 == 0 else "r1_2")
        errs.append(np.subtract(robot.believed_pose(), robot.true_pose()))
    e = np.array(errs)
    e[:, 2] = np.remainder(e[:, 2] + np.pi, 2 * np.pi) - np.pi
    assert np.std(e[:, 0]) == pytest.approx(sd, abs=0.02)
    assert np.std(e[:, 2]) == pytest.approx(sd / 5, abs=0.01)


def test_gross_localization_errors(small_world: World) -> None:
    robot = SimulatedRobot(
        small_world,
        np.random.default_rng(4),
        SensorNoise.perfect(
            localization_sd=0.01, gross_localization_rate=0.2, gross_localization_sd=0.5
        ),
    )
    big = 0
    for i in range(300):
        robot.move_to("r1_3" if i % 2 == 0 else "r1_2")
        big += np.hypot(*np.subtract(robot.believed_pose(), robot.true_pose())[:2]) > 0.1
    # about 0.2 x P(|error| > 0.1 m | gross) ~ 0.2 x 0.98 of the moves
    assert _within(big, 300, 0.2 * 0.98)
