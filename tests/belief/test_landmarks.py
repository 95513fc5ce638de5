"""ISAM2 landmarks under robot-pose uncertainty, and the "near" relation from covariances."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import DEFAULT_VOCABULARY, find_situation, parse_description
from belief import BeliefError, LandmarkMap, UnknownFluentError, near_degree

NEAR = DEFAULT_VOCABULARY.relation("near")
TRUTH = {"can": np.array([3.0, 0.5]), "ball": np.array([3.4, 1.1])}


def bearing_range(pose: np.ndarray, xy: np.ndarray) -> tuple[float, float]:
    d = xy - pose[:2]
    b = np.arctan2(d[1], d[0]) - pose[2]
    return float(np.arctan2(np.sin(b), np.cos(b))), float(np.linalg.norm(d))


def build_map(rng: np.random.Generator, steps: int = 6) -> LandmarkMap:
    m = LandmarkMap(pose=(0.0, 0.0, 0.0), pose_sd=(0.1, 0.1, 0.05))
    pose = np.zeros(3)
    for k in range(steps):
        if k:
            m.move(0.3, 0.0, 0.0)
            pose = pose + np.array([0.3, 0.0, 0.0])
        for name, xy in TRUTH.items():
            b, r = bearing_range(pose, xy)
            m.observe(name, b + rng.normal(0, 0.02), r + rng.normal(0, 0.05))
        m.update()
    return m


def test_landmark_estimates_and_covariances(rng: np.random.Generator) -> None:
    m = build_map(rng)
    for name, xy in TRUTH.items():
        mean, cov = m.landmark(name)
        assert np.linalg.norm(mean - xy) < 0.25
        assert cov.shape == (2, 2)
        assert np.all(np.linalg.eigvalsh(cov) > 0)
    j = m.joint("can", "ball")
    assert j.shape == (4, 4)
    np.testing.assert_allclose(j[:2, :2], m.landmark("can")[1], rtol=0.05)
    pose, pcov = m.pose()
    assert pose.shape == (3,)
    assert pcov.shape == (3, 3)
    assert m.names() == ("can", "ball")
    assert "| can |" in m._repr_markdown_()


def test_near_uses_covariances(rng: np.random.Generator) -> None:
    m = build_map(rng)
    ma, _ = m.landmark("can")
    mb, _ = m.landmark("ball")
    crisp = NEAR.membership(float(np.linalg.norm(mb - ma)))
    deg = m.near("can", "ball")
    assert 0.0 <= deg <= 1.0
    assert deg == pytest.approx(crisp, abs=0.1)
    # the shared pose error correlates the two: the difference is better known than
    # the marginals alone suggest
    j = m.joint("can", "ball")
    with_cross = j[:2, :2] + j[2:, 2:] - j[:2, 2:] - j[2:, :2]
    assert np.trace(with_cross) < np.trace(j[:2, :2] + j[2:, 2:])
    assert deg == pytest.approx(
        near_degree(NEAR, ma, j[:2, :2], mb, j[2:, 2:], cross=j[:2, 2:]), abs=1e-12
    )


def test_near_degree_blurs_with_uncertainty() -> None:
    a, b = np.zeros(2), np.array([0.3, 0.0])
    tight = near_degree(NEAR, a, np.eye(2) * 1e-6, b, np.eye(2) * 1e-6)
    loose = near_degree(NEAR, a, np.eye(2) * 0.25, b, np.eye(2) * 0.25)
    assert tight == pytest.approx(1.0)
    assert loose < 0.8
    far = near_degree(NEAR, a, np.eye(2) * 1e-6, np.array([3.0, 0.0]), np.eye(2) * 1e-6)
    assert far == pytest.approx(0.0)


def test_landmark_percepts_feed_relational_anchoring(rng: np.random.Generator) -> None:
    m = build_map(rng)
    ps = [
        m.percept("can", "pi1", {"shape": "garbage-can"}),
        m.percept("ball", "pi2", {"shape": "ball", "color": "red"}),
    ]
    d = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (color b1 = red))"
    )
    s = find_situation(d, ps)
    assert s.case == 3
    assert s.to_text() == "((pi1 (pi2)))"
    assert ps[0].covariance is not None
    assert ps[0].covariance[0, 0] > 0


def _readings(rng: np.random.Generator) -> list[tuple[int, str, float, float]]:
    """(pose index, object, bearing, range) from poses 0.3 m apart along x."""
    out = []
    for k in range(4):
        pose = np.array([0.3 * k, 0.0, 0.0])
        for name, xy in TRUTH.items():
            b, r = bearing_range(pose, xy)
            out.append((k, name, b + rng.normal(0, 0.02), r + rng.normal(0, 0.05)))
    return out


def _map(
    readings: list[tuple[int, str, float, float]], keys: dict[tuple[int, str], str]
) -> LandmarkMap:
    m = LandmarkMap(pose=(0.0, 0.0, 0.0), pose_sd=(0.1, 0.1, 0.05))
    for _ in range(3):
        m.move(0.3, 0.0, 0.0, covariance=np.diag([0.05, 0.05, 0.03]) ** 2)
    for k, name, b, r in readings:  # observations of earlier poses, with their covariance
        m.observe(keys.get((k, name), name), b, r, pose=k, covariance=np.diag([0.02, 0.05]) ** 2)
    return m


def test_merge_moves_observations_onto_one_landmark(rng: np.random.Generator) -> None:
    readings = _readings(rng)
    whole = _map(readings, {})
    # association first took the ball's last two sightings for another object
    split = _map(readings, {(2, "ball"): "ball-2", (3, "ball"): "ball-2"})
    assert split.names() == ("can", "ball", "ball-2")
    before = np.trace(split.landmark("ball")[1])
    split.merge("ball", "ball-2")
    assert split.names() == ("can", "ball")
    mean, cov = split.landmark("ball")
    np.testing.assert_allclose(mean, whole.landmark("ball")[0], atol=1e-4)
    np.testing.assert_allclose(cov, whole.landmark("ball")[1], rtol=0.02, atol=1e-7)
    assert np.trace(cov) < before
    with pytest.raises(UnknownFluentError, match="ball-2"):
        split.landmark("ball-2")
    with pytest.raises(BeliefError, match="itself"):
        split.merge("ball", "ball")


def test_drop_and_rename_landmarks(rng: np.random.Generator) -> None:
    readings = _readings(rng)
    m = _map(readings, {})
    m.observe("ghost", 0.4, 2.0)  # a false detection
    can = m.landmark("can")
    m.drop("ghost")
    assert m.names() == ("can", "ball")
    np.testing.assert_allclose(m.landmark("can")[0], can[0], atol=1e-6)
    m.rename("can", "g1")
    assert m.names() == ("g1", "ball")
    np.testing.assert_allclose(m.landmark("g1")[0], can[0], atol=1e-6)
    m.observe("ghost", 0.4, 2.0)  # a new landmark may take a dropped name again
    assert m.names() == ("g1", "ball", "ghost")
    assert 0.0 <= m.near("g1", "ball") <= 1.0
    with pytest.raises(BeliefError, match="another landmark"):
        m.rename("g1", "ball")
    with pytest.raises(UnknownFluentError):
        m.drop("can")
    with pytest.raises(BeliefError, match="non-empty string"):
        m.observe("", 0.1, 1.0)


def test_priors_and_bad_inputs() -> None:
    m = LandmarkMap(pose=(0.0, 0.0, 0.0), pose_covariance=np.diag([0.2, 0.2, 0.1]) ** 2)
    m.move(1.0, 0.0, 0.0)
    loose = m.pose()[1]
    m.prior((1.0, 0.0, 0.0), np.diag([0.01, 0.01, 0.01]) ** 2)
    assert np.trace(m.pose()[1]) < np.trace(loose) / 10
    assert m.pose(0)[1].shape == (3, 3)
    with pytest.raises(BeliefError, match="no pose 5"):
        m.observe("can", 0.1, 1.0, pose=5)
    with pytest.raises(BeliefError, match="not positive definite"):
        m.move(0.1, 0.0, 0.0, covariance=-np.eye(3))
    with pytest.raises(BeliefError, match="shape"):
        m.observe("can", 0.1, 1.0, covariance=np.eye(3))
    with pytest.raises(BeliefError, match="finite"):
        m.prior((np.nan, 0.0, 0.0), np.eye(3))
    assert m.names() == ()  # a rejected observation leaves nothing behind
    m.observe("can", 0.1, 1.0)
    assert m.landmark("can")[1].shape == (2, 2)
