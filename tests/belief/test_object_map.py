"""ObjectMap: the loop's pose graph by object ids (moved objects, forgotten objects, fixes)."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import DEFAULT_VOCABULARY, Odometry, Percept, PoseFix, RelativeMeasurement
from belief import BeliefError, ObjectMap, PoseStampError

START = PoseFix(0, [0.0, 0.0, 0.0], np.diag([1e-8, 1e-8, 1e-8]))
MEAS = np.diag([0.01**2, 0.03**2])


def _seen(pid: str, bearing: float, rng: float, pose: int) -> Percept:
    m = RelativeMeasurement(bearing, rng, MEAS, pose)
    return Percept(pid, position=[0.0, 0.0], covariance=np.eye(2) * 0.01, measurement=m)


def test_a_measurement_outside_the_landmark_gate_restarts_it() -> None:
    objects = ObjectMap(START)
    assert objects.observe([_seen("d1", 0.0, 2.0, 0)], {"d1": "pi1"}, known={"pi1"}) == []
    before, _ = objects.position("pi1")
    np.testing.assert_allclose(before, [2.0, 0.0], atol=1e-6)
    # seen again a little off (inside the gate): one landmark, both measurements
    assert objects.observe([_seen("d2", 0.0, 2.02, 0)], {"d2": "pi1"}, known={"pi1"}) == []
    # seen 0.5 m away: moved; the landmark restarts there and does not average the two places
    assert objects.observe([_seen("d3", 0.25, 2.0, 0)], {"d3": "pi1"}, known={"pi1"}) == ["pi1"]
    after, _ = objects.position("pi1")
    np.testing.assert_allclose(after, [2.0 * np.cos(0.25), 2.0 * np.sin(0.25)], atol=1e-6)
    assert objects.restarts == [("pi1", 0)]


def test_objects_the_memory_forgot_lose_their_landmarks_and_merges_are_kept() -> None:
    objects = ObjectMap(START)
    look = [_seen("d1", 0.3, 2.0, 0), _seen("d2", -0.3, 2.0, 0)]
    objects.observe(look, {"d1": "pi1", "d2": "pi2"}, known={"pi1", "pi2"})
    assert set(objects) == {"pi1", "pi2"}
    near = DEFAULT_VOCABULARY.relation("near")
    assert objects.near(near, "pi1", "pi2") is not None
    assert objects.near(near, "pi1", "pi9") is None  # no landmark: the caller falls back
    objects.observe([], {}, known={"pi2"})
    assert set(objects) == {"pi2"}
    objects.rename("pi2", "pi3")
    objects.merge("pi4", "pi3")  # onto an object without a landmark: a rename
    assert set(objects) == {"pi4"}


def test_a_fix_the_looks_offset_contradicts_is_not_entered() -> None:
    objects = ObjectMap(START)
    objects.observe([_seen("d1", 0.0, 2.0, 0)], {"d1": "pi1"}, known={"pi1"})
    odo = [Odometry(0, [1.0, 0.0, 0.0], np.diag([1e-4, 1e-4, 1e-6]))]
    wrong = PoseFix(1, [1.4, 0.0, 0.0], np.diag([0.04**2, 0.04**2, 0.02**2]))
    objects.follow(odo, [wrong])
    # the fix waits for a look with measurements; this one found an offset
    objects.observe([_seen("d2", 0.0, 1.0, 1)], {"d2": "pi1"}, known={"pi1"}, offset=(-0.4, 0.0))
    assert objects.rejected == [wrong]
    pose, _ = objects.graph.robot_pose(1)
    assert abs(pose[0] - 1.0) < 0.02
    with pytest.raises(PoseStampError):
        objects.follow(odo, [wrong, PoseFix(5, [0.0, 0.0, 0.0], np.eye(3))])
    with pytest.raises(BeliefError, match="shrank"):
        objects.follow(odo, [])


def test_a_robot_without_a_start_fix_or_odometry_has_no_map() -> None:
    class Bare:
        pass

    assert ObjectMap.of(Bare()) is None
    with pytest.raises(BeliefError, match="gate"):
        ObjectMap(START, gate=-1.0)
