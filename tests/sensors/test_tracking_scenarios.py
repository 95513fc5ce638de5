"""The Track setups (``moved-cup``, ``rolling-ball``): layouts, scripts, seeds, bad options."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from sensors import InvalidWorldError, SensorNoise, make_scenario
from sensors.scenarios import TRACKING

pytestmark = pytest.mark.open3d

PERFECT = SensorNoise.perfect()


@pytest.mark.parametrize("family", TRACKING)
def test_same_seed_same_world_and_looks(family: str) -> None:
    def run(seed: int) -> tuple[list[tuple[str, float, float]], list[tuple[str, int, float]]]:
        s = make_scenario(family, None, np.random.default_rng(seed))
        layout = [(o.name, o.x, o.y) for o in s.world.objects]
        return layout, [(look.phase, len(look.percepts), look.time) for look in s.looks()]

    assert run(3) == run(3)
    assert run(3)[0] != run(4)[0]


def test_the_cup_is_moved_while_the_robot_looks_elsewhere() -> None:
    s = make_scenario("moved-cup", None, np.random.default_rng(1), PERFECT)
    assert s.target.answer == "cup_1" and s.info["distractor"] == "cup_2"
    before = np.array(s.info["moved_from"])
    d = np.linalg.norm(s.world.object("cup_2").xy - before)
    assert 1.0 <= d <= 1.2
    phases, seen, where, times = [], [], [], []
    for look in s.looks():
        phases.append(look.phase)
        times.append(look.time)
        seen.append({s.truth(p.id).name for p in look.percepts})
        where.append(s.world.object("cup_1").xy.copy())
    assert phases == ["find"] * 3 + ["away"] * 5 + ["back"] * 3
    assert all(x == {"cup_1", "cup_2"} for x in seen[:3] + seen[-3:])
    assert all(not x & {"cup_1", "cup_2"} for x in seen[3:8])  # the cups are out of view
    np.testing.assert_allclose(where[3], before)  # moved after the first look away
    np.testing.assert_allclose(where[4], s.info["moved_to"])
    assert 0.4 <= s.info["shift"] <= 0.6
    after = s.world.object("cup_1").xy
    assert np.linalg.norm(after - s.world.object("cup_2").xy) > d  # moved away from the look-alike
    assert times[8] - times[3] >= s.info["away"]  # a minute away
    np.testing.assert_allclose(np.diff(times[:3]), 1.0)  # watched once a second


def test_the_ball_rolls_across_the_view_and_is_seen_at_every_look() -> None:
    s = make_scenario("rolling-ball", None, np.random.default_rng(2), PERFECT, looks=11)
    v, start = np.array(s.info["velocity"]), np.array(s.info["start"])
    assert 0.12 <= np.linalg.norm(v) <= 0.25
    looks = list(s.looks())
    assert [look.phase for look in looks] == ["roll"] * 11
    np.testing.assert_allclose(np.diff([look.time for look in looks]), 1.0)
    for look in looks:
        (ball,) = [p for p in look.percepts if s.truth(p.id).name == "ball"]
        assert ball.position is not None
        np.testing.assert_allclose(ball.position, start + v * look.time, atol=0.05)
    np.testing.assert_allclose(s.world.velocity("ball"), v)  # no bounce, no stop


def test_a_tracking_scenario_pickles_with_its_script() -> None:
    s = make_scenario("moved-cup", None, np.random.default_rng(0), PERFECT)
    copy = pickle.loads(pickle.dumps(s))
    assert [look.phase for look in copy.looks()] == [look.phase for look in s.looks()]
    assert copy.world.object("cup_1").xy.tolist() == s.world.object("cup_1").xy.tolist()


def test_bad_tracking_requests() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidWorldError, match="moved-cup, rolling-ball"):
        make_scenario("rolling", None, rng)
    with pytest.raises(InvalidWorldError, match="fixed number"):
        make_scenario("moved-cup", 2, rng)
    with pytest.raises(InvalidWorldError, match="shift"):
        make_scenario("moved-cup", None, rng, shift=(0.6, 0.4))
    with pytest.raises(InvalidWorldError, match="shift"):
        make_scenario("moved-cup", None, rng, shift=(float("nan"), 0.4))
    with pytest.raises(InvalidWorldError, match="away"):
        make_scenario("moved-cup", None, rng, away=-1.0)
    with pytest.raises(InvalidWorldError, match="away_looks"):
        make_scenario("moved-cup", None, rng, away_looks=0)
    with pytest.raises(InvalidWorldError, match="speed"):
        make_scenario("rolling-ball", None, rng, speed="fast")
    with pytest.raises(InvalidWorldError, match="looks"):
        make_scenario("rolling-ball", None, rng, looks=2.5)
    with pytest.raises(InvalidWorldError, match="period"):
        make_scenario("rolling-ball", None, rng, period=float("inf"))
    with pytest.raises(InvalidWorldError, match="no script of looks"):
        make_scenario("c2", None, rng).looks()
