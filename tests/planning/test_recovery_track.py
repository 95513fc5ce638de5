"""``Recovery.track`` and the recovery loop's default Kalman tracks (issue 12)."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import AnchorStore, Status
from belief import KalmanTrack, kalman_track_factory
from planning.recovery import Recovery
from sensors.scenarios import make_scenario

from ..fresh_ids import FreshIds

pytestmark = pytest.mark.open3d


def test_the_recovery_store_keeps_static_kalman_tracks_by_default() -> None:
    s = make_scenario("moved-cup", None, np.random.default_rng(0))
    robot = FreshIds(s.robot)
    rec = Recovery(robot)
    report = rec.find(s.symbol, s.description)
    assert report.status == "anchored" and report.percept is not None
    assert robot.truth(report.detection).name == s.target.answer
    track = rec.store[s.symbol].track
    assert isinstance(track, KalmanTrack) and track.model == "static"


def test_recovery_track_follows_a_rolling_ball_with_a_given_cv_store() -> None:
    s = make_scenario("rolling-ball", None, np.random.default_rng(1))
    robot = FreshIds(s.robot)
    store = AnchorStore(track_factory=kalman_track_factory("cv"))
    rec = Recovery(robot, store)
    assert rec.store is store  # an empty store is kept, not replaced
    assert rec.find(s.symbol, s.description).status == "anchored"

    def seen(oid: str) -> str:  # the robot's own id of a perceived object's newest percept
        return robot.truth(rec.ctx.sensor_id(oid)).name

    # one look a second; what each update anchored is checked at once (the memory drops a
    # perceived object its static track expects where the ball no longer is)
    updated = 0
    for _ in range(11):
        o = rec.track(s.symbol)
        assert o.status in (Status.UPDATED, Status.LOST)
        if o.status is Status.UPDATED:
            assert o.anchor is not None and seen(o.anchor.percept.id) == "ball"
            updated += 1
    assert updated >= 8
    mean, _ = store[s.symbol].position()  # type: ignore[misc]
    assert np.linalg.norm(mean - s.world.object("ball").xy) < 0.3
