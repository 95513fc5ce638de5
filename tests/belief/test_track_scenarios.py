"""Track keeps an anchor on an object that moves (issue 12; paper §2, Track).

The two Track setups of :mod:`sensors.scenarios.tracking`, played on a robot
wrapped in :class:`FreshIds`: every look renames every percept, as a real
detector's ids are fresh each frame, so the anchor can only follow its object
through the Kalman track's gate and the remembered properties. Ground truth
(``robot.truth``) is read in the assertions only.

* moved cup: found, then the robot looks elsewhere for a minute while
  someone moves it 0.4-0.6 m; a look-alike cup stands 1.0-1.2 m from where it
  was. The static Kalman track's process noise grows the gate over that
  minute enough to take the moved cup back, and not the look-alike; without
  process noise the gate does not grow and the moved cup is lost.
* rolling ball: 0.12-0.25 m/s across the view, one look a second for 12
  looks. The constant-velocity track keeps it on every look that reports it;
  the static track, lagging behind, loses it.
"""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import AnchorStore, Outcome, Percept, Status
from belief import kalman_track_factory
from sensors import Scenario, make_scenario
from sensors.scenarios import Look

from ..fresh_ids import FreshIds

pytestmark = pytest.mark.open3d

SEEDS = [*range(4), *(pytest.param(seed, marks=pytest.mark.slow) for seed in range(4, 40))]
"""Four seeds in the default run; 40 with ``-m slow`` (the rates in docs/anchoring.md)."""


def _play(
    scenario: Scenario, stores: dict[str, AnchorStore]
) -> tuple[FreshIds, list[Look], dict[str, list[Outcome]]]:
    """Play the script once; every store sees the same looks: Find until anchored, then Track."""
    robot = FreshIds(scenario.robot)
    looks: list[Look] = []
    outcomes: dict[str, list[Outcome]] = {name: [] for name in stores}
    for look in scenario.looks(robot):
        looks.append(look)
        for name, store in stores.items():
            symbol = scenario.symbol
            if symbol in store:
                outcomes[name].append(store.track(symbol, look.percepts))
            else:
                outcomes[name].append(store.find(symbol, scenario.description, look.percepts))
    return robot, looks, outcomes


def _on(robot: FreshIds, outcome: Outcome) -> str | None:
    """The ground-truth object an outcome's anchor is linked to (None when not ok)."""
    if not outcome.ok:
        return None
    assert outcome.anchor is not None
    return robot.truth(outcome.anchor.percept.id).name


def _reported(robot: FreshIds, look: Look, name: str, props: dict[str, str]) -> bool:
    """Whether the look reported object ``name`` with the given properties (truth: assertions only)."""

    def shows(p: Percept) -> bool:
        return all(p.most_likely(k) == v for k, v in props.items())

    return any(robot.truth(p.id).name == name and shows(p) for p in look.percepts)


@pytest.mark.parametrize("seed", SEEDS)
def test_a_static_kalman_track_takes_the_moved_cup_back_not_the_look_alike(seed: int) -> None:
    s = make_scenario("moved-cup", None, np.random.default_rng(seed))
    store = AnchorStore(track_factory=kalman_track_factory("static"))
    robot, looks, outcomes = _play(s, {"static": store})
    out = outcomes["static"]
    ids = [p.id for look in looks for p in look.percepts]
    assert len(ids) == len(set(ids))  # fresh ids: no percept id is ever seen twice
    assert 0.4 <= s.info["shift"] <= 0.6
    assert np.allclose(s.world.object("cup_1").xy, s.info["moved_to"])
    first = next(o for o in out if o.status is Status.ANCHORED)
    assert _on(robot, first) == "cup_1"
    for look, o in zip(looks, out, strict=True):
        if look.phase == "away":  # the cup is out of view: the anchor waits
            assert o.status is Status.LOST
        elif o.ok:
            assert _on(robot, o) == "cup_1", (look.phase, str(o))
    back = [o for look, o in zip(looks, out, strict=True) if look.phase == "back"]
    assert any(o.status is Status.UPDATED for o in back)
    anchor = store[s.symbol]
    assert robot.truth(anchor.percept.id).name == "cup_1"
    mean = anchor.position()
    assert mean is not None
    assert np.linalg.norm(mean[0] - s.world.object("cup_1").xy) < 0.3


@pytest.mark.parametrize("seed", SEEDS)
def test_without_process_noise_the_gate_does_not_grow_and_the_moved_cup_is_lost(seed: int) -> None:
    s = make_scenario("moved-cup", None, np.random.default_rng(seed), shift=(0.5, 0.6))
    stores = {
        "grows": AnchorStore(track_factory=kalman_track_factory("static")),
        "fixed": AnchorStore(track_factory=kalman_track_factory("static", q=0.0)),
    }
    robot, looks, outcomes = _play(s, stores)
    first_back = next(i for i, look in enumerate(looks) if look.phase == "back")
    assert _reported(robot, looks[first_back], "cup_1", {"shape": "cup", "color": "green"})
    assert outcomes["grows"][first_back].status is Status.UPDATED
    assert _on(robot, outcomes["grows"][first_back]) == "cup_1"
    assert outcomes["fixed"][first_back].status is Status.LOST


@pytest.mark.parametrize("seed", SEEDS)
def test_a_constant_velocity_track_keeps_the_rolling_ball_where_a_static_one_loses_it(
    seed: int,
) -> None:
    s = make_scenario("rolling-ball", None, np.random.default_rng(seed))
    stores = {
        "cv": AnchorStore(track_factory=kalman_track_factory("cv")),
        "static": AnchorStore(track_factory=kalman_track_factory("static")),
    }
    robot, looks, outcomes = _play(s, stores)
    assert len(looks) >= 10
    assert np.linalg.norm(s.world.velocity("ball")) > 0.1  # still rolling: no wall, no stop
    ball = {"shape": "ball", "color": "red"}
    shown = [_reported(robot, look, "ball", ball) for look in looks]
    anchored = [i for i, o in enumerate(outcomes["cv"]) if o.ok]
    assert sum(shown) >= 8  # (a look may miss the ball or misread it: Find waits for one)
    for i, o in enumerate(outcomes["cv"]):
        assert o.ok == shown[i], (i, str(o))  # updated whenever the ball was reported as such
        assert not o.ok or _on(robot, o) == "ball"
    assert len(anchored) == sum(shown)
    assert robot.truth(stores["cv"][s.symbol].percept.id).name == "ball"
    static = outcomes["static"]
    assert any(shown[i] and _on(robot, o) != "ball" for i, o in enumerate(static)), [
        str(o) for o in static
    ]  # the static track lags behind and loses the ball
