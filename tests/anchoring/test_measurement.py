"""Robot-relative measurements, odometry steps and pose fixes: checked values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anchoring import (
    InvalidMeasurementError,
    InvalidPerceptError,
    Odometry,
    Percept,
    PoseFix,
    RelativeMeasurement,
)

COV2 = np.diag([1e-4, 4e-3])


def test_relative_measurement_is_a_checked_read_only_value() -> None:
    m = RelativeMeasurement(3 * math.pi / 2, 2.0, COV2, np.int64(3))
    assert m.bearing == pytest.approx(-math.pi / 2)  # wrapped
    assert m.pose == 3 and isinstance(m.pose, int)
    np.testing.assert_allclose(m.point(), [0.0, -2.0], atol=1e-12)
    with pytest.raises(ValueError, match="read-only"):
        m.covariance[0, 0] = 1.0
    assert m == RelativeMeasurement(-math.pi / 2, 2.0, COV2, 3)
    assert m != RelativeMeasurement(-math.pi / 2, 2.0, COV2, 4)
    assert "pose=3" in repr(m)


@pytest.mark.parametrize(
    ("make", "pattern"),
    [
        (lambda: RelativeMeasurement(0.0, 0.0, COV2, 0), r"range must be > 0"),
        (lambda: RelativeMeasurement(math.nan, 1.0, COV2, 0), r"bearing is not finite"),
        (lambda: RelativeMeasurement(0.0, "x", COV2, 0), r"range is not a number"),
        (lambda: RelativeMeasurement(0.0, 1.0, np.eye(3), 0), r"shape \(2, 2\)"),
        (lambda: RelativeMeasurement(0.0, 1.0, -np.eye(2), 0), r"not positive definite"),
        (lambda: RelativeMeasurement(0.0, 1.0, COV2, -1), r"stamp must be an integer >= 0"),
        (lambda: RelativeMeasurement(0.0, 1.0, COV2, 1.5), r"stamp"),
        (lambda: Odometry(True, [0, 0, 0], np.eye(3)), r"odometry: pose stamp"),
        (lambda: Odometry(0, [0, 0], np.eye(3)), r"odometry: delta must be \(x, y, theta\)"),
        (lambda: Odometry(0, [0, np.inf, 0], np.eye(3)), r"not finite"),
        (lambda: Odometry(0, [0, 0, 0], [[1, 2, 0], [0, 1, 0], [0, 0, 1]]), r"not symmetric"),
        (lambda: PoseFix(0, [0, 0, 0], np.eye(2)), r"pose fix: covariance must have shape"),
        (lambda: PoseFix(0, ["a", 0, 0], np.eye(3)), r"pose fix: pose is not numeric"),
    ],
)
def test_bad_measurements_name_the_field(make: object, pattern: str) -> None:
    with pytest.raises(InvalidMeasurementError, match=pattern):
        make()  # type: ignore[operator]


def test_odometry_and_fixes_carry_stamps() -> None:
    step = Odometry(4, [0.5, 0.0, 7.0], np.eye(3) * 1e-3)
    assert (step.start, step.end) == (4, 5)
    assert step.delta[2] == pytest.approx(7.0 - 2 * math.pi)
    assert step == Odometry(4, [0.5, 0.0, 7.0 - 2 * math.pi], np.eye(3) * 1e-3)
    fix = PoseFix(5, (1.0, 2.0, 0.1), np.diag([1e-3, 1e-3, 4e-4]))
    assert fix.stamp == 5 and fix.pose.tolist() == [1.0, 2.0, 0.1]
    assert "4->5" in repr(step) and "PoseFix(5" in repr(fix)


def test_percepts_carry_the_measurement_behind_their_position() -> None:
    m = RelativeMeasurement(0.1, 2.0, COV2, 2)
    p = Percept("pi1", position=[2.0, 0.2], measurement=m, time=1.0)
    assert p.measurement is m
    assert p == Percept("pi1", position=[2.0, 0.2], measurement=m, time=1.0)
    assert p != Percept("pi1", position=[2.0, 0.2], time=1.0)
    later = Percept("pi1", position=[2.1, 0.2], time=2.0)
    assert p.merged(later).measurement is None  # the later position wins, with its measurement
    assert later.merged(p.with_properties(shape="cup")).measurement is None
    assert Percept("pi1", time=3.0).merged(p).measurement is m  # no later position: keep
    with pytest.raises(InvalidPerceptError, match="needs a position"):
        Percept("pi1", measurement=m)
    with pytest.raises(InvalidPerceptError, match="must be a RelativeMeasurement"):
        Percept("pi1", position=[0, 0], measurement=(0.1, 2.0))  # type: ignore[arg-type]
